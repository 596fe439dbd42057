"""HTTP service: FastAPI routes that translate requests into glyphmask renders, and errors into JSON.

Run with ``uvicorn glyphmask.service.app:app`` (or ``glyphmask serve``); build variants
with ``create_app(Settings(...))``. Every error answers
``{"error": "<code>", "detail": "<what was wrong and what is allowed>"}``.
"""

from __future__ import annotations

import logging
import threading
import time
from contextlib import asynccontextmanager
from importlib import resources
from typing import Annotated, Any, Literal

import anyio
import anyio.to_thread
from fastapi import FastAPI, Query, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import HTMLResponse, JSONResponse, PlainTextResponse, Response
from pydantic import BaseModel, ConfigDict, Field, field_validator
from starlette.exceptions import HTTPException as StarletteHTTPException

import glyphmask

from .engine import Engine, ServiceError
from .metrics import Metrics
from .settings import Settings

__all__ = ["create_app", "app", "TextQuery", "TextBody", "SceneBody"]

log = logging.getLogger("glyphmask.service")

#: GET images are pure functions of their URL (the ETag covers the library version and font bytes).
IMMUTABLE = "public, max-age=31536000, immutable"


# -- request models ------------------------------------------------------------------
# Types and choices only: numeric limits come from Settings at run time and are checked by the engine.

Number = Annotated[float, Field(allow_inf_nan=False)]
Short = Annotated[str, Field(max_length=200)]


class TextQuery(BaseModel):
    """Fields of GET /v1/text (query parameters) and POST /v1/text (JSON)."""

    model_config = ConfigDict(extra="forbid")

    text: str = Field(description="the text; \\n starts a new line; at most 10,000 characters by default")
    font: Short | None = Field(None, description="a served font's name or family (GET /v1/fonts)")
    size: Number = Field(16.0, description="pixels per em, 1..1024 by default")
    color: Short = Field("#000000", description="CSS hex colour #rgb, #rgba, #rrggbb or #rrggbbaa")
    background: Short | None = Field(None, description="CSS hex colour; default transparent")
    width: int | None = Field(None, description="canvas width, px (default: ink box plus padding)")
    height: int | None = Field(None, description="canvas height, px (default: ink box plus padding)")
    max_width: Number | None = Field(None, description="wrap lines at this width, px")
    align: Literal["left", "center", "right"] = "left"
    line_height: Number = Field(1.0, description="multiple of the font's line spacing")
    letter_spacing: Number = Field(0.0, description="px added after each character")
    padding: int = Field(0, description="px around the ink box")
    features: Short | None = Field(None, description="OpenType features, e.g. liga=0,tnum")
    variations: Short | None = Field(None, description="axis values (wght=700) or a named instance (Bold)")
    direction: Literal["ltr", "rtl"] | None = None
    language: Short | None = Field(None, description="BCP 47 tag, e.g. ar")
    samples: int = Field(16, description="samples per pixel: 16 or 64", json_schema_extra={"enum": [16, 64]})
    gamma: Number = Field(1.0, description="coverage gamma, 0.1..10; > 1 thickens")
    linear: bool = Field(False, description="blend in linear light instead of sRGB values")
    format: Literal["png", "webp"] = "png"

    @field_validator("samples")
    @classmethod
    def _samples(cls, v: int) -> int:
        if v not in (16, 64):
            raise ValueError("expected 16 or 64")
        return v


class TextBody(TextQuery):
    """POST /v1/text: as the query, with features and variations also as JSON objects."""

    features: Short | dict[str, bool | int] | None = Field(None, description='e.g. {"liga": false}')
    variations: Short | dict[str, Number] | None = Field(None, description='e.g. {"wght": 700} or "Bold"')


class SceneBody(BaseModel):
    """POST /v1/scene: a scene as the scenes format defines it; items are validated by the library."""

    model_config = ConfigDict(extra="allow")  # unknown keys reach the library, which names them

    width: int
    height: int
    background: Short | list[Number] | None = None
    samples: int | None = None
    compositing: Short | None = None
    edge_masks: Short | None = None
    items: list[dict[str, Any]] = Field(default_factory=list)


# -- errors --------------------------------------------------------------------------

_CODES = {400: "bad_request", 404: "not_found", 405: "method_not_allowed", 406: "not_acceptable",
          413: "body_too_large", 415: "unsupported_media_type", 422: "invalid_field", 503: "unavailable"}


def _error(status: int, code: str, detail: str, headers=None) -> JSONResponse:
    return JSONResponse({"error": code, "detail": detail}, status_code=status, headers=headers)


def _where(loc) -> str:
    parts = [str(p) for p in loc if p not in ("query", "body")]
    out = ""
    for p in parts:
        out += f"[{p}]" if p.isdigit() else (f".{p}" if out else p)
    return out or (str(loc[0]) if loc else "request")


def _validation_detail(exc: RequestValidationError) -> tuple[str, str]:
    errors = exc.errors()
    if any(e.get("type") == "json_invalid" for e in errors):
        return "invalid_json", "body: not valid JSON (" + "; ".join(
            str(e.get("ctx", {}).get("error", e.get("msg"))) for e in errors) + ")"
    msgs = []
    for e in errors[:10]:
        value = e.get("input")
        shown = "" if e.get("type") == "missing" else f" (got {str(value)[:60]!r})"
        msgs.append(f"{_where(e.get('loc', ()))}: {e.get('msg')}{shown}")
    return "invalid_field", "; ".join(msgs)


class BodyTooLarge(StarletteHTTPException):
    """Raised from receive(): FastAPI re-raises HTTPExceptions met while reading the body."""

    def __init__(self, limit: int):
        super().__init__(413, f"body: more than {limit} bytes; at most {limit} are accepted")


class _BodyLimit:
    """Refuse bodies over the limit: by Content-Length up front, or while a chunked body streams in."""

    def __init__(self, app, limit: int):
        self.app, self.limit = app, limit

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        for k, v in scope.get("headers", ()):
            if k == b"content-length":
                if not v.isdigit() or int(v) > self.limit:
                    detail = f"body: {v.decode('latin-1')[:20]} bytes; at most {self.limit} are accepted"
                    return await _error(413, "body_too_large", detail)(scope, receive, send)
        seen = 0

        async def limited():
            nonlocal seen
            msg = await receive()
            if msg["type"] == "http.request":
                seen += len(msg.get("body", b""))
                if seen > self.limit:
                    raise BodyTooLarge(self.limit)
            return msg

        await self.app(scope, limited, send)


class _Observe:
    """Count every answer by route template (not raw path: bounded label values) and time it."""

    def __init__(self, app, metrics: Metrics):
        self.app, self.metrics = app, metrics

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        t0 = time.perf_counter()
        status = 500

        async def watch(msg):
            nonlocal status
            if msg["type"] == "http.response.start":
                status = msg["status"]
            await send(msg)

        try:
            await self.app(scope, receive, watch)
        finally:
            route = getattr(scope.get("route"), "path", None) or "unmatched"
            self.metrics.observe(route, scope["method"], status, time.perf_counter() - t0)


# -- the app -------------------------------------------------------------------------

def _playground() -> str:
    return resources.files(__package__).joinpath("playground.html").read_text(encoding="utf-8")


def _matches(if_none_match: str | None, etag: str) -> bool:
    if not if_none_match:
        return False
    tags = [t.strip().removeprefix("W/") for t in if_none_match.split(",")]
    return "*" in tags or etag in tags


def create_app(settings: Settings | None = None) -> FastAPI:
    """The service for ``settings`` (default: Settings.from_env()); fonts load and kernels warm at start-up."""
    settings = Settings.from_env() if settings is None else settings
    metrics = Metrics()
    state: dict[str, Any] = {"engine": None}
    start_lock = threading.Lock()

    def start() -> Engine:
        # Idempotent: the lifespan calls it; a client that skipped the lifespan (TestClient without `with`) too.
        with start_lock:
            if state["engine"] is None:
                t0 = time.perf_counter()
                engine = Engine(settings)
                engine.warm_up()
                state["engine"] = engine
                log.info("glyphmask service ready: %d fonts, warm-up %.2fs", len(engine.fonts.fonts),
                         time.perf_counter() - t0)
            return state["engine"]

    @asynccontextmanager
    async def lifespan(app: FastAPI):
        await anyio.to_thread.run_sync(start)
        state["limiter"] = anyio.CapacityLimiter(settings.threads)
        yield

    app = FastAPI(title="glyphmask", version=glyphmask.__version__, lifespan=lifespan,
                  docs_url=None, redoc_url=None,  # the stock docs pages load assets from a CDN
                  description="Text and scene rendering over coverage bitmasks.")
    app.state.settings, app.state.metrics = settings, metrics

    async def engine() -> Engine:
        e = state["engine"]
        return e if e is not None else await anyio.to_thread.run_sync(start)

    async def off_loop(fn, *args):
        """Run a render in a worker thread within the time limit (numba kernels release the GIL)."""
        limiter = state.get("limiter")
        if limiter is None:
            limiter = state["limiter"] = anyio.CapacityLimiter(settings.threads)
        try:
            with anyio.fail_after(settings.render_timeout):
                return await anyio.to_thread.run_sync(fn, *args, limiter=limiter, abandon_on_cancel=True)
        except TimeoutError:
            metrics.inc("glyphmask_render_timeouts_total")
            raise ServiceError(503, "render_timeout",
                               f"render: took longer than the {settings.render_timeout:g} s allowed; "
                               "ask for a smaller image or fewer items") from None

    def image(r, get: bool) -> Response:
        if not r.cached:
            metrics.inc("glyphmask_renders_total")
        headers = {"ETag": r.etag, "X-Glyphmask-Cache": "hit" if r.cached else "miss",
                   "Cache-Control": IMMUTABLE if get else "no-store"}
        return Response(r.body, media_type=r.media_type, headers=headers)

    async def text(fields: dict, request: Request, get: bool) -> Response:
        eng = await engine()
        # Normalising is cheap unless a new variation instance must be loaded: then it goes off the loop too.
        prepared = (await off_loop(eng.prepare_text, fields) if fields.get("variations")
                    else eng.prepare_text(fields))
        etag = prepared[0]
        if get and _matches(request.headers.get("if-none-match"), etag):
            metrics.inc("glyphmask_not_modified_total")
            return Response(status_code=304, headers={"ETag": etag, "Cache-Control": IMMUTABLE})
        hit = eng.cached(prepared)  # a dictionary lookup: answered on the loop, no thread hop
        return image(hit if hit is not None else await off_loop(eng.render_text, prepared), get)

    @app.exception_handler(ServiceError)
    async def _service_error(request: Request, exc: ServiceError):
        return _error(exc.status, exc.code, exc.detail)

    @app.exception_handler(RequestValidationError)
    async def _invalid(request: Request, exc: RequestValidationError):
        code, detail = _validation_detail(exc)
        return _error(422, code, detail)

    @app.exception_handler(StarletteHTTPException)
    async def _http_error(request: Request, exc: StarletteHTTPException):
        detail = exc.detail if isinstance(exc.detail, str) else str(exc.detail)
        if exc.status_code == 400 and "parsing the body" in detail:  # FastAPI's answer to undecodable bytes
            return _error(422, "invalid_json", "body: not valid JSON (expected a UTF-8 JSON object)")
        if exc.status_code == 404 and detail == "Not Found":
            detail = f"{request.url.path}: no such endpoint; see /openapi.json"
        elif exc.status_code == 405:
            allow = (getattr(exc, "headers", None) or {}).get("Allow", "")
            detail = f"{request.method} {request.url.path}: method not allowed; allowed: {allow}"
        return _error(exc.status_code, _CODES.get(exc.status_code, "error"), detail, getattr(exc, "headers", None))

    @app.exception_handler(Exception)
    async def _internal(request: Request, exc: Exception):
        log.exception("unhandled error on %s %s", request.method, request.url.path)
        return _error(500, "internal_error", "internal error (logged on the server); please report it")

    @app.get("/v1/text", summary="Render text (cacheable URL)",
             responses={200: {"content": {"image/png": {}, "image/webp": {}}}, 304: {"description": "not modified"}})
    async def get_text(request: Request, q: Annotated[TextQuery, Query()]) -> Response:
        return await text(q.model_dump(), request, get=True)

    @app.post("/v1/text", summary="Render text (JSON body)",
              responses={200: {"content": {"image/png": {}, "image/webp": {}}}})
    async def post_text(request: Request, body: TextBody) -> Response:
        return await text(body.model_dump(), request, get=False)

    @app.post("/v1/scene", summary="Render a scene (triangles, meshes, lines, paths)",
              responses={200: {"content": {"image/png": {}, "image/webp": {}}}})
    async def post_scene(body: SceneBody, format: Literal["png", "webp"] = "png") -> Response:
        eng = await engine()
        return image(await off_loop(eng.render_scene, body.model_dump(exclude_none=True), format), False)

    @app.get("/v1/fonts", summary="Fonts served")
    async def fonts() -> dict:
        eng = await engine()
        return {"default": eng.fonts.default.name, "fonts": [f.describe() for f in eng.fonts.fonts]}

    @app.get("/healthz", summary="Liveness and readiness")
    async def healthz() -> dict:
        eng = state["engine"]
        if eng is None:
            raise ServiceError(503, "starting", "the service is loading fonts and compiling kernels")
        return {"status": "ok", "version": glyphmask.__version__, "fonts": len(eng.fonts.fonts)}

    @app.get("/metrics", summary="Prometheus metrics", response_class=PlainTextResponse)
    async def metrics_text() -> PlainTextResponse:
        values = {}
        eng = state["engine"]
        if eng is not None:
            g, r = eng.glyph_cache.stats(), eng.results.stats()
            values = {
                "glyphmask_glyph_cache_hits_total": ("counter", "Glyph rasters found in the cache.", g.hits),
                "glyphmask_glyph_cache_misses_total": ("counter", "Glyph rasters rasterized.", g.misses),
                "glyphmask_glyph_cache_bytes": ("gauge", "Bytes of cached glyph rasters.", g.bytes),
                "glyphmask_glyph_cache_entries": ("gauge", "Cached glyph rasters.", g.entries),
                "glyphmask_glyph_cache_evictions_total": ("counter", "Glyph rasters evicted.", g.evictions),
                "glyphmask_result_cache_hits_total": ("counter", "Images answered from the result cache.", r["hits"]),
                "glyphmask_result_cache_misses_total": ("counter", "Result cache lookups that missed.", r["misses"]),
                "glyphmask_result_cache_bytes": ("gauge", "Bytes of cached encoded images.", r["bytes"]),
                "glyphmask_result_cache_entries": ("gauge", "Cached encoded images.", r["entries"]),
                "glyphmask_result_cache_evictions_total": ("counter", "Encoded images evicted.", r["evictions"]),
            }
        return PlainTextResponse(metrics.render(values), media_type="text/plain; version=0.0.4; charset=utf-8")

    @app.get("/", summary="Playground", response_class=HTMLResponse, include_in_schema=False)
    async def playground() -> HTMLResponse:
        return HTMLResponse(_playground())

    # Outermost first in the stack: _Observe sees every answer, the 413s of _BodyLimit included.
    app.add_middleware(_BodyLimit, limit=settings.max_body_bytes)
    app.add_middleware(_Observe, metrics=metrics)
    return app


app = create_app()

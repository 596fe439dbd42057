"""HTTP service: the render endpoints as plain ASGI in front of a FastAPI app for the rest.

Run with ``uvicorn glyphmask.service.app:app`` (or ``glyphmask serve``); build
variants with ``create_app(Settings(...))``. Every error answers
``{"error": "<code>", "detail": "<what was wrong and what is allowed>"}``.

GET/HEAD/POST /v1/text and POST /v1/scene are answered by :class:`GlyphmaskApp`
itself, before FastAPI's routing and request models: the fields are parsed and
validated once (by the engine for text, by the library's loader for scenes),
and a conditional or cached request costs a hash and a dictionary lookup.
FastAPI serves the fonts list, health, metrics, the playground and the OpenAPI
document (which describes the render endpoints too).
"""

from __future__ import annotations

import asyncio
import collections
import gc
import logging
import os
import threading
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from importlib import resources
from typing import Any

from fastapi import FastAPI
from fastapi.exceptions import RequestValidationError
from fastapi.responses import HTMLResponse, JSONResponse, PlainTextResponse
from numba.core import event
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.requests import Request

import glyphmask
from glyphmask import config, parallel
from glyphmask.cancel import Cancelled, CancelToken

from .docs import add_docs
from .engine import MEDIA_TYPES, TEXT_FIELDS, Engine, ServiceError, parse_json, parse_text_json, parse_text_query
from .metrics import GcPauses, Metrics
from .settings import Settings

__all__ = ["GlyphmaskApp", "RenderPool", "app", "create_app"]

log = logging.getLogger("glyphmask.service")

#: GET images are pure functions of their URL (the ETag covers the library version and font bytes).
IMMUTABLE = "public, max-age=31536000, immutable"

_CODES = {
    400: "bad_request",
    404: "not_found",
    405: "method_not_allowed",
    406: "not_acceptable",
    408: "request_timeout",
    413: "body_too_large",
    415: "unsupported_media_type",
    422: "invalid_field",
    503: "unavailable",
}

#: The render endpoints this module answers itself, with their methods.
RENDER_ROUTES = {"/v1/text": ("GET", "HEAD", "POST"), "/v1/scene": ("POST",)}


def _json_body(code: str, detail: str) -> bytes:
    import json

    return json.dumps({"error": code, "detail": detail}, ensure_ascii=False).encode()


class _ClientGone(Exception):
    """The client disconnected while its request waited: nothing to answer."""


class _Compiles(event.Listener):
    """numba compilations in this process ("numba:compile" events fire on a cache miss only): how many run now
    and how many have started. Ready means every kernel a request reaches is loaded (Engine.warm_up), so none
    should compile on a request's path; where one still does (a kind the warm-up missed, a cache emptied under
    a running server), a render that times out meanwhile answers 503 ``kernel_compiling`` with Retry-After,
    not "ask for a smaller image": the compile goes on, and the retry loads the kernel."""

    def __init__(self):
        self.running = self.started = 0
        self._lock = threading.Lock()

    def on_start(self, ev) -> None:
        with self._lock:
            self.running += 1
            self.started += 1

    def on_end(self, ev) -> None:
        with self._lock:
            self.running -= 1

    def during(self, started: int) -> bool:
        """Whether a kernel compiled since ``started`` (an earlier ``self.started``) or compiles now."""
        return bool(self.running) or self.started != started


_COMPILES = _Compiles()
event.register("numba:compile", _COMPILES)


# -- renders: a bounded pool whose slots are held by running renders ---------------------------------------


class RenderPool:
    """At most ``threads`` renders run at once, each under a CancelToken with the request's deadline.

    A slot is taken before a render is submitted and given back by the render
    thread when it ends, not when the request gives up, so abandoned renders
    still count until the library's next ``cancel.check()`` stops them. A
    request that times out or loses its client cancels its token; its result,
    if it still comes, is dropped by the caller (never cached). A running render
    holds one of glyphmask.parallel's core tokens: a lone big render fans out to
    every core, N renders at once on N cores each stay on their own thread.
    """

    def __init__(self, threads: int):
        self.threads = threads
        self._executor = ThreadPoolExecutor(max_workers=threads, thread_name_prefix="glyphmask-render")
        self._slots = _Slots(threads)
        self._lock = threading.Lock()
        self.running = 0  # renders executing now (what the slots count)
        self.cancelled = 0  # renders that ended by cancellation

    async def run(self, fn: Callable, deadline: float, receive=None):
        """``fn()`` in a render thread; TimeoutError at ``deadline`` (loop time), _ClientGone on disconnect."""
        loop = asyncio.get_running_loop()
        # A free slot is taken at once: wait_for makes a task and a loop turn (110-130 us a request, measured).
        if not self._slots.try_acquire():
            try:
                await asyncio.wait_for(self._slots.acquire(), max(0.0, deadline - loop.time()))
            except TimeoutError:
                raise TimeoutError from None
        token = CancelToken(time.monotonic() + max(0.0, deadline - loop.time()))
        fut = loop.create_future()

        def finish(result, error):
            if not fut.done():
                fut.set_exception(error) if error is not None else fut.set_result(result)

        def job():
            with self._lock:
                self.running += 1
            result = error = None
            try:
                with token, parallel.occupy():  # a busy core: kernel fan-outs of other renders take one fewer
                    result = fn()
            except BaseException as e:  # delivered to the awaiting request (if it still waits)
                error = e
                if isinstance(e, Cancelled):
                    with self._lock:
                        self.cancelled += 1
            finally:
                with self._lock:
                    self.running -= 1
                self._slots.release()  # by the thread, as it ends: the slot counts the running render
                try:
                    loop.call_soon_threadsafe(finish, result, error)
                except RuntimeError:  # the request's loop is gone (a test client's): nobody waits
                    pass

        try:
            self._executor.submit(job)
        except BaseException:
            self._slots.release()
            raise
        waits, gone = {fut}, None
        try:
            # The client is watched only once the render has run a while: a watcher is a task, and a task per
            # request costs as much as wait_for's; a client that left is noticed that much later.
            first = min(config.SERVICE_WATCH_AFTER_S, max(0.0, deadline - loop.time()))
            done, _ = await asyncio.wait(waits, timeout=first)
            if not done:
                if receive is not None:
                    gone = asyncio.ensure_future(_disconnected(receive))
                    waits.add(gone)
                done, _ = await asyncio.wait(
                    waits, timeout=max(0.0, deadline - loop.time()), return_when=asyncio.FIRST_COMPLETED
                )
        except BaseException:
            token.cancel()
            raise
        finally:
            if gone is not None:
                gone.cancel()
        if fut in done:
            if isinstance(fut.exception(), Cancelled):  # its own deadline stopped it: the request's timeout
                raise TimeoutError
            return fut.result()
        token.cancel()
        fut.add_done_callback(lambda f: f.exception())  # retrieved: no "never retrieved" warning
        if gone is not None and gone in done:
            raise _ClientGone
        raise TimeoutError


class _Slots:
    """A counting semaphore that any thread may release and any event loop may wait on."""

    def __init__(self, n: int):
        self.free = n
        self._lock = threading.Lock()
        self._waiters: collections.deque = collections.deque()

    def try_acquire(self) -> bool:
        """Take a slot if one is free and nobody waits for one."""
        with self._lock:
            if self.free > 0 and not self._waiters:
                self.free -= 1
                return True
            return False

    async def acquire(self) -> None:
        loop = asyncio.get_running_loop()
        with self._lock:
            if self.free > 0 and not self._waiters:
                self.free -= 1
                return
            fut = loop.create_future()
            self._waiters.append((loop, fut))
        try:
            await fut
        except BaseException:
            with self._lock:
                if (loop, fut) in self._waiters:
                    self._waiters.remove((loop, fut))
                    raise
            if fut.done() and not fut.cancelled():
                self.release()  # granted as we gave up: pass it on
            raise

    def release(self) -> None:
        with self._lock:
            while self._waiters:
                loop, fut = self._waiters.popleft()
                try:
                    loop.call_soon_threadsafe(self._grant, fut)
                    return
                except RuntimeError:  # that waiter's loop is closed
                    continue
            self.free += 1

    def _grant(self, fut) -> None:
        if fut.done():  # cancelled meanwhile: the slot goes to the next waiter
            self.release()
        else:
            fut.set_result(None)


async def _disconnected(receive) -> None:
    while True:
        msg = await receive()
        if msg["type"] == "http.disconnect":
            return


# -- the app -------------------------------------------------------------------------------------------


class GlyphmaskApp(FastAPI):
    """FastAPI plus the render endpoints, HEAD for every GET route, bounded metrics and no unhandled 500."""

    def __init__(self, settings: Settings, **kw):
        super().__init__(**kw)
        self.settings = settings
        self.metrics = Metrics(os.environ.get("GLYPHMASK_METRICS_DIR") or None, lambda: _gauges(self))
        self.engine: Engine | None = None
        self.pool = RenderPool(settings.threads)
        self.compiles = _COMPILES
        self._start_lock = threading.Lock()

    # -- start-up ----------------------------------------------------------------------------------------

    def start(self) -> Engine:
        """Load fonts and warm the kernels once (the lifespan calls it; a client without one too)."""
        with self._start_lock:
            if self.engine is None:
                t0 = time.perf_counter()
                engine = Engine(self.settings)
                engine.warm_up()
                _settle_gc()
                self.engine = engine
                log.info(
                    "glyphmask service ready: %d fonts, warm-up %.2fs",
                    len(engine.fonts.fonts),
                    time.perf_counter() - t0,
                )
            return self.engine

    async def get_engine(self) -> Engine:
        e = self.engine
        return e if e is not None else await asyncio.get_running_loop().run_in_executor(None, self.start)

    # -- ASGI entry --------------------------------------------------------------------------------------

    async def __call__(self, scope, receive, send) -> None:
        if scope["type"] != "http":
            return await super().__call__(scope, receive, send)
        t0 = time.perf_counter()
        state = {"status": 500, "started": False, "ended": False}
        head = scope["method"] == "HEAD"

        async def watch(msg):
            if msg["type"] == "http.response.start":
                state["status"], state["started"] = msg["status"], True
            elif msg["type"] == "http.response.body":
                if not msg.get("more_body", False):
                    state["ended"] = True
                if head:  # same headers as GET, no body
                    msg = {"type": "http.response.body", "body": b"", "more_body": msg.get("more_body", False)}
            await send(msg)

        path = scope["path"]
        route = path if path in RENDER_ROUTES else None
        try:
            if route is not None:
                await self._render_route(scope, receive, watch)
            else:
                if head:
                    scope = dict(scope, method="GET")  # every GET route answers HEAD; watch drops the body
                await super().__call__(scope, receive, watch)
                r = scope.get("route")
                route = getattr(r, "path", None) or "unmatched"
        except _ClientGone:
            state["status"] = 499  # nginx's "client closed request": counted, nothing sent
        except Exception:
            log.exception("unhandled error on %s %s", scope["method"], path)
            if state["started"]:
                if not state["ended"]:
                    raise  # a half-sent answer: the server must close this connection
            else:
                # Answered here and not re-raised, so the server keeps the connection for the next request.
                await _send(
                    watch,
                    500,
                    _json_body("internal_error", "internal error (logged on the server); please report it"),
                    {"content-type": "application/json"},
                )
        finally:
            self.metrics.observe(route or "unmatched", scope["method"], state["status"], time.perf_counter() - t0)

    # -- render endpoints --------------------------------------------------------------------------------

    async def _render_route(self, scope, receive, send) -> None:
        method, path = scope["method"], scope["path"]
        loop = asyncio.get_running_loop()
        compiles = self.compiles.started
        try:
            if method not in RENDER_ROUTES[path]:
                allow = ", ".join(RENDER_ROUTES[path])
                raise _HTTPError(
                    405,
                    "method_not_allowed",
                    f"{method} {path}: method not allowed; allowed: {allow}",
                    {"allow": allow},
                )
            engine = self.engine or await self.get_engine()
            deadline = loop.time() + self.settings.render_timeout  # waiting for a slot counts, start-up does not
            if path == "/v1/text":
                if method == "POST":
                    body = await self._body(scope, receive)
                    fields = parse_text_json(parse_json(body))
                else:
                    fields = parse_text_query(scope["query_string"])
                await self._text(engine, fields, scope, receive, send, deadline, get=method != "POST")
            else:
                body = await self._body(scope, receive)
                await self._scene(engine, body, scope, receive, send, deadline)
        except ServiceError as e:
            await _send(
                send,
                e.status,
                _json_body(e.code, e.detail),
                {"content-type": "application/json", **getattr(e, "headers", {})},
            )
        except TimeoutError:
            self.metrics.inc("glyphmask_render_timeouts_total")
            t = self.settings.render_timeout
            if self.compiles.during(compiles):
                code, retry = "kernel_compiling", "5"
                detail = (
                    f"render: took longer than the {t:g} s allowed while this server compiled a kernel (the first "
                    "request of its kind on an empty kernel cache; 'glyphmask warmup' compiles them ahead of "
                    "time); retry in a few seconds"
                )
            else:
                code, retry = "render_timeout", "1"
                detail = f"render: took longer than the {t:g} s allowed; ask for a smaller image or fewer items"
            await _send(send, 503, _json_body(code, detail), {"content-type": "application/json", "retry-after": retry})

    async def _body(self, scope, receive) -> bytes:
        limit = self.settings.max_body_bytes
        for k, v in scope.get("headers", ()):
            if k == b"content-length" and (not v.isdigit() or int(v) > limit):
                raise _HTTPError(
                    413, "body_too_large", f"body: {v.decode('latin-1')[:20]} bytes; at most {limit} are accepted"
                )
        chunks, seen = [], 0
        loop = asyncio.get_running_loop()
        end = loop.time() + self.settings.body_timeout
        while True:
            try:
                msg = await asyncio.wait_for(receive(), max(0.0, end - loop.time()))
            except TimeoutError:
                raise _HTTPError(
                    408, "request_timeout", f"body: not received within {self.settings.body_timeout:g} s"
                ) from None
            if msg["type"] == "http.disconnect":
                raise _ClientGone
            chunk = msg.get("body", b"")
            seen += len(chunk)
            if seen > limit:
                raise _HTTPError(413, "body_too_large", f"body: more than {limit} bytes; at most {limit} are accepted")
            chunks.append(chunk)
            if not msg.get("more_body", False):
                return b"".join(chunks)

    async def _work(self, fn, deadline, receive, inline: bool):
        """Run ``fn`` on the loop when it is known to be cheap, else in the render pool."""
        if inline:
            return fn()
        return await self.pool.run(fn, deadline, receive)

    async def _text(self, engine: Engine, fields: dict, scope, receive, send, deadline, get: bool) -> None:
        p = engine.prepare_text(fields)
        etag = p.etag
        headers = {"etag": etag, "cache-control": IMMUTABLE if get else "no-store"}
        if get and _matches(_header(scope, b"if-none-match"), etag):
            self.metrics.inc("glyphmask_not_modified_total")
            return await _send(send, 304, b"", headers)
        body = engine.results.get(etag)  # HEAD renders as GET does: its answer is GET's (a 422 or 503 included)
        cached = body is not None
        if not cached:
            inline = p.variations is None and p.work <= self.settings.inline_work
            body = await self._work(lambda: engine.render_text(p), deadline, receive, inline)
            engine.results.put(etag, body)  # only an answered render reaches here: abandoned ones are dropped
            self.metrics.inc("glyphmask_renders_total")
        await _send(
            send,
            200,
            body,
            {
                **headers,
                "content-type": MEDIA_TYPES[p.fmt],
                "x-glyphmask-cache": "hit" if cached else "miss",
                "x-glyphmask-origin": body.origin_header(),
            },
        )

    async def _scene(self, engine: Engine, body: bytes, scope, receive, send, deadline) -> None:
        fmt = _query_format(scope["query_string"])
        big = len(body) > self.settings.offload_bytes
        etag = (
            await self.pool.run(lambda: engine.scene_etag(body, fmt), deadline, receive)
            if big
            else engine.scene_etag(body, fmt)
        )
        headers = {"etag": etag, "cache-control": "no-store", "content-type": MEDIA_TYPES[fmt]}
        out = engine.results.get(etag)
        if out is not None:
            return await _send(send, 200, out, {**headers, "x-glyphmask-cache": "hit"})
        # Parse, validate and render in one trip off the loop, whatever the body's size: a small body can
        # still hold text items whose layout takes milliseconds.
        out = await self.pool.run(
            lambda: engine.render_scene(engine.load_scene(parse_json(body)), fmt), deadline, receive
        )
        engine.results.put(etag, out)
        self.metrics.inc("glyphmask_renders_total")
        await _send(send, 200, out, {**headers, "x-glyphmask-cache": "miss"})


class _HTTPError(ServiceError):
    def __init__(self, status, code, detail, headers=None):
        super().__init__(status, code, detail)
        self.headers = headers or {}


def _header(scope, name: bytes) -> str | None:
    for k, v in scope.get("headers", ()):
        if k == name:
            return v.decode("latin-1")
    return None


def _matches(if_none_match: str | None, etag: str) -> bool:
    if not if_none_match:
        return False
    return any(t.strip().removeprefix("W/") in (etag, "*") for t in if_none_match.split(","))


def _query_format(qs: bytes) -> str:
    import urllib.parse

    fmt = "png"
    for k, v in urllib.parse.parse_qsl(qs.decode("latin-1"), keep_blank_values=True):
        if k != "format":
            raise ServiceError(422, "invalid_field", f"{k[:40]}: unknown query parameter; allowed: format")
        fmt = v
    if fmt not in MEDIA_TYPES:
        raise ServiceError(422, "invalid_field", f"format: got {fmt[:40]!r}, expected 'png' or 'webp'")
    return fmt


async def _send(send, status: int, body: bytes, headers: dict) -> None:
    """One complete answer (of a HEAD, __call__'s watch drops the body and keeps its Content-Length)."""
    raw = [(k.encode("latin-1"), v.encode("latin-1")) for k, v in headers.items()]
    raw.append((b"content-length", str(len(body)).encode()))
    await send({"type": "http.response.start", "status": status, "headers": raw})
    await send({"type": "http.response.body", "body": body})


# -- OpenAPI: the render endpoints, described from the engine's field table -------------------------------


def _field_schema(f) -> dict:
    base = {
        "str": {"type": "string"},
        "number": {"type": "number"},
        "int": {"type": "integer"},
        "bool": {"type": "boolean"},
        "pairs": {"type": "string"},
    }
    schema: dict[str, Any]
    if f.kind == "choice":
        schema = {"enum": list(f.choices), "type": "integer" if isinstance(f.choices[0], int) else "string"}
    else:
        schema = dict(base[f.kind])
    if f.default is not None:
        schema["default"] = f.default
    if f.name == "text":
        schema["minLength"] = 0
    return schema


def _error(description: str) -> dict:
    return {"description": description, "content": {"application/json": {"schema": _ERROR_SCHEMA}}}


#: Every error answer's body; ``error`` is a stable code, ``detail`` names the field, the value and what is allowed.
_ERROR_SCHEMA = {
    "type": "object",
    "required": ["error", "detail"],
    "properties": {"error": {"type": "string"}, "detail": {"type": "string"}},
    "example": {"error": "invalid_field", "detail": "size: got -3, expected a number in 0.1..2048"},
}


def _render_paths() -> dict:
    from glyphmask.scene.schema import SCENE_SCHEMA

    image = {
        "200": {"description": "the image", "content": {"image/png": {}, "image/webp": {}}},
        "405": _error(
            "method_not_allowed: the route does not answer this method (the Allow header lists those it does)"
        ),
        "422": _error("invalid_field (a field's value, named in detail) or invalid_json (a POST body)"),
        "503": _error(
            "render_timeout: the render took longer than allowed (Retry-After); starting: fonts and kernels are loading"
        ),
    }
    posted = {**image, "413": _error("body_too_large: the body exceeds the service's limit")}
    params = [
        {
            "name": f.name,
            "in": "query",
            "required": f.name == "text",
            "description": f.description,
            "schema": _field_schema(f),
        }
        for f in TEXT_FIELDS
    ]
    props = {f.name: {**_field_schema(f), "description": f.description} for f in TEXT_FIELDS}
    for name in ("features", "variations"):
        props[name] = {"anyOf": [{"type": "string"}, {"type": "object"}], "description": props[name]["description"]}
    text_body = {"type": "object", "properties": props, "required": ["text"], "additionalProperties": False}
    text_answers = {**image, "404": _error("unknown_font: the font is not served (see GET /v1/fonts)")}
    return {
        "/v1/text": {
            "get": {
                "summary": "Render text (cacheable URL)",
                "operationId": "get_text",
                "parameters": params,
                "responses": {**text_answers, "304": {"description": "not modified (If-None-Match)"}},
            },
            "post": {
                "summary": "Render text (JSON body)",
                "operationId": "post_text",
                "requestBody": {"required": True, "content": {"application/json": {"schema": text_body}}},
                "responses": {**posted, **text_answers},
            },
        },
        "/v1/scene": {
            "post": {
                "summary": "Render a scene (triangles, meshes, lines, paths, text)",
                "operationId": "post_scene",
                "parameters": [
                    {
                        "name": "format",
                        "in": "query",
                        "required": False,
                        "schema": {"enum": ["png", "webp"], "type": "string", "default": "png"},
                    }
                ],
                "requestBody": {"required": True, "content": {"application/json": {"schema": SCENE_SCHEMA}}},
                "responses": posted,
            }
        },
    }


def _playground() -> str:
    return resources.files(__package__).joinpath("playground.html").read_text(encoding="utf-8")


def create_app(settings: Settings | None = None) -> GlyphmaskApp:
    """The service for ``settings`` (default: Settings.from_env()); fonts load and kernels warm at start-up."""
    from contextlib import asynccontextmanager

    settings = Settings.from_env() if settings is None else settings

    @asynccontextmanager
    async def lifespan(a):
        await asyncio.get_running_loop().run_in_executor(None, a.start)
        yield  # the render pool outlives a lifespan: idle threads end with the process

    app = GlyphmaskApp(
        settings,
        title="glyphmask",
        version=glyphmask.__version__,
        lifespan=lifespan,
        docs_url=None,
        redoc_url=None,  # the stock docs pages load assets from a CDN
        description="Text and scene rendering over coverage bitmasks.",
    )
    app.state.settings, app.state.metrics = settings, app.metrics

    def openapi() -> dict:
        if app.openapi_schema is None:
            schema = FastAPI.openapi(app)
            schema["paths"] = {**_render_paths(), **schema.get("paths", {})}
            app.openapi_schema = schema
        return app.openapi_schema

    app.openapi = openapi  # type: ignore[method-assign]

    @app.exception_handler(ServiceError)
    async def _service_error(request: Request, exc: ServiceError):
        return JSONResponse({"error": exc.code, "detail": exc.detail}, status_code=exc.status)

    @app.exception_handler(RequestValidationError)
    async def _invalid(request: Request, exc: RequestValidationError):
        return JSONResponse(
            {
                "error": "invalid_field",
                "detail": "; ".join(
                    f"{'.'.join(str(p) for p in e.get('loc', ()) if p != 'query')}: {e.get('msg')}"
                    for e in exc.errors()[:10]
                ),
            },
            status_code=422,
        )

    @app.exception_handler(StarletteHTTPException)
    async def _http_error(request: Request, exc: StarletteHTTPException):
        detail = exc.detail if isinstance(exc.detail, str) else str(exc.detail)
        if exc.status_code == 404 and detail == "Not Found":
            detail = f"{request.url.path}: no such endpoint; see /openapi.json"
        elif exc.status_code == 405:
            allow = (getattr(exc, "headers", None) or {}).get("Allow", "")
            detail = f"{request.method} {request.url.path}: method not allowed; allowed: {allow}"
        return JSONResponse(
            {"error": _CODES.get(exc.status_code, "error"), "detail": detail},
            status_code=exc.status_code,
            headers=getattr(exc, "headers", None),
        )

    @app.get("/v1/fonts", summary="Fonts served")
    async def fonts() -> dict:
        eng = await app.get_engine()
        return {"default": eng.fonts.default.name, "fonts": [f.describe() for f in eng.fonts.fonts]}

    @app.get("/healthz", summary="Liveness and readiness")
    async def healthz() -> dict:
        eng = app.engine
        if eng is None:
            raise ServiceError(503, "starting", "the service is loading fonts and compiling kernels")
        return {"status": "ok", "version": glyphmask.__version__, "fonts": len(eng.fonts.fonts)}

    @app.get("/metrics", summary="Prometheus metrics", response_class=PlainTextResponse)
    async def metrics_text() -> PlainTextResponse:
        return PlainTextResponse(app.metrics.render_all(), media_type="text/plain; version=0.0.4; charset=utf-8")

    @app.get("/", summary="Playground", response_class=HTMLResponse, include_in_schema=False)
    async def playground() -> HTMLResponse:
        return HTMLResponse(_playground())

    add_docs(app)  # GET /docs, self-contained (FastAPI's loads Swagger UI from a CDN)
    return app


#: The process's garbage-collector pauses (one callback for every app of the process).
_GC_PAUSES = GcPauses()


def _settle_gc() -> None:
    """After the warm-up: what it leaves alive out of the collector's view, so that no collection walks it
    again (a full one walked ~700,000 objects, 27-164 ms under load, stalling every request), and the
    thresholds measured for serving (config.SERVICE_GC_THRESHOLDS); pauses counted from here on."""
    gc.collect()
    gc.freeze()
    gc.set_threshold(*config.SERVICE_GC_THRESHOLDS)
    _GC_PAUSES.install()


def _gauges(app: GlyphmaskApp) -> dict[str, Any]:
    """Point-in-time values: every cache of the process, the budget they share, renders running, gc pauses."""
    values: dict[str, Any] = {
        **_GC_PAUSES.values(),
        "glyphmask_renders_running": (
            "gauge",
            "Renders executing now (what the render limit counts).",
            app.pool.running,
        ),
        "glyphmask_renders_cancelled_total": ("counter", "Renders stopped by their cancel token.", app.pool.cancelled),
        "glyphmask_cache_memory_budget_bytes": (
            "gauge",
            "The one byte budget all caches share.",
            app.settings.cache_memory_bytes,
        ),
    }
    eng = app.engine
    if eng is None:
        return values
    rows = eng.cache_stats()
    for metric, col, kind, help_ in (
        ("hits_total", 1, "counter", "Lookups answered from the cache."),
        ("misses_total", 2, "counter", "Lookups that missed."),
        ("evictions_total", 3, "counter", "Entries evicted."),
        ("entries", 4, "gauge", "Entries held."),
        ("bytes", 5, "gauge", "Bytes held (estimated when stored)."),
        ("max_bytes", 6, "gauge", "Byte bound."),
    ):
        values[f"glyphmask_cache_{metric}"] = (kind, help_, {("cache", r[0]): r[col] for r in rows})
    values["glyphmask_cache_memory_bytes"] = ("gauge", "Bytes held by all caches together.", sum(r[5] for r in rows))
    # The two caches every dashboard asks for, under their long-standing names.
    for name, key in (("glyph", "service.glyphs"), ("result", "service.results")):
        row = next(r for r in rows if r[0] == key)
        for metric, col, kind in (
            ("hits_total", 1, "counter"),
            ("misses_total", 2, "counter"),
            ("evictions_total", 3, "counter"),
            ("entries", 4, "gauge"),
            ("bytes", 5, "gauge"),
        ):
            values[f"glyphmask_{name}_cache_{metric}"] = (kind, f"{name} cache {metric}.", row[col])
    return values


app = create_app()

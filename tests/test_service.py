"""The HTTP service through TestClient: every endpoint, limit, error code and body shape, caching, metrics, fuzzing."""

from __future__ import annotations

import html
import io
import os
import re

import numpy as np
import pytest

fastapi = pytest.importorskip("fastapi", reason="the service extra (fastapi, uvicorn, httpx2) is not installed")

from fastapi.testclient import TestClient  # noqa: E402
from PIL import Image as PILImage  # noqa: E402

import glyphmask  # noqa: E402
from glyphmask.scene.items import ITEM_TYPES  # noqa: E402
from glyphmask.service import engine as engine_module  # noqa: E402
from glyphmask.service.app import create_app  # noqa: E402
from glyphmask.service.settings import Settings  # noqa: E402

__all__: list[str] = []

PNG = b"\x89PNG\r\n\x1a\n"
TRI = {
    "width": 16,
    "height": 16,
    "background": "#fff",
    "items": [{"type": "triangle", "points": [[0, 0], [16, 0], [0, 16]], "color": "#f00"}],
}


@pytest.fixture(scope="module")
def client():
    with TestClient(create_app(Settings())) as c:
        yield c


@pytest.fixture(scope="module")
def tight():
    """An app with small limits: the limits are settings, not constants."""
    s = Settings(
        max_text_chars=20,
        min_size=4,
        max_size=64,
        max_side=200,
        max_pixels=10_000,
        max_scene_items=3,
        max_body_bytes=2_000,
        result_cache_bytes=4_000,
    )
    with TestClient(create_app(s)) as c:
        yield c


def error(r, status: int, code: str) -> str:
    """Assert the error shape and return its detail."""
    assert r.status_code == status, (r.status_code, r.text)
    assert r.headers["content-type"].startswith("application/json")
    body = r.json()
    assert set(body) == {"error", "detail"} and body["error"] == code, body
    assert isinstance(body["detail"], str) and body["detail"]
    assert "Traceback" not in r.text and 'File "' not in r.text
    return body["detail"]


def decode(r) -> PILImage.Image:
    """The image of a response, as RGBA (PNGs are palette or truecolour by content: the pixels are the same)."""
    return PILImage.open(io.BytesIO(r.content)).convert("RGBA")


def metric(client, name: str, **labels) -> float:
    text = client.get("/metrics").text
    want = "{" + ",".join(f'{k}="{v}"' for k, v in labels.items()) + "}" if labels else ""
    for line in text.splitlines():
        if line.startswith(name + want + " "):
            return float(line.rsplit(" ", 1)[1])
    return 0.0


# -- endpoints -------------------------------------------------------------------------


def test_healthz(client):
    r = client.get("/healthz")
    assert r.status_code == 200
    assert r.json() == {"status": "ok", "version": glyphmask.__version__, "fonts": len(glyphmask.list_fonts())}


def test_fonts_listing(client):
    body = client.get("/v1/fonts").json()
    names = [f["name"] for f in body["fonts"]]
    assert names == [i.name for i in glyphmask.list_fonts()]
    assert body["default"] == "DejaVuSans"
    inter = next(f for f in body["fonts"] if f["name"] == "InterVariable")
    assert inter["family"] == "Inter" and inter["num_glyphs"] > 1000
    assert inter["axes"] == [{"tag": "wght", "name": "Weight", "min": 100.0, "default": 400.0, "max": 900.0}]
    dejavu = next(f for f in body["fonts"] if f["name"] == "DejaVuSans")
    assert dejavu["axes"] == [] and dejavu["family"] == "DejaVu Sans"
    assert "path" not in inter and "/" not in str(body)  # no server paths leak


def test_get_text_png_matches_the_library(client):
    r = client.get(
        "/v1/text", params={"text": "Hello", "size": 24, "color": "#1a1a1a", "background": "#ffffff", "padding": 2}
    )
    assert r.status_code == 200 and r.headers["content-type"] == "image/png" and r.content[:8] == PNG
    lib = glyphmask.render_text(
        "Hello",
        "DejaVuSans",
        24,
        color="#1a1a1a",
        background="#ffffff",
        padding=2,
        fallback=[f.path for f in glyphmask.list_fonts() if f.name != "DejaVuSans"],
    )
    img = decode(r)
    assert img.size == (lib.width, lib.height)
    assert (np.asarray(img) == lib.array).all()


def test_get_text_webp(client):
    r = client.get("/v1/text", params={"text": "Hi", "format": "webp"})
    assert r.status_code == 200 and r.headers["content-type"] == "image/webp"
    assert r.content[:4] == b"RIFF" and r.content[8:12] == b"WEBP"
    png = decode(client.get("/v1/text", params={"text": "Hi"}))
    assert (np.asarray(decode(r).convert("RGBA")) == np.asarray(png)).all()  # lossless


def test_post_text_equals_get(client):
    q = {"text": "Post me", "size": 20, "features": "liga=0", "align": "center", "max_width": 40}
    g = client.get("/v1/text", params=q)
    p = client.post("/v1/text", json={**q, "features": {"liga": False}})
    assert p.status_code == 200 and p.content == g.content
    assert p.headers["etag"] == g.headers["etag"]
    assert p.headers["cache-control"] == "no-store"


def test_text_options_reach_the_renderer(client):
    base = client.get("/v1/text", params={"text": "Wg", "size": 30}).content
    for extra in (
        {"font": "Inter"},
        {"font": "inter variable"},
        {"font": "InterVariable", "variations": "wght=800"},
        {"font": "InterVariable", "variations": "Bold"},
        {"samples": 64},
        {"gamma": 2.2},
        {"letter_spacing": 3},
        {"color": "#f00"},
        {"linear": True, "background": "#000"},
        {"width": 80, "height": 40},
        {"text": "W\ng"},
        {"text": "W\ng", "line_height": 2},
    ):
        r = client.get("/v1/text", params={"text": "Wg", "size": 30, **extra})
        assert r.status_code == 200, (extra, r.text)
        assert r.content != base, extra
    for extra in ({"direction": "rtl"}, {"language": "tr"}, {"features": "kern=0,liga"}, {"align": "right"}):
        r = client.get("/v1/text", params={"text": "Wg", "size": 30, **extra})
        assert r.status_code == 200, (extra, r.text)
    assert decode(client.get("/v1/text", params={"text": "x", "width": 80, "height": 40})).size == (80, 40)


def test_fallback_fonts_fill_missing_glyphs(client):
    # DejaVu Sans has no Devanagari; the served Noto Sans Devanagari supplies it (no tofu boxes).
    r = client.get("/v1/text", params={"text": "नमस्ते", "size": 24})
    assert r.status_code == 200
    tofu = glyphmask.render_text("नमस्ते", "DejaVuSans", 24, fallback=None)
    assert decode(r).size != (tofu.width, tofu.height) or r.content != tofu.encode("png")
    # fallback=false: this request without the chain, the library's fallback=None pixels, its own ETag.
    off = client.get("/v1/text", params={"text": "नमस्ते", "size": 24, "fallback": "false"})
    assert off.status_code == 200 and (np.asarray(decode(off)) == tofu.array).all()
    assert off.headers["etag"] != r.headers["etag"]
    bad = client.get("/v1/text", params={"text": "a", "fallback": "maybe"})
    assert bad.status_code == 422 and "fallback: got 'maybe', expected true or false" in bad.json()["detail"]


def test_scene(client):
    r = client.post("/v1/scene", json=TRI)
    assert r.status_code == 200 and r.content[:8] == PNG
    img = decode(r)
    assert img.size == (16, 16) and img.getpixel((1, 1)) == (255, 0, 0, 255) and img.getpixel((15, 15)) == (255,) * 4
    lib = glyphmask.scene.render_scene(TRI)
    assert (np.asarray(img) == lib.array).all()
    w = client.post("/v1/scene?format=webp", json=TRI)
    assert w.status_code == 200 and w.headers["content-type"] == "image/webp"
    again = client.post("/v1/scene", json=TRI)
    assert again.content == r.content and again.headers["x-glyphmask-cache"] == "hit"


def test_scene_every_item_type(client):
    scene = {
        "width": 32,
        "height": 32,
        "samples": 64,
        "compositing": "samples",
        "edge_masks": "exact",
        "_note": "x",
        "items": [
            {"type": "mesh", "vertices": [[0, 0], [8, 0], [0, 8]], "triangles": [[0, 1, 2]]},
            {"type": "line", "from": [0, 20], "to": [30, 20], "width": 2, "cap": "round"},
            {"type": "polyline", "points": [[2, 2], [20, 10], [4, 28]], "width": 1.5, "join": "bevel"},
            {"type": "path", "d": "M 10 10 H 30 V 30 Z", "fill_rule": "evenodd", "color": "#00f8"},
        ],
    }
    assert client.post("/v1/scene", json=scene).status_code == 200


def test_scene_text_items(client):
    scene = {
        "width": 80,
        "height": 30,
        "background": "#fff",
        "items": [{"type": "text", "text": "Hi", "font": "dejavu sans", "size": 20, "at": [4, 22]}],
    }
    r = client.post("/v1/scene", json=scene)
    if r.status_code == 422 and "type" in r.json()["detail"]:
        pytest.skip("this build's scene format has no text items yet")
    assert r.status_code == 200, r.text
    lib = glyphmask.scene.render_scene(dict(scene, items=[dict(scene["items"][0], font="DejaVuSans")]))
    assert (np.asarray(decode(r)) == lib.array).all()
    bad = dict(scene, items=[dict(scene["items"][0], font="Nope")])
    assert "available" in error(client.post("/v1/scene", json=bad), 404, "unknown_font")


def test_playground(client):
    r = client.get("/")
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/html")
    assert "/v1/text?" in r.text and "/v1/fonts" in r.text and "<textarea" in r.text
    assert not re.search(r"""(src|href)=["']?(https?:)?//""", r.text)  # nothing from a CDN
    assert "@import" not in r.text


def test_openapi_and_no_cdn_docs(client):
    spec = client.get("/openapi.json").json()
    assert {"/v1/text", "/v1/scene", "/v1/fonts", "/healthz", "/metrics"} <= set(spec["paths"])
    docs = client.get("/docs")  # glyphmask/service/docs.py: generated from the spec, self-contained
    assert docs.status_code == 200 and all(p in docs.text for p in spec["paths"]) and "max_width" in docs.text
    assert not re.search(r"""(src|href)=["']?(https?:)?//""", docs.text) and "<script" not in docs.text
    # The scene body: every item type with its fields, an example, defaults in JSON spelling; errors listed.
    items = spec["paths"]["/v1/scene"]["post"]["requestBody"]["content"]["application/json"]["schema"]
    assert set(items["properties"]["items"]["items"]["discriminator"]["mapping"]) == set(ITEM_TYPES)
    assert all(f"<code>{kind}</code></h3>" in docs.text for kind in ITEM_TYPES)
    page = html.unescape(docs.text)
    assert "False" not in page and "'left'" not in page and '"left"' in page
    text_get = spec["paths"]["/v1/text"]["get"]["responses"]
    assert {"304", "404", "422", "503"} <= set(text_get)


# -- caching -------------------------------------------------------------------------


def test_etag_and_304(client):
    q = {"text": "cache me", "size": 18}
    r = client.get("/v1/text", params=q)
    etag = r.headers["etag"]
    assert re.fullmatch(r'"[0-9a-f]{32}"', etag)
    assert r.headers["cache-control"] == "public, max-age=31536000, immutable"
    for inm in (etag, f"W/{etag}", f'"other", {etag}', "*"):
        nm = client.get("/v1/text", params=q, headers={"If-None-Match": inm})
        assert nm.status_code == 304 and nm.content == b"" and nm.headers["etag"] == etag, inm
    assert client.get("/v1/text", params=q, headers={"If-None-Match": '"stale"'}).status_code == 200


def test_etag_is_a_function_of_normalised_parameters(client):
    def etag(**q):
        return client.get("/v1/text", params={"text": "e", **q}).headers["etag"]

    assert etag() == etag(color="#000") == etag(color="#000000ff") == etag(size=16.0, font="dejavu sans")
    assert etag(font="DejaVuSans") == etag(font="DejaVu Sans")
    assert (
        len({etag(), etag(size=17), etag(color="#111"), etag(format="webp"), etag(samples=64), etag(font="Cantarell")})
        == 6
    )
    # NFC normalisation: a precomposed and a decomposed é are one request.
    assert etag(text="caf\u00e9") == etag(text="cafe\u0301")


def test_etag_depends_on_version_and_font_file(monkeypatch):
    a = engine_module._etag("text", {"k": 1})
    monkeypatch.setattr(glyphmask, "__version__", "9.9.9")
    assert engine_module._etag("text", {"k": 1}) != a


def test_result_cache_hits(client):
    q = {"text": "result cache", "size": 21}
    first = client.get("/v1/text", params=q)
    hits = metric(client, "glyphmask_result_cache_hits_total")
    second = client.get("/v1/text", params=q)
    assert first.headers["x-glyphmask-cache"] == "miss" and second.headers["x-glyphmask-cache"] == "hit"
    assert second.content == first.content
    assert metric(client, "glyphmask_result_cache_hits_total") == hits + 1


def test_result_cache_is_bounded_by_bytes(tight):
    for k in range(30):
        assert tight.get("/v1/text", params={"text": f"t{k}", "size": 40}).status_code == 200
    assert 0 < metric(tight, "glyphmask_result_cache_bytes") <= 4_000
    assert metric(tight, "glyphmask_result_cache_evictions_total") > 0


# -- limits -----------------------------------------------------------------------------


def test_default_limits(client):
    assert "at most 10000" in error(client.get("/v1/text", params={"text": "x" * 10_001}), 422, "invalid_field")
    assert client.post("/v1/text", json={"text": "x " * 5_000, "size": 1, "max_width": 1000}).status_code == 200
    for size in (0.5, 1025, -3):
        assert error(client.get("/v1/text", params={"text": "a", "size": size}), 422, "invalid_field").startswith(
            "size"
        )
    for size in (1, 1024):
        assert client.get("/v1/text", params={"text": "i", "size": size}).status_code == 200
    assert error(client.get("/v1/text", params={"text": "a", "width": 4097}), 422, "invalid_field").startswith("width")
    assert error(client.get("/v1/text", params={"text": "a", "height": 4097}), 422, "invalid_field").startswith(
        "height"
    )
    d = error(client.get("/v1/text", params={"text": "a", "width": 4096, "height": 4097}), 422, "invalid_field")
    assert d.startswith("height")
    # The ink box too: a 1024 px line of 60 characters is far wider than 4096 px; refused before rendering.
    d = error(client.get("/v1/text", params={"text": "M" * 60, "size": 1024}), 422, "invalid_field")
    assert "4096" in d
    big = dict(TRI, width=4097)
    assert error(client.post("/v1/scene", json=big), 422, "invalid_field").startswith("width x height")
    assert error(client.post("/v1/scene", json=dict(TRI, width=4096, height=4097)), 422, "invalid_field")
    many = dict(TRI, items=TRI["items"] * 100_001)
    assert "at most 100000" in error(client.post("/v1/scene", json=many), 422, "invalid_field")
    body = b'{"width": 4, "height": 4, "items": [' + b" " * (8 * 1024 * 1024) + b"]}"
    assert "8388608" in error(
        client.post("/v1/scene", content=body, headers={"content-type": "application/json"}), 413, "body_too_large"
    )


def test_configured_limits(tight):
    assert "at most 20" in error(tight.get("/v1/text", params={"text": "x" * 21}), 422, "invalid_field")
    assert tight.get("/v1/text", params={"text": "x" * 20, "size": 8}).status_code == 200
    assert "4..64" in error(tight.get("/v1/text", params={"text": "a", "size": 3}), 422, "invalid_field")
    assert "4..64" in error(tight.get("/v1/text", params={"text": "a", "size": 65}), 422, "invalid_field")
    assert "1..200" in error(tight.get("/v1/text", params={"text": "a", "width": 201}), 422, "invalid_field")
    d = error(tight.get("/v1/text", params={"text": "a", "width": 200, "height": 60}), 422, "invalid_field")
    assert "10000" in d
    d = error(tight.get("/v1/text", params={"text": "mmmmmmmmmmmmmmmmmm", "size": 64}), 422, "invalid_field")
    assert "at most 200 px per side" in d
    assert tight.post("/v1/scene", json=dict(TRI, items=TRI["items"] * 3)).status_code == 200
    assert "at most 3" in error(tight.post("/v1/scene", json=dict(TRI, items=TRI["items"] * 4)), 422, "invalid_field")
    assert error(tight.post("/v1/scene", json=dict(TRI, width=101, height=100)), 422, "invalid_field")
    pad = {"width": 4, "height": 4, "_pad": "x" * 2_000}
    error(tight.post("/v1/scene", json=pad), 413, "body_too_large")

    def chunks():  # no Content-Length: counted as it streams in
        for _ in range(10):
            yield b" " * 500

    error(
        tight.post("/v1/scene", content=chunks(), headers={"content-type": "application/json"}), 413, "body_too_large"
    )


def test_render_timeout_is_503():
    with TestClient(create_app(Settings(render_timeout=1e-6))) as c:
        d = error(c.get("/v1/text", params={"text": "slow"}), 503, "render_timeout")
        assert "1e-06 s" in d
        error(c.post("/v1/scene", json=TRI), 503, "render_timeout")
        assert metric(c, "glyphmask_render_timeouts_total") == 2
        assert c.get("/healthz").status_code == 200  # the loop was never blocked


def test_render_timeout_while_a_kernel_compiles_says_so(monkeypatch):
    # A render that reaches a kernel not compiled yet (a new one here, its compile stretched past the render
    # timeout by a sleeping compile listener) answers 503 kernel_compiling with a Retry-After, not "ask for a
    # smaller image"; once the compile has ended the same request renders.
    import time

    import numba
    from numba.core import event

    @numba.njit(cache=False)
    def fresh(x):
        return x + 1

    class Slow(event.Listener):
        def on_start(self, ev):
            time.sleep(2.5)

        def on_end(self, ev):
            pass

    with TestClient(create_app(Settings(render_timeout=1.0))) as c:
        render = engine_module.Engine.render_text
        monkeypatch.setattr(engine_module.Engine, "render_text", lambda self, p: (fresh(1), render(self, p))[1])
        slow = Slow()
        event.register("numba:compile", slow)
        try:
            r = c.get("/v1/text", params={"text": "first of its kind"})
        finally:
            event.unregister("numba:compile", slow)
        d = error(r, 503, "kernel_compiling")
        assert r.headers["retry-after"] == "5" and "compiled a kernel" in d and "glyphmask warmup" in d
        while c.app.compiles.running:
            time.sleep(0.05)
        assert c.get("/v1/text", params={"text": "first of its kind"}).status_code == 200


# -- bad input ----------------------------------------------------------------------------

BAD_TEXT = [
    ({}, "text"),
    ({"text": "a", "size": "big"}, "size"),
    ({"text": "a", "size": "nan"}, "size"),
    ({"text": "a", "size": "inf"}, "size"),
    ({"text": "a", "color": "reddish"}, "color"),
    ({"text": "a", "background": "#12"}, "background"),
    ({"text": "a", "width": 0}, "width"),
    ({"text": "a", "width": "1.5"}, "width"),
    ({"text": "a", "padding": -1}, "padding"),
    ({"text": "a", "max_width": 0}, "max_width"),
    ({"text": "a", "align": "middle"}, "align"),
    ({"text": "a", "line_height": 0}, "line_height"),
    ({"text": "a", "letter_spacing": 1e9}, "letter_spacing"),
    ({"text": "a", "features": "toolongtag=1"}, "features"),
    ({"text": "a", "features": "liga=x"}, "features"),
    ({"text": "a", "direction": "ttb"}, "direction"),
    ({"text": "a", "language": "not a tag!"}, "language"),
    ({"text": "a", "samples": 32}, "samples"),
    ({"text": "a", "gamma": 0}, "gamma"),
    ({"text": "a", "format": "gif"}, "format"),
    ({"text": "a", "variations": "wght=5000", "font": "InterVariable"}, "variations"),
    ({"text": "a", "variations": "wght=700"}, "variations"),  # DejaVu Sans has no axes
    ({"text": "a", "variations": "Extra Wobbly", "font": "InterVariable"}, "variations"),
    ({"text": "a", "colour": "#000"}, "colour"),
]


@pytest.mark.parametrize("params,field", BAD_TEXT, ids=[f for _, f in BAD_TEXT])
def test_invalid_text_fields_are_422(client, params, field):
    d = error(client.get("/v1/text", params=params), 422, "invalid_field")
    assert d.startswith(field), d


def test_vertical_text_is_refused_saying_so(client):
    want = "direction: got 'ttb', expected one of 'ltr', 'rtl' (vertical text is not supported)"
    assert error(client.get("/v1/text", params={"text": "a", "direction": "ttb"}), 422, "invalid_field") == want
    assert error(client.post("/v1/text", json={"text": "a", "direction": "ttb"}), 422, "invalid_field") == want
    spec = client.get("/openapi.json").json()
    (param,) = [p for p in spec["paths"]["/v1/text"]["get"]["parameters"] if p["name"] == "direction"]
    assert param["schema"]["enum"] == ["ltr", "rtl"] and "vertical text is not supported" in param["description"]
    assert client.get("/v1/text", params={"text": "a", "direction": "rtl"}).status_code == 200


def test_invalid_post_bodies(client):
    error(client.post("/v1/text", json={"text": 5}), 422, "invalid_field")
    error(client.post("/v1/text", json={"text": "a", "features": {"liga": 1.5}}), 422, "invalid_field")
    error(client.post("/v1/text", json=["text"]), 422, "invalid_field")
    for raw in (b"{bad", b"\xff\xfe", b""):
        r = client.post("/v1/text", content=raw, headers={"content-type": "application/json"})
        assert r.status_code == 422 and r.json()["error"] in ("invalid_json", "invalid_field"), r.text
    assert error(
        client.post("/v1/scene", content=b"{", headers={"content-type": "application/json"}), 422, "invalid_json"
    ).startswith("body")


BAD_SCENES = [
    ({"height": 4}, "width"),
    ({"width": 4, "height": 4, "samples": 8}, "samples"),
    ({"width": 4, "height": 4, "compositing": "multiply"}, "compositing"),
    ({"width": 4, "height": 4, "items": [{"type": "blob"}]}, "items[0].type"),
    (
        {"width": 4, "height": 4, "items": [{"type": "triangle", "points": [[0, 0], [1, 0], [1, "NaN"]]}]},
        "items[0].points",
    ),
    ({"width": 4, "height": 4, "items": [{}, {"type": "line", "from": [0, 0], "to": [1, 1], "width": -1}]}, "items[0]"),
    ({"width": 4, "height": 4, "items": [{"type": "path", "d": "M 0 0 Q"}]}, "items[0]"),
    ({"width": 4, "height": 4, "wat": 1}, "scene"),
    ({"width": 0, "height": 4}, "width"),
]


@pytest.mark.parametrize("scene,field", BAD_SCENES, ids=[f for _, f in BAD_SCENES])
def test_invalid_scenes_are_422(client, scene, field):
    d = error(client.post("/v1/scene", json=scene), 422, "invalid_field")
    assert d.startswith(field), d


def test_unknown_font_is_404_and_paths_never_reach_the_filesystem(client, monkeypatch, tmp_path):
    opened = []
    real_open = open

    def spy(path, *a, **k):
        opened.append(str(path))
        return real_open(path, *a, **k)

    monkeypatch.setattr("builtins.open", spy)
    for name in ("Comic Sans", "/etc/passwd", "../fonts/DejaVuSans.ttf", "DejaVuSans.ttf", str(tmp_path)):
        d = error(client.get("/v1/text", params={"text": "a", "font": name}), 404, "unknown_font")
        assert "available:" in d and "DejaVuSans" in d
    scene = {"width": 8, "height": 8, "items": [{"type": "text", "text": "a", "font": "/etc/passwd"}]}
    assert error(client.post("/v1/scene", json=scene), 422, "invalid_field").startswith("items[0].font")
    scene["items"][0]["font"] = "Comic Sans"
    error(client.post("/v1/scene", json=scene), 404, "unknown_font")
    assert error(client.post("/v1/scene", json="fonts/DejaVuSans.ttf"), 422, "invalid_field").startswith("scene")
    assert not [p for p in opened if "passwd" in p or p.endswith(".ttf")]


def test_not_found_and_method_not_allowed(client):
    assert error(client.get("/v2/nothing"), 404, "not_found").startswith("/v2/nothing")
    assert "GET" in error(client.put("/v1/text"), 405, "method_not_allowed")
    error(client.get("/v1/scene"), 405, "method_not_allowed")


def test_internal_errors_are_json_without_a_trace(monkeypatch):
    app = create_app(Settings())
    # raise_server_exceptions=True: the app answers the 500 itself and does not re-raise, which is what keeps
    # uvicorn from closing the connection (it closes it when the app raises after answering).
    with TestClient(app, raise_server_exceptions=True) as c:
        monkeypatch.setattr(engine_module.Engine, "render_text", lambda self, p: 1 / 0)
        d = error(c.get("/v1/text", params={"text": "boom"}), 500, "internal_error")
        assert "ZeroDivision" not in d
        assert metric(c, "glyphmask_http_requests_total", route="/v1/text", method="GET", status="500") == 1


def test_scenes_unavailable_is_503(client, monkeypatch):
    def missing():
        raise engine_module.ServiceError(503, "scenes_unavailable", "scene rendering is not available")

    monkeypatch.setattr(engine_module, "_scene_loader", missing)
    error(client.post("/v1/scene", json=dict(TRI, width=15)), 503, "scenes_unavailable")


# -- metrics -----------------------------------------------------------------------------


def test_metrics_counters_move(client):
    labels = {"route": "/v1/text", "method": "GET", "status": "200"}
    before = metric(client, "glyphmask_http_requests_total", **labels)
    misses = metric(client, "glyphmask_glyph_cache_misses_total")
    hist = metric(client, "glyphmask_http_request_duration_seconds_count", route="/v1/text")
    assert client.get("/v1/text", params={"text": "ZQXJ metrics", "size": 33.5}).status_code == 200
    client.get("/v1/text", params={"text": "a", "size": 0})
    assert metric(client, "glyphmask_http_requests_total", **labels) == before + 1
    assert metric(client, "glyphmask_http_requests_total", route="/v1/text", method="GET", status="422") >= 1
    assert metric(client, "glyphmask_glyph_cache_misses_total") > misses
    assert metric(client, "glyphmask_glyph_cache_bytes") > 0
    assert metric(client, "glyphmask_http_request_duration_seconds_count", route="/v1/text") == hist + 2
    client.get("/no/such/thing")
    assert metric(client, "glyphmask_http_requests_total", route="unmatched", method="GET", status="404") >= 1


def test_the_warm_ups_objects_leave_the_collector_and_its_pauses_are_counted(client):
    import gc

    from glyphmask import config

    assert gc.get_freeze_count() > 10_000  # numba's IR, fontTools' tables: never walked by a collection again
    assert gc.get_threshold() == config.SERVICE_GC_THRESHOLDS
    before = metric(client, "glyphmask_gc_collections_total", generation="0")
    junk = [[k] for k in range(3 * config.SERVICE_GC_THRESHOLDS[0])]  # containers enough for young collections
    del junk
    assert metric(client, "glyphmask_gc_collections_total", generation="0") > before
    # Seconds, consistent with each other (no time bound: this process is the test runner, whose own heap
    # the collector walks too, and performance is the benchmarks' business).
    longest = metric(client, "glyphmask_gc_pause_max_seconds")
    total = sum(metric(client, "glyphmask_gc_pause_seconds_total", generation=str(g)) for g in range(3))
    assert metric(client, "glyphmask_gc_pause_seconds_total", generation="0") > 0
    assert 0 < longest <= total


def test_metrics_format(client):
    r = client.get("/metrics")
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/plain; version=0.0.4")
    sample = re.compile(r'^[a-zA-Z_:][a-zA-Z0-9_:]*(\{[a-z_]+="[^"]*"(,[a-z_]+="[^"]*")*\})? -?[0-9.e+\-]+$')
    for line in r.text.splitlines():
        assert line.startswith("# HELP ") or line.startswith("# TYPE ") or sample.match(line), line
    buckets = [float(m) for m in re.findall(r'duration_seconds_bucket\{route="/metrics",le="[^"]+"\} (\S+)', r.text)]
    assert buckets == sorted(buckets)  # cumulative


# -- settings ------------------------------------------------------------------------------


def test_settings_from_env(tmp_path):
    s = Settings.from_env(
        {
            "GLYPHMASK_FONTS": str(tmp_path),
            "GLYPHMASK_MAX_SIZE": "200",
            "GLYPHMASK_FALLBACK": "off",
            "GLYPHMASK_RENDER_TIMEOUT": "2.5",
            "GLYPHMASK_UNRELATED": "x",
        }
    )
    assert (s.fonts, s.max_size, s.fallback, s.render_timeout) == (str(tmp_path), 200.0, False, 2.5)
    assert s.max_text_chars == 10_000 and s.max_side == 4096 and s.max_pixels == 16 * 1024 * 1024
    with pytest.raises(ValueError, match="GLYPHMASK_MAX_SIDE"):
        Settings.from_env({"GLYPHMASK_MAX_SIDE": "lots"})


def test_fonts_folder_setting(tmp_path):
    import shutil

    shutil.copy(glyphmask.font_dir() / "Cantarell-Regular.otf", tmp_path / "Only.otf")
    (tmp_path / "broken.ttf").write_bytes(b"not a font")
    with TestClient(create_app(Settings(fonts=str(tmp_path)))) as c:
        body = c.get("/v1/fonts").json()
        assert [f["name"] for f in body["fonts"]] == ["Only"] and body["default"] == "Only"
        assert c.get("/v1/text", params={"text": "a"}).status_code == 200
        error(c.get("/v1/text", params={"text": "a", "font": "DejaVuSans"}), 404, "unknown_font")


# -- fuzzing -----------------------------------------------------------------------------

try:
    import schemathesis
except ImportError:  # pragma: no cover - the test extra brings it
    schemathesis = None

if schemathesis is not None:
    from hypothesis import HealthCheck
    from hypothesis import settings as hsettings

    _fuzz_app = create_app(
        Settings(max_text_chars=200, max_size=128, max_side=512, max_pixels=512 * 512, render_timeout=5)
    )
    _schema = schemathesis.openapi.from_asgi("/openapi.json", _fuzz_app)

    @_schema.parametrize()
    @hsettings(max_examples=60, deadline=None, derandomize=True, database=None, suppress_health_check=list(HealthCheck))
    def test_fuzz_no_5xx(case):
        r = case.call()
        assert r.status_code < 500, (case.method, case.path, case.query, str(case.body)[:200], r.text)
        if r.status_code >= 400:
            body = r.json()
            assert set(body) == {"error", "detail"}, body
else:  # pragma: no cover

    def test_fuzz_no_5xx():
        pytest.skip("schemathesis is not installed (pip install -e '.[test,service]')")


# -- packaging -------------------------------------------------------------------------


def test_service_installs_inside_the_library():
    """No top-level `service` package is installed (it would collide with other projects): glyphmask.service."""
    import subprocess
    import sys

    code = (
        "import importlib.util, glyphmask.service.app as a; "
        "print(importlib.util.find_spec('service') is None, a.__name__)"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd="/", capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["True", "glyphmask.service.app"]


# -- HEAD, method labels, work budget, render pool ------------------------------------------


def test_head_answers_every_get_route(client):
    q = {"text": "head me", "size": 19}
    renders = metric(client, "glyphmask_renders_total")
    h = client.head("/v1/text", params=q)  # uncached: rendered as the GET would be (and cached)
    assert h.status_code == 200 and h.content == b"" and h.headers["x-glyphmask-cache"] == "miss"
    assert metric(client, "glyphmask_renders_total") == renders + 1
    g = client.get("/v1/text", params=q)
    assert g.headers["x-glyphmask-cache"] == "hit" and h.headers["content-length"] == str(len(g.content))
    for k in ("etag", "content-type", "x-glyphmask-origin"):
        assert h.headers[k] == g.headers[k], k
    h2 = client.head("/v1/text", params=q)  # cached: every header a GET sends
    assert h2.content == b"" and h2.headers["content-length"] == str(len(g.content))
    assert client.head("/v1/text", params=q, headers={"If-None-Match": g.headers["etag"]}).status_code == 304
    for path in ("/healthz", "/v1/fonts", "/metrics", "/"):
        r, get = client.head(path), client.get(path)
        assert r.status_code == 200 and r.content == b"", path
        assert r.headers["content-type"] == get.headers["content-type"], path


def test_metrics_method_label_is_bounded(client):
    for k in range(5):
        client.request(f"BREW{k}", "/v1/text")
    text = client.get("/metrics").text
    assert "BREW" not in text and 'method="other"' in text


def test_work_over_budget_is_refused_before_rendering(client):
    renders = metric(client, "glyphmask_renders_total")
    text = "".join(chr(0x41 + k % 58) for k in range(400))
    d = error(client.get("/v1/text", params={"text": text, "size": 1024, "samples": 64}), 422, "over_budget")
    assert "sample-pixels" in d
    assert metric(client, "glyphmask_renders_total") == renders
    # The same text clipped to a small canvas is cheap, and allowed.
    assert (
        client.get(
            "/v1/text", params={"text": text[:40], "size": 1024, "samples": 64, "width": 64, "height": 64}
        ).status_code
        == 200
    )


def test_heavy_colour_glyphs_are_refused_where_letters_of_the_same_length_render(client, monkeypatch):
    """Colour glyphs count by their paint work on the canvas (colorfont.color_work), not per character: 40
    distinct emoji at 200 px on 1200x1200 are refused (422 naming the text and the bound) where 40 letters of
    the same size render, and the emoji render on a canvas that clips them."""
    from glyphmask import config

    emoji = "".join(chr(c) for c in range(0x1F600, 0x1F628))
    q = {"size": 200, "max_width": 1200, "width": 1200, "height": 1200}
    assert client.get("/v1/text", params={"text": emoji, **q, "width": 300, "height": 200}).status_code == 200
    monkeypatch.setattr(config, "COLOR_MAX_TEXT_WORK", 4_000_000)  # 36 faces reach the canvas: about 6.4 million
    renders = metric(client, "glyphmask_renders_total")
    d = error(client.get("/v1/text", params={"text": emoji, **q}), 422, "invalid_field")
    assert d.startswith("text: got 40 colour glyphs costing about") and "COLOR_MAX_TEXT_WORK" in d, d
    assert metric(client, "glyphmask_renders_total") == renders
    letters = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmn"
    assert client.get("/v1/text", params={"text": letters, **q}).status_code == 200
    assert client.get("/v1/text", params={"text": emoji, **q, "width": 301, "height": 200}).status_code == 200


def test_render_pool_counts_running_renders_and_cancels_them():
    import asyncio
    import threading
    import time

    from glyphmask import cancel
    from glyphmask.service.app import RenderPool

    pool = RenderPool(1)
    started, stopped = threading.Event(), threading.Event()

    def slow():  # a render that checks its token between units of work, as the library's stages do
        started.set()
        try:
            while True:
                cancel.check()
                time.sleep(0.005)
        finally:
            stopped.set()

    async def scenario():
        loop = asyncio.get_running_loop()
        with pytest.raises(TimeoutError):
            await pool.run(slow, loop.time() + 0.2)
        assert started.is_set()
        # The request gave up; the render holds its slot until its next check() stops it.
        assert stopped.wait(2) and pool.cancelled == 1
        for _ in range(100):
            if pool.running == 0:
                break
            await asyncio.sleep(0.01)
        assert pool.running == 0
        assert await pool.run(lambda: 42, loop.time() + 2) == 42  # the slot came back

    asyncio.run(scenario())


def test_timed_out_render_is_not_cached():
    with TestClient(create_app(Settings(render_timeout=1e-6))) as c:
        error(c.get("/v1/text", params={"text": "abandoned"}), 503, "render_timeout")
        assert metric(c, "glyphmask_result_cache_entries") == 0


def test_scene_text_items_use_the_served_fonts(tmp_path):
    """A service started with Settings(fonts=DIR): scene text items name DIR's fonts, and one without a font
    gets the service's default font (not the library's DejaVu Sans)."""
    import shutil

    shutil.copy(glyphmask.font_dir() / "Cantarell-Regular.otf", tmp_path / "House.otf")
    item = {"type": "text", "text": "Hg", "size": 20, "at": [2, 22]}
    scene = {"width": 48, "height": 30, "background": "#fff", "items": [dict(item, font="House")]}
    with TestClient(create_app(Settings(fonts=str(tmp_path)))) as c:
        named = c.post("/v1/scene", json=scene)
        assert named.status_code == 200, named.text
        default = c.post("/v1/scene", json=dict(scene, items=[item]))
        assert default.status_code == 200 and default.content == named.content
        error(c.post("/v1/scene", json=dict(scene, items=[dict(item, font="DejaVuSans")])), 404, "unknown_font")
    lib = glyphmask.scene.render_scene(dict(scene, items=[dict(item, font="Cantarell")]))
    assert (np.asarray(decode(named)) == lib.array).all()
    assert not (glyphmask.scene.render_scene(dict(scene, items=[item])).array == lib.array).all()  # DejaVu differs


def test_text_anchor_and_position_on_a_fixed_canvas(client):
    """anchor + x, y place the text as the library does; X-Glyphmask-Origin is the anchor point's pixel
    position in the image (also on a cache hit), for cropped images too."""
    q = {"text": "Hey", "size": 20, "width": 90, "height": 40, "x": 45, "y": 20.5, "anchor": "mm"}
    r = client.get("/v1/text", params=q)
    assert r.status_code == 200 and r.headers["x-glyphmask-origin"] == "45.0,20.5"
    want = glyphmask.render_text("Hey", size=20, width=90, height=40, origin=(45.0, 20.5), anchor="mm")
    np.testing.assert_array_equal(np.asarray(decode(r)), want.array)
    again = client.get("/v1/text", params=q)
    assert again.headers["x-glyphmask-cache"] == "hit" and again.headers["x-glyphmask-origin"] == "45.0,20.5"
    crop = client.post("/v1/text", json={"text": "Hey", "size": 20, "anchor": "ls"})
    x, y = glyphmask.render_text("Hey", size=20, anchor="ls").origin
    assert crop.headers["x-glyphmask-origin"] == f"{round(x, 6)!r},{round(y, 6)!r}"


@pytest.mark.parametrize(
    "q,needle",
    [
        ({"anchor": "xx"}, "anchor: got 'xx', expected one of 'la'"),
        ({"x": 3, "width": 20, "height": 20}, "y: got nothing, expected x and y together"),
        ({"x": 3, "y": 4}, "x, y: got (3, 4), expected with width and height"),
        ({"x": 1e9, "y": 4, "width": 20, "height": 20}, "x: got 1e+09, expected a number of px"),
    ],
)
def test_text_anchor_errors_name_the_field(client, q, needle):
    assert needle in error(client.get("/v1/text", params={"text": "a", **q}), 422, "invalid_field")


# -- several workers: one folder of snapshots -------------------------------------------------------------


def _dead_pid() -> int:
    import subprocess
    import sys

    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def test_worker_metrics_survive_a_dead_worker_and_bad_snapshots(tmp_path):
    """A dead worker's counters stay counted (Prometheus would read a drop as a counter reset) and its file
    goes; a snapshot of another shape is skipped; publishing from two threads never tears a file."""
    import json
    import threading

    from glyphmask.service.metrics import Metrics

    dead = Metrics()
    for _ in range(7):
        dead.observe("/v1/text", "GET", 200, 0.001)
    dead.inc("glyphmask_renders_cancelled_total", 2)
    (tmp_path / f"{_dead_pid()}.json").write_text(json.dumps(dead.snapshot()))
    (tmp_path / f"{os.getppid()}.json").write_text('{"requests": [["/v1/text", "GET"]]}')  # live, another shape
    me = Metrics(str(tmp_path))
    me.observe("/v1/text", "GET", 200, 0.002)

    def total(text: str, line: str) -> int:
        return sum(int(x.rsplit(" ", 1)[1]) for x in text.splitlines() if x.startswith(line))

    key = 'glyphmask_http_requests_total{route="/v1/text",method="GET",status="200"}'
    first = me.render_all()
    assert total(first, key) == 8 and total(first, "glyphmask_renders_cancelled_total ") == 2
    assert "glyphmask_workers 1\n" in first  # the malformed snapshot is not a worker
    names = {p.name for p in tmp_path.iterdir()}
    assert names == {f"{os.getppid()}.json", "lock", "retired.json", f"{os.getpid()}.json"}  # the dead one folded
    me.observe("/v1/text", "GET", 200, 0.002)
    assert total(me.render_all(), key) == 9  # the dead worker's 7 are still there, folded in once

    errors = []

    def hammer():
        try:
            for _ in range(200):
                me.publish()
        except Exception as e:  # noqa: BLE001 - the point of the test
            errors.append(e)

    threads = [threading.Thread(target=hammer) for _ in range(3)]
    for t in threads:
        t.start()
    for _ in range(50):
        me.render_all()
    for t in threads:
        t.join()
    assert errors == []

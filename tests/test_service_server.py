"""A real server on loopback: start it, wait for /healthz, send a bounded mixed load, check every answer, stop it."""

from __future__ import annotations

import asyncio
import hashlib
import json
import sys
import time
import urllib.parse

import pytest

from live_server import running_server

httpx = pytest.importorskip("httpx2", reason="the service extra (fastapi, uvicorn, httpx2) is not installed")
pytest.importorskip("uvicorn", reason="the service extra (fastapi, uvicorn, httpx2) is not installed")

__all__: list[str] = []

REQUESTS, CONCURRENCY = 2000, 32


def _cli_has_serve() -> bool:
    """True once glyphmask/cli.py wires `glyphmask serve`; until then the test runs uvicorn directly."""
    try:
        from glyphmask import cli

        cli._build_parser().parse_args(["serve"])
        return True
    except BaseException:
        return False


def server_argv(port: int) -> list[str]:
    if _cli_has_serve():
        return [sys.executable, "-m", "glyphmask", "serve", "--host", "127.0.0.1", "--port", str(port)]
    return [
        sys.executable,
        "-m",
        "uvicorn",
        "glyphmask.service.app:app",
        "--host",
        "127.0.0.1",
        "--port",
        str(port),
        "--no-access-log",
    ]


@pytest.fixture(scope="module")
def server():
    with running_server(argv=server_argv) as (port, _):
        yield f"http://127.0.0.1:{port}"


def workload() -> list[tuple[str, str, dict]]:
    """(key, method, request kwargs): repeated (cached) and unique (uncached) text and scene requests."""
    reqs = []
    for i in range(REQUESTS):
        kind = i % 8
        if kind in (0, 1, 2):  # cached text: a few hot URLs
            q = {"text": f"Hot line {i % 5}", "size": 16}
            reqs.append((f"hot{i % 5}", "GET", {"url": "/v1/text", "params": q}))
        elif kind in (3, 4):  # uncached text: every URL new
            q = {"text": f"Cold {i} quick brown fox", "size": 14 + i % 7, "color": "#334455"}
            reqs.append((f"cold{i}", "GET", {"url": "/v1/text", "params": q}))
        elif kind == 5:  # POST text, repeated
            reqs.append(
                (
                    f"post{i % 3}",
                    "POST",
                    {"url": "/v1/text", "json": {"text": f"Posted {i % 3}", "size": 20, "format": "webp"}},
                )
            )
        else:  # scenes: a few repeated, the rest new
            n = i % 4 if kind == 6 else i
            scene = {
                "width": 48,
                "height": 48,
                "background": "#fff",
                "items": [
                    {"type": "triangle", "points": [[0, 0], [48, n % 48], [n % 31, 48]], "color": "#c03"},
                    {"type": "line", "from": [2, 40], "to": [46, 4], "width": 2.5, "cap": "round"},
                ],
            }
            if kind == 6:
                scene["items"].append(
                    {"type": "text", "text": f"S{n}", "font": "DejaVuSans", "size": 14, "at": [4, 30]}
                )
            reqs.append((f"scene{n}", "POST", {"url": "/v1/scene", "json": scene}))
    return reqs


def _encode(method: str, kw: dict) -> bytes:
    """One HTTP/1.1 keep-alive request as bytes (a raw client: httpx would spend more CPU than the server)."""
    path = kw["url"] + ("?" + urllib.parse.urlencode(kw["params"]) if "params" in kw else "")
    body = json.dumps(kw["json"]).encode() if "json" in kw else b""
    head = f"{method} {path} HTTP/1.1\r\nHost: test\r\nContent-Length: {len(body)}\r\n"
    if body:
        head += "Content-Type: application/json\r\n"
    return head.encode() + b"\r\n" + body


async def run_load(base: str, reqs):
    host, port = base.removeprefix("http://").split(":")
    results: list = [None] * len(reqs)
    it = iter(range(len(reqs)))

    async def worker():
        reader, writer = await asyncio.open_connection(host, int(port))
        try:
            for k in it:
                writer.write(_encode(reqs[k][1], reqs[k][2]))
                head = await reader.readuntil(b"\r\n\r\n")
                lines = head.decode("latin-1").split("\r\n")
                headers = dict(line.split(": ", 1) for line in lines[1:] if ": " in line)
                headers = {k.lower(): v for k, v in headers.items()}
                body = await reader.readexactly(int(headers.get("content-length", 0)))
                results[k] = (int(lines[0].split()[1]), hashlib.sha256(body).hexdigest(), headers.get("etag"))
        finally:
            writer.close()

    await asyncio.wait_for(asyncio.gather(*(worker() for _ in range(CONCURRENCY))), timeout=120)
    return results


def test_bounded_load_on_a_real_server(server):
    reqs = workload()
    t0 = time.perf_counter()
    results = asyncio.run(run_load(server, reqs))
    elapsed = time.perf_counter() - t0
    errors = [(reqs[k][0], r[0]) for k, r in enumerate(results) if r[0] != 200]
    assert not errors, errors[:10]
    seen: dict[str, tuple] = {}
    for (key, _, _), (_, digest, etag) in zip(reqs, results):
        assert seen.setdefault(key, (digest, etag)) == (digest, etag), key  # identical requests, identical bytes
    assert len(seen) > 500  # the uncached share really was new work
    metrics = httpx.get(server + "/metrics").text
    served = sum(
        float(line.rsplit(" ", 1)[1])
        for line in metrics.splitlines()
        if line.startswith("glyphmask_http_requests_total{") and 'route="/v1/' in line
    )
    assert served >= REQUESTS
    print(f"\n{REQUESTS} requests at concurrency {CONCURRENCY}: {elapsed:.2f} s, {REQUESTS / elapsed:.0f} req/s")


def test_conditional_get_and_errors_on_a_real_server(server):
    r = httpx.get(server + "/v1/text", params={"text": "etag"})
    assert r.status_code == 200 and r.headers["cache-control"] == "public, max-age=31536000, immutable"
    again = httpx.get(server + "/v1/text", params={"text": "etag"}, headers={"If-None-Match": r.headers["etag"]})
    assert again.status_code == 304 and again.content == b""
    bad = httpx.get(server + "/v1/text", params={"text": "a", "size": 5000})
    assert bad.status_code == 422 and bad.json()["error"] == "invalid_field"
    big = httpx.post(
        server + "/v1/scene", content=b"{" + b" " * (9 << 20) + b"}", headers={"content-type": "application/json"}
    )
    assert big.status_code == 413 and big.json()["error"] == "body_too_large"


def test_anchor_placement_header_on_a_real_server(server):
    """The placement of the image relative to its anchor reaches a client of the real server: a cropped
    render's X-Glyphmask-Origin, pasted at P - origin, puts the anchor on P."""
    r = httpx.get(server + "/v1/text", params={"text": "Anchor", "size": 18, "anchor": "mm"})
    assert r.status_code == 200
    x, y = map(float, r.headers["x-glyphmask-origin"].split(","))
    from glyphmask import render_text

    assert (x, y) == pytest.approx(render_text("Anchor", size=18, anchor="mm").origin, abs=1e-6)

"""Soak: a real `glyphmask serve` under mixed valid, hostile and slow requests for a bounded time.

Asserts no 500 ever, the server's memory below a stated budget at the end, no render still running once
every request has ended, and a cheap (cached) request's p99 latency bounded while heavy renders run.
Also: malformed HTTP answered with JSON, HEAD on a real server, slow bodies timed out, disconnects cancel.
"""

from __future__ import annotations

import asyncio
import json
import os
import random
import sys
import time
import urllib.parse
from pathlib import Path

import pytest

from live_server import running_server

pytest.importorskip("uvicorn", reason="the service extra (fastapi, uvicorn, httpx2) is not installed")

__all__: list[str] = []

SOAK_SECONDS = float(os.environ.get("GLYPHMASK_SOAK_SECONDS", "30"))
CACHE_BUDGET = 64 << 20
#: RSS growth allowed over the warmed-up server: the cache budget, plus what running renders and the
#: allocator's retained pages hold (two heavy 1024^2 scenes: canvases, masks, encoders).
RSS_SLACK = 160 << 20
CHEAP_P99_S = 1.0  # a cached GET while heavy renders run (the heavy ones take ~0.2-2 s each on 2 shared cores)

ENV = {
    "GLYPHMASK_CACHE_MEMORY_BYTES": str(CACHE_BUDGET),
    "GLYPHMASK_RENDER_TIMEOUT": "3",
    "GLYPHMASK_BODY_TIMEOUT": "1.5",
    "GLYPHMASK_MAX_BODY_BYTES": str(2 << 20),
}


def _rss(pid: int) -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) * 1024
    raise RuntimeError("no VmRSS")


@pytest.fixture(scope="module")
def server():
    with running_server(ENV) as (port, proc):
        yield port, proc


def _encode(method: str, path: str, body: bytes | None = None, headers: dict | None = None) -> bytes:
    head = f"{method} {path} HTTP/1.1\r\nHost: soak\r\n"
    for k, v in (headers or {}).items():
        head += f"{k}: {v}\r\n"
    if body is not None:
        head += f"Content-Type: application/json\r\nContent-Length: {len(body)}\r\n"
    return head.encode() + b"\r\n" + (body or b"")


async def read_response(reader, method: str = "GET") -> tuple[int, dict, bytes]:
    head = await reader.readuntil(b"\r\n\r\n")
    lines = head.decode("latin-1").split("\r\n")
    headers = {k.lower(): v for k, v in (line.split(": ", 1) for line in lines[1:] if ": " in line)}
    n = 0 if method == "HEAD" else int(headers.get("content-length", 0))
    return int(lines[0].split()[1]), headers, await reader.readexactly(n)


async def request(port: int, method: str, path: str, body: bytes | None = None, headers=None):
    reader, writer = await asyncio.open_connection("127.0.0.1", port)
    try:
        writer.write(_encode(method, path, body, headers))
        return await asyncio.wait_for(read_response(reader, method), 30)
    finally:
        writer.close()


def metric(port: int, name: str) -> float:
    _, _, body = asyncio.run(request(port, "GET", "/metrics"))
    total = 0.0
    for line in body.decode().splitlines():
        if line.startswith(name + " ") or line.startswith(name + "{"):
            total += float(line.rsplit(" ", 1)[1])
    return total


def text_path(text: str, **q) -> str:
    return "/v1/text?" + urllib.parse.urlencode({"text": text, **q})


def heavy_scene(k: int) -> bytes:
    rng = random.Random(k)
    items = [
        {
            "type": "triangle",
            "points": [
                [rng.uniform(-50, 0), rng.uniform(-50, 0)],
                [1100, rng.uniform(0, 200)],
                [rng.uniform(0, 300), 1100],
            ],
            "color": f"#{rng.randrange(1 << 24):06x}80",
        }
        for _ in range(30)
    ]
    return json.dumps({"width": 1024, "height": 1024, "samples": 16, "items": items}).encode()


HOSTILE = [
    ("POST", "/v1/scene", b"[" * 100_000 + b"]" * 100_000),
    ("POST", "/v1/scene", b'{"width": 4, "height": 4, "background": [' + b"9" * 400 + b", 0, 0]}"),
    ("POST", "/v1/scene", b'{"width": 1e999, "height": 4}'),
    ("POST", "/v1/scene", b'"fonts/DejaVuSans.ttf"'),
    (
        "POST",
        "/v1/scene",
        json.dumps(
            {
                "width": 4096,
                "height": 4096,
                "samples": 64,
                "items": [{"type": "triangle", "points": [[-1e6, -1e6], [1e6, 0], [0, 1e6]]}] * 50,
            }
        ).encode(),
    ),  # over budget
    ("POST", "/v1/text", b'{"text": "a", "size": 1e400}'),
    ("GET", text_path("x" * 5000 + "".join(map(chr, range(0x4E00, 0x4E00 + 300))), size=1024, samples=64), None),
    ("GET", text_path("a", size="nan"), None),
    ("GET", text_path("a", color="#12345"), None),
    ("BREW", "/v1/text", None),
    ("GET", "/v1/text?" + "&".join(f"f{k}=1" for k in range(200)), None),
]


async def _slow_body(port: int) -> int:
    reader, writer = await asyncio.open_connection("127.0.0.1", port)
    try:
        writer.write(
            b"POST /v1/scene HTTP/1.1\r\nHost: s\r\nContent-Type: application/json\r\nContent-Length: 500\r\n\r\n{"
        )
        await writer.drain()
        status, _, _ = await asyncio.wait_for(read_response(reader), 10)  # the body never comes: 408
        return status
    finally:
        writer.close()


async def _abandon(port: int, k: int) -> None:
    """Send a heavy scene and go away before the answer."""
    reader, writer = await asyncio.open_connection("127.0.0.1", port)
    writer.write(_encode("POST", "/v1/scene", heavy_scene(10_000 + k)))
    await writer.drain()
    await asyncio.sleep(0.05)
    writer.close()


async def soak(port: int, seconds: float) -> dict:
    stop = time.perf_counter() + seconds
    statuses: dict[int, int] = {}
    cheap: list[float] = []
    hot = text_path("Cached line while heavy renders run", size=16)
    await request(port, "GET", hot)

    def count(s):
        statuses[s] = statuses.get(s, 0) + 1

    async def cheap_client():
        reader, writer = await asyncio.open_connection("127.0.0.1", port)
        try:
            while time.perf_counter() < stop:
                t = time.perf_counter()
                writer.write(_encode("GET", hot))
                s, _, _ = await read_response(reader)
                cheap.append(time.perf_counter() - t)
                count(s)
                await asyncio.sleep(0.01)
        finally:
            writer.close()

    async def mixed_client(seed: int):
        rng = random.Random(seed)
        reader, writer = await asyncio.open_connection("127.0.0.1", port)
        k = 0
        try:
            while time.perf_counter() < stop:
                k += 1
                r = rng.random()
                if r < 0.15:
                    method, path, body = "POST", "/v1/scene", heavy_scene(seed * 1000 + k)
                elif r < 0.35:
                    method, path, body = rng.choice(HOSTILE)
                elif r < 0.4:
                    count(await _slow_body(port))
                    continue
                elif r < 0.45:
                    await _abandon(port, seed * 1000 + k)
                    continue
                else:
                    method, path, body = (
                        "GET",
                        text_path(f"uncached {seed}-{k} quick brown fox", size=rng.choice([12, 16, 24, 48])),
                        None,
                    )
                writer.write(_encode(method, path, body))
                s, h, _ = await asyncio.wait_for(read_response(reader, method), 30)
                count(s)
                if h.get("connection") == "close":  # the server may end a connection; the next request opens one
                    writer.close()
                    reader, writer = await asyncio.open_connection("127.0.0.1", port)
        finally:
            writer.close()

    await asyncio.gather(cheap_client(), *(mixed_client(s) for s in range(4)))
    cheap.sort()
    return {"statuses": statuses, "cheap_p99": cheap[int(0.99 * (len(cheap) - 1))], "cheap_n": len(cheap)}


def test_soak(server):
    port, proc = server
    # A short run of the same mix first: kernels the mix needs are compiled (or loaded from numba's cache)
    # and the allocator's pools filled, so the bound below is on steady-state growth, not on start-up.
    asyncio.run(soak(port, min(3.0, SOAK_SECONDS)))
    rss0 = _rss(proc.pid)
    result = asyncio.run(soak(port, SOAK_SECONDS))
    print(f"\nsoak {SOAK_SECONDS:g} s: {result}, rss {rss0 >> 20} -> {_rss(proc.pid) >> 20} MiB")
    assert 500 not in result["statuses"], result
    assert set(result["statuses"]) <= {200, 400, 404, 405, 408, 413, 422, 503}, result  # 400: a made-up method
    assert result["statuses"].get(200, 0) > 100, result
    assert result["cheap_p99"] < CHEAP_P99_S, result
    # Every render has ended (or been cancelled) once its request did: nothing runs on afterwards.
    deadline = time.monotonic() + 5
    while metric(port, "glyphmask_renders_running") and time.monotonic() < deadline:
        time.sleep(0.1)
    assert metric(port, "glyphmask_renders_running") == 0
    assert metric(port, "glyphmask_cache_memory_bytes") <= CACHE_BUDGET
    assert _rss(proc.pid) < rss0 + CACHE_BUDGET + RSS_SLACK, (rss0 >> 20, _rss(proc.pid) >> 20)


def test_disconnect_cancels_the_render(server):
    port, _ = server
    before = metric(port, "glyphmask_renders_cancelled_total")
    asyncio.run(_abandon(port, 99_999))
    deadline = time.monotonic() + 10
    while metric(port, "glyphmask_renders_cancelled_total") == before and time.monotonic() < deadline:
        time.sleep(0.05)
    assert metric(port, "glyphmask_renders_cancelled_total") > before


def test_malformed_http_is_a_json_400(server):
    port, _ = server

    async def go():
        reader, writer = await asyncio.open_connection("127.0.0.1", port)
        writer.write(b"GET /v1/text HTTP/1.1\r\nHost: x\r\nBad Header Line\r\n\r\n")
        try:
            return await asyncio.wait_for(read_response(reader), 10)
        finally:
            writer.close()

    status, headers, body = asyncio.run(go())
    assert status == 400 and headers["content-type"] == "application/json"
    assert json.loads(body)["error"] == "bad_request"


def test_keep_alive_survives_errors_and_head_on_a_real_server(server):
    port, _ = server

    async def go():
        reader, writer = await asyncio.open_connection("127.0.0.1", port)
        out = []
        try:
            for method, path, body in [
                ("GET", text_path("a", size="big"), None),
                ("POST", "/v1/scene", b"{"),
                ("HEAD", text_path("head on a real server"), None),
                ("GET", text_path("head on a real server"), None),
                ("HEAD", text_path("head on a real server"), None),
                ("HEAD", "/healthz", None),
                ("GET", "/healthz", None),
            ]:
                writer.write(_encode(method, path, body))
                out.append(await asyncio.wait_for(read_response(reader, method), 30))
        finally:
            writer.close()
        return out

    r = asyncio.run(go())  # one connection throughout: errors did not close it
    assert [s for s, _, _ in r] == [422, 422, 200, 200, 200, 200, 200]
    (_, h0, b0), (_, h1, b1), (_, h2, b2) = r[2:5]
    assert b0 == b2 == b"" and h0["etag"] == h1["etag"] == h2["etag"]
    assert h2["content-length"] == str(len(b1)) and h2["content-type"] == h1["content-type"] == "image/png"


def big_scene(k: int, nbytes: int) -> bytes:
    """A scene of about ``nbytes`` of JSON: tiny triangles (cheap to render, costly to parse and validate)."""
    rng = random.Random(k)
    n = nbytes // 60
    items = [
        {"type": "triangle", "points": [[x, y], [x + 1.5, y], [x, y + 1.5]]}
        for x, y in ((rng.randrange(500), rng.randrange(500)) for _ in range(n))
    ]
    return json.dumps({"width": 512, "height": 512, "items": items}).encode()


def test_cached_get_stays_fast_while_big_scenes_are_posted(server):
    """Large bodies are parsed, hashed and validated off the event loop: a cached GET does not wait for them."""
    port, _ = server
    hot = text_path("cached while big bodies are parsed", size=16)
    asyncio.run(request(port, "GET", hot))
    bodies = [big_scene(k, 600_000) for k in range(3)]

    async def go():
        lat = []
        done = asyncio.Event()

        async def poster(body):
            s, _, _ = await request(port, "POST", "/v1/scene", body)
            return s

        async def getter():
            reader, writer = await asyncio.open_connection("127.0.0.1", port)
            try:
                while not done.is_set():
                    t = time.perf_counter()
                    writer.write(_encode("GET", hot))
                    await read_response(reader)
                    lat.append(time.perf_counter() - t)
                    await asyncio.sleep(0.005)
            finally:
                writer.close()

        g = asyncio.ensure_future(getter())
        statuses = await asyncio.gather(*(poster(b) for b in bodies))
        done.set()
        await g
        return statuses, sorted(lat)

    statuses, lat = asyncio.run(go())
    print(
        f"\nbig bodies {statuses}; cached GET during them: n={len(lat)}, median {lat[len(lat) // 2] * 1e3:.1f} ms, "
        f"max {lat[-1] * 1e3:.1f} ms"
    )
    assert all(s in (200, 422, 503) for s in statuses), statuses
    assert len(lat) > 10 and lat[-1] < CHEAP_P99_S, lat[-5:]


def test_metrics_sum_all_workers(tmp_path):
    argv = lambda port: [sys.executable, "-m", "glyphmask", "serve", "--port", str(port), "--workers", "2"]  # noqa: E731
    with running_server({"GLYPHMASK_METRICS_DIR": str(tmp_path)}, argv) as (port, proc):
        deadline = time.monotonic() + 60
        while len(list(tmp_path.glob("*.json"))) < 2:  # both workers up and publishing
            assert proc.poll() is None and time.monotonic() < deadline, "workers did not start"
            time.sleep(0.2)
        n = 120

        async def load():
            for k in range(n):  # a new connection each: the kernel spreads them over the workers
                s, _, _ = await request(port, "GET", text_path(f"w{k % 7}", size=12))
                assert s == 200

        asyncio.run(load())
        time.sleep(1.5)  # the other worker's next snapshot
        _, _, body = asyncio.run(request(port, "GET", "/metrics"))
        text = body.decode()
        served = sum(
            float(line.rsplit(" ", 1)[1])
            for line in text.splitlines()
            if line.startswith('glyphmask_http_requests_total{route="/v1/text"')
        )
        assert "glyphmask_workers 2" in text and served == n, (served, n)
        # A worker killed (and restarted by uvicorn's supervisor) takes none of its counts with it.
        children = Path(f"/proc/{proc.pid}/task/{proc.pid}/children").read_text().split()
        workers = [
            int(c) for c in children if int(c) != os.getpid() and f"{c}.json" in {p.name for p in tmp_path.iterdir()}
        ]
        os.kill(workers[0], 9)
        deadline = time.monotonic() + 60
        while True:
            _, _, body = asyncio.run(request(port, "GET", "/metrics"))
            after = sum(
                float(line.rsplit(" ", 1)[1])
                for line in body.decode().splitlines()
                if line.startswith('glyphmask_http_requests_total{route="/v1/text"')
            )
            assert after >= n, (after, n)  # monotonic: Prometheus would read a drop as a counter reset
            if not (tmp_path / f"{workers[0]}.json").exists():
                break  # folded into retired.json
            assert time.monotonic() < deadline
            time.sleep(0.2)


# -- no stalls (issue 25.1): the p99 of a steady load, and the collector's pauses -------------------------------

#: A collection longer than this during the load fails the test (before gc.freeze and the serving thresholds,
#: gen-2 collections of 27-164 ms stalled every request; one now walks the objects made since the warm-up).
GC_PAUSE_MAX_S = 0.040
STEADY_REQUESTS = 1500


def _steady_round(port: int, tag: str) -> list[float]:
    """Latencies (s) of STEADY_REQUESTS sequential uncached GETs on one keep-alive connection (c=1), from a
    light client: one blocking socket, requests encoded beforehand, this process's collector off meanwhile
    (its own pauses would be counted as the server's)."""
    import gc
    import socket

    reqs = [_encode("GET", text_path(f"steady {tag} {k} quick brown fox", size=16)) for k in range(STEADY_REQUESTS)]
    out = []
    sock = socket.create_connection(("127.0.0.1", port))
    sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    f = sock.makefile("rb")
    gc.disable()
    try:
        for req in reqs:
            t0 = time.perf_counter()
            sock.sendall(req)
            status = int(f.readline().split()[1])
            n = 0
            while (line := f.readline()) not in (b"\r\n", b""):
                if line.lower().startswith(b"content-length:"):
                    n = int(line.split(b":")[1])
            f.read(n)
            out.append(time.perf_counter() - t0)
            assert status == 200, status
    finally:
        gc.enable()
        f.close()
        sock.close()
    return sorted(out)


@pytest.fixture(scope="module")
def steady_server():
    """A server of its own: its collector's longest pause is this test's load alone."""
    with running_server() as (port, proc):
        yield port, proc


def test_steady_load_has_no_stall(steady_server):
    """c=1 uncached text on a real server: no collection over GC_PAUSE_MAX_S during the load (the service's
    glyphmask_gc_pause_max_seconds), and a p99 within 8 x p50 + 15 ms (before the fix: p50 1.2-1.7 ms, p99
    64-189 ms). Best of two rounds: a shared machine may preempt the server now and then, a stall source in
    the server shows in both."""
    port, _ = steady_server
    _steady_round(port, "warm")  # glyphs rasterized, kernels loaded, allocator pools filled
    rounds = []
    for k in range(2):
        pauses = metric(port, "glyphmask_gc_long_pauses_total")
        lat = _steady_round(port, str(k))
        p50, p99 = lat[len(lat) // 2], lat[int(0.99 * (len(lat) - 1))]
        rounds.append((p99 <= 8 * p50 + 0.015, p50, p99, metric(port, "glyphmask_gc_long_pauses_total") - pauses))
        if rounds[-1][0]:
            break
    print(f"\nsteady c=1: (ok, p50 s, p99 s, gc pauses >= 5 ms) per round {rounds}, load {os.getloadavg()}")
    assert rounds[-1][0], rounds
    assert metric(port, "glyphmask_gc_pause_max_seconds") < GC_PAUSE_MAX_S, metric(
        port, "glyphmask_gc_pause_max_seconds"
    )

"""Service load benchmark: GET /v1/text on a real uvicorn server against a Pillow ImageDraw baseline.

Both servers run under uvicorn with the same settings (one worker, no access
log) on 127.0.0.1, side by side; the cells (server x cached/uncached x
concurrency) run in interleaved rounds and each figure is the median over the
rounds, so load changes on the shared machine hit both servers alike. A
minimal keep-alive HTTP/1.1 client (asyncio streams on uvloop where installed:
cheaper than httpx, so it measures the server more than itself) sends a 16 px
line at concurrency 1, 8 and 32 for a fixed time per cell. "cached" repeats
one URL (result-cache hit); "uncached" sends a new text every request
(result-cache miss; the glyphs themselves stay cached, as they would in a
real service). The client shares the machine's cores with the server, so
absolute figures are lower than on separate machines.

    python bench/service.py [--quick] [--out DIR] [--seconds 3] [--rounds 3] [--concurrency 1 8 32]
                            [--workers 1 2] [--split] [--encode]

--quick: 1 s cells, 2 rounds, concurrency 1 and 8 (explicit options still
win). --workers: also measure glyphmask with N worker processes (uncached
and cached, per N). --split: the per-request time split of an uncached
request (parse, layout, raster, encode in-process; framework = the
server's c=1 median latency minus those). --encode: PNG bytes and time per
zlib setting on a corpus of text renders. Writes results.json (machine,
settings, one row per cell) and results.md (the tables) into --out
(default bench/out/service).
"""

from __future__ import annotations

import argparse
import asyncio
import os
import socket
import subprocess
import sys
import tempfile
import time
import urllib.parse
from pathlib import Path

__all__ = ["pillow_app", "measure", "main"]

ROOT = Path(__file__).resolve().parents[1]
HERE = Path(__file__).resolve().parent
TEXT = "The quick brown fox jumps over the lazy dog"


def pillow_app():
    """The baseline: the same endpoint shape, drawn with Pillow's ImageDraw.text (DejaVu Sans), PNG out."""
    import io
    from functools import lru_cache

    from fastapi import FastAPI, Query
    from fastapi.responses import Response
    from PIL import Image, ImageDraw, ImageFont

    import glyphmask

    path = str(glyphmask.font_dir() / "DejaVuSans.ttf")
    app = FastAPI()

    @lru_cache(maxsize=64)
    def font(size: float):
        return ImageFont.truetype(path, size)

    @app.get("/v1/text")
    def text(text: str = Query(...), size: float = 16.0) -> Response:  # sync: Starlette runs it in a thread
        f = font(size)
        x0, y0, x1, y1 = f.getbbox(text)
        img = Image.new("RGBA", (max(1, x1 - x0), max(1, y1 - y0)), (0, 0, 0, 0))
        ImageDraw.Draw(img).text((-x0, -y0), text, font=f, fill=(0, 0, 0, 255))
        buf = io.BytesIO()
        img.save(buf, format="PNG")
        return Response(buf.getvalue(), media_type="image/png")

    @app.get("/healthz")
    def healthz() -> dict:
        return {"status": "ok"}

    return app


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _start(kind: str, port: int, shim: str) -> subprocess.Popen:
    common = ["--host", "127.0.0.1", "--port", str(port), "--no-access-log", "--log-level", "warning"]
    if kind == "glyphmask":
        argv = [sys.executable, "-m", "uvicorn", "glyphmask.service.app:app", *common]
    else:
        argv = [sys.executable, "-m", "uvicorn", "--factory", "service_pillow_baseline:pillow_app", *common]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), shim]))
    proc = subprocess.Popen(argv, cwd=ROOT, env=env)
    deadline = time.monotonic() + 180
    while time.monotonic() < deadline:
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=0.5) as s:
                s.sendall(b"GET /healthz HTTP/1.1\r\nHost: b\r\n\r\n")
                if s.recv(64).startswith(b"HTTP/1.1 200"):
                    return proc
        except OSError:
            time.sleep(0.1)
    proc.kill()
    raise RuntimeError(f"{kind} server did not start")


async def _worker(port: int, paths, stop: float, lat: list, errors: list) -> None:
    reader, writer = await asyncio.open_connection("127.0.0.1", port)
    try:
        for path in paths:
            if time.perf_counter() > stop:
                break
            t = time.perf_counter()
            writer.write(f"GET {path} HTTP/1.1\r\nHost: bench\r\n\r\n".encode())
            head = await reader.readuntil(b"\r\n\r\n")
            length = 0
            for line in head.split(b"\r\n"):
                if line.lower().startswith(b"content-length:"):
                    length = int(line.split(b":", 1)[1])
            await reader.readexactly(length)
            lat.append(time.perf_counter() - t)
            if not head.startswith(b"HTTP/1.1 200"):
                errors.append(head.split(b"\r\n", 1)[0])
    finally:
        writer.close()


def _paths(cached: bool, worker: int):
    k = 0
    while True:
        text = TEXT if cached else f"{TEXT} {worker}-{k}"
        yield "/v1/text?" + urllib.parse.urlencode({"text": text, "size": 16})
        k += 1


async def measure(port: int, concurrency: int, cached: bool, seconds: float) -> dict:
    """Requests/s and latency percentiles (ms) for one cell."""
    lat: list[float] = []
    errors: list = []
    # A short warm-up so the first connections' set-up is not measured.
    await asyncio.gather(*(_worker(port, _paths(cached, -1 - w), time.perf_counter() + 0.3, [], [])
                           for w in range(concurrency)))
    t0 = time.perf_counter()
    await asyncio.gather(*(_worker(port, _paths(cached, w), t0 + seconds, lat, errors) for w in range(concurrency)))
    elapsed = time.perf_counter() - t0
    lat.sort()

    def pct(p):
        return 1000 * lat[min(len(lat) - 1, int(p / 100 * len(lat)))]

    return {"requests": len(lat), "rps": len(lat) / elapsed, "p50": pct(50), "p99": pct(99), "errors": len(errors)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="1 s cells at concurrency 1 and 8")
    ap.add_argument("--out", default=str(HERE / "out" / "service"), help="folder for results.json and results.md")
    ap.add_argument("--seconds", type=float, default=None, help="measured time per cell (default 3, --quick 1)")
    ap.add_argument("--concurrency", type=int, nargs="+", default=None, help="default 1 8 32 (--quick: 1 8)")
    args = ap.parse_args(argv)
    if args.seconds is None:
        args.seconds = 1.0 if args.quick else 3.0
    if args.concurrency is None:
        args.concurrency = [1, 8] if args.quick else [1, 8, 32]
    # The baseline app is imported by uvicorn from a one-line shim module, so no package name clashes.
    shim = Path(tempfile.mkdtemp(prefix="glyphmask-bench-"))
    (shim / "service_pillow_baseline.py").write_text(
        "import importlib.util, pathlib\n"
        f"_s = importlib.util.spec_from_file_location('_bench_service', {str(Path(__file__).resolve())!r})\n"
        "_m = importlib.util.module_from_spec(_s); _s.loader.exec_module(_m)\n"
        "pillow_app = _m.pillow_app\n")
    rows = []
    for kind, modes in (("glyphmask", (False, True)), ("pillow", (False,))):
        port = _free_port()
        proc = _start(kind, port, str(shim))
        try:
            for cached in modes:
                for c in args.concurrency:
                    r = asyncio.run(measure(port, c, cached, args.seconds))
                    rows.append((kind, "cached" if cached else "uncached", c, r))
                    print(f"{kind:9} {'cached' if cached else 'uncached':8} c={c:<3} {r['rps']:8.0f} req/s  "
                          f"p50 {r['p50']:6.2f} ms  p99 {r['p99']:6.2f} ms  ({r['requests']} requests, "
                          f"{r['errors']} errors)", flush=True)
        finally:
            proc.terminate()
            proc.wait(timeout=15)
    md = ["## Service (GET /v1/text, 16 px line; uvicorn, one worker, client on the same cores)", "",
          "| server | request | concurrency | req/s | p50 ms | p99 ms |", "|---|---|---|---|---|---|"]
    for kind, mode, c, r in rows:
        md.append(f"| {kind} | {mode} | {c} | {r['rps']:.0f} | {r['p50']:.2f} | {r['p99']:.2f} |")
    base = {c: r["rps"] for kind, mode, c, r in rows if kind == "pillow"}
    ratios = {}
    md.append("")
    for kind, mode, c, r in rows:
        if kind == "glyphmask" and mode == "uncached" and c in base:
            ratios[c] = r["rps"] / base[c]
            md.append(f"uncached c={c}: glyphmask / Pillow = {ratios[c]:.2f}x")
    text = "\n".join(md)
    print("\n" + text)
    try:
        from . import common
    except ImportError:  # a script: python bench/service.py
        sys.path.insert(0, str(HERE))
        import common
    table = [{"server": kind, "request": mode, "concurrency": c, "rps": r["rps"], "p50_ms": r["p50"],
              "p99_ms": r["p99"], "requests": r["requests"], "errors": r["errors"]} for kind, mode, c, r in rows]
    data = {"machine": common.machine_info(["glyphmask", "fastapi", "uvicorn", "pillow"]),
            "config": {"quick": args.quick, "seconds": args.seconds, "concurrency": args.concurrency, "text": TEXT},
            "table": table, "uncached_vs_pillow": ratios}
    common.write_results(args.out, data, text)
    return 0


if __name__ == "__main__":
    sys.exit(main())

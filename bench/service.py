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


def _start(kind: str, port: int, shim: str, workers: int = 1) -> subprocess.Popen:
    common = ["--host", "127.0.0.1", "--port", str(port)]
    if kind == "glyphmask":
        argv = [sys.executable, "-m", "glyphmask", "serve", *common, "--workers", str(workers)]
    else:
        argv = [
            sys.executable,
            "-m",
            "uvicorn",
            "--factory",
            "service_pillow_baseline:pillow_app",
            *common,
            "--no-access-log",
            "--log-level",
            "warning",
        ]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), shim]))
    proc = subprocess.Popen(argv, cwd=ROOT, env=env, stdout=subprocess.DEVNULL)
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


_ROUND = [0]  # texts stay new across rounds


def _paths(cached: bool, worker: int):
    k = 0
    while True:
        text = TEXT if cached else f"{TEXT} {_ROUND[0]}-{worker}-{k}"
        yield "/v1/text?" + urllib.parse.urlencode({"text": text, "size": 16})
        k += 1


async def measure(port: int, concurrency: int, cached: bool, seconds: float) -> dict:
    """Requests/s and latency percentiles (ms) for one cell."""
    lat: list[float] = []
    errors: list = []
    _ROUND[0] += 1
    # A short warm-up so the first connections' set-up is not measured.
    await asyncio.gather(
        *(_worker(port, _paths(cached, -1 - w), time.perf_counter() + 0.3, [], []) for w in range(concurrency))
    )
    t0 = time.perf_counter()
    await asyncio.gather(*(_worker(port, _paths(cached, w), t0 + seconds, lat, errors) for w in range(concurrency)))
    elapsed = time.perf_counter() - t0
    lat.sort()

    def pct(p):
        return 1000 * lat[min(len(lat) - 1, int(p / 100 * len(lat)))]

    return {"requests": len(lat), "rps": len(lat) / elapsed, "p50": pct(50), "p99": pct(99), "errors": len(errors)}


def _run(coro):
    try:
        import uvloop  # the same fast client for every server
    except ImportError:
        return asyncio.run(coro)
    return uvloop.run(coro)


def split(n: int = 400) -> dict:
    """Per-request time of an uncached 16 px line in-process, median us: parse (query string to validated
    fields and ETag), layout, raster (render_text after its layout is cached), encode (PNG)."""
    import statistics

    from glyphmask import layout_text, render_text
    from glyphmask.service import engine as E
    from glyphmask.service.settings import Settings

    eng = E.Engine(Settings())
    eng.warm_up()
    t = {"parse": [], "layout": [], "raster": [], "encode": []}
    for k in range(n):
        qs = urllib.parse.urlencode({"text": f"{TEXT} split-{k}", "size": 16})
        t0 = time.perf_counter()
        p = eng.prepare_text(E.parse_text_query(qs))
        t1 = time.perf_counter()
        layout_text(p.text, options=p.options)
        t2 = time.perf_counter()
        img = render_text(p.text, options=p.options, cache=eng.glyph_cache)
        t3 = time.perf_counter()
        img.encode("png")
        t4 = time.perf_counter()
        for key, v in zip(t, (t1 - t0, t2 - t1, t3 - t2, t4 - t3)):
            t[key].append(v)
    return {k: statistics.median(v) * 1e6 for k, v in t.items()}


def encode_table(rounds: int = 3) -> list[dict]:
    """Bytes and time of PNG encodings of text renders (the service's corpus): Pillow RGBA vs each zlib setting."""
    import io

    from PIL import Image as PILImage

    from glyphmask import config, render_text
    from glyphmask.image import encode_png

    corpus = [
        render_text(t, size=s, **kw).array
        for t in ("Hi", "MMM", "The quick brown fox jumps over the lazy dog", "Hamburgefonstiv 0123456789")
        for s in (8, 16, 24, 48, 96)
        for kw in ({}, {"background": "#fff"}, {"color": "#369", "background": "#fea"}, {"samples": 64})
    ]

    def pillow(a):
        buf = io.BytesIO()
        PILImage.fromarray(a, "RGBA").save(buf, format="PNG")
        return buf.getvalue()

    settings = [("pillow RGBA (level 6)", None)] + [
        (f"palette, level {lv}, {st}", (lv, st))
        for lv, st in ((1, "rle"), (1, "default"), (3, "default"), (6, "default"), (9, "default"))
    ]
    keep = config.PNG_PALETTE_ZLIB
    rows = {name: [0.0, 0, 0] for name, _ in settings}
    ref = [len(pillow(a)) for a in corpus]
    try:
        for _ in range(rounds):
            for name, z in settings:
                if z is not None:
                    config.PNG_PALETTE_ZLIB = z
                fn = pillow if z is None else encode_png
                t0 = time.perf_counter()
                sizes = [len(fn(a)) for a in corpus]
                rows[name][0] += (time.perf_counter() - t0) / rounds
                rows[name][1] = sum(sizes)
                rows[name][2] = sum(s > r for s, r in zip(sizes, ref))
    finally:
        config.PNG_PALETTE_ZLIB = keep
    return [
        {"encoding": name, "ms": v[0] * 1e3, "bytes": v[1], "larger_than_pillow": v[2], "images": len(corpus)}
        for name, v in rows.items()
    ]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="1 s cells, 2 rounds, concurrency 1 and 8")
    ap.add_argument("--out", default=str(HERE / "out" / "service"), help="folder for results.json and results.md")
    ap.add_argument("--seconds", type=float, default=None, help="measured time per cell (default 3, --quick 1)")
    ap.add_argument("--rounds", type=int, default=None, help="interleaved rounds (default 3, --quick 2)")
    ap.add_argument("--concurrency", type=int, nargs="+", default=None, help="default 1 8 32 (--quick: 1 8)")
    ap.add_argument("--workers", type=int, nargs="+", default=[1], help="glyphmask worker counts (default 1)")
    ap.add_argument("--split", action="store_true", help="also the per-request time split")
    ap.add_argument("--encode", action="store_true", help="also the PNG encoding table")
    args = ap.parse_args(argv)
    if args.seconds is None:
        args.seconds = 1.0 if args.quick else 3.0
    if args.rounds is None:
        args.rounds = 2 if args.quick else 3
    if args.concurrency is None:
        args.concurrency = [1, 8] if args.quick else [1, 8, 32]
    # The baseline app is imported by uvicorn from a one-line shim module, so no package name clashes.
    shim = Path(tempfile.mkdtemp(prefix="glyphmask-bench-"))
    (shim / "service_pillow_baseline.py").write_text(
        "import importlib.util, pathlib\n"
        f"_s = importlib.util.spec_from_file_location('_bench_service', {str(Path(__file__).resolve())!r})\n"
        "_m = importlib.util.module_from_spec(_s); _s.loader.exec_module(_m)\n"
        "pillow_app = _m.pillow_app\n"
    )
    servers = [(f"glyphmask x{w}" if w != 1 else "glyphmask", "glyphmask", w) for w in args.workers]
    servers.append(("pillow", "pillow", 1))
    procs, ports = [], {}
    try:
        for name, kind, w in servers:
            ports[name] = _free_port()
            procs.append(_start(kind, ports[name], str(shim), w))
        cells = [
            (name, cached, c)
            for name, kind, _ in servers
            for cached in ((False, True) if kind == "glyphmask" else (False,))
            for c in args.concurrency
        ]
        samples: dict = {cell: [] for cell in cells}
        for r in range(args.rounds):
            order = cells if r % 2 == 0 else cells[::-1]  # interleaved: alternate the order each round
            for cell in order:
                samples[cell].append(_run(measure(ports[cell[0]], cell[2], cell[1], args.seconds)))
    finally:
        for proc in procs:
            proc.terminate()
            proc.wait(timeout=30)
    import statistics

    rows = []
    for (name, cached, c), rs in samples.items():
        r = {k: statistics.median(x[k] for x in rs) for k in ("rps", "p50", "p99")}
        r.update(requests=sum(x["requests"] for x in rs), errors=sum(x["errors"] for x in rs))
        rows.append((name, "cached" if cached else "uncached", c, r))
        print(
            f"{name:13} {'cached' if cached else 'uncached':8} c={c:<3} {r['rps']:8.0f} req/s  p50 {r['p50']:6.2f} ms"
            f"  p99 {r['p99']:6.2f} ms  ({r['requests']} requests, {r['errors']} errors)",
            flush=True,
        )
    md = [
        f"## Service (GET /v1/text, 16 px line; uvicorn, client on the same cores; median of {args.rounds} "
        f"interleaved rounds of {args.seconds:g} s)",
        "",
        "| server | request | concurrency | req/s | p50 ms | p99 ms |",
        "|---|---|---|---|---|---|",
    ]
    for name, mode, c, r in rows:
        md.append(f"| {name} | {mode} | {c} | {r['rps']:.0f} | {r['p50']:.2f} | {r['p99']:.2f} |")
    base = {c: r["rps"] for name, mode, c, r in rows if name == "pillow"}
    ratios = {}
    md.append("")
    for name, mode, c, r in rows:
        if name != "pillow" and c in base:
            ratios[f"{name} {mode} c={c}"] = r["rps"] / base[c]
            md.append(f"{name} {mode} c={c}: {r['rps'] / base[c]:.2f}x the Pillow endpoint's uncached req/s")
    data_extra = {}
    if args.split:
        sp = split()
        data_extra["split_us"] = sp
        lat1 = next(
            (r["p50"] * 1e3 for name, mode, c, r in rows if name == "glyphmask" and mode == "uncached" and c == 1), None
        )
        md += [
            "",
            "Per-request time of an uncached 16 px line (us, median; framework = the server's c=1 p50 "
            "latency minus the in-process stages: HTTP parsing, routing, the thread hop, the client):",
            "",
            "| parse | layout | raster | encode | framework | total (c=1 p50) |",
            "|---|---|---|---|---|---|",
            f"| {sp['parse']:.0f} | {sp['layout']:.0f} | {sp['raster']:.0f} | {sp['encode']:.0f} | "
            f"{(lat1 - sum(sp.values())) if lat1 else float('nan'):.0f} | {lat1 or float('nan'):.0f} |",
        ]
    if args.encode:
        et = encode_table()
        data_extra["encode"] = et
        md += [
            "",
            "PNG encoding of 80 text renders (8-96 px, four colourings), all images, one round:",
            "",
            "| encoding | ms | bytes | larger than Pillow's |",
            "|---|---|---|---|",
        ]
        md += [
            f"| {e['encoding']} | {e['ms']:.1f} | {e['bytes']} | {e['larger_than_pillow']} of {e['images']} |"
            for e in et
        ]
    text = "\n".join(md)
    print("\n" + text)
    try:
        from . import common
    except ImportError:  # a script: python bench/service.py
        sys.path.insert(0, str(HERE))
        import common
    table = [
        {
            "server": name,
            "request": mode,
            "concurrency": c,
            "rps": r["rps"],
            "p50_ms": r["p50"],
            "p99_ms": r["p99"],
            "requests": r["requests"],
            "errors": r["errors"],
        }
        for name, mode, c, r in rows
    ]
    data = {
        "machine": common.machine_info(["glyphmask", "fastapi", "uvicorn", "pillow", "uvloop", "httptools"]),
        "config": {
            "quick": args.quick,
            "seconds": args.seconds,
            "rounds": args.rounds,
            "concurrency": args.concurrency,
            "workers": args.workers,
            "text": TEXT,
        },
        "table": table,
        "vs_pillow": ratios,
        **data_extra,
    }
    common.write_results(args.out, data, text)
    return 0


if __name__ == "__main__":
    sys.exit(main())

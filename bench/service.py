"""Service load benchmark: GET /v1/text on a real uvicorn server against a Pillow ImageDraw baseline.

Both servers run under uvicorn with the same settings (one worker, no access
log) on 127.0.0.1, side by side; the cells (server x cached/uncached x
concurrency) run in interleaved rounds and each figure is the median over the
rounds, so load changes on the shared machine hit both servers alike. wrk
(one thread, keep-alive; a C client, so it takes little of the cores the
servers share with it, where a Python client took as much as the server)
sends a 16 px line at concurrency 1, 8 and 32 for a fixed time per cell and
reports p50, p99 and p99.9 latency. "cached" repeats
one URL (result-cache hit); "uncached" sends a new text every request
(result-cache miss; the glyphs themselves stay cached, as they would in a
real service). The client shares the machine's cores with the server, so
absolute figures are lower than on separate machines.

    python bench/service.py [--quick] [--out DIR] [--seconds 3] [--rounds 3] [--concurrency 1 8 32]
                            [--workers 1 2] [--before DIR] [--split] [--encode]

--quick: 1 s cells, 2 rounds, concurrency 1 and 8 (explicit options still
win). --workers: also measure glyphmask with N worker processes (uncached
and cached, per N). --before DIR: also glyphmask served from another
checkout (one worker) in the same interleaved rounds. --split: the
per-request time split of an uncached request (parse, layout, raster,
encode in-process; framework = the
server's c=1 median latency minus those). --encode: PNG bytes and time per
zlib setting on a corpus of text renders. Writes results.json (machine,
settings, one row per cell) and results.md (the tables) into --out
(default bench/out/service).
"""

from __future__ import annotations

import argparse
import os
import socket
import subprocess
import sys
import tempfile
import time
import urllib.parse
from pathlib import Path

__all__ = ["main", "measure", "pillow_app"]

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


def _start(kind: str, port: int, shim: str, workers: int = 1, root: Path = ROOT) -> subprocess.Popen:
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
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(root), shim]))
    proc = subprocess.Popen(argv, cwd=root, env=env, stdout=subprocess.DEVNULL)
    deadline = time.monotonic() + 900  # a first run compiles the kernels (minutes on shared cores)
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


#: wrk's request generator: a new text per request ("uncached": the round's prefix and a counter) or one URL
#: ("cached"), and a JSON line of the figures at the end (wrk's own summary has no p99.9).
WRK_SCRIPT = r"""
local prefix, cached, k = "", false, 0
function init(args) prefix = args[1]; cached = args[2] == "cached" end
function request()
  k = k + 1
  local text = cached and TEXT or (TEXT .. "%20" .. prefix .. "-" .. k)
  return wrk.format("GET", "/v1/text?size=16&text=" .. text)
end
function done(summary, latency, requests)
  local e = summary.errors
  io.write(string.format(
    '\nWRKJSON {"requests": %d, "us": %d, "errors": %d, "p50": %g, "p99": %g, "p999": %g, "max": %g}\n',
    summary.requests, summary.duration, e.connect + e.read + e.write + e.status + e.timeout,
    latency:percentile(50), latency:percentile(99), latency:percentile(99.9), latency.max))
end
"""

_ROUND = [0]  # texts stay new across rounds and servers


def wrk_path() -> str:
    """The wrk binary (a C load generator: a Python client on the same cores takes as much CPU as the server)."""
    import shutil

    path = shutil.which("wrk")
    if path is None:
        raise SystemExit("bench/service.py needs wrk (https://github.com/wg/wrk; Debian: apt-get install wrk)")
    return path


def _wrk_version() -> str:
    r = subprocess.run([wrk_path(), "--version"], capture_output=True, text=True)
    return ((r.stdout or r.stderr).splitlines() or ["wrk"])[0].strip()


def gc_counts(port: int) -> dict | None:
    """The server's garbage-collector figures from /metrics (glyphmask's GcPauses), None where it has none."""
    import urllib.request

    try:
        text = urllib.request.urlopen(f"http://127.0.0.1:{port}/metrics", timeout=10).read().decode()
    except OSError:
        return None
    out = {}
    for line in text.splitlines():
        if line.startswith("glyphmask_gc_"):
            name, value = line.rsplit(" ", 1)
            out[name] = float(value)
    return out or None


def measure(port: int, concurrency: int, cached: bool, seconds: float, script: Path) -> dict:
    """Requests/s and latency percentiles (ms) for one cell: one wrk thread, ``concurrency`` connections;
    for glyphmask also the gc collections (per generation), their time and those of 5 ms or more."""
    import json

    gc0 = gc_counts(port)
    _ROUND[0] += 1
    argv = [wrk_path(), "-t1", f"-c{concurrency}", f"-d{seconds:g}s", "--timeout", "10s", "-s", str(script)]
    argv += [f"http://127.0.0.1:{port}", "--", f"r{os.getpid()}x{_ROUND[0]}", "cached" if cached else "new"]
    out = subprocess.run(argv, capture_output=True, text=True, timeout=seconds + 60, check=True).stdout
    line = next(x for x in out.splitlines() if x.startswith("WRKJSON "))
    r = json.loads(line[len("WRKJSON ") :])
    ms = {k: r[k] / 1000 for k in ("p50", "p99", "p999", "max")}  # wrk reports microseconds
    out = {"requests": r["requests"], "rps": r["requests"] / (r["us"] / 1e6), **ms, "errors": r["errors"]}
    gc1 = gc_counts(port) if gc0 is not None else None
    if gc1 is not None:
        d = {k: gc1[k] - gc0.get(k, 0.0) for k in gc1}
        out["gc"] = {
            "collections": [int(d.get(f'glyphmask_gc_collections_total{{generation="{g}"}}', 0)) for g in range(3)],
            "ms": 1e3 * sum(v for k, v in d.items() if k.startswith("glyphmask_gc_pause_seconds_total")),
            "long": int(d.get("glyphmask_gc_long_pauses_total", 0)),
            "max_ms_so_far": 1e3 * gc1.get("glyphmask_gc_pause_max_seconds", 0.0),
        }
    return out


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
    ap.add_argument(
        "--before", default=None, help="also serve glyphmask from this checkout (one worker): before/after in one run"
    )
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
    servers = [(f"glyphmask x{w}" if w != 1 else "glyphmask", "glyphmask", w, ROOT) for w in args.workers]
    if args.before:
        servers.append(("glyphmask before", "glyphmask", 1, Path(args.before).resolve()))
    servers.append(("pillow", "pillow", 1, ROOT))
    procs, ports = [], {}
    try:
        for name, kind, w, root in servers:
            ports[name] = _free_port()
            procs.append(_start(kind, ports[name], str(shim), w, root))
        cells = [
            (name, cached, c)
            for name, kind, _, _ in servers
            for cached in ((False, True) if kind == "glyphmask" else (False,))
            for c in args.concurrency
        ]
        script = shim / "bench.lua"
        script.write_text(f"TEXT = {urllib.parse.quote(TEXT)!r}\n" + WRK_SCRIPT)
        for name, *_ in servers:  # connections, the texts' digits and the first requests' allocations
            measure(ports[name], max(args.concurrency), False, 1.0, script)
        samples: dict = {cell: [] for cell in cells}
        for r in range(args.rounds):
            order = cells if r % 2 == 0 else cells[::-1]  # interleaved: alternate the order each round
            for cell in order:
                samples[cell].append(measure(ports[cell[0]], cell[2], cell[1], args.seconds, script))
    finally:
        for proc in procs:
            proc.terminate()
            proc.wait(timeout=30)
    import statistics

    rows = []
    for (name, cached, c), rs in samples.items():
        r = {k: statistics.median(x[k] for x in rs) for k in ("rps", "p50", "p99", "p999")}
        r.update(requests=sum(x["requests"] for x in rs), errors=sum(x["errors"] for x in rs))
        gcs = [x["gc"] for x in rs if "gc" in x]
        if gcs:  # summed over the rounds
            r["gc"] = {
                "collections": [sum(g["collections"][k] for g in gcs) for k in range(3)],
                "ms": sum(g["ms"] for g in gcs),
                "long": sum(g["long"] for g in gcs),
            }
        rows.append((name, "cached" if cached else "uncached", c, r))
        gc_text = (
            f"  gc {r['gc']['collections']} {r['gc']['ms']:.0f} ms, {r['gc']['long']} of 5 ms or more" if gcs else ""
        )
        print(
            f"{name:13} {'cached' if cached else 'uncached':8} c={c:<3} {r['rps']:8.0f} req/s  p50 {r['p50']:6.2f} ms"
            f"  p99 {r['p99']:6.2f} ms  p999 {r['p999']:6.2f} ms  ({r['requests']} requests, {r['errors']} errors)"
            + gc_text,
            flush=True,
        )
    md = [
        f"## Service (GET /v1/text, 16 px line; uvicorn, client on the same cores; median of {args.rounds} "
        f"interleaved rounds of {args.seconds:g} s)",
        "",
        "| server | request | concurrency | req/s | p50 ms | p99 ms | p99.9 ms | gc collections (gen 0/1/2) "
        "| gc ms per 1000 requests | gc pauses >= 5 ms |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, mode, c, r in rows:
        g = r.get("gc")
        gc_cells = (
            f"{'/'.join(map(str, g['collections']))} | {1000 * g['ms'] / max(1, r['requests']):.1f} | {g['long']}"
            if g
            else "- | - | -"
        )
        md.append(
            f"| {name} | {mode} | {c} | {r['rps']:.0f} | {r['p50']:.2f} | {r['p99']:.2f} | {r['p999']:.2f} | {gc_cells} |"
        )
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
            "p999_ms": r["p999"],
            "requests": r["requests"],
            "errors": r["errors"],
            "gc": r.get("gc"),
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
            "client": _wrk_version(),
        },
        "table": table,
        "vs_pillow": ratios,
        **data_extra,
    }
    common.write_results(args.out, data, text)
    return 0


if __name__ == "__main__":
    sys.exit(main())

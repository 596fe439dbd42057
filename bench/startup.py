"""Start-up benchmark: the first run on an empty kernel cache, and every new process on a warm one.

1. First run (``glyphmask serve`` on an empty NUMBA_CACHE_DIR): seconds to the first /healthz 200, each
   kernel's compile time (from the server's progress lines), then the first GET/POST of each kind (default
   font, a variable font off its default location, a CFF font, Arabic, an emoji, outline text, a scene with
   triangles, lines and an even-odd path): status and seconds.
2. New process, warm cache (median and min/max of ``--reps`` fresh processes, interleaved): ``import
   glyphmask``; import + first ``render_text("Hello")``; the ``glyphmask text Hello -o h.png`` CLI; a Pillow
   script drawing the same line (``ImageFont.truetype(DejaVuSans, 16)``, ``ImageDraw.text``); the time to
   /healthz of a warm ``glyphmask serve`` and of the Pillow app. Wall time from the parent (the interpreter's
   own start included), for the library calls the time inside the child after its interpreter started, and
   each process's CPU time (user + system: on a loaded machine the figure that compares). The children run
   with Python's bytecode cached, as an installed package runs (pip compiles it at install; a checkout's first
   import writes it): in the work folder (PYTHONPYCACHEPREFIX), written by an unmeasured first run, whatever
   PYTHONDONTWRITEBYTECODE says here. One more row runs import + first render_text with
   PYTHONDONTWRITEBYTECODE=1 and no such folder: every module of a checkout compiled in every process.

``--cache DIR`` runs part 1 on that cache instead of an empty one (a warm start); ``--quick`` does so on this
environment's cache (fewer repetitions, no server start-up timing in part 2: the test suite's end-to-end check). Run: ``glyphmask bench startup [--quick] [--out DIR]`` or
``python -m bench.startup``.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.parse
import urllib.request
from pathlib import Path

from . import common

__all__ = ["FIRST_REQUESTS", "first_run", "main", "new_process"]

ROOT = Path(__file__).resolve().parents[1]
HERE = Path(__file__).resolve().parent

#: (kind, method, path, body): the first request of each kind after /healthz (the issue's list).
_SCENE = {
    "width": 64,
    "height": 64,
    "background": "#fff",
    "items": [
        {"type": "triangles", "points": [[[2, 2], [30, 4], [6, 28]], [[34, 2], [60, 30], [34, 30]]]},
        {"type": "lines", "segments": [[[2, 40], [60, 50]], [[2, 60], [60, 44]]], "width": 2, "cap": "round"},
        {"type": "path", "d": "M4 34H30V62H4Z M10 40H24V56H10Z", "fill_rule": "evenodd", "color": "#2060c0"},
    ],
}
FIRST_REQUESTS = (
    ("default font", "GET", "/v1/text?" + urllib.parse.urlencode({"text": "Hello"}), None),
    ("variable font wght=700", "GET", "/v1/text?text=Hello&font=InterVariable&variations=wght%3D700", None),
    ("CFF font", "GET", "/v1/text?" + urllib.parse.urlencode({"text": "Hello", "font": "Cantarell-Regular"}), None),
    ("Arabic", "GET", "/v1/text?" + urllib.parse.urlencode({"text": "مرحبا بالعالم"}), None),
    ("emoji", "GET", "/v1/text?" + urllib.parse.urlencode({"text": "Hi \U0001f600"}), None),
    ("outline text", "GET", "/v1/text?text=Hello&stroke_width=1.5&stroke_color=%23f00", None),
    ("WebP", "GET", "/v1/text?text=Hello&format=webp", None),
    ("scene: triangles, lines, even-odd path", "POST", "/v1/scene", _SCENE),
)

PILLOW_SCRIPT = (
    "import time, sys; t = time.perf_counter()\n"
    "from PIL import Image, ImageDraw, ImageFont\n"
    "f = ImageFont.truetype(sys.argv[1], 16)\n"
    "img = Image.new('L', (120, 24)); ImageDraw.Draw(img).text((2, 2), 'Hello', font=f, fill=255)\n"
    "print(time.perf_counter() - t)\n"
)
IMPORT_SCRIPT = "import time; t = time.perf_counter()\nimport glyphmask\nprint(time.perf_counter() - t)\n"
RENDER_SCRIPT = (
    "import time; t = time.perf_counter()\n"
    "import glyphmask\nglyphmask.render_text('Hello')\n"
    "print(time.perf_counter() - t)\n"
)

# The server's progress lines: "  [3] compiling NAME ... 1.2 s" (one process) or "  [text 16] compiled NAME ... 1.2 s"
_KERNEL = re.compile(r"^  \[[^\]]+\] compil(?:ing|ed) ([\w.<>]+) \.\.\. (\d+\.\d) s$", re.M)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _env(cache: str | None = None) -> dict:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])))
    if cache is not None:
        env["NUMBA_CACHE_DIR"] = cache
    return env


def _request(port: int, method: str, path: str, body, timeout: float) -> tuple[int, float]:
    data = json.dumps(body).encode() if body is not None else None
    req = urllib.request.Request(f"http://127.0.0.1:{port}{path}", data=data, method=method)
    if data is not None:
        req.add_header("content-type", "application/json")
    t = time.perf_counter()
    try:
        with urllib.request.urlopen(req, timeout=timeout) as r:
            r.read()
            status = r.status
    except urllib.error.HTTPError as e:
        status = e.code
    return status, time.perf_counter() - t


def _serve(argv: list[str], env: dict, log: Path, port: int, timeout: float) -> tuple[subprocess.Popen, float]:
    """Start a server; (process, seconds until /healthz answered 200). Raises RuntimeError past ``timeout``."""
    t0 = time.perf_counter()
    with open(log, "wb") as fh:
        proc = subprocess.Popen(argv, cwd=ROOT, env=env, stdout=fh, stderr=subprocess.STDOUT)
    while True:
        if proc.poll() is not None:
            raise RuntimeError(f"server exited ({proc.returncode}): {log.read_text(errors='replace')[-2000:]}")
        try:
            if _request(port, "GET", "/healthz", None, 1.0)[0] == 200:
                return proc, time.perf_counter() - t0
        except OSError:
            pass
        if time.perf_counter() - t0 > timeout:
            _stop(proc)
            raise RuntimeError(f"no /healthz within {timeout:g} s: {log.read_text(errors='replace')[-2000:]}")
        time.sleep(0.05)


def _stop(proc: subprocess.Popen) -> None:
    proc.terminate()
    try:
        proc.wait(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


def _glyphmask_serve(port: int) -> list[str]:
    return [sys.executable, "-m", "glyphmask", "serve", "--host", "127.0.0.1", "--port", str(port)]


def _pillow_serve(port: int, shim: str) -> list[str]:
    return [
        sys.executable,
        "-m",
        "uvicorn",
        "--factory",
        "service_pillow_baseline:pillow_app",
        "--app-dir",
        shim,
        "--host",
        "127.0.0.1",
        "--port",
        str(port),
        "--no-access-log",
        "--log-level",
        "warning",
    ]


def _pillow_shim() -> str:
    """A one-module folder uvicorn imports bench/service.py's Pillow app from (no package name clashes)."""
    shim = Path(tempfile.mkdtemp(prefix="glyphmask-bench-startup-"))
    (shim / "service_pillow_baseline.py").write_text(
        "import importlib.util, pathlib\n"
        f"_s = importlib.util.spec_from_file_location('_bench_service', {str(HERE / 'service.py')!r})\n"
        "_m = importlib.util.module_from_spec(_s); _s.loader.exec_module(_m)\n"
        "pillow_app = _m.pillow_app\n"
    )
    return str(shim)


def first_run(cache: str | None, timeout: float, work: Path) -> dict:
    """Part 1: ``glyphmask serve`` on ``cache`` (None: a new empty folder), then the first request of each kind."""
    empty = cache is None
    cache = cache or tempfile.mkdtemp(prefix="glyphmask-cold-cache-", dir=work)
    port, log = _free_port(), work / "first_run_serve.log"
    env = dict(_env(cache), GLYPHMASK_COMPILE_PROGRESS="1")
    proc, ready = _serve(_glyphmask_serve(port), env, log, port, timeout)
    try:
        firsts = []
        for kind, method, path, body in FIRST_REQUESTS:
            status, dt = _request(port, method, path, body, 60.0)
            firsts.append({"kind": kind, "status": status, "s": dt})
    finally:
        _stop(proc)
    text = log.read_text(errors="replace")
    kernels = [{"kernel": m.group(1), "s": float(m.group(2))} for m in _KERNEL.finditer(text)]
    total = re.search(r"glyphmask warmup: compiled (\d+) kernels in (\d+\.\d) s", text)
    if empty:
        shutil.rmtree(cache, ignore_errors=True)
    return {
        "empty_cache": empty,
        "healthz_s": ready,
        "kernels": sorted(kernels, key=lambda k: -k["s"]),
        "compile_cpu_s": sum(k["s"] for k in kernels),
        "warmup_wall_s": float(total.group(2)) if total else None,
        "first_requests": firsts,
    }


def _child(argv: list[str], env: dict) -> tuple[float, float | None, float]:
    """(wall seconds of a new process running argv, the seconds it printed itself or None, its CPU seconds:
    user + system, its own children's included; on a loaded machine the figure that compares)."""
    t = time.perf_counter()
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    r = subprocess.run(argv, cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    wall = time.perf_counter() - t
    if r.returncode:
        raise RuntimeError(f"{argv}: exit {r.returncode}: {r.stderr[-2000:]}")
    try:
        inner = float(r.stdout.strip().splitlines()[-1])
    except (ValueError, IndexError):
        inner = None
    return wall, inner, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)


def new_process(reps: int, work: Path, servers: bool) -> dict:
    """Part 2: fresh processes on the warm cache of this environment, interleaved ``reps`` times."""
    import glyphmask

    font = str(glyphmask.font_dir() / "DejaVuSans.ttf")
    no_bytecode = dict(_env(), PYTHONDONTWRITEBYTECODE="1")
    no_bytecode.pop("PYTHONPYCACHEPREFIX", None)
    env = {k: v for k, v in _env().items() if k != "PYTHONDONTWRITEBYTECODE"}
    env["PYTHONPYCACHEPREFIX"] = str(work / "bytecode")
    png = str(work / "h.png")
    py = sys.executable
    cases = {
        "import glyphmask": ([py, "-c", IMPORT_SCRIPT], env),
        "import + first render_text('Hello')": ([py, "-c", RENDER_SCRIPT], env),
        "the same, no bytecode cache": ([py, "-c", RENDER_SCRIPT], no_bytecode),
        "glyphmask text Hello -o h.png": ([py, "-m", "glyphmask", "text", "Hello", "-o", png], env),
        "Pillow script (truetype + ImageDraw.text)": ([py, "-c", PILLOW_SCRIPT, font], env),
        "python -c pass": ([py, "-c", "pass"], env),
    }
    for argv, case_env in cases.values():  # one unmeasured run each: the kernel cache is warm, the bytecode
        _child(argv, case_env)  # written, the files in the page cache
    shim = _pillow_shim() if servers else None
    samples: dict[str, list] = {k: [] for k in cases}
    if servers:
        samples["glyphmask serve: /healthz"] = []
        samples["Pillow app (FastAPI + uvicorn): /healthz"] = []
    for r in range(reps):
        order = list(samples) if r % 2 == 0 else list(samples)[::-1]
        for name in order:
            if name in cases:
                samples[name].append(_child(*cases[name]))
            else:
                port = _free_port()
                argv = _glyphmask_serve(port) if name.startswith("glyphmask") else _pillow_serve(port, shim)
                proc, ready = _serve(argv, env, work / "warm_serve.log", port, 120.0)
                _stop(proc)
                samples[name].append((ready, None, None))
    if shim:
        shutil.rmtree(shim, ignore_errors=True)
    rows = []
    for name, vals in samples.items():
        walls = [w for w, _, _ in vals]
        inner = [i for _, i, _ in vals if i is not None]
        cpu = [c for _, _, c in vals if c is not None]
        rows.append(
            {
                "case": name,
                "wall_median_s": statistics.median(walls),
                "wall_min_s": min(walls),
                "wall_max_s": max(walls),
                "inner_median_s": statistics.median(inner) if inner else None,
                "cpu_median_s": statistics.median(cpu) if cpu else None,
                "reps": len(walls),
            }
        )
    return {"reps": reps, "rows": rows}


def markdown(data: dict) -> str:
    md = ["# Start-up", ""]
    fr = data.get("first_run")
    if fr:
        cache = "an empty kernel cache" if fr["empty_cache"] else "a given (warm) cache"
        md += [
            f"## First run: `glyphmask serve` on {cache}",
            "",
            f"/healthz after **{fr['healthz_s']:.1f} s**"
            + (f" (parallel warm-up {fr['warmup_wall_s']:.1f} s wall)" if fr["warmup_wall_s"] is not None else "")
            + f"; kernels compiled: {len(fr['kernels'])}, {fr['compile_cpu_s']:.1f} s of compile in all.",
            "",
            "| first request | status | s |",
            "| --- | --- | --- |",
        ]
        md += [f"| {r['kind']} | {r['status']} | {r['s']:.3f} |" for r in fr["first_requests"]]
        if fr["kernels"]:
            md += ["", "| kernel (slowest 15) | compile s |", "| --- | --- |"]
            md += [f"| {k['kernel']} | {k['s']:.1f} |" for k in fr["kernels"][:15]]
        md.append("")
    np_ = data.get("new_process")
    if np_:
        md += [
            f"## New process, warm cache (median of {np_['reps']}, interleaved)",
            "",
            "| case | wall median s | min | max | inside the process s | CPU median s |",
            "| --- | --- | --- | --- | --- | --- |",
        ]
        for r in np_["rows"]:
            inner = f"{r['inner_median_s']:.3f}" if r["inner_median_s"] is not None else ""
            cpu = f"{r['cpu_median_s']:.3f}" if r.get("cpu_median_s") is not None else ""
            md.append(
                f"| {r['case']} | {r['wall_median_s']:.3f} | {r['wall_min_s']:.3f} | {r['wall_max_s']:.3f} | {inner}"
                f" | {cpu} |"
            )
    return "\n".join(md)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--quick",
        action="store_true",
        help="part 1 on this environment's (warm) cache unless --cache, 3 repetitions, no server timing in part 2",
    )
    ap.add_argument("--out", default=str(HERE / "out" / "startup"), help="folder for results.json and results.md")
    ap.add_argument("--reps", type=int, default=None, help="fresh processes per case (default 7, --quick 3)")
    ap.add_argument("--cache", default=None, help="run part 1 on this kernel cache instead of an empty one")
    ap.add_argument("--no-first-run", action="store_true", help="leave out part 1")
    ap.add_argument("--timeout", type=float, default=900.0, help="seconds part 1 may wait for /healthz")
    args = ap.parse_args(argv)
    reps = args.reps or (3 if args.quick else 7)
    if args.quick and args.cache is None:
        import glyphmask.warmup

        args.cache = glyphmask.warmup.cache_dir() or None
    if reps < 1:
        ap.error(f"--reps: got {reps}, expected >= 1")
    work = Path(tempfile.mkdtemp(prefix="glyphmask-bench-startup-"))
    try:
        data: dict = {"machine": common.machine_info(["glyphmask", "numba", "fastapi", "uvicorn", "pillow"])}
        if not args.no_first_run:
            data["first_run"] = first_run(args.cache, args.timeout, work)
        data["new_process"] = new_process(reps, work, servers=not args.quick)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    md = markdown(data)
    common.write_results(args.out, data, md)
    print(md)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""No silent waits: the CLI and serve (also with workers) say when numba compiles (first run only); glyphmask
warmup compiles ahead of time."""

import io
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import textwrap
import time
import urllib.error
import urllib.parse
import urllib.request

import numba
import numpy as np

from glyphmask.warmup import cache_dir, compile_progress, reports_compiles
from live_server import ROOT, free_port, running_server

KERNEL_LINE = re.compile(r"^  \[1\] compiling [\w.]+ \.\.\. \d+\.\d s$", re.M)  # one kernel, then its time


def glyphmask(*argv, cache_dir=None):
    env = dict(os.environ, GLYPHMASK_COMPILE_PROGRESS="1")  # stderr is a pipe here, not a terminal
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = str(cache_dir)
    r = subprocess.run([sys.executable, "-m", "glyphmask", *argv], capture_output=True, text=True, env=env, timeout=600)
    assert r.returncode == 0, r.stderr
    return r.stderr


def test_compile_progress_reports_cache_misses_only():
    @numba.njit(cache=False)
    def inner(x):
        return x * 2

    @numba.njit(cache=False)
    def outer(a):
        s = 0.0
        for v in a:
            s += inner(v)
        return s

    out = io.StringIO()
    with compile_progress(out, "demo") as p:
        assert outer(np.arange(3.0)) == 6.0
    text = out.getvalue()
    assert p.compiled == 1 and p.names == ["test_warmup.test_compile_progress_reports_cache_misses_only.<locals>.outer"]
    assert text.startswith("demo: compiling kernels (first run only; numba caches them in ")
    assert "[1] compiling test_warmup.test_compile_progress" in text and "demo: compiled 1 kernels in " in text
    assert "inner" not in text  # compiled inside outer's compilation: one line, not two
    out = io.StringIO()
    with compile_progress(out) as p:  # compiled already: nothing to say
        outer(np.arange(4.0))
    assert p.compiled == 0 and out.getvalue() == ""


def test_reports_compiles_on_a_terminal_for_serve_or_when_asked(monkeypatch):
    monkeypatch.delenv("GLYPHMASK_COMPILE_PROGRESS", raising=False)
    monkeypatch.setattr(sys, "stderr", io.StringIO())  # not a terminal
    assert reports_compiles("serve") and not reports_compiles("text")
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True, raising=False)
    assert reports_compiles("text")
    monkeypatch.setenv("GLYPHMASK_COMPILE_PROGRESS", "0")
    assert not reports_compiles("serve") and not reports_compiles("text")


def test_first_run_says_it_compiles_and_warmup_leaves_nothing(tmp_path):
    # A fresh cache folder, the fill path at 64 samples only (the whole warmup compiles for about a minute;
    # test_full_warmup covers it on the suite's shared cache).
    cache = tmp_path / "numba-cache"
    png = str(tmp_path / "x.png")
    err = glyphmask(
        "fill", "M 2 2 L 14 3 L 6 13 Z", "--size", "16x16", "--quality", "mask64", "-o", png, cache_dir=cache
    )
    assert err.startswith(f"glyphmask: compiling kernels (first run only; numba caches them in {cache}")
    assert KERNEL_LINE.search(err) and "glyphmask: compiled " in err  # names whatever kernels fill uses today

    err = glyphmask("warmup", "--only", "fill", "--samples", "64", cache_dir=cache)
    lines = err.splitlines()
    assert lines[0] == f"glyphmask warmup: fill at 64 samples (numba cache: {cache})"
    assert KERNEL_LINE.search(err), err
    assert any(ln.startswith("  fill 64 samples: compiled ") for ln in lines), err
    assert lines[-1].startswith("glyphmask warmup: compiled ")

    err = glyphmask("warmup", "--only", "fill", "--samples", "64", cache_dir=cache)
    assert "compiling" not in err and err.splitlines()[-1].startswith("glyphmask warmup: nothing to compile")
    # everything the fill command reaches is now cached: it runs silently
    assert (
        glyphmask(
            "fill",
            "M 1 1 L 15 2 L 8 15 Z",
            "--size",
            "16x16",
            "--quality",
            "mask64",
            "--fill-rule",
            "evenodd",
            "-o",
            png,
            cache_dir=cache,
        )
        == ""
    )


def test_full_warmup_then_nothing_to_compile(tmp_path):
    # The suite's own cache folder (inherited NUMBA_CACHE_DIR): the earlier tests compiled most kernels into it,
    # so this costs little, and whatever it compiles the later tests load.
    err = glyphmask("warmup")
    for step in ("fill", "text", "scene"):
        for n in (16, 64):
            assert f"  {step} {n} samples: " in err, err
    err = glyphmask("warmup")
    assert "compiling" not in err, f"kernels compiled again although cached (not cacheable?):\n{err}"
    assert err.splitlines()[-1].startswith("glyphmask warmup: nothing to compile, every kernel is in the cache")
    # the CLI's text and scene paths are among what warmup compiled: they run silently
    assert glyphmask("text", "Warm up", "--samples", "64", "--background", "#fff", "-o", str(tmp_path / "t.png")) == ""
    (tmp_path / "s.json").write_text(
        '{"width": 24, "height": 24, "items": [{"type": "line", "from": [2, 2], '
        '"to": [20, 18], "width": 3, "cap": "round"}]}'
    )
    assert glyphmask("scene", str(tmp_path / "s.json"), "-o", str(tmp_path / "s.png")) == ""


def test_serve_with_workers_compiles_once_before_them_with_progress(tmp_path):
    # The suite's cache, less one kernel every worker's warm-up reaches (layout._place, all its signatures):
    # each signature must be compiled, reported, once, before the workers start (each worker used to compile
    # them again, silently), though several warm-up processes reach it.
    cache = tmp_path / "numba-cache"
    shutil.copytree(cache_dir(), cache)
    dropped = list(cache.glob("*/layout._place-*"))
    for p in dropped:
        p.unlink()
    for p in cache.glob("glyphmask-warm-*"):  # no longer complete
        p.unlink()
    port, log = free_port(), tmp_path / "serve.log"
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache), GLYPHMASK_COMPILE_PROGRESS="1")
    with open(log, "wb") as fh:  # a file, not a pipe: nothing blocks or is lost before it is read
        proc = subprocess.Popen(
            [sys.executable, "-m", "glyphmask", "serve", "--port", str(port), "--workers", "2"],
            cwd=ROOT,
            env=env,
            stdout=fh,
            stderr=subprocess.STDOUT,
        )
        try:
            deadline = time.monotonic() + 400  # a cold cache compiles everything first
            while True:
                assert proc.poll() is None and time.monotonic() < deadline, log.read_text()
                try:
                    with urllib.request.urlopen(f"http://127.0.0.1:{port}/v1/text?text=warm", timeout=5) as r:
                        assert r.status == 200
                        break
                except OSError:
                    time.sleep(0.2)
        finally:
            proc.send_signal(signal.SIGINT)
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
    out = log.read_text(errors="replace")
    before, after = out.split("Started parent process", 1)  # uvicorn's line as it starts the workers
    assert before.count("glyphmask warmup: ") >= 2, out  # the parallel warm-up: what it runs, what it compiled
    # once per signature (one machine-code file each), by one of its processes (the others wait for it:
    # kernels/_numbacache.py), reported as it ends
    # (the suite may have compiled signatures the warm-up does not reach: count what the warm-up wrote)
    compiled = len(list(cache.glob("*/layout._place-*.nbc")))
    assert 1 <= compiled <= sum(p.suffix == ".nbc" for p in dropped)
    assert len(re.findall(r"^  \[\w+ \d+\] compiled layout\._place \.\.\. \d+\.\d s$", before, re.M)) == compiled, out
    assert "compiling" not in after and "compiled" not in after, out  # the workers loaded the kernels


def test_processes_missing_one_kernel_compile_it_once(tmp_path):
    # Two processes on one empty cache call the same kernel; the first holds its compile lock while it compiles
    # (stretched by a sleeping compile listener), the second waits and loads it: one compile, not two.
    (tmp_path / "kern.py").write_text(
        textwrap.dedent(
            """
            import sys, time
            from numba.core import event
            from glyphmask.kernels._jit import jit

            @jit
            def twice(x):
                return 2 * x

            class Slow(event.Listener):
                def on_start(self, ev):
                    print("compiling", flush=True)
                    time.sleep(float(sys.argv[1]))
                def on_end(self, ev):
                    pass

            compiled = []
            event.register("numba:compile", Slow())
            event.register("numba:compile", type("L", (event.Listener,), {
                "on_start": lambda self, ev: compiled.append(1), "on_end": lambda self, ev: None})())
            assert twice(21) == 42
            print("compiled", len(compiled), flush=True)
            """
        )
    )
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"), PYTHONPATH=f"{ROOT}{os.pathsep}{tmp_path}")
    first = subprocess.Popen(
        [sys.executable, str(tmp_path / "kern.py"), "3"], env=env, stdout=subprocess.PIPE, text=True
    )
    assert first.stdout.readline().strip() == "compiling"  # it holds the lock now
    second = subprocess.run(
        [sys.executable, str(tmp_path / "kern.py"), "0"], env=env, capture_output=True, text=True, timeout=120
    )
    out, _ = first.communicate(timeout=120)
    assert first.returncode == 0 and second.returncode == 0, second.stderr
    assert out.strip().splitlines()[-1] == "compiled 1"
    assert second.stdout.strip().splitlines() == ["compiled 0"], second.stdout  # waited, then loaded


#: The first request of each kind (issue 22): (what, method, path, JSON body).
FIRST_REQUESTS = [
    ("default font", "GET", "/v1/text?text=Hello", None),
    ("a variable font off its default", "GET", "/v1/text?text=Hello&font=InterVariable&variations=wght%3D700", None),
    ("a CFF font", "GET", "/v1/text?text=Hello&font=Cantarell-Regular", None),
    ("Arabic", "GET", "/v1/text?" + urllib.parse.urlencode({"text": "مرحبا بالعالم"}), None),
    ("an emoji", "GET", "/v1/text?" + urllib.parse.urlencode({"text": "Hi \U0001f600"}), None),
    ("outline text", "GET", "/v1/text?text=Hello&stroke_width=1.5&stroke_color=%23f00", None),
    ("WebP at 64 samples", "GET", "/v1/text?text=Hello&format=webp&samples=64", None),
    (
        "a scene with triangles, lines and an even-odd path",
        "POST",
        "/v1/scene",
        {
            "width": 48,
            "height": 48,
            "items": [
                {"type": "triangles", "points": [[[2, 2], [30, 4], [6, 28]], [[34, 2], [46, 30], [30, 30]]]},
                {"type": "lines", "segments": [[[2, 40], [46, 44]], [[2, 46], [46, 34]]], "width": 2, "cap": "round"},
                {"type": "path", "d": "M4 4H40V40H4Z M10 10H30V30H10Z", "fill_rule": "evenodd", "color": "#2060c0"},
            ],
        },
    ),
]


def test_first_request_of_each_kind_on_an_empty_cache(tmp_path, empty_suite_cache):
    # glyphmask serve on an empty kernel cache reports ready only once every kernel a request can reach is
    # compiled (in parallel processes), so the first request of each kind answers 200 and compiles nothing.
    # It shares its compile with the rest of the suite: on a fresh machine (CI) the suite's cache folder was
    # empty as the session started (tests/conftest.py; it runs this test first, after a collection that
    # compiles a few glyf kernels) and the later tests load what it compiled; elsewhere it compiles into an
    # empty folder of its own.
    cache = empty_suite_cache or tmp_path / "numba-cache"
    env = {"NUMBA_CACHE_DIR": str(cache), "GLYPHMASK_COMPILE_PROGRESS": "1"}
    with running_server(env=env, start_timeout=1200) as (port, proc):
        answers = []
        for what, method, path, body in FIRST_REQUESTS:
            data = json.dumps(body).encode() if body is not None else None
            req = urllib.request.Request(f"http://127.0.0.1:{port}{path}", data=data, method=method)
            req.add_header("content-type", "application/json")
            t = time.perf_counter()
            try:
                with urllib.request.urlopen(req, timeout=60) as r:
                    answers.append((what, r.status, r.headers["content-type"], time.perf_counter() - t))
            except urllib.error.HTTPError as e:
                answers.append((what, e.code, e.read().decode(errors="replace"), time.perf_counter() - t))
        proc.send_signal(signal.SIGINT)
        log = proc.stdout.read().decode(errors="replace")  # to EOF: the server has stopped
    assert [a[:2] for a in answers] == [(a[0], 200) for a in answers], (answers, log)
    assert "glyphmask warmup: compiled " in log, log  # the cache was empty: the kernels compiled before ready
    ready = log.index("Application startup complete")
    assert "compil" not in log[ready:], log[ready:]  # no request compiled a kernel
    print("\nfirst requests:", ", ".join(f"{a[0]} {a[3]:.2f} s" for a in answers))

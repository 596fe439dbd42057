"""The ``glyphmask serve`` command: run the service under uvicorn (uvloop and httptools where installed).

Server-side timeouts and limits (the body read timeout and every per-request
budget live in the app, see settings.py):

- idle keep-alive connections close after ``KEEP_ALIVE_S`` seconds;
- at most ``MAX_CONNECTIONS`` connections at once per worker (503 beyond);
- malformed HTTP gets a JSON 400 (``{"error": "bad_request", ...}``) instead of uvicorn's plain text.

uvicorn has no timeout for a client that sends its request line and headers
slowly: behind the internet, run a proxy that buffers requests (nginx:
``client_header_timeout``, ``client_body_timeout``, ``proxy_request_buffering on``).

Kernels: no request waits for a compile. /healthz answers 503 ``starting``
until every kernel a request can reach is loaded (``Engine.warm_up``, in each
worker, from numba's cache). On a cache that a complete ``glyphmask warmup``
has not filled (``glyphmask.warmup.is_warm``), this process first runs that
warm-up in one new process per CPU core, which compile on every core and
report each kernel (first run only), before uvicorn starts; the workers then
load the kernels. Why ready-when-all-compiled rather than serving some kinds
early: see docs/deploy.md ("Start-up").
"""

from __future__ import annotations

import os
import sys

__all__ = ["KEEP_ALIVE_S", "MAX_CONNECTIONS", "add_serve_subcommand", "run", "serve_command", "warm_before_serving"]

KEEP_ALIVE_S = 5
MAX_CONNECTIONS = 1000


def _json_error_protocol():
    """The JSON-error httptools protocol (glyphmask.service.protocol); None without httptools (uvicorn's own
    protocol and its plain-text 400)."""
    try:
        from .protocol import JSONErrorHttpTools
    except ImportError:
        return None
    return JSONErrorHttpTools


def warm_before_serving() -> None:
    """Compile every kernel ``Engine.warm_up`` reaches (and the library's warm-up, glyphmask.warmup) in one
    process per CPU core, unless a complete warm-up already filled the cache; compilations are reported on
    stderr (GLYPHMASK_COMPILE_PROGRESS=0: silent). A failure is reported and left to the workers' own
    warm-up (each compiles what it misses; the cache's compile locks keep them from compiling one kernel
    twice)."""
    from glyphmask.warmup import default_jobs, is_warm, reports_compiles, warmup

    if is_warm():
        return
    stream = sys.stderr if reports_compiles("serve") else open(os.devnull, "w")
    try:
        warmup(jobs=default_jobs(), stream=stream)
    except Exception as e:  # noqa: BLE001 - the service can still start: its own warm-up compiles
        print(
            f"glyphmask serve: the parallel warm-up failed ({type(e).__name__}: {e}); each worker compiles what it needs",
            file=sys.stderr,
            flush=True,
        )


def run(
    host: str = "127.0.0.1", port: int = 8000, workers: int = 1, fonts: str | None = None, log_level: str = "info"
) -> int:
    """Serve ``glyphmask.service.app:app`` with uvicorn; ``fonts`` overrides GLYPHMASK_FONTS (for every worker)."""
    import importlib.util

    if importlib.util.find_spec("uvicorn") is None:
        raise ValueError("serve: the service extra is not installed: pip install 'glyphmask[service]'")

    if fonts is not None:
        if not os.path.isdir(fonts):
            raise ValueError(f"--fonts: {fonts!r} is not a folder")
        # Through the environment: with --workers N each worker process builds its own app from it.
        os.environ["GLYPHMASK_FONTS"] = os.path.abspath(fonts)
    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
        raise ValueError(f"--port: got {port!r}, expected 0..65535")
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"--workers: got {workers!r}, expected an integer >= 1")
    made = None  # the metrics folder this call made, removed when the server stops
    if workers > 1 and not os.environ.get("GLYPHMASK_METRICS_DIR"):
        import tempfile

        # every worker reads and writes its counters there, so /metrics reports all of them
        made = os.environ["GLYPHMASK_METRICS_DIR"] = tempfile.mkdtemp(prefix="glyphmask-metrics-")
    try:
        _serve(host, port, workers, log_level)
    finally:
        if made is not None:
            import shutil

            shutil.rmtree(made, ignore_errors=True)
    return 0


def _serve(host: str, port: int, workers: int, log_level: str) -> None:
    import uvicorn

    warm_before_serving()
    uvicorn.run(
        "glyphmask.service.app:app",
        host=host,
        port=port,
        workers=workers,
        log_level=log_level,
        access_log=False,  # /metrics counts requests; a log line each would cost more than a cached render
        http=_json_error_protocol() or "auto",
        timeout_keep_alive=KEEP_ALIVE_S,
        limit_concurrency=MAX_CONNECTIONS,
    )


def serve_command(args) -> int:
    """Run ``glyphmask serve``: args.host, args.port, args.workers, args.fonts (argparse namespace)."""
    return run(args.host, args.port, args.workers, args.fonts)


def add_serve_subcommand(subparsers) -> None:
    """Add ``glyphmask serve [--host] [--port] [--workers] [--fonts]`` to an argparse subparsers object."""
    s = subparsers.add_parser("serve", help="run the HTTP rendering service (uvicorn)")
    s.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1)")
    s.add_argument("--port", type=int, default=8000, help="TCP port (default 8000)")
    s.add_argument("--workers", type=int, default=1, help="worker processes (default 1)")
    s.add_argument("--fonts", default=None, help="folder of fonts to serve (default: the bundled fonts)")
    s.set_defaults(run=serve_command)


if __name__ == "__main__":  # python -m glyphmask.service.serve [--host ...]: the same command before cli.py wires it
    import argparse
    import sys

    p = argparse.ArgumentParser(prog="python -m glyphmask.service.serve")
    add_serve_subcommand(p.add_subparsers(dest="command", required=False))
    a = p.parse_args(["serve", *sys.argv[1:]])
    sys.exit(serve_command(a))

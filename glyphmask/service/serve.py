"""The ``glyphmask serve`` command: run the service under uvicorn (uvloop and httptools where installed).

Server-side timeouts and limits (the body read timeout and every per-request
budget live in the app, see settings.py):

- idle keep-alive connections close after ``KEEP_ALIVE_S`` seconds;
- at most ``MAX_CONNECTIONS`` connections at once per worker (503 beyond);
- malformed HTTP gets a JSON 400 (``{"error": "bad_request", ...}``) instead of uvicorn's plain text.

uvicorn has no timeout for a client that sends its request line and headers
slowly: behind the internet, run a proxy that buffers requests (nginx:
``client_header_timeout``, ``client_body_timeout``, ``proxy_request_buffering on``).

Kernels: every worker loads the fonts and warms the kernels before it serves
(``Engine.warm_up``). With one worker that happens in this process, where the
command line reports any compilation (first run only, glyphmask.warmup). With
``--workers N`` the workers are new processes that would each compile the same
kernels at once, silently; so first one child process warms them, reporting
its compilations, and the workers then load them from numba's cache.
"""

from __future__ import annotations

import contextlib
import json
import os
import subprocess
import sys

__all__ = ["run", "serve_command", "add_serve_subcommand", "warm_kernels", "KEEP_ALIVE_S", "MAX_CONNECTIONS"]

KEEP_ALIVE_S = 5
MAX_CONNECTIONS = 1000


def _bad_request(msg: str) -> bytes:
    body = json.dumps({"error": "bad_request", "detail": f"request: {msg} (malformed HTTP)"}).encode()
    return (
        b"HTTP/1.1 400 Bad Request\r\ncontent-type: application/json\r\nconnection: close\r\n"
        b"content-length: " + str(len(body)).encode() + b"\r\n\r\n" + body
    )


try:  # uvicorn's httptools protocol, answering malformed requests in the service's JSON error form
    from uvicorn.protocols.http.httptools_impl import HttpToolsProtocol

    class JSONErrorHttpTools(HttpToolsProtocol):
        def send_400_response(self, msg: str) -> None:
            self.transport.write(_bad_request(msg))
            self.transport.close()
except ImportError:  # no httptools (or no uvicorn): uvicorn's own protocol and its plain-text 400
    JSONErrorHttpTools = None  # type: ignore[assignment,misc]


def warm_kernels() -> None:
    """What each worker's start-up does (fonts from the environment's settings, ``Engine.warm_up``), reporting
    compilations on stderr as ``glyphmask serve`` does (first run only; see glyphmask.warmup)."""
    from glyphmask.warmup import compile_progress, reports_compiles

    from .engine import Engine
    from .settings import Settings

    with compile_progress(label="glyphmask serve") if reports_compiles("serve") else contextlib.nullcontext():
        Engine(Settings.from_env()).warm_up()


def _warm_before_workers(workers: int) -> None:
    """Compile the kernels once, in a child process (so that this supervisor does not keep them in memory),
    before ``workers`` processes start and load them from the cache."""
    r = subprocess.run(
        [sys.executable, "-c", f"from {__package__}.serve import warm_kernels; warm_kernels()"], env=dict(os.environ)
    )
    if r.returncode:
        print(
            f"glyphmask serve: warming the kernels before {workers} workers failed (exit status {r.returncode}); "
            "each worker compiles what it needs",
            file=sys.stderr,
            flush=True,
        )


def run(
    host: str = "127.0.0.1", port: int = 8000, workers: int = 1, fonts: str | None = None, log_level: str = "info"
) -> int:
    """Serve ``glyphmask.service.app:app`` with uvicorn; ``fonts`` overrides GLYPHMASK_FONTS (for every worker)."""
    try:
        import uvicorn
    except ImportError:
        raise ValueError("serve: the service extra is not installed: pip install 'glyphmask[service]'") from None

    if fonts is not None:
        if not os.path.isdir(fonts):
            raise ValueError(f"--fonts: {fonts!r} is not a folder")
        # Through the environment: with --workers N each worker process builds its own app from it.
        os.environ["GLYPHMASK_FONTS"] = os.path.abspath(fonts)
    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
        raise ValueError(f"--port: got {port!r}, expected 0..65535")
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"--workers: got {workers!r}, expected an integer >= 1")
    if workers > 1:  # every worker reads and writes its counters there, so /metrics reports all of them
        import tempfile

        os.environ.setdefault("GLYPHMASK_METRICS_DIR", tempfile.mkdtemp(prefix="glyphmask-metrics-"))
        _warm_before_workers(workers)
    uvicorn.run(
        "glyphmask.service.app:app",
        host=host,
        port=port,
        workers=workers,
        log_level=log_level,
        access_log=False,  # /metrics counts requests; a log line each would cost more than a cached render
        http=JSONErrorHttpTools or "auto",
        timeout_keep_alive=KEEP_ALIVE_S,
        limit_concurrency=MAX_CONNECTIONS,
    )
    return 0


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

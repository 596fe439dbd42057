"""A real `glyphmask serve` on 127.0.0.1 for the tests that need one (service, soak, browser)."""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def running_server(env: dict | None = None, argv=None, start_timeout: float = 180.0):
    """Start the server (``argv(port)``, default ``glyphmask serve``), wait for /healthz, yield (port, proc);
    stop it with uvicorn's graceful shutdown (SIGINT), killing it if that takes over 15 s."""
    port = free_port()
    cmd = (
        argv(port) if argv else [sys.executable, "-m", "glyphmask", "serve", "--host", "127.0.0.1", "--port", str(port)]
    )
    full_env = dict(
        os.environ, **(env or {}), PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))
    )
    proc = subprocess.Popen(cmd, cwd=ROOT, env=full_env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    deadline = time.monotonic() + start_timeout  # a fresh machine compiles the numba kernels first
    try:
        while True:
            if proc.poll() is not None:
                pytest.fail(f"server exited ({proc.returncode}):\n{proc.stdout.read().decode(errors='replace')}")
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/healthz", timeout=1) as r:
                    if r.status == 200:
                        break
            except OSError:
                pass
            if time.monotonic() > deadline:
                pytest.fail(f"server did not answer /healthz within {start_timeout:g} s")
            time.sleep(0.1)
        yield port, proc
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        proc.stdout.close()

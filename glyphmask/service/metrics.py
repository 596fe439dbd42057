"""Service metrics: request counters and latency histograms, written in the Prometheus text format.

Hand-written (no prometheus_client dependency); one registry per app. Label
values are bounded by construction: routes are templates ("unmatched" for
anything else), methods are the standard ones ("other" for any other token),
statuses are what the app sends.

Several worker processes (``glyphmask serve --workers N``) share a folder
(``GLYPHMASK_METRICS_DIR``): each writes a snapshot of its counters there once
a second and whenever it answers /metrics, which sums every live worker's
latest snapshot with its own live counts.

>>> m = Metrics()
>>> m.observe("/healthz", "GET", 200, 0.002)
>>> 'glyphmask_http_requests_total{route="/healthz",method="GET",status="200"} 1' in m.render({})
True
"""

from __future__ import annotations

import bisect
import gc
import json
import os
import threading
import time
from collections import defaultdict
from pathlib import Path
from typing import Callable

__all__ = ["Metrics", "GcPauses", "BUCKETS", "METHODS"]

#: HTTP methods counted under their own name; any other token is counted as "other".
METHODS = frozenset({"GET", "HEAD", "POST", "PUT", "DELETE", "PATCH", "OPTIONS", "TRACE", "CONNECT"})

#: Latency histogram bucket bounds, seconds (a cached image is well under a millisecond).
BUCKETS = (0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 5.0, 10.0)


def _labels(**kv) -> str:
    return "{" + ",".join(f'{k}="{_escape(str(v))}"' for k, v in kv.items()) + "}"


def _escape(v: str) -> str:
    return v.replace("\\", "\\\\").replace("\n", "\\n").replace('"', '\\"')


class GcPauses:
    """How long the cyclic garbage collector stopped the process, per generation (a gc callback).

    A collection holds the GIL for its whole run, so every request in the process waits it out: the
    service's tail latency is read here (``glyphmask_gc_*`` metrics; bench/service.py reports them).
    """

    #: A pause this long or longer is counted on its own (a request's budget at the p99, see docs/service.md).
    LONG_S = 0.005

    def __init__(self):
        self.collections = [0, 0, 0]
        self.seconds = [0.0, 0.0, 0.0]
        self.long = 0
        self.max_s = 0.0
        self._t0 = 0.0

    def install(self) -> "GcPauses":
        if self._callback not in gc.callbacks:
            gc.callbacks.append(self._callback)
        return self

    def uninstall(self) -> None:
        if self._callback in gc.callbacks:
            gc.callbacks.remove(self._callback)

    def _callback(self, phase: str, info: dict) -> None:  # runs with the GIL held: no lock needed
        if phase == "start":
            self._t0 = time.perf_counter()
            return
        dt = time.perf_counter() - self._t0
        g = info["generation"]
        self.collections[g] += 1
        self.seconds[g] += dt
        self.long += dt >= self.LONG_S
        self.max_s = max(self.max_s, dt)

    def values(self) -> dict:
        """Metric name -> (type, help, value) as Metrics.render takes them."""
        gens = [("generation", str(g)) for g in range(3)]
        return {
            "glyphmask_gc_collections_total": (
                "counter", "Cyclic garbage collections.", dict(zip(gens, self.collections)),
            ),
            "glyphmask_gc_pause_seconds_total": (
                "counter", "Time the process stood still in collections.", dict(zip(gens, self.seconds)),
            ),
            "glyphmask_gc_long_pauses_total": ("counter", f"Collections of {self.LONG_S:g} s or more.", self.long),
            "glyphmask_gc_pause_max_seconds": ("gauge", "The longest collection.", self.max_s),
        }  # fmt: skip


class Metrics:
    """Thread-safe counters; ``render(gauges)`` adds point-in-time values (cache sizes) read by the caller."""

    def __init__(self, shared_dir: str | None = None, values: Callable[[], dict] | None = None):
        self._lock = threading.Lock()
        self._requests: dict[tuple, int] = defaultdict(int)
        self._hist: dict[str, list] = {}
        self.counters: dict[str, int] = defaultdict(int)
        self._values = values or dict
        self.shared = Path(shared_dir) if shared_dir else None
        if self.shared is not None:
            threading.Thread(target=self._publish_forever, name="glyphmask-metrics", daemon=True).start()

    # -- sharing between worker processes -------------------------------------------------------

    def snapshot(self) -> dict:
        with self._lock:
            return {
                "requests": [[*k, n] for k, n in self._requests.items()],
                "hist": {r: [list(c), t, n] for r, (c, t, n) in self._hist.items()},
                "counters": dict(self.counters),
                "values": {
                    k: [kind, h, [[list(l), n] for l, n in v.items()] if isinstance(v, dict) else v]
                    for k, (kind, h, v) in self._values().items()
                },
            }

    def publish(self) -> None:
        if self.shared is None:
            return
        path = self.shared / f"{os.getpid()}.json"
        tmp = path.with_suffix(".tmp")
        tmp.write_text(json.dumps(self.snapshot()))
        os.replace(tmp, path)  # readers see a whole snapshot or the previous one

    def _publish_forever(self) -> None:
        while True:
            try:
                self.publish()
            except Exception:  # a full disk must not stop the worker; the next second tries again
                pass
            time.sleep(1.0)

    def peers(self) -> list[dict]:
        """The latest snapshots of the other live workers."""
        out = []
        for f in self.shared.glob("*.json") if self.shared is not None else ():
            try:
                pid = int(f.stem)
                if pid == os.getpid():
                    continue
                os.kill(pid, 0)  # alive? (a worker that died leaves its file behind)
                out.append(json.loads(f.read_text()))
            except (ValueError, OSError):
                continue
        return out

    def observe(self, route: str, method: str, status: int, seconds: float) -> None:
        with self._lock:
            self._requests[(route, method if method in METHODS else "other", str(status))] += 1
            h = self._hist.get(route)
            if h is None:
                h = self._hist[route] = [[0] * (len(BUCKETS) + 1), 0.0, 0]
            h[0][bisect.bisect_left(BUCKETS, seconds)] += 1
            h[1] += seconds
            h[2] += 1

    def inc(self, name: str, n: int = 1) -> None:
        with self._lock:
            self.counters[name] += n

    def render_all(self) -> str:
        """This worker's counts plus every other live worker's (see the module docstring)."""
        self.publish()
        peers = self.peers()
        values = {**self._values(), "glyphmask_workers": ("gauge", "Worker processes counted here.", 1 + len(peers))}
        return self.render(values, peers)

    def render(self, values: dict, peers: list[dict] = ()) -> str:
        """The exposition text; ``values`` maps metric name -> (type, help, number or {(label, value): number})."""
        out = [
            "# HELP glyphmask_http_requests_total HTTP requests by route template, method and status.",
            "# TYPE glyphmask_http_requests_total counter",
        ]
        with self._lock:
            requests, hists, counters = (
                dict(self._requests),
                {r: [list(c), t, n] for r, (c, t, n) in self._hist.items()},
                dict(self.counters),
            )
        values = dict(values)
        for p in peers:  # sum the other workers in
            for route, method, status, n in p.get("requests", ()):
                requests[(route, method, status)] = requests.get((route, method, status), 0) + n
            for route, (c, t, n) in p.get("hist", {}).items():
                h = hists.setdefault(route, [[0] * (len(BUCKETS) + 1), 0.0, 0])
                h[0] = [a + b for a, b in zip(h[0], c)]
                h[1] += t
                h[2] += n
            for name, n in p.get("counters", {}).items():
                counters[name] = counters.get(name, 0) + n
            for name, (kind, help_, v) in p.get("values", {}).items():
                if name == "glyphmask_workers":
                    continue
                mine = values.get(name, (kind, help_, {} if isinstance(v, list) else 0))[2]
                if isinstance(v, list):
                    merged = dict(mine) if isinstance(mine, dict) else {}
                    for label, n in v:
                        merged[tuple(label)] = merged.get(tuple(label), 0) + n
                    values[name] = (kind, help_, merged)
                elif not isinstance(mine, dict):
                    values[name] = (kind, help_, mine + v)
        for (route, method, status), n in sorted(requests.items()):
            out.append(f"glyphmask_http_requests_total{_labels(route=route, method=method, status=status)} {n}")
        out += [
            "# HELP glyphmask_http_request_duration_seconds Request latency, first byte of the answer.",
            "# TYPE glyphmask_http_request_duration_seconds histogram",
        ]
        for route, (counts, total, n) in sorted(hists.items()):
            acc = 0
            for bound, c in zip((*BUCKETS, float("inf")), counts):
                acc += c
                le = "+Inf" if bound == float("inf") else repr(bound)
                out.append(f"glyphmask_http_request_duration_seconds_bucket{_labels(route=route, le=le)} {acc}")
            out.append(f"glyphmask_http_request_duration_seconds_sum{_labels(route=route)} {total:.6f}")
            out.append(f"glyphmask_http_request_duration_seconds_count{_labels(route=route)} {n}")
        for name, (kind, help_, value) in sorted(values.items()):
            out += [f"# HELP {name} {help_}", f"# TYPE {name} {kind}"]
            if isinstance(value, dict):  # {(label, value): number}
                out += [f"{name}{_labels(**{k: v})} {n}" for (k, v), n in sorted(value.items())]
            else:
                out.append(f"{name} {value}")
        for name, value in sorted(counters.items()):
            out += [f"# TYPE {name} counter", f"{name} {value}"]
        return "\n".join(out) + "\n"

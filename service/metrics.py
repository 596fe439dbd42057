"""Service metrics: request counters and latency histograms, written in the Prometheus text format.

Hand-written (no prometheus_client dependency); one registry per app. Label
values are bounded by construction: routes are templates ("unmatched" for
anything else), methods are the standard ones ("other" for any other token),
statuses are what the app sends.

>>> m = Metrics()
>>> m.observe("/healthz", "GET", 200, 0.002)
>>> 'glyphmask_http_requests_total{route="/healthz",method="GET",status="200"} 1' in m.render({})
True
"""

from __future__ import annotations

import bisect
import threading
from collections import defaultdict

__all__ = ["Metrics", "BUCKETS", "METHODS"]

#: HTTP methods counted under their own name; any other token is counted as "other".
METHODS = frozenset({"GET", "HEAD", "POST", "PUT", "DELETE", "PATCH", "OPTIONS", "TRACE", "CONNECT"})

#: Latency histogram bucket bounds, seconds (a cached image is well under a millisecond).
BUCKETS = (0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 5.0, 10.0)


def _labels(**kv) -> str:
    return "{" + ",".join(f'{k}="{_escape(str(v))}"' for k, v in kv.items()) + "}"


def _escape(v: str) -> str:
    return v.replace("\\", "\\\\").replace("\n", "\\n").replace('"', '\\"')


class Metrics:
    """Thread-safe counters; ``render(gauges)`` adds point-in-time values (cache sizes) read by the caller."""

    def __init__(self):
        self._lock = threading.Lock()
        self._requests: dict[tuple, int] = defaultdict(int)
        self._hist: dict[str, list] = {}
        self.counters: dict[str, int] = defaultdict(int)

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

    def render(self, values: dict) -> str:
        """The exposition text; ``values`` maps metric name -> (type, help, number or {(label, value): number})."""
        out = ["# HELP glyphmask_http_requests_total HTTP requests by route template, method and status.",
               "# TYPE glyphmask_http_requests_total counter"]
        with self._lock:
            for (route, method, status), n in sorted(self._requests.items()):
                out.append(f"glyphmask_http_requests_total{_labels(route=route, method=method, status=status)} {n}")
            out += ["# HELP glyphmask_http_request_duration_seconds Request latency, first byte of the answer.",
                    "# TYPE glyphmask_http_request_duration_seconds histogram"]
            for route, (counts, total, n) in sorted(self._hist.items()):
                acc = 0
                for bound, c in zip((*BUCKETS, float("inf")), counts):
                    acc += c
                    le = "+Inf" if bound == float("inf") else repr(bound)
                    out.append(f"glyphmask_http_request_duration_seconds_bucket{_labels(route=route, le=le)} {acc}")
                out.append(f"glyphmask_http_request_duration_seconds_sum{_labels(route=route)} {total:.6f}")
                out.append(f"glyphmask_http_request_duration_seconds_count{_labels(route=route)} {n}")
            counters = dict(self.counters)
        for name, (kind, help_, value) in sorted(values.items()):
            out += [f"# HELP {name} {help_}", f"# TYPE {name} {kind}"]
            if isinstance(value, dict):  # {(label, value): number}
                out += [f"{name}{_labels(**{k: v})} {n}" for (k, v), n in sorted(value.items())]
            else:
                out.append(f"{name} {value}")
        for name, value in sorted(counters.items()):
            out += [f"# TYPE {name} counter", f"{name} {value}"]
        return "\n".join(out) + "\n"

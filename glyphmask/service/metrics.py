"""Service metrics: request counters and latency histograms, written in the Prometheus text format.

Hand-written (no prometheus_client dependency); one registry per app. Label
values are bounded by construction: routes are templates ("unmatched" for
anything else), methods are the standard ones ("other" for any other token),
statuses are what the app sends.

Several worker processes (``glyphmask serve --workers N``) share a folder
(``GLYPHMASK_METRICS_DIR``): each writes a snapshot of its counters there once
a second and whenever it answers /metrics, which sums every live worker's
latest snapshot (up to a second old) with its own live counts. A dead worker's
last counters are folded into ``retired.json`` by the next scrape (under an
flock on the folder's lock file) and its snapshot removed, so counters never go
back when a worker is restarted and the folder holds one file per live worker;
its gauges (cache sizes) go with it. A snapshot that does not read as one
(another version's, a truncated file) is skipped, never a 500.

>>> m = Metrics()
>>> m.observe("/healthz", "GET", 200, 0.002)
>>> 'glyphmask_http_requests_total{route="/healthz",method="GET",status="200"} 1' in m.render({})
True
"""

from __future__ import annotations

import bisect
import fcntl
import gc
import json
import os
import threading
import time
from collections import defaultdict
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

__all__ = ["BUCKETS", "METHODS", "GcPauses", "Metrics"]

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

    def install(self) -> GcPauses:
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
        self._publishing = threading.Lock()  # the publisher thread and /metrics write the same file
        self._changes = 0  # counts observe/inc calls: the publisher skips a second in which nothing changed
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
                    k: [kind, h, [[list(lab), n] for lab, n in v.items()] if isinstance(v, dict) else v]
                    for k, (kind, h, v) in self._values().items()
                },
            }

    def publish(self) -> None:
        if self.shared is None:
            return
        path = self.shared / f"{os.getpid()}.json"
        tmp = path.with_suffix(".tmp")
        with self._publishing:
            tmp.write_text(json.dumps(self.snapshot()))
            os.replace(tmp, path)  # readers see a whole snapshot or the previous one

    def _publish_forever(self) -> None:
        """Once a second, where anything was counted since: the snapshot and its json.dumps hold the GIL
        (every request of the worker waits them out), so an idle worker's file is left as it is."""
        done = -1
        while True:
            seen = self._changes
            if seen != done:
                try:
                    self.publish()
                    done = seen
                except Exception:  # a full disk must not stop the worker; the next second tries again
                    pass
            time.sleep(1.0)

    def peers(self) -> list[dict]:
        """The latest snapshots of the other live workers, and the retired workers' counters as one more."""
        if self.shared is None:
            return []
        out, dead = [], []
        with open(self.shared / "lock", "a") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)  # one process folds a dead worker in
            retired = _read(self.shared / "retired.json") or _empty()
            for f in self.shared.glob("*.json"):
                if not f.stem.isdigit() or int(f.stem) == os.getpid():
                    continue
                snap = _read(f)
                if _alive(int(f.stem)):
                    if snap is not None:
                        out.append(snap)
                else:  # a worker that died: its counters stay counted, its gauges go
                    if snap is not None:
                        retired = _merge(retired, {**snap, "values": {}})
                    dead.append(f)
            if dead:
                tmp = self.shared / "retired.tmp"
                tmp.write_text(json.dumps(retired))
                os.replace(tmp, self.shared / "retired.json")
                for f in dead:
                    f.unlink(missing_ok=True)
        return [*out, retired]

    def observe(self, route: str, method: str, status: int, seconds: float) -> None:
        with self._lock:
            self._changes += 1
            self._requests[(route, method if method in METHODS else "other", str(status))] += 1
            h = self._hist.get(route)
            if h is None:
                h = self._hist[route] = [[0] * (len(BUCKETS) + 1), 0.0, 0]
            h[0][bisect.bisect_left(BUCKETS, seconds)] += 1
            h[1] += seconds
            h[2] += 1

    def inc(self, name: str, n: int = 1) -> None:
        with self._lock:
            self._changes += 1
            self.counters[name] += n

    def render_all(self) -> str:
        """This worker's counts plus every other live worker's (see the module docstring)."""
        self.publish()
        peers = self.peers()  # the live workers, then the retired ones' counters as one more
        workers = ("gauge", "Worker processes counted here.", len(peers) if self.shared is not None else 1)
        return self.render({**self._values(), "glyphmask_workers": workers}, peers)

    def render(self, values: dict, peers: Sequence[dict] = ()) -> str:
        """The exposition text; ``values`` maps metric name -> (type, help, number or {(label, value): number})."""
        out = [
            "# HELP glyphmask_http_requests_total HTTP requests by route template, method and status.",
            "# TYPE glyphmask_http_requests_total counter",
        ]
        with self._lock:
            summed: dict[str, Any] = {
                "requests": [[*k, n] for k, n in self._requests.items()],
                "hist": {r: [list(c), t, n] for r, (c, t, n) in self._hist.items()},
                "counters": dict(self.counters),
                "values": {},
            }
        for p in peers:  # the other workers' counters summed in (each checked by _read: the shapes hold)
            summed = _merge(summed, p)
        requests = {tuple(r[:3]): r[3] for r in summed["requests"]}
        hists, counters = summed["hist"], summed["counters"]
        values = dict(values)
        for p in peers:  # and their gauges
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


def _empty() -> dict:
    return {"requests": [], "hist": {}, "counters": {}, "values": {}}


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process: alive
        return True
    return True


def _num(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _read(path: Path) -> dict | None:
    """A snapshot as ``snapshot()`` writes it, or None for a missing file or one of another shape."""
    try:
        snap = json.loads(path.read_text())
        assert isinstance(snap, dict) and set(snap) == {"requests", "hist", "counters", "values"}
        assert all(
            isinstance(r, list) and len(r) == 4 and all(isinstance(x, str) for x in r[:3]) and _num(r[3])
            for r in snap["requests"]
        )
        for c, t, n in snap["hist"].values():
            assert len(c) == len(BUCKETS) + 1 and all(map(_num, c)) and _num(t) and _num(n)
        assert all(_num(n) for n in snap["counters"].values())
        for kind, help_, v in snap["values"].values():
            assert isinstance(kind, str) and isinstance(help_, str)
            assert _num(v) or all(len(lv) == 2 and len(lv[0]) == 2 and _num(lv[1]) for lv in v)
        return snap
    except (OSError, ValueError, TypeError, AssertionError, AttributeError):
        return None


def _merge(a: dict, b: dict) -> dict:
    """Two snapshots' counters summed (request counts, histograms, counters); values (gauges) are left out."""
    req = {tuple(r[:3]): r[3] for r in a["requests"]}
    for *k, n in b["requests"]:
        req[tuple(k)] = req.get(tuple(k), 0) + n
    hist = {r: [list(c), t, n] for r, (c, t, n) in a["hist"].items()}
    for r, (c, t, n) in b["hist"].items():
        h = hist.setdefault(r, [[0] * (len(BUCKETS) + 1), 0.0, 0])
        hist[r] = [[x + y for x, y in zip(h[0], c)], h[1] + t, h[2] + n]
    counters = dict(a["counters"])
    for k, n in b["counters"].items():
        counters[k] = counters.get(k, 0) + n
    return {"requests": [[*k, n] for k, n in req.items()], "hist": hist, "counters": counters, "values": {}}

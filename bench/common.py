"""Shared benchmark helpers: interleaved timing, summaries, machine description, JSON/markdown output.

Every benchmark in bench/ follows the same method (see bench/README.md):

- all peers run in one process, side by side;
- repetitions are interleaved (for rep: for case: for peer), so drift in the
  machine (frequency, other load) hits every peer alike;
- each entry is warmed up and its inner repeat count calibrated first, so one
  sample lasts at least ``min_sample_s`` (timer resolution and call overhead
  stop mattering);
- a sample is seconds per item (e.g. per glyph); we report the median and
  the min/max over repetitions, and ratios of medians measured in the same run.

Nothing here imports glyphmask, so later benchmarks can reuse it freely.
"""

from __future__ import annotations

import gc
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path

__all__ = [
    "Entry",
    "fmt_err",
    "fmt_ratio",
    "fmt_us",
    "machine_info",
    "markdown_table",
    "paired_ratios",
    "peer_available",
    "run_interleaved",
    "summarize",
    "to_jsonable",
    "write_results",
]


@dataclass
class Entry:
    """One timed thing: ``fn()`` processes ``items`` items (glyphs, pixels, ...) per call.

    ``key`` is any hashable label, e.g. ("mask16", 16). ``number`` (calls per
    sample) is calibrated by run_interleaved unless given.
    """

    key: object
    fn: Callable[[], object]
    items: int = 1
    number: int = 0
    samples: list = field(default_factory=list)


def _time_calls(fn: Callable[[], object], number: int) -> float:
    t0 = time.perf_counter()
    for _ in range(number):
        fn()
    return time.perf_counter() - t0


def _calibrate(fn: Callable[[], object], min_sample_s: float) -> int:
    """Smallest power-of-two-ish call count whose total time reaches min_sample_s."""
    number = 1
    while True:
        dt = _time_calls(fn, number)
        if dt >= min_sample_s or number >= 1 << 20:
            return number
        # Aim a little above the threshold so the next try usually suffices.
        number = max(number * 2, int(math.ceil(number * 1.2 * min_sample_s / max(dt, 1e-9))))


def run_interleaved(
    entries: Sequence[Entry],
    *,
    reps: int,
    warmup: int = 2,
    min_sample_s: float = 0.01,
    progress: Callable[[int, int], None] | None = None,
) -> dict:
    """Time every entry ``reps`` times, interleaved in the order given; returns {key: [s/item, ...]}.

    Order the entries case-major, peer-minor (for case: for peer) to get the
    loop "for rep: for case: for peer". Before the first repetition every
    entry is called ``warmup`` times (JIT compilation, caches, lazy imports)
    and its calls-per-sample count is calibrated. The garbage collector is
    disabled during samples (like timeit) and collected between repetitions.
    """
    keys = [e.key for e in entries]
    if len(set(keys)) != len(keys):
        raise ValueError("entries: keys must be unique")
    for e in entries:
        for _ in range(warmup):
            e.fn()
        if e.number <= 0:
            e.number = _calibrate(e.fn, min_sample_s)
        e.samples = []
    gc_was = gc.isenabled()
    try:
        for r in range(reps):
            gc.collect()
            gc.disable()
            for e in entries:
                dt = _time_calls(e.fn, e.number)
                e.samples.append(dt / (e.number * e.items))
            if gc_was:
                gc.enable()
            if progress is not None:
                progress(r + 1, reps)
    finally:
        if gc_was:
            gc.enable()
    return {e.key: list(e.samples) for e in entries}


def summarize(samples: Iterable[float]) -> dict:
    """Median, min, max, mean and count of a list of samples (seconds per item)."""
    xs = sorted(samples)
    if not xs:
        return {"n": 0, "median": math.nan, "min": math.nan, "max": math.nan, "mean": math.nan}
    return {"n": len(xs), "median": statistics.median(xs), "min": xs[0], "max": xs[-1], "mean": statistics.fmean(xs)}


def paired_ratios(a: Sequence[float], b: Sequence[float]) -> dict:
    """Ratio of medians median(a)/median(b), plus the spread of per-repetition ratios a[r]/b[r].

    Samples with the same index were taken in the same repetition, moments
    apart, so the per-repetition ratio cancels slow drift of the machine.
    """
    if not a or not b:
        return {"ratio": math.nan, "per_rep_median": math.nan, "per_rep_min": math.nan, "per_rep_max": math.nan}
    per = [x / y for x, y in zip(a, b) if y > 0]
    return {
        "ratio": statistics.median(a) / statistics.median(b),
        "per_rep_median": statistics.median(per) if per else math.nan,
        "per_rep_min": min(per) if per else math.nan,
        "per_rep_max": max(per) if per else math.nan,
    }


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as f:
            for line in f:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _git(args: list[str], cwd: Path) -> str | None:
    try:
        out = subprocess.run(["git", *args], cwd=cwd, capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() if out.returncode == 0 else None


def machine_info(packages: Sequence[str] = (), extra: dict | None = None) -> dict:
    """CPU model, core counts, OS, Python, package versions, load average and the git commit."""
    try:
        usable = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        usable = os.cpu_count()
    versions = {}
    for name in packages:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    repo = Path(__file__).resolve().parent.parent
    commit = _git(["rev-parse", "--short", "HEAD"], repo)
    dirty = _git(["status", "--porcelain", "--untracked-files=no"], repo)
    info = {
        "cpu": _cpu_model(),
        "logical_cpus": os.cpu_count(),
        "usable_cpus": usable,
        "platform": platform.platform(),
        "python": f"{platform.python_implementation()} {platform.python_version()}",
        "packages": versions,
        "loadavg_1_5_15": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
        "git_commit": None if commit is None else commit + ("-dirty" if dirty else ""),
        "time_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "argv": sys.argv,
    }
    if extra:
        info.update(extra)
    return info


def fmt_us(seconds: float, digits: int = 2) -> str:
    return "n/a" if seconds is None or not math.isfinite(seconds) else f"{seconds * 1e6:.{digits}f}"


def fmt_ratio(r: float | None) -> str:
    return "n/a" if r is None or not math.isfinite(r) else f"{r:.2f}x"


def fmt_err(e: float | None, digits: int = 4) -> str:
    return "n/a" if e is None or not math.isfinite(e) else f"{e:.{digits}f}"


def markdown_table(headers: Sequence[str], rows: Iterable[Sequence[object]], align: str | None = None) -> str:
    """A GitHub markdown table; ``align`` is one letter per column (l, r, c), default: first l, rest r."""
    headers = [str(h) for h in headers]
    rows = [[str(c) for c in row] for row in rows]
    align = align or ("l" + "r" * (len(headers) - 1))
    marks = {"l": ":---", "r": "---:", "c": ":---:"}
    lines = ["| " + " | ".join(headers) + " |", "| " + " | ".join(marks[a] for a in align) + " |"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def to_jsonable(obj):
    """Tuples -> lists, non-string dict keys -> strings, NaN/inf -> None, numpy scalars -> Python."""
    if isinstance(obj, dict):
        return {
            (k if isinstance(k, str) else "/".join(map(str, k)) if isinstance(k, tuple) else str(k)): to_jsonable(v)
            for k, v in obj.items()
        }
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if hasattr(obj, "item") and not isinstance(obj, (str, bytes)):
        try:
            obj = obj.item()
        except (TypeError, ValueError):
            pass
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def write_results(out_dir: str | os.PathLike, data: dict, markdown: str, stem: str = "results") -> tuple[Path, Path]:
    """Write ``stem``.json and ``stem``.md into out_dir (created if needed); returns both paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    jp, mp = out / f"{stem}.json", out / f"{stem}.md"
    jp.write_text(json.dumps(to_jsonable(data), indent=1) + "\n", encoding="utf-8")
    mp.write_text(markdown.rstrip() + "\n", encoding="utf-8")
    return jp, mp


def peer_available(module: str, package: str, peer: str) -> bool:
    """Whether the optional peer's ``module`` imports; if not, say on stderr that ``peer`` is left out."""
    try:
        __import__(module)
    except ImportError:
        print(f"{package} not installed: leaving {peer} out", file=sys.stderr)
        return False
    return True

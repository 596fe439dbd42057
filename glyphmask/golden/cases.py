"""Golden cases: the folder layout, discovery, loading a case's scene and its per-topic tolerance."""

from __future__ import annotations

import dataclasses
import fnmatch
import json
import os
import sys
from dataclasses import dataclass

__all__ = ["GoldenError", "Tolerance", "TOLERANCES", "DEFAULT_TOLERANCE", "Case", "default_root", "discover",
           "load_case", "tolerance_for"]


class GoldenError(ValueError):
    """A golden case or folder is unusable (bad JSON, missing files, resvg failure)."""


@dataclass(frozen=True)
class Tolerance:
    """Per-topic limits, in 1/255 levels of premultiplied RGBA (golden/README.md derives them).

    max_diff: criterion (a), the largest glyphmask vs tiny-skia difference of any pixel.
    ratio, margin: criterion (b), glyphmask's mean error against exact must be at most
    ratio x tiny-skia's + margin. threshold: pixels differing by more are counted (reported only).

    >>> Tolerance(65, 1.4).margin
    1.0
    """

    max_diff: int
    ratio: float
    margin: float = 1.0
    threshold: int = 33


#: Q = 32: tiny-skia rounds each edge to 1/4 px, up to 1/8 coverage off; C = 32: its fixed-point curve
#: pieces move a curved edge by up to about 1/8 px more. On one straight edge glyphmask and tiny-skia
#: then differ by at most Q + 1 (modelled: 31.9; both quantise the same edge, so their errors overlap);
#: pixels holding two edges (corners, slivers, thin stems) by 2Q + 1 = 65, and with curves by
#: 2Q + C + 1 = 97. ratio: the worst ratio of the 16-sample rotated grid's mean error to tiny-skia's
#: over edge orientations spread over 45 degrees (1.39, modelled) or, for one glyph, 20 degrees (2.03).
TOLERANCES = {
    "triangles": Tolerance(max_diff=65, ratio=1.4),
    "clipping": Tolerance(max_diff=97, ratio=1.4),
    "lines": Tolerance(max_diff=97, ratio=1.4),
    "paths": Tolerance(max_diff=97, ratio=1.4),
    "glyphs": Tolerance(max_diff=97, ratio=2.0),
    "text": Tolerance(max_diff=97, ratio=1.4),
}
DEFAULT_TOLERANCE = Tolerance(max_diff=97, ratio=2.0)


def default_root() -> str:
    """The golden/ folder of a source checkout (beside the package), else ./golden."""
    here = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "golden")
    return here if os.path.isdir(here) else os.path.join(os.getcwd(), "golden")


@dataclass(frozen=True)
class Case:
    """One golden case: ``<root>/<topic>/<name>.json`` and its .svg and .png beside it."""

    root: str
    topic: str
    name: str

    @property
    def id(self) -> str:
        return f"{self.topic}/{self.name}"

    def file(self, ext: str) -> str:
        return os.path.join(self.root, self.topic, f"{self.name}.{ext}")


def discover(root=None, pattern: str | None = None) -> list[Case]:
    """Cases under ``root`` (default: default_root()), sorted; ``pattern`` is an fnmatch glob over
    "topic/case" (a glob without "/" also matches the case name alone)."""
    root = os.fspath(root) if root is not None else default_root()
    if not os.path.isdir(root):
        raise GoldenError(f"root: {root!r} is not a folder")
    out = []
    for topic in sorted(os.listdir(root)):
        folder = os.path.join(root, topic)
        if not os.path.isdir(folder) or topic.startswith((".", "_")):
            continue
        for fn in sorted(os.listdir(folder)):
            if fn.endswith(".json") and not fn.startswith((".", "_")):
                c = Case(root, topic, fn[:-5])
                if pattern is None or _matches(c, pattern):
                    out.append(c)
    return out


def _matches(case: Case, pattern: str) -> bool:
    if fnmatch.fnmatchcase(case.id, pattern):
        return True
    return "/" not in pattern and (fnmatch.fnmatchcase(case.name, pattern) or fnmatch.fnmatchcase(case.topic, pattern))


def load_case(case: Case):
    """(Scene, meta): the case's scene and its "_golden" object ({} when absent)."""
    from ..scene import Scene

    try:
        with open(case.file("json"), "r", encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        raise GoldenError(f"{case.id}: cannot read the scene ({e})") from None
    meta = data.get("_golden", {}) if isinstance(data, dict) else {}
    try:
        scene = Scene.from_json(data)
    except ValueError as e:
        raise GoldenError(f"{case.id}: {e}") from None
    crit = meta.get("criteria", ["a", "b"])
    if not set(crit) <= {"a", "b"} or not crit:
        raise GoldenError(f"{case.id}: _golden.criteria: expected a non-empty subset of ['a', 'b'], got {crit!r}")
    if "a" not in crit and not meta.get("why"):
        raise GoldenError(f"{case.id}: _golden.why: a case that leaves out criterion (a) must say why")
    return scene, meta


def tolerance_for(case: Case, meta: dict) -> Tolerance:
    """The topic's tolerance, with the case's own "_golden.tolerance" overrides."""
    tol = TOLERANCES.get(case.topic, DEFAULT_TOLERANCE)
    over = meta.get("tolerance")
    if over:
        tol = dataclasses.replace(tol, **over)
    return tol


def _progress(items, enabled: bool, desc: str):
    if enabled:
        try:
            from tqdm import tqdm

            return tqdm(items, desc=desc, unit="case", file=sys.stderr)
        except ImportError:
            pass
    return items

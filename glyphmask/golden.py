"""Golden images: scene cases beside tiny-skia references (through resvg-py), checked against glyphmask.

A golden folder holds one sub-folder per topic and, per case, three files::

    golden/<topic>/<case>.json   the scene (glyphmask.scene format)
    golden/<topic>/<case>.svg    Scene.to_svg() of it, what the reference was rendered from
    golden/<topic>/<case>.png    the reference: resvg (tiny-skia) rendering of the SVG
    golden/manifest.json         resvg-py / resvg / tiny-skia versions, a sha256 per case

``update`` (re)writes the .svg and .png of cases through resvg-py and never
overwrites a reference whose pixels change unless ``force``; ``check`` renders
every case with glyphmask and compares in premultiplied RGBA with two criteria:

(a) agreement with tiny-skia: the largest per-pixel difference (max over the
    four premultiplied channels, in 1/255 levels) is at most the topic's ``max_diff``;
(b) accuracy: against the exact area reference (each item's exact area
    coverage composited in float), glyphmask's mean error over active pixels is
    at most ``ratio`` x tiny-skia's + ``margin``.

Active pixels are those where the reference, glyphmask or the exact image
differ from the bare background. A case may restrict itself to criterion (b)
(where glyphmask is deliberately different) or carry its own exact reference
path, in a ``"_golden"`` object of its JSON (keys starting with "_" are
ignored by the scene loader)::

    "_golden": {"criteria": ["b"], "why": "hairline: ...",
                "reference": {"d": "M0 0 ...", "fill_rule": "nonzero"}}

The tolerances and their derivation are in golden/README.md. A project can
keep its own goldens with the same tool: ``update(root="my-goldens")``,
``check(root="my-goldens")``.

>>> import tempfile, json, os
>>> root = tempfile.mkdtemp()
>>> os.mkdir(os.path.join(root, "demo"))
>>> with open(os.path.join(root, "demo", "square.json"), "w") as f:
...     json.dump({"width": 8, "height": 8, "items": [{"type": "path", "d": "M2 2H6V6H2Z"}]}, f)
>>> [c.id for c in discover(root)]
['demo/square']
>>> img = exact_image(load_case(discover(root)[0])[0])
>>> img[3, 3].tolist(), img[0, 0].tolist()
([0.0, 0.0, 0.0, 255.0], [0.0, 0.0, 0.0, 0.0])
"""

from __future__ import annotations

import dataclasses
import fnmatch
import hashlib
import html
import io
import json
import math
import os
import sys
from dataclasses import dataclass, field
from typing import Iterable

import numpy as np

__all__ = [
    "Case", "CaseResult", "CheckResult", "UpdateResult", "Tolerance", "TOLERANCES", "DEFAULT_TOLERANCE",
    "GoldenError", "default_root", "discover", "load_case", "render_reference", "exact_image", "premultiply",
    "compare", "check_case", "check", "update", "manifest", "golden_update_command", "golden_check_command",
    "add_golden_subcommands",
]

#: resvg / tiny-skia embedded by each known resvg-py release.
KNOWN_RESVG = {"0.5.0": ("0.48.1", "0.12.0")}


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


# -- cases -----------------------------------------------------------------------

def default_root() -> str:
    """The golden/ folder of a source checkout (beside the package), else ./golden."""
    here = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "golden")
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
    from .scene import Scene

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


# -- rendering -------------------------------------------------------------------

def resvg_versions() -> dict:
    """{"resvg_py": ..., "resvg": ..., "tiny_skia": ...} of the installed resvg-py (None if absent)."""
    from importlib import metadata

    try:
        v = metadata.version("resvg-py")
    except metadata.PackageNotFoundError:
        return {"resvg_py": None, "resvg": None, "tiny_skia": None}
    resvg, tiny = KNOWN_RESVG.get(v, ("unknown", "unknown"))
    return {"resvg_py": v, "resvg": resvg, "tiny_skia": tiny}


def render_reference(svg: str, font_files: Iterable[str] = ()) -> bytes:
    """PNG bytes of ``svg`` rendered by resvg (tiny-skia), fonts only from ``font_files``.

    resvg panics surface as a PanicException (a BaseException); every failure becomes a GoldenError.
    """
    try:
        import resvg_py
    except ImportError:
        raise GoldenError("resvg-py is not installed (pip install resvg-py)") from None
    try:
        png = resvg_py.svg_to_bytes(svg_string=svg, font_files=list(font_files), skip_system_fonts=True)
    except (KeyboardInterrupt, SystemExit):
        raise
    except BaseException as e:  # noqa: B036 - resvg's PanicException derives from BaseException
        raise GoldenError(f"resvg failed: {type(e).__name__}: {e}"[:400]) from None
    return bytes(png)


def _decode_png(data: bytes) -> np.ndarray:
    from PIL import Image as PILImage

    with PILImage.open(io.BytesIO(data)) as im:
        return np.asarray(im.convert("RGBA")).copy()


def premultiply(rgba: np.ndarray) -> np.ndarray:
    """Straight uint8 RGBA -> premultiplied float64 in 0..255 (not rounded: no second quantisation).

    >>> premultiply(np.array([[[255, 0, 0, 128]]], np.uint8)).tolist()
    [[[128.0, 0.0, 0.0, 128.0]]]
    """
    a = np.asarray(rgba, np.float64)
    out = a.copy()
    out[..., :3] *= a[..., 3:4] / 255.0
    return out


def _premul_color(rgba) -> np.ndarray:
    r, g, b, a = (min(max(float(c), 0.0), 1.0) for c in rgba)
    return np.array([r * a, g * a, b * a, a])


def _line_outline(item, steps_per_radian: float | None = None) -> np.ndarray | None:
    """The exact outline (one simple contour) of a straight stroke at its true width; round caps as
    polygons with sagitta under 1e-4 px (well below every error this suite measures)."""
    (x0, y0), (x1, y1) = item.start, item.end
    dx, dy = x1 - x0, y1 - y0
    length = math.hypot(dx, dy)
    h = 0.5 * item.width
    if h <= 0:
        return None
    if length == 0:
        if item.cap == "butt":
            return None
        ux, uy = 1.0, 0.0
    else:
        ux, uy = dx / length, dy / length
    nx, ny = -uy, ux
    if item.cap == "round":
        n = max(8, math.ceil(math.pi / math.acos(max(1.0 - 1e-4 / h, -1.0)))) if h > 1e-4 else 8
        pts = []
        for (cx, cy), sgn in (((x1, y1), 1.0), ((x0, y0), -1.0)):
            base = math.atan2(ny, nx)
            for k in range(n + 1):  # half circle from +n to -n through the cap direction
                t = base - math.pi * k / n if sgn > 0 else base + math.pi - math.pi * k / n
                pts.append((cx + h * math.cos(t), cy + h * math.sin(t)))
        return np.array(pts)
    ext = h if item.cap == "square" else 0.0
    ax, ay = x0 - ux * ext, y0 - uy * ext
    bx, by = x1 + ux * ext, y1 + uy * ext
    return np.array([(ax + nx * h, ay + ny * h), (bx + nx * h, by + ny * h),
                     (bx - nx * h, by - ny * h), (ax - nx * h, ay - ny * h)])


def _ccw(poly: np.ndarray) -> np.ndarray:
    x, y = poly[:, 0], poly[:, 1]
    area = float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))
    return poly if area >= 0 else poly[::-1]


#: Supersampling of overlapping glyphs: 8 x 8 sub-pixels of 64 samples each (4096 per pixel).
_SS = 8


def _text_coverage(item, width: int, height: int) -> np.ndarray:
    """Exact area coverage of the item's glyph outlines (each glyph by glyphmask.fill quality "area").

    Where glyphs overlap (Devanagari headlines, Arabic joins, marks), summing areas would count the
    overlap twice, so those pixels take the union from 4096 samples per pixel (64-sample masks on an
    8x finer grid: within about 1/500 of the exact area on an edge).
    """
    from .raster import coverage, fill_batch

    cov = np.zeros((height, width), np.float64)
    hits = np.zeros((height, width), np.int32)
    paths, sizes, mats, places = [], [], [], []
    for g in item.layout().glyph_list():
        path = g.font.glyph_path(g.gid)
        b = path.bounds()
        if b is None:
            continue
        s = item.size / g.font.units_per_em
        left = max(math.floor(g.x + b[0] * s) - 1, 0)
        right = min(math.ceil(g.x + b[2] * s) + 1, width)
        top = max(math.floor(g.y - b[3] * s) - 1, 0)
        bottom = min(math.ceil(g.y - b[1] * s) + 1, height)
        if right <= left or bottom <= top:
            continue
        paths.append(path)
        sizes.append((right - left, bottom - top))
        mats.append((s, 0.0, 0.0, -s, g.x, g.y))
        places.append((top, left))
    if not paths:
        return cov
    local = [(m[0], 0.0, 0.0, m[3], m[4] - left, m[5] - top) for m, (top, left) in zip(mats, places)]
    for c, (top, left), (w, h) in zip(fill_batch(paths, sizes, transforms=local, quality="area"), places, sizes):
        cov[top:top + h, left:left + w] += c
        hits[top:top + h, left:left + w] += c > 0
    shared = hits > 1
    if shared.any():
        rows, cols = np.nonzero(shared)
        t0, t1, l0, l1 = rows.min(), rows.max() + 1, cols.min(), cols.max() + 1
        k = _SS
        inside = np.zeros(((t1 - t0) * k, (l1 - l0) * k), np.uint64)
        jobs, jsizes, jmats, jplaces = [], [], [], []
        for path, m, (top, left), (w, h) in zip(paths, mats, places, sizes):
            a0, a1, b0, b1 = max(top, t0), min(top + h, t1), max(left, l0), min(left + w, l1)
            if a1 <= a0 or b1 <= b0:
                continue
            jobs.append(path)
            jsizes.append(((b1 - b0) * k, (a1 - a0) * k))
            jmats.append((m[0] * k, 0.0, 0.0, m[3] * k, (m[4] - b0) * k, (m[5] - a0) * k))
            jplaces.append(((a0 - t0) * k, (b0 - l0) * k))
        for mk, (y, x), (w, h) in zip(fill_batch(jobs, jsizes, transforms=jmats, quality="mask64"), jplaces, jsizes):
            inside[y:y + h, x:x + w] |= mk  # the union of the glyphs' sample sets, per sample
        fine = coverage(inside).astype(np.float64)
        ss = fine.reshape(t1 - t0, k, l1 - l0, k).mean(axis=(1, 3))
        win = shared[t0:t1, l0:l1]
        cov[t0:t1, l0:l1][win] = ss[win]
    return np.minimum(cov, 1.0)


def _item_coverages(item, width: int, height: int):
    """[(coverage (H, W) float64, premultiplied colour (4,))] of one item's exact geometry, or None."""
    from . import scene as sc
    from .path import Path
    from .raster import fill

    def area(path, rule="nonzero"):
        return np.asarray(fill(path, width, height, fill_rule=rule, quality="area"), np.float64)

    if isinstance(item, sc.Triangle):
        return [(area(Path.from_polygons([_ccw(sc.snap(item.points))])), _premul_color(item.color))]
    if isinstance(item, sc.Mesh):
        tris = sc.snap(item.vertices)[item.triangles]
        if item.colors is None:
            return [(np.minimum(area(Path.from_polygons([_ccw(t) for t in tris])), 1.0), _premul_color(item.color))]
        return [(area(Path.from_polygons([_ccw(t)])), _premul_color(c)) for t, c in zip(tris, item.colors)]
    if isinstance(item, sc.Line):
        poly = _line_outline(item)
        return [] if poly is None else [(area(Path.from_polygons([poly])), _premul_color(item.color))]
    if isinstance(item, sc.PathItem):
        return [(area(item.path, item.fill_rule), _premul_color(item.color))]
    if isinstance(item, sc.TextItem):
        return [(_text_coverage(item, width, height), _premul_color(item.color))]
    return None  # polylines (overlapping pieces) and unknown item types: no exact reference


def exact_image(scene, reference: dict | None = None) -> np.ndarray | None:
    """The exact reference of a scene: premultiplied float64 (H, W, 4) in 0..255, or None.

    Each item's exact area coverage (glyphmask.fill quality="area" of its true geometry: snapped
    triangle vertices as in the SVG, strokes at their true width, glyph outlines) composited
    source-over in float. With "samples" compositing, items are taken as disjoint and resolved per
    area (the seam-free result). ``reference`` ({"d", "fill_rule", "color"}) replaces the items by
    one path (cases whose own items overlap, e.g. self-intersecting stars). None when an item has no
    exact reference (polylines).
    """
    from .path import Path
    from .raster import fill
    from .scene import load_scene

    sc = load_scene(scene)
    H, W = sc.height, sc.width
    out = np.zeros((H, W, 4), np.float64)
    if sc.background is not None:
        out[:] = _premul_color(sc.background)
    if reference is not None:
        from .color import parse_color

        cov = np.asarray(fill(Path.from_svg(reference["d"]), W, H, fill_rule=reference.get("fill_rule", "nonzero"),
                              quality="area"), np.float64)
        parts = [(cov, _premul_color(parse_color(reference.get("color", "#000"))))]
    else:
        parts = []
        for it in sc.items:
            p = _item_coverages(it, W, H)
            if p is None:
                return None
            parts += p
    if sc.compositing == "samples":
        bg = out.copy()
        acc = np.zeros((H, W, 4))
        total = np.zeros((H, W, 1))
        for cov, col in parts:
            c = cov[..., None]
            acc += c * (col + bg * (1.0 - col[3]))
            total += c
        out = acc + bg * np.maximum(1.0 - total, 0.0)
    else:
        for cov, col in parts:
            c = cov[..., None]
            out = col * c + out * (1.0 - col[3] * c)
    return out * 255.0


# -- comparison --------------------------------------------------------------------

@dataclass
class CaseResult:
    """The figures of one case (levels of 1/255, premultiplied RGBA, max over channels per pixel)."""

    id: str
    topic: str
    passed: bool
    criteria: list
    why: str = ""
    problems: list = field(default_factory=list)
    max_diff: float = 0.0
    mean_diff: float = 0.0
    over_threshold: int = 0
    active_pixels: int = 0
    err_glyphmask: float | None = None
    err_tiny_skia: float | None = None
    max_err_glyphmask: float | None = None
    max_err_tiny_skia: float | None = None
    tolerance: dict = field(default_factory=dict)
    triptych: str | None = None

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)


def compare(expected: np.ndarray, actual: np.ndarray, exact: np.ndarray | None, background: np.ndarray) -> dict:
    """Figures of premultiplied images (float, 0..255): the tiny-skia reference, glyphmask, exact.

    >>> e = np.zeros((1, 2, 4)); a = e.copy(); a[0, 0] = 10
    >>> r = compare(e, a, None, np.zeros(4)); r["max_diff"], r["mean_diff"], r["active_pixels"]
    (10.0, 10.0, 1)
    """
    diff = np.abs(expected - actual).max(axis=-1)
    active = (np.abs(expected - background).max(-1) > 0.5) | (np.abs(actual - background).max(-1) > 0.5)
    if exact is not None:
        active |= np.abs(exact - background).max(-1) > 0.5
    n = int(active.sum())
    out = {"diff": diff, "active": active, "active_pixels": n, "max_diff": float(diff.max()) if diff.size else 0.0,
           "mean_diff": float(diff[active].mean()) if n else 0.0}
    if exact is not None:
        eg = np.abs(actual - exact).max(-1)
        et = np.abs(expected - exact).max(-1)
        out.update(err_glyphmask=float(eg[active].mean()) if n else 0.0,
                   err_tiny_skia=float(et[active].mean()) if n else 0.0,
                   max_err_glyphmask=float(eg.max()), max_err_tiny_skia=float(et.max()))
    return out


def _tolerance(case: Case, meta: dict) -> Tolerance:
    tol = TOLERANCES.get(case.topic, DEFAULT_TOLERANCE)
    over = meta.get("tolerance")
    if over:
        tol = dataclasses.replace(tol, **over)
    return tol


def check_case(case: Case, report_dir: str | None = None) -> CaseResult:
    """Render one case with glyphmask and judge it against its reference PNG (see the module doc).

    A triptych (expected | difference | actual) goes to ``report_dir`` when the case fails.
    """
    from .scene import render_scene

    try:
        scene, meta = load_case(case)
    except GoldenError as e:
        return CaseResult(case.id, case.topic, False, [], problems=[str(e)])
    crit = list(meta.get("criteria", ["a", "b"]))
    tol = _tolerance(case, meta)
    res = CaseResult(case.id, case.topic, True, crit, why=meta.get("why", ""), tolerance=dataclasses.asdict(tol))
    try:
        with open(case.file("png"), "rb") as f:
            ref = _decode_png(f.read())
    except OSError:
        res.passed = False
        res.problems.append("no reference PNG: run 'glyphmask golden update'")
        return res
    try:
        with open(case.file("svg"), "r", encoding="utf-8") as f:
            svg = f.read()
    except OSError:
        svg = None
    if svg is None or svg.rstrip("\n") != scene.to_svg():
        res.passed = False
        res.problems.append("stale: the .svg differs from Scene.to_svg() (scene or SVG export changed); "
                            "run 'glyphmask golden update --force' after reviewing")
    if ref.shape[:2] != (scene.height, scene.width):
        res.passed = False
        res.problems.append(f"reference is {ref.shape[1]}x{ref.shape[0]}, scene is {scene.width}x{scene.height}")
        return res
    actual_rgba = render_scene(scene).array
    expected, actual = premultiply(ref), premultiply(actual_rgba)
    exact = exact_image(scene, meta.get("reference"))
    bg = (_premul_color(scene.background) if scene.background is not None else np.zeros(4)) * 255.0
    fig = compare(expected, actual, exact, bg)
    res.max_diff, res.mean_diff, res.active_pixels = fig["max_diff"], fig["mean_diff"], fig["active_pixels"]
    res.over_threshold = int((fig["diff"] > tol.threshold).sum())
    for k in ("err_glyphmask", "err_tiny_skia", "max_err_glyphmask", "max_err_tiny_skia"):
        setattr(res, k, fig.get(k))
    if "a" in crit:
        if res.max_diff > tol.max_diff:
            res.problems.append(f"(a) max difference {res.max_diff:.1f} > {tol.max_diff} levels")
    if "b" in crit:
        if exact is None:
            if "a" not in crit:
                res.problems.append("(b) only, but the case has no exact reference")
        elif res.err_glyphmask > tol.ratio * res.err_tiny_skia + tol.margin:
            res.problems.append(f"(b) glyphmask mean error {res.err_glyphmask:.2f} > {tol.ratio} x tiny-skia's "
                                f"{res.err_tiny_skia:.2f} + {tol.margin}")
    res.passed = not res.problems
    if not res.passed and report_dir is not None:
        res.triptych = _write_triptych(case, ref, actual_rgba, fig["diff"], tol, report_dir)
    return res


# -- report --------------------------------------------------------------------------

def _checker(h: int, w: int, cell: int = 4) -> np.ndarray:
    yy, xx = np.mgrid[0:h, 0:w]
    v = np.where(((yy // cell) + (xx // cell)) % 2 == 0, 255.0, 204.0)
    return np.repeat(v[..., None], 3, axis=-1)


def _over_checker(rgba: np.ndarray) -> np.ndarray:
    a = rgba[..., 3:4].astype(np.float64) / 255.0
    return rgba[..., :3] * a + _checker(*rgba.shape[:2]) * (1.0 - a)


def _heat(diff: np.ndarray, tol: Tolerance) -> np.ndarray:
    """Black (equal) through red to yellow at max_diff; beyond it magenta."""
    v = np.clip(diff / max(tol.max_diff, 1), 0.0, 1.0)
    rgb = np.stack([np.minimum(1.0, 2 * v), np.maximum(0.0, 2 * v - 1), np.zeros_like(v)], -1) * 255.0
    rgb[diff > tol.max_diff] = (255, 0, 255)
    return rgb


def _write_triptych(case: Case, expected, actual, diff, tol, report_dir) -> str:
    from PIL import Image as PILImage

    h, w = diff.shape
    scale = max(1, min(8, 256 // max(h, w, 1)))
    gap = np.full((h, 2, 3), 255.0)
    strip = np.concatenate([_over_checker(expected), gap, _heat(diff, tol), gap, _over_checker(actual)], axis=1)
    strip = np.repeat(np.repeat(strip, scale, axis=0), scale, axis=1)
    os.makedirs(os.path.join(report_dir, case.topic), exist_ok=True)
    rel = f"{case.topic}/{case.name}.png"
    PILImage.fromarray(np.clip(strip + 0.5, 0, 255).astype(np.uint8), "RGB").save(os.path.join(report_dir, rel))
    return rel


@dataclass
class CheckResult:
    """Outcome of ``check``: per-case results, the failures, per-topic summary, report folder."""

    cases: list
    report_dir: str | None = None

    @property
    def failures(self) -> list:
        return [c for c in self.cases if not c.passed]

    @property
    def ok(self) -> bool:
        return not self.failures

    def summary(self) -> list[dict]:
        """Per topic: cases, failures, worst difference against tiny-skia, mean errors against exact."""
        out = []
        for topic in sorted({c.topic for c in self.cases}):
            cs = [c for c in self.cases if c.topic == topic]
            ex = [c for c in cs if c.err_glyphmask is not None]
            out.append({
                "topic": topic, "cases": len(cs), "failed": sum(not c.passed for c in cs),
                "worst_diff": max((c.max_diff for c in cs if "a" in c.criteria), default=0.0),
                "worst_diff_b_only": max((c.max_diff for c in cs if "a" not in c.criteria), default=None),
                "mean_diff": float(np.mean([c.mean_diff for c in cs])) if cs else 0.0,
                "with_exact": len(ex),
                "err_glyphmask": float(np.mean([c.err_glyphmask for c in ex])) if ex else None,
                "err_tiny_skia": float(np.mean([c.err_tiny_skia for c in ex])) if ex else None,
            })
        return out

    def table(self) -> str:
        """The summary as a Markdown table."""
        rows = ["| topic | cases | failed | worst diff vs tiny-skia (a) | (b)-only cases | mean diff | "
                "mean error vs exact: glyphmask | tiny-skia |", "|---|---:|---:|---:|---:|---:|---:|---:|"]
        for s in self.summary():
            f = (lambda v: "-" if v is None else f"{v:.2f}")
            bo = s["worst_diff_b_only"]
            rows.append(f"| {s['topic']} | {s['cases']} | {s['failed']} | {s['worst_diff']:.0f} | "
                        f"{'-' if bo is None else f'{bo:.0f}'} | "
                        f"{s['mean_diff']:.2f} | {f(s['err_glyphmask'])} | {f(s['err_tiny_skia'])} |")
        return "\n".join(rows)


def _write_report(result: CheckResult, report_dir: str) -> None:
    os.makedirs(report_dir, exist_ok=True)
    data = {"versions": resvg_versions(), "ok": result.ok, "summary": result.summary(),
            "failures": [c.id for c in result.failures], "cases": [c.as_dict() for c in result.cases]}
    with open(os.path.join(report_dir, "summary.json"), "w", encoding="utf-8") as f:
        json.dump(data, f, indent=1)
    esc = html.escape
    fmt = (lambda v: "" if v is None else f"{v:.2f}")
    rows = []
    for c in sorted(result.cases, key=lambda c: (c.passed, c.id)):
        img = f'<br><img src="{esc(c.triptych)}">' if c.triptych else ""
        rows.append(f'<tr class="{"ok" if c.passed else "fail"}"><td>{esc(c.id)}</td>'
                    f'<td>{"pass" if c.passed else "FAIL"}</td><td>{"".join(c.criteria)}</td>'
                    f"<td>{c.max_diff:.0f}</td><td>{c.mean_diff:.2f}</td><td>{c.over_threshold}</td>"
                    f"<td>{fmt(c.err_glyphmask)}</td><td>{fmt(c.err_tiny_skia)}</td>"
                    f'<td>{esc("; ".join(c.problems))}{img}</td></tr>')
    summary = "".join(f"<tr><td>{esc(s['topic'])}</td><td>{s['cases']}</td><td>{s['failed']}</td>"
                      f"<td>{s['worst_diff']:.0f}</td><td>{fmt(s['err_glyphmask'])}</td>"
                      f"<td>{fmt(s['err_tiny_skia'])}</td></tr>" for s in result.summary())
    page = f"""<!doctype html><meta charset="utf-8"><title>glyphmask golden report</title>
<style>body{{font:14px sans-serif}}td,th{{padding:2px 8px;border-bottom:1px solid #ddd;vertical-align:top}}
tr.fail td:nth-child(2){{color:#c00;font-weight:bold}}img{{image-rendering:pixelated;margin-top:4px}}</style>
<h1>glyphmask golden report: {"pass" if result.ok else f"{len(result.failures)} failing"}</h1>
<p>Differences in 1/255 levels of premultiplied RGBA; triptychs show expected (tiny-skia) | difference
(black = equal, yellow = the topic's max_diff, magenta = beyond) | actual (glyphmask).</p>
<table><tr><th>topic</th><th>cases</th><th>failed</th><th>worst diff</th><th>glyphmask error</th>
<th>tiny-skia error</th></tr>{summary}</table><h2>Cases</h2>
<table><tr><th>case</th><th>result</th><th>criteria</th><th>max diff</th><th>mean diff</th><th>&gt; threshold</th>
<th>glyphmask error</th><th>tiny-skia error</th><th>problems</th></tr>{"".join(rows)}</table>
"""
    with open(os.path.join(report_dir, "index.html"), "w", encoding="utf-8") as f:
        f.write(page)


def _progress(items, enabled: bool, desc: str):
    if enabled:
        try:
            from tqdm import tqdm

            return tqdm(items, desc=desc, unit="case", file=sys.stderr)
        except ImportError:
            pass
    return items


def check(cases_glob: str | None = None, report_dir: str | None = "golden-report", *, root=None,
          progress: bool = False) -> CheckResult:
    """Check every case (or those matching ``cases_glob``); write the report (summary.json, index.html,
    a triptych per failing case) into ``report_dir`` unless it is None."""
    cases = discover(root, cases_glob)
    if not cases:
        raise GoldenError(f"no golden cases match {cases_glob!r} under {root or default_root()!r}")
    results = [check_case(c, report_dir) for c in _progress(cases, progress, "golden check")]
    out = CheckResult(results, report_dir)
    if report_dir is not None:
        _write_report(out, report_dir)
    return out


# -- update --------------------------------------------------------------------------

@dataclass
class UpdateResult:
    """Outcome of ``update``: case ids per outcome."""

    created: list = field(default_factory=list)
    changed: list = field(default_factory=list)     # reference pixels changed (written with force)
    refused: list = field(default_factory=list)     # pixels would change; not written without force
    svg_only: list = field(default_factory=list)    # SVG text changed, pixels identical
    unchanged: list = field(default_factory=list)
    errors: list = field(default_factory=list)      # (id, message)


def _case_hash(case: Case) -> str:
    h = hashlib.sha256()
    for ext in ("json", "svg", "png"):
        with open(case.file(ext), "rb") as f:
            data = f.read()
        h.update(ext.encode() + b"\0" + str(len(data)).encode() + b"\0" + data)
    return h.hexdigest()


def manifest(root=None) -> dict:
    """The manifest of a golden folder as written by ``update``: versions and a hash per case."""
    root = os.fspath(root) if root is not None else default_root()
    cases = {}
    for c in discover(root):
        if all(os.path.exists(c.file(e)) for e in ("json", "svg", "png")):
            cases[c.id] = _case_hash(c)
    return {"generator": "glyphmask.golden.update", **resvg_versions(), "cases": cases}


def update(cases_glob: str | None = None, force: bool = False, progress: bool = True, *, root=None) -> UpdateResult:
    """Re-render the references of the matching cases through resvg-py and rewrite golden/manifest.json.

    A reference whose pixels would change is left as it is unless ``force``; the result lists what
    was created, changed, refused and unchanged.
    """
    root = os.fspath(root) if root is not None else default_root()
    res = UpdateResult()
    for case in _progress(discover(root, cases_glob), progress, "golden update"):
        try:
            scene, _ = load_case(case)
            svg = scene.to_svg()
            png = render_reference(svg, scene.font_files())
            new = _decode_png(png)
        except GoldenError as e:
            res.errors.append((case.id, str(e)))
            continue
        old = None
        if os.path.exists(case.file("png")):
            with open(case.file("png"), "rb") as f:
                old = _decode_png(f.read())
        try:
            with open(case.file("svg"), "r", encoding="utf-8") as f:
                old_svg = f.read()
        except OSError:
            old_svg = None
        same_pixels = old is not None and old.shape == new.shape and np.array_equal(old, new)
        if old is None:
            res.created.append(case.id)
        elif not same_pixels:
            if not force:
                res.refused.append(case.id)
                continue
            res.changed.append(case.id)
        elif old_svg != svg + "\n":
            res.svg_only.append(case.id)
        else:
            res.unchanged.append(case.id)
        with open(case.file("svg"), "w", encoding="utf-8", newline="\n") as f:
            f.write(svg + "\n")
        if not same_pixels:
            with open(case.file("png"), "wb") as f:
                f.write(png)
    with open(os.path.join(root, "manifest.json"), "w", encoding="utf-8", newline="\n") as f:
        json.dump(manifest(root), f, indent=1, sort_keys=True)
        f.write("\n")
    return res


# -- command line --------------------------------------------------------------------

def golden_update_command(args) -> int:
    """``glyphmask golden update [--case GLOB] [--force] [--root DIR]``: 0, or 1 when references were refused
    or failed."""
    r = update(getattr(args, "case", None), force=getattr(args, "force", False), progress=True,
               root=getattr(args, "root", None))
    for label, ids in (("created", r.created), ("changed", r.changed), ("svg only", r.svg_only)):
        for i in ids:
            print(f"{label}: {i}")
    for i in r.refused:
        print(f"refused (pixels differ; --force to overwrite): {i}")
    for i, msg in r.errors:
        print(f"error: {i}: {msg}")
    print(f"{len(r.created)} created, {len(r.changed)} changed, {len(r.svg_only)} svg only, "
          f"{len(r.unchanged)} unchanged, {len(r.refused)} refused, {len(r.errors)} errors")
    return 1 if r.refused or r.errors else 0


def golden_check_command(args) -> int:
    """``glyphmask golden check [--case GLOB] [--report DIR] [--root DIR]``: 0 when every case passes, else 1
    with the failing cases listed."""
    report = getattr(args, "report", None) or "golden-report"
    r = check(getattr(args, "case", None), report, root=getattr(args, "root", None), progress=True)
    print(r.table())
    for c in r.failures:
        print(f"FAIL {c.id}: {'; '.join(c.problems)}")
    print(f"{len(r.cases) - len(r.failures)}/{len(r.cases)} cases pass; report in {os.path.join(report, 'index.html')}")
    return 0 if r.ok else 1


def add_golden_subcommands(subparsers) -> None:
    """Add ``glyphmask golden update|check`` to an argparse subparsers object.

    >>> import argparse
    >>> p = argparse.ArgumentParser(); add_golden_subcommands(p.add_subparsers(dest="command"))
    >>> a = p.parse_args(["golden", "check", "--case", "text/*"]); a.case, a.run is golden_check_command
    ('text/*', True)
    """
    g = subparsers.add_parser("golden", help="golden-image suite against tiny-skia (resvg-py)")
    gs = g.add_subparsers(dest="golden_command", required=True)
    u = gs.add_parser("update", help="re-render references through resvg-py (refuses changed pixels unless --force)")
    u.add_argument("--case", default=None, help='fnmatch glob over "topic/case" (default: all)')
    u.add_argument("--force", action="store_true", help="overwrite references whose pixels change")
    u.add_argument("--root", default=None, help="golden folder (default: the checkout's golden/)")
    u.set_defaults(run=golden_update_command)
    c = gs.add_parser("check", help="render every case with glyphmask and compare with its reference")
    c.add_argument("--case", default=None, help='fnmatch glob over "topic/case" (default: all)')
    c.add_argument("--report", default="golden-report", help="report folder (default golden-report)")
    c.add_argument("--root", default=None, help="golden folder (default: the checkout's golden/)")
    c.set_defaults(run=golden_check_command)

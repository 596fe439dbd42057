"""Comparison: premultiplied figures of an image against its reference (and the exact one), per case."""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass, field

import numpy as np

from .cases import Case, GoldenError, TextCase, _progress, default_root, discover, load_case, tolerance_for
from .exact import exact_image, premultiply_color
from .reference import decode_png
from .report import CheckResult, write_report, write_triptych

__all__ = [
    "CaseResult",
    "ImageComparison",
    "ImageTolerance",
    "check",
    "check_case",
    "compare",
    "compare_images",
    "premultiply",
]


def premultiply(rgba: np.ndarray) -> np.ndarray:
    """Straight uint8 RGBA -> premultiplied float64 in 0..255 (not rounded: no second quantisation).

    >>> premultiply(np.array([[[255, 0, 0, 128]]], np.uint8)).tolist()
    [[[128.0, 0.0, 0.0, 128.0]]]
    """
    a = np.asarray(rgba, np.float64)
    out = a.copy()
    out[..., :3] *= a[..., 3:4] / 255.0
    return out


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
    out = {
        "diff": diff,
        "active": active,
        "active_pixels": n,
        "max_diff": float(diff.max()) if diff.size else 0.0,
        "mean_diff": float(diff[active].mean()) if n else 0.0,
    }
    if exact is not None:
        eg = np.abs(actual - exact).max(-1)
        et = np.abs(expected - exact).max(-1)
        out.update(
            err_glyphmask=float(eg[active].mean()) if n else 0.0,
            err_tiny_skia=float(et[active].mean()) if n else 0.0,
            max_err_glyphmask=float(eg.max()),
            max_err_tiny_skia=float(et.max()),
        )
    return out


@dataclass(frozen=True)
class ImageTolerance:
    """Limits for comparing an image with its stored golden image (levels of 1/255, premultiplied RGBA, the
    largest of the four channels per pixel), as the pytest plugin's ``golden_image`` applies them.

    max_diff: no pixel may differ by more. 32 = two samples of a 16-sample pixel (255/16 = 15.9 levels each):
    a last-bit floating-point difference that flips the sample nearest an edge, on the two edges of a corner
    pixel, passes; moving an edge by 1/4 px flips about four samples per edge pixel (64 levels) and fails.
    mean_diff: the mean difference over active pixels (those not of the image's background, its most common
    colour) may not exceed it. 1.0 lets a few flipped samples through but fails a colour, gamma or alpha
    change of 2 levels or more over the drawing, which max_diff alone would let pass.

    >>> ImageTolerance(), ImageTolerance.of(0)
    (ImageTolerance(max_diff=32.0, mean_diff=1.0), ImageTolerance(max_diff=0.0, mean_diff=0.0))
    """

    max_diff: float = 32.0
    mean_diff: float = 1.0

    def __post_init__(self):
        for name in ("max_diff", "mean_diff"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 <= v <= 255:
                raise GoldenError(f"tolerance.{name}: got {v!r}, expected a number in 0..255 (levels of 1/255)")
            object.__setattr__(self, name, float(v))

    @classmethod
    def of(cls, tolerance) -> ImageTolerance:
        """None -> the defaults; a number -> that max_diff (and a mean_diff no larger); an ImageTolerance as is."""
        if tolerance is None:
            return cls()
        if isinstance(tolerance, cls):
            return tolerance
        if isinstance(tolerance, (int, float)) and not isinstance(tolerance, bool):
            return cls(max_diff=tolerance, mean_diff=min(float(tolerance), cls.mean_diff))
        raise GoldenError(f"tolerance: got {tolerance!r}, expected None, a number of levels or an ImageTolerance")


@dataclass
class ImageComparison:
    """The figures of ``compare_images`` and what failed (empty ``problems``: within the tolerance)."""

    max_diff: float
    mean_diff: float
    active_pixels: int
    over: int  # pixels differing by more than max_diff
    worst: tuple  # (x, y) of the largest difference
    diff: np.ndarray  # (H, W) per-pixel difference in levels
    problems: list

    @property
    def ok(self) -> bool:
        return not self.problems


def compare_images(expected: np.ndarray, actual: np.ndarray, tolerance=None) -> ImageComparison:
    """Compare two straight uint8 RGBA images of the same size under ``tolerance`` (see ImageTolerance).

    >>> e = np.zeros((4, 8, 4), np.uint8); e[:, :4] = 255; a = e.copy(); a[0, 0, 3] = 239  # one sample of 16
    >>> r = compare_images(e, a); r.ok, r.max_diff, r.mean_diff, r.active_pixels
    (True, 16.0, 1.0, 16)
    >>> compare_images(e, a, tolerance=8).problems
    ['max difference 16.0 levels at (x=0, y=0) > 8; 1 pixels over']
    """
    tol = ImageTolerance.of(tolerance)
    if expected.shape != actual.shape:
        raise GoldenError(
            f"image: got {actual.shape[1]}x{actual.shape[0]}, expected "
            f"{expected.shape[1]}x{expected.shape[0]} (the stored image's size)"
        )
    pe, pa = premultiply(expected), premultiply(actual)
    colours, counts = np.unique(expected.reshape(-1, 4), axis=0, return_counts=True)
    background = premultiply(colours[np.argmax(counts)])
    fig = compare(pe, pa, None, background)
    diff = fig["diff"]
    y, x = np.unravel_index(int(np.argmax(diff)), diff.shape)
    over = int((diff > tol.max_diff).sum())
    problems = []
    if fig["max_diff"] > tol.max_diff:
        problems.append(
            f"max difference {fig['max_diff']:.1f} levels at (x={x}, y={y}) > {tol.max_diff:g}; {over} pixels over"
        )
    if fig["mean_diff"] > tol.mean_diff:
        problems.append(
            f"mean difference {fig['mean_diff']:.2f} > {tol.mean_diff:g} over {fig['active_pixels']} active pixels"
        )
    return ImageComparison(
        fig["max_diff"], fig["mean_diff"], fig["active_pixels"], over, (int(x), int(y)), diff, problems
    )


def check_case(case: Case, report_dir: str | None = None) -> CaseResult:
    """Render one case with glyphmask and judge it against its reference PNG (see the module doc).

    A triptych (expected | difference | actual) goes to ``report_dir`` when the case fails.
    """
    from ..scene import render_scene

    try:
        scene, meta = load_case(case)
    except GoldenError as e:
        return CaseResult(case.id, case.topic, False, [], problems=[str(e)])
    crit = list(meta.get("criteria", ["a", "b"]))
    tol = tolerance_for(case, meta)
    res = CaseResult(case.id, case.topic, True, crit, why=meta.get("why", ""), tolerance=dataclasses.asdict(tol))
    try:
        with open(case.file("png"), "rb") as f:
            ref = decode_png(f.read())
    except OSError:
        res.passed = False
        res.problems.append("no reference PNG: run 'glyphmask golden update'")
        return res
    try:
        with open(case.file("svg"), encoding="utf-8") as f:
            svg = f.read()
    except OSError:
        svg = None
    if svg is None or svg.rstrip("\n") != scene.to_svg():
        res.passed = False
        res.problems.append(
            "stale: the .svg differs from Scene.to_svg() (scene or SVG export changed); "
            "run 'glyphmask golden update --force' after reviewing"
        )
    if ref.shape[:2] != (scene.height, scene.width):
        res.passed = False
        res.problems.append(f"reference is {ref.shape[1]}x{ref.shape[0]}, scene is {scene.width}x{scene.height}")
        return res
    text_case = isinstance(scene, TextCase)  # colour glyphs: drawn by render_text, no exact reference
    actual_rgba = (scene.render() if text_case else render_scene(scene)).array
    expected, actual = premultiply(ref), premultiply(actual_rgba)
    exact = None if text_case else exact_image(scene, meta.get("reference"))
    bg = (premultiply_color(scene.background) if scene.background is not None else np.zeros(4)) * 255.0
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
        elif res.err_glyphmask > tol.ratio * res.err_tiny_skia + tol.margin:  # type: ignore[operator]  # set with exact
            res.problems.append(
                f"(b) glyphmask mean error {res.err_glyphmask:.2f} > {tol.ratio} x tiny-skia's "
                f"{res.err_tiny_skia:.2f} + {tol.margin}"
            )
    res.passed = not res.problems
    if not res.passed and report_dir is not None:
        res.triptych = f"{case.topic}/{case.name}.png"
        write_triptych(os.path.join(report_dir, res.triptych), ref, actual_rgba, fig["diff"], tol.max_diff)
    return res


def check(
    cases_glob: str | None = None, report_dir: str | None = "golden-report", *, root=None, progress: bool = False
) -> CheckResult:
    """Check every case (or those matching ``cases_glob``); write the report (summary.json, index.html,
    a triptych per failing case) into ``report_dir`` unless it is None."""
    cases = discover(root, cases_glob)
    if not cases:
        raise GoldenError(f"no golden cases match {cases_glob!r} under {root or default_root()!r}")
    results = [check_case(c, report_dir) for c in _progress(cases, progress, "golden check")]
    out = CheckResult(results, report_dir)
    if report_dir is not None:
        write_report(out, report_dir)
    return out

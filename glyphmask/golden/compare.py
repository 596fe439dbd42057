"""Comparison: premultiplied figures of an image against its reference (and the exact one), per case."""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass, field

import numpy as np

from .cases import Case, GoldenError, _progress, default_root, discover, load_case, tolerance_for
from .exact import exact_image, premultiply_color
from .reference import decode_png
from .report import CheckResult, write_report, write_triptych

__all__ = ["premultiply", "compare", "CaseResult", "check_case", "check"]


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
    out = {"diff": diff, "active": active, "active_pixels": n, "max_diff": float(diff.max()) if diff.size else 0.0,
           "mean_diff": float(diff[active].mean()) if n else 0.0}
    if exact is not None:
        eg = np.abs(actual - exact).max(-1)
        et = np.abs(expected - exact).max(-1)
        out.update(err_glyphmask=float(eg[active].mean()) if n else 0.0,
                   err_tiny_skia=float(et[active].mean()) if n else 0.0,
                   max_err_glyphmask=float(eg.max()), max_err_tiny_skia=float(et.max()))
    return out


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
        elif res.err_glyphmask > tol.ratio * res.err_tiny_skia + tol.margin:
            res.problems.append(f"(b) glyphmask mean error {res.err_glyphmask:.2f} > {tol.ratio} x tiny-skia's "
                                f"{res.err_tiny_skia:.2f} + {tol.margin}")
    res.passed = not res.problems
    if not res.passed and report_dir is not None:
        res.triptych = f"{case.topic}/{case.name}.png"
        write_triptych(os.path.join(report_dir, res.triptych), ref, actual_rgba, fig["diff"], tol.max_diff)
    return res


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
        write_report(out, report_dir)
    return out

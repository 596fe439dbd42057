"""Reports: the expected | difference | actual triptych, the per-topic summary and the HTML page."""

from __future__ import annotations

import html
import json
import os
from dataclasses import dataclass

import numpy as np

from .reference import resvg_versions

__all__ = ["CheckResult", "heat_scale", "side_by_side", "triptych", "write_report", "write_triptych"]


def _checker(h: int, w: int, cell: int = 4) -> np.ndarray:
    yy, xx = np.mgrid[0:h, 0:w]
    v = np.where(((yy // cell) + (xx // cell)) % 2 == 0, 255.0, 204.0)
    return np.repeat(v[..., None], 3, axis=-1)


def _over_checker(rgba: np.ndarray) -> np.ndarray:
    a = rgba[..., 3:4].astype(np.float64) / 255.0
    return rgba[..., :3] * a + _checker(*rgba.shape[:2]) * (1.0 - a)


def heat_scale(diff: np.ndarray, limit: float) -> float:
    """The difference shown as full yellow: the largest difference within ``limit`` (at least 1 level), so a
    failure by mean difference (every pixel a few levels off) is as visible as one by a single pixel.

    >>> heat_scale(np.array([[0.0, 20.0]]), 32), heat_scale(np.array([[0.0, 200.0]]), 32)
    (20.0, 32.0)
    """
    return max(1.0, min(float(diff.max(initial=0.0)), float(limit)))


def _heat(diff: np.ndarray, limit: float) -> np.ndarray:
    """Black (equal) through red to yellow at ``heat_scale``; beyond ``limit`` magenta."""
    v = np.clip(diff / heat_scale(diff, limit), 0.0, 1.0)
    rgb = np.stack([np.minimum(1.0, 2 * v), np.maximum(0.0, 2 * v - 1), np.zeros_like(v)], -1) * 255.0
    rgb[diff > limit] = (255, 0, 255)
    return rgb


def _enlarged(strip: np.ndarray, h: int, w: int) -> np.ndarray:
    scale = max(1, min(8, 256 // max(h, w, 1)))
    strip = np.repeat(np.repeat(strip, scale, axis=0), scale, axis=1)
    return np.clip(strip + 0.5, 0, 255).astype(np.uint8)


def triptych(expected: np.ndarray, actual: np.ndarray, diff: np.ndarray, limit: float) -> np.ndarray:
    """expected | difference | actual side by side, as uint8 RGB (H*s, (3*W + 4)*s, 3), enlarged by a whole
    factor s (up to 8) so small images stay readable.

    expected, actual: straight uint8 RGBA (H, W, 4), drawn over a checkerboard; diff: (H, W) levels of 1/255,
    black = equal, yellow = ``heat_scale(diff, limit)`` levels, magenta = beyond ``limit``.

    >>> e = np.zeros((2, 3, 4), np.uint8); t = triptych(e, e, np.zeros((2, 3)), 32); t.shape, t.dtype
    ((16, 104, 3), dtype('uint8'))
    """
    h, w = diff.shape
    gap = np.full((h, 2, 3), 255.0)
    strip = np.concatenate([_over_checker(expected), gap, _heat(diff, limit), gap, _over_checker(actual)], axis=1)
    return _enlarged(strip, h, w)


def side_by_side(expected: np.ndarray, actual: np.ndarray) -> np.ndarray:
    """expected | actual of different sizes, each over a checkerboard, top-aligned on white, enlarged as
    ``triptych`` does: what a size change looks like, where no difference can be computed.

    >>> side_by_side(np.zeros((2, 3, 4), np.uint8), np.zeros((4, 3, 4), np.uint8)).shape
    (32, 64, 3)
    """
    h = max(expected.shape[0], actual.shape[0])
    panels = []
    for img in (expected, actual):
        panel = np.full((h, img.shape[1], 3), 255.0)
        panel[: img.shape[0]] = _over_checker(img)
        panels += [panel, np.full((h, 2, 3), 255.0)]
    return _enlarged(np.concatenate(panels[:-1], axis=1), h, max(expected.shape[1], actual.shape[1]))


def write_triptych(path: str, expected: np.ndarray, actual: np.ndarray, diff, limit: float) -> str:
    """Save ``triptych(...)`` as a PNG at ``path`` (folders created), or ``side_by_side`` when ``diff`` is None
    (the sizes differ); returns ``path``."""
    from PIL import Image as PILImage

    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    rgb = side_by_side(expected, actual) if diff is None else triptych(expected, actual, diff, limit)
    PILImage.fromarray(rgb, "RGB").save(path)
    return path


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
            out.append(
                {
                    "topic": topic,
                    "cases": len(cs),
                    "failed": sum(not c.passed for c in cs),
                    "worst_diff": max((c.max_diff for c in cs if "a" in c.criteria), default=0.0),
                    "worst_diff_b_only": max((c.max_diff for c in cs if "a" not in c.criteria), default=None),
                    "mean_diff": float(np.mean([c.mean_diff for c in cs])) if cs else 0.0,
                    "with_exact": len(ex),
                    "err_glyphmask": float(np.mean([c.err_glyphmask for c in ex])) if ex else None,
                    "err_tiny_skia": float(np.mean([c.err_tiny_skia for c in ex])) if ex else None,
                }
            )
        return out

    def table(self) -> str:
        """The summary as a Markdown table."""
        rows = [
            "| topic | cases | failed | worst diff vs tiny-skia (a) | (b)-only cases | mean diff | "
            "mean error vs exact: glyphmask | tiny-skia |",
            "|---|---:|---:|---:|---:|---:|---:|---:|",
        ]
        for s in self.summary():

            def f(v):
                return "-" if v is None else f"{v:.2f}"

            bo = s["worst_diff_b_only"]
            rows.append(
                f"| {s['topic']} | {s['cases']} | {s['failed']} | {s['worst_diff']:.0f} | "
                f"{'-' if bo is None else f'{bo:.0f}'} | "
                f"{s['mean_diff']:.2f} | {f(s['err_glyphmask'])} | {f(s['err_tiny_skia'])} |"
            )
        return "\n".join(rows)


def write_report(result: CheckResult, report_dir: str) -> None:
    """summary.json and index.html (failing cases first, with their triptychs) into ``report_dir``."""
    os.makedirs(report_dir, exist_ok=True)
    data = {
        "versions": resvg_versions(),
        "ok": result.ok,
        "summary": result.summary(),
        "failures": [c.id for c in result.failures],
        "cases": [c.as_dict() for c in result.cases],
    }
    with open(os.path.join(report_dir, "summary.json"), "w", encoding="utf-8") as f:
        json.dump(data, f, indent=1)
    esc = html.escape

    def fmt(v):
        return "" if v is None else f"{v:.2f}"

    rows = []
    for c in sorted(result.cases, key=lambda c: (c.passed, c.id)):
        img = f'<br><img src="{esc(c.triptych)}">' if c.triptych else ""
        rows.append(
            f'<tr class="{"ok" if c.passed else "fail"}"><td>{esc(c.id)}</td>'
            f"<td>{'pass' if c.passed else 'FAIL'}</td><td>{''.join(c.criteria)}</td>"
            f"<td>{c.max_diff:.0f}</td><td>{c.mean_diff:.2f}</td><td>{c.over_threshold}</td>"
            f"<td>{fmt(c.err_glyphmask)}</td><td>{fmt(c.err_tiny_skia)}</td>"
            f"<td>{esc('; '.join(c.problems))}{img}</td></tr>"
        )
    summary = "".join(
        f"<tr><td>{esc(s['topic'])}</td><td>{s['cases']}</td><td>{s['failed']}</td>"
        f"<td>{s['worst_diff']:.0f}</td><td>{fmt(s['err_glyphmask'])}</td>"
        f"<td>{fmt(s['err_tiny_skia'])}</td></tr>"
        for s in result.summary()
    )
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

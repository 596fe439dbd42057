"""Benchmark plots (matplotlib, Agg): time against error with the Pareto front, and cost against work size.

Points are plain dicts, so every benchmark (and bench/all.py, from the JSON files) can feed them:
``{"label": "glyphmask mask16", "time": seconds, "error": mean abs error, "glyphmask": True}``;
``"reference": True`` marks the error reference, drawn hollow (its "error" is a cross-check value).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

__all__ = ["cost_vs_size", "pareto_front", "time_vs_error"]


def pareto_front(points: Sequence[dict]) -> list[int]:
    """Indices of the points no other point beats in both time and error (lower is better), by time."""
    ok = [i for i, p in enumerate(points) if _finite(p.get("time")) and _finite(p.get("error"))]
    front = []
    for i in ok:
        ti, ei = points[i]["time"], points[i]["error"]
        if not any(
            points[j]["time"] <= ti and points[j]["error"] <= ei and (points[j]["time"] < ti or points[j]["error"] < ei)
            for j in ok
            if j != i
        ):
            front.append(i)
    return sorted(front, key=lambda i: points[i]["time"])


def _finite(v) -> bool:
    return isinstance(v, (int, float)) and math.isfinite(v) and v > 0


def _major_labels_only(ax) -> None:
    """No minor tick labels: on a log axis spanning under a decade they pile up into an unreadable row."""
    from matplotlib.ticker import NullFormatter

    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.yaxis.set_minor_formatter(NullFormatter())


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")  # files only; no display on the bench machine
    import matplotlib.pyplot as plt

    return plt


def time_vs_error(
    path,
    panels: Sequence[tuple[str, Sequence[dict]]],
    *,
    time_unit: str = "us",
    error_label: str = "mean abs alpha error over inked pixels",
    suptitle: str | None = None,
) -> Path:
    """One log-log panel per (title, points); the Pareto front joined by a dashed step line."""
    plt = _pyplot()
    scale = {"us": 1e6, "ms": 1e3, "s": 1.0}[time_unit]
    n = max(1, len(panels))
    fig, axes = plt.subplots(1, n, figsize=(5.2 * n, 4.2), squeeze=False)
    for ax, (title, pts) in zip(axes[0], panels):
        pts = [p for p in pts if _finite(p.get("time")) and _finite(p.get("error"))]
        front = pareto_front(pts)
        for i, p in enumerate(pts):
            x, y = p["time"] * scale, p["error"]
            colour = "tab:blue" if p.get("glyphmask") else "tab:gray"
            face = "none" if p.get("reference") else colour
            ax.scatter(
                [x],
                [y],
                s=55 if i in front else 30,
                marker="o" if p.get("glyphmask") else "s",
                facecolors=face,
                edgecolors=colour,
                zorder=3,
            )
            # Alternate label above/below so labels of near-coincident points stay readable.
            ax.annotate(
                p["label"] + (" (ref)" if p.get("reference") else ""),
                (x, y),
                xytext=(5, 4 if i % 2 else -10),
                textcoords="offset points",
                fontsize=7.5,
            )
        if len(front) > 1:
            fx = [pts[i]["time"] * scale for i in front]
            fy = [pts[i]["error"] for i in front]
            ax.step(fx, fy, where="post", ls="--", lw=1, color="tab:red", zorder=2, label="Pareto front")
            ax.legend(fontsize=7.5, loc="upper right")
        ax.set_xscale("log")
        ax.set_yscale("log")
        _major_labels_only(ax)
        ax.set_xlabel(f"time ({time_unit}, median)")
        ax.set_ylabel(error_label, fontsize=8.5)
        ax.set_title(title, fontsize=10)
        ax.grid(True, which="both", alpha=0.25)
        ax.margins(0.25)
    if suptitle:
        fig.suptitle(suptitle, fontsize=10)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def cost_vs_size(path, panels: Sequence[tuple[str, str, str, dict]], *, suptitle: str | None = None) -> Path:
    """One log-log panel per (title, x label, y label, {series label: [(x, y), ...]})."""
    plt = _pyplot()
    n = max(1, len(panels))
    fig, axes = plt.subplots(1, n, figsize=(5.2 * n, 4.0), squeeze=False)
    for ax, (title, xlabel, ylabel, series) in zip(axes[0], panels):
        xs = set()
        for label, xy in series.items():
            xy = sorted((x, y) for x, y in xy if _finite(x) and _finite(y))
            if not xy:
                continue
            xs.update(x for x, _ in xy)
            gm = label.startswith("glyphmask") or label.startswith("gm-")
            ax.plot(
                [x for x, _ in xy],
                [y for _, y in xy],
                marker="o" if gm else "s",
                ms=4,
                lw=1.6 if gm else 1.0,
                ls="-" if gm else "--",
                label=label,
            )
        ax.set_xscale("log")
        ax.set_yscale("log")
        if xs:  # the measured sizes as plain tick labels, not 2x10^1
            ax.set_xticks(sorted(xs), [f"{x:g}" for x in sorted(xs)])
            ax.minorticks_off()
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.set_title(title, fontsize=10)
        ax.grid(True, which="both", alpha=0.25)
        ax.legend(fontsize=7, loc="upper left")
    if suptitle:
        fig.suptitle(suptitle, fontsize=10)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path

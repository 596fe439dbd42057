"""Golden cases: the folder layout, discovery, loading a case's scene and its per-topic tolerance."""

from __future__ import annotations

import dataclasses
import fnmatch
import json
import os
import sys
from dataclasses import dataclass
from typing import cast

__all__ = [
    "DEFAULT_TOLERANCE",
    "TOLERANCES",
    "Case",
    "GoldenError",
    "TextCase",
    "Tolerance",
    "default_root",
    "discover",
    "load_case",
    "tolerance_for",
]


class GoldenError(ValueError):
    """A golden case or folder is unusable (bad JSON, missing files, resvg failure)."""


@dataclass(frozen=True)
class Tolerance:
    """Per-topic limits, in 1/255 levels of premultiplied RGBA (golden-cases/README.md derives them).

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
    # rect/circle/ellipse, stroked paths and transformed items: curves and corners, as paths (2Q + C + 1)
    "shapes": Tolerance(max_diff=97, ratio=1.4),
    # Colour glyphs (TextCase, criterion (a) only): each layer's edges as the glyphs above (2Q + C + 1);
    # where layers meet, both renderers blend the same two colours, so an inner edge's coverage difference
    # scales the colour difference by at most 1: the bound is unchanged. Gradients: both evaluate at pixel
    # centres from the same 8-bit stops (a level or two of rounding, within the bound).
    "color": Tolerance(max_diff=97, ratio=2.0),
}
DEFAULT_TOLERANCE = Tolerance(max_diff=97, ratio=2.0)


def default_root() -> str:
    """The golden-cases/ folder of a source checkout (beside the package), else ./golden-cases."""
    here = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "golden-cases")
    return here if os.path.isdir(here) else os.path.join(os.getcwd(), "golden-cases")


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


class TextCase:
    """A case drawn by ``render_text`` instead of a scene: colour glyphs (COLR, CBDT), which scene items, one
    colour per shape, do not draw. JSON: {"width", "height", "background", "render_text": {"text", "font",
    "size", "at": [x, y], "color"}}; "font" is a bundled font name or a path relative to the repository
    (the golden root's parent). Its SVG is one ``<text>``: resvg shapes and paints the colour glyphs itself
    (it draws COLR v0/v1 layers, solid fills, linear and radial gradients, transforms and clip boxes, and
    CBDT bitmaps; not sweep gradients, PaintComposite modes or the foreground colour, so no case uses them).
    There is no exact reference: criterion (a) only.
    """

    items = ()  # nothing for the exact reference

    def __init__(self, data: dict, root: str, where: str):
        from ..color import parse_color
        from ..font import resolve_font

        try:
            self.width, self.height = int(data["width"]), int(data["height"])
            rt = dict(data["render_text"])
            self.text, self.size = str(rt["text"]), float(rt["size"])
            self.at = (float(rt["at"][0]), float(rt["at"][1]))
            self.color = rt.get("color", "#000000")
            bg = data.get("background")
            self.background = None if bg is None else parse_color(bg, "background")
            self._bg = bg
            name = rt["font"]
            path = os.path.join(os.path.dirname(os.path.abspath(root)), name)
            self.font = resolve_font(path if os.path.exists(path) else name)
        except (KeyError, TypeError, ValueError, IndexError, OSError) as e:
            raise GoldenError(f"{where}: not a render_text case ({type(e).__name__}: {e})") from None

    def font_files(self) -> list[str]:
        """The font's file (see reference.reference_fonts, which hands resvg a WOFF/WOFF2 file as sfnt)."""
        return [cast(str, self.font.path)]  # resolved from a file

    def to_svg(self) -> str:
        from xml.sax.saxutils import escape

        W, H = self.width, self.height
        bg = "" if self._bg is None else f'<rect width="{W}" height="{H}" fill="{self._bg}"/>\n'
        return (
            f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" viewBox="0 0 {W} {H}">\n{bg}'
            f'<text font-family="{escape(self.font.family)}" font-size="{self.size:g}" x="{self.at[0]:g}" '
            f'y="{self.at[1]:g}" fill="{self.color}">{escape(self.text)}</text>\n</svg>'
        )

    def render(self):
        from ..text import render_text

        return render_text(
            self.text,
            self.font,
            self.size,
            origin=self.at,
            width=self.width,
            height=self.height,
            color=self.color,
            background=self._bg,
        )


def load_case(case: Case):
    """(Scene or TextCase, meta): the case's scene and its "_golden" object ({} when absent)."""
    from ..scene import Scene

    try:
        with open(case.file("json"), encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        raise GoldenError(f"{case.id}: cannot read the scene ({e})") from None
    meta = data.get("_golden", {}) if isinstance(data, dict) else {}
    try:
        scene = (
            TextCase(data, case.root, case.id)
            if isinstance(data, dict) and "render_text" in data
            else Scene.from_json(data)
        )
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

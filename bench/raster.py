"""Raster benchmark: the 95 printable ASCII glyphs of DejaVu Sans, glyphmask against FreeType, Skia and Blend2D.

    python bench/raster.py [--quick] [--out DIR] [--font PATH] [--reps N] [--sizes 16 48] [--glyphs N]
    python -m bench.raster ...   (from the repository root; also "glyphmask bench raster")

Speed: per (size, quality) ONE glyphmask.fill_batch call rasterizes all 95
glyphs from already-parsed outlines (each glyph's Path and its font-units ->
mask transform are prepared outside the timing), on one thread (threads=1),
and again on every core (threads=None, "all cores"); FreeType (freetype-py,
FT_LOAD_NO_HINTING | FT_LOAD_RENDER, one FT_Load_Glyph per glyph by glyph
index), Skia (drawPath of a prebuilt skia.Path per glyph, anti-aliased)
and Blend2D (fill_path of a prebuilt, pre-flattened blend2d.Path per glyph)
run side by side in the same process, with interleaved repetitions
(for rep: for size: for peer). Reported: microseconds per glyph (median,
min, max) and ratios of medians against FreeType's load+render.

Error: mean, max and RMS absolute alpha error over inked pixels (either image
has alpha > INK_EPS = 1e-9, which discards the area kernel's float residues)
against glyphmask's exact area mode, for mask16, mask64, FreeType, Skia,
Blend2D and tiny-skia (through resvg-py), at pen origins (0, 0) and (0.3, 0.7)
(quantized to 1/64 px, the resolution of FreeType's 26.6 delta).
FreeType's bitmaps are placed with bitmap_left/bitmap_top; that placement is
checked by shifting each peer's image by -1, 0, +1 px in x and y: zero shift
must give the lowest error. Swept edge: the stem of "l" (a rectangle) moved
right in 1/64 px steps; the number of distinct alpha values one row takes
shows each rasterizer's coverage resolution. The area reference itself is
cross-checked against 4096-sample supersampling. See bench/README.md.

Writes results.json, results.md and the plots time_vs_error_<size>px.png and
cost_vs_size.png into --out (default bench/out/).
"""

from __future__ import annotations

import argparse
import ctypes
import io
import math
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

try:  # imported as part of a package (e.g. the CLI's "glyphmask bench raster")
    from . import common, plot
except ImportError:  # run as a script: python bench/raster.py
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import common
    import plot

__all__ = ["load_glyphs", "main", "make_frames", "measure_errors", "pareto_points", "swept_edge_levels"]

import glyphmask
from glyphmask import raster as gm_raster
from glyphmask.flatten import flatten, flatten_batch
from glyphmask.kernels.area import area_coverage
from glyphmask.kernels.fill import fill_nonzero
from glyphmask.path import CLOSE, CUBIC, LINE, MOVE, QUAD
from glyphmask.samples import pattern

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
FONT_CANDIDATES = (
    REPO / "glyphmask" / "fonts" / "DejaVuSans.ttf",
    Path("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"),
)
DEFAULT_OUT = HERE / "out"

SIZES = (12, 16, 24, 48, 96)
QUICK_SIZES = (12, 16, 48)
QUALITIES = ("mask16", "mask64", "area")
#: Pen origins for the error part, in pixels (y down). Quantized to 1/64 px below.
ORIGINS = ((0.0, 0.0), (0.3, 0.7))
CHARS = "".join(chr(c) for c in range(32, 127))  # the 95 printable ASCII characters
TARGET_SIZE = 16
TARGETS = {"mask16": 0.5, "area": 1.0}  # max ratio of time per glyph vs FreeType at TARGET_SIZE


def quantize_origin(o):
    """Origins on FreeType's 1/64 px grid, so every peer can be placed exactly alike."""
    return tuple(round(v * 64) / 64 for v in o)


# -- glyphs and frames --------------------------------------------------------------------------------


@dataclass
class Glyph:
    char: str
    name: str
    gid: int
    path: glyphmask.Path
    bounds: tuple | None  # exact ink bounds in font units (xMin, yMin, xMax, yMax), None when blank


@dataclass
class Frame:
    """Where a glyph's mask image lies in the pixel plane (y down) for one size and pen origin."""

    left: int
    top: int
    width: int
    height: int
    transform: tuple  # font units -> mask pixels: x' = s u + e, y' = -s v + f


def pick_chars(n: int | None) -> str:
    """The first n of an even spread over CHARS (all 95 when n is None), so a small set still has letters."""
    if n is None or n >= len(CHARS):
        return CHARS
    if n < 1:
        raise ValueError(f"--glyphs: got {n}, expected >= 1")
    return "".join(CHARS[round(i * (len(CHARS) - 1) / max(n - 1, 1))] for i in range(n))


def load_glyphs(font_path: Path, chars: str = CHARS):
    from fontTools.pens.boundsPen import BoundsPen
    from fontTools.ttLib import TTFont

    font = TTFont(str(font_path))
    upem = font["head"].unitsPerEm
    cmap = font.getBestCmap()
    gs = font.getGlyphSet()
    glyphs = []
    for ch in chars:
        name = cmap[ord(ch)]
        pen = glyphmask.PathPen(gs)
        gs[name].draw(pen)
        bp = BoundsPen(gs)
        gs[name].draw(bp)
        glyphs.append(Glyph(ch, name, font.getGlyphID(name), pen.path, bp.bounds))
    return glyphs, upem


def make_frames(glyphs, size: int, origin, upem: int) -> list[Frame]:
    """Per glyph: the ink bbox at this size and pen origin, grown to whole pixels plus a 1 px border."""
    s = size / upem
    ox, oy = origin
    frames = []
    for g in glyphs:
        if g.bounds is None:
            left, top, right, bottom = math.floor(ox) - 1, math.floor(oy) - 1, math.floor(ox) + 1, math.floor(oy) + 1
        else:
            x0, y0, x1, y1 = g.bounds
            left = math.floor(ox + x0 * s) - 1
            right = math.ceil(ox + x1 * s) + 1
            top = math.floor(oy - y1 * s) - 1
            bottom = math.ceil(oy - y0 * s) + 1
        frames.append(Frame(left, top, right - left, bottom - top, (s, 0.0, 0.0, -s, ox - left, oy - top)))
    return frames


def transformed_points(path: glyphmask.Path, t) -> np.ndarray:
    a, b, c, d, e, f = t
    p = path.points
    return np.stack([a * p[:, 0] + c * p[:, 1] + e, b * p[:, 0] + d * p[:, 1] + f], axis=1)


def _walk_pixels(path: glyphmask.Path, t):
    """(verb, [points...]) in mask pixel coordinates."""
    pts = transformed_points(path, t)
    i = 0
    for v in path.verbs:
        n = {MOVE: 1, LINE: 1, QUAD: 2, CUBIC: 3, CLOSE: 0}[int(v)]
        yield int(v), pts[i : i + n]
        i += n


def _f32(v: float) -> str:
    return np.format_float_positional(np.float32(v), unique=True, trim="-")


def svg_document(path: glyphmask.Path, frame: Frame) -> str:
    """The glyph as one SVG <path>, coordinates in pixels, canvas = the frame (identity transform)."""
    cmd = {MOVE: "M", LINE: "L", QUAD: "Q", CUBIC: "C", CLOSE: "Z"}
    d = []
    for v, pts in _walk_pixels(path, frame.transform):
        d.append(cmd[v] + " ".join(f"{_f32(x)} {_f32(y)}" for x, y in pts))
    w, h = frame.width, frame.height
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}">'
        f'<path d="{" ".join(d) or "M0 0"}" fill="#000" fill-rule="nonzero"/></svg>'
    )


def skia_path(path: glyphmask.Path, frame: Frame):
    import skia

    sp = skia.Path()
    for v, pts in _walk_pixels(path, frame.transform):
        q = [float(c) for c in pts.reshape(-1)]
        if v == MOVE:
            sp.moveTo(*q)
        elif v == LINE:
            sp.lineTo(*q)
        elif v == QUAD:
            sp.quadTo(*q)
        elif v == CUBIC:
            sp.cubicTo(*q)
        else:
            sp.close()
    return sp


# -- peers ------------------------------------------------------------------------------------------


class FreeTypePeer:
    """One freetype.Face per size, char size set once (pixel size = size at 72 dpi), no hinting."""

    def __init__(self, font_path: Path, size: int):
        import freetype

        self.ft = freetype
        self.face = freetype.Face(str(font_path))
        self.face.set_char_size(size * 64, size * 64, 72, 72)
        if self.face.size.x_ppem != size:
            raise RuntimeError(f"FreeType: x_ppem {self.face.size.x_ppem}, expected {size}")
        self._face_ptr = self.face._FT_Face
        self._load = freetype.FT_Load_Glyph
        self.render_flags = freetype.FT_LOAD_NO_HINTING | freetype.FT_LOAD_RENDER
        self.load_flags = freetype.FT_LOAD_NO_HINTING | freetype.FT_LOAD_NO_BITMAP
        self.set_origin((0.0, 0.0))

    def set_origin(self, origin) -> None:
        """FT_Set_Transform with an identity matrix and a 26.6 delta; FreeType's y points up."""
        ft = self.ft
        dx, dy = round(origin[0] * 64), -round(origin[1] * 64)
        if dx / 64 != origin[0] or -dy / 64 != origin[1]:
            raise ValueError(f"origin {origin} is not on the 1/64 px grid")
        self.face.set_transform(ft.Matrix(0x10000, 0, 0, 0x10000), ft.Vector(dx, dy))

    def timed(self, gids, flags):
        load, face = self._load, self._face_ptr

        def run():
            err = 0
            for gid in gids:
                err |= load(face, gid, flags)
            if err:
                raise RuntimeError(f"FT_Load_Glyph failed ({err})")

        return run

    def bitmap(self, gid):
        """Render one glyph; returns (alpha float64 (rows, width), left, top) in the y-down pixel plane."""
        self.face.load_glyph(gid, self.render_flags)
        slot = self.face.glyph
        bm = slot.bitmap
        rows, width, pitch = bm.rows, bm.width, bm.pitch
        if rows == 0 or width == 0:
            return np.zeros((0, 0)), 0, 0
        if bm.pixel_mode != self.ft.FT_PIXEL_MODE_GRAY or pitch <= 0:
            raise RuntimeError(f"FreeType: unexpected bitmap (mode {bm.pixel_mode}, pitch {pitch})")
        buf = ctypes.string_at(bm._FT_Bitmap.buffer, rows * pitch)
        a = np.frombuffer(buf, np.uint8).reshape(rows, pitch)[:, :width].astype(np.float64) / 255.0
        # bitmap_left/top: the bitmap's top-left corner relative to the pen, y up -> row -top.
        return a, slot.bitmap_left, -slot.bitmap_top


class SkiaPeer:
    """A prebuilt skia.Path per glyph in its frame's pixel coordinates; one A8 surface per glyph."""

    def __init__(self, glyphs, frames):
        import skia

        self.skia = skia
        self.paint = skia.Paint(AntiAlias=True, Color=skia.ColorBLACK)
        self.paths = [skia_path(g.path, f) for g, f in zip(glyphs, frames)]
        self.surfaces = [skia.Surface.MakeRaster(skia.ImageInfo.MakeA8(f.width, f.height)) for f in frames]
        self.canvases = [s.getCanvas() for s in self.surfaces]

    def timed(self):
        pairs = list(zip(self.canvases, self.paths))
        paint = self.paint

        def run():
            for canvas, path in pairs:
                canvas.clear(0)
                canvas.drawPath(path, paint)

        return run

    def images(self):
        self.timed()()
        return [
            s.makeImageSnapshot().toarray().reshape(s.height(), s.width()).astype(np.float64) / 255.0
            for s in self.surfaces
        ]


def blend2d_path(path: glyphmask.Path, frame: Frame):
    """The glyph as a blend2d.Path in frame pixels, flattened with glyphmask's own flattener.

    The binding has only move_to/line_to, so curves are flattened first, with the same tolerance
    (config.FLATTEN_TOLERANCE, 1/128 px) that fill_batch uses: Blend2D then fills exactly the polygon
    the area reference measures, and its error is its rasterizer's alone.
    """
    import blend2d

    bp = blend2d.Path()
    segs = flatten(path, frame.transform)
    end = None
    for x0, y0, x1, y1 in segs.tolist():
        if end != (x0, y0):  # a new contour (flatten closes each contour explicitly)
            bp.move_to(x0, y0)
        bp.line_to(x1, y1)
        end = (x1, y1)
    return bp


class Blend2DPeer:
    """Per glyph a prebuilt blend2d.Path and its own frame-sized image (premultiplied BGRA) and context.

    Blend2D's rendering context is synchronous (no worker threads) and treats pixel (i, j) as the
    square [i, i+1) x [j, j+1), as Skia and glyphmask do, so frame coordinates land in the same pixels.
    Timed per glyph: clear the image (numpy fill of the context's own buffer, 1 call; the binding has no
    clear, and SRC_COPY + fill_all would cost 4 binding calls) and fill_path (non-zero, black).
    """

    def __init__(self, glyphs, frames):
        import blend2d

        self.images = [blend2d.Image(f.width, f.height) for f in frames]
        self.contexts = [blend2d.Context(im) for im in self.images]
        for c in self.contexts:
            c.set_fill_style_rgba(0, 0, 0, 255)
        self.views = [im.asarray() for im in self.images]  # zero-copy (H, W, 4) views
        self.paths = [blend2d_path(g.path, f) for g, f in zip(glyphs, frames)]

    def timed(self):
        triples = list(zip(self.views, self.contexts, self.paths))

        def run():
            for view, ctx, path in triples:
                view.fill(0)
                ctx.fill_path(path)

        return run

    def alphas(self):
        self.timed()()
        return [v[:, :, 3].astype(np.float64) / 255.0 for v in self.views]


def tiny_skia_images(glyphs, frames):
    """Each glyph through resvg-py (tiny-skia): alpha of a black fill, or None where resvg failed."""
    import resvg_py
    from PIL import Image

    out = []
    for g, f in zip(glyphs, frames):
        try:
            png = resvg_py.svg_to_bytes(svg_string=svg_document(g.path, f), skip_system_fonts=True)
            im = Image.open(io.BytesIO(bytes(png))).convert("RGBA")
            a = np.asarray(im)[:, :, 3].astype(np.float64) / 255.0
            if a.shape != (f.height, f.width):
                raise RuntimeError(f"resvg returned {a.shape}, expected {(f.height, f.width)}")
            out.append(a)
        except BaseException as e:  # resvg can panic (PanicException is a BaseException)
            if isinstance(e, (KeyboardInterrupt, SystemExit)):
                raise
            print(f"  tiny-skia failed on {g.char!r}: {type(e).__name__}: {e}", file=sys.stderr)
            out.append(None)
    return out


# -- error measurement -------------------------------------------------------------------------------


#: A pixel is inked when its alpha exceeds this. The area kernel's running sums leave float
#: residues (|a| <= ~5e-16) in pixels the glyph does not touch; real coverage slivers are >= 1e-6.
#: With "> 0", about a fifth of the "inked" pixels at 16 px would be such residues, diluting the mean.
INK_EPS = 1e-9


class ErrAcc:
    """Mean, max and RMS absolute alpha error over inked pixels (either image > INK_EPS), over glyphs."""

    def __init__(self):
        self.sum = 0.0
        self.sumsq = 0.0
        self.n = 0
        self.max = 0.0
        self.glyphs = 0
        self.failed = 0

    def add(self, ref, ref_left, ref_top, img, img_left, img_top):
        if img is None:
            self.failed += 1
            return
        h1, w1 = ref.shape
        h2, w2 = img.shape
        x0, y0 = min(ref_left, img_left), min(ref_top, img_top)
        x1, y1 = max(ref_left + w1, img_left + w2), max(ref_top + h1, img_top + h2)
        A = np.zeros((y1 - y0, x1 - x0))
        B = np.zeros_like(A)
        A[ref_top - y0 : ref_top - y0 + h1, ref_left - x0 : ref_left - x0 + w1] = ref
        B[img_top - y0 : img_top - y0 + h2, img_left - x0 : img_left - x0 + w2] = img
        ink = (A > INK_EPS) | (B > INK_EPS)
        d = np.abs(A - B)[ink]
        self.glyphs += 1
        if d.size:
            self.sum += float(d.sum())
            self.sumsq += float(np.dot(d, d))
            self.n += int(d.size)
            self.max = max(self.max, float(d.max()))

    def result(self) -> dict:
        return {
            "mean": self.sum / self.n if self.n else math.nan,
            "max": self.max,
            "rmse": math.sqrt(self.sumsq / self.n) if self.n else math.nan,
            "inked_pixels": self.n,
            "glyphs": self.glyphs,
            "failed": self.failed,
        }


SHIFTS = [(dx, dy) for dy in (-1, 0, 1) for dx in (-1, 0, 1)]


def peer_images(glyphs, frames, origin, ft, *, with_skia=True, with_blend2d=True, with_tiny_skia=False):
    """{peer: [(alpha float64, left, top), ...]} for one size and pen origin; "area" is the reference."""
    paths = [g.path for g in glyphs]
    whs = [(f.width, f.height) for f in frames]
    tfs = [f.transform for f in frames]
    out = {
        "area": [
            (a.astype(np.float64), f.left, f.top)
            for a, f in zip(glyphmask.fill_batch(paths, whs, transforms=tfs, quality="area"), frames)
        ]
    }
    for q in ("mask16", "mask64"):
        masks = glyphmask.fill_batch(paths, whs, transforms=tfs, quality=q)
        out[q] = [(glyphmask.coverage(m).astype(np.float64), f.left, f.top) for m, f in zip(masks, frames)]
    ft.set_origin(origin)
    out["freetype"] = [ft.bitmap(g.gid) for g in glyphs]
    ft.set_origin((0.0, 0.0))
    if with_skia:
        out["skia"] = [(a, f.left, f.top) for a, f in zip(SkiaPeer(glyphs, frames).images(), frames)]
    if with_blend2d:
        out["blend2d"] = [(a, f.left, f.top) for a, f in zip(Blend2DPeer(glyphs, frames).alphas(), frames)]
    if with_tiny_skia:
        out["tiny-skia"] = [(a, f.left, f.top) for a, f in zip(tiny_skia_images(glyphs, frames), frames)]
    return out


def measure_errors(
    glyphs, upem, font_path, sizes, *, with_skia=True, with_blend2d=True, with_tiny_skia=True, log=print
):
    """errors[(size, origin_index)][peer] = {...}; alignment[(size, origin_index)][peer] = {shift: mean}."""
    errors, alignment = {}, {}
    for size in sizes:
        ft = FreeTypePeer(font_path, size)
        for oi, origin in enumerate(ORIGINS):
            origin = quantize_origin(origin)
            frames = make_frames(glyphs, size, origin, upem)
            peers = peer_images(
                glyphs,
                frames,
                origin,
                ft,
                with_skia=with_skia,
                with_blend2d=with_blend2d,
                with_tiny_skia=with_tiny_skia,
            )
            ref = [a for a, _, _ in peers.pop("area")]
            errs, align = {}, {}
            for name, imgs in peers.items():
                acc = ErrAcc()
                # Masks share the reference's frame by construction; every other peer is checked.
                shift_acc = {s: ErrAcc() for s in SHIFTS} if name not in ("mask16", "mask64") else None
                for r, f, (img, il, it) in zip(ref, frames, imgs):
                    acc.add(r, f.left, f.top, img, il, it)
                    if shift_acc is not None:
                        for (dx, dy), sa in shift_acc.items():
                            sa.add(r, f.left, f.top, img, il + dx, it + dy)
                errs[name] = acc.result()
                if shift_acc is not None:
                    means = {s: sa.result()["mean"] for s, sa in shift_acc.items()}
                    best = min(means, key=lambda s: means[s])
                    align[name] = {
                        "mean_by_shift": {f"{dx:+d},{dy:+d}": m for (dx, dy), m in means.items()},
                        "best_shift": list(best),
                        "zero_is_best": best == (0, 0),
                    }
            errors[(size, oi)] = errs
            alignment[(size, oi)] = align
            log(
                f"  errors {size:>3} px origin {origin}: "
                + ", ".join(f"{k} {v['mean']:.4f}/{v['max']:.3f}" for k, v in errs.items())
            )
    return errors, alignment


def swept_edge_levels(font_path, upem, size=16, *, steps=64, with_skia=True, with_blend2d=True, with_tiny_skia=True):
    """Distinct alpha values along one row of the stem of "l" as the pen moves right in 1/steps px steps.

    DejaVu Sans "l" is a rectangle (its stem is 1.44 px wide at 16 px), so the row's pixels see its two
    vertical edges at every fractional position: a rasterizer with exact coverage gives about
    2 x steps + 1 levels, a sample mask with k distinct sample columns gives k + 1. Also returned:
    the max deviation from the area reference along the sweep.
    """
    glyphs, _ = load_glyphs(font_path, "l")
    g = glyphs[0]
    ft = FreeTypePeer(font_path, size)
    y_mid = -round((g.bounds[1] + g.bounds[3]) / 2 * size / upem)  # a row well inside the stem (y down)
    values, dev = {}, {}
    for k in range(steps):
        origin = (k / steps, 0.0)
        frames = make_frames(glyphs, size, origin, upem)
        imgs = peer_images(
            glyphs, frames, origin, ft, with_skia=with_skia, with_blend2d=with_blend2d, with_tiny_skia=with_tiny_skia
        )
        x0, x1 = frames[0].left - 1, frames[0].left + frames[0].width + 1  # the row, with room for shifts
        rows = {}
        for name, ((img, left, top),) in imgs.items():
            row = np.zeros(x1 - x0)
            if img is not None and 0 <= y_mid - top < img.shape[0]:
                row[left - x0 : left - x0 + img.shape[1]] = img[y_mid - top]
            rows[name] = row
        for name, row in rows.items():
            values.setdefault(name, set()).update(np.round(row, 6).tolist())
            dev[name] = max(dev.get(name, 0.0), float(np.abs(row - rows["area"]).max()))
    return {name: {"levels": len(v), "max_dev_vs_area": dev[name]} for name, v in values.items()}


def area_vs_supersampling(glyphs, upem, size, factor=8):
    """Cross-check of the reference: area mode vs mask64 at factor x resolution (64 factor^2 samples/px)."""
    frames = make_frames(glyphs, size, quantize_origin(ORIGINS[1]), upem)
    paths = [g.path for g in glyphs]
    ref = glyphmask.fill_batch(
        paths, [(f.width, f.height) for f in frames], transforms=[f.transform for f in frames], quality="area"
    )
    big = glyphmask.fill_batch(
        paths,
        [(f.width * factor, f.height * factor) for f in frames],
        transforms=[tuple(factor * v for v in f.transform) for f in frames],
        quality="mask64",
    )
    acc = ErrAcc()
    for r, m, f in zip(ref, big, frames):
        ss = glyphmask.coverage(m).astype(np.float64).reshape(f.height, factor, f.width, factor).mean(axis=(1, 3))
        acc.add(r.astype(np.float64), 0, 0, ss, 0, 0)
    return {"size": size, "samples_per_pixel": 64 * factor * factor, **acc.result()}


# -- timing -------------------------------------------------------------------------------------------


def speed_entries(glyphs, upem, font_path, sizes, with_skia=True, with_blend2d=True):
    """Entries ordered for rep: for size: for peer. Keys are (size, peer)."""
    entries = []
    keep = []  # keep FreeType faces and Skia surfaces alive
    paths = [g.path for g in glyphs]
    gids = [g.gid for g in glyphs]
    n = len(glyphs)
    for size in sizes:
        frames = make_frames(glyphs, size, (0.0, 0.0), upem)
        whs = [(f.width, f.height) for f in frames]
        tfs = [f.transform for f in frames]
        for q in QUALITIES:
            entries.append(
                common.Entry(
                    (size, q),
                    lambda q=q, whs=whs, tfs=tfs: glyphmask.fill_batch(
                        paths, whs, transforms=tfs, quality=q, threads=1
                    ),
                    n,
                )
            )
        entries += outline_entries(paths, whs, tfs, size)
        ft = FreeTypePeer(font_path, size)
        keep.append(ft)
        entries.append(common.Entry((size, "freetype"), ft.timed(gids, ft.render_flags), n))
        entries.append(common.Entry((size, "freetype-load"), ft.timed(gids, ft.load_flags), n))
        if with_skia:
            sk = SkiaPeer(glyphs, frames)
            keep.append(sk)
            entries.append(common.Entry((size, "skia"), sk.timed(), n))
        if with_blend2d:
            b2 = Blend2DPeer(glyphs, frames)
            keep.append(b2)
            entries.append(common.Entry((size, "blend2d"), b2.timed(), n))
    return entries, keep


#: From-parsed-outline cases beside fill_batch (one thread): one fill_masks call per glyph, the fused kernel
#: alone, and fill_batch on every core (threads=None: split when the batch has the work, glyphmask.parallel).
OUTLINE_CASES = ("fill_masks16", "kernel16", "kernel64", "cores16", "cores64")
#: Issue 10's targets (ratio of medians against FreeType load+render at TARGET_SIZE, non-zero).
OUTLINE_TARGETS = {"mask16": 2.0, "fill_masks16": 3.0, "mask64": 4.0, "kernel16": 1.0, "kernel64": 2.0}


def packed_arrays(paths, tfs):
    """verbs, verb_off, points, point_off, mats: the packed form fill_packed and the fused kernel take."""
    n = len(paths)
    verb_off = np.zeros(n + 1, np.int64)
    point_off = np.zeros(n + 1, np.int64)
    verb_off[1:] = np.cumsum([p.verbs.size for p in paths])
    point_off[1:] = np.cumsum([len(p.points) for p in paths])
    return (
        np.concatenate([p.verbs for p in paths]),
        verb_off,
        np.concatenate([p.points for p in paths]),
        point_off,
        np.array(tfs, np.float64),
    )


def fused_kernel(paths, whs, tfs, samples):
    """The fused numba call alone on prebuilt packed arrays: validation, flattening and fill, masks allocated."""
    verbs, verb_off, points, point_off, mats = packed_arrays(paths, tfs)
    widths = np.array([w for w, _ in whs], np.int64)
    heights = np.array([h for _, h in whs], np.int64)
    out_off = np.zeros(len(paths) + 1, np.int64)
    out_off[1:] = np.cumsum(widths * heights)
    dims = int(heights.max()), int(widths.max()), int((widths * heights).max())
    dtype = np.uint16 if samples == 16 else np.uint64

    def run():
        flat = np.zeros(out_off[-1], dtype)
        gm_raster._run(
            verbs, verb_off, points, point_off, mats, widths, heights, out_off, flat, False, samples, *dims, None
        )

    return run


def outline_entries(paths, whs, tfs, size):
    """Entries for OUTLINE_CASES at one size (keys (size, case))."""
    n = len(paths)
    each = list(zip(paths, whs, tfs))

    def masks_each():
        for p, (w, h), t in each:
            glyphmask.fill_masks(p, w, h, transform=t)

    def all_cores(q):
        return lambda: glyphmask.fill_batch(paths, whs, transforms=tfs, quality=q, threads=None)

    return [
        common.Entry((size, "fill_masks16"), masks_each, n),
        *(common.Entry((size, f"kernel{s}"), fused_kernel(paths, whs, tfs, s), n) for s in (16, 64)),
        *(common.Entry((size, f"cores{s}"), all_cores(f"mask{s}"), n) for s in (16, 64)),
    ]


def outline_targets(ratios) -> list[dict]:
    out = []
    for case, lim in OUTLINE_TARGETS.items():
        r = ratios.get((TARGET_SIZE, case))
        if r is not None:
            out.append(
                {
                    "what": f"{PEER_LABEL[case]} vs FreeType load+render at {TARGET_SIZE} px (issue 10)",
                    "measured": f"{r['ratio']:.2f}x",
                    "target": f"<= {lim}x",
                    "met": bool(r["ratio"] <= lim),
                    "value": r["ratio"],
                    "limit": lim,
                }
            )
    return out


def _point_validation(paths, tfs, points, point_off, mats):
    """A call that runs fill_batch's point validation alone, for whichever front end is installed."""
    if hasattr(gm_raster, "_checked_points"):  # per-path checks
        checked = [(p, gm_raster._check_matrix(t)) for p, t in zip(paths, tfs)]

        def run():
            for p, m in checked:
                gm_raster._checked_points(p, m)

        return run
    if hasattr(gm_raster, "_check_points"):  # one vectorised check over the batch
        return lambda: gm_raster._check_points(points, point_off, mats)
    return None


def profile_entries(glyphs, upem, sizes):
    """Where fill_batch's time goes: Python front end vs the numba kernels, with prebuilt arrays."""
    entries, meta = [], {}
    paths = [g.path for g in glyphs]
    n = len(glyphs)
    verbs = np.concatenate([p.verbs for p in paths])
    points = np.concatenate([p.points for p in paths])
    verb_off = np.zeros(n + 1, np.int64)
    point_off = np.zeros(n + 1, np.int64)
    verb_off[1:] = np.cumsum([p.verbs.size for p in paths])
    point_off[1:] = np.cumsum([len(p.points) for p in paths])
    for size in sizes:
        frames = make_frames(glyphs, size, (0.0, 0.0), upem)
        whs = [(f.width, f.height) for f in frames]
        tfs = [f.transform for f in frames]
        mats = np.array(tfs, np.float64)
        segs, seg_off = flatten_batch(verbs, verb_off, points, point_off, mats)
        widths = np.array([w for w, _ in whs], np.int64)
        heights = np.array([h for _, h in whs], np.int64)
        out_off = np.zeros(n + 1, np.int64)
        out_off[1:] = np.cumsum(widths * heights)
        meta[size] = {"segments_per_glyph": len(segs) / n, "pixels_per_glyph": float(out_off[-1]) / n}
        validate = _point_validation(paths, tfs, points, point_off, mats)
        if validate is not None:
            entries.append(common.Entry((size, "validate points (Python)"), validate, n))
        entries.append(
            common.Entry(
                (size, "_flatten_many (prep + flatten)"), lambda tfs=tfs: gm_raster._flatten_many(paths, tfs), n
            )
        )
        entries.append(
            common.Entry(
                (size, "flatten_batch kernel"),
                lambda mats=mats: flatten_batch(verbs, verb_off, points, point_off, mats),
                n,
            )
        )
        for q in QUALITIES:
            entries.append(
                common.Entry(
                    (size, f"fill_batch {q}"),
                    lambda q=q, whs=whs, tfs=tfs: glyphmask.fill_batch(
                        paths, whs, transforms=tfs, quality=q, threads=1
                    ),
                    n,
                )
            )
            if q == "area":

                def kern(segs=segs, seg_off=seg_off, heights=heights, widths=widths, out_off=out_off):
                    flat = np.zeros(out_off[-1], np.float32)
                    area_coverage(segs, seg_off, heights, widths, out_off, flat, False)
            else:  # the fused kernel (validation + flattening + fill); today's edge-flag kernel as reference
                pat = pattern(16 if q == "mask16" else 64)

                def ref(segs=segs, seg_off=seg_off, heights=heights, widths=widths, out_off=out_off, pat=pat):
                    flat = np.zeros(out_off[-1], pat.dtype)
                    fill_nonzero(segs, seg_off, heights, widths, out_off, flat, pat.sub_bit, pat.sub_xoff)

                entries.append(common.Entry((size, f"{q} reference kernel"), ref, n))
                kern = fused_kernel(paths, whs, tfs, pat.samples)
            entries.append(common.Entry((size, f"{q} kernel"), kern, n))
    return entries, meta


# -- report -------------------------------------------------------------------------------------------

PEER_LABEL = {
    "mask16": "glyphmask mask16",
    "mask64": "glyphmask mask64",
    "area": "glyphmask area",
    "fill_masks16": "glyphmask fill_masks per glyph, mask16",
    "kernel16": "glyphmask fused kernel mask16",
    "kernel64": "glyphmask fused kernel mask64",
    "cores16": "glyphmask mask16, all cores",
    "cores64": "glyphmask mask64, all cores",
    "freetype": "FreeType load+render",
    "freetype-load": "FreeType load only",
    "skia": "Skia drawPath",
    "blend2d": "Blend2D fill_path",
    "tiny-skia": "tiny-skia (resvg)",
}
#: Peers of the time-against-error plots (tiny-skia: error only; its time is mostly SVG parsing).
PLOT_PEERS = ("mask16", "mask64", "area", "freetype", "skia", "blend2d")


def pareto_points(size, timing, errors, crosscheck=None) -> list[dict]:
    """Time-against-error points at one size: median s/glyph, mean error pooled over both origins.

    "area" is the reference (error 0 by definition); it is drawn at its measured difference from
    4096-sample supersampling when that cross-check ran, else left out of the plot.
    """
    pts = []
    for peer in PLOT_PEERS:
        t = timing.get((size, peer))
        if t is None:
            continue
        if peer == "area":
            cc = (crosscheck or {}).get(size)
            err = cc["mean"] if cc else math.nan
        else:
            es = [errors.get((size, oi), {}).get(peer) for oi in range(len(ORIGINS))]
            es = [e for e in es if e and e["inked_pixels"]]
            err = (
                sum(e["mean"] * e["inked_pixels"] for e in es) / sum(e["inked_pixels"] for e in es) if es else math.nan
            )
        pts.append(
            {
                "label": PEER_LABEL[peer].replace(" load+render", ""),
                "peer": peer,
                "time": t["median"],
                "error": err,
                "glyphmask": peer in QUALITIES,
                "reference": peer == "area",
            }
        )
    return pts


def write_plots(out_dir, sizes, timing, errors, crosscheck, plot_sizes=(16, 48)) -> list[str]:
    """time_vs_error_<size>px.png (each of plot_sizes measured; else the first size) and cost_vs_size.png."""
    out_dir = Path(out_dir)
    chosen = [s for s in plot_sizes if s in sizes] or list(sizes[:1])
    files = []
    for size in chosen:
        f = plot.time_vs_error(
            out_dir / f"time_vs_error_{size}px.png",
            [(f"glyph raster, DejaVu Sans {size} px", pareto_points(size, timing, errors, crosscheck))],
            time_unit="us",
            suptitle=None,
        )
        files.append(str(f))
    series = {
        PEER_LABEL[p]: [(s, timing[(s, p)]["median"] * 1e6) for s in sizes if (s, p) in timing]
        for p in (*QUALITIES, "freetype", "freetype-load", "skia", "blend2d")
    }
    f = plot.cost_vs_size(
        out_dir / "cost_vs_size.png",
        [("glyph raster (95 ASCII glyphs, uncached)", "glyph size (px per em)", "us per glyph", series)],
    )
    files.append(str(f))
    return files


def build_report(
    info, sizes, timing, ratios, errors, alignment, profile, prof_meta, targets, cfg, sweep=None, crosscheck=None
) -> str:
    o1 = quantize_origin(ORIGINS[1])
    lines = ["# glyphmask raster benchmark", ""]
    lines.append(
        f"{cfg['glyphs']} printable ASCII glyphs of {cfg['font_name']}, unhinted, rasterized from parsed outlines; "
        f"{cfg['reps']} interleaved repetitions, medians (min-max over repetitions). "
        f"Errors: absolute alpha error over inked pixels against glyphmask's exact area mode, "
        f"pen origin (0, 0) and {o1}."
    )
    lines.append("")
    lines.append(
        f"Machine: {info['cpu']}, {info['usable_cpus']} usable CPUs, {info['python']}, "
        f"load average at start {', '.join(f'{x:.2f}' for x in info['loadavg_1_5_15'] or [])}; "
        + ", ".join(f"{k} {v}" for k, v in info["packages"].items() if v)
        + f", FreeType library {info['freetype_library']}."
    )
    lines.append("")
    rows = []
    for size in sizes:
        for peer in (*QUALITIES, *OUTLINE_CASES, "freetype", "freetype-load", "skia", "blend2d", "tiny-skia"):
            t = timing.get((size, peer))
            r = ratios.get((size, peer))
            e0 = errors.get((size, 0), {}).get(peer)
            e1 = errors.get((size, 1), {}).get(peer)
            if t is None and e0 is None:
                continue
            if peer == "area":
                err_cells = ["ref"] * 6
            else:
                err_cells = [
                    cell
                    for e in (e0, e1)
                    for cell in (
                        (common.fmt_err(e["mean"]), common.fmt_err(e["max"], 3), common.fmt_err(e["rmse"]))
                        if e
                        else ("n/a",) * 3
                    )
                ]
            rows.append(
                [
                    size,
                    PEER_LABEL[peer],
                    common.fmt_us(t["median"]) if t else "n/a",
                    f"{common.fmt_us(t['min'])}-{common.fmt_us(t['max'])}" if t else "n/a",
                    common.fmt_ratio(r["ratio"]) if r else "n/a",
                    *err_cells,
                ]
            )
    lines.append(
        common.markdown_table(
            [
                "px",
                "mode",
                "us/glyph",
                "min-max",
                "vs FreeType",
                "mean err (0,0)",
                "max err (0,0)",
                "RMSE (0,0)",
                f"mean err {o1}",
                f"max err {o1}",
                f"RMSE {o1}",
            ],
            rows,
            "rlrrrrrrrrr",
        )
    )
    if sweep:
        lines.append("")
        lines.append(
            f'Swept edge ({sweep["size"]} px "l", pen moved right in 1/{sweep["steps"]} px steps): '
            "distinct alpha levels along one row, and the largest deviation from area along the sweep."
        )
        lines.append("")
        lines.append(
            common.markdown_table(
                ["mode", "levels", "max dev vs area"],
                [
                    [PEER_LABEL.get(k, k), v["levels"], common.fmt_err(v["max_dev_vs_area"], 3)]
                    for k, v in sweep["peers"].items()
                ],
                "lrr",
            )
        )
    if crosscheck:
        lines.append("")
        lines.append(
            "Reference cross-check (area mode vs supersampling with mask64 at 8x resolution, 4096 samples "
            "per pixel, origin "
            + f"{o1}): "
            + "; ".join(f"{s} px mean {c['mean']:.2e} max {c['max']:.2e}" for s, c in sorted(crosscheck.items()))
        )
    lines.append("")
    lines.append("Targets (issues 2 and 10):")
    for t in targets:
        lines.append(
            f"- {t['what']}: measured {t['measured']}, target {t['target']} -> **{'met' if t['met'] else 'not met'}**"
        )
    lines.append("")
    lines.append("Alignment check (mean error against area at integer shifts of the peer's image; 0,0 must be best):")
    for (size, oi), al in sorted(alignment.items()):
        for peer, a in al.items():
            lines.append(
                f"- {size} px, origin {quantize_origin(ORIGINS[oi])}, {peer}: best shift "
                f"{a['best_shift']} ({'ok' if a['zero_is_best'] else 'MISALIGNED'}); "
                f"0,0 {a['mean_by_shift']['+0,+0']:.4f}, next best "
                f"{sorted(v for k, v in a['mean_by_shift'].items() if k != '+0,+0')[0]:.4f}"
            )
    if profile:
        lines.append("")
        lines.append("Profile (us/glyph, medians; kernels timed directly with prebuilt arrays, allocation included):")
        lines.append("")
        prow = []
        for size in sorted(prof_meta):
            p = {k[1]: v["median"] for k, v in profile.items() if k[0] == size}
            for q in QUALITIES:
                full = p[f"fill_batch {q}"]
                kern = p[f"{q} kernel"]
                flat = p["flatten_batch kernel"]
                ref = p.get(f"{q} reference kernel")
                if ref is None:  # area: Python front end (validation included), flatten kernel, fill kernel
                    front, fill, check = full - flat - kern, kern, p.get("validate points (Python)", math.nan)
                else:  # fused kernel: validation and flattening happen inside it
                    front, fill, check = full - kern, kern - flat, math.nan
                prow.append(
                    [
                        size,
                        q,
                        f"{prof_meta[size]['segments_per_glyph']:.0f}",
                        f"{prof_meta[size]['pixels_per_glyph']:.0f}",
                        common.fmt_us(full),
                        common.fmt_us(flat),
                        common.fmt_us(fill),
                        "n/a" if ref is None else common.fmt_us(ref),
                        common.fmt_us(front),
                        common.fmt_us(check),
                        f"{100 * front / full:.0f}%",
                    ]
                )
        lines.append(
            common.markdown_table(
                [
                    "px",
                    "quality",
                    "segs/glyph",
                    "px/glyph",
                    "fill_batch",
                    "flatten kernel",
                    "fill kernel (+ in-kernel validation)",
                    "reference fill kernel",
                    "Python front end",
                    "of which Python point validation",
                    "front end share",
                ],
                prow,
                "rlrrrrrrrrr",
            )
        )
        lines.append("")
        lines.append(
            "mask16/mask64: fill kernel = fused kernel (one numba call: point validation, flattening, fill) "
            "minus the standalone flatten kernel; reference = today's edge-flag kernel (fill_nonzero) on "
            "prebuilt segments. area: flatten and fill are separate kernels after Python validation."
        )
    return "\n".join(lines)


# -- cold glyphs and font open (outline reader) ----------------------------------------------------

PANGRAM = "The quick brown fox jumps over the lazy dog"
#: (label, file, variations for glyphmask, design coordinates for FreeType) of the cold-glyph case.
COLD_FONTS = (
    ("DejaVu Sans", "DejaVuSans.ttf", None, None),
    ("Inter wght=650", "InterVariable.ttf", {"wght": 650}, (650,)),
    ("Cantarell (CFF)", "Cantarell-Regular.otf", None, None),
)
COLD_SIZES = (12, 16, 24, 48)
COLD_TARGETS = {"DejaVu Sans": 1.5, "Inter wght=650": 3.0, "Cantarell (CFF)": 3.0}
OPEN_TARGET = 10.0


class _Pool:
    """Objects made ahead of time, one per timed call, so each call sees a fresh one; making it is not timed,
    and neither is freeing it (used ones are kept until the pool goes)."""

    def __init__(self, make, n):
        self.items = [make() for _ in range(n)]
        self.used = []

    def pop(self):
        item = self.items.pop()
        self.used.append(item)
        return item


def _outline_read(font, gids):
    """What the cache asks a fresh Font for before rasterizing: outlines and ink bounds of ``gids``."""
    if hasattr(font, "glyph_outlines"):
        return font.glyph_outlines(gids)
    return [(font.glyph_path(g), font.glyph_bounds(g)) for g in gids]


def cold_entries(sizes, reps, warmup=2):
    """Per (font, size): fresh Font + fresh GlyphCache get_many vs a fresh FreeType face's load+render.

    Each timed call takes a Font (or face) opened beforehand and never used, so the outline
    reading, placement and raster of every glyph are inside the timing, the font open is not. No other
    Font of the file is alive, so the outline tables are parsed inside the timing too (as FreeType parses
    loca and hmtx when its face is opened, outside it).
    """
    import freetype

    from glyphmask.cache import GlyphCache

    fonts_dir = REPO / "glyphmask" / "fonts"
    entries = []
    calls = warmup + reps
    flags = freetype.FT_LOAD_NO_HINTING | freetype.FT_LOAD_RENDER
    for label, file, var, coords in COLD_FONTS:
        path = fonts_dir / file
        probe = glyphmask.Font(path, variations=var)
        gids = list(dict.fromkeys(probe.glyph_id(c) for c in PANGRAM))
        del probe
        n = len(gids)

        def make_face(path=path, coords=coords, size=None):
            face = freetype.Face(str(path))
            if coords:
                face.set_var_design_coords(coords)
            face.set_char_size(size * 64, size * 64, 72, 72)
            return face

        for size in sizes:
            gm = _Pool(lambda path=path, var=var: glyphmask.Font(path, variations=var), calls)
            ft = _Pool(lambda size=size, mk=make_face: mk(size=size), calls)

            def run_gm(pool=gm, gids=gids, size=size):
                GlyphCache().get_many(pool.pop(), gids, float(size), 16)

            def run_ft(pool=ft, gids=gids):
                face = pool.pop()
                for g in gids:
                    face.load_glyph(g, flags)

            entries.append(common.Entry((label, size, "glyphmask"), run_gm, n, number=1))
            entries.append(common.Entry((label, size, "freetype"), run_ft, n, number=1))
            # The everyday cold case: a font in use (outlines read once), a size not rasterized yet
            # (a fresh GlyphCache per call), vs FreeType's load+render on a face in use.
            in_use = glyphmask.Font(path, variations=var)
            _outline_read(in_use, gids)
            face = make_face(size=size)

            def run_gm_in_use(font=in_use, gids=gids, size=size):
                GlyphCache().get_many(font, gids, float(size), 16)

            def run_ft_in_use(face=face, gids=gids):
                for g in gids:
                    face.load_glyph(g, flags)

            entries.append(common.Entry((label, size, "glyphmask in use"), run_gm_in_use, n, number=1))
            entries.append(common.Entry((label, size, "freetype in use"), run_ft_in_use, n, number=1))
        rd = _Pool(lambda path=path, var=var: glyphmask.Font(path, variations=var), calls)
        entries.append(
            common.Entry(
                (label, 16, "outline read"), lambda pool=rd, gids=gids: _outline_read(pool.pop(), gids), n, number=1
            )
        )
    return entries


def open_entries(reps, warmup=2):
    """Font(path) vs freetype.Face(path) for every bundled font (file bytes in the OS cache)."""
    import freetype

    entries = []
    for path in sorted((REPO / "glyphmask" / "fonts").glob("*.[ot]tf")):
        entries.append(common.Entry((path.stem, "glyphmask"), lambda p=path: glyphmask.Font(p), 1))
        entries.append(common.Entry((path.stem, "freetype"), lambda p=str(path): freetype.Face(p), 1))
    return entries


def run_cold(reps, sizes=COLD_SIZES, progress=True):
    """Cold-glyph and font-open timings: (data for results.json, markdown section)."""
    prog = (
        (lambda what: lambda r, n: print(f"\r  {what} rep {r}/{n}", end="", flush=True))
        if progress
        else (lambda what: None)
    )
    raw = common.run_interleaved(cold_entries(sizes, reps), reps=reps, warmup=2, progress=prog("cold glyphs"))
    print()
    oraw = common.run_interleaved(
        open_entries(reps), reps=reps, warmup=2, min_sample_s=0.005, progress=prog("font open")
    )
    print()
    cold, opened, targets = {}, {}, []
    lines = [
        "## Cold glyphs (fresh Font and GlyphCache, get_many of a pangram's glyphs, 16 samples)",
        "",
        "| font | size | glyphmask us/glyph | FreeType load+render us/glyph | ratio |",
        "|---|---|---|---|---|",
    ]
    for label, *_ in COLD_FONTS:
        for size in sizes:
            g, f = raw[(label, size, "glyphmask")], raw[(label, size, "freetype")]
            r = common.paired_ratios(g, f)["ratio"]
            cold[f"{label}/{size}px"] = {"glyphmask": common.summarize(g), "freetype": common.summarize(f), "ratio": r}
            lines.append(
                f"| {label} | {size} | {common.summarize(g)['median'] * 1e6:.2f} | "
                f"{common.summarize(f)['median'] * 1e6:.2f} | {r:.2f}x |"
            )
            if size == 16:
                lim = COLD_TARGETS[label]
                targets.append(
                    {
                        "what": f"cold glyph {label} at 16 px vs FreeType",
                        "measured": f"{r:.2f}x",
                        "target": f"<= {lim}x",
                        "met": bool(r <= lim),
                        "value": r,
                        "limit": lim,
                    }
                )
    lines += [
        "",
        "## Cold glyphs, font in use (outlines read; a size not rasterized yet: a fresh GlyphCache per call)",
        "",
        "| font | size | glyphmask us/glyph | FreeType load+render (face in use) us/glyph | ratio |",
        "|---|---|---|---|---|",
    ]
    for label, *_ in COLD_FONTS:
        for size in sizes:
            g, f = raw[(label, size, "glyphmask in use")], raw[(label, size, "freetype in use")]
            r = common.paired_ratios(g, f)["ratio"]
            cold[f"{label}/{size}px in use"] = {
                "glyphmask": common.summarize(g),
                "freetype": common.summarize(f),
                "ratio": r,
            }
            lines.append(
                f"| {label} | {size} | {common.summarize(g)['median'] * 1e6:.2f} | "
                f"{common.summarize(f)['median'] * 1e6:.2f} | {r:.2f}x |"
            )
    lines += [
        "",
        "Split at 16 px: outline read (fresh Font: outlines and bounds of the glyphs) and the rest "
        "(placement and raster) of the cold get_many.",
        "",
        "| font | outline read us/glyph | rest us/glyph |",
        "|---|---|---|",
    ]
    for label, *_ in COLD_FONTS:
        rd = common.summarize(raw[(label, 16, "outline read")])["median"]
        tot = common.summarize(raw[(label, 16, "glyphmask")])["median"]
        cold[f"{label}/16px"]["outline_read"] = rd
        lines.append(f"| {label} | {rd * 1e6:.2f} | {(tot - rd) * 1e6:.2f} |")
    lines += [
        "",
        "## Font open (Font(path) vs freetype.Face(path))",
        "",
        "| font | glyphmask ms | FreeType ms | ratio |",
        "|---|---|---|---|",
    ]
    for stem in sorted({k[0] for k in oraw}):
        g, f = oraw[(stem, "glyphmask")], oraw[(stem, "freetype")]
        r = common.paired_ratios(g, f)["ratio"]
        opened[stem] = {"glyphmask": common.summarize(g), "freetype": common.summarize(f), "ratio": r}
        lines.append(
            f"| {stem} | {common.summarize(g)['median'] * 1e3:.3f} | "
            f"{common.summarize(f)['median'] * 1e3:.3f} | {r:.1f}x |"
        )
        targets.append(
            {
                "what": f"font open {stem} vs freetype.Face",
                "measured": f"{r:.1f}x",
                "target": f"<= {OPEN_TARGET}x",
                "met": bool(r <= OPEN_TARGET),
                "value": r,
                "limit": OPEN_TARGET,
            }
        )
    return {
        "cold_glyph_s_per_glyph": cold,
        "font_open_s": opened,
        "cold_targets": targets,
        "raw_cold": raw,
        "raw_open": oraw,
    }, "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="glyphmask bench raster", description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer sizes and repetitions (under ~30 s)")
    ap.add_argument("--out", default=str(DEFAULT_OUT), help="output folder for results.json and results.md")
    ap.add_argument("--font", default=None, help="font file (default: DejaVu Sans)")
    ap.add_argument("--reps", type=int, default=None, help="interleaved repetitions")
    ap.add_argument("--sizes", type=int, nargs="+", default=None, help="glyph sizes in px (default 12 16 24 48 96)")
    ap.add_argument("--glyphs", type=int, default=None, help="use N of the 95 glyphs (an even spread)")
    ap.add_argument("--no-skia", action="store_true", help="leave out skia-python")
    ap.add_argument("--no-blend2d", action="store_true", help="leave out blend2d-py")
    ap.add_argument("--no-tiny-skia", action="store_true", help="leave out tiny-skia (resvg-py) errors")
    ap.add_argument("--no-profile", action="store_true", help="leave out the fill_batch profile")
    ap.add_argument("--no-sweep", action="store_true", help="leave out the swept-edge levels")
    ap.add_argument("--no-plots", action="store_true", help="write no PNG plots (no matplotlib needed)")
    ap.add_argument("--cold-only", action="store_true", help="only the cold-glyph and font-open cases")
    args = ap.parse_args(argv)
    if args.cold_only:
        data, md = run_cold(args.reps or (5 if args.quick else 21), tuple(args.sizes) if args.sizes else COLD_SIZES)
        jp, mp = common.write_results(
            args.out, {"machine": common.machine_info(["glyphmask", "numpy", "numba"]), **data}, md, stem="cold"
        )
        print(md)
        return 0

    t_start = time.perf_counter()
    font_path = Path(args.font) if args.font else next((p for p in FONT_CANDIDATES if p.exists()), None)
    if font_path is None or not font_path.exists():
        print(f"font: not found (tried {', '.join(map(str, FONT_CANDIDATES))}); pass --font PATH", file=sys.stderr)
        return 2
    sizes = tuple(args.sizes) if args.sizes else QUICK_SIZES if args.quick else SIZES
    if any(s < 1 for s in sizes):
        ap.error(f"--sizes: got {list(sizes)}, expected sizes >= 1")
    reps = args.reps or (7 if args.quick else 31)
    min_sample = 0.003 if args.quick else 0.01
    prof_reps = 5 if args.quick else 15
    with_skia = not args.no_skia and common.peer_available("skia", "skia-python", "Skia")
    with_tiny = not args.no_tiny_skia and common.peer_available("resvg_py", "resvg-py", "tiny-skia")
    with_b2d = not args.no_blend2d and common.peer_available("blend2d", "blend2d-py", "Blend2D")

    import freetype

    info = common.machine_info(
        [
            "glyphmask",
            "numpy",
            "numba",
            "fonttools",
            "freetype-py",
            "skia-python",
            "blend2d-py",
            "resvg_py",
            "pillow",
            "matplotlib",
        ],
        extra={
            "freetype_library": ".".join(map(str, freetype.version())),
            "numba_threading": os.environ.get("NUMBA_NUM_THREADS"),
        },
    )
    glyphs, upem = load_glyphs(font_path, pick_chars(args.glyphs))
    cfg = {
        "font": str(font_path),
        "font_name": font_path.stem,
        "units_per_em": upem,
        "sizes": list(sizes),
        "qualities": list(QUALITIES),
        "glyphs": len(glyphs),
        "reps": reps,
        "min_sample_s": min_sample,
        "origins": [quantize_origin(o) for o in ORIGINS],
        "quick": args.quick,
        "chars": "".join(g.char for g in glyphs),
        "peers": {"skia": with_skia, "blend2d": with_b2d, "tiny-skia": with_tiny},
        "freetype_flags": "FT_LOAD_NO_HINTING | FT_LOAD_RENDER (load only: FT_LOAD_NO_HINTING | FT_LOAD_NO_BITMAP)",
    }
    print(f"{len(glyphs)} glyphs, sizes {list(sizes)}, {reps} reps; {info['cpu']}, {info['usable_cpus']} CPUs")

    # Speed.
    entries, keep = speed_entries(glyphs, upem, font_path, sizes, with_skia, with_b2d)
    raw = common.run_interleaved(
        entries,
        reps=reps,
        warmup=3,
        min_sample_s=min_sample,
        progress=lambda r, n: print(f"\r  timing rep {r}/{n}", end="", flush=True),
    )
    print()
    timing = {k: common.summarize(v) for k, v in raw.items()}
    ratios = {k: common.paired_ratios(v, raw[(k[0], "freetype")]) for k, v in raw.items()}

    # Where the time goes.
    profile, prof_meta, prof_raw = {}, {}, {}
    if not args.no_profile:
        pentries, prof_meta = profile_entries(glyphs, upem, sizes)
        prof_raw = common.run_interleaved(
            pentries,
            reps=prof_reps,
            warmup=2,
            min_sample_s=min_sample,
            progress=lambda r, n: print(f"\r  profile rep {r}/{n}", end="", flush=True),
        )
        print()
        profile = {k: common.summarize(v) for k, v in prof_raw.items()}

    # Error.
    errors, alignment = measure_errors(
        glyphs, upem, font_path, sizes, with_skia=with_skia, with_blend2d=with_b2d, with_tiny_skia=with_tiny
    )
    aligned = all(a["zero_is_best"] for al in alignment.values() for a in al.values())
    crosscheck = {s: area_vs_supersampling(glyphs, upem, s) for s in sizes}
    sweep = None
    if not args.no_sweep:
        sweep_size = TARGET_SIZE if TARGET_SIZE in sizes else sizes[0]
        sweep = {
            "size": sweep_size,
            "steps": 64,
            "peers": swept_edge_levels(
                font_path, upem, sweep_size, with_skia=with_skia, with_blend2d=with_b2d, with_tiny_skia=with_tiny
            ),
        }
        print("  swept edge levels: " + ", ".join(f"{k} {v['levels']}" for k, v in sweep["peers"].items()))

    targets = []
    if TARGET_SIZE in sizes:
        for q, lim in TARGETS.items():
            r = ratios[(TARGET_SIZE, q)]["ratio"]
            targets.append(
                {
                    "what": f"{q} time per glyph vs FreeType at {TARGET_SIZE} px",
                    "measured": f"{r:.2f}x",
                    "target": f"<= {lim}x",
                    "met": bool(r <= lim),
                    "value": r,
                    "limit": lim,
                }
            )
        targets += outline_targets(ratios)
        if with_tiny:
            for oi in range(len(ORIGINS)):
                e16 = errors[(TARGET_SIZE, oi)]["mask16"]["mean"]
                ets = errors[(TARGET_SIZE, oi)]["tiny-skia"]["mean"]
                targets.append(
                    {
                        "what": f"mask16 mean error / tiny-skia mean error at {TARGET_SIZE} px, "
                        f"origin {quantize_origin(ORIGINS[oi])}",
                        "measured": f"{e16:.4f} / {ets:.4f} = {e16 / ets:.2f}",
                        "target": "about 0.5 (<= 0.6)",
                        "met": bool(e16 / ets <= 0.6),
                        "value": e16 / ets,
                        "limit": 0.6,
                    }
                )

    info["loadavg_end"] = list(os.getloadavg())
    info["wall_s"] = time.perf_counter() - t_start
    md = build_report(
        info, sizes, timing, ratios, errors, alignment, profile, prof_meta, targets, cfg, sweep, crosscheck
    )
    plots = [] if args.no_plots else write_plots(args.out, sizes, timing, errors, crosscheck)
    pareto = {f"{s}px": pareto_points(s, timing, errors, crosscheck) for s in sizes}
    for pts in pareto.values():
        front = set(plot.pareto_front(pts))
        for i, pt in enumerate(pts):
            pt["pareto"] = i in front
    data = {
        "machine": info,
        "config": cfg,
        "timing_s_per_glyph": timing,
        "ratios_vs_freetype": ratios,
        "errors": {f"{s}px/origin{quantize_origin(ORIGINS[oi])}": e for (s, oi), e in errors.items()},
        "alignment": {f"{s}px/origin{quantize_origin(ORIGINS[oi])}": a for (s, oi), a in alignment.items()},
        "alignment_ok": aligned,
        "swept_edge": sweep,
        "area_vs_supersampling": crosscheck,
        "time_vs_error": pareto,
        "plots": plots,
        "targets": targets,
        "profile_s_per_glyph": profile,
        "profile_meta": prof_meta,
        "raw_samples_s_per_glyph": raw,
        "raw_profile_samples": prof_raw,
    }
    jp, mp = common.write_results(args.out, data, md)
    print()
    print(md)
    print()
    print(f"wrote {jp}, {mp}" + "".join(f", {Path(f).name}" for f in plots) + f" ({info['wall_s']:.1f} s)")
    if not aligned:
        print(
            "ERROR: a peer's image is not aligned with glyphmask's frame (zero shift is not the best)", file=sys.stderr
        )
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Raster benchmark: the 95 printable ASCII glyphs of DejaVu Sans, glyphmask against FreeType (and Skia).

    python bench/raster.py [--quick] [--out DIR] [--font PATH] [--reps N]

Speed: per (size, quality) ONE glyphmask.fill_batch call rasterizes all 95
glyphs from already-parsed outlines (each glyph's Path and its font-units ->
mask transform are prepared outside the timing); FreeType (freetype-py,
FT_LOAD_NO_HINTING | FT_LOAD_RENDER, one FT_Load_Glyph per glyph by glyph
index) and Skia (drawPath of a prebuilt skia.Path per glyph, anti-aliased)
run side by side in the same process, with interleaved repetitions
(for rep: for size: for peer). Reported: microseconds per glyph (median,
min, max) and ratios of medians against FreeType's load+render.

Error: mean and max absolute alpha error over inked pixels (either image has
alpha > INK_EPS = 1e-9, which discards the area kernel's float residues)
against glyphmask's exact area mode, for mask16, mask64, FreeType, Skia and
tiny-skia (through resvg-py), at pen origins (0, 0) and (0.3, 0.7)
(quantized to 1/64 px, the resolution of FreeType's 26.6 delta).
FreeType's bitmaps are placed with bitmap_left/bitmap_top; that placement is
checked by shifting each peer's image by -1, 0, +1 px in x and y: zero shift
must give the lowest error. See bench/README.md for the method.

Writes results.json and results.md into --out (default bench/out/).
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
    from . import common
except ImportError:  # run as a script: python bench/raster.py
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import common

import glyphmask
from glyphmask import raster as gm_raster
from glyphmask.flatten import flatten_batch
from glyphmask.kernels.area import area_coverage
from glyphmask.kernels.fill import fill_nonzero
from glyphmask.path import CLOSE, CUBIC, LINE, MOVE, QUAD
from glyphmask.samples import pattern

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
FONT_CANDIDATES = (REPO / "fonts" / "DejaVuSans.ttf", Path("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"))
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


def load_glyphs(font_path: Path):
    from fontTools.pens.boundsPen import BoundsPen
    from fontTools.ttLib import TTFont

    font = TTFont(str(font_path))
    upem = font["head"].unitsPerEm
    cmap = font.getBestCmap()
    gs = font.getGlyphSet()
    glyphs = []
    for ch in CHARS:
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
        yield int(v), pts[i:i + n]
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
    return (f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}">'
            f'<path d="{" ".join(d) or "M0 0"}" fill="#000" fill-rule="nonzero"/></svg>')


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
        return [s.makeImageSnapshot().toarray().reshape(s.height(), s.width()).astype(np.float64) / 255.0
                for s in self.surfaces]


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
    """Mean and max absolute alpha error over inked pixels (either image > INK_EPS), over glyphs."""

    def __init__(self):
        self.sum = 0.0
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
        A[ref_top - y0:ref_top - y0 + h1, ref_left - x0:ref_left - x0 + w1] = ref
        B[img_top - y0:img_top - y0 + h2, img_left - x0:img_left - x0 + w2] = img
        ink = (A > INK_EPS) | (B > INK_EPS)
        d = np.abs(A - B)[ink]
        self.glyphs += 1
        if d.size:
            self.sum += float(d.sum())
            self.n += int(d.size)
            self.max = max(self.max, float(d.max()))

    def result(self) -> dict:
        return {"mean": self.sum / self.n if self.n else math.nan, "max": self.max, "inked_pixels": self.n,
                "glyphs": self.glyphs, "failed": self.failed}


SHIFTS = [(dx, dy) for dy in (-1, 0, 1) for dx in (-1, 0, 1)]


def measure_errors(glyphs, upem, font_path, sizes, *, with_skia=True, with_tiny_skia=True, log=print):
    """errors[(size, origin_index)][peer] = {...}; alignment[(size, origin_index)][peer] = {shift: mean}."""
    errors, alignment = {}, {}
    for size in sizes:
        ft = FreeTypePeer(font_path, size)
        for oi, origin in enumerate(ORIGINS):
            origin = quantize_origin(origin)
            frames = make_frames(glyphs, size, origin, upem)
            paths = [g.path for g in glyphs]
            whs = [(f.width, f.height) for f in frames]
            tfs = [f.transform for f in frames]
            ref = [a.astype(np.float64) for a in glyphmask.fill_batch(paths, whs, transforms=tfs, quality="area")]
            peers = {}
            for q in ("mask16", "mask64"):
                masks = glyphmask.fill_batch(paths, whs, transforms=tfs, quality=q)
                peers[q] = [(glyphmask.coverage(m).astype(np.float64), f.left, f.top) for m, f in zip(masks, frames)]
            ft.set_origin(origin)
            peers["freetype"] = [ft.bitmap(g.gid) for g in glyphs]
            ft.set_origin((0.0, 0.0))
            if with_skia:
                peers["skia"] = [(a, f.left, f.top) for a, f in zip(SkiaPeer(glyphs, frames).images(), frames)]
            if with_tiny_skia:
                peers["tiny-skia"] = [(a, f.left, f.top) for a, f in zip(tiny_skia_images(glyphs, frames), frames)]
            errs, align = {}, {}
            for name, imgs in peers.items():
                acc = ErrAcc()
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
                    align[name] = {"mean_by_shift": {f"{dx:+d},{dy:+d}": m for (dx, dy), m in means.items()},
                                   "best_shift": list(best), "zero_is_best": best == (0, 0)}
            errors[(size, oi)] = errs
            alignment[(size, oi)] = align
            log(f"  errors {size:>3} px origin {origin}: " +
                ", ".join(f"{k} {v['mean']:.4f}/{v['max']:.3f}" for k, v in errs.items()))
    return errors, alignment


# -- timing -------------------------------------------------------------------------------------------


def speed_entries(glyphs, upem, font_path, sizes, with_skia=True):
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
            entries.append(common.Entry((size, q), lambda q=q, whs=whs, tfs=tfs:
                                        glyphmask.fill_batch(paths, whs, transforms=tfs, quality=q), n))
        ft = FreeTypePeer(font_path, size)
        keep.append(ft)
        entries.append(common.Entry((size, "freetype"), ft.timed(gids, ft.render_flags), n))
        entries.append(common.Entry((size, "freetype-load"), ft.timed(gids, ft.load_flags), n))
        if with_skia:
            sk = SkiaPeer(glyphs, frames)
            keep.append(sk)
            entries.append(common.Entry((size, "skia"), sk.timed(), n))
    return entries, keep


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
        entries.append(common.Entry((size, "_flatten_many (prep + flatten)"),
                                    lambda tfs=tfs: gm_raster._flatten_many(paths, tfs), n))
        entries.append(common.Entry((size, "flatten_batch kernel"),
                                    lambda mats=mats: flatten_batch(verbs, verb_off, points, point_off, mats), n))
        for q in QUALITIES:
            entries.append(common.Entry((size, f"fill_batch {q}"), lambda q=q, whs=whs, tfs=tfs:
                                        glyphmask.fill_batch(paths, whs, transforms=tfs, quality=q), n))
            if q == "area":
                def kern(segs=segs, seg_off=seg_off, heights=heights, widths=widths, out_off=out_off):
                    flat = np.zeros(out_off[-1], np.float32)
                    area_coverage(segs, seg_off, heights, widths, out_off, flat, False)
            else:
                pat = pattern(16 if q == "mask16" else 64)

                def kern(segs=segs, seg_off=seg_off, heights=heights, widths=widths, out_off=out_off, pat=pat):
                    flat = np.zeros(out_off[-1], pat.dtype)
                    fill_nonzero(segs, seg_off, heights, widths, out_off, flat, pat.sub_bit, pat.sub_xoff)
            entries.append(common.Entry((size, f"{q} kernel"), kern, n))
    return entries, meta


# -- report -------------------------------------------------------------------------------------------

PEER_LABEL = {"mask16": "glyphmask mask16", "mask64": "glyphmask mask64", "area": "glyphmask area",
              "freetype": "FreeType load+render", "freetype-load": "FreeType load only", "skia": "Skia drawPath",
              "tiny-skia": "tiny-skia (resvg)"}


def build_report(info, sizes, timing, ratios, errors, alignment, profile, prof_meta, targets, cfg) -> str:
    o1 = quantize_origin(ORIGINS[1])
    lines = ["# glyphmask raster benchmark", ""]
    lines.append(f"95 printable ASCII glyphs of {cfg['font_name']}, unhinted, rasterized from parsed outlines; "
                 f"{cfg['reps']} interleaved repetitions, medians (min-max over repetitions). "
                 f"Errors: absolute alpha error over inked pixels against glyphmask's exact area mode, "
                 f"pen origin (0, 0) and {o1}.")
    lines.append("")
    lines.append(f"Machine: {info['cpu']}, {info['usable_cpus']} usable CPUs, {info['python']}, "
                 f"load average at start {', '.join(f'{x:.2f}' for x in info['loadavg_1_5_15'] or [])}; "
                 + ", ".join(f"{k} {v}" for k, v in info["packages"].items() if v) +
                 f", FreeType library {info['freetype_library']}.")
    lines.append("")
    rows = []
    for size in sizes:
        for peer in (*QUALITIES, "freetype", "freetype-load", "skia", "tiny-skia"):
            t = timing.get((size, peer))
            r = ratios.get((size, peer))
            e0 = errors.get((size, 0), {}).get(peer)
            e1 = errors.get((size, 1), {}).get(peer)
            if t is None and e0 is None:
                continue
            if peer == "area":
                e0 = e1 = None
                err_cells = ["ref", "ref", "ref", "ref"]
            else:
                err_cells = [common.fmt_err(e0["mean"]) if e0 else "n/a", common.fmt_err(e0["max"], 3) if e0 else "n/a",
                             common.fmt_err(e1["mean"]) if e1 else "n/a", common.fmt_err(e1["max"], 3) if e1 else "n/a"]
            rows.append([size, PEER_LABEL[peer],
                         common.fmt_us(t["median"]) if t else "n/a",
                         f"{common.fmt_us(t['min'])}-{common.fmt_us(t['max'])}" if t else "n/a",
                         common.fmt_ratio(r["ratio"]) if r else "n/a", *err_cells])
    lines.append(common.markdown_table(
        ["px", "mode", "us/glyph", "min-max", "vs FreeType", "mean err (0,0)", "max err (0,0)",
         f"mean err {o1}", f"max err {o1}"], rows, "rlrrrrrrr"))
    lines.append("")
    lines.append("Targets (issue 2):")
    for t in targets:
        lines.append(f"- {t['what']}: measured {t['measured']}, target {t['target']} -> "
                     f"**{'met' if t['met'] else 'not met'}**")
    lines.append("")
    lines.append("Alignment check (mean error against area at integer shifts of the peer's image; 0,0 must be best):")
    for (size, oi), al in sorted(alignment.items()):
        for peer, a in al.items():
            lines.append(f"- {size} px, origin {quantize_origin(ORIGINS[oi])}, {peer}: best shift "
                         f"{a['best_shift']} ({'ok' if a['zero_is_best'] else 'MISALIGNED'}); "
                         f"0,0 {a['mean_by_shift']['+0,+0']:.4f}, next best "
                         f"{sorted(v for k, v in a['mean_by_shift'].items() if k != '+0,+0')[0]:.4f}")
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
                prow.append([size, q, f"{prof_meta[size]['segments_per_glyph']:.0f}",
                             f"{prof_meta[size]['pixels_per_glyph']:.0f}", common.fmt_us(full),
                             common.fmt_us(flat), common.fmt_us(kern), common.fmt_us(full - flat - kern),
                             common.fmt_us(p.get("validate points (Python)", math.nan)),
                             f"{100 * (full - flat - kern) / full:.0f}%"])
        lines.append(common.markdown_table(
            ["px", "quality", "segs/glyph", "px/glyph", "fill_batch", "flatten kernel", "fill kernel",
             "Python front end", "of which point validation", "front end share"], prow, "rlrrrrrrrr"))
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="glyphmask bench raster", description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer sizes and repetitions (under ~30 s)")
    ap.add_argument("--out", default=str(DEFAULT_OUT), help="output folder for results.json and results.md")
    ap.add_argument("--font", default=None, help="font file (default: DejaVu Sans)")
    ap.add_argument("--reps", type=int, default=None, help="interleaved repetitions")
    ap.add_argument("--no-skia", action="store_true", help="leave out skia-python")
    ap.add_argument("--no-tiny-skia", action="store_true", help="leave out tiny-skia (resvg-py) errors")
    ap.add_argument("--no-profile", action="store_true", help="leave out the fill_batch profile")
    args = ap.parse_args(argv)

    t_start = time.perf_counter()
    font_path = Path(args.font) if args.font else next((p for p in FONT_CANDIDATES if p.exists()), None)
    if font_path is None or not font_path.exists():
        print(f"font: not found (tried {', '.join(map(str, FONT_CANDIDATES))}); pass --font PATH", file=sys.stderr)
        return 2
    sizes = QUICK_SIZES if args.quick else SIZES
    reps = args.reps or (7 if args.quick else 31)
    min_sample = 0.003 if args.quick else 0.01
    prof_reps = 5 if args.quick else 15
    with_skia = not args.no_skia
    if with_skia:
        try:
            import skia  # noqa: F401
        except ImportError:
            print("skia-python not installed: leaving Skia out", file=sys.stderr)
            with_skia = False
    with_tiny = not args.no_tiny_skia
    if with_tiny:
        try:
            import resvg_py  # noqa: F401
        except ImportError:
            print("resvg-py not installed: leaving tiny-skia out", file=sys.stderr)
            with_tiny = False

    import freetype

    info = common.machine_info(
        ["glyphmask", "numpy", "numba", "fonttools", "freetype-py", "skia-python", "resvg_py", "pillow"],
        extra={"freetype_library": ".".join(map(str, freetype.version())),
               "numba_threading": os.environ.get("NUMBA_NUM_THREADS")})
    glyphs, upem = load_glyphs(font_path)
    cfg = {"font": str(font_path), "font_name": font_path.stem, "units_per_em": upem, "sizes": list(sizes),
           "qualities": list(QUALITIES), "glyphs": len(glyphs), "reps": reps, "min_sample_s": min_sample,
           "origins": [quantize_origin(o) for o in ORIGINS], "quick": args.quick,
           "freetype_flags": "FT_LOAD_NO_HINTING | FT_LOAD_RENDER (load only: FT_LOAD_NO_HINTING | FT_LOAD_NO_BITMAP)"}
    print(f"{len(glyphs)} glyphs, sizes {list(sizes)}, {reps} reps; {info['cpu']}, {info['usable_cpus']} CPUs")

    # Speed.
    entries, keep = speed_entries(glyphs, upem, font_path, sizes, with_skia)
    raw = common.run_interleaved(entries, reps=reps, warmup=3, min_sample_s=min_sample,
                                 progress=lambda r, n: print(f"\r  timing rep {r}/{n}", end="", flush=True))
    print()
    timing = {k: common.summarize(v) for k, v in raw.items()}
    ratios = {k: common.paired_ratios(v, raw[(k[0], "freetype")]) for k, v in raw.items()}

    # Where the time goes.
    profile, prof_meta, prof_raw = {}, {}, {}
    if not args.no_profile:
        pentries, prof_meta = profile_entries(glyphs, upem, sizes)
        prof_raw = common.run_interleaved(pentries, reps=prof_reps, warmup=2, min_sample_s=min_sample,
                                          progress=lambda r, n: print(f"\r  profile rep {r}/{n}", end="", flush=True))
        print()
        profile = {k: common.summarize(v) for k, v in prof_raw.items()}

    # Error.
    errors, alignment = measure_errors(glyphs, upem, font_path, sizes, with_skia=with_skia, with_tiny_skia=with_tiny)
    aligned = all(a["zero_is_best"] for al in alignment.values() for a in al.values())

    targets = []
    if TARGET_SIZE in sizes:
        for q, lim in TARGETS.items():
            r = ratios[(TARGET_SIZE, q)]["ratio"]
            targets.append({"what": f"{q} time per glyph vs FreeType at {TARGET_SIZE} px", "measured": f"{r:.2f}x",
                            "target": f"<= {lim}x", "met": bool(r <= lim), "value": r, "limit": lim})
        if with_tiny:
            for oi in range(len(ORIGINS)):
                e16 = errors[(TARGET_SIZE, oi)]["mask16"]["mean"]
                ets = errors[(TARGET_SIZE, oi)]["tiny-skia"]["mean"]
                targets.append({"what": f"mask16 mean error / tiny-skia mean error at {TARGET_SIZE} px, "
                                        f"origin {quantize_origin(ORIGINS[oi])}",
                                "measured": f"{e16:.4f} / {ets:.4f} = {e16 / ets:.2f}", "target": "about 0.5 (<= 0.6)",
                                "met": bool(e16 / ets <= 0.6), "value": e16 / ets, "limit": 0.6})

    info["loadavg_end"] = list(os.getloadavg())
    info["wall_s"] = time.perf_counter() - t_start
    md = build_report(info, sizes, timing, ratios, errors, alignment, profile, prof_meta, targets, cfg)
    data = {"machine": info, "config": cfg, "timing_s_per_glyph": timing, "ratios_vs_freetype": ratios,
            "errors": {f"{s}px/origin{quantize_origin(ORIGINS[oi])}": e for (s, oi), e in errors.items()},
            "alignment": {f"{s}px/origin{quantize_origin(ORIGINS[oi])}": a for (s, oi), a in alignment.items()},
            "alignment_ok": aligned, "targets": targets, "profile_s_per_glyph": profile, "profile_meta": prof_meta,
            "raw_samples_s_per_glyph": raw, "raw_profile_samples": prof_raw}
    jp, mp = common.write_results(args.out, data, md)
    print()
    print(md)
    print()
    print(f"wrote {jp} and {mp} ({info['wall_s']:.1f} s)")
    if not aligned:
        print("ERROR: a peer's image is not aligned with glyphmask's frame (zero shift is not the best)",
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

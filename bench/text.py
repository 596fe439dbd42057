"""Text benchmark: a warm 54-character line at 16 px, glyphmask against Skia, Pillow and FreeType-with-numpy.

    python bench/text.py [--quick] [--out DIR] [--reps N]

1. Warm line. "The quick brown fox jumps over the lazy dog 0123456789", DejaVu
   Sans 16 px, on a 600x32 canvas, black on white, pen at (4, 22), after
   warm-up, every peer in this process with interleaved repetitions:
   - glyphmask.render_text (samples 16 and 64; returns a new (32, 600, 4)
     uint8 array each call) and glyphmask.text_coverage (coverage only,
     a new (32, 600) float32 array);
   - skia-python: drawTextBlob of a blob built once (glyph ids and positions
     from the same HarfBuzz layout glyphmask uses) and drawString (Skia's
     own char -> glyph mapping and advances, no kerning), each per call
     clear + draw on a 600x32 RGBA raster surface; each also "+ readPixels"
     into a preallocated numpy array, the fair comparison with glyphmask,
     which hands back an array. skia.Font: subpixel on, no hinting,
     anti-aliased edging;
   - Pillow: per call Image.new("RGBA", (600, 32), white) + ImageDraw.text
     (ImageFont.truetype at size 16, anchor "ls" on the pen; Pillow's
     default layout engine, raqm when available);
   - FreeType bitmaps cached and blitted with numpy: one unhinted bitmap per
     glyph id (FT_LOAD_NO_HINTING | FT_LOAD_RENDER) rendered once, positions
     from the same HarfBuzz layout rounded to whole pixels (FreeType bitmaps
     have no subpixel positioning), per call np.zeros of a 600x32 uint8
     canvas and one np.maximum per glyph. Coverage only, like text_coverage.
2. Uncached glyphs: the 95 printable ASCII glyphs at 16 px, glyphmask
   GlyphCache().get_many (a fresh cache per call: every glyph a miss, all
   rasterized in one kernel call; outlines parsed beforehand) with 16 and 64
   samples, against freetype-py FT_Load_Glyph by glyph index, unhinted,
   with and without FT_LOAD_RENDER.
3. Cold first call (extra): render_text of a string never seen before (the
   line with its digits replaced by a call counter: layout, shaping, plan),
   with the warm default glyph cache and with a fresh GlyphCache (every
   glyph rasterized), against Pillow on the same strings.
4. Profile of glyphmask's warm path (the memo hit in glyphmask.text._PLANS):
   each component of _Plan.render timed on its own.
5. New strings with warm glyphs (issue 11; --new-only runs just this): a new
   55-character line (a counter in it) vs Pillow ImageDraw.text (raqm) and
   Skia TextBlob.MakeFromString + drawTextBlob (no shaping), each ending in a
   600x32 RGBA numpy array; layout_text(...).ink_bounds of a new 70-character
   string vs ImageFont.getbbox; a new 2,000-character paragraph wrapped to
   600 px vs Pillow's getlength word wrap + multiline_text; and the split of a
   new line (shaping, layout, look-up, draw + shade), medians of single calls.
6. Outline text (issue 17.2; --stroke-only runs just this): stroked vs plain.
   Cold glyphs: GlyphCache().get_many of the 95 ASCII glyphs at 16 px (a
   fresh cache per call, outlines read beforehand), plain and with strokes of
   1 and 2 px; warm line: render_text of the line (memo hit) plain, stroked
   in one colour (one layer) and in two (a red 1 px stroke under black), and
   a new string (a counter in it) with warm glyphs, plain and stroked; Pillow
   ImageDraw.text with and without stroke_width=1 (Pillow caches nothing, so
   each of its calls strokes every glyph again).
7. Colour emoji vs monochrome glyphs (--color-only runs just this): render_text
   of 12 emoji at 32 px (Noto Color Emoji COLR v1, the bundled emoji font, as
   the fallback of DejaVu Sans; and the CBDT test font's two emoji, Noto's
   109 ppem PNGs, repeated) against 12 DejaVu letters at 32 px, each on a
   480x48 canvas: warm (the same string: the plan replays, colour rasters
   composited) and cold (a new string each call, a fresh glyph cache and the
   colour caches emptied: every glyph read, painted or rasterized).
8. Drawing into existing images (issue 17.1; --draw-only runs just this): draw_text
   into a 600x32 RGBA array, a 1920x1080 RGB array and a Pillow image vs render_text of
   the same string, warm and new, and Pillow's ImageDraw.text into the same image.

Writes results_text.json and results_text.md (common.write_results, stem
"results_text", so it sits beside raster.py's results.json without
clobbering it) and text_compare.png (the left 200 px of each peer's line,
3x nearest-neighbour, stacked) into --out (default bench/out/).
"""

from __future__ import annotations

import argparse
import ctypes
import itertools
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

try:  # imported as part of a package (e.g. the CLI's "glyphmask bench text")
    from . import common
except ImportError:  # run as a script: python bench/text.py
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import common

import glyphmask

HERE = Path(__file__).resolve().parent
DEFAULT_OUT = HERE / "out"

LINE = "The quick brown fox jumps over the lazy dog 0123456789"
SIZE = 16
WIDTH, HEIGHT = 600, 32
ORIGIN = (4, 22)
CHARS = "".join(chr(c) for c in range(32, 127))  # the 95 printable ASCII characters
RT_KW = dict(size=SIZE, width=WIDTH, height=HEIGHT, origin=ORIGIN, background="#ffffff")

#: Targets (issue 3): warm render_text (16 samples) <= Skia drawTextBlob, >= 10x faster than Pillow;
#: uncached glyphs no slower than FreeType load+render.
TARGET_VS_SKIA = 1.0
TARGET_VS_PILLOW = 0.1
TARGET_VS_FREETYPE = 1.0


def font_path() -> Path:
    return glyphmask.font_dir() / "DejaVuSans.ttf"


# -- peers ------------------------------------------------------------------------------------------


class SkiaPeer:
    """One RGBA premultiplied 600x32 raster surface; a blob from the shared layout, built once."""

    def __init__(self, path: Path, positioned):
        import skia

        self.skia = skia
        tf = skia.Typeface.MakeFromFile(str(path))
        if tf is None:
            raise RuntimeError(f"skia: cannot load {path}")
        font = skia.Font(tf, SIZE)
        font.setSubpixel(True)
        font.setHinting(skia.FontHinting.kNone)
        font.setEdging(skia.Font.Edging.kAntiAlias)
        self.font = font
        self.paint = skia.Paint(AntiAlias=True, Color=skia.ColorBLACK)
        self.info = skia.ImageInfo.Make(
            WIDTH, HEIGHT, skia.ColorType.kRGBA_8888_ColorType, skia.AlphaType.kPremul_AlphaType
        )
        self.surface = skia.Surface.MakeRaster(self.info)
        self.canvas = self.surface.getCanvas()
        b = skia.TextBlobBuilder()
        b.allocRunPos(font, [g.gid for g in positioned], [skia.Point(g.x, g.y) for g in positioned])
        self.blob = b.make()
        self.dst = np.empty((HEIGHT, WIDTH, 4), np.uint8)

    def fns(self):
        canvas, blob, paint, font, surface, info, dst = (
            self.canvas,
            self.blob,
            self.paint,
            self.font,
            self.surface,
            self.info,
            self.dst,
        )
        white = self.skia.ColorWHITE
        x, y = ORIGIN
        rb = WIDTH * 4

        def blob_():
            canvas.clear(white)
            canvas.drawTextBlob(blob, 0, 0, paint)

        def blob_read():
            canvas.clear(white)
            canvas.drawTextBlob(blob, 0, 0, paint)
            surface.readPixels(info, dst, rb)
            return dst

        def string_():
            canvas.clear(white)
            canvas.drawString(LINE, x, y, font, paint)

        def string_read():
            canvas.clear(white)
            canvas.drawString(LINE, x, y, font, paint)
            surface.readPixels(info, dst, rb)
            return dst

        return {
            "skia blob": blob_,
            "skia blob+read": blob_read,
            "skia string": string_,
            "skia string+read": string_read,
        }

    def image(self, which: str = "blob") -> np.ndarray:
        fn = self.fns()["skia blob+read" if which == "blob" else "skia string+read"]
        return fn().copy()


class PillowPeer:
    def __init__(self, path: Path):
        from PIL import Image, ImageDraw, ImageFont

        self.Image, self.ImageDraw = Image, ImageDraw
        self.font = ImageFont.truetype(str(path), SIZE)
        self.engine = "raqm" if self.font.layout_engine == ImageFont.Layout.RAQM else "basic"

    def draw(self, text: str = LINE):
        im = self.Image.new("RGBA", (WIDTH, HEIGHT), (255, 255, 255, 255))
        self.ImageDraw.Draw(im).text(ORIGIN, text, font=self.font, fill=(0, 0, 0, 255), anchor="ls")
        return im

    def fn(self):
        Image, ImageDraw, font = self.Image, self.ImageDraw, self.font

        def run():
            im = Image.new("RGBA", (WIDTH, HEIGHT), (255, 255, 255, 255))
            ImageDraw.Draw(im).text(ORIGIN, LINE, font=font, fill=(0, 0, 0, 255), anchor="ls")
            return im

        return run


class FreeTypeFace:
    """A freetype.Face at SIZE px (72 dpi), unhinted; bitmaps in numpy."""

    def __init__(self, path: Path):
        import freetype

        self.ft = freetype
        self.face = freetype.Face(str(path))
        self.face.set_char_size(SIZE * 64, SIZE * 64, 72, 72)
        if self.face.size.x_ppem != SIZE:
            raise RuntimeError(f"FreeType: x_ppem {self.face.size.x_ppem}, expected {SIZE}")
        self.render_flags = freetype.FT_LOAD_NO_HINTING | freetype.FT_LOAD_RENDER
        self.load_flags = freetype.FT_LOAD_NO_HINTING | freetype.FT_LOAD_NO_BITMAP

    def bitmap(self, gid: int):
        """(uint8 (rows, width), left, top) of one glyph, pen at the origin; top is y-down (row of -bitmap_top)."""
        self.face.load_glyph(gid, self.render_flags)
        slot = self.face.glyph
        bm = slot.bitmap
        rows, width, pitch = bm.rows, bm.width, bm.pitch
        if rows == 0 or width == 0:
            return np.zeros((0, 0), np.uint8), 0, 0
        if bm.pixel_mode != self.ft.FT_PIXEL_MODE_GRAY or pitch <= 0:
            raise RuntimeError(f"FreeType: unexpected bitmap (mode {bm.pixel_mode}, pitch {pitch})")
        buf = ctypes.string_at(bm._FT_Bitmap.buffer, rows * pitch)
        a = np.frombuffer(buf, np.uint8).reshape(rows, pitch)[:, :width].copy()
        return a, slot.bitmap_left, -slot.bitmap_top

    def loader(self, gids, flags):
        load, face = self.ft.FT_Load_Glyph, self.face._FT_Face

        def run():
            err = 0
            for gid in gids:
                err |= load(face, gid, flags)
            if err:
                raise RuntimeError(f"FT_Load_Glyph failed ({err})")

        return run


class FreeTypeBlit:
    """Glyph bitmaps rendered once; per call: zero a uint8 canvas, np.maximum each bitmap at its integer spot."""

    def __init__(self, face: FreeTypeFace, positioned):
        bitmaps = {}
        self.ops = []
        for g in positioned:
            if g.gid not in bitmaps:
                bitmaps[g.gid] = face.bitmap(g.gid)
            bm, left, top = bitmaps[g.gid]
            if bm.size == 0:
                continue
            x = math.floor(g.x + 0.5) + left  # no subpixel positioning: the pen rounds to a whole pixel
            y = math.floor(g.y + 0.5) + top
            h, w = bm.shape
            x0, y0, x1, y1 = max(0, x), max(0, y), min(WIDTH, x + w), min(HEIGHT, y + h)
            if x0 < x1 and y0 < y1:
                self.ops.append(((slice(y0, y1), slice(x0, x1)), bm[y0 - y : y1 - y, x0 - x : x1 - x]))

    def fn(self):
        ops = self.ops
        maximum = np.maximum
        zeros = np.zeros
        u8 = np.uint8

        def run():
            canvas = zeros((HEIGHT, WIDTH), u8)
            for sl, bm in ops:
                view = canvas[sl]
                maximum(view, bm, out=view)
            return canvas

        return run


# -- parts ------------------------------------------------------------------------------------------


def warm_entries(font, positioned, path, with_skia):
    entries, keep = [], {}
    for s in (16, 64):
        entries.append(
            common.Entry(
                f"glyphmask render_text s{s}", lambda s=s: glyphmask.render_text(LINE, font, samples=s, **RT_KW)
            )
        )
    entries.append(
        common.Entry(
            "glyphmask text_coverage",
            lambda: glyphmask.text_coverage(LINE, font, size=SIZE, width=WIDTH, height=HEIGHT, origin=ORIGIN),
        )
    )
    if with_skia:
        sk = SkiaPeer(path, positioned)
        keep["skia"] = sk
        for k, fn in sk.fns().items():
            entries.append(common.Entry(k, fn))
    pil = PillowPeer(path)
    keep["pillow"] = pil
    entries.append(common.Entry("pillow", pil.fn()))
    ftb = FreeTypeBlit(FreeTypeFace(path), positioned)
    keep["ftblit"] = ftb
    entries.append(common.Entry("freetype blit", ftb.fn()))
    return entries, keep


def uncached_entries(font, path):
    gids = [font.glyph_id(c) for c in CHARS]
    for g in gids:  # outlines and bounds parsed once, outside the timing
        font.glyph_path(g)
        font.glyph_bounds(g)
    n = len(gids)
    face = FreeTypeFace(path)
    entries = [
        common.Entry(
            f"glyphmask get_many mask{s}", lambda s=s: glyphmask.GlyphCache().get_many(font, gids, float(SIZE), s), n
        )
        for s in (16, 64)
    ]
    # The rasterizer alone, for attribution: fill_batch with the cache's placements prebuilt.
    from glyphmask.cache import glyph_placement

    sc = SIZE / font.units_per_em
    paths = [font.glyph_path(g) for g in gids]
    places = [glyph_placement(font.glyph_bounds(g), sc) for g in gids]
    whs = [(w, h) for _, _, w, h in places]
    mats = [(sc, 0.0, 0.0, -sc, -left, -top) for left, top, _, _ in places]
    for s in (16, 64):
        entries.append(
            common.Entry(
                f"  of which fill_batch mask{s}",
                lambda s=s: glyphmask.fill_batch(paths, whs, transforms=mats, quality=f"mask{s}"),
                n,
            )
        )
    entries.append(common.Entry("freetype load+render", face.loader(gids, face.render_flags), n))
    entries.append(common.Entry("freetype load only", face.loader(gids, face.load_flags), n))
    return entries, face


def cold_entries(font, path):
    """Every call draws a string no cache has seen: the line with its digits replaced by a counter."""
    counter = itertools.count(1)
    pil = PillowPeer(path)

    def fresh():
        return f"{LINE[:-10]}{next(counter):010d}"

    def warm_cache():
        return glyphmask.render_text(fresh(), font, **RT_KW)

    def fresh_cache():
        return glyphmask.render_text(fresh(), font, cache=glyphmask.GlyphCache(), **RT_KW)

    def pillow():
        return pil.draw(fresh())

    return [
        common.Entry("glyphmask cold, warm glyph cache", warm_cache),
        common.Entry("glyphmask cold, fresh glyph cache", fresh_cache),
        common.Entry("pillow (new string)", pillow),
    ]


NEW_BASE = "The quick brown fox jumps over the lazy dog "  # + an 11-digit counter: 55 characters
MEASURE_BASE = "Sphinx of black quartz, judge my vow; pack my box with "  # + counter: 70 characters
PARA_WIDTH = 600
#: Targets (issue 11): (glyphmask entry, peer entry, largest ratio glyphmask / peer, what).
NEW_TARGETS = [
    ("glyphmask render_text (new line)", "pillow text (new line)", 1 / 3, "new line / Pillow (3x faster)"),
    (
        "glyphmask render_text (new line)",
        "skia MakeFromString+drawTextBlob+read (new line)",
        1.5,
        "new line / Skia unshaped (within 1.5x)",
    ),
    (
        "glyphmask layout_text().ink_bounds (new 70 chars)",
        "pillow getbbox (new 70 chars)",
        1.0,
        "new 70-char measure / Pillow getbbox",
    ),
    (
        "glyphmask render_text (2,000-char paragraph)",
        "pillow getlength wrap + multiline_text (2,000-char paragraph)",
        1 / 3,
        "paragraph / Pillow (aim: 3x faster)",
    ),
]


def _counter_strings(base: str, digits: int, first: int = 1):
    """A fresh string per call (the counter keeps the length and the glyph set: glyphs stay warm)."""
    counter = itertools.count(first * 10 ** (digits - 1))
    return lambda: f"{base}{next(counter)}"


def paragraph(k: int) -> str:
    """About 2,000 characters of prose, made new by the number k in every sentence."""
    words = (
        "lorem ipsum dolor sit amet consectetur adipiscing elit sed do eiusmod tempor incididunt ut labore "
        "et dolore magna aliqua enim ad minim veniam quis nostrud exercitation ullamco laboris"
    ).split()
    out, i, n = [], 0, 0
    while n < 2000:
        w = words[(i * 7 + k) % len(words)] if i % 12 else f"{k % 100000:05d}."
        out.append(w)
        n += len(w) + 1
        i += 1
    return " ".join(out)[:2000]


def pillow_wrap(font, text: str, width: float) -> str:
    """Greedy word wrap with ImageFont.getlength (words measured once, plus the width of a space)."""
    space = font.getlength(" ")
    lines, cur, w = [], [], 0.0
    for word in text.split(" "):
        lw = font.getlength(word)
        if cur and w + space + lw > width:
            lines.append(" ".join(cur))
            cur, w = [word], lw
        else:
            w = w + space + lw if cur else lw
            cur.append(word)
    lines.append(" ".join(cur))
    return "\n".join(lines)


def new_string_entries(font, path, with_skia):
    """Strings never seen before, glyphs warm: each peer ends in an RGBA numpy array of the same size."""
    from PIL import Image, ImageDraw, ImageFont

    pil_font = ImageFont.truetype(str(path), SIZE)
    fresh = _counter_strings(NEW_BASE, 11)
    assert len(fresh()) == 55
    line = [
        common.Entry("glyphmask render_text (new line)", lambda: glyphmask.render_text(fresh(), font, **RT_KW).array)
    ]

    def pillow_line():
        im = Image.new("RGBA", (WIDTH, HEIGHT), (255, 255, 255, 255))
        ImageDraw.Draw(im).text(ORIGIN, fresh(), font=pil_font, fill=(0, 0, 0, 255), anchor="ls")
        return np.asarray(im)

    line.append(common.Entry("pillow text (new line)", pillow_line))
    keep = [pil_font]
    if with_skia:
        import skia

        sk = SkiaPeer(path, glyphmask.layout_text(LINE, font, SIZE, origin=ORIGIN).glyph_list())
        keep.append(sk)
        canvas, paint, skfont, surface, info, dst = sk.canvas, sk.paint, sk.font, sk.surface, sk.info, sk.dst
        MakeFromString, white, (x, y), rb = skia.TextBlob.MakeFromString, skia.ColorWHITE, ORIGIN, WIDTH * 4

        def skia_line():
            blob = MakeFromString(fresh(), skfont)
            canvas.clear(white)
            canvas.drawTextBlob(blob, x, y, paint)
            surface.readPixels(info, dst, rb)
            return dst

        line.append(common.Entry("skia MakeFromString+drawTextBlob+read (new line)", skia_line))

    measure_fresh = _counter_strings(MEASURE_BASE, 15)
    assert len(measure_fresh()) == 70
    measure = [
        common.Entry(
            "glyphmask layout_text().ink_bounds (new 70 chars)",
            lambda: glyphmask.layout_text(measure_fresh(), font, SIZE).ink_bounds,
        ),
        common.Entry("pillow getbbox (new 70 chars)", lambda: pil_font.getbbox(measure_fresh())),
    ]

    pk = itertools.count(1)
    lay = glyphmask.layout_text(paragraph(0), font, SIZE, max_width=PARA_WIDTH)
    ph = math.ceil(lay.bounds[3]) + 2 * SIZE  # room for a line more or less than paragraph(0) has

    def gm_para():
        return glyphmask.render_text(
            paragraph(next(pk)),
            font,
            size=SIZE,
            max_width=PARA_WIDTH,
            width=PARA_WIDTH,
            height=ph,
            background="#ffffff",
        ).array

    def pillow_para():
        im = Image.new("RGBA", (PARA_WIDTH, ph), (255, 255, 255, 255))
        ImageDraw.Draw(im).multiline_text(
            (0, 0), pillow_wrap(pil_font, paragraph(next(pk)), PARA_WIDTH), font=pil_font, fill=(0, 0, 0, 255)
        )
        return np.asarray(im)

    para = [
        common.Entry("glyphmask render_text (2,000-char paragraph)", gm_para),
        common.Entry("pillow getlength wrap + multiline_text (2,000-char paragraph)", pillow_para),
    ]
    return line, measure, para, {"paragraph_canvas": [PARA_WIDTH, ph], "paragraph_lines": len(lay.lines), "keep": keep}


def new_string_split(font, reps: int) -> dict:
    """Where a new line's time goes, stage by stage on the same new string (medians of single calls, s).

    Shaping (shape_checked, a miss); layout (layout_text: its shaping now a hit); glyph lookup and
    instance rows (text._prepared: its layout a hit); shading plan + draw + shade into the RGBA
    array (_Plan(...).render()); and render_text of another new string, whole. glyphmask internals,
    read-only use; the same calls exist before and after issue 11.
    """
    from glyphmask import shaping as S
    from glyphmask import text as T
    from glyphmask.layout import layout_text
    from glyphmask.options import TextOptions

    fresh = _counter_strings(NEW_BASE, 11, 5)  # not the strings new_string_entries draws
    fonts = S.check_fonts(font, ())
    fg, bg = (0.0, 0.0, 0.0, 1.0), (1.0, 1.0, 1.0, 1.0)
    stages = {
        k: [] for k in ("shaping", "layout", "lookup + instance rows", "plan + draw + shade", "render_text total")
    }
    lay_kw = dict(origin=ORIGIN)
    opts = TextOptions(font=font, size=SIZE, width=WIDTH, height=HEIGHT, origin=ORIGIN)
    for _ in range(reps * 20):
        s = fresh()
        t0 = time.perf_counter()
        S.shape_checked(s, fonts, (), None, None, None)
        t1 = time.perf_counter()
        layout_text(s, font, SIZE, **lay_kw)
        t2 = time.perf_counter()
        (prep,), W, H, _ = T._prepared(s, opts, None)
        t3 = time.perf_counter()
        T._Plan(prep, W, H, fg, bg, 1.0, False, 16).render()
        t4 = time.perf_counter()
        glyphmask.render_text(fresh(), font, **RT_KW)
        t5 = time.perf_counter()
        for k, dt in zip(stages, (t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4)):
            stages[k].append(dt)
    return {k: common.summarize(v) for k, v in stages.items()}


def profile_entries(font):
    """The components of a _PLANS hit, each on its own (glyphmask.text internals; read-only use)."""
    import numba

    from glyphmask import text as T

    glyphmask.render_text(LINE, font, **RT_KW)
    key, (plan, _) = next(reversed(T._PLANS._d.items()))  # the call above moved its plan to the LRU's end
    assert plan.samples == 16 and (plan.W, plan.H) == (WIDTH, HEIGHT)
    prep, H, W = plan.prep, plan.H, plan.W
    atlas = prep.atlas
    out = np.empty((H, W, 4), np.uint8)
    cov = np.zeros((H, W), np.float32)
    prep.draw(cov, 16)
    noop = numba.njit(nogil=True)(lambda *a: 0)
    paint = (True, plan.fg, plan.bg, plan.inv_gamma, plan.linear, plan.lut32, out, out.view(np.uint32).reshape(H, W))
    args = (atlas.data, atlas.off, atlas.mw, atlas.mh, prep.inst, T._tables(16), cov, paint)
    noop(*args)
    g = prep.inst[:, 0]
    win_px = int(((atlas.mw[g] - 1) * (atlas.mh[g] - 1)).sum())
    frac = int(((cov * 16) != np.floor(cov * 16)).sum())
    meta = {
        "instances": int(len(prep.inst)),
        "distinct_rasters": int(len(np.unique(g))),
        "window_pixels": win_px,
        "canvas_pixels": H * W,
        "inked_pixels": int((cov > 0).sum()),
        "blended_pixels": frac,
    }

    def empty_fill():
        o = np.empty((H, W, 4), np.uint8)
        o.view(np.uint32).fill(plan.lut32[0])

    def zeros_paint():
        prep.draw(np.zeros((H, W), np.float32), 16, T.SHADE, paint)

    entries = [
        common.Entry("render_text (memo hit), total", lambda: glyphmask.render_text(LINE, font, **RT_KW)),
        common.Entry("_PLANS.get(key) (lock + OrderedDict)", lambda: T._PLANS.get(key)),
        common.Entry("hash(key) (the raw argument tuple)", lambda: hash(key)),
        common.Entry("_Plan.render", plan.render),
        common.Entry("(for scale: np.empty (32, 600, 4) + numpy fill)", empty_fill),
        common.Entry("np.zeros((32, 600), float32)", lambda: np.zeros((H, W), np.float32)),
        common.Entry("np.zeros + window kernel (SHADE: fills the background, draws, shades)", zeros_paint),
        common.Entry("numba dispatch: no-op with the draw's 8 arguments (one a tuple of 8)", lambda: noop(*args)),
        common.Entry("Image(out)", lambda: glyphmask.Image(out)),
    ]
    return entries, meta


def compare_png(out_dir: Path, font, positioned, path, with_skia) -> tuple[Path, dict]:
    from PIL import Image, ImageDraw

    rows = [("glyphmask render_text (16 samples)", glyphmask.render_text(LINE, font, **RT_KW).array[:, :, :3])]
    if with_skia:
        rows.append(("skia drawTextBlob (same layout)", SkiaPeer(path, positioned).image("blob")[:, :, :3]))
    cov = FreeTypeBlit(FreeTypeFace(path), positioned).fn()()
    g = 255 - cov
    rows.append(("FreeType bitmaps blitted (integer pen)", np.stack([g, g, g], axis=2)))
    rows.append(("Pillow ImageDraw.text", np.asarray(PillowPeer(path).draw().convert("RGB"))))
    # Where each peer's ink lies: the box of pixels with any visible ink (darkness > 16/255) and the
    # darkness-weighted centroid. They must agree to a fraction of a pixel (FreeType's pen is rounded).
    ink = {}
    ref_cols = None
    for name, a in rows:
        d = 255.0 - a.astype(np.float64).mean(axis=2)
        cols = d.sum(axis=0)
        if ref_cols is None:
            ref_cols = cols
        corr = {
            sh: float(np.corrcoef(ref_cols[8 : WIDTH - 8], np.roll(cols, sh)[8 : WIDTH - 8])[0, 1])
            for sh in range(-2, 3)
        }
        ys, xs = np.nonzero(d > 16)
        if not len(xs):
            ink[name] = None
            continue
        yy, xx = np.mgrid[0 : d.shape[0], 0 : d.shape[1]]
        ink[name] = {
            "box": [int(xs.min()), int(ys.min()), int(xs.max()), int(ys.max())],
            "centroid": [round(float((d * xx).sum() / d.sum()), 2), round(float((d * yy).sum() / d.sum()), 2)],
            "mean_darkness": round(float(d.sum() / 255.0), 1),
            "best_shift_vs_first": max(corr, key=corr.get),
            "column_correlation_at_0": round(corr[0], 3),
        }
    zoom, crop, label_h = 3, 200, 14
    tiles = []
    for name, a in rows:
        z = np.repeat(np.repeat(a[:, :crop], zoom, axis=0), zoom, axis=1)
        tile = Image.new("RGB", (crop * zoom, HEIGHT * zoom + label_h), (230, 230, 240))
        ImageDraw.Draw(tile).text((2, 1), name, fill=(0, 0, 120))
        tile.paste(Image.fromarray(np.ascontiguousarray(z)), (0, label_h))
        tiles.append(tile)
    sheet = Image.new("RGB", (crop * zoom, sum(t.height for t in tiles)), (255, 255, 255))
    y = 0
    for t in tiles:
        sheet.paste(t, (0, y))
        y += t.height
    out_dir.mkdir(parents=True, exist_ok=True)
    p = out_dir / "text_compare.png"
    sheet.save(p)
    return p, ink


# -- report -------------------------------------------------------------------------------------------


def _row(name, t, ratios):
    return [
        name,
        common.fmt_us(t["median"]),
        f"{common.fmt_us(t['min'])}-{common.fmt_us(t['max'])}",
        *[common.fmt_ratio(r) for r in ratios],
    ]


def build_report(info, cfg, warm, warm_raw, unc, cold, prof, prof_meta, targets, ink) -> str:
    L = ["# glyphmask text benchmark", ""]
    L.append(
        f'"{LINE}" ({len(LINE)} characters), {cfg["font_name"]} {SIZE} px, {WIDTH}x{HEIGHT} canvas, black on '
        f"white, pen at {ORIGIN}; {cfg['reps']} interleaved repetitions, medians (min-max over repetitions). "
        "Ratios are of medians measured in the same run."
    )
    L.append("")
    L.append(
        f"Machine: {info['cpu']}, {info['usable_cpus']} usable CPUs, {info['python']}, load average at start "
        f"{', '.join(f'{x:.2f}' for x in info['loadavg_1_5_15'] or [])}; "
        + ", ".join(f"{k} {v}" for k, v in info["packages"].items() if v)
        + f", FreeType library {info['freetype_library']}, Pillow layout engine {cfg['pillow_engine']}."
    )
    L.append("")
    L.append("## Warm line (us per line)")
    L.append("")
    gm16 = warm_raw["glyphmask render_text s16"]
    gmc = warm_raw["glyphmask text_coverage"]
    rows = []
    for k, t in warm.items():
        rows.append(
            _row(
                k,
                t,
                [common.paired_ratios(gm16, warm_raw[k])["ratio"], common.paired_ratios(gmc, warm_raw[k])["ratio"]],
            )
        )
    L.append(
        common.markdown_table(["peer", "us/line", "min-max", "render_text s16 / peer", "text_coverage / peer"], rows)
    )
    L.append("")
    L.append(
        "glyphmask render_text returns a new RGBA array each call and text_coverage a new float32 array; "
        '"skia blob"/"skia string" leave the pixels in Skia\'s surface, "+read" copies them into a '
        "preallocated numpy array (readPixels); Pillow returns a PIL image (no numpy conversion timed); "
        '"freetype blit" is coverage only (uint8), pen positions rounded to whole pixels (no subpixel '
        "positioning). Skia's blob and FreeType use glyphmask's HarfBuzz layout (kerned); skia drawString "
        "uses Skia's own advances (no kerning); Pillow lays out itself."
    )
    L.append("")
    L.append("## Uncached glyphs (us per glyph, 95 printable ASCII, 16 px)")
    L.append("")
    ft = unc["raw"]["freetype load+render"]
    rows = [_row(k, t, [common.paired_ratios(unc["raw"][k], ft)["ratio"]]) for k, t in unc["summary"].items()]
    L.append(common.markdown_table(["mode", "us/glyph", "min-max", "vs FreeType load+render"], rows))
    L.append("")
    L.append(
        "glyphmask: a fresh GlyphCache per call, get_many of all 95 ids (outlines parsed in Font beforehand): "
        "cache keys, placement, one fill_batch kernel call, entries. FreeType: FT_Load_Glyph per glyph "
        "index, FT_LOAD_NO_HINTING (| FT_LOAD_RENDER)."
    )
    L.append("")
    L.append("## Cold first call of a new string (us per line, extra)")
    L.append("")
    pil = cold["raw"]["pillow (new string)"]
    rows = [_row(k, t, [common.paired_ratios(cold["raw"][k], pil)["ratio"]]) for k, t in cold["summary"].items()]
    L.append(common.markdown_table(["case", "us/line", "min-max", "vs Pillow"], rows))
    L.append("")
    L.append(
        "Each call renders a string never seen before (the digits replaced by a counter): layout, shaping, "
        'glyph lookups, plan. "fresh glyph cache" also rasterizes every glyph of the line.'
    )
    L.append("")
    L.append("## Targets (issue 3)")
    L.append("")
    for t in targets:
        L.append(
            f"- {t['what']}: measured {t['measured']}, target {t['target']} -> **{'met' if t['met'] else 'not met'}**"
        )
    if prof:
        L.append("")
        L.append("## Where the warm line goes (glyphmask render_text, 16 samples, memo hit)")
        L.append("")
        L.append(
            common.markdown_table(
                ["component", "us", "min-max"],
                [
                    [k, common.fmt_us(v["median"]), f"{common.fmt_us(v['min'])}-{common.fmt_us(v['max'])}"]
                    for k, v in prof.items()
                ],
            )
        )
        L.append("")
        m = prof_meta
        L.append(
            f"{m['instances']} glyph instances ({m['distinct_rasters']} distinct rasters), "
            f"{m['window_pixels']} window pixels drawn and painted in one pass; {m['inked_pixels']} of "
            f"{m['canvas_pixels']} canvas pixels inked, {m['blended_pixels']} not a multiple of 1/16 "
            "(blended rather than looked up)."
        )
    if ink:
        L.append("")
        L.append(
            "Placement check on the full lines behind text_compare.png (box x0, y0, x1, y1 of pixels with "
            "darkness > 16/255; darkness-weighted centroid x, y; total ink in pixels):"
        )
        L.append("")
        L.append(
            common.markdown_table(
                ["peer", "ink box", "centroid", "total ink", "best x shift vs glyphmask", "column correlation at 0"],
                [
                    [
                        k,
                        v["box"],
                        v["centroid"],
                        v["mean_darkness"],
                        f"{v['best_shift_vs_first']:+d}",
                        v["column_correlation_at_0"],
                    ]
                    if v
                    else [k, "none", "", "", "", ""]
                    for k, v in ink.items()
                ],
                "lrrrrr",
            )
        )
        L.append("")
        L.append(
            "(Best x shift: the integer roll of the peer's per-column ink that correlates best with glyphmask's, "
            "in -2..+2 px; 0 means the same place.)"
        )
    return "\n".join(L)


def run_new(font, path, with_skia, reps, min_sample, prog):
    """Section 5: new line, new measure, paragraph (interleaved per case) and the split of a new line."""
    line_e, measure_e, para_e, meta = new_string_entries(font, path, with_skia)
    raw = {}
    for label, ents in (("new line", line_e), ("new measure", measure_e), ("paragraph", para_e)):
        raw.update(common.run_interleaved(ents, reps=reps, warmup=3, min_sample_s=min_sample, progress=prog(label)))
        print()
    summary = {k: common.summarize(v) for k, v in raw.items()}
    split = new_string_split(font, reps)
    return summary, raw, split, new_string_report(summary, raw, split, meta, with_skia)


def new_string_report(new, raw, split, meta, with_skia) -> str:
    L = ["## New strings, warm glyphs (us per call)", ""]
    groups = [
        (
            "glyphmask render_text (new line)",
            ["pillow text (new line)"] + (["skia MakeFromString+drawTextBlob+read (new line)"] if with_skia else []),
        ),
        ("glyphmask layout_text().ink_bounds (new 70 chars)", ["pillow getbbox (new 70 chars)"]),
        (
            "glyphmask render_text (2,000-char paragraph)",
            ["pillow getlength wrap + multiline_text (2,000-char paragraph)"],
        ),
    ]
    rows = []
    for gm, peers in groups:
        rows.append(_row(gm, new[gm], [None]))
        for p in peers:
            rows.append(_row(p, new[p], [common.paired_ratios(raw[gm], raw[p])["ratio"]]))
    L.append(common.markdown_table(["case", "us", "min-max", "glyphmask / peer"], rows))
    L.append("")
    L.append(
        f"Every call draws or measures a string no cache has seen (a counter in it), with every glyph already "
        f'rasterized. Line: "{NEW_BASE}" + 11 digits (55 characters), 16 px on {WIDTH}x{HEIGHT}, black on '
        "white, pen at (4, 22); each peer ends in an RGBA numpy array of that size (glyphmask Image.array, "
        "Pillow Image.new + ImageDraw.text (raqm) + np.asarray, Skia TextBlob.MakeFromString (no shaping) + "
        'clear + drawTextBlob + readPixels into a preallocated array). Measure: "' + MEASURE_BASE + '" + 15 '
        "digits (70 characters), layout_text(...).ink_bounds vs ImageFont.getbbox. Paragraph: about 2,000 "
        f"characters of words and numbers, wrapped to {PARA_WIDTH} px ({meta['paragraph_lines']} lines), "
        f"canvas {meta['paragraph_canvas'][0]}x{meta['paragraph_canvas'][1]}: glyphmask render_text(max_width=600) "
        "vs Pillow greedy word wrap with getlength + ImageDraw.multiline_text + np.asarray."
    )
    L.append("")
    L.append("Targets (issue 11), ratios of medians in this run:")
    L.append("")
    for gm, peer, limit, what in NEW_TARGETS:
        if peer in raw:
            r = common.paired_ratios(raw[gm], raw[peer])["ratio"]
            L.append(
                f"- {what}: measured {r:.2f}x ({1 / r:.1f}x faster), target <= {limit:.2f}x -> "
                f"**{'met' if r <= limit else 'not met'}**"
            )
    L.append("")
    L.append("Split of a new line (glyphmask, medians of single calls, us):")
    L.append("")
    L.append(
        common.markdown_table(
            ["stage", "us", "min-max"],
            [
                [k, common.fmt_us(v["median"]), f"{common.fmt_us(v['min'])}-{common.fmt_us(v['max'])}"]
                for k, v in split.items()
            ],
        )
    )
    return "\n".join(L)


STROKE_COLORS = dict(color="#000000", stroke_color="#d02010")


def stroke_entries(font, path):
    """Section 6: (cold glyph entries, warm line entries)."""
    gids = [font.glyph_id(c) for c in CHARS]
    font.glyph_outlines(gids)
    n = len(gids)
    cold = [
        common.Entry(
            f"get_many mask16{'' if not w else f' stroke {w} px'}",
            lambda w=w: glyphmask.GlyphCache().get_many(font, gids, float(SIZE), 16, 64 * w),
            n,
        )
        for w in (0, 1, 2)
    ]
    pil = PillowPeer(path)
    counter = itertools.count(1)

    def fresh():
        return f"{LINE[:-10]}{next(counter):010d}"

    def pillow(width):
        def run():
            im = pil.Image.new("RGBA", (WIDTH, HEIGHT), (255, 255, 255, 255))
            pil.ImageDraw.Draw(im).text(
                ORIGIN,
                LINE,
                font=pil.font,
                fill=(0, 0, 0, 255),
                anchor="ls",
                stroke_width=width,
                stroke_fill=(208, 32, 16, 255),
            )
            return im

        return run

    warm = [
        common.Entry("render_text plain", lambda: glyphmask.render_text(LINE, font, **RT_KW)),
        common.Entry(
            "render_text stroke 1 px, one colour", lambda: glyphmask.render_text(LINE, font, stroke_width=1, **RT_KW)
        ),
        common.Entry(
            "render_text stroke 1 px, two colours",
            lambda: glyphmask.render_text(LINE, font, stroke_width=1, **STROKE_COLORS, **RT_KW),
        ),
        common.Entry("render_text new string plain", lambda: glyphmask.render_text(fresh(), font, **RT_KW)),
        common.Entry(
            "render_text new string stroke 1 px, two colours",
            lambda: glyphmask.render_text(fresh(), font, stroke_width=1, **STROKE_COLORS, **RT_KW),
        ),
        common.Entry("pillow text plain", pillow(0)),
        common.Entry("pillow text stroke 1 px, two colours", pillow(1)),
    ]
    return cold, warm


def run_stroke(font, path, reps, min_sample, prog):
    cold, warm = stroke_entries(font, path)
    raw = common.run_interleaved(cold, reps=reps, warmup=2, min_sample_s=min_sample, progress=prog("stroked glyphs"))
    print()
    raw.update(
        common.run_interleaved(warm, reps=reps, warmup=3, min_sample_s=min_sample, progress=prog("stroked line"))
    )
    print()
    summary = {k: common.summarize(v) for k, v in raw.items()}
    L = ["## Outline text: stroked vs plain", ""]
    rows = []
    for base, keys, unit in (
        ("get_many mask16", [e.key for e in cold], "us/glyph"),
        ("render_text plain", [e.key for e in warm[:3]], "us"),
        ("render_text new string plain", [e.key for e in warm[3:5]], "us"),
        ("pillow text plain", [e.key for e in warm[5:]], "us"),
    ):
        for k in keys:
            r = None if k == base else common.paired_ratios(raw[k], raw[base])["ratio"]
            rows.append(
                [
                    k,
                    unit,
                    common.fmt_us(summary[k]["median"]),
                    f"{common.fmt_us(summary[k]['min'])}-{common.fmt_us(summary[k]['max'])}",
                    "" if r is None else f"{r:.2f}x",
                ]
            )
    L.append(common.markdown_table(["case", "unit", "median", "min-max", "vs plain"], rows, "llrrr"))
    L.append("")
    L.append(
        f'DejaVu Sans {SIZE} px; line "{LINE}" on {WIDTH}x{HEIGHT}, pen at {ORIGIN}, on white. Cold: a fresh '
        "GlyphCache per call, all 95 printable ASCII glyphs missing (one raster batch). Warm: the repeated call "
        "(plan memo) and a new string with every glyph rasterized; two colours = a #d02010 stroke under "
        "black. Ratios: medians, each against the plain case of its group, in one interleaved run."
    )
    return summary, raw, "\n".join(L)


EMOJI = "🍎👍🌈🔥🎉🚀🍕⚽🎸💡🌵🐝"  # none in DejaVu Sans (it has a monochrome 😀 and 🐱)
MONO = "Hamburgefont"
CBDT_EMOJI = "🍎" * 12
COLOR_KW = dict(size=32, width=480, height=48, origin=(4, 38), background="#ffffff")


def color_entries(font):
    """Section 6: (entries, meta). Colour glyphs come from the fallback font, so the primary, its digits
    (the cold calls' counters) and the canvas are the same for every entry."""
    from glyphmask.colorfont import glyphs as colorglyphs
    from glyphmask.colorfont import paint

    emoji = glyphmask.emoji_font()
    cbdt = glyphmask.Font(str(HERE.parent / "tests" / "data" / "cbdt.ttf"))  # a source checkout's test font
    counter = itertools.count(1)

    def warm(text, primary, fb):
        return lambda: glyphmask.render_text(text, primary, fallback=fb, **COLOR_KW)

    def cold(text, primary, fb):
        def run():
            paint._RASTERS.clear()
            colorglyphs._GLYPHS.clear()
            return glyphmask.render_text(
                f"{next(counter):06d}{text}", primary, fallback=fb, cache=glyphmask.GlyphCache(), **COLOR_KW
            )

        return run

    entries = [
        common.Entry("mono warm (12 DejaVu letters)", warm(MONO, font, ())),
        common.Entry("emoji warm (12 COLRv1)", warm(EMOJI, font, (emoji,))),
        common.Entry("emoji warm (12 CBDT)", warm(CBDT_EMOJI, cbdt, (font,))),
        common.Entry("mono cold (12 DejaVu letters)", cold(MONO, font, ())),
        common.Entry("emoji cold (12 COLRv1)", cold(EMOJI, font, (emoji,))),
        common.Entry("emoji cold (12 CBDT)", cold(CBDT_EMOJI, cbdt, (font,))),
    ]
    lay = glyphmask.layout_text(EMOJI, font, 32, fallback=(emoji,))
    paints = [colorglyphs.color_glyph(emoji, int(g)).paints for g in lay.glyphs["gid"]]
    return entries, {"paints_per_emoji": paints, "undrawable": len(lay.undrawable)}


def run_color(font, reps, min_sample, prog):
    entries, meta = color_entries(font)
    raw = common.run_interleaved(entries, reps=reps, warmup=2, min_sample_s=min_sample, progress=prog("colour"))
    print()
    summary = {k: common.summarize(v) for k, v in raw.items()}
    rows = []
    for kind in ("warm", "cold"):
        base = f"mono {kind} (12 DejaVu letters)"
        for k in (base, f"emoji {kind} (12 COLRv1)", f"emoji {kind} (12 CBDT)"):
            r = None if k == base else common.paired_ratios(raw[k], raw[base])["ratio"]
            rows.append(_row(k, summary[k], [r]))
    L = [
        "## Colour emoji vs monochrome glyphs (us per render_text call)",
        "",
        common.markdown_table(["case", "us", "min-max", "/ mono, same state"], rows),
        "",
        f"12 glyphs at 32 px on a 480x48 canvas, DejaVu Sans primary (the cold calls' 6-digit counter), the "
        f"colour glyphs from its fallback: Noto Color Emoji COLR v1 ({EMOJI}; paints per emoji "
        f"{meta['paints_per_emoji']}) and the CBDT test font's apple (a 136x128 PNG at 109 ppem, resampled to "
        "32 px; DejaVu the fallback for the digits). Warm: the same string (the cached plan: the monochrome draw plus one composite per colour "
        "raster). Cold: a new string each call with a fresh glyph cache and the colour caches emptied.",
    ]
    return summary, raw, meta, "\n".join(L)


def draw_entries(font, path):
    """Section 7: draw_text into an existing image vs render_text of the same string (and Pillow's draw)."""
    counter = itertools.count(1)

    def fresh():
        return f"{LINE[:-10]}{next(counter):010d}"

    small = np.full((HEIGHT, WIDTH, 4), 255, np.uint8)
    photo = np.random.default_rng(0).integers(0, 256, (1080, 1920, 3), dtype=np.uint8)
    pil = PillowPeer(path)
    pim = pil.Image.fromarray(photo, "RGB")
    kw = dict(size=SIZE, anchor="ls")

    def pillow_draw():
        pil.ImageDraw.Draw(pim).text(ORIGIN, LINE, font=pil.font, fill=(0, 0, 0), anchor="ls")

    return [
        common.Entry("render_text (memo hit)", lambda: glyphmask.render_text(LINE, font, **RT_KW)),
        common.Entry("draw_text into 600x32 RGBA", lambda: glyphmask.draw_text(small, ORIGIN, LINE, font, **kw)),
        common.Entry("draw_text into 1920x1080 RGB", lambda: glyphmask.draw_text(photo, ORIGIN, LINE, font, **kw)),
        common.Entry("draw_text into 1920x1080 Pillow RGB", lambda: glyphmask.draw_text(pim, ORIGIN, LINE, font, **kw)),
        common.Entry("pillow ImageDraw.text into 1920x1080 RGB", pillow_draw),
        common.Entry("render_text new string", lambda: glyphmask.render_text(fresh(), font, **RT_KW)),
        common.Entry(
            "draw_text new string into 1920x1080 RGB", lambda: glyphmask.draw_text(photo, ORIGIN, fresh(), font, **kw)
        ),
        common.Entry(
            "draw_text off the image (1920x1080 RGB)", lambda: glyphmask.draw_text(photo, (-5000, 22), LINE, font, **kw)
        ),
    ]


def run_draw(font, path, reps, min_sample, prog):
    entries = draw_entries(font, path)
    raw = common.run_interleaved(entries, reps=reps, warmup=3, min_sample_s=min_sample, progress=prog("draw"))
    print()
    summary = {k: common.summarize(v) for k, v in raw.items()}
    rows = []
    for k in raw:
        base = "render_text new string" if "new string" in k else "render_text (memo hit)"
        r = common.paired_ratios(raw[k], raw[base])["ratio"]
        rows.append(
            [
                k,
                common.fmt_us(summary[k]["median"]),
                f"{common.fmt_us(summary[k]['min'])}-{common.fmt_us(summary[k]['max'])}",
                f"{r:.2f}x",
            ]
        )
    L = [
        "## Drawing into existing images: draw_text vs render_text",
        "",
        common.markdown_table(["case", "us", "min-max", "vs render_text"], rows, "lrrr"),
        "",
        f'DejaVu Sans {SIZE} px, line "{LINE}", anchor "ls" at {ORIGIN} (render_text: {WIDTH}x{HEIGHT} on white, '
        "the plan memo hit or a new string). draw_text composites black source-over onto the image in place: a "
        f"{WIDTH}x{HEIGHT} RGBA array, a 1920x1080 RGB array of noise, the same as a Pillow image (a crop of "
        "the ink box, drawn and pasted back); it has no memo (layout cache hit, glyph look-up and instance rows, "
        "the coverage of the ink box, the composite). Pillow: ImageDraw.text into the Pillow image. Off the "
        "image: the layout only. Ratios: medians against the render_text case of the same kind, one "
        "interleaved run.",
    ]
    return summary, raw, "\n".join(L)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="glyphmask bench text", description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer repetitions (under ~30 s)")
    ap.add_argument("--out", default=str(DEFAULT_OUT), help="output folder (results_text.json/.md, text_compare.png)")
    ap.add_argument("--reps", type=int, default=None, help="interleaved repetitions")
    ap.add_argument("--no-skia", action="store_true", help="leave out skia-python")
    ap.add_argument("--no-profile", action="store_true", help="leave out the warm-path profile")
    ap.add_argument("--new-only", action="store_true", help="only the new-string cases and their split")
    ap.add_argument("--stroke-only", action="store_true", help="only outline text: stroked vs plain (section 6)")
    ap.add_argument("--color-only", action="store_true", help="only colour emoji vs monochrome glyphs (section 7)")
    ap.add_argument("--draw-only", action="store_true", help="only draw_text into images vs render_text (section 8)")
    args = ap.parse_args(argv)

    t_start = time.perf_counter()
    path = font_path()
    if not path.exists():
        print(f"font: {path} not found", file=sys.stderr)
        return 2
    reps = args.reps or (7 if args.quick else 31)
    min_sample = 0.003 if args.quick else 0.01
    with_skia = not args.no_skia and common.peer_available("skia", "skia-python", "Skia")
    import freetype

    info = common.machine_info(
        ["glyphmask", "numpy", "numba", "uharfbuzz", "freetype-py", "skia-python", "pillow"],
        extra={
            "freetype_library": ".".join(map(str, freetype.version())),
            "numba_threading": os.environ.get("NUMBA_NUM_THREADS"),
        },
    )
    font = glyphmask.Font(str(path))
    positioned = glyphmask.layout_text(LINE, font, SIZE, origin=ORIGIN).glyph_list()
    cfg = {
        "font": str(path),
        "font_name": path.stem,
        "line": LINE,
        "size": SIZE,
        "canvas": [WIDTH, HEIGHT],
        "origin": list(ORIGIN),
        "reps": reps,
        "min_sample_s": min_sample,
        "quick": args.quick,
        "pillow_engine": PillowPeer(path).engine,
        "skia": with_skia,
    }
    print(f"{info['cpu']}, {info['usable_cpus']} CPUs, {reps} reps")
    out_dir = Path(args.out)

    def prog(label):
        return lambda r, n: print(f"\r  {label} rep {r}/{n}", end="", flush=True)

    if args.new_only:
        new, new_raw, split, new_md = run_new(font, path, with_skia, reps, min_sample, prog)
        info["loadavg_end"] = list(os.getloadavg())
        md = f"Load average {info['loadavg_1_5_15']} -> {info['loadavg_end']}\n\n" + new_md
        common.write_results(
            out_dir,
            {"machine": info, "config": cfg, "new_string_s": new, "new_string_split_s": split, "raw": {"new": new_raw}},
            md,
            stem="results_text_new",
        )
        print(md)
        return 0

    if args.color_only:
        col, col_raw, col_meta, col_md = run_color(font, reps, min_sample, prog)
        info["loadavg_end"] = list(os.getloadavg())
        md = f"Load average {info['loadavg_1_5_15']} -> {info['loadavg_end']}\n\n" + col_md
        common.write_results(
            out_dir,
            {"machine": info, "config": cfg, "color_s": col, "color_meta": col_meta, "raw": {"color": col_raw}},
            md,
            stem="results_text_color",
        )
        print(md)
        return 0

    for only, name, run in ((args.stroke_only, "stroke", run_stroke), (args.draw_only, "draw", run_draw)):
        if only:  # one section on its own: (summary, raw, markdown)
            summary, raw, section_md = run(font, path, reps, min_sample, prog)
            info["loadavg_end"] = list(os.getloadavg())
            md = f"Load average {info['loadavg_1_5_15']} -> {info['loadavg_end']}\n\n" + section_md
            common.write_results(
                out_dir,
                {"machine": info, "config": cfg, f"{name}_s": summary, "raw": {name: raw}},
                md,
                stem=f"results_text_{name}",
            )
            print(md)
            return 0

    # 3 (first, so its own first call is truly cold for this process's plan memo).
    t0 = time.perf_counter()
    first = glyphmask.render_text("Sphinx of black quartz, judge my vow", font, cache=glyphmask.GlyphCache(), **RT_KW)
    first_call_s = time.perf_counter() - t0
    del first

    # 1. Warm line.
    entries, keep = warm_entries(font, positioned, path, with_skia)
    warm_raw = common.run_interleaved(entries, reps=reps, warmup=3, min_sample_s=min_sample, progress=prog("warm line"))
    print()
    warm = {k: common.summarize(v) for k, v in warm_raw.items()}

    # 2. Uncached glyphs.
    uentries, _face = uncached_entries(font, path)
    unc_raw = common.run_interleaved(
        uentries, reps=reps, warmup=3, min_sample_s=min_sample, progress=prog("uncached glyphs")
    )
    print()
    unc = {"raw": unc_raw, "summary": {k: common.summarize(v) for k, v in unc_raw.items()}}

    # 3. Cold first call of new strings.
    centries = cold_entries(font, path)
    cold_raw = common.run_interleaved(
        centries, reps=max(5, reps // 2), warmup=2, min_sample_s=min_sample, progress=prog("cold calls")
    )
    print()
    cold = {
        "raw": cold_raw,
        "summary": {k: common.summarize(v) for k, v in cold_raw.items()},
        "first_call_in_process_s": first_call_s,
    }

    # 4. Profile.
    prof, prof_meta, prof_raw = {}, {}, {}
    if not args.no_profile:
        pentries, prof_meta = profile_entries(font)
        prof_raw = common.run_interleaved(
            pentries, reps=max(5, reps // 2), warmup=3, min_sample_s=min_sample, progress=prog("profile")
        )
        print()
        prof = {k: common.summarize(v) for k, v in prof_raw.items()}

    # 5. New strings with warm glyphs.
    new, new_raw, split, new_md = run_new(font, path, with_skia, reps, min_sample, prog)

    # 6. Outline text.
    stroke, stroke_raw, stroke_md = run_stroke(font, path, reps, min_sample, prog)

    # 7. Colour emoji vs monochrome.
    col, col_raw, col_meta, col_md = run_color(font, reps, min_sample, prog)

    # 8. Drawing into existing images.
    draw, draw_raw, draw_md = run_draw(font, path, reps, min_sample, prog)

    png, ink = compare_png(out_dir, font, positioned, path, with_skia)

    targets = []
    gm16 = warm_raw["glyphmask render_text s16"]
    if with_skia:
        for peer in ("skia blob", "skia blob+read"):
            r = common.paired_ratios(gm16, warm_raw[peer])["ratio"]
            targets.append(
                {
                    "what": f"warm render_text (16 samples) / {peer}",
                    "measured": f"{r:.2f}x",
                    "target": f"<= {TARGET_VS_SKIA:g}x",
                    "met": bool(r <= TARGET_VS_SKIA),
                    "value": r,
                    "limit": TARGET_VS_SKIA,
                }
            )
    r = common.paired_ratios(gm16, warm_raw["pillow"])["ratio"]
    targets.append(
        {
            "what": "warm render_text (16 samples) / Pillow",
            "measured": f"{r:.3f}x ({1 / r:.1f}x faster)",
            "target": f"<= {TARGET_VS_PILLOW:g}x (10x faster)",
            "met": bool(r <= TARGET_VS_PILLOW),
            "value": r,
            "limit": TARGET_VS_PILLOW,
        }
    )
    for q in (16, 64):
        r = common.paired_ratios(unc_raw[f"glyphmask get_many mask{q}"], unc_raw["freetype load+render"])["ratio"]
        targets.append(
            {
                "what": f"uncached mask{q} per glyph / FreeType load+render",
                "measured": f"{r:.2f}x",
                "target": f"<= {TARGET_VS_FREETYPE:g}x",
                "met": bool(r <= TARGET_VS_FREETYPE),
                "value": r,
                "limit": TARGET_VS_FREETYPE,
            }
        )

    info["loadavg_end"] = list(os.getloadavg())
    info["wall_s"] = time.perf_counter() - t_start
    md = build_report(info, cfg, warm, warm_raw, unc, cold, prof, prof_meta, targets, ink) + "\n\n" + new_md
    md += "\n\n" + stroke_md + "\n\n" + col_md + "\n\n" + draw_md
    md += (
        f"\n\nFirst render_text call in this process (new string, fresh glyph cache, includes first-use costs): "
        f"{first_call_s * 1e3:.2f} ms."
    )
    data = {
        "machine": info,
        "config": cfg,
        "warm_line_s": warm,
        "uncached_s_per_glyph": unc["summary"],
        "cold_line_s": cold["summary"],
        "first_call_in_process_s": first_call_s,
        "targets": targets,
        "profile_s": prof,
        "profile_meta": prof_meta,
        "ink_boxes": ink,
        "new_string_s": new,
        "new_string_split_s": split,
        "stroke_s": stroke,
        "color_s": col,
        "color_meta": col_meta,
        "draw_s": draw,
        "raw": {
            "warm": warm_raw,
            "uncached": unc_raw,
            "cold": cold_raw,
            "profile": prof_raw,
            "new": new_raw,
            "stroke": stroke_raw,
            "color": col_raw,
            "draw": draw_raw,
        },
    }
    jp, mp = common.write_results(out_dir, data, md, stem="results_text")
    print()
    print(md)
    print()
    print(f"wrote {jp}, {mp} and {png} ({info['wall_s']:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

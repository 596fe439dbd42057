"""Text rendering: layout -> glyph atlas -> windowed coverage -> colour over background, in one kernel call.

A new string costs its shaping and layout (arrays, see shaping.py and
layout.py), then one array look-up of its glyphs in an atlas: the rasters of
one (glyph cache, size, samples) packed end to end in the form the window
kernel reads, with a glyph id -> slot table per font. Only glyphs missing from
the atlas go to the glyph cache, and only glyphs whose footprint touches the
canvas are looked up (or rasterized) at all. The instance rows are built with
numpy and drawn, shaded and written into the uint8 output by one kernel call.

Outline text (stroke_width, Pillow's meaning) is a second layer: the stroked
rasters (glyph cache entries of their own, one atlas per stroke width) drawn
in the stroke colour, then the plain glyphs on top, source-over.
"""

from __future__ import annotations

import inspect
import itertools
import math
import threading
import weakref

import numpy as np

from . import cancel, check, config
from .cache import GlyphCache, GlyphRasters, default_cache
from .colorfont.paint import PHASES, color_work, paint_glyph
from .fonttables import FontTable, by_font
from .glyphstroke import STROKE_STEPS, stroke_grow, stroke_units, sweep_packed
from .image import Image, Target, srgb_to_linear
from .kernels.composite import decode_table, over_premul_rgba8, shade_fill_over, shade_lut
from .kernels.window import (
    COVERAGE,
    OVER,
    SHADE,
    instance_rows,
    pack_windows16,
    window_kernel,
    window_tables16,
    window_tables64,
)
from .layout import _BOUNDS as _bounds_table
from .layout import _SEPARATORS, Layout, glyph_bounds_array, layout_options
from .lru import LRUCache
from .options import _MEMO as _OPTIONS_MEMO
from .options import (
    _UNSET,
    ANCHOR_X,
    ANCHOR_Y,
    CANVAS,
    LAYOUT,
    TextOptions,
    keyword_signature,
    options_for,
)
from .options import COVERAGE as COVERAGE_FIELDS
from .raster import fill_packed
from .samples import check_samples, pattern
from .shaping import cache_info, clear_cache

__all__ = [
    "ANCHOR_X",
    "ANCHOR_Y",
    "anchor_point",
    "canvas_size",
    "clear_text_caches",
    "draw_text",
    "glyphs_coverage",
    "render_text",
    "text_bbox",
    "text_cache_info",
    "text_coverage",
    "text_length",
]

_TABLES: dict = {}


def _tables(samples: int) -> np.ndarray:
    """The window kernel's shift tables for ``samples`` (built once)."""
    t = _TABLES.get(samples)
    if t is None:
        p = pattern(samples)
        t = _TABLES[samples] = (window_tables16 if samples == 16 else window_tables64)(p.ht, p.vt)
    return t


# -- the glyph atlas ---------------------------------------------------------------------


class _Atlas:
    """Rasters of one (glyph cache, size, samples, stroke), packed end to end for the window kernels; append-only.

    ``data`` holds, per slot, pack_windows16's words (16 samples) or the uint64
    masks (64 samples); ``off``, ``mw``, ``mh``, ``left``, ``top`` describe the
    slots. Arrays are replaced (never shrunk or rewritten) when they grow, so a
    draw that read them keeps a consistent view while another thread appends.
    """

    def __init__(self, cache: GlyphCache, size: float, samples: int, stroke: int = 0):
        self.cache, self.size, self.samples, self.stroke = cache, size, samples, stroke
        self.tables = FontTable(lambda font: np.full(font.num_glyphs, -1, np.int32))  # slot per glyph id
        self.n = 0
        self.used = 0
        self.off = np.zeros(16, np.int64)
        self.mw = np.zeros(16, np.int64)
        self.mh = np.zeros(16, np.int64)
        self.left = np.zeros(16, np.int64)
        self.top = np.zeros(16, np.int64)
        self.data = np.zeros(1024, np.uint64)
        self.lock = threading.Lock()
        self.stored_bytes = -1  # nbytes when last stored in _ATLASES
        self._count()

    @property
    def nbytes(self) -> int:
        return self._nbytes

    def _count(self) -> None:
        self._nbytes = int(self.data.nbytes + 5 * self.off.nbytes + sum(t.nbytes for t in self.tables.values())) + 256

    def table(self, font) -> np.ndarray:
        """int32 slot per glyph id of ``font`` (-1: not in the atlas)."""
        n = len(self.tables)
        t = self.tables(font)
        if len(self.tables) != n:
            self._count()
        return t

    def fetch(self, font, gids: np.ndarray) -> None:
        """Bring ``gids`` of ``font`` into the atlas: the missing ones from one glyph cache look-up (arrays)."""
        table = self.table(font)
        with self.lock:
            need = np.unique(gids[table[gids] < 0])
            if need.size:
                self._append(table, need, self.cache.lookup(font, need, self.size, self.samples, self.stroke))

    def _append(self, table, gids, r) -> None:
        """Slots for ``gids`` from their rasters ``r`` (cache.GlyphRasters): one gather, one pack."""
        k = gids.size
        mw, mh = r.width, r.height
        sizes = mw * mh
        off = np.empty(k, np.int64)
        off[0] = self.used
        np.cumsum(sizes[:-1], out=off[1:])
        off[1:] += self.used
        total = int(sizes.sum())
        n0, n1 = self.n, self.n + k
        if n1 > self.off.size:
            cap = max(2 * self.off.size, n1)
            for name in ("off", "mw", "mh", "left", "top"):
                grown = np.zeros(cap, np.int64)
                grown[:n0] = getattr(self, name)[:n0]
                setattr(self, name, grown)
        data = self.data
        if self.used + total > data.size:
            data = np.zeros(max(2 * data.size, self.used + total), np.uint64)
            data[: self.used] = self.data[: self.used]
        src = r.off - (off - self.used)  # where each glyph's masks start in r.data, less where they go here
        if (src == src[0]).all():  # end to end in the cache (a batch rasterized together): one slice
            masks = r.data[src[0] : src[0] + total]
        else:
            masks = r.data[np.repeat(src, sizes) + np.arange(total)]
        dst = data[self.used : self.used + total]
        if self.samples == 16:  # replays read one packed word per pixel instead of four texels
            pack_windows16(masks, off - self.used, mw, mh, dst)
        else:
            dst[:] = masks
        self.off[n0:n1], self.mw[n0:n1], self.mh[n0:n1] = off, mw, mh
        self.left[n0:n1], self.top[n0:n1] = r.left, r.top
        self.data, self.used, self.n = data, self.used + total, n1
        table[gids] = np.arange(n0, n1, dtype=np.int32)  # last: readers see complete slots only
        self._count()


#: Shared atlases, by (glyph cache token, size, samples, stroke); bounded by bytes (an atlas is re-stored as it grows).
_ATLASES = LRUCache("text-atlas", max_bytes=config.TEXT_ATLAS_CACHE_BYTES)
_TOKENS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
_TOKEN_COUNTER = itertools.count()
_ATLAS_LOCK = threading.Lock()


def _shared_atlas(cache: GlyphCache, size: float, samples: int, stroke: int = 0) -> tuple[_Atlas, tuple]:
    """The shared atlas of (cache, size, samples, stroke) and its key in _ATLASES."""
    token = _TOKENS.get(cache)
    if token is None:
        with _ATLAS_LOCK:
            token = _TOKENS.setdefault(cache, next(_TOKEN_COUNTER))
    key = (token, size, samples, stroke)
    atlas = _ATLASES.get(key)
    if atlas is None:
        with _ATLAS_LOCK:
            atlas = _ATLASES.peek(key)
            if atlas is None:
                atlas = _Atlas(cache, size, samples, stroke)
                _ATLASES.put(key, atlas)
    return atlas, key


# -- prepared draws --------------------------------------------------------------------------


class _Prepared:
    """A draw ready to replay: instance rows into an atlas (only the instances that touch the canvas).

    A shared atlas is held weakly (it is counted, and may be evicted, in _ATLASES);
    ``rebuild`` prepares the draw again when it is gone. ``crops``: (atlas, rows) of the
    glyphs rasterized cut to the canvas (see _crops), this draw's alone, or None.
    """

    __slots__ = ("_atlas", "inst", "rebuild", "nbytes", "color", "crops")

    def __init__(self, atlas: _Atlas, inst: np.ndarray, rebuild=None, extra_bytes: int = 0, crops=None):
        self._atlas = weakref.ref(atlas) if rebuild is not None else (lambda a=atlas: a)
        self.inst, self.rebuild, self.crops = inst, rebuild, crops
        self.nbytes = int(inst.nbytes) + extra_bytes + 200
        if crops is not None:
            self.nbytes += crops[0].nbytes + int(crops[1].nbytes)
        self.color: tuple = ()  # colour glyphs, drawn apart: (font, gid, x, y) with the pen on the canvas

    @property
    def atlas(self) -> _Atlas | None:
        return self._atlas()

    def pin(self, atlas: _Atlas) -> None:
        """Hold ``atlas`` strongly (it is in no cache) and count its bytes as this draw's."""
        self._atlas = lambda a=atlas: a
        self.nbytes += atlas.nbytes

    def draw(self, cov: np.ndarray, samples: int, paint: int = COVERAGE, args: tuple = ()) -> None:
        """Coverage into ``cov`` through the window kernel variant ``paint`` with its ``args`` (see
        kernels.window.window_kernel); of a batched draw, only the first batch fills (SHADE) and only the
        last composites (OVER)."""
        a, inst, crops = self.atlas, self.inst, self.crops
        if a is None:  # evicted: look the glyphs up again (a strong reference for this draw)
            fresh, a = self.rebuild()
            inst, crops = fresh.inst, fresh.crops
            if isinstance(fresh._atlas, weakref.ref):  # keep the new rows; never a pinned atlas (uncounted here)
                self._atlas, self.inst, self.crops = fresh._atlas, inst, crops
        kernel, tables = window_kernel(samples, paint), _tables(samples)
        step = config.TEXT_DRAW_BATCH
        parts = ((a, inst),) if crops is None else ((a, inst), crops)
        batches = [(p, k) for p in parts for k in range(0, len(p[1]), step)] or [(parts[0], 0)]
        last = len(batches) - 1
        for n, ((atlas, rows), k) in enumerate(batches):  # cancellable between batches
            part_args = args
            if n:
                cancel.check()
                if paint == SHADE:
                    part_args = (False,) + args[1:]
            if paint == OVER and n < last:
                part_args = (False,) + args[1:]
            kernel(atlas.data, atlas.off, atlas.mw, atlas.mh, rows[k : k + step], tables, cov, part_args)


def _pens(c: np.ndarray, N: int) -> np.ndarray:
    """Whole pixels of pen coordinates ``c``, as kernels.window._quantise rounds them (half up, carried at N)."""
    i = np.floor(c)
    return i + (np.floor((c - i) * N + 0.5) == N)


def _crops(font, box, gids, xs, ys, N: int, scale: float, stroke: int, W: int, H: int):
    """Of the glyph instances ``gids`` (pens at xs, ys) of ``font``, the glyphs to rasterize cut to the W x H
    canvas: those whose mask image (cache.glyph_placement's, grown by the stroke) is over config.TEXT_CROP_PIXELS
    and of which at most half reaches the canvas, in all of their instances. Returns their rasters, placed as
    the cut (cache.GlyphRasters), and their glyph ids, or None. A cut is exact: the rows and columns of the whole raster
    that the window kernel reads for the canvas pixels (each output pixel reads the texels at and before it),
    rasterized by the same fill translated by whole pixels."""
    grow = stroke_grow(stroke)
    b = box[gids]
    with np.errstate(invalid="ignore"):
        lf = np.floor(b[:, 0] * scale) - 1.0 - grow
        tp = np.floor(-b[:, 3] * scale) - 1.0 - grow
        w = np.maximum(2.0, np.ceil(b[:, 2] * scale) + 1.0 + grow - lf)
        h = np.maximum(2.0, np.ceil(-b[:, 1] * scale) + 1.0 + grow - tp)
    big = np.isfinite(lf) & (w * h > config.TEXT_CROP_PIXELS)
    if not big.any():
        return None
    g, lf, tp, w, h = gids[big], lf[big], tp[big], w[big], h[big]
    x0, y0 = _pens(xs[big], N) + lf, _pens(ys[big], N) + tp  # the output pixel of texel (0, 0)
    uniq, inv = np.unique(g, return_inverse=True)
    c0, r0 = np.full(uniq.size, np.inf), np.full(uniq.size, np.inf)
    c1, r1 = np.full(uniq.size, -np.inf), np.full(uniq.size, -np.inf)
    np.minimum.at(c0, inv, np.clip(-x0 - 1.0, 0.0, w))
    np.minimum.at(r0, inv, np.clip(-y0 - 1.0, 0.0, h))
    np.maximum.at(c1, inv, np.clip(W - x0, 0.0, w))
    np.maximum.at(r1, inv, np.clip(H - y0, 0.0, h))
    first = np.zeros(uniq.size, np.int64)
    first[inv] = np.arange(g.size)  # one instance of each glyph: its placement (the same for all)
    lf, tp, w, h = lf[first], tp[first], w[first], h[first]
    c0, r0 = np.minimum(c0, w - 2.0), np.minimum(r0, h - 2.0)  # at least 2 x 2 (a glyph that only grazes it)
    c1, r1 = np.maximum(c1, c0 + 2.0), np.maximum(r1, r0 + 2.0)
    cut = 2.0 * (c1 - c0) * (r1 - r0) <= w * h
    if not cut.any():
        return None
    uniq, lf, tp, c0, r0 = uniq[cut], lf[cut] + c0[cut], tp[cut] + r0[cut], c0[cut], r0[cut]
    sizes = np.stack([c1[cut] - c0, r1[cut] - r0], axis=1).astype(np.int64)
    pk = font.glyph_outlines(uniq.tolist())
    mats = np.zeros((uniq.size, 6))
    mats[:, 0], mats[:, 3] = scale, -scale
    mats[:, 4], mats[:, 5] = -lf, -tp  # font units (y up) -> the cut (y down)
    masks = fill_packed(pk.verbs, pk.verb_off, pk.points, pk.point_off, sizes, mats, samples=N)
    # Stroked: one sweep per glyph (a batch stacks its glyphs in one canvas, where a cut's outline, reaching
    # past the cut, would reach into the next glyph's rows).
    for k in range(uniq.size if grow else 0):
        v0, v1, p0, p1 = pk.verb_off[k], pk.verb_off[k + 1], pk.point_off[k], pk.point_off[k + 1]
        verbs, points = pk.verbs[v0:v1], pk.points[p0:p1]
        vo, po = np.array([0, v1 - v0], np.int64), np.array([0, p1 - p0], np.int64)
        (one,) = sweep_packed(verbs, vo, points, po, sizes[k : k + 1], mats[k : k + 1], stroke / STROKE_STEPS, N)
        masks[k] |= one
    w, h = sizes[:, 0], sizes[:, 1]
    off = np.concatenate(([0], np.cumsum(w * h)[:-1]))
    data = np.concatenate([m.reshape(-1) for m in masks])
    return GlyphRasters(data, off, w, h, lf.astype(np.int64), tp.astype(np.int64)), uniq


def _prepare(
    fonts, font_index, gids, xs, ys, size, samples, atlas: _Atlas, dx, dy, W, H, rebuild=None, extra_bytes=0
) -> _Prepared:
    """Instance rows of the glyphs that touch the W x H canvas; glyph k is gids[k] of fonts[font_index[k]]
    with its pen at (xs[k] + dx, ys[k] + dy). Glyphs off the canvas are never looked up or rasterized; glyphs
    far larger than what of them reaches it are rasterized cut to that part, for this draw alone (_crops)."""
    fi = np.asarray(font_index).astype(np.intp)
    gids = np.asarray(gids).astype(np.intp)
    xs, ys = np.ascontiguousarray(xs, np.float64), np.ascontiguousarray(ys, np.float64)  # one kernel signature
    scales = np.array([size / f.units_per_em for f in fonts])
    grow = float(stroke_grow(atlas.stroke))
    cut = None  # (private atlas of the cut rasters, bool per instance: drawn from it)

    def rows(a, sel):
        """(instance rows into atlas ``a``, need, flagged, the arrays read) of the instances ``sel`` (None: all)."""
        part = (fi, gids, xs, ys) if sel is None else (fi[sel], gids[sel], xs[sel], ys[sel])
        pfi, pg = part[0], part[1]
        inst, need = np.empty((pg.size, 5), np.int64), np.zeros(pg.size, np.bool_)
        b, s = by_font(fonts, pfi, pg, _bounds_table, a.table)
        args = (b, s, pfi, scales, part[2], part[3], float(dx), float(dy), samples, int(W), int(H))
        m, flagged = instance_rows(*args, a.left, a.top, inst, need, grow)
        return inst[:m], need, flagged, part

    inst, need, flagged, part = rows(atlas, None)
    while flagged:  # boxes never read, then glyphs new to the atlas (one raster batch per font): rows again
        pfi, pg, px, py = part
        for f in np.unique(pfi[need]).tolist():
            cancel.check()
            sel = need & (pfi == f)
            g = pg[sel].astype(np.int64)
            box = _bounds_table(fonts[f])
            if np.isnan(box[g, 0]).any():
                glyph_bounds_array(fonts[f], g)  # whether they touch the canvas is known on the next pass
                continue
            found = _crops(fonts[f], box, g, px[sel] + dx, py[sel] + dy, samples, scales[f], atlas.stroke, W, H)
            if found is not None:
                if cut is None:
                    cut = (_Atlas(atlas.cache, atlas.size, samples, atlas.stroke), np.zeros(gids.size, np.bool_))
                cut[0]._append(cut[0].table(fonts[f]), found[1], found[0])
                cut[1][(fi == f) & np.isin(gids, found[1])] = True
                g = g[~np.isin(g, found[1])]
            if g.size:
                atlas.fetch(fonts[f], g)
        inst, need, flagged, part = rows(atlas, None if cut is None else ~cut[1])
    crops = None
    if cut is not None:
        crop_inst, _, missing, _ = rows(cut[0], cut[1])
        assert not missing, "every cut glyph has its slot"
        crops = (cut[0], crop_inst)
    return _Prepared(atlas, inst, rebuild, extra_bytes, crops)


def glyphs_coverage(
    glyphs,
    size: float,
    width: int,
    height: int,
    *,
    samples: int = 16,
    cache: GlyphCache | None = None,
    dx: float = 0.0,
    dy: float = 0.0,
    stroke_width: float = 0.0,
) -> np.ndarray:
    """Coverage (height, width) float32 of positioned glyphs, drawn through the subpixel glyph cache.

    ``glyphs`` is a sequence of (font, glyph id, x, y): the pen position in
    pixels (y down), shifted by (dx, dy). Rasters missing from the cache are
    rasterized together in one kernel call per font; each instance is then
    drawn with the shift-table window, so one raster serves every 1/N px
    offset. Overlapping glyphs combine as source-over of their coverages.
    Glyphs that do not touch the canvas are skipped. Every call asks ``cache``
    (a private atlas per call, unlike render_text's shared ones).
    ``stroke_width`` > 0: the glyphs grown by that many px (outline text).

    >>> from glyphmask.font import default_font
    >>> f = default_font()
    >>> cov = glyphs_coverage([(f, f.glyph_id("I"), 2.5, 14.0)], 16.0, 8, 16)
    >>> round(float(cov.sum()), 2)   # the stem of "I": 1.58 x 11.66 px = 18.41 px of ink, in 1/16 samples
    18.25
    """
    samples = check_samples(samples)
    stroke = stroke_units(stroke_width)
    cache = default_cache() if cache is None else cache
    cov = np.zeros((height, width), np.float32)
    if len(glyphs):
        fonts = list(dict.fromkeys(g[0] for g in glyphs))
        index = {f: k for k, f in enumerate(fonts)}
        _prepare(
            fonts,
            [index[g[0]] for g in glyphs],
            [g[1] for g in glyphs],
            [g[2] for g in glyphs],
            [g[3] for g in glyphs],
            size,
            samples,
            _Atlas(cache, float(size), samples, stroke),
            dx,
            dy,
            width,
            height,
        ).draw(cov, samples)
    return cov


# -- render_text / text_coverage -------------------------------------------------------

#: Prepared draws of recent layouts (a repeated layout skips culling and the atlas look-up).
_RUNS = LRUCache("text-runs", max_bytes=config.TEXT_PLAN_CACHE_BYTES // 2, max_entries=config.TEXT_RUN_CACHE_ENTRIES)


_COVERAGE_FIELDS = frozenset(TextOptions.fields(LAYOUT, CANVAS, COVERAGE_FIELDS))
_RENDER_FIELDS = frozenset(TextOptions.fields())
_CACHE_PARAM = (inspect.Parameter("cache", inspect.Parameter.KEYWORD_ONLY, default=None),)


def _prepared(text, opts: TextOptions, cache, keep=True, strokes=(0,)):
    """Lay out and prepare the draw of ``text`` with checked options: (prepared draw per stroke, canvas width,
    height, the anchor point in the image).

    ``strokes``: the layers' stroke widths in 1/64 px (0: the plain glyphs); the canvas fits the
    widest. ``opts.anchor``: the point of the text ``opts.origin`` refers to (None: the layout's
    origin, the first baseline). With ``keep`` the draws are kept in _RUNS for the next call with
    this layout (render_text keeps its own plan instead)."""
    lay = layout_options(text, opts)
    key = (id(lay), opts.canvas_key, id(cache), strokes)
    hit = _RUNS.get(key)
    if hit is not None and hit[0] is lay:
        _, W, H, preps, at = hit
    else:
        W, H, dx, dy, (ax, ay) = _placement(lay, opts, max(strokes) / STROKE_STEPS)
        if W * H > config.MAX_TEXT_PIXELS:
            check.fail(
                "width x height",
                None,
                f"at most {config.MAX_TEXT_PIXELS} px in all (pass max_width to wrap, or a smaller size)",
                got=f"{W}x{H} px",
            )
        colour = lay.colour_glyphs(opts.palette)[0]  # colour glyphs are painted apart (see _Plan), never stroked
        preps = tuple(_prepare_layout(lay, opts.samples, cache, stroke, dx, dy, W, H, colour) for stroke in strokes)
        at = (ax + dx, ay + dy)
        if keep:
            _RUNS.put(key, (lay, W, H, preps, at))
    return preps, W, H, at


def _prepare_layout(lay, samples, cache, stroke, dx, dy, W, H, colour=None) -> _Prepared:
    """The draw of a layout's glyphs (stroked by ``stroke``/64 px) shifted by (dx, dy) onto a W x H canvas,
    through the shared atlas of (cache, size, samples, stroke); it prepares itself again when that atlas is
    evicted. ``colour``: the glyphs painted apart (Layout.colour_glyphs' mask; None: none), listed in the
    draw's ``color`` with their pens on the canvas."""
    cache = default_cache() if cache is None else cache

    def prepare():
        atlas, akey = _shared_atlas(cache, lay.size, samples, stroke)
        g = lay.glyphs if colour is None else lay.glyphs[~colour]
        p = _prepare(
            lay.fonts, g["font"], g["gid"], g["x"], g["y"], lay.size, samples, atlas, dx, dy, W, H, prepare, lay.nbytes
        )
        if colour is not None:
            c = lay.glyphs[colour]
            p.color = tuple(
                (lay.fonts[f], gid, x + dx, y + dy)
                for f, gid, x, y in zip(c["font"].tolist(), c["gid"].tolist(), c["x"].tolist(), c["y"].tolist())
            )
        if atlas.nbytes != atlas.stored_bytes:  # it grew: store it again, so the byte bound sees its size
            atlas.stored_bytes = atlas.nbytes
            _ATLASES.put(akey, atlas)
        if akey not in _ATLASES:  # larger than the atlas cache's bound: this draw holds it, and counts it
            p.pin(atlas)
        return p, atlas

    return prepare()[0]


# -- anchors ---------------------------------------------------------------------------------


def anchor_point(lay, anchor: str) -> tuple[float, float]:
    """The point (x, y) of a laid-out text that ``anchor`` names, in the layout's pixels (Pillow's meaning).

    Horizontal, over the advance box of the widest line: l its left, r its
    right (the advanced origin of the last glyph), m the middle; as in Pillow,
    a line's trailing spaces count where the line ends at a line break or at
    the end of the text (not where it wraps at ``max_width``).
    Vertical: a the first line's ascender, s its baseline, d the last line's
    descender (font metrics, unrounded), m midway between a and d; t and b the
    top and bottom of the ink box grown to hold the first and last baselines
    (Pillow's: its box always holds the pen line, so "-" has b on the baseline).
    Pillow accepts t and b on single lines only; here they are the whole text's.

    >>> from glyphmask import layout_text
    >>> lay = layout_text("Hello", size=20)
    >>> x, y = anchor_point(lay, "ls"); (x, y) == lay.origin
    True
    """
    x0, y0, x1, y1 = lay.bounds
    h, v = anchor[0], anchor[1]
    if h != "l":
        x1 = max(x1, max(ln.x + _pen_width(lay, ln) for ln in lay.lines))
    x = x0 if h == "l" else x1 if h == "r" else 0.5 * (x0 + x1)
    ink = lay.ink_bounds
    if v == "a":
        y = y0
    elif v == "d":
        y = y1
    elif v == "m":
        y = 0.5 * (y0 + y1)
    elif v == "s":
        y = lay.lines[0].baseline
    elif v == "t":
        y = min(ink[1], lay.lines[0].baseline) if ink is not None else lay.lines[0].baseline
    else:
        y = max(ink[3], lay.lines[-1].baseline) if ink is not None else lay.lines[-1].baseline
    return float(x), float(y)


def _pen_width(lay, ln) -> float:
    """A line's advance as Pillow measures it: its trailing spaces included unless it wraps there."""
    e = ln.end_with_spaces
    return ln.advance_width if e >= len(lay.text) or lay.text[e] in _SEPARATORS else ln.width


def canvas_size(lay: Layout, options: TextOptions) -> tuple[int, int]:
    """(width, height) px of the image render_text makes of ``lay``, laid out with ``options`` (its canvas
    fields: width, height, padding, anchor, origin, stroke_width): what a caller refuses oversized output by
    before anything is drawn (the service does).

    >>> from glyphmask import layout_text
    >>> canvas_size(layout_text("Hi", size=20), TextOptions(size=20, padding=2))
    (22, 20)
    """
    W, H, *_ = _placement(lay, options, options.stroke_width)
    return W, H


def _placement(lay, opts: TextOptions, grow: float) -> tuple[int, int, float, float, tuple]:
    """(canvas width, height, the layout's shift onto it, the anchor point before the shift) of ``lay``
    drawn with ``opts``, its glyphs grown by ``grow`` px (the widest stroke)."""
    # With an anchor, its point goes to origin; without one, origin is the layout's (the first baseline).
    anchor = opts.anchor
    ax, ay = anchor_point(lay, anchor) if anchor is not None else lay.origin
    sx, sy = (lay.origin[0] - ax, lay.origin[1] - ay) if anchor is not None and opts.origin is not None else (0.0, 0.0)
    W, H, dx, dy = _canvas(lay, opts.width, opts.height, opts.padding, opts.origin is None, grow, sx, sy)
    return W, H, dx, dy, (ax, ay)


def _canvas(lay, width, height, padding, default_origin, grow=0.0, sx=0.0, sy=0.0):
    """Canvas size and the shift of the layout onto it (the layout first moved by (sx, sy): an anchor).

    Without a size, the canvas is the ink box (the advance box for text with
    no ink) grown by ``grow`` px (the stroke width) plus ``padding``, and the
    layout moves by whole pixels so its subpixel positions are kept. With a
    size, positions stay as laid out (shifted by ``padding`` when the origin
    is the default one).
    """
    ink = lay.ink_bounds
    x0, y0, x1, y1 = lay.bounds if ink is None else (ink[0] - grow, ink[1] - grow, ink[2] + grow, ink[3] + grow)
    x0, y0, x1, y1 = x0 + sx, y0 + sy, x1 + sx, y1 + sy
    if width is None and height is None:
        dx, dy = padding - math.floor(x0), padding - math.floor(y0)
        return (
            max(1, math.ceil(x1) - math.floor(x0) + 2 * padding),
            max(1, math.ceil(y1) - math.floor(y0) + 2 * padding),
            dx + sx,
            dy + sy,
        )
    d = padding if default_origin else 0
    W = width if width is not None else max(1, math.ceil(x1 + d) + padding)
    H = height if height is not None else max(1, math.ceil(y1 + d) + padding)
    return W, H, d + sx, d + sy


def text_coverage(
    text: str, font=_UNSET, size=_UNSET, *, options=None, cache: GlyphCache | None = None, **kw
) -> np.ndarray:
    """Coverage (H, W) float32 in [0, 1] of ``text``; the arguments are those of :func:`render_text`
    but the colours (the layout, canvas and coverage fields of TextOptions).

    With ``stroke_width`` it is the coverage of the stroked glyphs (fill and stroke together: all the
    ink of the text, the image grown by the width).

    >>> cov = text_coverage("Hi", size=20)
    >>> cov.dtype, cov.max()
    (dtype('float32'), np.float32(1.0))
    """
    opts = options_for("text_coverage", _COVERAGE_FIELDS, font, size, options, kw)
    samples = opts.samples
    (prep,), W, H, _ = _prepared(text, opts, cache, strokes=(stroke_units(opts.stroke_width),))
    cov = np.zeros((H, W), np.float32)
    prep.draw(cov, samples)
    for r, top, left in _color_rasters(prep, opts.size, opts.palette, (0.0, 0.0, 0.0, 1.0), samples, W, H):
        h, w = r.shape[:2]  # a colour glyph's coverage is its alpha, over the rest as glyphs overlap
        t0, l0 = max(top, 0), max(left, 0)
        a = r[t0 - top : min(h, H - top), l0 - left : min(w, W - left), 3] * np.float32(1 / 255)
        dst = cov[t0 : t0 + a.shape[0], l0 : l0 + a.shape[1]]
        dst += a * (1.0 - dst)
    if opts.gamma != 1.0:
        np.power(cov, 1.0 / opts.gamma, out=cov)
    return cov


keyword_signature(text_coverage, (LAYOUT, CANVAS, COVERAGE_FIELDS), _CACHE_PARAM)


#: Shading tables by colour pair, gamma, blending space and sample count (small; a few per application).
_LUTS = LRUCache("text-shading-tables", max_entries=256)


def _shading(fg, bg, inv_gamma, linear, samples) -> tuple:
    """(fg array, bg array, uint32 pixel per coverage level k / samples) for the draw kernels."""
    key = (fg, bg, inv_gamma, linear, samples)
    hit = _LUTS.get(key)
    if hit is None:
        f, b = np.array(fg), np.array(bg)
        lut = np.ascontiguousarray(shade_lut(f, b, inv_gamma, linear, samples).view(np.uint32)[:, 0])
        hit = (f, b, lut)
        _LUTS.put(key, hit)
    return hit


def _color_rasters(prep, size, palette, fg, samples, W, H) -> list:
    """(premultiplied RGBA8 raster, top, left) of each colour glyph of ``prep`` that touches the W x H canvas;
    ValueError, before any is painted, where their paint work is over config.COLOR_MAX_TEXT_WORK."""
    work = color_work(prep.color, size, palette, W, H)
    if work > config.COLOR_MAX_TEXT_WORK:
        check.fail(
            "text",
            None,
            f"colour glyphs whose painting costs at most {config.COLOR_MAX_TEXT_WORK:.3g} pixel operations "
            "(config.COLOR_MAX_TEXT_WORK: fewer or smaller colour glyphs, or a canvas that clips them)",
            got=f"{len(prep.color)} colour glyphs costing about {work:.3g} (paint nodes and colour stops x pixels)",
        )
    out = []
    for font, gid, x, y in prep.color:
        cancel.check()  # between glyphs: a cancelled render stops within one colour glyph's paint
        qx, qy = round(x * PHASES) / PHASES, round(y * PHASES) / PHASES  # the 1/16 px grid of the mono glyphs
        ix, iy = math.floor(qx), math.floor(qy)
        r = paint_glyph(  # only the part on the canvas is painted (a glyph far larger than it costs its overlap)
            font,
            gid,
            size,
            dx=qx - ix,
            dy=qy - iy,
            palette=palette,
            foreground=fg,
            samples=samples,
            window=(-ix, -iy, W - ix, H - iy),
        )
        if r is None:
            continue
        top, left = iy + r.top, ix + r.left
        h, w = r.rgba.shape[:2]
        if top < H and left < W and top + h > 0 and left + w > 0:
            out.append((r.rgba, top, left))
    return out


class _Plan:
    """Everything a repeated render_text call needs: the prepared draw, canvas size, colours, shading table,
    and the colour glyphs' rasters (composited after the monochrome glyphs).

    ``over``: outline text in two colours, the fill layer's (prepared draw, colour array) drawn over ``prep``
    (the stroke layer, shaded in ``fg``).
    """

    __slots__ = (
        "prep",
        "W",
        "H",
        "fg",
        "bg",
        "inv_gamma",
        "linear",
        "lut32",
        "samples",
        "nbytes",
        "over",
        "color",
        "at",
    )

    def __init__(
        self,
        prep,
        W,
        H,
        fg,
        bg,
        inv_gamma,
        linear,
        samples,
        over=None,
        size=0.0,
        palette=0,
        text_fg=None,
        at=(0.0, 0.0),
    ):
        self.prep, self.W, self.H, self.samples, self.at = prep, W, H, samples, at
        self.inv_gamma, self.linear = inv_gamma, linear
        self.fg, self.bg, self.lut32 = _shading(fg, bg, inv_gamma, linear, samples)
        self.over = None
        if over is not None:  # the fill's table over the full stroke colour (fg over bg at coverage 1)
            a_s, k_s = fg[3], bg[3] * (1.0 - fg[3])
            a = a_s + k_s
            full = (0.0, 0.0, 0.0, 0.0) if a <= 0 else (*((fg[c] * a_s + bg[c] * k_s) / a for c in range(3)), a)
            self.over = (over[0],) + _shading(over[1], full, inv_gamma, linear, samples)[::2]
        self.color = _color_rasters(prep, size, palette, text_fg or fg, samples, W, H) if prep.color else ()
        self.nbytes = prep.nbytes + 400 + (over[0].nbytes if over else 0) + sum(r.nbytes + 64 for r, _, _ in self.color)

    def render(self) -> Image:
        out = np.empty((self.H, self.W, 4), np.uint8)  # the kernel fills the background and paints the glyphs
        cov = np.zeros((self.H, self.W), np.float32)
        self.prep.draw(
            cov,
            self.samples,
            SHADE,
            (
                True,
                self.fg,
                self.bg,
                self.inv_gamma,
                self.linear,
                self.lut32,
                out,
                out.view(np.uint32).reshape(self.H, self.W),
            ),
        )
        if self.over is not None:  # the fill layer over the stroke layer: its pixels shaded from both coverages
            prep, fg, lut32 = self.over
            cov_f = np.zeros((self.H, self.W), np.float32)
            prep.draw(cov_f, self.samples)
            shade_fill_over(
                cov_f,
                cov,
                fg,
                self.fg,
                self.bg,
                self.inv_gamma,
                self.linear,
                self.samples,
                lut32,
                out,
                out.view(np.uint32).reshape(out.shape[:2]),
            )
        for rgba, top, left in self.color:
            over_premul_rgba8(out, rgba, top, left, self.linear)
        return Image(out, self.at)


#: Plans of recent render_text calls, keyed by their raw arguments (the warm path skips validation,
#: layout and glyph lookups: what is left is the one draw-and-shade kernel call).
_PLANS = LRUCache("text-plans", max_bytes=config.TEXT_PLAN_CACHE_BYTES // 2, max_entries=config.TEXT_RUN_CACHE_ENTRIES)


def text_cache_info() -> dict:
    """Counters and sizes of render_text's caches: {'plans', 'runs', 'atlases'} (see shaping.cache_info)."""
    return {"plans": cache_info(_PLANS), "runs": cache_info(_RUNS), "atlases": cache_info(_ATLASES)}


def clear_text_caches() -> None:
    for c in (_PLANS, _RUNS, _ATLASES, _LUTS, _OPTIONS_MEMO):
        clear_cache(c)


def render_text(text: str, font=_UNSET, size=_UNSET, *, options=None, cache: GlyphCache | None = None, **kw) -> Image:
    """Render ``text`` to an RGBA Image (straight alpha).

    - ``font``: a Font, a bundled font name or a font file path (None: DejaVu Sans);
      ``fallback``: fonts tried in order for characters ``font`` lacks.
    - ``size``: pixels per em (0 < size <= 2048); ``origin``: pen position of the first
      baseline (px, y down), or with ``anchor`` the position of the anchor point.
      Without ``width``/``height`` the image is the ink box plus ``padding``.
    - ``anchor``: Pillow's text anchors ("la", "mm", "rs", ...: see :func:`anchor_point`).
      The image's ``origin`` attribute is the pixel position of the anchor point in
      the image (of the first baseline's pen origin without an anchor), so a cropped
      render keeps its placement: pasted with its top-left at P - img.origin, the
      anchor lands on P (as draw_text(target, P, ..., anchor=...) draws it).
    - ``max_width``, ``align``, ``line_height``, ``letter_spacing``, ``features``,
      ``direction``, ``language``, ``script``: layout and shaping, see ``layout_text``.
    - ``color``/``background``: CSS colours ("#336", "red", "rgb(0 0 0 / 50%)", "hsl(...)") or
      (r, g, b[, a]) tuples, integers 0..255 or floats 0..1 (glyphmask.color); background None is
      transparent. Blending is in sRGB values (as browsers and tiny-skia);
      ``linear=True`` blends in linear light.
    - ``samples``: 16 or 64 per pixel; glyphs are positioned to 1/16 (1/64) px.
    - ``gamma``: coverage is raised to 1/gamma before blending; above 1 thickens
      strokes (useful for light text on dark backgrounds), below 1 thins them.
    - ``stroke_width``, ``stroke_color``: outline text as Pillow's ImageDraw.text
      draws it (stroke_width, stroke_fill): the glyphs grown by stroke_width px
      (0..256, to 1/64 px) with round joins, drawn in stroke_color (None: ``color``)
      under the glyphs in ``color``; with both colours equal only the grown glyphs
      are drawn. The image grows by the width on every side.
    - ``palette``: the CPAL palette of colour fonts (one a font lacks reads as 0);
      colour glyphs (COLR v0/v1, CBDT, sbix) are drawn in their colours over the
      rest, palette entry 0xFFFF in ``color``, and not stroked. A colour glyph
      glyphmask cannot draw is listed in ``layout_text(...).undrawable`` and drawn
      from its outline.
    - ``options``: a :class:`glyphmask.options.TextOptions` holding any of the above;
      keywords given beside it override its fields.

    Repeated calls replay a cached plan, found by the call's arguments as given
    (text, font, size, options, keywords; no option is checked again) or, where
    one is unhashable (a features dict), by (text, TextOptions).

    >>> img = render_text("Hello", size=24, color="#1a1a1a", background="#ffffff", padding=2)
    >>> img.height, img.array[0, 0].tolist()
    (23, [255, 255, 255, 255])
    """
    try:
        key = (text, font, size, options, id(cache), *kw, *kw.values())
        plan = _PLANS.get(key)
    except TypeError:  # an unhashable argument: the options are the key
        key, plan = None, None
    if plan is None:
        opts = options_for("render_text", _RENDER_FIELDS, font, size, options, kw)
        if key is None:
            key = (text, opts, id(cache))
            plan = _PLANS.get(key)
        if plan is None:
            plan = _plan(text, opts, cache)
            _PLANS.put(key, plan)
    return plan.render()


keyword_signature(render_text, (), _CACHE_PARAM)


def _plan(text, opts: TextOptions, cache) -> _Plan:
    fg = opts.color
    bg = (0.0, 0.0, 0.0, 0.0) if opts.background is None else opts.background
    stroke = stroke_units(opts.stroke_width)
    sc = fg if opts.stroke_color is None or not stroke else opts.stroke_color
    strokes = (stroke,) if sc == fg else (stroke, 0)  # one colour: the stroked glyphs hold the fill (Pillow)
    preps, W, H, at = _prepared(text, opts, cache, keep=False, strokes=strokes)
    text_fg = fg
    if opts.linear:
        fg, sc, bg = _linear(fg), _linear(sc), _linear(bg)
    over = (preps[1], tuple(fg)) if len(preps) == 2 else None
    return _Plan(
        preps[0],
        W,
        H,
        tuple(sc),
        tuple(bg),
        1.0 / opts.gamma,
        opts.linear,
        opts.samples,
        over,
        opts.size,
        opts.palette,
        tuple(text_fg),
        at,
    )


def _linear(rgba) -> tuple:
    """A straight colour's channels in linear light (alpha unchanged)."""
    return (*map(srgb_to_linear, rgba[:3]), rgba[3])


def _check_xy(xy) -> tuple[float, float]:
    expected = "(x, y) in px: two finite numbers"
    x, y = (check.finite(v) for v in check.pair(xy, "xy", expected=expected))
    if x is None or y is None:
        check.fail("xy", xy, expected)
    return x, y


#: What draw_text reads of TextOptions: render_text's fields but the canvas (the target is the canvas: no
#: origin, size or padding) and the background (the target's pixels are the background).
_NOT_DRAWN = frozenset({"origin", "width", "height", "padding", "background"})
_DRAW_FIELDS = frozenset(TextOptions.fields()) - _NOT_DRAWN


def draw_text(target, xy, text: str, font=_UNSET, size=_UNSET, *, options=None, cache: GlyphCache | None = None, **kw):
    """Draw ``text`` into an existing image, in place, with its ``anchor`` point at ``xy``; returns ``target``.

    - ``target``: a numpy uint8 (H, W, 4) RGBA or (H, W, 3) RGB array (straight
      alpha, written in place: it must be writeable), a glyphmask Image, or a
      Pillow image in mode RGBA, RGB or L.
    - ``xy``: where the anchor point goes, px (x right, y down; subpixel
      positions are kept to 1/samples px). ``anchor``: Pillow's text anchors,
      default (None) "la" as in Pillow's ImageDraw.text (see :func:`anchor_point`).
    - The other options are render_text's but the canvas and the background
      (``origin``, ``width``, ``height``, ``padding``, ``background`` are not read,
      also from ``options``): the colour is composited source-over onto the
      pixels there, in sRGB values or in linear light (``linear``), coverage
      raised to 1/``gamma``. Outline text (``stroke_width``, ``stroke_color``): the
      stroked glyphs composited first, then the glyphs in ``color`` over them
      (each layer rounded to uint8 once). Colour glyphs (``palette``) are
      composited over the rest, as render_text does.

    Text outside the target costs nothing: only the glyphs whose ink reaches it
    are looked up or rasterized, and only the box of ink inside it is drawn.
    The pixels equal render_text's coverage composited over the target (tests:
    bit for bit against the naive twin; within one level against compositing
    render_text's rounded uint8 output).

    >>> im = np.full((20, 60, 3), 255, np.uint8)
    >>> _ = draw_text(im, (30, 10), "Hi", size=14, anchor="mm")
    >>> int(im.min()), im[0, 0].tolist()
    (0, [255, 255, 255])
    """
    t = Target(target)
    x, y = _check_xy(xy)
    opts = options_for("draw_text", _DRAW_FIELDS, font, size, options, kw)
    if opts.origin is not None:  # a full TextOptions may be passed: draw_text reads its part
        opts = opts.replace(origin=None)
    fg = opts.color
    stroke = stroke_units(opts.stroke_width)
    sc = fg if opts.stroke_color is None or not stroke else opts.stroke_color
    layers = ((stroke, sc),) if sc == fg else ((stroke, sc), (0, fg))  # as render_text: one colour, one layer
    lay = layout_options(text, opts)
    ax, ay = anchor_point(lay, opts.anchor or "la")
    dx, dy = x - ax, y - ay
    ink = lay.ink_bounds
    if ink is None:
        return target
    m = 2 + math.ceil(stroke / STROKE_STEPS)  # masks reach a pixel past the ink (and stroke); one more of slack
    box = t.clip(
        math.floor(ink[0] + dx) - m, math.floor(ink[1] + dy) - m, math.ceil(ink[2] + dx) + m, math.ceil(ink[3] + dy) + m
    )
    if box is None:  # nothing of the text is inside: no glyph looked up, no pixel touched
        return target
    bw, bh = box[2] - box[0], box[3] - box[1]
    if bw * bh > config.MAX_TEXT_PIXELS:
        check.fail(
            "target",
            None,
            f"at most {config.MAX_TEXT_PIXELS} px of it covered by the text (pass max_width "
            "to wrap, or a smaller size)",
            got=f"{bw}x{bh} px",
        )
    arr, top, left = t.region(box)
    colour = lay.colour_glyphs(opts.palette)[0]  # painted apart, over the rest, never stroked (as render_text)
    dec, inv_gamma = decode_table(opts.linear), 1.0 / opts.gamma
    for k, c in layers:
        prep = _prepare_layout(lay, opts.samples, cache, k, dx - box[0], dy - box[1], bw, bh, colour)
        prep.draw(
            np.zeros((bh, bw), np.float32),
            opts.samples,
            OVER,
            (True, np.array(_linear(c) if opts.linear else c), inv_gamma, opts.linear, dec, arr, top, left),
        )
    for rgba, t0, l0 in _color_rasters(prep, opts.size, opts.palette, fg, opts.samples, bw, bh):
        over_premul_rgba8(arr, rgba, top + t0, left + l0, opts.linear)
    t.commit(box, arr)
    return target


# -- measuring, with Pillow's meaning ---------------------------------------------------------------


def text_bbox(xy, text: str, font=_UNSET, size=_UNSET, *, options=None, **kw) -> tuple[float, float, float, float]:
    """The box (left, top, right, bottom) in px of ``text`` drawn with its ``anchor`` point at ``xy``, as
    Pillow's ``ImageDraw.textbbox(xy, text, anchor=...)`` answers it: the ink of the glyphs united with each
    line's pen line (from its start to its advance, on its baseline), grown by ``stroke_width``.

    Takes draw_text's options (render_text's but the canvas and the background); ``anchor`` None is
    "la", as in Pillow. The box is where ``draw_text(image, xy, text, ...)`` puts the text. Pillow's
    numbers are whole pixels of hinted glyphs; these are exact (within 1 px of Pillow's, tested).

    >>> [round(v, 2) for v in text_bbox((10, 20), "Hello", size=20, anchor="ls")]  # Pillow: (10, 5, 61, 20)
    [10.0, 4.8, 60.69, 20.28]
    """
    x, y = _check_xy(xy)
    opts = options_for("text_bbox", _DRAW_FIELDS, font, size, options, kw)
    lay = layout_options(text, opts)
    ax, ay = anchor_point(lay, opts.anchor or "la")
    ink = lay.ink_bounds
    x0 = y0 = math.inf
    x1 = y1 = -math.inf
    for ln in lay.lines:  # the pen lines: Pillow's box always holds the origin and the advance
        x0, x1 = min(x0, ln.x), max(x1, ln.x + _pen_width(lay, ln))
        y0, y1 = min(y0, ln.baseline), max(y1, ln.baseline)
    if ink is not None:
        x0, y0, x1, y1 = min(x0, ink[0]), min(y0, ink[1]), max(x1, ink[2]), max(y1, ink[3])
    g = opts.stroke_width
    return (x0 - g - ax + x, y0 - g - ay + y, x1 + g - ax + x, y1 + g - ay + y)


def text_length(text: str, font=_UNSET, size=_UNSET, *, options=None, **kw) -> float:
    """The advance width of ``text`` in px, trailing spaces and letter spacing included, as Pillow's
    ``ImageFont.getlength(text)`` / ``ImageDraw.textlength`` answer it (unhinted: fractional px); of
    multiline text, the widest line's (Pillow refuses multiline text). Takes draw_text's options (only the
    layout's are read).

    >>> round(text_length("Hello", size=40), 2)   # Pillow's getlength: 101.375 (DejaVu Sans, 40 px)
    101.39
    """
    opts = options_for("text_length", _DRAW_FIELDS, font, size, options, kw)
    lay = layout_options(text, opts)
    return float(max(_pen_width(lay, ln) for ln in lay.lines))


def _signatures() -> None:
    """draw_text's and text_bbox's signatures: (target, xy / xy, text, font, size, *, options, the fields they
    read[, cache]); text_length's: (text, font, size, *, options, the fields)."""
    P = inspect.Parameter
    for fn, lead, extra in (
        (draw_text, ("target", "xy"), _CACHE_PARAM),
        (text_bbox, ("xy",), ()),
        (text_length, (), ()),
    ):
        keyword_signature(fn, (), extra)
        params = [p for p in inspect.signature(fn).parameters.values() if p.name not in _NOT_DRAWN]
        sig = inspect.Signature([P(n, P.POSITIONAL_OR_KEYWORD) for n in lead] + params)
        fn.__signature__ = sig  # type: ignore[union-attr]  # inspect reads it


_signatures()

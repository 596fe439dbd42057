"""Subpixel glyph cache and window draw: the exact contract, losslessness, LRU by bytes, threads."""

import threading

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from glyphmask.cache import GlyphCache, glyph_placement
from glyphmask.flatten import flatten
from glyphmask.font import default_font
from glyphmask.path import CUBIC, QUAD
from glyphmask.raster import fill_masks
from glyphmask.samples import pattern
from glyphmask.text import glyphs_coverage
from naive import inside_samples

FONT = default_font()
STRAIGHT = "AKNZx4"  # DejaVu Sans glyphs made of straight lines only: flattening does not enter


def brute_force_counts(font, gid, size, px, py, width, height, samples):
    """Per output pixel, the number of points q = (px + k + x_b, py + l + y_b) inside the placed outline.

    Independent of the cache and the shift tables: the inside test is the
    winding-number twin on the outline in pen-relative pixels, and each point
    is binned into the output pixel that contains it.
    """
    s = size / font.units_per_em
    left, top, w, h = glyph_placement(font.glyph_bounds(gid), s)
    segs = flatten(font.glyph_path(gid), transform=(s, 0, 0, -s, -left, -top))
    inside = inside_samples(segs, w, h, samples, "nonzero")  # sample (r, c, b) at pen + (left + c + x_b, top + r + y_b)
    pos = pattern(samples).positions
    counts = np.zeros((height, width), np.int64)
    r, c, b = np.nonzero(inside)
    qx = px + left + c + pos[b, 0]
    qy = py + top + r + pos[b, 1]
    np.add.at(counts, (np.floor(qy).astype(int), np.floor(qx).astype(int)), 1)
    return counts


@pytest.mark.parametrize("ch", STRAIGHT)
def test_exact_contract_all_256_offsets_16_samples(ch):
    gid = FONT.glyph_id(ch)
    path = FONT.glyph_path(gid)
    assert QUAD not in path.verbs and CUBIC not in path.verbs
    cache = GlyphCache()
    for h in range(16):
        for v in range(16):
            px, py = 3 + h / 16, 17 + v / 16
            cov = glyphs_coverage([(FONT, gid, px, py)], 16.0, 24, 24, cache=cache)
            np.testing.assert_array_equal(
                np.rint(cov * 16).astype(int),
                brute_force_counts(FONT, gid, 16.0, px, py, 24, 24, 16),
                err_msg=f"{h},{v}",
            )
    assert cache.stats().misses == 1 and cache.stats().hits == 255


@pytest.mark.parametrize("h,v", [(0, 0), (1, 63), (17, 5), (32, 32), (63, 1), (45, 60)])
def test_exact_contract_64_samples(h, v):
    gid = FONT.glyph_id("K")
    px, py = 2 + h / 64, 15 + v / 64
    cov = glyphs_coverage([(FONT, gid, px, py)], 13.0, 20, 20, samples=64)
    np.testing.assert_array_equal(
        np.rint(cov * 64).astype(int), brute_force_counts(FONT, gid, 13.0, px, py, 20, 20, 64)
    )


def test_offsets_round_half_up_to_the_same_samples():
    gid = FONT.glyph_id("A")
    exact = brute_force_counts(FONT, gid, 16.0, 3 + 0.3, 17 + 0.71, 24, 24, 16)
    cov = glyphs_coverage([(FONT, gid, 3.3, 17.71)], 16.0, 24, 24)
    np.testing.assert_array_equal(np.rint(cov * 16).astype(int), exact)


@pytest.mark.parametrize("ch", ["a", "g", "@", "Q"])
def test_cached_draw_equals_direct_raster_at_integer_pen(ch):
    gid = FONT.glyph_id(ch)
    s = 24 / FONT.units_per_em
    cov = glyphs_coverage([(FONT, gid, 5, 25)], 24.0, 32, 34)
    direct = fill_masks(FONT.glyph_path(gid), 32, 34, transform=(s, 0, 0, -s, 5, 25))
    np.testing.assert_array_equal(np.rint(cov * 16).astype(int), np.bitwise_count(direct))


def test_translation_by_one_pixel_is_exact():
    gid = FONT.glyph_id("g")
    a = glyphs_coverage([(FONT, gid, 4.37, 20.81)], 17.5, 30, 30)
    b = glyphs_coverage([(FONT, gid, 5.37, 21.81)], 17.5, 30, 30)
    np.testing.assert_array_equal(b[1:, 1:], a[:-1, :-1])
    assert a.sum() > 10


def test_clipped_at_canvas_edges():
    gid = FONT.glyph_id("W")
    full = glyphs_coverage([(FONT, gid, 10.5, 20.25)], 20.0, 40, 30)
    clipped = glyphs_coverage([(FONT, gid, -4.5, 20.25 - 10)], 20.0, 20, 12)
    np.testing.assert_array_equal(clipped, full[10:22, 15:35])


def test_lru_eviction_by_strike_and_bytes_and_stats():
    gids = [FONT.glyph_id(c) for c in "abcdefgh"]
    probe = GlyphCache()
    probe.get_many(FONT, gids, 31.0)
    budget = int(2.5 * probe.stats().bytes)  # room for two strikes (one per size) of these glyphs
    cache = GlyphCache(max_bytes=budget)
    cache.get_many(FONT, gids, 30.0)
    cache.get_many(FONT, gids, 31.0)
    cache.get_many(FONT, gids[:1], 30.0)  # touch 30 px: now most recent
    cache.get_many(FONT, gids, 32.0)  # evicts the least recent: 31 px
    st = cache.stats()
    assert st.bytes <= budget and st.evictions == 1 and st.hits == 1 and st.misses == 24 and st.entries == 16
    before = cache.stats().misses
    cache.get_many(FONT, gids, 30.0)
    assert cache.stats().misses == before  # 30 px survived
    cache.get_many(FONT, gids[:2], 31.0)
    assert cache.stats().misses == before + 2  # 31 px was evicted


def test_a_strike_past_the_bound_starts_over_and_answers_right():
    gids = [FONT.glyph_id(c) for c in "abcdefghijklmnop"]
    ref = GlyphCache().get_many(FONT, gids, 40.0)
    probe = GlyphCache()
    probe.get_many(FONT, gids[:8], 40.0)
    cache = GlyphCache(max_bytes=int(1.2 * probe.stats().bytes))  # half of the glyphs fit, not all
    for part in (gids[:8], gids[8:], gids[4:12], gids):
        got = cache.get_many(FONT, part, 40.0)
        assert cache.stats().bytes <= cache.max_bytes
        want = [ref[gids.index(g)] for g in part]
        assert all(np.array_equal(a.masks, b.masks) and (a.left, a.top) == (b.left, b.top) for a, b in zip(got, want))
    assert GlyphCache(max_bytes=0).get_many(FONT, gids[:2], 40.0)[1].masks.shape == ref[1].masks.shape


def test_lookup_is_arrays_and_get_many_views_of_them():
    cache = GlyphCache()
    gids = [FONT.glyph_id(c) for c in "glyph"]
    r = cache.lookup(FONT, np.array(gids), 21.0)
    assert r.off.dtype == np.int64 and r.off.shape == (5,) and not r.data.flags.writeable
    o = np.argsort(r.off)
    assert (r.off[o][1:] == (r.off + r.width * r.height)[o][:-1]).all()  # one batch, end to end
    for k, e in enumerate(cache.get_many(FONT, gids, 21.0)):
        assert np.array_equal(e.masks, r.glyph(k).masks) and e.masks.base is not None
        assert not e.masks.flags.writeable and (e.left, e.top, e.width, e.height) == (
            r.left[k],
            r.top[k],
            r.width[k],
            r.height[k],
        )
    with pytest.raises(ValueError, match="gid"):
        cache.lookup(FONT, [FONT.num_glyphs], 21.0)


def test_one_raster_per_key_and_keys_separate_sizes_and_samples():
    cache = GlyphCache()
    gid = FONT.glyph_id("e")
    cache.get_many(FONT, [gid, gid, gid], 16.0)
    assert cache.stats().entries == 1
    cache.get_many(FONT, [gid], 16.5)
    cache.get_many(FONT, [gid], 16.0, samples=64)
    assert cache.stats().entries == 3


def test_threads_render_identical_coverage():
    cache = GlyphCache()
    text = [(FONT, FONT.glyph_id(c), 3 + 9.3 * k, 20.6) for k, c in enumerate("Hamburgefonstiv")]
    ref = glyphs_coverage(text, 15.3, 150, 28, cache=GlyphCache())
    results, errors = [], []

    def work():
        try:
            for _ in range(20):
                results.append(glyphs_coverage(text, 15.3, 150, 28, cache=cache))
        except Exception as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=work) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors and len(results) == 160
    assert all(np.array_equal(r, ref) for r in results)


def test_bad_cache_budget():
    with pytest.raises(ValueError, match="max_bytes: got -1"):
        GlyphCache(max_bytes=-1)


class _CountingReader:
    """Delegates to a font's outline reader and counts the batches it reads."""

    def __init__(self, reader):
        self.reader, self.calls, self.glyphs = reader, 0, 0

    def read(self, gids, *args):
        self.calls += 1
        self.glyphs += len(gids)
        return self.reader.read(gids, *args)


def test_a_miss_batch_reads_outlines_once_and_a_new_size_only_rasterizes():
    from glyphmask.font import Font

    f = Font(FONT.path)
    counting = _CountingReader(f._reader)
    f._lazy["outline reader"] = counting
    gids = [f.glyph_id(c) for c in "Hamburgefonstiv"]
    cache = GlyphCache()
    first = cache.get_many(f, gids, 16.0)
    assert (counting.calls, counting.glyphs) == (1, len(set(gids)))  # one kernel call for the whole batch
    cache.get_many(f, gids, 23.5)
    cache.get_many(f, gids, 16.0, samples=64)
    assert counting.calls == 1  # outlines kept packed per font
    ref = GlyphCache().get_many(Font(FONT.path), gids, 16.0)
    assert all(np.array_equal(a.masks, b.masks) and (a.left, a.top) == (b.left, b.top) for a, b in zip(first, ref))


def test_glyph_cache_is_one_lru_cache_in_the_registry():
    from glyphmask.cache import default_cache
    from glyphmask.lru import all_caches

    lru = default_cache().lru  # created first: all_caches() lists the live caches
    assert any(c is lru for c in all_caches()) and lru.name == "glyphs"
    cache = GlyphCache(max_bytes=1 << 20)
    cache.get_many(FONT, [FONT.glyph_id("a")], 12.0)
    assert cache.lru.stats().bytes == cache.stats().bytes > 0


def _reference_rasters(font, gids, size, samples, stroke):
    """The per-glyph path the strike cache replaced: glyph_placement and one fill_packed (and sweep) per glyph."""
    from glyphmask.glyphstroke import STROKE_STEPS, stroke_grow, sweep_packed
    from glyphmask.raster import fill_packed

    s = size / font.units_per_em
    out = []
    for g in gids:
        bounds = font.glyph_bounds(g)
        left, top, w, h = glyph_placement(bounds, s)
        if stroke and bounds is not None:
            grow = stroke_grow(stroke)
            left, top, w, h = left - grow, top - grow, w + 2 * grow, h + 2 * grow
        pk = font.glyph_outlines([g])
        mats = np.array([[s, 0.0, 0.0, -s, -left, -top]])
        m = fill_packed(pk.verbs, pk.verb_off, pk.points, pk.point_off, [(w, h)], mats, samples=samples)[0]
        if stroke:
            m |= sweep_packed(
                pk.verbs, pk.verb_off, pk.points, pk.point_off, [(w, h)], mats, stroke / STROKE_STEPS, samples
            )[0]
        out.append((m, left, top))
    return out


_FONTS = {}


def _font(name):
    from glyphmask.font import Font, font_dir

    if name not in _FONTS:
        file, var = {"dejavu": ("DejaVuSans.ttf", None), "inter": ("InterVariable.ttf", {"wght": 650}),
                     "cantarell": ("Cantarell-Regular.otf", None)}[name]  # fmt: skip
        _FONTS[name] = Font(font_dir() / file, variations=var)
    return _FONTS[name]


@settings(max_examples=25, deadline=None)
@given(
    name=st.sampled_from(["dejavu", "inter", "cantarell"]),
    text=st.lists(st.sampled_from("Sphinx of black quartz, judge my vow!@&g 0"), min_size=1, max_size=30),
    cuts=st.lists(st.integers(0, 30), max_size=3),
    size=st.sampled_from([7.0, 12.0, 16.0, 23.5, 48.0]),
    samples=st.sampled_from([16, 64]),
    stroke=st.sampled_from([0, 0, 40, 96]),
    budget=st.sampled_from([None, 0, 60_000, 200_000]),
)
# Once failed in CI: the 'g' swept 186 rows down the stacked canvas had a disc centre that snapped one
# 1/256 px step away from where it snaps in its own frame (one sample of element [8, 3] off).
@example(
    name="inter", text=list("ic0xjoea yuo&m  jgabvqdoay"), cuts=[25], size=48.0, samples=64, stroke=96, budget=None
)
def test_strike_lookups_are_bit_identical_to_the_per_glyph_path(name, text, cuts, size, samples, stroke, budget):
    """Any split of a glyph sequence into look-ups (strikes grown, started over past a small bound, or never
    stored) answers every glyph exactly as the per-glyph raster it replaced."""
    font = _font(name)
    gids = [font.glyph_id(c) for c in text]
    ref = dict(zip(gids, _reference_rasters(font, gids, size, samples, stroke)))
    cache = GlyphCache(max_bytes=budget)
    bounds = sorted({0, len(gids), *(min(c, len(gids)) for c in cuts)})
    for a, b in zip(bounds, bounds[1:]):
        for k, e in enumerate(cache.get_many(font, gids[a:b], size, samples, stroke)):
            m, left, top = ref[gids[a + k]]
            assert (e.left, e.top, e.width, e.height) == (left, top, m.shape[1], m.shape[0])
            np.testing.assert_array_equal(e.masks, m)
        assert cache.stats().bytes <= cache.max_bytes
    again = cache.get_many(font, gids, size, samples, stroke)  # hits and misses mixed, in one call
    assert all(np.array_equal(e.masks, ref[g][0]) for e, g in zip(again, gids))


def test_a_glyph_too_big_for_a_mask_is_refused_before_anything_is_allocated():
    gid = FONT.glyph_id("W")
    cache = GlyphCache()
    with pytest.raises(ValueError, match="width"):
        cache.get_many(FONT, [FONT.glyph_id("a"), gid], 40_000.0)  # W is wider than 32768 px at this size
    assert cache.stats().bytes < 1 << 20 and len(cache) == 0
    assert cache.get_many(FONT, [gid], 40.0)[0].width > 2  # the strike is still usable

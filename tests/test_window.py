"""kernels/window.py: the shift-table window draw against the moved-samples twin, packing, instance rows.

The kernels are driven as glyphmask.text drives them; ``draw`` below is the one place that knows their
argument lists.
"""

import math
from fractions import Fraction

import numpy as np
import pytest

from glyphmask.cache import glyph_placement
from glyphmask.fonttables import by_font
from glyphmask.kernels.composite import shade_lut
from glyphmask.kernels.window import (
    COVERAGE,
    OVER,
    SHADE,
    instance_rows,
    pack_windows16,
    popcount64,
    window_kernel,
    window_tables16,
    window_tables64,
)
from glyphmask.samples import pattern
from naive import shade, window_counts


def random_image(rng, h, w, samples, density=0.5):
    """A cached mask image: random samples inside a one-pixel zero border (as the glyph cache stores them)."""
    p = pattern(samples)
    bits = rng.random((h, w, samples)) < density
    bits[0], bits[-1], bits[:, 0], bits[:, -1] = False, False, False, False
    weights = np.left_shift(np.ones(samples, np.uint64), np.arange(samples, dtype=np.uint64))
    return np.bitwise_or.reduce(np.where(bits, weights, np.uint64(0)), axis=2).astype(p.dtype)


def atlas(images, samples):
    """(data, off, mw, mh, tables): cached mask images packed end to end as the window kernel reads them."""
    p = pattern(samples)
    mw = np.array([m.shape[1] for m in images], np.int64)
    mh = np.array([m.shape[0] for m in images], np.int64)
    off = np.concatenate(([0], np.cumsum(mw * mh)[:-1])).astype(np.int64)
    flat = np.concatenate([m.reshape(-1) for m in images])
    if samples == 16:
        data = np.zeros(flat.size, np.uint64)
        pack_windows16(flat, off, mw, mh, data)
        return data, off, mw, mh, window_tables16(p.ht, p.vt)
    return flat.astype(np.uint64), off, mw, mh, window_tables64(p.ht, p.vt)


def draw(images, inst, W, H, samples, paint=None):
    """Coverage (H, W) float32 of instance rows (image index, x, y, h, v) over ``images``; with ``paint`` =
    (fg, bg) also the uint8 RGBA picture the one-pass painter writes (background filled first)."""
    data, off, mw, mh, tables = atlas(images, samples)
    inst = np.ascontiguousarray(inst, np.int64).reshape(-1, 5)
    cov = np.zeros((H, W), np.float32)
    if paint is None:
        variant, args, out = COVERAGE, (), None
    else:
        fg, bg = np.array(paint[0], np.float64), np.array(paint[1], np.float64)
        lut32 = np.ascontiguousarray(shade_lut(fg, bg, 1.0, False, samples).view(np.uint32)[:, 0])
        out = np.empty((H, W, 4), np.uint8)
        variant, args = SHADE, (True, fg, bg, 1.0, False, lut32, out, out.view(np.uint32).reshape(H, W))
    window_kernel(samples, variant)(data, off, mw, mh, inst, tables, cov, args)
    return cov if paint is None else (cov, out)


@pytest.mark.parametrize("samples", [16, 64])
def test_every_offset_moves_every_sample(samples):
    """All N x N (h, v) offsets (all 256 at 16 samples; every 1/64 px in x and in y at 64): coverage x N equals
    the samples of the image that land in each pixel once the image is moved by (h, v) / N."""
    rng = np.random.default_rng(samples)
    img = random_image(rng, 7, 9, samples)
    for h in range(samples):
        for v in range(16) if samples == 16 else (h, (h * 37 + 11) % 64):
            cov = draw([img], [(0, 3, 2, h, v)], 14, 12, samples)
            np.testing.assert_array_equal(
                np.rint(cov * samples).astype(np.int64),
                window_counts(img, 3, 2, h, v, 14, 12, samples),
                err_msg=f"h={h} v={v}",
            )
            assert np.array_equal(cov * samples, np.rint(cov * samples))  # n / N exactly


@pytest.mark.parametrize("samples", [16, 64])
def test_footprints_clipped_at_every_canvas_edge(samples):
    """Images hanging over each edge and corner, and wholly off the canvas, draw exactly their visible part."""
    rng = np.random.default_rng(7)
    img = random_image(rng, 8, 6, samples, density=0.8)
    W, H = 10, 9
    for x0 in (-6, -5, -3, 0, 4, 8, 9, 10, 12):
        for y0 in (-8, -7, -2, 0, 5, 8, 9, 11):
            h, v = (x0 * 5) % samples, (y0 * 11) % samples
            cov = draw([img], [(0, x0, y0, h, v)], W, H, samples)
            np.testing.assert_array_equal(
                np.rint(cov * samples).astype(np.int64),
                window_counts(img, x0, y0, h, v, W, H, samples),
                err_msg=f"{x0},{y0}",
            )


@pytest.mark.parametrize("samples", [16, 64])
def test_overlapping_instances_combine_as_source_over_in_order(samples):
    """Coverage of overlapping instances: a + b (1 - a) in float32, instance by instance."""
    rng = np.random.default_rng(3)
    images = [random_image(rng, 6, 7, samples), random_image(rng, 9, 5, samples, 0.7)]
    inst = [(0, 1, 1, 3, 9), (1, 2, 0, samples - 1, 0), (0, 2, 2, 0, samples // 2), (1, -1, 3, 5, 5)]
    W, H = 11, 10
    expect = np.zeros((H, W), np.float32)
    for g, x, y, h, v in inst:
        c = (window_counts(images[g], x, y, h, v, W, H, samples) / np.float32(samples)).astype(np.float32)
        expect = np.where(expect == 0, c, expect + c * (np.float32(1) - expect)).astype(np.float32)
    np.testing.assert_array_equal(draw(images, inst, W, H, samples), expect)


@pytest.mark.parametrize("samples", [16, 64])
def test_painting_while_drawing_equals_shading_the_coverage(samples):
    """The one-pass painter: untouched pixels are the background, a pixel one instance covers is the shading
    table's entry for its n / N, a blended pixel is shaded from its final coverage."""
    rng = np.random.default_rng(5)
    images = [random_image(rng, 6, 8, samples, 0.6)]
    fg, bg = (0.8, 0.1, 0.3, 0.9), (0.1, 0.9, 0.5, 1.0)
    inst = [(0, 0, 0, 5, 3), (0, 3, 1, 1, samples - 1), (0, 40, 40, 0, 0)]  # the last is off the canvas
    cov, out = draw(images, inst, 12, 9, samples, paint=(fg, bg))
    np.testing.assert_array_equal(cov, draw(images, inst, 12, 9, samples))
    lut = shade_lut(np.array(fg), np.array(bg), 1.0, False, samples)
    k = np.rint(cov * samples).astype(np.int64)
    exact = cov * samples == k
    np.testing.assert_array_equal(out[exact], lut[k[exact]])
    assert (~exact).sum() > 0 and (cov == 0).sum() > 0
    assert np.abs(out[~exact].astype(int) - shade(cov, fg, bg)[~exact].astype(int)).max() <= 1


def test_packed_words_hold_the_four_texels():
    """pack_windows16: word (s, u) = TL | TR << 16 | BL << 32 | BR << 48 of texels (s-1, u-1) .. (s, u), per image
    at its offset; and popcount(word & K[h * 16 + v]) is the window's sample count for every (h, v)."""
    rng = np.random.default_rng(11)
    images = [rng.integers(0, 1 << 16, (h, w)).astype(np.uint16) for h, w in ((3, 4), (5, 2), (2, 7))]
    mw = np.array([m.shape[1] for m in images], np.int64)
    mh = np.array([m.shape[0] for m in images], np.int64)
    off = np.concatenate(([0], np.cumsum(mw * mh)[:-1])).astype(np.int64)
    packed = np.zeros(int((mw * mh).sum()), np.uint64)
    pack_windows16(np.concatenate([m.reshape(-1) for m in images]), off, mw, mh, packed)
    p = pattern(16)
    table = window_tables16(p.ht, p.vt)
    assert table.shape == (256,) and table.dtype == np.uint64
    for g, m in enumerate(images):
        words = packed[off[g] : off[g] + m.size].reshape(m.shape)
        for s in range(1, m.shape[0]):
            for u in range(1, m.shape[1]):
                tl, tr, bl, br = (int(m[s - 1, u - 1]), int(m[s - 1, u]), int(m[s, u - 1]), int(m[s, u]))
                assert int(words[s, u]) == tl | tr << 16 | bl << 32 | br << 48
                block = np.zeros((3, 3), np.uint16)
                block[:2, :2] = m[s - 1 : s + 1, u - 1 : u + 1]
                for h in range(0, 16, 5):
                    for v in range(16):
                        # output pixel (1, 1) of the 2 x 2 block moved by (h, v) / 16 is this window
                        want = window_counts(block, 0, 0, h, v, 3, 3, 16)[1, 1]
                        assert int(popcount64(words[s, u] & table[h * 16 + v])) == want


def rows(fi, gids, xs, ys, dx, dy, N, boxes, slots, scales, W, H, left, top, grow=0.0):
    """instance_rows as text._prepare calls it (per-font tables gathered per glyph): (rows, need flags)."""
    fi, gids = np.asarray(fi, np.intp), np.asarray(gids, np.intp)
    inst = np.full((len(gids), 5), -99, np.int64)
    need = np.zeros(len(gids), np.bool_)
    m, flagged = instance_rows(
        *by_font(range(len(boxes)), fi, gids, boxes.__getitem__, slots.__getitem__),
        fi,
        np.asarray(scales, np.float64),
        np.asarray(xs, np.float64),
        np.asarray(ys, np.float64),
        float(dx),
        float(dy),
        N,
        W,
        H,
        np.asarray(left, np.int64),
        np.asarray(top, np.int64),
        inst,
        need,
        float(grow),
    )
    assert flagged == need.sum()
    return inst[:m], need


def split(value: float, N: int) -> tuple[int, int]:
    """A pen coordinate as (whole pixels, 1/N px) rounded half up, exactly."""
    q = math.floor(Fraction(value) * N + Fraction(1, 2))
    return q // N, q % N


@pytest.mark.parametrize("N", [16, 64])
def test_instance_rows_split_pens_round_half_up_and_carry(N):
    rng = np.random.default_rng(N)
    ties = [k / N + 1 / (2 * N) for k in range(-N, 2 * N)]  # exactly halfway: up
    carry = [3 - 1 / (4 * N), -1 / (3 * N), 2.0 - 2**-40]  # round up to the next whole pixel
    xs = np.array(ties + carry + list(rng.uniform(-3, 40, 200)))
    ys = np.array(list(rng.uniform(-3, 30, len(xs))))
    dx, dy = 50.125, 49.7  # all on the canvas
    boxes = (np.array([[0.0, -100.0, 100.0, 0.0]]),)  # a 1 x 1 px ink box at scale 0.01
    slots, left, top = (np.array([0], np.int32),), np.array([-2]), np.array([5])
    inst, need = rows(
        np.zeros(len(xs)), np.zeros(len(xs)), xs, ys, dx, dy, N, boxes, slots, [0.01], 10**6, 10**6, left, top
    )
    assert not need.any() and len(inst) == len(xs)
    for k in range(len(xs)):
        (ix, hx), (iy, vy) = split(xs[k] + dx, N), split(ys[k] + dy, N)
        assert inst[k].tolist() == [0, ix - 2, iy + 5, hx, vy], k


@pytest.mark.parametrize("N,grow", [(16, 0), (64, 0), (16, 3)])
def test_instance_rows_keep_every_glyph_that_reaches_the_canvas(N, grow):
    """No glyph whose drawn pixels (image rows and columns 1..size-1) touch the canvas is dropped; none a
    pixel and more away is kept. Images are glyph_placement's for the box and scale, grown by ``grow`` px on
    every side (stroked glyphs)."""
    rng = np.random.default_rng(N + 1)
    W, H = 30, 20
    n = 600
    x, y = np.sort(rng.uniform(-300, 900, (40, 2)), axis=1), np.sort(rng.uniform(-300, 900, (40, 2)), axis=1)
    boxes = (np.column_stack([x[:, 0], y[:, 0], x[:, 1], y[:, 1]]),)  # (xmin, ymin, xmax, ymax) font units
    scale = 0.02
    slots = (np.arange(40, dtype=np.int32),)
    left = np.array([glyph_placement(b, scale)[0] - grow for b in boxes[0]])
    top = np.array([glyph_placement(b, scale)[1] - grow for b in boxes[0]])
    gids = rng.integers(0, 40, n)
    xs, ys = rng.uniform(-30, W + 30, n), rng.uniform(-30, H + 30, n)
    inst, need = rows(np.zeros(n), gids, xs, ys, 0.0, 0.0, N, boxes, slots, [scale], W, H, left, top, grow)
    assert not need.any()
    kept = {(int(r[1]), int(r[2]), int(r[3]), int(r[4])) for r in inst}
    for k in range(n):
        (ix, hx), (iy, vy) = split(xs[k], N), split(ys[k], N)
        lf, tp, w, h = glyph_placement(boxes[0][gids[k]], scale)
        lf, tp, w, h = lf - grow, tp - grow, w + 2 * grow, h + 2 * grow
        x0, y0 = ix + lf, iy + tp
        touches = x0 + w - 1 > 0 and x0 + 1 < W and y0 + h - 1 > 0 and y0 + 1 < H
        far = x0 + w < -1 or x0 > W + 1 or y0 + h < -1 or y0 > H + 1
        if touches:
            assert (x0, y0, hx, vy) in kept, k
        if far:
            assert (x0, y0, hx, vy) not in kept, k
    assert 0 < len(inst) < n


def test_instance_rows_flag_what_is_not_there_yet():
    """A glyph with no box read (NaN) or no slot (-1, or a slot past the rows' left/top, appended by another
    thread) is flagged, not drawn; an empty glyph (inf box) is neither; a flagged glyph off the canvas only when
    its box is unknown."""
    nan, inf = np.nan, np.inf
    boxes = (
        np.array([[0, 0, 500, 700], [nan] * 4, [inf, inf, -inf, -inf], [0, 0, 500, 700], [0, 0, 500, 700]], np.float64),
    )
    slots = (np.array([0, 1, -1, -1, 3], np.int32),)
    gids = [0, 1, 2, 3, 4, 3, 1]
    xs = [2, 2, 2, 2, 2, 500, 500]  # the last two are far off the canvas
    inst, need = rows(np.zeros(7), gids, xs, [15] * 7, 0, 0, 16, boxes, slots, [0.02], 20, 20, [0, 0], [0, 0])
    assert need.tolist() == [False, True, False, True, True, False, True]
    assert inst[:, 0].tolist() == [0]


# -- the kernel variants (window_kernel's factory) --------------------------------------------------------


@pytest.mark.parametrize("samples", [16, 64])
@pytest.mark.parametrize("channels", [3, 4])
def test_over_variant_composites_the_final_coverage(samples, channels):
    """OVER draws the same coverage as COVERAGE and then composites it once, from the final coverage of each
    pixel (overlapping glyphs combine as a + b (1 - a) first), onto the uint8 target: the naive twin's pixels,
    bit for bit. Batches (one call per batch) composite only after the last."""
    from glyphmask.kernels.composite import decode_table
    from naive import over_color

    rng = np.random.default_rng(samples + channels)
    images = [random_image(rng, 6, 8, samples), random_image(rng, 9, 5, samples, 0.8)]
    inst = [(0, 2, 1, 3, 5), (1, 4, 2, 0, 0), (0, 5, 3, samples - 1, 1), (1, -2, -3, 7, 2), (0, 12, 9, 1, 1)]
    W, H = 16, 12
    cov = draw(images, inst, W, H, samples)
    target = rng.integers(0, 256, (H, W, channels), dtype=np.uint8)
    fg = (0.2, 0.7, 0.4, 0.8)
    expected = over_color(target, cov, fg)
    data, off, mw, mh, tables = atlas(images, samples)
    rows_ = np.array(inst, np.int64)
    kernel = window_kernel(samples, OVER)
    for batches in ((rows_,), (rows_[:2], rows_[2:4], rows_[4:])):
        got, c = target.copy(), np.zeros((H, W), np.float32)
        for k, part in enumerate(batches):
            kernel(
                data,
                off,
                mw,
                mh,
                part,
                tables,
                c,
                (k == len(batches) - 1, np.array(fg), 1.0, False, decode_table(False), got, 0, 0),
            )
        np.testing.assert_array_equal(c, cov)
        np.testing.assert_array_equal(got, expected)


def test_kernel_variants_are_built_once_and_cacheable():
    """One kernel per (samples, variant); its closure holds ints only, so numba's on-disk cache key (which
    pickles the closure) is the same in every process: a dispatcher or array in it would recompile the kernel
    on every run."""
    for samples in (16, 64):
        for variant in (COVERAGE, SHADE, OVER):
            k = window_kernel(samples, variant)
            assert window_kernel(samples, variant) is k
            assert all(type(c.cell_contents) is int for c in k.py_func.__closure__)
    with pytest.raises(ValueError, match="window_kernel: got samples=8"):
        window_kernel(8, SHADE)

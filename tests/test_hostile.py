"""Issue 25, hostile input: each case bounded in time and memory, answered (or refused naming the bound).

Library cases run in a fresh interpreter (``_bounded``): warmed first (kernels compiled or loaded, fonts read),
then the case alone, which must finish within CPU_S seconds of process CPU time (CPU, not wall time: the
machine is shared) and grow the process by at most MB megabytes of peak RSS over its RSS before the case
(the peak, VmHWM, reset through /proc/self/clear_refs before the case). The whole child is killed after WALL_S seconds (a hang fails, it does
not stall the suite). Service cases run against a real uvicorn server (tests/live_server.py).
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import hostile_fonts as hf
from glyphmask import draw_text, layout_text, render_text
from glyphmask.font import Font

ROOT = Path(__file__).resolve().parents[1]
CPU_S = 2.0
MB = 64
WALL_S = 120

_RUNNER = """
import json, sys, time
sys.path.insert(0, {tests!r})
import numpy as np
import hostile_fonts as hf
from glyphmask import render_text, draw_text, layout_text
from glyphmask.font import Font, emoji_font, default_font

def status(field):
    with open("/proc/self/status") as f:
        return next(int(ln.split()[1]) * 1024 for ln in f if ln.startswith(field + ":"))

{setup}
warm()
with open("/proc/self/clear_refs", "w") as f:
    f.write("5")  # resets the peak (VmHWM) to the RSS now: what follows is the case's own peak
before = status("VmRSS")
t0 = time.process_time()
result = case()
cpu = time.process_time() - t0
peak = status("VmHWM")
print("RESULT " + json.dumps({{"cpu": cpu, "growth": max(0, peak - before), "result": result}}))
"""


def _bounded(setup: str, cpu_s: float = CPU_S, mb: float = MB) -> object:
    """Run ``setup`` (defining warm() and case()) in a child; assert the case's CPU time and memory growth."""
    code = _RUNNER.format(tests=str(Path(__file__).parent), setup=textwrap.dedent(setup))
    r = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=WALL_S, env=_env()
    )
    assert r.returncode == 0, r.stderr[-3000:]
    line = next(ln for ln in r.stdout.splitlines() if ln.startswith("RESULT "))
    out = json.loads(line[7:])
    assert out["cpu"] < cpu_s, f"case took {out['cpu']:.2f} s of CPU (bound {cpu_s} s)"
    assert out["growth"] < mb * 2**20, f"case grew the process by {out['growth'] / 2**20:.0f} MB (bound {mb} MB)"
    return out["result"]


def _env() -> dict:
    import os

    return dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])))


# -- 1. colour glyphs: clipped to the canvas and the target before painting ------------------------------


def test_emoji_far_larger_than_the_canvas_are_painted_only_where_they_reach_it():
    """80 distinct emoji at 850 px onto a 1x1 image (30.7 s before): only the canvas pixel is painted."""
    res = _bounded(
        """
        E = [chr(c) for c in range(0x1F600, 0x1F650)]
        def warm():
            render_text(E[0] + E[1], size=20, font=emoji_font())
        def case():
            img = render_text("".join(E), size=850, font=emoji_font(), width=1, height=1)
            return img.array.shape
        """
    )
    assert res == [1, 1, 4]


def test_draw_text_of_emoji_into_a_small_target_is_painted_only_inside_it():
    """draw_text of 40 emoji at 850 px into a 4x4 target (18.7 s before)."""
    res = _bounded(
        """
        E = [chr(c) for c in range(0x1F600, 0x1F628)]
        def warm():
            draw_text(np.zeros((4, 4, 4), np.uint8), (0, 0), E[0], size=20, font=emoji_font())
        def case():
            im = np.zeros((4, 4, 4), np.uint8)
            draw_text(im, (-400, -500), "".join(E), size=850, font=emoji_font())
            return int(im[..., 3].max())
        """
    )
    assert res == 255  # the middle of the first emoji reaches the target: drawn, in colour


def test_clipped_colour_glyph_matches_the_whole_one_where_it_reaches_the_canvas():
    """A window of a colour glyph's raster is that part of the whole raster (COLR and bitmap)."""
    from glyphmask.font import emoji_font
    from glyphmask.paint import paint_glyph

    f = emoji_font()
    g = f.glyph_id("😀")
    whole = paint_glyph(f, g, 40.0, dx=0.25, dy=0.5)
    part = paint_glyph(f, g, 40.0, dx=0.25, dy=0.5, window=(10, -30, 17, -21))
    assert (part.left, part.top, part.rgba.shape[:2]) == (10, -30, (9, 7))
    r0, c0 = part.top - whole.top, part.left - whole.left
    assert np.array_equal(part.rgba, whole.rgba[r0 : r0 + 9, c0 : c0 + 7])
    cb = Font(hf.DATA / "cbdt.ttf")
    g = cb.glyph_id("😀")
    whole = paint_glyph(cb, g, 40.0, dx=0.25)
    part = paint_glyph(cb, g, 40.0, dx=0.25, window=(5, -30, 20, -10))
    r0, c0 = part.top - whole.top, part.left - whole.left
    ref = whole.rgba[r0 : r0 + part.rgba.shape[0], c0 : c0 + part.rgba.shape[1]].astype(int)
    assert np.abs(part.rgba.astype(int) - ref).max() <= 1  # the same resampling (float box offsets differ)


# -- 3. COLR v1 ColorLines: read once per glyph, bounded in stops ---------------------------------------


def test_colorline_over_the_stop_bound_is_refused_naming_the_glyph_and_the_bound():
    """255 layers sharing one 65,535-stop ColorLine (a 395 KB font; 134 s and 5 GB before)."""
    res = _bounded(
        """
        data = hf.colorline_font(255, 65535)
        def warm():
            render_text("x", size=20)
        def case():
            f = Font(data)
            lay = layout_text("A", f, 100)
            img = render_text("A", f, 100)
            return [u.reason for u in lay.undrawable], [u.outline for u in lay.undrawable], img.array.shape
        """,
        mb=32,
    )
    reasons, outline, shape = res
    assert len(reasons) == 1 and outline == [True]
    assert "65535 colour stops" in reasons[0] and "COLOR_MAX_STOPS" in reasons[0] and "'A'" in reasons[0]


def test_shared_colorline_is_read_once_and_counted_per_reference():
    from glyphmask.colorglyphs import color_glyph

    f = Font(hf.colorline_font(8, 1000))
    cg = color_glyph(f, f.glyph_id("A"))
    stops = {id(node[2][1]) for node in cg.paint[1]}  # ("glyph", gid, ("linear", stops, ...)) per layer
    assert len(stops) == 1  # one tuple of stops for the 8 gradients
    assert cg.stops == 8 * 1000 and cg.held_stops == 1000
    assert cg.work == cg.paints + 8000


# -- 4. bitmap padding bounded before allocation ------------------------------------------------------


def test_sbix_strike_of_ppem_65535_is_resampled_within_bounds():
    """An 864-byte sbix font, ppem 65535 (68 GB at size 1 and 1.19 GB at size 8 before)."""
    res = _bounded(
        """
        data = hf.sbix_font(65535)
        def warm():
            render_text("x", size=20)
        def case():
            f = Font(data)
            out = []
            for size in (1, 8, 200):
                img = render_text("A", f, size)
                out.append([img.array.shape[:2], len(layout_text("A", f, size).undrawable)])
            return out
        """
    )
    assert all(n == 0 for _, n in res)  # drawn in colour: a 4x4 PNG at ppem 65535 is a speck at any size


def test_cbdt_png_of_a_million_by_one_is_refused_before_padding():
    """A CBDT glyph whose PNG is 1048576x1 (2.28 GB and 10.2 s for a 1x4113 image before)."""
    res = _bounded(
        """
        data = hf.cbdt_font(hf.png(1048576, 1))
        def warm():
            render_text("x", size=20)
        def case():
            f = Font(data)
            lay = layout_text("\\U0001F600", f, 8)
            img = render_text("\\U0001F600", f, 8, width=1, height=4113)
            return [u.reason for u in lay.undrawable], img.array.shape[:2]
        """
    )
    reasons, shape = res
    assert shape == [4113, 1]
    assert len(reasons) == 1 and "COLOR_MAX_BITMAP_PIXELS" in reasons[0] and "1048576x1" in reasons[0]


def test_bitmap_far_larger_than_its_size_is_reduced_first():
    """A 1024x1024 strike at ppem 1024 drawn at 4 px: reduced by an integer factor before the Lanczos step."""
    from glyphmask.paint import paint_glyph

    f = Font(hf.sbix_font(1024, hf.png(1024, 1024)))
    r = paint_glyph(f, f.glyph_id("A"), 4.0)
    assert r.rgba.shape[:2] in ((4, 4), (5, 5))
    assert r.rgba[1:3, 1:3, 3].min() == 255 and r.rgba[1:3, 1:3, 0].min() == 255  # opaque red inside


# -- 5. ppem 0 in a bitmap strike ---------------------------------------------------------------------


def test_bitmap_strike_of_ppem_0_is_a_font_error_and_the_glyph_is_drawn_from_its_outline():
    f = Font(hf.sbix_font(0))
    lay = layout_text("A", f, 40)
    (u,) = lay.undrawable
    assert "ppem 0" in u.reason and u.outline and u.gid == f.glyph_id("A")
    img = render_text("A", f, 40, color="#000", background="#fff").array
    assert (img[..., 0] < 50).sum() > 500  # the square outline, in the text colour
    from glyphmask.colorglyphs import ColorGlyphError, color_glyph

    with pytest.raises(ColorGlyphError, match="ppem 0"):
        color_glyph(f, f.glyph_id("A"), size=40)


# -- 9. a corrupt bitmap: listed and drawn from its outline (the README's promise) ---------------------


def test_corrupt_png_is_listed_in_undrawable_and_drawn_from_its_outline():
    f = Font(hf.sbix_font(20, hf.corrupt_png()))
    lay = layout_text("A", f, 40)
    (u,) = lay.undrawable
    assert "PNG does not decode" in u.reason and u.outline
    img = render_text("A", f, 40, color="#000", background="#fff").array
    assert (img[..., 0] < 50).sum() > 500


# -- 8. draw_text's xy: two finite numbers ------------------------------------------------------------


@pytest.mark.parametrize(
    "xy, said",
    [
        ((10**400, 0), r"xy: got \(1000"),
        ({1, 2}, r"xy: got \{1, 2\}"),
        ((v for v in (1, 2)), r"xy: got <generator"),
        (b"12", r"xy: got b'12'"),
        ("12", r"xy: got '12'"),
        ((True, 0), r"xy: got \(True, 0\)"),
        ((1, 2, 3), r"xy: got \(1, 2, 3\)"),
        (np.zeros((2, 2)), r"xy: got an array of shape \(2, 2\)"),
        (np.array([1.0, np.nan]), r"xy: got array\(\[ 1., nan\]\)"),
    ],
)
def test_draw_text_xy_must_be_two_finite_numbers(xy, said):
    im = np.zeros((8, 8, 4), np.uint8)
    with pytest.raises(ValueError, match=said + r".*expected \(x, y\) in px: two finite numbers"):
        draw_text(im, xy, "a", size=8)
    assert not im.any()


@pytest.mark.parametrize("origin", [b"12", "12", {1, 2}, (1, 2, 3), np.zeros((2, 2))])
def test_render_text_origin_is_two_numbers_not_a_string_or_set(origin):
    with pytest.raises(ValueError, match=r"origin: got .*expected None or \(x, y\) in px"):
        render_text("a", size=8, origin=origin)


def test_draw_text_xy_accepts_numbers_of_any_kind():
    for xy in ((1, 0), [1.5, 0], np.array([1.0, 0.0]), (np.float32(1), np.int64(0))):
        im = np.zeros((8, 8, 4), np.uint8)
        draw_text(im, xy, "a", size=8)
        assert im[..., 3].any()

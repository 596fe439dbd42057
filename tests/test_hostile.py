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
WALL_S = 600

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
    from glyphmask.colorfont import paint_glyph
    from glyphmask.font import emoji_font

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


# -- 2. stacked distinct glyphs: rasters bounded by what reaches the canvas ---------------------------


def test_stacked_distinct_glyphs_are_rasterized_only_where_they_reach_the_canvas():
    """150 distinct glyphs at 1024 px, 64 samples, stacked by line_height onto a 1x1 image, every one of them
    over its pixel (2.8 s of CPU and 1,456 MB of growth before: each rasterized whole, 8 MB apiece)."""
    res = _bounded(
        """
        f = default_font()
        cps = [c for c in range(0x21, 0x4FF) if f.glyph_id(c) and chr(c).isalnum()][:150]
        kw = dict(size=1024, samples=64, width=1, height=1, line_height=0.0001, anchor="ls", origin=(-100.0, 300.0))
        def warm():
            render_text("a\\nb", **dict(kw, size=30))
            render_text("a\\nb", **kw)
        def case():
            return render_text("\\n".join(map(chr, cps)), **kw).array[0, 0].tolist()
        """,
        mb=16,
    )
    assert res == [0, 0, 0, 255]  # inside the ink of some of them: drawn


@pytest.mark.parametrize("samples, stroke_width", [(16, 0.0), (64, 0.0), (16, 3.0), (64, 7.5)])
def test_glyphs_cut_to_the_canvas_draw_what_the_whole_rasters_draw(monkeypatch, samples, stroke_width):
    """Bit for bit: glyphs far larger than the canvas, cut to it, against the same draws from whole rasters."""
    from glyphmask import config
    from glyphmask.text import clear_text_caches

    kw = dict(size=300.0, samples=samples, stroke_width=stroke_width, stroke_color="#c00", letter_spacing=-120.0)
    draws = []
    for bound in (config.TEXT_CROP_PIXELS, 1 << 62):  # cut, then whole
        monkeypatch.setattr(config, "TEXT_CROP_PIXELS", bound)
        clear_text_caches()
        imgs = [
            render_text("AWg@Q", width=w, height=h, origin=o, **kw).array
            for w, h, o in ((17, 23, (-151.3, 120.7)), (1, 1, (-40.0, 200.0)), (60, 9, (-10.5, 5.25)))
        ]
        target = np.full((31, 29, 4), 200, np.uint8)
        imgs.append(draw_text(target, (-90.4, -60.6), "g@W", **kw))
        draws.append(imgs)
    for cut, whole in zip(*draws):
        assert np.array_equal(cut, whole)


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
    from glyphmask.colorfont import color_glyph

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
    from glyphmask.colorfont import paint_glyph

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
    from glyphmask.colorfont import ColorGlyphError, color_glyph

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


# -- 6. the colour classification: kept with its layout, so bounded by the layout cache --------------------


def test_colour_classification_is_bounded_by_the_layout_cache():
    """300 texts of 10,000 characters (169 MB of a separate classify cache and +164 MB of RSS once, each entry
    keeping its Layout alive after the layout cache had evicted it): now each answer lives in its layout."""
    res = _bounded(
        """
        import random
        from glyphmask.layout import layout_cache_info
        rng = random.Random(1)
        words = ["".join(rng.choice("abcdefghijklmnopqrstuvwxyz") for _ in range(rng.randint(2, 9))) for _ in range(500)]
        def text(k):
            r, s = random.Random(k), ""
            while len(s) < 10000:
                s += r.choice(words) + " "
            return s[:10000]
        def warm():
            layout_text(text(-1), size=8).undrawable
        def case():
            for k in range(300):
                layout_text(text(k), size=8).undrawable
            st = layout_cache_info()
            return st["entries"], st["bytes"], st["max_bytes"]
        """,
        mb=40,
    )
    entries, nbytes, bound = res
    assert entries > 0 and nbytes <= bound


def test_colour_classification_is_asked_once_and_goes_with_its_layout():
    import gc
    import weakref

    from glyphmask import lru
    from glyphmask.font import emoji_font

    lay = layout_text("a\U0001f600b", size=20, fallback=(emoji_font(),))
    mask, undrawable = lay.colour_glyphs()
    assert mask.tolist() == [False, True, False] and undrawable == ()
    assert lay.colour_glyphs() is lay.colour_glyphs(0)  # classified once, kept with the layout
    assert lay.nbytes >= lay.glyphs.nbytes + mask.nbytes  # counted where the layout cache sizes it
    ref = weakref.ref(lay)
    for c in lru.all_caches():
        c.clear()
    del lay, mask
    gc.collect()
    assert ref() is None  # nothing else holds the layout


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


# -- service cases: a real uvicorn server serving the hostile fonts -----------------------------------------

_SERVED = {
    "GMHostilePpem0": lambda: hf.sbix_font(0, family="GM Hostile ppem0"),  # case 5: its first strike has ppem 0
    "GMHostilePng": lambda: hf.sbix_font(20, hf.corrupt_png(), family="GM Hostile png"),  # case 9
    "GMHostileGlyf": lambda: hf.corrupt_glyf_font(),  # case 9: a damaged outline (a FontError when drawn)
}


@pytest.fixture(scope="module")
def hostile_server(tmp_path_factory):
    """(base URL, server pid): `glyphmask serve` of DejaVuSans, Noto Color Emoji and the hostile fonts."""
    import shutil

    from live_server import running_server

    pytest.importorskip("uvicorn", reason="the service extra is not installed")
    folder = tmp_path_factory.mktemp("hostile-fonts")
    for name in ("DejaVuSans.ttf", "NotoColorEmoji.woff2"):
        shutil.copy(ROOT / "glyphmask" / "fonts" / name, folder / name)
    for stem, make in _SERVED.items():
        (folder / f"{stem}.ttf").write_bytes(make())
    with running_server(env={"GLYPHMASK_FONTS": str(folder)}, start_timeout=600) as (port, proc):
        yield f"http://127.0.0.1:{port}", proc.pid, str(folder)


def _call(url: str, method: str = "GET", body: dict | None = None, timeout: float = 60) -> tuple[int, dict, bytes]:
    import urllib.error
    import urllib.request

    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(url, data=data, method=method, headers={"content-type": "application/json"})
    try:
        with urllib.request.urlopen(req, timeout=timeout) as r:
            return r.status, {k.lower(): v for k, v in r.headers.items()}, r.read()
    except urllib.error.HTTPError as e:
        return e.code, {k.lower(): v for k, v in e.headers.items()}, e.read()


def _text_url(base: str, **q) -> str:
    import urllib.parse

    return f"{base}/v1/text?" + urllib.parse.urlencode(q)


def _cpu_s(pid: int) -> float:
    """User + system CPU seconds of process ``pid`` (all its threads)."""
    import os

    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _served_case(pid: int, fn) -> tuple[object, float, int]:
    """(fn(), server CPU seconds it took, the server's peak RSS growth in bytes over its RSS before)."""
    with open(f"/proc/{pid}/clear_refs", "w") as f:
        f.write("5")  # the peak (VmHWM) back to the RSS now
    status = Path(f"/proc/{pid}/status")

    def read(field):
        return next(int(ln.split()[1]) * 1024 for ln in status.read_text().splitlines() if ln.startswith(field + ":"))

    before, cpu = read("VmRSS"), _cpu_s(pid)
    out = fn()
    return out, _cpu_s(pid) - cpu, max(0, read("VmHWM") - before)


def _running(base: str) -> float:
    _, _, body = _call(f"{base}/metrics")
    line = next(ln for ln in body.decode().splitlines() if ln.startswith("glyphmask_renders_running"))
    return float(line.split()[-1])


def test_served_emoji_far_larger_than_the_canvas_are_answered_and_free_the_render_threads(hostile_server):
    """Case 1 served: two concurrent GETs of 150 emoji at 850 px on a 1x1 image (503 after 5 s, and both
    render threads busy for over 30 s, before)."""
    from concurrent.futures import ThreadPoolExecutor

    base, pid, _ = hostile_server
    emoji = "".join(chr(c) for c in [*range(0x1F600, 0x1F650), *range(0x1F330, 0x1F376)])  # 150
    urls = [
        _text_url(base, text=emoji[k:] + emoji[:k], font="NotoColorEmoji", size=850, width=1, height=1) for k in (0, 1)
    ]
    _call(_text_url(base, text="\U0001f600", font="NotoColorEmoji", size=20))  # the emoji font's tables read
    with ThreadPoolExecutor(2) as ex:
        answers, cpu, growth = _served_case(pid, lambda: list(ex.map(_call, urls)))
    assert [a[0] for a in answers] == [200, 200]
    assert cpu < 2 * CPU_S and growth < MB * 2**20, (cpu, growth / 2**20)
    assert _running(base) == 0  # nothing still painting after its answer
    assert _call(_text_url(base, text="next", size=12), timeout=5)[0] == 200


def test_served_stacked_distinct_glyphs_stay_within_a_few_megabytes(hostile_server):
    """Case 2 served: a 1 KB POST, 150 distinct DejaVu glyphs at 1024 px and 64 samples stacked onto 1x1
    (2.1 s and 291 MB to 1,474 MB of RSS before)."""
    from glyphmask.font import default_font

    base, pid, _ = hostile_server
    f = default_font()
    text = "\n".join(chr(c) for c in range(0x21, 0x4FF) if f.glyph_id(c) and chr(c).isalnum())[: 2 * 150 - 1]
    body = dict(text=text, size=1024, samples=64, width=1, height=1, line_height=0.0001, anchor="ls", x=-100, y=300)
    assert _call(f"{base}/v1/text", "POST", dict(body, text="a\nb"))[0] == 200  # its kernels compiled or loaded
    (status, _, _), cpu, growth = _served_case(pid, lambda: _call(f"{base}/v1/text", "POST", body))
    assert status == 200
    assert cpu < CPU_S and growth < 16 * 2**20, (cpu, growth / 2**20)


def test_served_ppem_0_font_is_warmed_and_drawn_from_its_outline(hostile_server):
    """Case 5 served: the server started (its warm-up read the ppem-0 font) and draws the glyph's outline."""
    base, _, _ = hostile_server
    status, headers, body = _call(_text_url(base, text="A", font="GMHostilePpem0", size=40, color="#000"))
    assert status == 200 and headers["content-type"] == "image/png" and body[:4] == b"\x89PNG"


def test_served_font_faults_are_the_servers_and_name_no_path(hostile_server):
    """Case 9: a damaged served font answers 503 font_error without the file's path (422 invalid_field with
    the path before); a corrupt bitmap is drawn from its outline (200); HEAD answers what GET answers."""
    base, _, folder = hostile_server
    url = _text_url(base, text="A", font="GMHostileGlyf", size=40)
    status, headers, body = _call(url)
    err = json.loads(body)
    assert status == 503 and err["error"] == "font_error", body
    assert folder not in err["detail"] and "/" not in err["detail"]
    head = _call(url, "HEAD")
    assert head[0] == 503 and head[2] == b"" and head[1]["content-type"] == headers["content-type"]
    assert _call(_text_url(base, text="A", font="GMHostilePng", size=40))[0] == 200
    too_wide = _text_url(base, text="W" * 40, size=1024)  # 422 only once laid out: wider than max_side
    get, head = _call(too_wide), _call(too_wide, "HEAD")
    assert get[0] == head[0] == 422 and head[2] == b""
    assert json.loads(get[2])["error"] == "invalid_field"

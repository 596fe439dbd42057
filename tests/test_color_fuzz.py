"""Issue 25.4: random colour tables (fontTools-built COLR v1 paint graphs, CPAL, sbix and CBDT strikes; see
hostile_fonts.fuzz_colr_font and fuzz_bitmap_font) get a bounded answer, from the library and from a real server.

Fixed seeds, so every run draws the same fonts (a failure names its seed; ``hostile_fonts.fuzz_*_font(
random.Random(seed))`` rebuilds it). Library: layout, render and draw of every fuzzed glyph within CPU_S seconds
of CPU and MB megabytes of peak RSS growth per case (the peak reset through /proc/self/clear_refs), and no
exception: a colour glyph glyphmask cannot draw is listed in ``Layout.undrawable`` and drawn from its outline
(docs/colour-fonts.md); ``color_glyph`` raises ColorGlyphError for it and nothing else. Server: every answer
a PNG or a JSON error of the documented kinds, never a 500, within the same bounds of server CPU and memory.
"""

from __future__ import annotations

import json
import random
import time
from pathlib import Path

import numpy as np
import pytest

import hostile_fonts as hf
from glyphmask import draw_text, layout_text, render_text
from glyphmask.font import Font, FontError

ROOT = Path(__file__).resolve().parents[1]
CPU_S = 2.0
MB = 64
SEEDS = range(12)
SIZES = (1, 7.5, 33.3, 200, 850)
CANVASES = ((1, 1), (64, 64), (300, 40))


def _status(field: str, pid: str = "self") -> int:
    with open(f"/proc/{pid}/status") as f:
        return next(int(ln.split()[1]) * 1024 for ln in f if ln.startswith(field + ":"))


def _bounded(fn, pid: str = "self", cpu=time.process_time):
    """(fn(), CPU seconds, peak RSS growth in bytes) of process ``pid`` (its peak reset first)."""
    with open(f"/proc/{pid}/clear_refs", "w") as f:
        f.write("5")
    before, t0 = _status("VmRSS", pid), cpu()
    out = fn()
    return out, cpu() - t0, max(0, _status("VmHWM", pid) - before)


def _fonts(seed: int) -> list[tuple[str, bytes]]:
    return [
        ("colr", hf.fuzz_colr_font(random.Random(seed))),
        ("bitmap", hf.fuzz_bitmap_font(random.Random(1000 + seed))),
    ]


@pytest.fixture(scope="module")
def warm():
    """Kernels compiled or loaded and the paint code imported, before anything is measured."""
    for name in ("colr1.ttf", "sbix.ttf", "cbdt.ttf"):
        f = Font(hf.DATA / name)
        text = "".join(chr(c) for c in sorted(f.cmap)[:12])
        render_text(text, f, 40, width=64, height=64)
        draw_text(np.zeros((16, 16, 4), np.uint8), (2, 12), text, f, 12)


def _case(font: Font, size: float, canvas: tuple[int, int], rng: random.Random) -> dict:
    from glyphmask.colorfont import ColorGlyphError, color_glyph

    text = "".join(rng.sample(hf.FUZZ_CHARS, len(hf.FUZZ_CHARS))) + " " + hf.FUZZ_CHARS
    lay = layout_text(text, font, size, fallback=None)
    img = render_text(text, font, size, width=canvas[0], height=canvas[1], fallback=None)
    assert (img.width, img.height) == canvas
    target = np.zeros((16, 16, 4), np.uint8)
    draw_text(target, (rng.uniform(-50, 20), rng.uniform(-50, 40)), text, font, size, fallback=None)
    gids = {font.glyph_id(c) for c in hf.FUZZ_CHARS}
    listed = {u.gid for u in lay.undrawable}
    assert listed <= gids, (listed, gids)
    for g in sorted(gids):
        try:
            color_glyph(font, g, size=size)
        except ColorGlyphError:
            assert g in listed, g  # refused by the API: listed on the layout (and drawn from its outline)
    return {"undrawable": len(listed)}


def _measured(data: bytes, size: float, canvas: tuple[int, int], seed: int):
    """_bounded(_case) of a fresh Font of ``data``; measured again, every cache cleared, where numba compiled
    a kernel meanwhile (a first use on a cold kernel cache: seconds of CPU and LLVM's memory, not the case's)."""
    from numba.core import event

    from glyphmask.lru import all_caches

    while True:
        font = Font(data)
        with event.install_timer("numba:compile", lambda _s: None) as compiled:
            got = _bounded(lambda: _case(font, size, canvas, random.Random(seed)))  # noqa: B023 (called here)
        if not compiled.done:
            return got
        for c in all_caches():
            c.clear()


@pytest.mark.parametrize("seed", SEEDS)
def test_random_colour_tables_get_a_bounded_answer_from_the_library(seed, warm):
    rng = random.Random(seed)
    for kind, data in _fonts(seed):
        try:
            Font(data)
        except FontError:
            continue  # a font that does not open is refused as a whole (documented)
        size, canvas = rng.choice(SIZES), rng.choice(CANVASES)
        out, cpu, growth = _measured(data, size, canvas, seed)
        what = f"seed {seed}, {kind} font, size {size}, canvas {canvas}: {out}"
        assert cpu < CPU_S, f"{what}: {cpu:.2f} s of CPU (bound {CPU_S} s)"
        assert growth < MB * 2**20, f"{what}: {growth / 2**20:.0f} MB of peak RSS growth (bound {MB} MB)"


# -- the same fonts served -------------------------------------------------------------------------------------


def _family(kind: str, seed: int) -> str:
    return f"GMFuzz{kind.capitalize()}{seed}"


@pytest.fixture(scope="module")
def fuzz_server(tmp_path_factory):
    """(base URL, server pid, the families served): `glyphmask serve` of DejaVu Sans and the fuzzed fonts."""
    import shutil

    from live_server import running_server

    pytest.importorskip("uvicorn", reason="the service extra is not installed")
    folder = tmp_path_factory.mktemp("fuzz-fonts")
    shutil.copy(ROOT / "glyphmask" / "fonts" / "DejaVuSans.ttf", folder / "DejaVuSans.ttf")
    served = []
    for seed in SEEDS:
        for kind, data in _fonts(seed):
            (folder / f"{_family(kind, seed)}.ttf").write_bytes(data)
            served.append(_family(kind, seed))
    with running_server(env={"GLYPHMASK_FONTS": str(folder)}, start_timeout=600) as (port, proc):
        yield f"http://127.0.0.1:{port}", proc.pid, served


def _get(url: str, timeout: float = 60) -> tuple[int, bytes]:
    import urllib.error
    import urllib.request

    try:
        with urllib.request.urlopen(url, timeout=timeout) as r:
            return r.status, r.read()
    except urllib.error.HTTPError as e:
        return e.code, e.read()


def _server_cpu(pid: int) -> float:
    import os

    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def test_random_colour_tables_get_a_bounded_answer_from_the_server(fuzz_server):
    """Each fuzzed font served: a PNG (200), or a JSON error of the documented kinds (404 for a font the
    server skipped as unreadable, 422 naming a field or bound, 503 font_error): never a 500, each request
    within CPU_S seconds of server CPU and MB megabytes of server peak RSS growth."""
    import urllib.parse

    base, pid, served = fuzz_server
    assert _get(f"{base}/v1/text?text=warm&size=12")[0] == 200
    rng = random.Random(25)
    answers = {}
    for family in served:
        q = dict(text=hf.FUZZ_CHARS, font=family, size=rng.choice(SIZES), palette=rng.choice((0, 1, 2)))
        q["width"], q["height"] = rng.choice(CANVASES)
        url = f"{base}/v1/text?" + urllib.parse.urlencode(q)
        (status, body), cpu, growth = _bounded(lambda: _get(url), str(pid), lambda: _server_cpu(pid))  # noqa: B023
        what = f"{family} {q}: {status} {body[:200]!r}"
        assert status in (200, 404, 422, 503), what
        if status == 200:
            assert body[:8] == b"\x89PNG\r\n\x1a\n", what
        else:
            assert json.loads(body)["error"] in ("unknown_font", "invalid_field", "font_error"), what
        assert cpu < CPU_S, f"{what}: {cpu:.2f} s of server CPU (bound {CPU_S} s)"
        assert growth < MB * 2**20, f"{what}: {growth / 2**20:.0f} MB of server peak RSS growth (bound {MB} MB)"
        answers[status] = answers.get(status, 0) + 1
    assert answers.get(200, 0) >= len(served) // 2, answers  # most draw (undrawable glyphs from their outlines)

"""Golden images: every committed case against its tiny-skia reference, the references against resvg-py,
and the golden tool itself (update refusal, report, commands) on a scratch folder."""

import argparse
import json
import os
import shutil

import numpy as np
import pytest

from glyphmask import golden

CASES = golden.discover()


def test_suite_is_complete():
    topics = {c.topic for c in CASES}
    assert topics == {"text", "glyphs", "triangles", "lines", "paths", "clipping", "color", "shapes"}
    assert len(CASES) >= 120
    with open(os.path.join(golden.default_root(), "manifest.json"), encoding="utf-8") as f:
        man = json.load(f)
    assert set(man["cases"]) == {c.id for c in CASES}
    assert man["tiny_skia"] and man["resvg_py"]
    for c in CASES:  # every case's files are the ones the manifest hashed (update was run after edits)
        assert man["cases"][c.id] == golden.case_hash(c), f"{c.id}: files changed since 'glyphmask golden update'"


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_golden_case(case):
    r = golden.check_case(case)
    assert r.passed, (
        f"{case.id}: {'; '.join(r.problems)} (max diff {r.max_diff:.0f}, glyphmask error "
        f"{r.err_glyphmask}, tiny-skia error {r.err_tiny_skia})"
    )


def test_references_are_what_resvg_renders_from_their_svg():
    """Every reference is reproducible from the committed files alone: its SVG (what Scene.to_svg() writes
    today) through resvg-py with exactly the bundled fonts (the case's own chain first), pixel for pixel."""
    pytest.importorskip("resvg_py")
    changed = []
    for c in CASES:
        scene, _ = golden.load_case(c)
        with open(c.file("svg"), encoding="utf-8") as f:
            svg = f.read()
        assert svg == scene.to_svg() + "\n", f"{c.id}: committed SVG is stale"
        new = golden.decode_png(golden.render_reference(svg, golden.reference_fonts(scene.font_files())))
        with open(c.file("png"), "rb") as f:
            old = golden.decode_png(f.read())
        if old.shape != new.shape or not np.array_equal(old, new):
            changed.append(c.id)
    assert not changed, f"resvg-py renders these references differently from their SVG: {changed}"


def test_every_character_of_a_case_is_in_the_fonts_its_svg_names():
    """resvg takes a character the SVG's fonts lack from the first font of its database that has it: a case
    whose chain (font, then fallback) lacks a character would depend on what else resvg is given."""
    from glyphmask.golden.cases import TextCase
    from glyphmask.scene import TextItem
    from glyphmask.shaping import shape

    n = 0
    for c in CASES:
        scene, _ = golden.load_case(c)
        if isinstance(scene, TextCase):
            assert shape(scene.text, scene.font).missing == (), c.id
            n += 1
            continue
        for it in scene.items:
            if isinstance(it, TextItem):
                assert it.layout().missing == (), (c.id, it.text)
                svg = scene.to_svg()
                assert all(f.family in svg for f in it.svg_fonts()), c.id  # the named chain, or the fonts used
                n += 1
    assert n >= 50


def test_regenerating_the_cases_gives_the_committed_files(tmp_path):
    """golden-cases/make_cases.py writes, from the project's files alone, exactly the committed case JSON
    (bit for bit, the same set of cases); the SVG and PNG follow from it (the test above)."""
    import importlib.util

    path = os.path.join(golden.default_root(), "make_cases.py")
    spec = importlib.util.spec_from_file_location("make_cases", path)
    make_cases = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(make_cases)
    ids = make_cases.build_cases(str(tmp_path))
    assert sorted(ids) == sorted(c.id for c in CASES)
    for c in CASES:
        with open(c.file("json"), "rb") as f, open(tmp_path / f"{c.id}.json", "rb") as g:
            assert f.read() == g.read(), f"{c.id}: make_cases.py writes another JSON than the committed one"


# -- the tool on a scratch folder ------------------------------------------------------


@pytest.fixture
def scratch(tmp_path):
    root = tmp_path / "goldens"
    (root / "demo").mkdir(parents=True)
    scene = {
        "width": 16,
        "height": 12,
        "items": [{"type": "triangle", "points": [[1.25, 1.5], [14.75, 2.25], [3.5, 10.75]]}],
    }
    (root / "demo" / "tri.json").write_text(json.dumps(scene))
    return root


def test_update_creates_then_refuses_changed_pixels(scratch):
    pytest.importorskip("resvg_py")
    r = golden.update(root=scratch, progress=False)
    assert r.created == ["demo/tri"] and (scratch / "demo" / "tri.png").exists()
    assert golden.update(root=scratch, progress=False).unchanged == ["demo/tri"]
    data = json.loads((scratch / "demo" / "tri.json").read_text())
    data["items"][0]["points"][1] = [14.5, 6.75]
    (scratch / "demo" / "tri.json").write_text(json.dumps(data))
    before = (scratch / "demo" / "tri.png").read_bytes()
    r = golden.update(root=scratch, progress=False)
    assert r.refused == ["demo/tri"] and (scratch / "demo" / "tri.png").read_bytes() == before
    assert golden.check(root=scratch, report_dir=None).failures  # the stale SVG is reported
    r = golden.update(root=scratch, force=True, progress=False)
    assert r.changed == ["demo/tri"] and golden.check(root=scratch, report_dir=None).ok
    man = json.loads((scratch / "manifest.json").read_text())
    assert list(man["cases"]) == ["demo/tri"]


def test_check_reports_a_failing_case(scratch, tmp_path):
    pytest.importorskip("resvg_py")
    golden.update(root=scratch, progress=False)
    shutil.copy(os.path.join(golden.default_root(), "triangles", "large.png"), scratch / "demo" / "tri.png")
    # a wrong-size reference is a failure; then a shifted one (same size) fails criterion (a) with a triptych
    assert not golden.check(root=scratch, report_dir=None).ok
    golden.update(root=scratch, force=True, progress=False)
    png = scratch / "demo" / "tri.png"
    from PIL import Image

    im = np.asarray(Image.open(png).convert("RGBA"))
    Image.fromarray(np.roll(im, 2, axis=1)).save(png)
    report = tmp_path / "report"
    res = golden.check(root=scratch, report_dir=str(report))
    assert [c.id for c in res.failures] == ["demo/tri"]
    assert any(p.startswith("(a)") for p in res.failures[0].problems)
    assert (report / "demo" / "tri.png").exists() and (report / "index.html").exists()
    summary = json.loads((report / "summary.json").read_text())
    assert summary["failures"] == ["demo/tri"] and summary["summary"][0]["topic"] == "demo"
    p = argparse.ArgumentParser()
    golden.add_golden_subcommands(p.add_subparsers(dest="command"))
    args = p.parse_args(["golden", "check", "--root", str(scratch), "--report", str(report), "--case", "demo/*"])
    assert args.run(args) == 1


def test_discover_globs():
    assert {c.topic for c in golden.discover(pattern="glyphs/*")} == {"glyphs"}
    assert [c.id for c in golden.discover(pattern="u0041")] == ["glyphs/u0041"]
    assert golden.discover(pattern="text") == [c for c in CASES if c.topic == "text"]


def test_exact_reference_of_overlapping_glyphs_is_their_union():
    # Devanagari headlines overlap: summed areas would exceed the union along shared edges; the reference
    # takes the union there, so it agrees with a 64-sample union rendering to within sampling error
    from glyphmask.raster import fill_batch
    from glyphmask.scene import Scene

    sc = Scene.from_json(
        {
            "width": 60,
            "height": 24,
            "items": [
                {"type": "text", "text": "नमस्ते", "font": "NotoSansDevanagari-Regular", "size": 16, "at": [2, 17]}
            ],
        }
    )
    exact = golden.exact_image(sc)[..., 3] / 255
    glyphs = sc.items[0].layout().glyph_list()
    mats = [(16 / g.font.units_per_em, 0, 0, -16 / g.font.units_per_em, g.x, g.y) for g in glyphs]
    masks = fill_batch(
        [g.font.glyph_path(g.gid) for g in glyphs], [(60, 24)] * len(glyphs), transforms=mats, quality="mask64"
    )
    union = np.bitwise_count(np.bitwise_or.reduce(masks)) / 64
    assert np.abs(exact - union).max() < 0.15 and np.abs(exact - union).mean() < 0.01

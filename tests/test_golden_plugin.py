"""The pytest plugin (glyphmask.golden.plugin): real in-process pytest runs through pytester on scratch projects."""

from importlib import metadata

import numpy as np
import pytest
from PIL import Image

from glyphmask.golden import plugin

pytest_plugins = ["pytester"]


@pytest.fixture(autouse=True, scope="module")
def numba_loaded():
    """Load numba's lazily imported parts here first: an in-process pytester run drops the modules it imported
    when it ends, and numba cannot import its registries a second time (duplicate registration)."""
    import glyphmask

    glyphmask.render_text("Hg", None, 16, background="#ffffff")


# A scratch test module: an image whose drawing each run chooses through variant.txt beside it,
# so that one stored image meets the same, a slightly and a clearly different drawing.
TESTS = """
import os
import numpy as np
import glyphmask

def drawing():
    a = np.full((24, 40, 4), 255, np.uint8)
    a[6:18, 8:30, :3] = 20                      # a dark bar on white
    with open(os.path.join(os.path.dirname(__file__), "variant.txt")) as f:
        v = f.read()
    if v == "one-sample":                       # one edge pixel off by one sample of 16
        a[6, 8, :3] = 36
    elif v == "tint":                           # the bar 3 levels lighter: every pixel within 32, mean 3
        a[6:18, 8:30, :3] = 23
    elif v == "shifted":                        # the bar one pixel to the right
        a = np.roll(a, 1, axis=1)
    elif v == "wider":
        a = np.full((24, 41, 4), 255, np.uint8)
    return a

def test_bar(golden_image):
    golden_image("shapes/bar", drawing())

def test_bar_exact(golden_image):
    golden_image("shapes/bar-exact", drawing(), tolerance=0)
"""


def run(pytester, *args, variant="same"):
    pytester.makepyfile(test_scratch=TESTS)
    (pytester.path / "variant.txt").write_text(variant)
    # -p: registered once whether or not the entry point already loaded it (it is named after the module)
    return pytester.runpytest_inprocess("-p", "glyphmask.golden.plugin", *args)


def stored(pytester, name="shapes/bar"):
    return pytester.path / "golden" / f"{name}.png"


def test_entry_point_registers_the_plugin(pytester):
    eps = {e.name: e.value for e in metadata.entry_points(group="pytest11")}
    assert eps.get("glyphmask.golden.plugin") == "glyphmask.golden.plugin", (
        "pytest11 entry point missing: reinstall the package (pip install -e .)"
    )
    r = pytester.runpytest_inprocess("--help")  # no -p: loaded through the entry point
    r.stdout.fnmatch_lines(["*--golden-update*", "*golden_dir*"])


def test_missing_reference_fails_and_update_stores_it(pytester):
    r = run(pytester)
    r.assert_outcomes(failed=2)
    r.stdout.fnmatch_lines(
        [
            "*golden image 'shapes/bar': no stored image *golden/shapes/bar.png*",
            "*actual image: *golden-report/shapes/bar.actual.png*",
            "*run pytest --golden-update*",
        ]
    )
    assert not (pytester.path / "golden").exists()  # nothing written beside the tests unless asked
    assert (pytester.path / "golden-report" / "shapes" / "bar.actual.png").exists()

    r = run(pytester, "--golden-update")
    r.assert_outcomes(passed=2)
    r.stdout.fnmatch_lines(["*golden images*", "created: golden/shapes/bar.png", "*2 created, 0 updated*"])
    assert np.asarray(Image.open(stored(pytester)))[10, 10].tolist() == [20, 20, 20, 255]

    r = run(pytester)
    r.assert_outcomes(passed=2)
    assert "golden images" not in r.stdout.str()


def test_tolerance_default_and_exact(pytester):
    run(pytester, "--golden-update").assert_outcomes(passed=2)
    r = run(pytester, variant="one-sample")  # 16 levels on one pixel: within the default, not within 0
    r.assert_outcomes(passed=1, failed=1)
    r.stdout.fnmatch_lines(
        ["*test_bar_exact*", "*shapes/bar-exact*max difference 16.0 levels at (x=8, y=6) > 0; 1 pixels over*"]
    )
    r = run(pytester, variant="tint")  # within max_diff everywhere, but the mean catches it
    r.assert_outcomes(failed=2)
    r.stdout.fnmatch_lines(["*'shapes/bar'*mean difference 3.00 > 1 over 264 active pixels*"])


def test_mismatch_writes_the_triptych_and_update_replaces_it(pytester):
    run(pytester, "--golden-update").assert_outcomes(passed=2)
    before = stored(pytester).read_bytes()
    r = run(pytester, variant="shifted")
    r.assert_outcomes(failed=2)
    r.stdout.fnmatch_lines(
        [
            "*'shapes/bar': differs from *golden/shapes/bar.png: max difference 235.0 levels at "
            "(x=8, y=6) > 32; 24 pixels over*",
            "*triptych (expected | difference | actual): *golden-report/shapes/bar.png*",
        ]
    )
    assert "def check(" not in r.stdout.str()  # the plugin's frames are hidden from the traceback
    trip = np.asarray(Image.open(pytester.path / "golden-report" / "shapes" / "bar.png"))
    s = 256 // 40
    assert trip.shape == (24 * s, (3 * 40 + 4) * s, 3)
    heat = trip[:, (40 + 2) * s : (80 + 2) * s]  # the middle panel: magenta where the bar's edges moved
    assert (heat == (255, 0, 255)).all(axis=-1).sum() == 24 * s * s  # 2 columns x 12 rows, enlarged s x s
    assert stored(pytester).read_bytes() == before  # a failing comparison never touches the stored image

    r = run(pytester, "--golden-update", variant="shifted")
    r.assert_outcomes(passed=2)
    r.stdout.fnmatch_lines(["updated: golden/shapes/bar.png", "*0 created, 2 updated*"])
    run(pytester, variant="shifted").assert_outcomes(passed=2)


def test_size_change_and_options(pytester):
    pytester.makeini("[pytest]\ngolden_dir = refs\n")
    run(pytester, "--golden-update").assert_outcomes(passed=2)
    assert (pytester.path / "refs" / "shapes" / "bar.png").exists()
    r = run(pytester, "--golden-report", "out", variant="wider")
    r.assert_outcomes(failed=2)
    r.stdout.fnmatch_lines(
        [
            "*'shapes/bar': size 41x24, the stored image *refs/shapes/bar.png is 40x24*",
            "*actual image: *out/shapes/bar.actual.png*",
        ]
    )


def test_size_change_shows_both_images_side_by_side(pytester):
    run(pytester, "--golden-update").assert_outcomes(passed=2)
    r = run(pytester, variant="wider")
    r.assert_outcomes(failed=2)
    r.stdout.fnmatch_lines(["*expected | actual side by side: *golden-report/shapes/bar.png*"])
    pair = np.asarray(Image.open(pytester.path / "golden-report" / "shapes" / "bar.png"))
    s = 256 // 41
    assert pair.shape == (24 * s, (40 + 2 + 41) * s, 3)
    assert pair[6 * s, 10 * s].tolist() == [20, 20, 20]  # the stored bar on the left
    assert pair[6 * s, (42 + 10) * s].tolist() == [255, 255, 255]  # the "wider" drawing (no bar) on the right


def test_difference_panel_scaled_to_the_largest_difference(pytester):
    """A failure by mean difference (3 levels everywhere on the bar) shows the bar bright, not near black."""
    run(pytester, "--golden-update").assert_outcomes(passed=2)
    r = run(pytester, variant="tint")
    r.stdout.fnmatch_lines(["*(difference: yellow = 3 levels, magenta = over 32)*"])
    trip = np.asarray(Image.open(pytester.path / "golden-report" / "shapes" / "bar.png"))
    s = 256 // 40
    heat = trip[:, (40 + 2) * s : (80 + 2) * s]
    assert heat[10 * s, 12 * s].tolist() == [255, 255, 0]  # inside the bar: the largest difference, yellow
    assert heat[2 * s, 2 * s].tolist() == [0, 0, 0]  # outside: equal, black


def test_report_files_removed_when_the_test_passes_again(pytester):
    run(pytester, "--golden-update").assert_outcomes(passed=2)
    run(pytester, variant="shifted").assert_outcomes(failed=2)
    report = pytester.path / "golden-report" / "shapes"
    assert sorted(p.name for p in report.iterdir()) == [
        "bar-exact.actual.png",
        "bar-exact.png",
        "bar.actual.png",
        "bar.png",
    ]
    run(pytester).assert_outcomes(passed=2)  # the drawing is back as stored
    assert list(report.iterdir()) == []


def test_update_summary_under_xdist(pytester):
    """Workers write the images; the controller lists them all in one summary."""
    pytest.importorskip("xdist")
    pytester.makepyfile(test_scratch=TESTS)
    (pytester.path / "variant.txt").write_text("same")
    r = pytester.runpytest_subprocess("-p", "glyphmask.golden.plugin", "-n", "2", "--golden-update")
    r.assert_outcomes(passed=2)
    r.stdout.fnmatch_lines(
        [
            "*golden images*",
            "created: golden/shapes/bar-exact.png",
            "created: golden/shapes/bar.png",
            "*2 created, 0 updated*",
        ]
    )
    assert stored(pytester).exists() and stored(pytester, "shapes/bar-exact").exists()


def test_image_kinds_and_bad_input(pytester):
    pytester.makepyfile(
        test_kinds="""
import numpy as np
import pytest
from PIL import Image
import glyphmask

def test_kinds(golden_image):
    img = glyphmask.render_text("Hg", None, 16, background="#ffffff")
    golden_image("text", img)
    golden_image("text", img.to_pil())                      # the same pixels as a Pillow image
    golden_image("text.png", img.array[..., :3].copy())     # RGB: opaque, so the same image
    golden_image("gray", np.full((3, 4), 128, np.uint8))
    golden_image("gray", Image.new("L", (4, 3), 128))

def test_bad_input(golden_image):
    with pytest.raises(ValueError, match=r"image: got float64 array of shape \\(2, 2\\), expected"):
        golden_image("x", np.zeros((2, 2)))
    with pytest.raises(ValueError, match=r"name: got '../x', expected a relative name"):
        golden_image("../x", np.zeros((2, 2), np.uint8))
    with pytest.raises(ValueError, match=r"tolerance.max_diff: got -1, expected a number in 0..255"):
        golden_image("x", np.zeros((2, 2), np.uint8), tolerance=plugin_tolerance(-1))

def plugin_tolerance(v):
    from glyphmask.golden import ImageTolerance
    return ImageTolerance(max_diff=v)
"""
    )
    pytester.runpytest_inprocess("-p", "glyphmask.golden.plugin", "--golden-update").assert_outcomes(passed=2)
    r = pytester.runpytest_inprocess("-p", "glyphmask.golden.plugin")
    r.assert_outcomes(passed=2)


def test_as_rgba8_conversions():
    gray = np.array([[0, 200]], np.uint8)
    assert plugin.as_rgba8(gray).tolist() == [[[0, 0, 0, 255], [200, 200, 200, 255]]]
    la = Image.fromarray(np.array([[[10, 128]]], np.uint8), "LA")
    assert plugin.as_rgba8(la).tolist() == [[[10, 10, 10, 128]]]
    with pytest.raises(ValueError, match=r"image: got list, expected"):
        plugin.as_rgba8([[0]])
    with pytest.raises(ValueError, match=r"image: got uint8 array of shape \(2, 2, 2\)"):
        plugin.as_rgba8(np.zeros((2, 2, 2), np.uint8))

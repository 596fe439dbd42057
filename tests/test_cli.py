"""The glyphmask command line: fill writes a PNG; bad input is one line on stderr and exit 2."""

import io
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from glyphmask.cli import main


def test_fill_writes_grayscale_png(tmp_path):
    out = tmp_path / "tri.png"
    assert main(["fill", "M 10 10 L 54 12 L 30 50 Z", "--size", "64x48", "-o", str(out)]) == 0
    img = Image.open(out)
    assert img.mode == "L" and img.size == (64, 48)
    a = np.asarray(img)
    assert a[20, 30] == 255 and a[2, 2] == 0
    assert len(np.unique(a)) > 2  # anti-aliased edges


def test_fill_scale_quality_rule_invert(tmp_path):
    out = tmp_path / "star.png"
    star = "M 32 2 L 50 60 L 2 22 L 62 22 L 14 60 Z"
    assert (
        main(
            [
                "fill",
                star,
                "--size",
                "64x64",
                "-o",
                str(out),
                "--quality",
                "area",
                "--fill-rule",
                "evenodd",
                "--scale",
                "3",
                "--invert",
            ]
        )
        == 0
    )
    a = np.asarray(Image.open(out))
    assert a.shape == (192, 192)
    assert a[32 * 3, 32 * 3] == 255  # even-odd: the star's centre is a hole; inverted, that is white
    assert (a[:3, :3] == a[0, 0]).all()  # nearest-neighbour blocks


@pytest.mark.parametrize(
    "argv,needle",
    [
        (["fill", "M 0 0 L 5 5 X", "-o", "x.png"], "path data: unsupported command 'X' at position 12"),
        (["fill", "M 0 0 L 5 5 Z", "--size", "0x5", "-o", "x.png"], "width: got 0"),
        (["fill", "M 0 0 L 5 5 Z", "--size", "big", "-o", "x.png"], "expected WIDTHxHEIGHT"),
        (["fill", "M 0 0 L 5 5 Z", "--quality", "mask32", "-o", "x.png"], "invalid choice: 'mask32'"),
        (["fill", "M 0 0 L 5 5 Z", "-o", "/nonexistent-dir/x.png"], "No such file or directory"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(argv, needle, tmp_path):
    r = subprocess.run([sys.executable, "-m", "glyphmask", *argv], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 2
    # On a cold numba cache the first-run compile report may come first (glyphmask.warmup); the error is
    # then still one line, the last.
    lines = [
        ln
        for ln in r.stderr.strip().splitlines()
        if not ln.startswith(("glyphmask: compiling kernels", "glyphmask: compiled ", "  ["))
    ]
    assert len(lines) == 1 and needle in lines[0] and r.stderr.rstrip().endswith(lines[0]), r.stderr
    assert "Traceback" not in r.stderr


def test_text_command_writes_image(tmp_path):
    out = tmp_path / "hello.png"
    assert (
        main(
            [
                "text",
                "Hello\\nworld",
                "--size",
                "20",
                "--background",
                "#ffffff",
                "--padding",
                "2",
                "--features",
                "liga=0,kern",
                "-o",
                str(out),
            ]
        )
        == 0
    )
    a = np.asarray(Image.open(out).convert("RGBA"))  # PNGs are palette or truecolour by content
    assert a.shape[2] == 4 and a.shape[0] > 2 * 20 and a[:, :, 0].min() < 50


def test_text_command_font_by_name_and_64_samples(tmp_path):
    out = tmp_path / "c.webp"
    assert main(["text", "Cantarell", "--font", "cantarell", "--samples", "64", "-o", str(out)]) == 0
    with Image.open(out) as im:
        assert im.format == "WEBP"


def test_the_program_freezes_what_it_leaves_for_its_exit(tmp_path, monkeypatch):
    """main() run as the program (argv None) freezes the garbage collector's objects once done, so that the
    process's final collections skip them; main(argv), a call from Python, leaves the collector alone."""
    import gc

    out = str(tmp_path / "h.png")
    gc.unfreeze()
    try:
        assert main(["text", "Hi", "-o", out]) == 0 and gc.get_freeze_count() == 0
        monkeypatch.setattr(sys, "argv", ["glyphmask", "text", "Hi", "-o", out])
        assert main() == 0 and gc.get_freeze_count() > 0
        monkeypatch.setattr(sys, "argv", ["glyphmask", "text", "Hi", "-o", str(tmp_path / "h.nope")])
        gc.unfreeze()
        assert main() == 2 and gc.get_freeze_count() > 0  # a refused command ends the process too
    finally:
        gc.unfreeze()


def test_fonts_lists_bundled_fonts(capsys):
    assert main(["fonts"]) == 0
    out = capsys.readouterr().out
    assert "DejaVuSans" in out and "wght" in out


@pytest.mark.parametrize(
    "argv,needle",
    [
        (
            ["text", "x", "--font", "NoSuchFont", "-o", "x.png"],
            "font: 'NoSuchFont' is neither a font file nor a bundled font",
        ),
        (["text", "x", "--color", "bleu", "-o", "x.png"], "color: got 'bleu'"),
        (["text", "x", "--size", "0", "-o", "x.png"], "size: got 0"),
        (["text", "x", "--features", "liga=maybe", "-o", "x.png"], "expected TAG"),
        (["text", "x", "-o", "x.gif"], "format: got 'gif'"),
        (
            ["text", "x", "--direction", "ttb", "-o", "x.png"],
            "--direction: got 'ttb', expected ltr or rtl (vertical text is not supported)",
        ),
    ],
)
def test_text_bad_input_is_one_line_and_exit_2(argv, needle, tmp_path):
    r = subprocess.run([sys.executable, "-m", "glyphmask", *argv], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    # On a cold numba cache the first-run compile report may come first (glyphmask.warmup); the error is
    # then still one line, the last.
    lines = [
        ln
        for ln in r.stderr.strip().splitlines()
        if not ln.startswith(("glyphmask: compiling kernels", "glyphmask: compiled ", "  ["))
    ]
    assert len(lines) == 1 and needle in lines[0] and r.stderr.rstrip().endswith(lines[0]), r.stderr
    assert "Traceback" not in r.stderr
    assert not (tmp_path / "x.gif").exists()  # nothing written for refused input


def test_bad_output_format_is_refused_before_rendering(tmp_path, capsys):
    assert main(["text", "x" * 5000, "--size", "1000", "-o", str(tmp_path / "x.gif")]) == 2
    assert "format: got 'gif', expected 'png' or 'webp'" in capsys.readouterr().err
    assert not (tmp_path / "x.gif").exists()


def test_text_variations_and_fallback(tmp_path):
    out = tmp_path / "v.png"
    assert (
        main(
            [
                "text",
                "Bold क",
                "--font",
                "InterVariable",
                "--variations",
                "wght=800",
                "--fallback",
                "NotoSansDevanagari-Regular",
                "-o",
                str(out),
            ]
        )
        == 0
    )
    light = tmp_path / "l.png"
    assert (
        main(
            [
                "text",
                "Bold क",
                "--font",
                "InterVariable",
                "--variations",
                "Thin",
                "--fallback",
                "NotoSansDevanagari-Regular",
                "-o",
                str(light),
            ]
        )
        == 0
    )
    ink = lambda p: (np.asarray(Image.open(p).convert("RGBA"))[:, :, 3] / 255).sum()  # noqa: E731
    assert ink(out) > 1.5 * ink(light)


def test_scene_command(tmp_path):
    import json

    sc = tmp_path / "s.json"
    sc.write_text(
        json.dumps(
            {
                "width": 40,
                "height": 30,
                "background": "#fff",
                "items": [
                    {"type": "triangle", "points": [[2, 2], [38, 4], [20, 28]], "color": "#f00"},
                    {"type": "text", "text": "Hi", "size": 12, "at": [4, 26], "color": "#00f"},
                ],
            }
        )
    )
    out, svg = tmp_path / "s.png", tmp_path / "s.svg"
    assert main(["scene", str(sc), "-o", str(out), "--svg", str(svg), "--edge-masks", "exact"]) == 0
    a = np.asarray(Image.open(out).convert("RGBA"))  # PNGs are palette or truecolour by content
    assert a.shape == (30, 40, 4) and tuple(a[10, 20, :3]) == (255, 0, 0)
    assert svg.read_text().startswith("<svg")


def test_scene_bad_item_is_one_line(tmp_path):
    sc = tmp_path / "bad.json"
    sc.write_text('{"width": 10, "height": 10, "items": [{"type": "triangle", "points": [[0, 0], [1, 1]]}]}')
    r = subprocess.run(
        [sys.executable, "-m", "glyphmask", "scene", str(sc), "-o", "x.png"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert r.returncode == 2 and r.stderr.startswith("glyphmask: error: items[0].points")
    assert len(r.stderr.strip().splitlines()) == 1


def test_text_help_offers_horizontal_directions_only():
    r = subprocess.run([sys.executable, "-m", "glyphmask", "text", "--help"], capture_output=True, text=True)
    assert r.returncode == 0 and "--direction {ltr,rtl}" in r.stdout
    assert "ttb" not in r.stdout and "vertical text is not supported" in " ".join(r.stdout.split())


def test_text_anchor_on_a_fixed_canvas(tmp_path):
    """--x/--y place the anchor point (Pillow's "la" by default) on a --width x --height canvas: the library's
    render_text(origin=, anchor=) pixels."""
    from glyphmask import render_text

    out = tmp_path / "a.png"
    assert (
        main(
            [
                "text",
                "Hey",
                "--size",
                "20",
                "--width",
                "80",
                "--height",
                "40",
                "--x",
                "40",
                "--y",
                "20",
                "--anchor",
                "mm",
                "--background",
                "#fff",
                "-o",
                str(out),
            ]
        )
        == 0
    )
    want = render_text("Hey", size=20, width=80, height=40, origin=(40.0, 20.0), anchor="mm", background="#fff")
    np.testing.assert_array_equal(np.asarray(Image.open(out).convert("RGBA")), want.array)
    assert (
        main(["text", "Hey", "--size", "20", "--width", "80", "--height", "40", "--x", "3", "--y", "4", "-o", str(out)])
        == 0
    )
    la = render_text("Hey", size=20, width=80, height=40, origin=(3.0, 4.0), anchor="la")
    np.testing.assert_array_equal(np.asarray(Image.open(out).convert("RGBA")), la.array)


@pytest.mark.parametrize(
    "argv,needle",
    [
        (["--x", "3"], "--y: missing, expected --x and --y together"),
        (["--anchor", "mm"], "--anchor: expected with --x and --y"),
    ],
)
def test_text_anchor_needs_a_position(argv, needle, tmp_path, capsys):
    assert main(["text", "x", *argv, "-o", str(tmp_path / "x.png")]) == 2
    assert needle in capsys.readouterr().err


@pytest.mark.parametrize(
    "argv",
    [
        ["text", "Hi", "-o", "-"],
        ["fill", "M 1 1 L 7 1 L 4 7 Z", "--size", "8x8", "-o", "-"],
        ["scene", "-", "-o", "-"],
    ],
)
def test_output_dash_is_standard_output(argv, tmp_path):
    """-o - writes the PNG to standard output (as - reads standard input elsewhere) and no file named -."""
    scene = '{"width": 8, "height": 8, "items": [{"type": "triangle", "points": [[0, 0], [8, 0], [0, 8]]}]}'
    r = subprocess.run(
        [sys.executable, "-m", "glyphmask", *argv], input=scene.encode(), capture_output=True, cwd=tmp_path
    )
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith(b"\x89PNG\r\n\x1a\n") and not (tmp_path / "-").exists()
    assert np.asarray(Image.open(io.BytesIO(r.stdout))).size > 0

"""The benchmark harness runs end to end on a tiny case set (a check that it works, not of speed)."""

import argparse
import importlib
import json
from pathlib import Path

import pytest

__all__ = []

for _peer in ("freetype", "skia", "blend2d", "matplotlib", "resvg_py"):
    pytest.importorskip(_peer)

ROOT = Path(__file__).resolve().parents[1]


def _bench_package():
    """The checkout's bench/ package, as the glyphmask CLI finds it."""
    from glyphmask.cli import checkout_bench

    pkg = checkout_bench()
    assert pkg is not None, "bench/ beside the package in a checkout"
    return pkg


def _cli(argv):
    """Parse and run argv through the same subcommands the glyphmask CLI registers."""
    parser = argparse.ArgumentParser(prog="glyphmask")
    _bench_package().add_bench_subcommands(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    return args.run(args)


def test_bench_raster_quick_writes_json_and_plots(tmp_path):
    rc = _cli(
        [
            "bench",
            "raster",
            "--quick",
            "--out",
            str(tmp_path),
            "--sizes",
            "16",
            "--glyphs",
            "10",
            "--reps",
            "2",
            "--no-profile",
        ]
    )
    assert rc == 0
    data = json.loads((tmp_path / "results.json").read_text())
    assert {
        "machine",
        "config",
        "timing_s_per_glyph",
        "ratios_vs_freetype",
        "errors",
        "alignment",
        "swept_edge",
        "area_vs_supersampling",
        "time_vs_error",
        "plots",
    } <= set(data)
    assert data["config"]["sizes"] == [16] and data["config"]["glyphs"] == 10
    assert {"cpu", "usable_cpus", "packages", "loadavg_1_5_15"} <= set(data["machine"])
    for peer in ("mask16", "mask64", "area", "freetype", "skia", "blend2d"):
        t = data["timing_s_per_glyph"][f"16/{peer}"]
        assert t["n"] == 2 and t["median"] > 0
    errs = data["errors"]["16px/origin(0.0, 0.0)"]
    for peer in ("mask16", "mask64", "freetype", "skia", "blend2d", "tiny-skia"):
        assert {"mean", "max", "rmse", "inked_pixels"} <= set(errs[peer])
        assert 0 < errs[peer]["mean"] <= errs[peer]["rmse"] <= errs[peer]["max"] <= 1
    assert data["alignment_ok"] is True
    levels = {k: v["levels"] for k, v in data["swept_edge"]["peers"].items()}
    assert levels["mask16"] == 17 and levels["mask64"] == 65 and levels["area"] > 65
    pts = data["time_vs_error"]["16px"]
    assert any(p["pareto"] for p in pts) and {p["peer"] for p in pts} >= {"mask16", "freetype", "blend2d"}
    for name in ("time_vs_error_16px.png", "cost_vs_size.png", "results.md"):
        f = tmp_path / name
        assert f.exists() and f.stat().st_size > 1000, name
    assert (tmp_path / "time_vs_error_16px.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_bench_cli_passes_help_through(capsys):
    assert _cli(["bench", "raster", "--help"]) == 0
    assert "--glyphs" in capsys.readouterr().out


def test_bench_lines_runs_and_reference_is_exact(tmp_path):
    lines = importlib.import_module(_bench_package().__name__ + ".lines")
    # the reference outline: a 2 px butt line across whole pixels and a round-capped one of known area
    P0, P1 = lines.np.array([[10.3, 20.25]]), lines.np.array([[40.7, 20.25]])
    ref = lines.reference(P0, P1, lines.np.array([2.0]), lines.np.array([[0, 0, 0, 1.0]]), "butt")
    assert ref[19:22, 11, 3].tolist() == pytest.approx([0.75, 1.0, 0.25], abs=1e-6)
    ref = lines.reference(P0, P1, lines.np.array([2.0]), lines.np.array([[0, 0, 0, 1.0]]), "round")
    assert ref[..., 3].sum() == pytest.approx(30.4 * 2 + lines.math.pi, abs=1e-3)
    rc = _cli(
        [
            "bench",
            "lines",
            "--out",
            str(tmp_path),
            "--cases",
            "1k-round-alpha",
            "1k-hair-butt-opaque",
            "--reps",
            "1",
            "--error-lines",
            "60",
        ]
    )
    assert rc == 0
    data = json.loads((tmp_path / "results.json").read_text())
    assert {
        "machine",
        "config",
        "cases",
        "summary",
        "ratios_vs_skia",
        "errors",
        "errors_overlap",
        "errors_true_width",
    } <= set(data)
    for case in ("1k-round-alpha", "1k-hair-butt-opaque"):
        assert data["cases"][case]["spaced_lines"] == 60
        for peer in ("gm-exact", "gm-table", "skia", "tiny-skia"):
            assert data["summary"][f"{case}/{peer}"]["median"] > 0
            assert 0 < data["errors"][f"{case}/{peer}"]["mean"] < 0.05
            assert 0 < data["errors_overlap"][f"{case}/{peer}"]["mean"] < 0.05
    assert set(data["errors_true_width"]) == {
        f"1k-hair-butt-opaque/{p}" for p in ("gm-exact", "gm-table", "skia", "tiny-skia")
    }
    assert "| 1k-round-alpha | 1000 | gm-exact |" in (tmp_path / "results.md").read_text()


def test_bench_text_new_strings_run(tmp_path):
    # The new-string cases and their stage split call text internals (_prepared, _Plan): kept in step here.
    assert _cli(["bench", "text", "--quick", "--reps", "1", "--new-only", "--out", str(tmp_path)]) == 0
    data = json.loads((tmp_path / "results_text_new.json").read_text())  # --new-only's own file
    split = data["new_string_split_s"]
    assert split and all(v["median"] > 0 for v in split.values())


def test_bench_startup_quick_runs_end_to_end(tmp_path):
    # --quick: part 1 on the suite's (warm) cache, one fresh process per case in part 2.
    assert _cli(["bench", "startup", "--quick", "--reps", "1", "--out", str(tmp_path)]) == 0
    data = json.loads((tmp_path / "results.json").read_text())
    first = data["first_run"]
    assert first["empty_cache"] is False and first["healthz_s"] > 0
    assert [r["status"] for r in first["first_requests"]] == [200] * len(first["first_requests"])
    cases = {r["case"] for r in data["new_process"]["rows"]}
    assert {
        "import + first render_text('Hello')",
        "the same, no bytecode cache",
        "glyphmask text Hello -o h.png",
    } <= cases
    assert any(c.startswith("Pillow script") for c in cases)
    assert "## New process, warm cache" in (tmp_path / "results.md").read_text()

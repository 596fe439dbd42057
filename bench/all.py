"""Run every benchmark (raster, text, scene, lines, service) and merge them into results.json, results.md and plots.

    glyphmask bench all [--quick] [--out DIR] [--only raster scene] [--docs DIR | --no-docs] [--merge-only]
    python bench/all.py ...                    (from a checkout)

Each module runs in this process, one after another, with --quick and
--out DIR/<module> passed through, its output echoed and kept in
DIR/<module>/log.txt. A module that cannot be imported, rejects the
arguments, fails or returns non-zero is reported in the merged output (status
and message) and the rest still run. Merged output in DIR:

- results.json: the machine, each module's status, wall time and complete
  results (its own JSON file, loaded), and the headline figures;
- results.md: the headline tables, then each module's own tables;
- time_vs_error.png (glyph raster at 16 and 48 px, triangle scenes, line
  segments; log-log, one point per peer and glyphmask mode, Pareto front
  marked) and cost_vs_size.png (us/glyph against glyph size, ms against
  triangle count, canvas size and line count).

The headline plots and table are also copied into docs/bench/ of the
checkout (--docs DIR elsewhere, --no-docs to skip) for the README.
"""

from __future__ import annotations

import argparse
import importlib
import io
import json
import math
import os
import re
import shutil
import sys
import time
import traceback
from pathlib import Path

try:  # part of the package (bench.all)
    from . import MODULES, common, plot
except ImportError:  # a script: python bench/all.py
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
    import common
    import plot
    from bench import MODULES

__all__ = ["HEADLINE_PLOTS", "headline", "main"]

HERE = Path(__file__).resolve().parent
DEFAULT_OUT = HERE / "out" / "all"
#: Where "bench all" copies the headline plots and table when run from a checkout (not an installed copy).
DOCS = HERE.parent / "docs" / "bench"
HEADLINE_PLOTS = ("time_vs_error.png", "cost_vs_size.png")
#: The JSON each module writes into its --out folder.
RESULT_FILES = {
    "raster": "results.json",
    "text": "results_text.json",
    "scene": "results.json",
    "lines": "results.json",
    "service": "results.json",
    "startup": "results.json",
}


class _Tee(io.TextIOBase):
    """Write to the real stream and keep a copy (the module's log)."""

    def __init__(self, stream, copy):
        self.stream, self.copy = stream, copy

    def write(self, s):
        self.copy.write(s)
        return self.stream.write(s)

    def flush(self):
        self.stream.flush()


def _import(module: str):
    if __package__:
        return importlib.import_module(f"{__package__}.{module}")
    return importlib.import_module(module)


def _run_one(name: str, argv: list[str]) -> tuple[int | None, str, str]:
    """(exit status or None when it raised, captured stdout+stderr, error message)."""
    log = io.StringIO()
    out, err = sys.stdout, sys.stderr
    sys.stdout, sys.stderr = _Tee(out, log), _Tee(err, log)
    try:
        mod = _import(MODULES[name])
        rc = mod.main(argv)
        return (0 if rc is None else int(rc)), log.getvalue(), ""
    except SystemExit as e:  # argparse usage errors end in SystemExit(2)
        code = e.code if isinstance(e.code, int) else (0 if e.code is None else 2)
        return code, log.getvalue(), f"exited with status {code}"
    except BaseException as e:  # a broken peer or module must not stop the others
        if isinstance(e, KeyboardInterrupt):
            raise
        traceback.print_exc(file=log)
        return None, log.getvalue(), f"{type(e).__name__}: {e}"
    finally:
        sys.stdout, sys.stderr = out, err


def run_module(name: str, out_dir: Path, quick: bool) -> dict:
    """Run one module with --quick/--out; its status, log and loaded results."""
    sub = out_dir / name
    sub.mkdir(parents=True, exist_ok=True)
    argv = ["--out", str(sub)] + (["--quick"] if quick else [])
    print(f"\n=== bench {name} {' '.join(argv)}", flush=True)
    t0 = time.perf_counter()
    rc, log, msg = _run_one(name, argv)
    wall = time.perf_counter() - t0
    (sub / "log.txt").write_text(log, encoding="utf-8")
    status = "ok" if rc == 0 else "failed"
    rec = {"status": status, "rc": rc, "argv": argv, "wall_s": wall, "message": msg or None, "results": None}
    rf = sub / RESULT_FILES[name]
    if rf.exists() and rf.stat().st_mtime >= time.time() - wall - 5:  # written by this run, not a stale one
        rec["results"] = json.loads(rf.read_text(encoding="utf-8"))
        md = rf.with_suffix(".md")
        rec["markdown"] = md.read_text(encoding="utf-8") if md.exists() else None
    if rc not in (0, None) and not msg:
        rec["message"] = f"returned {rc}"
    if status != "ok":
        tail = "\n".join(log.strip().splitlines()[-5:])
        print(f"=== bench {name} FAILED ({rec['message']}); the others still run\n{tail}", file=sys.stderr)
    return rec


def load_module(name: str, out_dir: Path) -> dict:
    """A module's results from an earlier run in out_dir/<name> (for --merge-only), or its absence."""
    sub = out_dir / name
    rf = sub / RESULT_FILES[name]
    rec = {
        "status": "ok",
        "rc": 0,
        "argv": None,
        "wall_s": 0.0,
        "message": "loaded from an earlier run",
        "results": None,
    }
    if rf.exists():
        rec["results"] = json.loads(rf.read_text(encoding="utf-8"))
        md = rf.with_suffix(".md")
        rec["markdown"] = md.read_text(encoding="utf-8") if md.exists() else None
    else:
        rec.update(status="missing", rc=None, message=f"no {rf}")
    return rec


# -- headline figures ---------------------------------------------------------------------------------

RASTER_LABEL = {
    "mask16": "glyphmask mask16",
    "mask64": "glyphmask mask64",
    "area": "glyphmask area",
    "freetype": "FreeType",
    "freetype-load": "FreeType (load only)",
    "skia": "Skia drawPath",
    "blend2d": "Blend2D fill_path",
    "tiny-skia": "tiny-skia (resvg)",
}
SCENE_CASES = ("1k", "10k", "100k", "grid100")
SCENE_PEERS = ("gm-table", "gm-exact", "skia-path", "skia-vertices", "tiny-skia")
#: Lines cases drawn in the headline time-against-error figure (those the run measured).
LINES_PLOT_CASES = ("1k-butt-opaque", "10k-butt-opaque", "10k-hair-butt-opaque")
LINES_PEERS = ("gm-exact", "gm-table", "skia", "tiny-skia")


def _nan(v):
    return math.nan if v is None else v


def raster_headline(r: dict) -> dict:
    """Per size: each peer's us/glyph, ratios, and errors pooled over both pen origins."""
    out = {}
    timing, ratios, errors = r["timing_s_per_glyph"], r["ratios_vs_freetype"], r["errors"]
    sweep = (r.get("swept_edge") or {}).get("peers", {})
    for size in r["config"]["sizes"]:
        per_origin = {k: v for k, v in errors.items() if k.startswith(f"{size}px/")}
        gm16 = (timing.get(f"{size}/mask16") or {}).get("median")
        rows = {}
        for peer in RASTER_LABEL:
            t = (timing.get(f"{size}/{peer}") or {}).get("median")
            es = [e[peer] for e in per_origin.values() if peer in e and e[peer]["inked_pixels"]]
            n = sum(e["inked_pixels"] for e in es)
            if t is None and not es and peer != "area":
                continue
            rows[peer] = {
                "us_per_glyph": None if t is None else t * 1e6,
                "vs_freetype": (ratios.get(f"{size}/{peer}") or {}).get("ratio"),
                "vs_mask16": None if t is None or not gm16 else t / gm16,
                "mean_err": sum(e["mean"] * e["inked_pixels"] for e in es) / n
                if n
                else (0.0 if peer == "area" else None),
                "max_err": max(e["max"] for e in es) if es else (0.0 if peer == "area" else None),
                "rmse": math.sqrt(sum(_nan(e.get("rmse")) ** 2 * e["inked_pixels"] for e in es) / n)
                if n
                else (0.0 if peer == "area" else None),
                "edge_levels": (sweep.get(peer) or {}).get("levels")
                if size == (r.get("swept_edge") or {}).get("size")
                else None,
            }
        out[size] = rows
    return out


def scene_headline(s: dict) -> dict:
    summ, errs, cases = s["summary"], s.get("errors", {}), s.get("cases", {})
    out = {}
    for case in cases:
        base = (summ.get(f"{case}/skia-path") or {}).get("median")
        rows = {}
        for peer in SCENE_PEERS:
            t = (summ.get(f"{case}/{peer}") or {}).get("median")
            if t is None:
                continue
            e = errs.get(f"{case}/{peer}") or {}
            rows[peer] = {
                "ms": t * 1e3,
                "vs_skia_path": t / base if base else None,
                "mean_err": e.get("mean"),
                "max_err": e.get("max"),
            }
        out[case] = {"triangles": cases[case].get("triangles"), "canvas": cases[case].get("canvas"), "peers": rows}
    return out


def lines_headline(s: dict) -> dict:
    """Per case: lines, canvas, and per peer ms, ratio to Skia drawLine, errors (spaced exact, overlapping scene)."""
    summ, errs, over, cases = s["summary"], s.get("errors", {}), s.get("errors_overlap", {}), s.get("cases", {})
    out = {}
    for case, c in cases.items():
        base = (summ.get(f"{case}/skia") or {}).get("median")
        rows = {}
        for peer in LINES_PEERS:
            t = (summ.get(f"{case}/{peer}") or {}).get("median")
            if t is None:
                continue
            e, o = errs.get(f"{case}/{peer}") or {}, over.get(f"{case}/{peer}") or {}
            rows[peer] = {
                "ms": t * 1e3,
                "vs_skia": t / base if base else None,
                "mean_err": e.get("mean"),
                "max_err": e.get("max"),
                "mean_err_overlap": o.get("mean"),
            }
        out[case] = {
            "lines": c.get("lines"),
            "canvas": c.get("canvas"),
            "cap": c.get("cap"),
            "hairline": c.get("hairline"),
            "translucent": c.get("translucent"),
            "peers": rows,
        }
    return out


def text_headline(t: dict) -> dict:
    warm = t["warm_line_s"]
    base = (warm.get("glyphmask render_text s16") or {}).get("median")
    out = {
        "warm_line": {
            k: {"us": v["median"] * 1e6, "vs_glyphmask_s16": v["median"] / base if base else None}
            for k, v in warm.items()
        }
    }
    unc = t.get("uncached_s_per_glyph", {})
    ft = (unc.get("freetype load+render") or {}).get("median")
    out["uncached_glyphs"] = {
        k.strip(): {"us_per_glyph": v["median"] * 1e6, "vs_freetype": v["median"] / ft if ft else None}
        for k, v in unc.items()
    }
    return out


def service_headline(sv: dict) -> list[dict]:
    rows = sv.get("table") if isinstance(sv, dict) else None
    return rows or []


def headline(modules: dict) -> dict:
    """The headline figures of every module that produced results."""
    h = {}
    for name, fn in (
        ("raster", raster_headline),
        ("text", text_headline),
        ("scene", scene_headline),
        ("lines", lines_headline),
        ("service", service_headline),
    ):
        res = (modules.get(name) or {}).get("results")
        if res:
            try:
                h[name] = fn(res)
            except (KeyError, TypeError, ValueError, ZeroDivisionError) as e:  # a peer module changed its JSON
                h[name] = {"error": f"cannot read {name} results: {type(e).__name__}: {e}"}
    return h


def _f(v, fmt):
    return "n/a" if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, fmt)


def _x(v):
    return "n/a" if _f(v, ".2f") == "n/a" else _f(v, ".2f") + "x"


def headline_markdown(h: dict, modules: dict, info: dict) -> str:
    L = ["# glyphmask benchmarks: headline", ""]
    la = info.get("loadavg_1_5_15") or []
    L.append(
        f"Machine: {info['cpu']}, {info['usable_cpus']} usable CPUs, {info['python']}; load average "
        f"{'/'.join(f'{x:.2f}' for x in la)} at start, "
        f"{'/'.join(f'{x:.2f}' for x in info.get('loadavg_end') or [])} at end (shared machine); "
        f"git {info.get('git_commit')}; {info.get('time_utc')}. "
        "Medians of interleaved repetitions, single thread (bench/README.md)."
    )
    L.append("")
    L.append(
        common.markdown_table(
            ["module", "status", "wall s", "note"],
            [[n, m["status"], f"{m['wall_s']:.1f}", m.get("message") or ""] for n, m in modules.items()],
            "llrl",
        )
    )
    r = h.get("raster")
    if r and "error" not in r:
        for size, rows in r.items():
            L += [
                "",
                f"## Glyph raster, DejaVu Sans {size} px (uncached, per glyph; errors vs exact area, pooled over "
                "pen origins (0, 0) and (0.3, 0.7))",
                "",
            ]
            has_levels = any(v.get("edge_levels") for v in rows.values())
            hdr = ["peer", "us/glyph", "vs FreeType", "vs mask16", "mean err", "max err", "RMSE"]
            L.append(
                common.markdown_table(
                    hdr + (["edge levels"] if has_levels else []),
                    [
                        [
                            RASTER_LABEL[p],
                            _f(v["us_per_glyph"], ".2f"),
                            _x(v["vs_freetype"]),
                            _x(v["vs_mask16"]),
                            "ref" if p == "area" else _f(v["mean_err"], ".4f"),
                            "ref" if p == "area" else _f(v["max_err"], ".3f"),
                            "ref" if p == "area" else _f(v["rmse"], ".4f"),
                        ]
                        + ([_f(v["edge_levels"], "d")] if has_levels else [])
                        for p, v in rows.items()
                    ],
                    "l" + "r" * (len(hdr) - 1 + has_levels),
                )
            )
    t = h.get("text")
    if t and "error" not in t:
        L += ["", "## Warm 54-character text line, 16 px, 600x32", ""]
        L.append(
            common.markdown_table(
                ["peer", "us per line", "vs render_text s16"],
                [[k, _f(v["us"], ".1f"), _x(v["vs_glyphmask_s16"])] for k, v in t["warm_line"].items()],
            )
        )
    s = h.get("scene")
    if s and "error" not in s:
        L += [
            "",
            "## Triangle scenes (ms per render; error: mean/max abs premultiplied RGBA vs exact area compositing)",
            "",
        ]
        rows = []
        for case, c in s.items():
            for p, v in c["peers"].items():
                rows.append(
                    [
                        case,
                        c["triangles"],
                        f"{c['canvas']}^2",
                        p,
                        _f(v["ms"], ".2f"),
                        _x(v["vs_skia_path"]),
                        _f(v["mean_err"], ".4f"),
                        _f(v["max_err"], ".3f"),
                    ]
                )
        L.append(
            common.markdown_table(
                ["case", "triangles", "canvas", "peer", "ms", "vs skia-path", "mean err", "max err"], rows, "lrrlrrrr"
            )
        )
    ln = h.get("lines")
    if ln and "error" not in ln:
        L += [
            "",
            "## Line segments on 1024^2, length 4..64 px, width 1..4 px (hair: 0.25..1 px) (ms per render; "
            "error: mean/max abs premultiplied RGBA vs exact per-line area coverage, spaced non-overlapping "
            "variant; overlap: the timed scene vs exact coverages composited source-over)",
            "",
        ]
        rows = []
        for case, c in ln.items():
            for p, v in c["peers"].items():
                rows.append(
                    [
                        case,
                        c["lines"],
                        p,
                        _f(v["ms"], ".2f"),
                        _x(v["vs_skia"]),
                        _f(v["mean_err"], ".4f"),
                        _f(v["max_err"], ".3f"),
                        _f(v["mean_err_overlap"], ".4f"),
                    ]
                )
        L.append(
            common.markdown_table(
                ["case", "lines", "peer", "ms", "vs skia", "mean err", "max err", "mean err (overlap)"],
                rows,
                "lrlrrrrr",
            )
        )
    sv = h.get("service")
    if sv:
        L += ["", "## Service (GET /v1/text, 16 px line; uvicorn, one worker, client on the same cores)", ""]
        L.append(
            common.markdown_table(
                ["server", "request", "concurrency", "req/s", "p50 ms", "p99 ms"],
                [
                    [
                        x["server"],
                        x["request"],
                        x["concurrency"],
                        f"{x['rps']:.0f}",
                        f"{x['p50_ms']:.2f}",
                        f"{x['p99_ms']:.2f}",
                    ]
                    for x in sv
                ],
                "llrrrr",
            )
        )
    return "\n".join(L)


# -- plots ---------------------------------------------------------------------------------------------


def write_plots(out_dir: Path, modules: dict, h: dict) -> list[str]:
    panels, files = [], []
    raster = (modules.get("raster") or {}).get("results") or {}
    for size in (16, 48):
        pts = (raster.get("time_vs_error") or {}).get(f"{size}px")
        if pts:
            panels.append((f"glyph raster, {size} px (us/glyph)", pts))
    scene = h.get("scene") if "error" not in (h.get("scene") or {}) else None
    scene_panels = []
    for case in SCENE_CASES:
        c = (scene or {}).get(case)
        if c:
            scene_panels.append(
                (
                    f"scene {case}: {c['triangles']} triangles, {c['canvas']}^2 (ms)",
                    [
                        {"label": p, "time": v["ms"] / 1e3, "error": v["mean_err"], "glyphmask": p.startswith("gm-")}
                        for p, v in c["peers"].items()
                    ],
                )
            )
    lines = h.get("lines") if "error" not in (h.get("lines") or {}) else None
    lines_panels = [
        (
            f"lines {case}: {c['lines']} lines (ms)",
            [
                {"label": p, "time": v["ms"] / 1e3, "error": v["mean_err"], "glyphmask": p.startswith("gm-")}
                for p, v in c["peers"].items()
            ],
        )
        for case, c in (lines or {}).items()
    ]
    if panels:
        files.append(str(plot.time_vs_error(out_dir / "time_vs_error_raster.png", panels, time_unit="us")))
    if lines_panels:
        files.append(
            str(
                plot.time_vs_error(
                    out_dir / "time_vs_error_lines.png",
                    lines_panels,
                    time_unit="ms",
                    error_label="mean abs error, premultiplied RGBA",
                )
            )
        )
    if scene_panels:
        files.append(
            str(
                plot.time_vs_error(
                    out_dir / "time_vs_error_scene.png",
                    scene_panels,
                    time_unit="ms",
                    error_label="mean abs error, premultiplied RGBA",
                )
            )
        )
    lines_head = [p for p in lines_panels if p[0].split(":")[0][len("lines ") :] in LINES_PLOT_CASES]
    if panels or scene_panels or lines_head:
        files.append(str(_combined_time_vs_error(out_dir / "time_vs_error.png", panels, scene_panels, lines_head)))
    cost = []
    if raster.get("timing_s_per_glyph"):
        series = {}
        for key, v in raster["timing_s_per_glyph"].items():
            size, peer = key.split("/", 1)
            series.setdefault(RASTER_LABEL.get(peer, peer), []).append((int(size), v["median"] * 1e6))
        cost.append(("glyph raster (uncached)", "glyph size (px per em)", "us per glyph", series))
    if scene:
        by_tri, by_canvas = {}, {}
        for case, c in scene.items():
            for p, v in c["peers"].items():
                if c["canvas"] == 1024 and re.fullmatch(r"\d+k", case):
                    by_tri.setdefault(p, []).append((c["triangles"], v["ms"]))
                if c["triangles"] == 10_000 and (case == "10k" or case.startswith("10k@")):
                    by_canvas.setdefault(p, []).append((c["canvas"], v["ms"]))
        if by_tri:
            cost.append(("random triangles on 1024^2", "triangles", "ms per render", by_tri))
        if any(len(v) > 1 for v in by_canvas.values()):
            cost.append(("10k triangles, geometry scaled with canvas", "canvas side (px)", "ms per render", by_canvas))
    if lines:
        by_n = {}
        for c in lines.values():
            if c["cap"] == "butt" and not c["hairline"] and not c["translucent"]:
                for p, v in c["peers"].items():
                    by_n.setdefault(p, []).append((c["lines"], v["ms"]))
        if any(len(v) > 1 for v in by_n.values()):
            cost.append(("random lines (butt, opaque, 1..4 px) on 1024^2", "lines", "ms per render", by_n))
    if cost:
        files.append(str(plot.cost_vs_size(out_dir / "cost_vs_size.png", cost)))
    return files


def _combined_time_vs_error(path: Path, raster_panels, scene_panels, lines_panels=()) -> Path:
    """The headline figure: the raster row (us/glyph) above the scene row (ms) and the lines row (ms), in one PNG.

    One figure per row because each row keeps its own time unit; the grid mesh is left to
    time_vs_error_scene.png, the other lines cases to time_vs_error_lines.png.
    """
    from PIL import Image

    parts = []
    tmp = []
    if raster_panels:
        tmp.append(plot.time_vs_error(path.with_suffix(".raster.tmp.png"), raster_panels, time_unit="us"))
    if scene_panels:
        keep = [p for p in scene_panels if not p[0].startswith("scene grid")][:3] or scene_panels[:3]
        tmp.append(
            plot.time_vs_error(
                path.with_suffix(".scene.tmp.png"),
                keep,
                time_unit="ms",
                error_label="mean abs error, premultiplied RGBA",
            )
        )
    if lines_panels:
        tmp.append(
            plot.time_vs_error(
                path.with_suffix(".lines.tmp.png"),
                list(lines_panels),
                time_unit="ms",
                error_label="mean abs error, premultiplied RGBA",
            )
        )
    for f in tmp:
        with Image.open(f) as im:
            parts.append(im.convert("RGB"))
    w = max(p.width for p in parts)
    out = Image.new("RGB", (w, sum(p.height for p in parts)), "white")
    y = 0
    for p in parts:
        out.paste(p, (0, y))
        y += p.height
    out.save(path, optimize=True)
    for f in tmp:
        f.unlink()
    return path


# -- main ----------------------------------------------------------------------------------------------


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="glyphmask bench all", description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="every module's quick mode (under 3 minutes on 2 cores)")
    ap.add_argument("--out", default=str(DEFAULT_OUT), help="output folder (one sub-folder per module)")
    ap.add_argument("--only", nargs="+", choices=list(MODULES), default=None, help="run only these modules")
    ap.add_argument("--docs", default=None, help=f"copy the headline plots and table here (default {DOCS})")
    ap.add_argument("--no-docs", action="store_true", help="copy nothing into docs/")
    ap.add_argument(
        "--merge-only",
        action="store_true",
        help="run nothing: merge, tabulate and plot the module results already in --out",
    )
    args = ap.parse_args(argv)
    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    info = common.machine_info(
        [
            "glyphmask",
            "numpy",
            "numba",
            "fonttools",
            "uharfbuzz",
            "freetype-py",
            "skia-python",
            "blend2d-py",
            "resvg_py",
            "pillow",
            "matplotlib",
            "fastapi",
            "uvicorn",
        ]
    )
    prev = out_dir / "results.json"
    prev = json.loads(prev.read_text(encoding="utf-8")) if args.merge_only and prev.exists() else {}
    modules = {}
    for name in args.only or MODULES:
        if args.merge_only:
            modules[name] = load_module(name, out_dir)
            was = (prev.get("modules") or {}).get(name) or {}
            if modules[name]["status"] == "ok" and was:  # keep how it ran: argv, wall time, status
                modules[name].update({k: was.get(k) for k in ("status", "rc", "argv", "wall_s", "message")})
        else:
            modules[name] = run_module(name, out_dir, args.quick)
    info["loadavg_end"] = list(os.getloadavg())
    info["wall_s"] = time.perf_counter() - t0
    if prev.get("machine"):  # --merge-only: the figures are the earlier run's, so are its machine and load
        info = {**prev["machine"], "merged_again_utc": info["time_utc"]}
    h = headline(modules)
    md_head = headline_markdown(h, modules, info)
    try:
        plots = write_plots(out_dir, modules, h)
    except ImportError as e:  # matplotlib missing: tables still written
        print(f"plots skipped: {e}", file=sys.stderr)
        plots = []
    md = (
        md_head
        + "\n\n"
        + "\n\n".join(f"<!-- bench {n} -->\n{m.get('markdown') or ''}" for n, m in modules.items() if m.get("markdown"))
    )
    data = {
        "machine": info,
        "quick": prev.get("quick") if args.merge_only else args.quick,
        "headline": h,
        "plots": plots,
        "modules": {n: {k: v for k, v in m.items() if k != "markdown"} for n, m in modules.items()},
    }
    jp, mp = common.write_results(out_dir, data, md)
    docs = None if args.no_docs else Path(args.docs) if args.docs else DOCS if DOCS.parent.is_dir() else None
    if docs is not None:
        docs.mkdir(parents=True, exist_ok=True)
        for f in plots:
            if Path(f).name in HEADLINE_PLOTS:
                shutil.copyfile(f, docs / Path(f).name)
        (docs / "headline.md").write_text(md_head.rstrip() + "\n", encoding="utf-8")
    print("\n" + md_head)
    print(
        f"\nwrote {jp}, {mp}, {len(plots)} plots into {out_dir}"
        + (f"; headline copied to {docs}" if docs else "")
        + f" ({info['wall_s']:.0f} s)"
    )
    return 0 if all(m["status"] == "ok" for m in modules.values()) else 1


if __name__ == "__main__":
    sys.exit(main())

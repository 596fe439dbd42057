"""Bidi cost: paragraph levels (glyphmask.bidi through shaping's _base_level/_bidi_levels) and a whole
uncached layout of mixed-direction lines, optionally side by side with another glyphmask checkout.

    python bench/bidi.py [--baseline DIR] [--reps 7] [--out DIR]

``--baseline DIR`` imports DIR/glyphmask as a second package (``gm_baseline``) in this process, so a
checkout of the code before a change runs interleaved with the current one and every ratio comes
from one run (bench/README.md's method). Per case and peer: the median us per call.
Writes results_bidi.json and results_bidi.md (common.write_results) into --out.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import sys
from pathlib import Path

try:  # imported as part of a package (e.g. bench.bidi)
    from . import common
except ImportError:  # run as a script: python bench/bidi.py
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import common

import glyphmask.layout
import glyphmask.shaping

HERE = Path(__file__).resolve().parent
ARABIC = "\u0645\u0641\u062a\u0627\u062d \u0645\u0639\u0627\u064a\u064a\u0631 \u0627\u0644\u0648\u064a\u0628"
CASES = {
    # name: (text, what it shows)
    "mixed line": (f"The title is {ARABIC} (2024) in Arabic, page 12.", "LTR paragraph, one Arabic run, numbers"),
    "hebrew brackets": ("\u05e9\u05dc\u05d5\u05dd (abc) def", "the issue's case: RTL paragraph, N0"),
    "non-ASCII LTR": (
        "Caf\u00e9 na\u00efve r\u00e9sum\u00e9 \u2014 d\u00e9j\u00e0 vu, 50 \u20ac, stra\u00dfe.",
        "no RTL character: fast path",
    ),
    "mixed paragraph": (
        (f"The title is {ARABIC} (2024) in Arabic, page 12. " * 40).strip(),
        "2,000 characters of the mixed line",
    ),
}


def load_baseline(root: str):
    """DIR/glyphmask imported as the package gm_baseline (its modules import each other relatively)."""
    pkg = Path(root).resolve() / "glyphmask"
    spec = importlib.util.spec_from_file_location(
        "gm_baseline", pkg / "__init__.py", submodule_search_locations=[str(pkg)]
    )
    if spec is None or not (pkg / "shaping.py").exists():
        raise SystemExit(f"--baseline: got {root!r}, expected a checkout with glyphmask/shaping.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules["gm_baseline"] = mod
    spec.loader.exec_module(mod)
    return importlib.import_module("gm_baseline.shaping"), importlib.import_module("gm_baseline.layout")


def _levels_fn(shaping, text):
    def run():
        base = shaping._base_level(text, None)
        return shaping._bidi_levels(text, base)

    return run


def _layout_fn(shaping, layout, text, fallback):
    font = shaping.default_font()
    fb = [shaping.resolve_font(fallback)]

    def run():
        shaping.clear_shaping_cache()
        layout.clear_layout_cache()
        return layout.layout_text(text, font, 16, fallback=fb, max_width=400)

    return run


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="glyphmask bench bidi", description=__doc__.split("\n")[0])
    ap.add_argument("--baseline", default=None, help="a glyphmask checkout to run side by side (e.g. before a change)")
    ap.add_argument("--reps", type=int, default=7)
    ap.add_argument("--out", default=str(HERE / "out" / "bidi"))
    args = ap.parse_args(argv)
    peers = {"current": (glyphmask.shaping, glyphmask.layout)}
    if args.baseline:
        peers = {"baseline": load_baseline(args.baseline), **peers}
    entries = []
    for case, (text, _) in CASES.items():
        for peer, (shaping, layout) in peers.items():
            entries.append(common.Entry(key=f"levels|{case}|{peer}", fn=_levels_fn(shaping, text)))
            entries.append(
                common.Entry(
                    key=f"layout|{case}|{peer}", fn=_layout_fn(shaping, layout, text, "NotoSansArabic-Regular")
                )
            )
    samples = common.run_interleaved(entries, reps=args.reps)
    stats = {k: common.summarize(v) for k, v in samples.items()}
    rows = []
    for what in ("levels", "layout"):
        for case, (text, note) in CASES.items():
            row = [what, case, len(text)]
            for peer in peers:
                row.append(common.fmt_us(stats[f"{what}|{case}|{peer}"]["median"]))
            if "baseline" in peers:
                r = common.paired_ratios(samples[f"{what}|{case}|current"], samples[f"{what}|{case}|baseline"])
                row.append(common.fmt_ratio(r["ratio"]))
            rows.append(row + [note])
    headers = (
        ["stage", "case", "chars", *[f"{p} us" for p in peers]]
        + (["current / baseline"] if "baseline" in peers else [])
        + ["note"]
    )
    md = (
        "levels: shaping._base_level + _bidi_levels (the paragraph's bidi levels); layout: layout_text of "
        "the text, caches cleared, max_width 400 px, DejaVu Sans + Noto Sans Arabic at 16 px. "
        f"Median of {args.reps} interleaved repetitions.\n\n"
        + common.markdown_table(headers, rows, "llr" + "r" * (len(headers) - 4) + "l")
    )
    print(md)
    common.write_results(
        args.out,
        {
            "machine": common.machine_info(["numpy", "numba", "uharfbuzz"]),
            "samples": samples,
            "stats": stats,
            "rows": rows,
            "headers": headers,
        },
        md,
        stem="results_bidi",
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

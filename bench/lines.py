"""Lines benchmark: anti-aliased line segments, glyphmask render_scene (table / exact) vs Skia drawLine and tiny-skia.

    python bench/lines.py [--quick] [--reps N] [--out DIR] [--error-lines N] [--no-skia] [--no-tiny-skia]

Cases (1024 x 1024, source-over onto a transparent canvas): N random line
segments (centre uniform on the canvas, length log-uniform in 4..64 px, angle
uniform), width uniform in 1..4 px, cap butt or round, colours opaque (alpha
1) or translucent (alpha 0.3..0.8), N = 1,000 and 10,000; and hairlines,
width uniform in 0.25..1 px. --quick: 1k butt opaque, 1k round translucent,
10k butt opaque, 10k round translucent, 10k hairlines; the full run adds the
other cap / colour pairs and 1k hairlines.

Peers, side by side in one process, interleaved repetitions (for rep: for
case: for peer), medians (see bench/README.md):
- glyphmask render_scene of a prebuilt Scene of "line" items, edge_masks
  "exact" and "table" (includes stroking to quads and discs, edge setup,
  binning, shading and the straight-alpha RGBA8 image); "gm-dict": the same
  from the JSON-like dict of "line" items (loading and validation included);
  "gm-batch": from one "lines" batch item of numpy arrays; all on one thread
  (threads=1), and "gm-dict-cores" the dict scene on every core (threads=None);
- Skia (skia-python): canvas.drawLine per line with a prebuilt anti-aliased
  stroke Paint of the same width and cap, then surface.toarray(); widths
  below 1 px are passed as they are: Skia then draws an anti-aliased hairline
  with the alpha scaled by the width, the model glyphmask follows (1 px wide,
  alpha times width);
- tiny-skia through resvg-py: svg_to_bytes of Scene.to_svg() (<line> elements
  with stroke-width, stroke-linecap and stroke-opacity), so its time includes
  SVG parsing, usvg tree building and PNG encoding; tiny-skia treats
  stroke-width < 1 as a hairline with alpha scaled by the width, like Skia.

Error: mean and max absolute difference in premultiplied RGBA (0..1) over
pixels any image touches, against an exact reference, measured on a spaced
variant of each case: --error-lines lines (default 500) of the same length,
width, cap and colour distributions, placed by rejection so that no two
lines come within (r_i + r_j + 3) px of each other (r = half the drawn width
times sqrt 2, so square caps are covered too): no pixel is touched by two
lines, so the reference is each line's exact coverage times its alpha, with
no compositing model in it. A line's coverage is the exact area
(glyphmask.fill_batch, quality "area", float64 accumulation, float32 out) of
its stroke outline, one convex polygon built from the unsnapped end points:
the quad for butt caps, the quad extended by half the width for square caps,
the capsule for round caps (two half circles sampled with sagitta <= 1e-4
px; glyphmask's own round caps are exact discs). Widths
below 1 px use the hairline model: a 1 px wide outline with the alpha
multiplied by the width; for hairline cases the error against the true
width (a w px wide outline, unscaled alpha) is reported as well. Also
reported: the error on the timed (overlapping) scene against the per-line
exact coverages composited source-over in float64, in order (exact under
the coverage-as-alpha compositing model that every peer implements, as in
bench/scene.py).
"""

from __future__ import annotations

import argparse
import io
import math
import sys
from pathlib import Path

import numpy as np

try:
    from . import common
except ImportError:
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import common

import glyphmask  # noqa: F401  (sets the numba cache folder)
from glyphmask import fill_batch
from glyphmask.path import Path as GPath
from glyphmask.scene import Line, Scene, render_scene

HERE = Path(__file__).resolve().parent
SIZE = 1024
LENGTHS = (4.0, 64.0)
WIDTHS = (1.0, 4.0)
HAIR_WIDTHS = (0.25, 1.0)
REF_TOLERANCE = 1e-4
PEERS = ("gm-exact", "gm-table", "gm-dict", "gm-dict-cores", "gm-batch", "skia", "tiny-skia")


# -- cases ------------------------------------------------------------------------------


def case_list(quick: bool) -> list[dict]:
    """name, lines, cap, translucent, hairline."""
    spec = [
        (1000, "butt", False, False),
        (1000, "round", True, False),
        (10_000, "butt", False, False),
        (10_000, "round", True, False),
        (10_000, "butt", False, True),
    ]
    if not quick:
        spec += [
            (1000, "butt", True, False),
            (1000, "round", False, False),
            (10_000, "butt", True, False),
            (10_000, "round", False, False),
            (1000, "butt", False, True),
        ]
    out = []
    for n, cap, alpha, hair in spec:
        name = f"{n // 1000}k-{'hair-' if hair else ''}{cap}-{'alpha' if alpha else 'opaque'}"
        out.append({"name": name, "lines": n, "cap": cap, "translucent": alpha, "hairline": hair, "canvas": SIZE})
    order = {c["name"]: i for i, c in enumerate(out)}
    return sorted(out, key=lambda c: (c["lines"], c["hairline"], order[c["name"]]))


def _colours(rng, n: int, translucent: bool) -> np.ndarray:
    rgb = rng.integers(0, 256, (n, 3)) / 255
    a = rng.integers(77, 205, (n, 1)) / 255 if translucent else np.ones((n, 1))
    return np.concatenate([rgb, a], 1)


def _geometry(rng, n: int, hairline: bool):
    length = 10 ** rng.uniform(math.log10(LENGTHS[0]), math.log10(LENGTHS[1]), n)
    ang = rng.uniform(0, 2 * np.pi, n)
    lo, hi = HAIR_WIDTHS if hairline else WIDTHS
    width = rng.uniform(lo, hi, n)
    d = 0.5 * length[:, None] * np.stack([np.cos(ang), np.sin(ang)], 1)
    return d, width


def random_lines(case: dict, seed: int):
    """(p0 (n, 2), p1 (n, 2), width (n,), rgba (n, 4)): overlapping random segments."""
    rng = np.random.default_rng(seed)
    n = case["lines"]
    d, width = _geometry(rng, n, case["hairline"])
    c = rng.uniform(0, SIZE, (n, 2))
    return c - d, c + d, width, _colours(rng, n, case["translucent"])


def _seg_dist(p0, p1, q0, q1) -> np.ndarray:
    """Distance between segment (p0, p1) (shape (2,)) and each segment (q0[k], q1[k])."""

    def point_seg(p, a, b):
        ab = b - a
        t = np.clip(((p - a) * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-300), 0, 1)
        return np.hypot(*(a + t[..., None] * ab - p).T)

    d = np.minimum.reduce(
        [
            point_seg(p0, q0, q1),
            point_seg(p1, q0, q1),
            point_seg(q0, p0[None], p1[None]),
            point_seg(q1, p0[None], p1[None]),
        ]
    )

    def orient(a, b, c):
        return (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1]) - (b[..., 1] - a[..., 1]) * (c[..., 0] - a[..., 0])

    cross = ((orient(p0, p1, q0) > 0) != (orient(p0, p1, q1) > 0)) & (
        (orient(q0, q1, p0[None]) > 0) != (orient(q0, q1, p1[None]) > 0)
    )
    return np.where(cross, 0.0, d)


def spaced_lines(case: dict, count: int, seed: int):
    """Like random_lines, ``count`` of them, no pixel shared by two lines (rejection sampling; see the docstring)."""
    rng = np.random.default_rng(seed)
    P0, P1, W = np.zeros((count, 2)), np.zeros((count, 2)), np.zeros(count)
    k = tries = 0
    while k < count and tries < 200 * count:
        tries += 1
        d, w = _geometry(rng, 1, case["hairline"])
        d, w = d[0], float(w[0])
        m = abs(d).max() + 4
        c = rng.uniform(m, SIZE - m, 2)
        a, b = c - d, c + d
        r = max(w, 1.0) / 2 * math.sqrt(2)
        if k and (_seg_dist(a, b, P0[:k], P1[:k]) <= r + np.maximum(W[:k], 1.0) / 2 * math.sqrt(2) + 3).any():
            continue
        P0[k], P1[k], W[k] = a, b, w
        k += 1
    return P0[:k], P1[:k], W[:k], _colours(rng, k, case["translucent"])


def json_color(rgba) -> list:
    """A straight RGBA (0..1) colour as JSON gives it: 0..255 channels, alpha a float in 0..1."""
    return [round(rgba[0] * 255), round(rgba[1] * 255), round(rgba[2] * 255), float(rgba[3])]


def line_dicts(P0, P1, W, rgba, cap: str) -> dict:
    """The scene as the JSON-like data a service client or Python user passes: one "line" dict per segment."""
    items = [
        {"type": "line", "from": a, "to": b, "width": w, "cap": cap, "color": json_color(c)}
        for a, b, w, c in zip(P0.tolist(), P1.tolist(), W.tolist(), rgba.tolist())
    ]
    return {"width": SIZE, "height": SIZE, "items": items}


def line_batch(P0, P1, W, rgba, cap: str) -> dict:
    """The scene as one "lines" batch item of numpy arrays."""
    cols = rgba  # a float array is read as 0..1 channels (an integer one as 0..255)
    return {
        "width": SIZE,
        "height": SIZE,
        "items": [{"type": "lines", "segments": np.stack([P0, P1], axis=1), "widths": W, "cap": cap, "colors": cols}],
    }


def build_scene(P0, P1, W, rgba, cap: str) -> Scene:
    return Scene(
        SIZE,
        SIZE,
        [
            Line(tuple(a), tuple(b), float(w), cap, tuple(c))
            for a, b, w, c in zip(P0.tolist(), P1.tolist(), W.tolist(), rgba.tolist())
        ],
    )


# -- the exact reference ------------------------------------------------------------------


def stroke_outline(p0, p1, width: float, cap: str, tolerance: float = REF_TOLERANCE) -> np.ndarray:
    """The stroke of one segment as one convex polygon (K, 2): quad, extended quad or capsule."""
    p0, p1 = np.asarray(p0, np.float64), np.asarray(p1, np.float64)
    d = p1 - p0
    u = d / math.hypot(*d)
    n = np.array([-u[1], u[0]])
    h = 0.5 * width
    if cap != "round":
        a, b = (p0 - u * h, p1 + u * h) if cap == "square" else (p0, p1)
        return np.array([a + n * h, b + n * h, b - n * h, a - n * h])
    step = 2 * math.acos(max(1.0 - tolerance / h, -1.0))  # chord angle with sagitta <= tolerance
    t = np.linspace(0, np.pi, max(2, math.ceil(np.pi / step)) + 1)[:, None]
    end = p1 + h * (np.cos(t) * n + np.sin(t) * u)  # +n -> +u -> -n around p1
    start = p0 - h * (np.cos(t) * n + np.sin(t) * u)  # -n -> -u -> +n around p0
    return np.concatenate([end, start])


def reference(P0, P1, W, rgba, cap: str, hairline_model: bool = True) -> np.ndarray:
    """(H, W, 4) float64 premultiplied: each line's exact coverage times alpha, source-over in order.

    hairline_model: widths below 1 px are 1 px wide with alpha times width (what the peers draw);
    False: the true width.
    """
    polys, sizes, boxes, cols = [], [], [], []
    for a, b, w, c in zip(P0, P1, W, rgba):
        c = np.array(c, np.float64)
        if hairline_model and w < 1.0:
            w, c[3] = 1.0, c[3] * w
        poly = stroke_outline(a, b, w, cap)
        x0, y0 = poly.min(0)
        x1, y1 = poly.max(0)
        left, top = max(int(math.floor(x0)), 0), max(int(math.floor(y0)), 0)
        right, bottom = min(int(math.ceil(x1)), SIZE), min(int(math.ceil(y1)), SIZE)
        if right <= left or bottom <= top:
            continue
        polys.append(GPath.from_polygons([poly - (left, top)]))
        sizes.append((right - left, bottom - top))
        boxes.append((top, bottom, left, right))
        cols.append(c)
    covs = fill_batch(polys, sizes, quality="area")
    out = np.zeros((SIZE, SIZE, 4))
    for cov, (top, bottom, left, right), c in zip(covs, boxes, cols):
        k = cov.astype(np.float64) * c[3]
        region = out[top:bottom, left:right]
        keep = (1.0 - k)[..., None]
        region[..., :3] = c[:3] * k[..., None] + region[..., :3] * keep
        region[..., 3] = k + region[..., 3] * keep[..., 0]
    return out


def premultiplied(rgba8: np.ndarray) -> np.ndarray:
    x = rgba8.astype(np.float64) / 255.0
    x[..., :3] *= x[..., 3:4]
    return x


def error(img: np.ndarray, ref: np.ndarray) -> dict:
    touched = (img[..., 3] > 0) | (ref[..., 3] > 1e-9)
    d = np.abs(img - ref)[touched]
    return {
        "mean": float(d.mean()) if d.size else 0.0,
        "max": float(d.max()) if d.size else 0.0,
        "pixels": int(touched.sum()),
    }


# -- peers --------------------------------------------------------------------------------


def skia_lines(P0, P1, W, rgba, cap: str):
    import skia

    caps = {"butt": skia.Paint.kButt_Cap, "round": skia.Paint.kRound_Cap, "square": skia.Paint.kSquare_Cap}
    surface = skia.Surface(SIZE, SIZE)
    calls = []
    for a, b, w, c in zip(P0.tolist(), P1.tolist(), W.tolist(), rgba.tolist()):
        paint = skia.Paint(
            AntiAlias=True,
            Color=skia.Color4f(*c).toColor(),
            Style=skia.Paint.kStroke_Style,
            StrokeWidth=w,
            StrokeCap=caps[cap],
        )
        calls.append((a[0], a[1], b[0], b[1], paint))

    def run():
        canvas = surface.getCanvas()
        canvas.clear(skia.ColorTRANSPARENT)
        draw = canvas.drawLine
        for x0, y0, x1, y1, paint in calls:
            draw(x0, y0, x1, y1, paint)
        return surface.toarray(colorType=skia.kRGBA_8888_ColorType)  # straight (unpremultiplied) RGBA

    return run


def tiny_skia(svg: str, failures: list):
    import resvg_py
    from PIL import Image as PILImage

    def run():
        try:
            return bytes(resvg_py.svg_to_bytes(svg_string=svg, skip_system_fonts=True))
        except BaseException as e:  # resvg panics are BaseExceptions (pyo3 PanicException)
            if isinstance(e, KeyboardInterrupt):
                raise
            failures.append(f"{type(e).__name__}: {e}"[:200])
            return e

    def image():
        png = run()
        if not isinstance(png, bytes):
            return None
        return np.asarray(PILImage.open(io.BytesIO(png)).convert("RGBA"))

    return run, image


def peer_runners(P0, P1, W, rgba, cap, sc: Scene, args, failures: list) -> dict:
    """{peer: (timed fn, fn -> straight RGBA8 image or None)}."""
    out = {}
    for mode in ("exact", "table"):

        def fn(m=mode):
            return render_scene(sc, edge_masks=m, threads=1).array

        out[f"gm-{mode}"] = (fn, fn)
    d, b = line_dicts(P0, P1, W, rgba, cap), line_batch(P0, P1, W, rgba, cap)
    out["gm-dict"] = (lambda: render_scene(d, threads=1).array,) * 2  # loading (validation) included
    out["gm-dict-cores"] = (lambda: render_scene(d, threads=None).array,) * 2  # every core (tile rows)
    out["gm-batch"] = (lambda: render_scene(b, threads=1).array,) * 2
    if not args.no_skia:
        try:
            fn = skia_lines(P0, P1, W, rgba, cap)
            out["skia"] = (fn, fn)
        except ImportError:
            pass
    if not args.no_tiny_skia:
        try:
            run, image = tiny_skia(sc.to_svg(), failures)
            out["tiny-skia"] = (run, image)
        except ImportError:
            pass
    return out


# -- main -----------------------------------------------------------------------------------


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="glyphmask bench lines", description=__doc__.split("\n")[0])
    ap.add_argument(
        "--quick", action="store_true", help="5 cases (1k/10k, butt/round, opaque/translucent, hairline), 3 reps"
    )
    ap.add_argument("--reps", type=int, default=None)
    ap.add_argument("--out", default=str(HERE / "out" / "lines"))
    ap.add_argument("--error-lines", type=int, default=500, help="lines in each spaced error scene (default 500)")
    ap.add_argument("--cases", nargs="+", default=None, help="run only these case names")
    ap.add_argument("--no-skia", action="store_true")
    ap.add_argument("--no-tiny-skia", action="store_true")
    args = ap.parse_args(argv)
    reps = args.reps or (3 if args.quick else 5)
    cases = case_list(args.quick)
    if args.cases:
        unknown = set(args.cases) - {c["name"] for c in cases}
        if unknown:
            ap.error(f"--cases: unknown {sorted(unknown)}; expected some of {[c['name'] for c in cases]}")
        cases = [c for c in cases if c["name"] in args.cases]

    entries, errors, errors_overlap, errors_true, failures = [], {}, {}, {}, []
    for ci, case in enumerate(cases):
        name, cap = case["name"], case["cap"]
        # the timed scene: overlapping random segments; error against the source-over model reference
        P0, P1, W, rgba = random_lines(case, seed=1000 + ci)
        sc = build_scene(P0, P1, W, rgba, cap)
        ref = reference(P0, P1, W, rgba, cap)
        peers = peer_runners(P0, P1, W, rgba, cap, sc, args, failures)
        for peer, (_fn, image) in list(peers.items()):
            img = image()
            if img is None:  # tiny-skia failed: leave it out of the timing too
                del peers[peer]
                continue
            errors_overlap[(name, peer)] = error(premultiplied(img), ref)
        for peer, (fn, _) in peers.items():
            entries.append(common.Entry((name, peer), fn, items=1))
        # the spaced scene: no shared pixels, exact reference
        S0, S1, SW, srgba = spaced_lines(case, args.error_lines, seed=2000 + ci)
        ssc = build_scene(S0, S1, SW, srgba, cap)
        sref = reference(S0, S1, SW, srgba, cap)
        tref = reference(S0, S1, SW, srgba, cap, hairline_model=False) if case["hairline"] else None
        for peer, (_, image) in peer_runners(S0, S1, SW, srgba, cap, ssc, args, failures).items():
            if peer in ("gm-dict", "gm-dict-cores", "gm-batch"):  # gm-exact's image: timed, not re-measured
                continue
            img = image()
            if img is None:
                continue
            p = premultiplied(img)
            errors[(name, peer)] = error(p, sref)
            if tref is not None:
                errors_true[(name, peer)] = error(p, tref)
        case["spaced_lines"] = len(S0)
        print(
            f"prepared {name}: {case['lines']} lines ({len(S0)} spaced for the error), peers {', '.join(peers)}",
            file=sys.stderr,
        )

    # every entry already ran once above (its error image: numba compilation, caches), so one warm-up call is enough
    results = common.run_interleaved(
        entries,
        reps=reps,
        warmup=1,
        min_sample_s=0.003 if args.quick else 0.01,
        progress=lambda r, n: print(f"rep {r}/{n}", file=sys.stderr),
    )
    summary = {k: common.summarize(v) for k, v in results.items()}
    ratios = {}
    for (name, peer), v in results.items():
        base = results.get((name, "skia"))
        if base:
            ratios[(name, peer)] = common.paired_ratios(v, base)

    rows = []
    for case in cases:
        name = case["name"]
        for peer in PEERS:
            s = summary.get((name, peer))
            if s is None:
                continue
            e, eo = errors.get((name, peer), {}), errors_overlap.get((name, peer), {})
            r = ratios.get((name, peer), {}).get("ratio")
            rows.append(
                [
                    name,
                    case["lines"],
                    peer,
                    f"{s['median'] * 1e3:.2f}",
                    f"{s['min'] * 1e3:.2f}",
                    f"{s['max'] * 1e3:.2f}",
                    common.fmt_ratio(r),
                    common.fmt_err(e.get("mean")),
                    common.fmt_err(e.get("max"), 3),
                    common.fmt_err(eo.get("mean")),
                    common.fmt_err(eo.get("max"), 3),
                ]
            )
    md = [
        "## Lines benchmark (1024^2, ms per render, medians of interleaved repetitions)",
        "",
        "Widths 1..4 px (hair: 0.25..1 px, drawn 1 px wide with alpha x width), length 4..64 px; error: "
        "premultiplied RGBA vs exact per-line area coverage on a spaced, non-overlapping variant "
        f"({args.error_lines} lines), and on the timed overlapping scene vs per-line exact coverage "
        "composited source-over in float64.",
        "",
        common.markdown_table(
            [
                "case",
                "lines",
                "peer",
                "median ms",
                "min",
                "max",
                "vs skia",
                "mean err",
                "max err",
                "mean err (overlap)",
                "max err (overlap)",
            ],
            rows,
            "lrlrrrrrrrr",
        ),
        "",
        "tiny-skia's time includes SVG parsing and PNG encoding (resvg-py renders SVG to PNG bytes).",
        "",
    ]
    if errors_true:
        trows = [[k[0], k[1], common.fmt_err(v["mean"]), common.fmt_err(v["max"], 3)] for k, v in errors_true.items()]
        md += [
            "### Hairlines against the true width (a w px wide outline, alpha unscaled)",
            "",
            common.markdown_table(["case", "peer", "mean err", "max err"], trows),
            "",
        ]
    if failures:
        md += [f"tiny-skia failures: {len(failures)} (first: {failures[0]})", ""]
    text = "\n".join(md)
    print(text)
    data = {
        "machine": common.machine_info(["glyphmask", "numpy", "numba", "skia-python", "resvg_py"]),
        "config": {
            "quick": args.quick,
            "reps": reps,
            "canvas": SIZE,
            "lengths": LENGTHS,
            "widths": WIDTHS,
            "hair_widths": HAIR_WIDTHS,
            "error_lines": args.error_lines,
            "reference_round_cap_sagitta": REF_TOLERANCE,
        },
        "cases": {c["name"]: c for c in cases},
        "summary": summary,
        "samples": results,
        "ratios_vs_skia": ratios,
        "errors": errors,
        "errors_overlap": errors_overlap,
        "errors_true_width": errors_true,
        "tiny_skia_failures": failures,
    }
    common.write_results(args.out, data, text)
    return 0


if __name__ == "__main__":
    sys.exit(main())

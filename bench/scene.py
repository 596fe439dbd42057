"""Scene benchmark: random triangles and a grid mesh, glyphmask (table / exact, with / without tiles) vs Skia and tiny-skia.

    python bench/scene.py [--quick] [--reps N] [--out DIR] [--no-skia] [--no-tiny-skia]

Cases: 1k, 10k and 100k random triangles of mixed sizes (circumradius
log-uniform in 1..100 px, random colours, alpha 0.5..1) on 1024 x 1024; a
100 x 100 grid mesh (20,000 jittered triangles, one opaque colour each); the
10k case at 64 samples ("10k-64s", glyphmask only); and
10k triangles on 512^2, 1024^2 and 2048^2 (geometry scaled with the canvas) to
show how cost grows with canvas size. Everything is composited source-over
onto a transparent canvas.

Peers, side by side in one process, interleaved repetitions (for rep: for
case: for peer), medians (see bench/README.md):
- glyphmask render_scene of a prebuilt Scene, on one thread (threads=1; "-cores": threads=None, tile
  rows on every core) (includes building edges,
  binning, shading and the straight-alpha RGBA8 image), edge_masks "table" and
  "exact", with tile / pixel skipping and without (tiling=False: every pixel of
  every bounding box evaluates every edge at every sample); "gm-dict": the
  same from the JSON-like dict of "triangle" items a client passes (loading and
  validation included); "gm-batch": from one "triangles" batch item of numpy
  arrays (random-triangle cases);
- Skia (skia-python): one prebuilt skia.Path per triangle, drawPath with an
  anti-aliased paint, then surface.toarray(); and one drawVertices call
  (triangle soup with per-vertex colours; Skia does not anti-alias vertices);
- tiny-skia through resvg-py: svg_to_bytes of the scene's SVG (Scene.to_svg),
  so its time includes SVG parsing, usvg tree building and PNG encoding.

Error: mean and max absolute difference in premultiplied RGBA (0..1) over
pixels any image touches, against a reference made of exact per-triangle area
coverage (polygon clipping per pixel, float64, unsnapped vertices)
composited source-over in float64.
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

# isort: split
import numba  # noqa: E402  (after glyphmask, which chooses numba's cache folder)

from glyphmask import config
from glyphmask.scene import Mesh, Scene, Stats, Triangle, render_scene

# No on-disk cache for the benchmark's own kernels: this file runs both as bench/scene.py and as
# bench.scene, and numba's cache (keyed by file) pickles the module name it compiled under.
jit = numba.njit(nogil=True)

HERE = Path(__file__).resolve().parent


# -- cases ----------------------------------------------------------------------------


def random_triangles(n: int, size: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(n, 3, 2) triangles, mixed sizes, and (n, 4) straight RGBA colours with alpha 0.5..1."""
    rng = np.random.default_rng(seed)
    scale = size / 1024
    c = rng.uniform(0, size, (n, 1, 2))
    r = scale * 10 ** rng.uniform(0, 2, (n, 1, 1))
    ang = rng.uniform(0, 2 * np.pi, (n, 3))
    tris = c + r * np.stack([np.cos(ang), np.sin(ang)], -1)
    rgba = np.concatenate([rng.integers(0, 256, (n, 3)) / 255, rng.integers(128, 256, (n, 1)) / 255], 1)
    return tris, rgba


def grid_mesh(cells: int, size: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    xs = np.linspace(0, size, cells + 1)
    V = np.stack(np.meshgrid(xs, xs), -1).reshape(-1, 2)
    inner = (V > 0).all(1) & (V < size).all(1)
    V[inner] += rng.uniform(-0.3, 0.3, (inner.sum(), 2)) * size / cells
    a = (np.arange(cells)[None, :] + (cells + 1) * np.arange(cells)[:, None]).reshape(-1)
    T = np.concatenate([np.stack([a, a + 1, a + cells + 2], 1), np.stack([a, a + cells + 2, a + cells + 1], 1)])
    rgba = np.concatenate([rng.integers(0, 256, (len(T), 3)) / 255, np.ones((len(T), 1))], 1)
    return V, T, rgba


# -- the exact reference ------------------------------------------------------------------


@jit
def _clip_area(px, py, n, x0, y0, x1, y1, bx, by, cx, cy):
    """Area of the polygon (px, py)[:n] clipped to the box; bx.. are scratch."""
    # four Sutherland-Hodgman passes: x >= x0, x <= x1, y >= y0, y <= y1
    for side in range(4):
        m = 0
        for k in range(n):
            ax, ay = px[k - 1 if k > 0 else n - 1], py[k - 1 if k > 0 else n - 1]
            qx, qy = px[k], py[k]
            if side == 0:
                da, dq = ax - x0, qx - x0
            elif side == 1:
                da, dq = x1 - ax, x1 - qx
            elif side == 2:
                da, dq = ay - y0, qy - y0
            else:
                da, dq = y1 - ay, y1 - qy
            if dq >= 0:
                if da < 0:
                    t = da / (da - dq)
                    bx[m], by[m] = ax + t * (qx - ax), ay + t * (qy - ay)
                    m += 1
                bx[m], by[m] = qx, qy
                m += 1
            elif da >= 0:
                t = da / (da - dq)
                bx[m], by[m] = ax + t * (qx - ax), ay + t * (qy - ay)
                m += 1
        for k in range(m):
            px[k], py[k] = bx[k], by[k]
        n = m
        if n == 0:
            return 0.0
    s = 0.0
    for k in range(n):
        j = k - 1 if k > 0 else n - 1
        s += px[j] * py[k] - px[k] * py[j]
    return abs(0.5 * s)


@jit
def reference_over(tris, rgba, W, H, out):
    """out (H, W, 4) float64 premultiplied: exact-area coverage of each triangle, source-over in order."""
    px, py = np.zeros(16), np.zeros(16)
    bx, by = np.zeros(16), np.zeros(16)
    for t in range(len(tris)):
        xmin = max(int(math.floor(min(tris[t, 0, 0], tris[t, 1, 0], tris[t, 2, 0]))), 0)
        xmax = min(int(math.ceil(max(tris[t, 0, 0], tris[t, 1, 0], tris[t, 2, 0]))), W)
        ymin = max(int(math.floor(min(tris[t, 0, 1], tris[t, 1, 1], tris[t, 2, 1]))), 0)
        ymax = min(int(math.ceil(max(tris[t, 0, 1], tris[t, 1, 1], tris[t, 2, 1]))), H)
        a = rgba[t, 3]
        for i in range(ymin, ymax):
            for j in range(xmin, xmax):
                for k in range(3):
                    px[k], py[k] = tris[t, k, 0], tris[t, k, 1]
                c = _clip_area(px, py, 3, j, i, j + 1.0, i + 1.0, bx, by, px, py) if True else 0.0
                if c <= 0:
                    continue
                f = 1.0 - a * c
                for ch in range(3):
                    out[i, j, ch] = rgba[t, ch] * a * c + out[i, j, ch] * f
                out[i, j, 3] = a * c + out[i, j, 3] * f


def premultiplied(rgba8: np.ndarray, premul: bool = False) -> np.ndarray:
    x = rgba8.astype(np.float64) / 255.0
    if not premul:
        x[..., :3] *= x[..., 3:4]
    return x


def error(img: np.ndarray, ref: np.ndarray) -> dict:
    touched = (img[..., 3] > 0) | (ref[..., 3] > 1e-9)
    d = np.abs(img - ref)[touched]
    return {"mean": float(d.mean()) if d.size else 0.0, "max": float(d.max()) if d.size else 0.0}


# -- peers --------------------------------------------------------------------------------


def skia_paths(tris, rgba, W, H):
    import skia

    surface = skia.Surface(W, H)
    paths, paints = [], []
    for t, c in zip(tris.tolist(), rgba.tolist()):
        p = skia.Path()
        p.moveTo(*t[0])
        p.lineTo(*t[1])
        p.lineTo(*t[2])
        p.close()
        paths.append(p)
        paints.append(skia.Paint(AntiAlias=True, Color=skia.Color4f(*c).toColor()))

    def run():
        canvas = surface.getCanvas()
        canvas.clear(skia.ColorTRANSPARENT)
        for p, q in zip(paths, paints):
            canvas.drawPath(p, q)
        return surface.toarray(colorType=skia.kRGBA_8888_ColorType)

    return run


def skia_vertices(tris, rgba, W, H):
    import skia

    surface = skia.Surface(W, H)
    pts = [skia.Point(x, y) for x, y in tris.reshape(-1, 2).tolist()]
    cols = [skia.Color4f(*c).toColor() for c in np.repeat(rgba, 3, axis=0).tolist()]
    verts = skia.Vertices.MakeCopy(skia.Vertices.kTriangles_VertexMode, pts, None, cols)
    paint = skia.Paint(Color=skia.ColorWHITE)

    def run():
        canvas = surface.getCanvas()
        canvas.clear(skia.ColorTRANSPARENT)
        canvas.drawVertices(verts, paint, skia.BlendMode.kDst)  # vertex colours as they are
        return surface.toarray(colorType=skia.kRGBA_8888_ColorType)

    return run


def tiny_skia(svg: str):
    import resvg_py
    from PIL import Image as PILImage

    def run():
        try:
            return bytes(resvg_py.svg_to_bytes(svg_string=svg))
        except BaseException as e:  # resvg panics are BaseExceptions
            return e

    def image():
        png = run()
        if not isinstance(png, bytes):
            return None
        return np.asarray(PILImage.open(io.BytesIO(png)).convert("RGBA"))

    return run, image


def json_colors(rgba: np.ndarray) -> list:
    """Straight RGBA (0..1) as JSON gives it: [r, g, b] 0..255 and alpha a float in 0..1."""
    return [[round(c[0] * 255), round(c[1] * 255), round(c[2] * 255), float(c[3])] for c in rgba.tolist()]


def scene_dict(tris, rgba, W, H) -> dict:
    """The scene as the JSON-like data a service client or Python user passes: one "triangle" dict each."""
    return {
        "width": W,
        "height": H,
        "items": [{"type": "triangle", "points": t, "color": c} for t, c in zip(tris.tolist(), json_colors(rgba))],
    }


def scene_batch(tris, rgba, W, H) -> dict:
    """The scene as one "triangles" batch item of numpy arrays."""
    cols = rgba  # a float array is read as 0..1 channels (an integer one as 0..255)
    return {"width": W, "height": H, "items": [{"type": "triangles", "points": tris, "colors": cols}]}


def build_scene(tris, rgba, W, H, mesh=None) -> Scene:
    if mesh is not None:
        V, T, cols = mesh
        return Scene(W, H, [Mesh(V, T, cols, None)])
    return Scene(W, H, [Triangle(t, tuple(c)) for t, c in zip(tris, rgba.tolist())])


# -- main -----------------------------------------------------------------------------------


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="1k and 10k only, fewer repetitions")
    ap.add_argument("--reps", type=int, default=None)
    ap.add_argument("--out", default=str(HERE / "out" / "scene"))
    ap.add_argument("--no-skia", action="store_true")
    ap.add_argument("--no-tiny-skia", action="store_true")
    args = ap.parse_args(argv)
    reps = args.reps or (3 if args.quick else 5)

    cases = [("1k", 1000, 1024), ("10k", 10_000, 1024)]
    if not args.quick:
        cases += [("100k", 100_000, 1024)]
    cases += [("grid100", None, 1024), ("10k-64s", 10_000, 1024)]
    if not args.quick:
        cases += [("10k@512", 10_000, 512), ("10k@2048", 10_000, 2048)]

    entries, errors, stats_rows, info = [], {}, {}, {}
    for name, n, size in cases:
        if n is None:
            V, T, cols = grid_mesh(100, size, seed=7)
            tris, rgba, mesh = V[T], cols, (V, T, cols)
        else:
            tris, rgba = random_triangles(n, size, seed=n)
            mesh = None
        sc = build_scene(tris, rgba, size, size, mesh)
        sixty_four = name.endswith("-64s")  # glyphmask at 64 samples; peers are the same as in "10k"
        if sixty_four:
            sc.samples = 64
        ref = np.zeros((size, size, 4))
        reference_over(tris, rgba, size, size, ref)
        info[name] = {"triangles": len(tris), "canvas": size}
        peers = {}
        for mode in ("table", "exact"):
            for tiling in (True, False):
                if not tiling and len(tris) > 20_000:
                    continue  # the untiled baseline takes seconds here; 1k / 10k / grid show the effect
                key = f"gm-{mode}" + ("" if tiling else "-notile")
                peers[key] = lambda m=mode, t=tiling, sc=sc: render_scene(sc, edge_masks=m, tiling=t, threads=1)
                st = Stats()
                img = render_scene(sc, edge_masks=mode, tiling=tiling, stats=st)
                errors[(name, key)] = error(premultiplied(img.array), ref)
                stats_rows[(name, key)] = st.as_dict()
        peers["gm-exact-cores"] = lambda sc=sc: render_scene(sc, edge_masks="exact", threads=None)
        if mesh is None and not sixty_four:
            d, b = scene_dict(tris, rgba, size, size), scene_batch(tris, rgba, size, size)
            peers["gm-dict"] = lambda d=d: render_scene(d, threads=1)
            peers["gm-dict-cores"] = lambda d=d: render_scene(d, threads=None)
            peers["gm-batch"] = lambda b=b: render_scene(b, threads=1)
            errors[(name, "gm-dict")] = error(premultiplied(render_scene(d).array), ref)
            errors[(name, "gm-batch")] = error(premultiplied(render_scene(b).array), ref)
        if not args.no_skia and not sixty_four:
            try:
                run = skia_paths(tris, rgba, size, size)
                peers["skia-path"] = run
                errors[(name, "skia-path")] = error(premultiplied(run()), ref)
                run = skia_vertices(tris, rgba, size, size)
                peers["skia-vertices"] = run
                errors[(name, "skia-vertices")] = error(premultiplied(run()), ref)
            except ImportError:
                pass
        if not args.no_tiny_skia and not sixty_four:
            try:
                run, image = tiny_skia(sc.to_svg())
                got = image()
                if got is not None:
                    peers["tiny-skia"] = run
                    errors[(name, "tiny-skia")] = error(premultiplied(got), ref)
            except ImportError:
                pass
        for key, fn in peers.items():
            entries.append(common.Entry((name, key), fn, items=1))
        print(f"prepared {name}: {len(tris)} triangles on {size}^2, peers {', '.join(peers)}", file=sys.stderr)

    # tile size and table resolution sweeps on the 10k case (same run, interleaved with the rest)
    tris, rgba = random_triangles(10_000, 1024, seed=10_000)
    sc10 = build_scene(tris, rgba, 1024, 1024)
    for tile in (8, 32, 64):
        entries.append(
            common.Entry(("10k", f"gm-table-tile{tile}"), lambda t=tile: render_scene(sc10, tile=t, threads=1))
        )

    def with_table(angles, fn):
        def run():
            old = config.HALFPLANE_TABLE_ANGLES, config.HALFPLANE_TABLE_DISTANCES
            config.HALFPLANE_TABLE_ANGLES = config.HALFPLANE_TABLE_DISTANCES = angles
            try:
                return fn()
            finally:
                config.HALFPLANE_TABLE_ANGLES, config.HALFPLANE_TABLE_DISTANCES = old

        return run

    for res in (64, 1024):
        st = Stats()
        with_table(res, lambda st=st: render_scene(sc10, edge_masks="table", stats=st))()
        stats_rows[("10k", f"gm-table-res{res}")] = st.as_dict()
        entries.append(
            common.Entry(
                ("10k", f"gm-table-res{res}"),
                with_table(res, lambda: render_scene(sc10, edge_masks="table", threads=1)),
            )
        )

    results = common.run_interleaved(
        entries,
        reps=reps,
        min_sample_s=0.003 if args.quick else 0.01,
        progress=lambda r, n: print(f"rep {r}/{n}", file=sys.stderr),
    )
    summary = {k: common.summarize(v) for k, v in results.items()}

    # tables
    peer_order = [
        "gm-table",
        "gm-exact",
        "gm-exact-cores",
        "gm-dict",
        "gm-dict-cores",
        "gm-batch",
        "gm-table-notile",
        "gm-exact-notile",
        "skia-path",
        "skia-vertices",
        "tiny-skia",
    ]
    rows = []
    for name, _, _ in cases:
        base = summary.get((name.replace("-64s", ""), "skia-path"))
        for peer in peer_order:
            s = summary.get((name, peer))
            if s is None:
                continue
            e = errors.get((name, peer), {})
            ratio = s["median"] / base["median"] if base else None
            rows.append(
                [
                    name,
                    info[name]["triangles"],
                    f"{info[name]['canvas']}^2",
                    peer,
                    f"{s['median'] * 1e3:.2f}",
                    f"{s['min'] * 1e3:.2f}",
                    f"{s['max'] * 1e3:.2f}",
                    common.fmt_ratio(ratio),
                    common.fmt_err(e.get("mean")),
                    common.fmt_err(e.get("max"), 3),
                ]
            )
    md = [
        "## Scene benchmark (ms per render, medians of interleaved repetitions)",
        "",
        common.markdown_table(
            ["case", "triangles", "canvas", "peer", "median ms", "min", "max", "vs skia-path", "mean err", "max err"],
            rows,
            "lrrlrrrrrr",
        ),
        "",
        "tiny-skia's time includes SVG parsing and PNG encoding (resvg-py renders SVG to PNG bytes).",
        "",
    ]
    sweep = [
        [k[1], f"{summary[k]['median'] * 1e3:.2f}"]
        for k in summary
        if k[0] == "10k" and ("tile" in k[1] or "res" in k[1] or k[1] == "gm-table")
    ]
    md += [
        "### 10k triangles: tile size (default 16) and table resolution (default 256 x 256)",
        "",
        common.markdown_table(["variant", "median ms"], sweep),
        "",
    ]
    srows = [
        [k[0], k[1]]
        + [v[f] for f in ("tiles_visited", "entries", "entries_full", "pixels_evaluated", "pixels_full", "table_exact")]
        for k, v in stats_rows.items()
    ]
    md += [
        "### Work counters",
        "",
        common.markdown_table(
            [
                "case",
                "peer",
                "tiles visited",
                "entries",
                "entries full",
                "pixels evaluated",
                "pixels full",
                "table exact samples",
            ],
            srows,
        ),
        "",
    ]
    text = "\n".join(md)
    print(text)
    data = {
        "machine": common.machine_info(["numpy", "numba", "skia-python", "resvg-py"]),
        "summary": summary,
        "samples": results,
        "errors": errors,
        "stats": stats_rows,
        "cases": info,
        "reps": reps,
    }
    common.write_results(args.out, data, text)
    return 0


if __name__ == "__main__":
    sys.exit(main())

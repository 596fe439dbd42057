"""Rendering a scene: items (in order) -> the builder's primitives -> tiles -> the composited image; the CLI.

``glyphmask scene`` (add_scene_subcommand / scene_command) is the thin command
line over render_scene.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Callable
from typing import TypeVar

import numpy as np

from .. import cancel, config, parallel
from ..image import Canvas, Image, composite_layer
from ..tiler.primitives import SceneBuilder
from ..tiler.tiles import Stats, run
from . import validate as check
from .model import SceneSource, load_scene
from .validate import COMPOSITING, EDGE_MASKS

__all__ = ["add_scene_subcommand", "draw_scene", "render_scene", "scene_command"]

_Target = TypeVar("_Target")  # draw_scene returns the image it drew into


def render_scene(
    scene: SceneSource,
    *,
    edge_masks: str | None = None,
    compositing: str | None = None,
    samples: int | None = None,
    tiling: bool = True,
    tile: int | None = None,
    stats: Stats | None = None,
    fonts: Callable | None = None,
    threads: int | None = None,
) -> Image:
    """Render a scene (Scene, dict, JSON text or file path) to an RGBA Image.

    Keywords override the scene's fields; ``tiling=False`` turns off tile and
    pixel skipping (for measurement); ``stats`` (a Stats) receives the work
    counters; ``fonts`` resolves text items' fonts when the scene is not yet
    loaded (see Scene.from_json). The image's ``origin`` is (0, 0): scene
    coordinates are its pixels. ``threads``: None shades a scene large enough
    to gain on every core (tile rows in parallel, config.PARALLEL_SCENE_WORK),
    n on at most n threads, 1 on the caller's alone; the image is the same.

    >>> img = render_scene({"width": 3, "height": 1, "background": "#fff", "items": [
    ...     {"type": "line", "from": [0, 0.5], "to": [3, 0.5], "width": 0.5, "color": "#000"}]})
    >>> img.array[0, 1].tolist()   # a hairline: 1 px wide at half alpha
    [128, 128, 128, 255]
    """
    return _render(scene, edge_masks, compositing, samples, tiling, tile, stats, fonts, threads).to_image()


def draw_scene(
    target: _Target,
    scene: SceneSource,
    xy: tuple[int, int] = (0, 0),
    *,
    edge_masks: str | None = None,
    compositing: str | None = None,
    samples: int | None = None,
    tile: int | None = None,
    stats: Stats | None = None,
    fonts: Callable | None = None,
    threads: int | None = None,
) -> _Target:
    """Draw a scene into an existing image, in place: scene point (0, 0) at pixel ``xy`` (integers) of
    ``target`` (a numpy uint8 RGBA/RGB array, a glyphmask Image or a Pillow RGBA/RGB/L image, as for
    draw_text); returns ``target``.

    The scene (its background too, when it has one) is rendered as for
    render_scene and composited source-over onto the target through
    kernels.composite.over_layer; what falls outside the target is clipped.

    >>> import numpy as np
    >>> im = np.full((2, 4, 3), 255, np.uint8)
    >>> _ = draw_scene(im, {"width": 2, "height": 2, "items": [
    ...     {"type": "triangle", "points": [[0, 0], [2, 0], [0, 2]], "color": "#000"}]}, (1, 0))
    >>> im[0].tolist()
    [[255, 255, 255], [0, 0, 0], [128, 128, 128], [255, 255, 255]]
    """
    if (
        not isinstance(xy, (tuple, list))
        or len(xy) != 2
        or not all(isinstance(v, (int, np.integer)) and not isinstance(v, bool) for v in xy)
    ):
        check.fail("xy", f"expected (x, y) integer pixels, got {check.show(xy)}")
    canvas = _render(scene, edge_masks, compositing, samples, True, tile, stats, fonts, threads)
    return composite_layer(target, canvas.data, int(xy[1]), int(xy[0]), linear=canvas.linear)


def _render(
    scene: SceneSource,
    edge_masks: str | None,
    compositing: str | None,
    samples: int | None,
    tiling: bool,
    tile: int | None,
    stats: Stats | None,
    fonts: Callable | None,
    threads: int | None = None,
) -> Canvas:
    """The scene composited into a premultiplied Canvas."""
    threads = parallel.check_threads(threads)
    sc = load_scene(scene, fonts=fonts)
    check.check_render_options(edge_masks, samples, compositing)
    n = samples or sc.samples
    comp = compositing or sc.compositing
    mode = edge_masks or sc.edge_masks or config.SCENE_EDGE_MASKS
    tile = check.integer(tile, "tile", 1, 4096) if tile is not None else config.SCENE_TILE
    bg = sc.background
    if bg is not None:  # back to parse_color's input form: integer channels, alpha a float
        bg = (round(bg[0] * 255), round(bg[1] * 255), round(bg[2] * 255), float(bg[3]))
    canvas = Canvas(sc.width, sc.height, background=bg)
    builder = SceneBuilder(sc.width, sc.height, n)
    for many, items in sc.runs():  # runs of small items go to the builder as one block
        cancel.check()
        layer = getattr(items[0], "colour_layer", None) if many is None else None
        placed = layer(sc.width, sc.height, n) if layer is not None else None
        if placed is not None:  # a layer (colour glyphs): the shapes so far under it, then it, source-over
            run(
                builder, edge_masks=mode, tiling=tiling, tile=tile, stats=stats, canvas=canvas.data,
                compositing=comp, threads=threads,
            )  # fmt: skip
            rgba, top, left = placed
            part = canvas.data[top : top + rgba.shape[0], left : left + rgba.shape[1]]
            part *= 1.0 - rgba[..., 3:]
            part += rgba
            builder = SceneBuilder(sc.width, sc.height, n)
        elif many is not None:
            many.emit_many(items, builder)
        else:
            items[0].emit(builder)
    run(
        builder, edge_masks=mode, tiling=tiling, tile=tile, stats=stats, canvas=canvas.data, compositing=comp,
        threads=threads,
    )  # fmt: skip
    return canvas


def add_scene_subcommand(subparsers: argparse._SubParsersAction) -> None:
    """Add ``glyphmask scene SCENE.json -o OUT.png`` to an argparse subparsers object."""
    s = subparsers.add_parser("scene", help="render a JSON scene (triangles, meshes, lines, paths) to PNG")
    s.add_argument("scene", help="scene JSON file, or - to read stdin")
    s.add_argument(
        "-o", "--output", required=True, help="output image (.png or .webp), or - for PNG on standard output"
    )
    s.add_argument("--edge-masks", choices=EDGE_MASKS, default=None, help="override the scene's edge_masks")
    s.add_argument("--compositing", choices=COMPOSITING, default=None, help="override the scene's compositing")
    s.add_argument(
        "--samples", type=int, choices=config.SAMPLE_COUNTS, default=None, help="override the scene's samples"
    )
    s.add_argument("--svg", default=None, help="also write the equivalent SVG here")
    s.add_argument("--stats", action="store_true", help="print the work counters as JSON on stdout")
    s.set_defaults(run=scene_command)


def scene_command(args: argparse.Namespace) -> int:
    """Run ``glyphmask scene``: args.scene (path or -), args.output; optional edge_masks, compositing, samples,
    svg, stats. Bad input raises ValueError (the CLI prints it and exits 2)."""
    from ..cli import write_output
    from ..image import format_for_path

    fmt = format_for_path(args.output)
    if args.output == "-" and getattr(args, "stats", False):
        raise ValueError("--stats: expected without -o - (both would write to standard output)")
    src = sys.stdin.read() if args.scene == "-" else args.scene
    sc = load_scene(os.fspath(src) if not isinstance(src, str) else src)
    stats = Stats()
    img = render_scene(
        sc,
        edge_masks=getattr(args, "edge_masks", None),
        compositing=getattr(args, "compositing", None),
        samples=getattr(args, "samples", None),
        stats=stats,
    )
    write_output(img.encode(fmt), args.output)
    if getattr(args, "svg", None):
        with open(args.svg, "w", encoding="utf-8") as f:
            f.write(sc.to_svg() + "\n")
    if getattr(args, "stats", False):
        print(json.dumps(stats.as_dict()))
    for k, it in enumerate(sc.items):  # glyphs no font has are drawn as boxes: said, not silent
        missing = it.layout().missing if getattr(it, "type", None) == "text" else ()
        if missing:
            chars = ", ".join(f"{chr(c)!r} (U+{c:04X})" for c in missing[:10])
            print(f"glyphmask: warning: items[{k}].text: no glyph for {chars}; drawn as boxes", file=sys.stderr)
    return 0

"""The glyphmask command: subcommands that call the library; bad input is one line on stderr and exit 2."""

from __future__ import annotations

import argparse
import gc
import io
import re
import sys
from typing import Any

from .warmup import compile_progress, reports_compiles

__all__ = ["checkout_bench", "main"]

# A command imports what it uses: `glyphmask text` loads neither the scene, golden, service nor bench
# modules (their subcommands are added only when one of them runs, or for the full --help).
_OWN = ("fill", "text", "fonts")


def checkout_bench():
    """The repository's bench/ package when glyphmask runs from a source checkout (an editable install), else None.

    bench/ is a development folder, not part of the wheel; it is imported under its own name, ``bench``."""
    import importlib.util
    from pathlib import Path

    if "bench" in sys.modules:
        return sys.modules["bench"]
    init = Path(__file__).resolve().parent.parent / "bench" / "__init__.py"
    if not init.is_file():
        return None
    spec = importlib.util.spec_from_file_location("bench", init, submodule_search_locations=[str(init.parent)])
    pkg = importlib.util.module_from_spec(spec)
    sys.modules["bench"] = pkg
    spec.loader.exec_module(pkg)
    return pkg


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, not usage plus traceback
        raise _UsageError(f"{self.prog}: {message}")


class _UsageError(Exception):
    pass


def _size(text: str) -> tuple[int, int]:
    m = re.fullmatch(r"(\d+)x(\d+)", text.strip())
    if not m:
        raise argparse.ArgumentTypeError(f"got {text!r}, expected WIDTHxHEIGHT, e.g. 64x64")
    return int(m.group(1)), int(m.group(2))


def _positive_int(text: str) -> int:
    if not text.isdigit() or not 1 <= int(text) <= 64:
        raise argparse.ArgumentTypeError(f"got {text!r}, expected an integer in 1..64")
    return int(text)


def _cmd_fill(args) -> int:
    import numpy as np
    from PIL import Image as PILImage

    from .raster import fill

    d = sys.stdin.read() if args.path == "-" else args.path
    w, h = args.size
    cov = fill(d, w, h, fill_rule=args.fill_rule, quality=args.quality)
    gray = np.rint(cov * 255).astype(np.uint8)
    if args.invert:
        gray = 255 - gray
    if args.scale > 1:
        gray = np.repeat(np.repeat(gray, args.scale, axis=0), args.scale, axis=1)  # nearest neighbour
    buf = io.BytesIO()
    PILImage.fromarray(gray, "L").save(buf, format="PNG")
    write_output(buf.getvalue(), args.output)
    return 0


def write_output(data: bytes, output: str) -> None:
    """Write an encoded image to the file ``output``, or to standard output for "-" (as "-" reads
    standard input elsewhere in the CLI)."""
    if output == "-":
        sys.stdout.buffer.write(data)
        sys.stdout.flush()
    else:
        with open(output, "wb") as f:
            f.write(data)


def _flag(parse):
    """An argparse type from one of glyphmask.options' parsers (its message without the field's name:
    argparse names the flag)."""

    def run(text: str):
        try:
            return parse(text)
        except ValueError as e:
            raise argparse.ArgumentTypeError(str(e).partition(": ")[2]) from None

    run.__name__ = parse.__name__
    return run


def _direction(text: str) -> str:
    if text.lower() not in ("ltr", "rtl"):
        raise argparse.ArgumentTypeError(f"got {text!r}, expected ltr or rtl (vertical text is not supported)")
    return text.lower()


def _cmd_text(args) -> int:
    from .font import BUNDLED, Font, resolve_font
    from .image import format_for_path
    from .options import TextOptions
    from .text import render_text

    format_for_path(args.output)  # a bad extension is refused before anything renders or compiles
    origin, anchor = _position(args)
    text = sys.stdin.read() if args.text == "-" else args.text.replace("\\n", "\n")
    font = resolve_font(args.font)
    if args.variations is not None:
        font = Font(font.path if font.path else font.sfnt_data, variations=args.variations)
    fallback: Any  # BUNDLED, font names or none: TextOptions normalises them
    fallback = BUNDLED if args.fallback is None else [n for n in args.fallback.split(",") if n.strip()]
    if args.fallback is not None and args.fallback.strip().lower() == "none":
        fallback = ()
    opts = TextOptions(
        font=font,
        size=args.size,
        fallback=fallback,
        color=args.color,
        background=args.background,
        width=args.width,
        height=args.height,
        max_width=args.max_width,
        align=args.align,
        max_lines=args.max_lines,
        line_height=args.line_height,
        letter_spacing=args.letter_spacing,
        padding=args.padding,
        features=args.features,
        direction=args.direction,
        language=args.language,
        samples=args.samples,
        gamma=args.gamma,
        linear=args.linear,
        stroke_width=args.stroke_width,
        stroke_color=args.stroke_color,
        origin=origin,
        anchor=anchor,
        palette=args.palette,
    )
    write_output(render_text(text, options=opts).encode(format_for_path(args.output)), args.output)
    from .layout import layout_text

    lay = layout_text(text, options=opts)
    for w in lay.warnings:  # drawn all the same, as HarfBuzz left it
        print(f"glyphmask: warning: {w}", file=sys.stderr)
    if lay.missing:  # drawn as the font's .notdef box: said, not silent (exit 0: the image is written)
        chars = ", ".join(f"{chr(c)!r} (U+{c:04X})" for c in lay.missing[:10])
        more = f" and {len(lay.missing) - 10} more" if len(lay.missing) > 10 else ""
        fonts = ", ".join(f.family for f in opts.fonts)
        print(f"glyphmask: warning: no glyph for {chars}{more} in {fonts}; drawn as boxes", file=sys.stderr)
    return 0


def _position(args):
    """(origin, anchor) of ``glyphmask text``: --x/--y place the anchor point (default "la", as Pillow's
    ImageDraw.text) on the canvas; --anchor without them is refused (it would place nothing)."""
    if (args.x is None) != (args.y is None):
        raise ValueError(
            f"--{'y' if args.x is not None else 'x'}: missing, expected --x and --y together "
            "(the anchor point's position on the canvas, px)"
        )
    if args.x is None:
        if args.anchor is not None:
            raise ValueError("--anchor: expected with --x and --y (the point the anchor is placed at)")
        return None, None
    return (args.x, args.y), args.anchor or "la"


def _cmd_fonts(args) -> int:
    from .font import font_dir, list_fonts

    fonts = list_fonts()
    print(f"fonts in {font_dir()}:")
    for f in fonts:
        axes = " ".join(f"{a.tag} {a.min:g}..{a.max:g}" for a in f.axes)
        print(f"  {f.name:28} {f.family} {f.style}  ({f.num_glyphs} glyphs{'; axes ' + axes if axes else ''})")
    return 0


def _build_parser(argv=None) -> argparse.ArgumentParser:
    """The command line's parser, every subcommand; given the ``argv`` it will parse, and that names one of this
    module's own commands, without the subcommands defined elsewhere (not imported)."""
    from .options import ANCHOR_X, ANCHOR_Y, parse_features, parse_variations

    p = _Parser(prog="glyphmask", description="Coverage-bitmask rasterizer for vector paths and text.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    f = sub.add_parser("fill", help="rasterize SVG path data to a grayscale PNG (white = covered)")
    f.add_argument("path", help='SVG path data, e.g. "M 10 10 L 54 12 L 30 50 Z", or - to read stdin')
    f.add_argument("--size", type=_size, default=(64, 64), help="canvas WIDTHxHEIGHT in pixels (default 64x64)")
    f.add_argument("-o", "--output", required=True, help="output PNG file, or - for standard output")
    f.add_argument(
        "--quality",
        choices=["mask16", "mask64", "area"],
        default="mask16",
        help="16 or 64 samples per pixel, or exact area coverage (default mask16)",
    )
    f.add_argument("--fill-rule", choices=["nonzero", "evenodd"], default="nonzero")
    f.add_argument("--scale", type=_positive_int, default=1, help="nearest-neighbour enlargement 1..64")
    f.add_argument("--invert", action="store_true", help="black ink on white")
    f.set_defaults(run=_cmd_fill)

    t = sub.add_parser("text", help="render text to a PNG or WebP image")
    t.add_argument("text", help="the text (\\n for a new line), or - to read stdin")
    t.add_argument("-o", "--output", required=True, help="output file (.png or .webp), or - for PNG on standard output")
    t.add_argument("--font", default=None, help="bundled font name (see 'glyphmask fonts') or a font file path")
    t.add_argument(
        "--variations",
        type=_flag(parse_variations),
        default=None,
        help="variable font location, e.g. wght=700, or a named instance such as Bold",
    )
    t.add_argument(
        "--fallback",
        default=None,
        help="comma-separated fonts for characters --font lacks (default: the bundled fonts; none: no fallback)",
    )
    t.add_argument("--size", type=float, default=24.0, help="pixels per em (default 24)")
    t.add_argument("--color", default="#000000", help="CSS colour: #hex, a name, rgb() or hsl() (default #000000)")
    t.add_argument("--background", default=None, help="CSS colour (default transparent)")
    t.add_argument("--width", type=int, default=None, help="canvas width (default: ink box plus padding)")
    t.add_argument("--height", type=int, default=None, help="canvas height (default: ink box plus padding)")
    t.add_argument("--x", type=float, default=None, help="x of the anchor point on the canvas, px (with --y)")
    t.add_argument("--y", type=float, default=None, help="y of the anchor point on the canvas, px (with --x)")
    t.add_argument(
        "--anchor",
        choices=[h + v for h in ANCHOR_X for v in ANCHOR_Y],
        default=None,
        help="which point of the text goes to --x/--y, Pillow's anchors (default la)",
    )
    t.add_argument("--max-width", type=float, default=None, help="wrap lines at this width in px")
    t.add_argument("--align", choices=["left", "center", "right", "justify"], default="left")
    t.add_argument("--max-lines", type=int, default=None, help="at most this many lines, the last cut with '…'")
    t.add_argument("--line-height", type=float, default=1.0, help="multiple of the font's line spacing")
    t.add_argument("--letter-spacing", type=float, default=0.0, help="px added after each character")
    t.add_argument("--padding", type=int, default=0, help="px around the ink box")
    t.add_argument("--features", type=_flag(parse_features), default=None, help="OpenType features, e.g. liga=0,tnum")
    t.add_argument(
        "--direction",
        type=_direction,
        default=None,
        metavar="{ltr,rtl}",
        help="base direction (default: from the text); vertical text is not supported",
    )
    t.add_argument("--language", default=None, help="BCP 47 language tag, e.g. ar")
    t.add_argument("--samples", type=int, choices=[16, 64], default=16)
    t.add_argument("--gamma", type=float, default=1.0, help="coverage gamma; > 1 thickens (default 1)")
    t.add_argument("--linear", action="store_true", help="blend in linear light instead of sRGB values")
    t.add_argument("--palette", type=int, default=0, help="CPAL palette of colour fonts (COLR); default 0")
    t.add_argument(
        "--stroke-width",
        type=float,
        default=0.0,
        help="outline text: grow the glyphs by this many px, round joins (Pillow's stroke_width)",
    )
    t.add_argument("--stroke-color", default=None, help="CSS colour of the outline (default: --color)")
    t.set_defaults(run=_cmd_text)

    fl = sub.add_parser("fonts", help="list the bundled fonts")
    fl.set_defaults(run=_cmd_fonts)

    words = [a for a in argv or () if not a.startswith("-")]
    if words and words[0] in _OWN:
        return p
    from .golden import add_golden_subcommands
    from .scene import add_scene_subcommand
    from .warmup import add_warmup_subcommand

    add_scene_subcommand(sub)
    add_warmup_subcommand(sub)

    add_golden_subcommands(sub)
    bench = checkout_bench()
    if bench is not None:
        bench.add_bench_subcommands(sub)
    try:
        from .service.serve import add_serve_subcommand  # argparse only; uvicorn loads when it runs
    except ModuleNotFoundError as e:  # only the service package itself missing hides 'serve'
        if e.name not in ("glyphmask.service", "glyphmask.service.serve"):
            raise
    else:
        add_serve_subcommand(sub)
    return p


def main(argv=None) -> int:
    """Run the command line; returns the exit status (0 ok, 2 bad input). ``argv`` None: this process's own
    command line (the ``glyphmask`` program and ``python -m glyphmask``), which ends once it returns."""
    if argv is not None:
        return _run(list(argv))
    try:
        return _run(sys.argv[1:])
    finally:
        # The process ends next, and its final garbage collections would walk every object the command left
        # (numba's and the fonts': ~0.2 s of CPU of a `glyphmask text` call). Frozen, they are skipped;
        # atexit handlers, stream flushing and module teardown still run (cycles among them go to the OS).
        gc.freeze()


def _run(argv: list[str]) -> int:
    try:
        args = _build_parser(argv).parse_args(argv)
        if args.command == "warmup":  # reports its own progress
            return int(args.run(args) or 0)
        if not reports_compiles(args.command):
            return int(args.run(args) or 0)
        with compile_progress():  # first run only: say that (and what) numba is compiling
            return int(args.run(args) or 0)
    except _UsageError as e:
        print(str(e), file=sys.stderr)
        return 2
    except (ValueError, FileNotFoundError, IsADirectoryError, PermissionError) as e:
        print(f"glyphmask: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    except Exception as e:  # a bug, not bad input: still one line, no traceback
        print(f"glyphmask: internal error ({type(e).__name__}: {e}); please report it", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())

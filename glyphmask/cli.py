"""The glyphmask command: subcommands that call the library; bad input is one line on stderr and exit 2."""

from __future__ import annotations

import argparse
import re
import sys

import numpy as np

__all__ = ["main"]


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
    PILImage.fromarray(gray, "L").save(args.output, format="PNG")
    return 0


def _build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="glyphmask", description="Coverage-bitmask rasterizer for vector paths and text.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    f = sub.add_parser("fill", help="rasterize SVG path data to a grayscale PNG (white = covered)")
    f.add_argument("path", help='SVG path data, e.g. "M 10 10 L 54 12 L 30 50 Z", or - to read stdin')
    f.add_argument("--size", type=_size, default=(64, 64), help="canvas WIDTHxHEIGHT in pixels (default 64x64)")
    f.add_argument("-o", "--output", required=True, help="output PNG file")
    f.add_argument("--quality", choices=["mask16", "mask64", "area"], default="mask16",
                   help="16 or 64 samples per pixel, or exact area coverage (default mask16)")
    f.add_argument("--fill-rule", choices=["nonzero", "evenodd"], default="nonzero")
    f.add_argument("--scale", type=_positive_int, default=1, help="nearest-neighbour enlargement 1..64")
    f.add_argument("--invert", action="store_true", help="black ink on white")
    f.set_defaults(run=_cmd_fill)
    return p


def main(argv=None) -> int:
    """Run the command line; returns the exit status (0 ok, 2 bad input)."""
    try:
        args = _build_parser().parse_args(argv)
        return int(args.run(args) or 0)
    except _UsageError as e:
        print(str(e), file=sys.stderr)
        return 2
    except (ValueError, FileNotFoundError, IsADirectoryError, PermissionError) as e:
        print(f"glyphmask: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())

"""The "glyphmask bench" subcommands: each hands its arguments, unparsed, to one benchmark module's main(argv)."""

from __future__ import annotations

import argparse
import importlib
import sys

from . import MODULES

__all__ = ["MODULES", "add_bench_subcommands", "run", "run_module"]


_HELP = {
    "raster": "glyph rasterization vs FreeType, Skia, Blend2D, tiny-skia: time and error",
    "text": "a warm 16 px text line vs Skia, Pillow and FreeType bitmaps",
    "scene": "triangle scenes (1k/10k/100k, grid mesh, canvas sizes) vs Skia and tiny-skia",
    "lines": "anti-aliased line segments (1k/10k, butt/round caps, hairlines) vs Skia drawLine and tiny-skia",
    "service": "HTTP service load (uvicorn) vs a Pillow baseline",
    "startup": "first run on an empty kernel cache, and new processes on a warm one, vs Pillow",
    "all": "run all of them; merged results.json, results.md and plots",
}


class _Passthrough(argparse.ArgumentParser):
    """A leaf parser that parses nothing: every argument (--quick, --out, --help, ...) goes to the module.

    argparse cannot hand unknown options through a REMAINDER positional when they come first, so the
    leaf returns them all as ``bench_argv`` and the module's own parser does the checking and the help.
    """

    def parse_known_args(self, args=None, namespace=None):
        namespace = namespace if namespace is not None else argparse.Namespace()
        for key, value in self._defaults.items():
            setattr(namespace, key, value)
        namespace.bench_argv = list(sys.argv[1:] if args is None else args)
        return namespace, []


def run_module(name: str, argv) -> int:
    """Import bench.<name> and run its main(argv)."""
    module = "all" if name == "all" else MODULES[name]
    mod = importlib.import_module(f"{__package__}.{module}")
    try:
        return int(mod.main(list(argv)) or 0)
    except SystemExit as e:  # argparse's --help / usage errors inside the module
        return e.code if isinstance(e.code, int) else (0 if e.code is None else 2)


def run(args) -> int:
    """The handler the subcommands set: args.bench_name and args.bench_argv come from the parser."""
    return run_module(args.bench_name, args.bench_argv)


def add_bench_subcommands(subparsers) -> None:
    """Add "bench" with "raster|text|scene|lines|service|all [--quick] [--out DIR] [module options]" to subparsers.

    Each leaf sets ``run`` (the glyphmask CLI calls ``args.run(args)``), ``bench_name`` and ``bench_argv``.
    Nothing heavy is imported until a benchmark runs.
    """
    bench = subparsers.add_parser(
        "bench",
        help="run the benchmarks (time against error, side by side with peers)",
        description="Benchmarks; each accepts --quick and --out DIR (see its --help).",
    )
    leaves = bench.add_subparsers(
        dest="bench_name", required=True, metavar="{" + ",".join((*MODULES, "all")) + "}", parser_class=_Passthrough
    )
    for name in (*MODULES, "all"):
        leaf = leaves.add_parser(name, help=_HELP.get(name, name), add_help=False)
        leaf.set_defaults(run=run, bench_name=name)

"""glyphmask's benchmark suite: a development folder of the repository (not installed); see bench/README.md."""

# Kept import-free (no numpy, no peers) so "glyphmask --help" can register the bench subcommands cheaply.
__all__ = ["MODULES", "add_bench_subcommands"]

#: Subcommand -> module of this package whose main(argv) runs it, in the order "bench all" runs them.
MODULES = {
    "raster": "raster",
    "text": "text",
    "scene": "scene",
    "lines": "lines",
    "service": "service",
    "startup": "startup",
}


def add_bench_subcommands(subparsers) -> None:
    """Add "bench raster|text|scene|lines|service|startup|all" to a subparsers object (see bench.cli)."""
    from .cli import add_bench_subcommands as add

    add(subparsers)

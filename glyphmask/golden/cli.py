"""``glyphmask golden update|check``: the command line of the golden tooling."""

from __future__ import annotations

import os

from .compare import check
from .reference import update

__all__ = ["add_golden_subcommands", "golden_check_command", "golden_update_command"]


def golden_update_command(args) -> int:
    """``glyphmask golden update [--case GLOB] [--force] [--root DIR]``: 0, or 1 when references were refused
    or failed."""
    r = update(
        getattr(args, "case", None),
        force=getattr(args, "force", False),
        progress=True,
        root=getattr(args, "root", None),
    )
    for label, ids in (("created", r.created), ("changed", r.changed), ("svg only", r.svg_only)):
        for i in ids:
            print(f"{label}: {i}")
    for i in r.refused:
        print(f"refused (pixels differ; --force to overwrite): {i}")
    for i, msg in r.errors:
        print(f"error: {i}: {msg}")
    print(
        f"{len(r.created)} created, {len(r.changed)} changed, {len(r.svg_only)} svg only, "
        f"{len(r.unchanged)} unchanged, {len(r.refused)} refused, {len(r.errors)} errors"
    )
    return 1 if r.refused or r.errors else 0


def golden_check_command(args) -> int:
    """``glyphmask golden check [--case GLOB] [--report DIR] [--root DIR]``: 0 when every case passes, else 1
    with the failing cases listed."""
    report = getattr(args, "report", None) or "golden-report"
    r = check(getattr(args, "case", None), report, root=getattr(args, "root", None), progress=True)
    print(r.table())
    for c in r.failures:
        print(f"FAIL {c.id}: {'; '.join(c.problems)}")
    print(f"{len(r.cases) - len(r.failures)}/{len(r.cases)} cases pass; report in {os.path.join(report, 'index.html')}")
    return 0 if r.ok else 1


def add_golden_subcommands(subparsers) -> None:
    """Add ``glyphmask golden update|check`` to an argparse subparsers object.

    >>> import argparse
    >>> p = argparse.ArgumentParser(); add_golden_subcommands(p.add_subparsers(dest="command"))
    >>> a = p.parse_args(["golden", "check", "--case", "text/*"]); a.case, a.run is golden_check_command
    ('text/*', True)
    """
    g = subparsers.add_parser("golden", help="golden-image suite against tiny-skia (resvg-py)")
    gs = g.add_subparsers(dest="golden_command", required=True)
    u = gs.add_parser("update", help="re-render references through resvg-py (refuses changed pixels unless --force)")
    u.add_argument("--case", default=None, help='fnmatch glob over "topic/case" (default: all)')
    u.add_argument("--force", action="store_true", help="overwrite references whose pixels change")
    u.add_argument("--root", default=None, help="golden folder (default: the checkout's golden-cases/)")
    u.set_defaults(run=golden_update_command)
    c = gs.add_parser("check", help="render every case with glyphmask and compare with its reference")
    c.add_argument("--case", default=None, help='fnmatch glob over "topic/case" (default: all)')
    c.add_argument("--report", default="golden-report", help="report folder (default golden-report)")
    c.add_argument("--root", default=None, help="golden folder (default: the checkout's golden-cases/)")
    c.set_defaults(run=golden_check_command)

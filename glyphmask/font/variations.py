"""Variation axes and named instances: the fvar table's records."""

from __future__ import annotations

import struct
from collections.abc import Iterator
from typing import NamedTuple

from .sfnt import FontError

__all__ = ["Axis", "NamedInstance", "fvar_axes", "fvar_instances"]


class Axis(NamedTuple):
    """One variation axis: design-space range and its name (from the name table)."""

    tag: str
    min: float
    default: float
    max: float
    name: str


class NamedInstance(NamedTuple):
    """A named instance of a variable font: subfamily name and design coordinates."""

    name: str
    coordinates: dict
    postscript_name: str | None


def _fvar_header(b: bytes, label: str) -> tuple[int, int, int, int, int]:
    axes_off, _, n_axes, axis_size, n_inst, inst_size = struct.unpack_from(">HHHHHH", b, 4)
    if axis_size < 20 or inst_size < 4 + 4 * n_axes or axes_off + n_axes * axis_size + n_inst * inst_size > len(b):
        raise FontError(
            f"{label}: corrupt fvar table ({n_axes} axes of {axis_size} bytes, {n_inst} instances "
            f"of {inst_size} bytes at {axes_off}, table of {len(b)} bytes)"
        )
    return axes_off, n_axes, axis_size, n_inst, inst_size


def fvar_axes(b: bytes, label: str) -> Iterator[tuple[str, float, float, float, int]]:
    """(tag, min, default, max, nameID) per fvar axis (16.16 values as fontTools converts them)."""
    off, n, size, _, _ = _fvar_header(b, label)
    for k in range(n):
        tag, lo, default, hi, _, name_id = struct.unpack_from(">4slllHH", b, off + k * size)
        yield tag.decode("latin-1"), lo / 65536, default / 65536, hi / 65536, name_id


def fvar_instances(b: bytes, label: str) -> Iterator[tuple[int, list[float], int]]:
    """(subfamilyNameID, coordinates, postScriptNameID or 0xFFFF) per named instance."""
    off, n, size, m, isize = _fvar_header(b, label)
    base = off + n * size
    for k in range(m):
        p = base + k * isize
        sub_id = struct.unpack_from(">H", b, p)[0]
        coords = [v / 65536 for v in struct.unpack_from(f">{n}l", b, p + 4)]
        ps_id = struct.unpack_from(">H", b, p + 4 + 4 * n)[0] if isize >= 6 + 4 * n else 0xFFFF
        yield sub_id, coords, ps_id

"""References: rendering each case's SVG through resvg-py (tiny-skia), ``update`` and the manifest."""

from __future__ import annotations

import hashlib
import io
import json
import os
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from .cases import Case, GoldenError, _progress, default_root, discover, load_case

__all__ = [
    "KNOWN_RESVG",
    "UpdateResult",
    "case_hash",
    "decode_png",
    "manifest",
    "reference_fonts",
    "render_reference",
    "resvg_versions",
    "update",
]

#: resvg / tiny-skia embedded by each known resvg-py release.
KNOWN_RESVG = {"0.5.0": ("0.48.1", "0.12.0")}


def resvg_versions() -> dict:
    """{"resvg_py": ..., "resvg": ..., "tiny_skia": ...} of the installed resvg-py (None if absent)."""
    from importlib import metadata

    try:
        v = metadata.version("resvg-py")
    except metadata.PackageNotFoundError:
        return {"resvg_py": None, "resvg": None, "tiny_skia": None}
    resvg, tiny = KNOWN_RESVG.get(v, ("unknown", "unknown"))
    return {"resvg_py": v, "resvg": resvg, "tiny_skia": tiny}


def render_reference(svg: str, font_files: Iterable[str] = ()) -> bytes:
    """PNG bytes of ``svg`` rendered by resvg (tiny-skia), fonts only from ``font_files``.

    resvg panics surface as a PanicException (a BaseException); every failure becomes a GoldenError.
    """
    try:
        import resvg_py
    except ImportError:
        raise GoldenError("resvg-py is not installed (pip install resvg-py)") from None
    try:
        png = resvg_py.svg_to_bytes(svg_string=svg, font_files=list(font_files), skip_system_fonts=True)
    except (KeyboardInterrupt, SystemExit):
        raise
    except BaseException as e:  # noqa: B036 - resvg's PanicException derives from BaseException
        raise GoldenError(f"resvg failed: {type(e).__name__}: {e}"[:400]) from None
    return bytes(png)


def _sfnt_file(path: str) -> str:
    """``path`` itself, or for a WOFF/WOFF2 file (resvg reads sfnt only) its decompressed sfnt in a temp file
    (one per font content, written once)."""
    path = os.fspath(path)
    with open(path, "rb") as f:
        if f.read(4) not in (b"wOFF", b"wOF2"):
            return path
    import tempfile

    from ..font import Font

    font = Font(path)
    out = os.path.join(tempfile.gettempdir(), f"glyphmask-golden-{font.identity[0]}.ttf")
    if not os.path.exists(out):
        tmp = f"{out}.{os.getpid()}"
        with open(tmp, "wb") as f:
            f.write(font.sfnt_data)
        os.replace(tmp, out)
    return out


def reference_fonts(case_fonts: Iterable[str] = ()) -> list[str]:
    """The fonts resvg gets for a reference: exactly the bundled fonts (glyphmask.font.font_dir()) and the
    case's own, as sfnt files, the case's first in the order its SVG's font-family names them.

    resvg takes the first font-family it finds and, for a character that font lacks, the first font of its
    database (this list's order) that has it: so a case's own chain comes first, and a character no font of
    the chain has would fall to another bundled font (``tests/test_golden.py`` checks that none does)."""
    from ..font.library import _font_files, font_dir

    own = [os.fspath(f) for f in case_fonts]
    rest = [str(p) for p in _font_files(font_dir())]
    return [_sfnt_file(f) for f in dict.fromkeys(own + rest)]


def decode_png(data: bytes) -> np.ndarray:
    """PNG bytes -> straight uint8 RGBA (H, W, 4)."""
    from PIL import Image as PILImage

    with PILImage.open(io.BytesIO(data)) as im:
        return np.asarray(im.convert("RGBA")).copy()


@dataclass
class UpdateResult:
    """Outcome of ``update``: case ids per outcome."""

    created: list = field(default_factory=list)
    changed: list = field(default_factory=list)  # reference pixels changed (written with force)
    refused: list = field(default_factory=list)  # pixels would change; not written without force
    svg_only: list = field(default_factory=list)  # SVG text changed, pixels identical
    unchanged: list = field(default_factory=list)
    errors: list = field(default_factory=list)  # (id, message)


def case_hash(case: Case) -> str:
    """sha256 over the case's json, svg and png (what the manifest records)."""
    h = hashlib.sha256()
    for ext in ("json", "svg", "png"):
        with open(case.file(ext), "rb") as f:
            data = f.read()
        h.update(ext.encode() + b"\0" + str(len(data)).encode() + b"\0" + data)
    return h.hexdigest()


def manifest(root=None) -> dict:
    """The manifest of a golden folder as written by ``update``: versions and a hash per case."""
    root = os.fspath(root) if root is not None else default_root()
    cases = {}
    for c in discover(root):
        if all(os.path.exists(c.file(e)) for e in ("json", "svg", "png")):
            cases[c.id] = case_hash(c)
    return {"generator": "glyphmask.golden.update", **resvg_versions(), "cases": cases}


def update(cases_glob: str | None = None, force: bool = False, progress: bool = True, *, root=None) -> UpdateResult:
    """Re-render the references of the matching cases through resvg-py and rewrite golden/manifest.json.

    A reference whose pixels would change is left as it is unless ``force``; the result lists what
    was created, changed, refused and unchanged.
    """
    root = os.fspath(root) if root is not None else default_root()
    res = UpdateResult()
    for case in _progress(discover(root, cases_glob), progress, "golden update"):
        try:
            scene, _ = load_case(case)
            svg = scene.to_svg()
            png = render_reference(svg, reference_fonts(scene.font_files()))
            new = decode_png(png)
        except GoldenError as e:
            res.errors.append((case.id, str(e)))
            continue
        old = None
        if os.path.exists(case.file("png")):
            with open(case.file("png"), "rb") as f:
                old = decode_png(f.read())
        try:
            with open(case.file("svg"), encoding="utf-8") as f:
                old_svg = f.read()
        except OSError:
            old_svg = None
        same_pixels = old is not None and old.shape == new.shape and np.array_equal(old, new)
        if old is None:
            res.created.append(case.id)
        elif not same_pixels:
            if not force:
                res.refused.append(case.id)
                continue
            res.changed.append(case.id)
        elif old_svg != svg + "\n":
            res.svg_only.append(case.id)
        else:
            res.unchanged.append(case.id)
        with open(case.file("svg"), "w", encoding="utf-8", newline="\n") as f:
            f.write(svg + "\n")
        if not same_pixels:
            with open(case.file("png"), "wb") as f:
                f.write(png)
    with open(os.path.join(root, "manifest.json"), "w", encoding="utf-8", newline="\n") as f:
        json.dump(manifest(root), f, indent=1, sort_keys=True)
        f.write("\n")
    return res

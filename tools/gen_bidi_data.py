"""Generate glyphmask/_bidi_data.py and the bidi conformance files in tests/data from the UCD.

    python tools/gen_bidi_data.py [--ucd /usr/share/unicode]

The UCD folder is Debian's `unicode-data` package (`apt-get install unicode-data`;
bookworm ships 15.0.0). Bidi classes come from extracted/DerivedBidiClass.txt (its
@missing lines give the defaults of unassigned code points), bracket pairs from
BidiBrackets.txt, the canonical equivalents of brackets (U+2329/232A ~ U+3008/3009,
which rule N0 must pair) from UnicodeData.txt. All of one Unicode version, the
version of BidiTest.txt and BidiCharacterTest.txt, which are copied gzip-compressed
(mtime 0, so the output is reproducible) to tests/data.

The class table is two-stage: STAGE1[cp >> 8] picks a 256-entry block of STAGE2
(uint8 class codes, in the order of glyphmask.bidi.CLASS_NAMES); identical blocks are
stored once, and both stages are zlib-compressed and base64-encoded in the module.
"""

from __future__ import annotations

import argparse
import base64
import gzip
import re
import shutil
import zlib
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

# Must match glyphmask/bidi.py (checked there at import).
CLASS_NAMES = tuple("L R AL EN ES ET AN CS NSM BN B S WS ON LRE LRO RLE RLO PDF LRI RLI FSI PDI".split())
LONG_NAMES = {
    "Left_To_Right": "L",
    "Right_To_Left": "R",
    "Arabic_Letter": "AL",
    "European_Number": "EN",
    "European_Separator": "ES",
    "European_Terminator": "ET",
    "Arabic_Number": "AN",
    "Common_Separator": "CS",
    "Nonspacing_Mark": "NSM",
    "Boundary_Neutral": "BN",
    "Paragraph_Separator": "B",
    "Segment_Separator": "S",
    "White_Space": "WS",
    "Other_Neutral": "ON",
    "Left_To_Right_Embedding": "LRE",
    "Left_To_Right_Override": "LRO",
    "Right_To_Left_Embedding": "RLE",
    "Right_To_Left_Override": "RLO",
    "Pop_Directional_Format": "PDF",
    "Left_To_Right_Isolate": "LRI",
    "Right_To_Left_Isolate": "RLI",
    "First_Strong_Isolate": "FSI",
    "Pop_Directional_Isolate": "PDI",
}
# Classes that make a text need the algorithm at all (with an LTR paragraph).
NONTRIVIAL = ("R", "AL", "AN", "LRE", "LRO", "RLE", "RLO", "PDF", "LRI", "RLI", "FSI", "PDI")


def _version(path: Path) -> str:
    m = re.search(r"-(\d+\.\d+\.\d+)\.txt", path.read_text(encoding="utf-8").splitlines()[0])
    if not m:
        raise SystemExit(f"{path}: no version in its first line")
    return m.group(1)


def _range(field: str) -> tuple[int, int]:
    a, _, b = field.strip().partition("..")
    return int(a, 16), int(b or a, 16)


def bidi_classes(path: Path) -> np.ndarray:
    codes = {n: i for i, n in enumerate(CLASS_NAMES)}
    cls = np.zeros(0x110000, np.uint8)
    explicit = []
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.startswith("# @missing:"):
            rng, name = line[len("# @missing:") :].split(";")
            a, b = _range(rng)
            cls[a : b + 1] = codes[LONG_NAMES[name.strip()]]
        elif line and not line.startswith("#"):
            rng, name = line.split("#")[0].split(";")
            explicit.append((*_range(rng), codes[name.strip()]))
    for a, b, c in explicit:  # data lines win over every @missing default
        cls[a : b + 1] = c
    return cls


def two_stage(cls: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    blocks, index, stage1 = [], {}, np.zeros(0x1100, np.uint16)
    for hi in range(0x1100):
        blk = cls[hi * 256 : (hi + 1) * 256].tobytes()
        if blk not in index:
            index[blk] = len(blocks)
            blocks.append(blk)
        stage1[hi] = index[blk]
    return stage1, np.frombuffer(b"".join(blocks), np.uint8)


def brackets(path: Path, unicode_data: Path) -> list[tuple[int, int, int]]:
    """(code point, canonical id, type 1 open / 2 close), sorted; an opener's id is its closer's."""
    canon = {}
    for line in unicode_data.read_text(encoding="utf-8").splitlines():
        f = line.split(";")
        if f[5] and not f[5].startswith("<") and " " not in f[5]:  # singleton canonical decomposition
            canon[int(f[0], 16)] = int(f[5], 16)
    out = []
    for line in path.read_text(encoding="utf-8").splitlines():
        line = line.split("#")[0].strip()
        if not line:
            continue
        cp, pair, kind = (x.strip() for x in line.split(";"))
        cp, pair = int(cp, 16), int(pair, 16)
        closer = pair if kind == "o" else cp
        out.append((cp, canon.get(closer, closer), 1 if kind == "o" else 2))
    return sorted(out)


def _packed(a: np.ndarray) -> str:
    return base64.b64encode(zlib.compress(a.tobytes(), 9)).decode("ascii")


def _char_class(cps: list[int]) -> str:
    """A regex character class of the given code points, as ranges of \\U escapes."""
    cps = sorted(cps)
    parts, i = [], 0
    while i < len(cps):
        j = i
        while j + 1 < len(cps) and cps[j + 1] == cps[j] + 1:
            j += 1
        parts.append(f"\\U{cps[i]:08x}" + (f"-\\U{cps[j]:08x}" if j > i else ""))
        i = j + 1
    return "[" + "".join(parts) + "]"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ucd", type=Path, default=Path("/usr/share/unicode"))
    args = ap.parse_args(argv)
    ucd = args.ucd
    derived = ucd / "extracted" / "DerivedBidiClass.txt"
    if not derived.exists():
        derived = ucd / "DerivedBidiClass.txt"
    files = [derived, ucd / "BidiBrackets.txt", ucd / "BidiTest.txt", ucd / "BidiCharacterTest.txt"]
    versions = {f.name: _version(f) for f in files}
    if len(set(versions.values())) != 1:
        raise SystemExit(f"UCD files of different versions: {versions}")
    version = versions[derived.name]

    cls = bidi_classes(derived)
    stage1, stage2 = two_stage(cls)
    assert np.array_equal(stage2.reshape(-1, 256)[stage1].reshape(-1), cls)
    br = brackets(ucd / "BidiBrackets.txt", ucd / "UnicodeData.txt")
    assert all(cls[cp] == CLASS_NAMES.index("ON") for cp, _, _ in br)
    nontrivial = np.flatnonzero(np.isin(cls, [CLASS_NAMES.index(n) for n in NONTRIVIAL])).tolist()

    out = ROOT / "glyphmask" / "_bidi_data.py"
    out.write_text(
        f'"""Unicode {version} bidi data for glyphmask.bidi. Generated by tools/gen_bidi_data.py: do not edit."""\n\n'
        f"UNICODE_VERSION = {version!r}\n"
        f"CLASS_NAMES = {CLASS_NAMES!r}\n"
        f"# zlib + base64: uint16 STAGE1[cp >> 8] -> block; uint8 STAGE2[block * 256 + (cp & 255)] -> class.\n"
        f"STAGE1 = {_packed(stage1)!r}\n"
        f"STAGE2 = {_packed(stage2)!r}\n"
        f"# BidiBrackets.txt: (code point, id, 1 = opening / 2 = closing); an opener's id is its closer's code\n"
        f"# point, both canonically mapped (U+232A -> U+3009), so a pair matches when the ids are equal.\n"
        f"BRACKETS = {tuple(br)!r}\n"
        f"# Code points of classes R, AL, AN and the explicit formatting characters: a text without them\n"
        f"# (in a left-to-right paragraph) is all level 0.\n"
        f"NONTRIVIAL = {_char_class(nontrivial)!r}\n",
        encoding="utf-8",
    )
    data = ROOT / "tests" / "data"
    data.mkdir(parents=True, exist_ok=True)
    for name in ("BidiTest.txt", "BidiCharacterTest.txt"):
        with (
            open(ucd / name, "rb") as src,
            open(data / f"{name}.gz", "wb") as raw,
            gzip.GzipFile(filename=name, mode="wb", fileobj=raw, compresslevel=9, mtime=0) as dst,
        ):
            shutil.copyfileobj(src, dst)
    print(
        f"Unicode {version}: {len(stage2) // 256} class blocks, {len(br)} brackets, "
        f"{out.stat().st_size} bytes in {out.relative_to(ROOT)}"
    )


if __name__ == "__main__":
    main()

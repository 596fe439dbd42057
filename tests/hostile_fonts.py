"""Hostile colour fonts built with fontTools for tests/test_hostile.py (issue 25): each is bytes, small.

The COLR v1 fonts follow tools/gen_color_fonts.py (FontBuilder, colorLib); the bitmap fonts put one PNG in an
sbix strike or replace one glyph's PNG in tests/data/cbdt.ttf (a subset of Noto Color Emoji).
"""

from __future__ import annotations

import io
import struct
import zlib
from pathlib import Path

from fontTools.colorLib.builder import buildCOLR, buildCPAL
from fontTools.fontBuilder import FontBuilder
from fontTools.pens.ttGlyphPen import TTGlyphPen
from fontTools.ttLib import TTFont
from fontTools.ttLib.tables import otTables as ot

DATA = Path(__file__).parent / "data"
UPEM = 1000
F = ot.PaintFormat


def _rect(x0, y0, x1, y1):
    p = TTGlyphPen(None)
    p.moveTo((x0, y0))
    p.lineTo((x0, y1))
    p.lineTo((x1, y1))
    p.lineTo((x1, y0))
    p.closePath()
    return p.glyph()


def builder(color_glyphs: dict, family: str = "GM Hostile") -> FontBuilder:
    """A TrueType font: .notdef, space, "sq" (a square), and ``color_glyphs`` (name -> char), each a square."""
    order = [".notdef", "space", "sq", *color_glyphs]
    fb = FontBuilder(UPEM, isTTF=True)
    fb.setupGlyphOrder(order)
    fb.setupCharacterMap({0x20: "space", **{ord(c): n for n, c in color_glyphs.items()}})
    glyphs = {".notdef": _rect(50, 0, 450, 700), "space": TTGlyphPen(None).glyph(), "sq": _rect(100, 0, 900, 800)}
    for n in color_glyphs:
        glyphs[n] = _rect(100, 0, 900, 800)
    fb.setupGlyf(glyphs)
    fb.setupHorizontalMetrics({n: (1000, getattr(glyphs[n], "xMin", 0) or 0) for n in order})
    fb.setupHorizontalHeader(ascent=800, descent=-200)
    ps = family.replace(" ", "") + "-Regular"
    fb.setupNameTable({"familyName": family, "styleName": "Regular", "psName": ps})
    fb.setupOS2(sTypoAscender=800, sTypoDescender=-200, usWinAscent=800, usWinDescent=200)
    fb.setupPost()
    return fb


def save(fb_or_font) -> bytes:
    font = fb_or_font.font if isinstance(fb_or_font, FontBuilder) else fb_or_font
    buf = io.BytesIO()
    font.save(buf)
    return buf.getvalue()


PALETTE = [[(1.0, 0.0, 0.0, 1.0), (0.0, 0.0, 1.0, 0.5), (0.0, 0.6, 0.0, 1.0), (1.0, 0.8, 0.0, 1.0)]]


def colorline_font(layers: int = 255, stops: int = 65535) -> bytes:
    """Glyph "A": ``layers`` (<= 255) PaintGlyph layers, each a linear gradient over one shared ColorLine of
    ``stops`` stops: a COLR v1 table written byte by byte (fontTools compiles a shared subtable once per
    reference, minutes for this one), the ColorLine held once, ``layers`` offsets leading to it."""
    from fontTools.ttLib.tables.DefaultTable import DefaultTable

    fb = builder({"A": "A"})
    gid = fb.font.getReverseGlyphMap()
    head = 34
    bgl = head  # BaseGlyphList: count, (glyph id, Offset32 to its paint)
    pcl = bgl + 4 + 6  # PaintColrLayers
    ll = pcl + 6  # LayerList: count, Offset32 per layer (all to the one PaintGlyph)
    pg = ll + 4 + 4 * layers  # PaintGlyph
    lin = pg + 6  # PaintLinearGradient
    cl = lin + 16  # ColorLine
    out = struct.pack(">HHIIHIIIII", 1, 0, 0, 0, 0, bgl, ll, 0, 0, 0)
    out += struct.pack(">IHI", 1, gid["A"], pcl - bgl)
    out += struct.pack(">BBI", 1, layers, 0)
    out += struct.pack(">I", layers) + struct.pack(">I", pg - ll) * layers
    out += struct.pack(">B", 10) + (lin - pg).to_bytes(3, "big") + struct.pack(">H", gid["sq"])
    out += struct.pack(">B", 4) + (cl - lin).to_bytes(3, "big") + struct.pack(">6h", 100, 0, 900, 0, 100, 800)
    out += struct.pack(">BH", 0, stops)
    out += b"".join(struct.pack(">hHh", round(16384 * k / max(1, stops - 1)), k % 4, 16384) for k in range(stops))
    colr = DefaultTable("COLR")
    colr.data = out
    fb.font["COLR"] = colr
    fb.font["CPAL"] = buildCPAL(PALETTE)
    return save(fb)


def solid_font(chars: str = "ABCDEFGHIJKLMNOPQRSTUVWXYZ", layers: int = 8) -> bytes:
    """COLR v1 glyphs for ``chars``, each ``layers`` solid squares (distinct glyphs: no raster is shared)."""
    fb = builder({f"c{i}": c for i, c in enumerate(chars)})
    paint = {
        "Format": F.PaintColrLayers,
        "Layers": [
            {"Format": F.PaintGlyph, "Glyph": "sq", "Paint": {"Format": F.PaintSolid, "PaletteIndex": k % 4}}
            for k in range(layers)
        ],
    }
    fb.font["COLR"] = buildCOLR(
        {f"c{i}": paint for i in range(len(chars))}, version=1, glyphMap=fb.font.getReverseGlyphMap()
    )
    fb.font["CPAL"] = buildCPAL(PALETTE)
    return save(fb)


def png(width: int, height: int, rgba=(255, 0, 0, 255)) -> bytes:
    """A valid RGBA PNG of one colour (zlib squeezes any size to a few KB)."""

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    row = b"\0" + bytes(rgba) * width
    raw = zlib.compress(row * height, 9)
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", raw) + chunk(b"IEND", b"")


def sbix_font(ppem: int, image: bytes | None = None, origin=(0, 0), family: str = "GM Hostile sbix") -> bytes:
    """Glyph "A" (char "A") as an sbix 'png ' of ``image`` (default: a 4x4 red PNG) in one strike of ``ppem``."""
    from fontTools.ttLib.tables._s_b_i_x import table__s_b_i_x
    from fontTools.ttLib.tables.sbixGlyph import Glyph
    from fontTools.ttLib.tables.sbixStrike import Strike

    fb = builder({"A": "A"}, family)
    table = table__s_b_i_x()
    strike = Strike(ppem=ppem, resolution=72)
    for n in fb.font.getGlyphOrder():
        strike.glyphs[n] = Glyph(glyphName=n)
    strike.glyphs["A"] = Glyph(
        glyphName="A",
        graphicType="png ",
        imageData=png(4, 4) if image is None else image,
        originOffsetX=origin[0],
        originOffsetY=origin[1],
    )
    table.strikes[ppem] = strike
    fb.font["sbix"] = table
    return save(fb)


def corrupt_png() -> bytes:
    """A PNG whose header is right (8x8) and whose image data is not zlib: it does not decode."""
    good = png(8, 8)
    k = good.index(b"IDAT")
    n = struct.unpack(">I", good[k - 4 : k])[0]
    bad = b"\x00garbage" * (n // 8 + 1)
    bad = bad[:n]
    return good[: k + 4] + bad + struct.pack(">I", zlib.crc32(b"IDAT" + bad) & 0xFFFFFFFF) + good[k + 4 + n + 4 :]


def cbdt_font(image: bytes) -> bytes:
    """tests/data/cbdt.ttf with its first emoji's PNG (U+1F600) replaced by ``image``."""
    font = TTFont(DATA / "cbdt.ttf")
    name = font.getBestCmap()[0x1F600]
    g = font["CBDT"].strikeData[0][name]
    g.ensureDecompiled()  # else fontTools writes back the glyph's raw bytes as read
    g.imageData = image
    return save(font)


def corrupt_glyf_font(family: str = "GM Hostile glyf") -> bytes:
    """builder()'s font with the second half of its glyf table overwritten ("A"'s outline points outside its
    bytes): the file opens, and drawing "A" is a FontError."""
    data = bytearray(save(builder({"A": "A"}, family)))
    for k in range(struct.unpack(">H", data[4:6])[0]):
        tag, _, off, n = struct.unpack(">4sIII", data[12 + 16 * k : 28 + 16 * k])
        if tag == b"glyf":
            data[off + n // 2 : off + n] = b"\xff" * (n - n // 2)
    return bytes(data)


# -- random colour tables for tests/test_color_fuzz.py ------------------------------------------------------

FUZZ_CHARS = "ABCDEF"


def _fuzz_colorline(rng, entries: int) -> dict:
    n = rng.choice((1, 2, 2, 3, 5, rng.randint(0, 40)))  # 0: a gradient without stops
    return {
        "Extend": rng.choice(("pad", "repeat", "reflect")),
        "ColorStop": [
            {
                "StopOffset": rng.uniform(-2, 1.99) if rng.random() < 0.2 else rng.random(),
                "PaletteIndex": _fuzz_palette_index(rng, entries),
                "Alpha": rng.random(),
            }
            for _ in range(n)
        ],
    }


def _fuzz_palette_index(rng, entries: int) -> int:
    r = rng.random()
    if r < 0.1:
        return 0xFFFF  # the text colour
    if r < 0.15:
        return rng.randint(entries, 0xFFFE)  # outside the palette
    return rng.randrange(max(1, entries))


def _fuzz_coord(rng) -> int:
    return rng.randint(-32768, 32767) if rng.random() < 0.15 else rng.randint(-300, 1300)


def _fuzz_paint(rng, glyphs: list, colour: list, entries: int, depth: int) -> dict:
    """A random COLR v1 paint (fontTools colorLib's dict form): gradients, glyphs, layers, transforms,
    composites and PaintColrGlyph references to any colour glyph (itself included: cycles)."""

    def child():
        return _fuzz_paint(rng, glyphs, colour, entries, depth + 1)

    leaves = ("solid", "linear", "radial", "sweep", "colrglyph")
    kinds = leaves if depth >= rng.choice((2, 4, 6)) else leaves + ("glyph",) * 4 + (
        "layers", "layers", "transform", "translate", "scale", "rotate", "skew", "composite", "deep"
    )  # fmt: skip
    k = rng.choice(kinds)
    a = rng.random
    if k == "solid":
        return {"Format": F.PaintSolid, "PaletteIndex": _fuzz_palette_index(rng, entries), "Alpha": a()}
    if k == "linear":
        p = {f"{c}{i}": _fuzz_coord(rng) for i in range(3) for c in "xy"}
        return {"Format": F.PaintLinearGradient, "ColorLine": _fuzz_colorline(rng, entries), **p}
    if k == "radial":
        p = {f"{c}{i}": _fuzz_coord(rng) for i in range(2) for c in "xy"}
        r = {f"r{i}": rng.choice((0, rng.randint(0, 2000), rng.randint(0, 65535))) for i in range(2)}
        return {"Format": F.PaintRadialGradient, "ColorLine": _fuzz_colorline(rng, entries), **p, **r}
    if k == "sweep":
        return {
            "Format": F.PaintSweepGradient,
            "ColorLine": _fuzz_colorline(rng, entries),
            "centerX": _fuzz_coord(rng),
            "centerY": _fuzz_coord(rng),
            "startAngle": rng.uniform(-180, 359),
            "endAngle": rng.uniform(-180, 359),
        }
    if k == "colrglyph":
        return {"Format": F.PaintColrGlyph, "Glyph": rng.choice(colour)}
    if k == "glyph":
        return {"Format": F.PaintGlyph, "Glyph": rng.choice(glyphs), "Paint": child()}
    if k == "layers":
        return {"Format": F.PaintColrLayers, "Layers": [child() for _ in range(rng.choice((1, 2, 3, 8, 40)))]}
    if k == "transform":
        m = [rng.uniform(-2, 2) if rng.random() < 0.8 else rng.uniform(-32768, 32767) for _ in range(4)]
        return {"Format": F.PaintTransform, "Paint": child(), "Transform": (*m, _fuzz_coord(rng), _fuzz_coord(rng))}
    if k == "translate":
        return {"Format": F.PaintTranslate, "Paint": child(), "dx": _fuzz_coord(rng), "dy": _fuzz_coord(rng)}
    if k == "scale":
        return {
            "Format": F.PaintScale,
            "Paint": child(),
            "scaleX": rng.uniform(-2, 1.99),
            "scaleY": rng.uniform(-2, 1.99),
        }
    if k == "rotate":
        c = {"centerX": _fuzz_coord(rng), "centerY": _fuzz_coord(rng)}
        return {"Format": F.PaintRotateAroundCenter, "Paint": child(), "angle": rng.uniform(-180, 359), **c}
    if k == "skew":  # 90 degrees included: an infinite tangent
        x, y = (rng.choice((90.0, -90.0, rng.uniform(-180, 359))) for _ in range(2))
        return {"Format": F.PaintSkew, "Paint": child(), "xSkewAngle": x, "ySkewAngle": y}
    if k == "composite":
        return {
            "Format": F.PaintComposite,
            "CompositeMode": rng.randrange(28),
            "SourcePaint": child(),
            "BackdropPaint": child(),
        }
    p = child()  # "deep": a chain of translations around it, past COLOR_MAX_DEPTH at times
    for _ in range(rng.randint(10, 40)):
        p = {"Format": F.PaintTranslate, "Paint": p, "dx": 1, "dy": 0}
    return p


def _corrupt_table(data: bytes, tag: bytes, rng, flips: int) -> bytes:
    """``data`` with ``flips`` random bytes of table ``tag`` replaced."""
    out = bytearray(data)
    for k in range(struct.unpack(">H", out[4:6])[0]):
        t, _, off, n = struct.unpack(">4sIII", out[12 + 16 * k : 28 + 16 * k])
        if t == tag and n:
            for _ in range(flips):
                out[off + rng.randrange(n)] = rng.randrange(256)
    return bytes(out)


def fuzz_colr_font(rng, family: str = "GM Fuzz COLR") -> bytes:
    """A font whose glyphs for FUZZ_CHARS are random COLR v1 paint graphs (see _fuzz_paint), random ClipBoxes,
    a random CPAL (or none); at times a few bytes of its COLR table overwritten."""
    names = {f"c{i}": c for i, c in enumerate(FUZZ_CHARS)}
    fb = builder(names, family)
    colour = list(names)
    glyphs = [".notdef", "space", "sq", *colour]
    entries = rng.choice((0, 1, 2, 4, 6))
    paints = {n: _fuzz_paint(rng, glyphs, colour, entries, 0) for n in colour}
    clips = {n: tuple(sorted((_fuzz_coord(rng), _fuzz_coord(rng)))) for n in colour if rng.random() < 0.3}
    clips = {n: (x0, rng.randint(-300, 300), x1, rng.randint(-300, 1300)) for n, (x0, x1) in clips.items()}
    fb.font["COLR"] = buildCOLR(paints, version=1, glyphMap=fb.font.getReverseGlyphMap(), clipBoxes=clips)
    if entries:
        pals = [[tuple(rng.random() for _ in range(4)) for _ in range(entries)] for _ in range(rng.choice((1, 1, 3)))]
        fb.font["CPAL"] = buildCPAL(pals)
    data = save(fb)
    return _corrupt_table(data, b"COLR", rng, rng.choice((1, 4, 16))) if rng.random() < 0.2 else data


def _fuzz_png(rng) -> bytes:
    r = rng.random()
    if r < 0.1:
        return corrupt_png()
    if r < 0.15:
        return png(8, 8)[: rng.randint(0, 60)]  # truncated (a header, or not even that)
    if r < 0.2:
        return b"not a png at all"
    w, h = rng.choice(((1, 1), (4, 4), (64, 64), (1, 5000), (3000, 1), (1100, 1000), (rng.randint(1, 300),) * 2))
    return png(w, h, tuple(rng.randrange(256) for _ in range(4)))


def fuzz_bitmap_font(rng, family: str = "GM Fuzz Bitmap") -> bytes:
    """An sbix font with 1-3 strikes of random ppem (0 and 65535 among them) whose glyphs for FUZZ_CHARS are
    random PNGs (huge, corrupt, truncated, not PNG) at random origins, or 'dupe' references (cycles too);
    or tests/data/cbdt.ttf with its first emoji's PNG replaced by a random one."""
    from fontTools.ttLib.tables._s_b_i_x import table__s_b_i_x
    from fontTools.ttLib.tables.sbixGlyph import Glyph
    from fontTools.ttLib.tables.sbixStrike import Strike

    if rng.random() < 0.25:
        return cbdt_font(_fuzz_png(rng))
    names = {f"c{i}": c for i, c in enumerate(FUZZ_CHARS)}
    fb = builder(names, family)
    table = table__s_b_i_x()
    for ppem in sorted({rng.choice((0, 1, 7, 20, 109, 300, 65535)) for _ in range(rng.randint(1, 3))}):
        strike = Strike(ppem=ppem, resolution=72)
        for n in fb.font.getGlyphOrder():
            strike.glyphs[n] = Glyph(glyphName=n)
        for n in names:
            if rng.random() < 0.2:
                strike.glyphs[n] = Glyph(glyphName=n, graphicType="dupe", referenceGlyphName=rng.choice(list(names)))
            else:
                o = (rng.randint(-32768, 32767), rng.randint(-32768, 32767)) if rng.random() < 0.2 else (0, 0)
                strike.glyphs[n] = Glyph(
                    glyphName=n, graphicType="png ", imageData=_fuzz_png(rng), originOffsetX=o[0], originOffsetY=o[1]
                )
        table.strikes[ppem] = strike
    fb.font["sbix"] = table
    return save(fb)

"""Generate the colour test fonts in tests/data: COLR v0, COLR v1, CBDT and sbix.

    python tools/gen_color_fonts.py [--emoji /path/to/NotoColorEmoji.ttf]

colr0.ttf and colr1.ttf are built from scratch with fontTools' FontBuilder and
colorLib (buildCOLR, buildCPAL): a few simple outlines (square, disc, triangle,
bar) and one colour glyph per paint kind, mapped to letters (see COLR1 below).
cbdt.ttf is Debian's Noto Color Emoji (CBDT/CBLC, `apt-get download
fonts-noto-color-emoji`, SIL OFL 1.1) subset to two emoji; sbix.ttf carries the
same two PNG images in an sbix strike (so CBDT and sbix must draw alike), plus
one glyph with a graphic type glyphmask cannot decode ('pdf ') and one 'dupe'.
Output is deterministic (fixed timestamps).
"""

from __future__ import annotations

import argparse
import io
import math
from pathlib import Path

from fontTools.colorLib.builder import buildCOLR, buildCPAL
from fontTools.fontBuilder import FontBuilder
from fontTools.pens.ttGlyphPen import TTGlyphPen
from fontTools.ttLib import TTFont
from fontTools.ttLib.tables import otTables as ot

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
UPEM = 1000
EPOCH = 3755376000  # 2023-01-01 in the font epoch (seconds since 1904), so rebuilds are byte-identical


def _rect(x0, y0, x1, y1):
    p = TTGlyphPen(None)
    p.moveTo((x0, y0))
    p.lineTo((x0, y1))
    p.lineTo((x1, y1))
    p.lineTo((x1, y0))
    p.closePath()
    return p.glyph()


def _disc(cx, cy, r):
    p = TTGlyphPen(None)
    n = 8  # quadratic arcs of 45 degrees: off-curve at r / cos(22.5 deg)
    k = r / math.cos(math.pi / n)
    p.moveTo((cx + r, cy))
    for i in range(n):
        a0, a1 = 2 * math.pi * i / n, 2 * math.pi * (i + 1) / n
        am = (a0 + a1) / 2
        p.qCurveTo(
            (round(cx + k * math.cos(am)), round(cy + k * math.sin(am))),
            (round(cx + r * math.cos(a1)), round(cy + r * math.sin(a1))),
        )
    p.closePath()
    return p.glyph()


def _triangle():
    p = TTGlyphPen(None)
    p.moveTo((100, 0))
    p.lineTo((500, 800))
    p.lineTo((900, 0))
    p.closePath()
    return p.glyph()


def _empty():
    return TTGlyphPen(None).glyph()


SHAPES = {
    "sq": lambda: _rect(100, 0, 900, 800),
    "disc": lambda: _disc(500, 400, 400),
    "tri": _triangle,
    "bar": lambda: _rect(100, 300, 900, 500),
    "small": lambda: _rect(300, 200, 700, 600),
}


def _builder(family: str, color_glyphs: dict, outlines: dict) -> FontBuilder:
    """A TrueType font: .notdef, space, the SHAPES, and ``color_glyphs`` (name -> char) whose own
    outline (the monochrome fallback) is ``outlines[name]`` (a SHAPES key) or empty."""
    order = [".notdef", "space", *SHAPES, *color_glyphs]
    fb = FontBuilder(UPEM, isTTF=True)
    fb.setupGlyphOrder(order)
    cmap = {0x20: "space", **{ord(c): n for n, c in color_glyphs.items()}}
    fb.setupCharacterMap(cmap)
    glyphs = {".notdef": _rect(50, 0, 450, 700), "space": _empty(), **{k: f() for k, f in SHAPES.items()}}
    for n in color_glyphs:
        glyphs[n] = SHAPES[outlines[n]]() if n in outlines else _empty()
    fb.setupGlyf(glyphs)
    fb.setupHorizontalMetrics({n: (1000, getattr(glyphs[n], "xMin", 0) or 0) for n in order})
    fb.setupHorizontalHeader(ascent=800, descent=-200)
    ps = family.replace(" ", "") + "-Regular"
    fb.setupNameTable(
        {
            "familyName": family,
            "styleName": "Regular",
            "fullName": family,
            "psName": ps,
            "uniqueFontIdentifier": ps,
            "version": "Version 1.000",
        }
    )
    fb.setupOS2(sTypoAscender=800, sTypoDescender=-200, usWinAscent=800, usWinDescent=200)
    fb.setupPost()
    fb.updateHead(created=EPOCH, modified=EPOCH)
    return fb


def _save(fb_or_font, name: str) -> None:
    font = fb_or_font.font if isinstance(fb_or_font, FontBuilder) else fb_or_font
    font.recalcTimestamp = False  # keep head.modified at EPOCH: rebuilds are byte-identical
    buf = io.BytesIO()
    font.save(buf)
    (DATA / name).write_bytes(buf.getvalue())
    print(f"{name}: {len(buf.getvalue())} bytes")


# -- COLR v0 -----------------------------------------------------------------------------

# Palette entries: 0 red, 1 blue at half alpha, 2 green, 3 yellow; palette 1 other hues, all opaque (so that
# renderers interpolating gradients unpremultiplied, as Skia does by default, agree with the spec's premultiplied).
PALETTES = [
    [(1.0, 0.0, 0.0, 1.0), (0.0, 0.0, 1.0, 0.5), (0.0, 0.6, 0.0, 1.0), (1.0, 0.8, 0.0, 1.0)],
    [(0.1, 0.1, 0.4, 1.0), (1.0, 0.5, 0.0, 1.0), (0.5, 0.0, 0.5, 1.0), (0.0, 0.8, 0.8, 1.0)],
]
FG = 0xFFFF


def colr0() -> None:
    names = {"A": "A", "B": "B"}
    fb = _builder("GM COLR v0 Test", names, {"A": "tri", "B": "tri"})
    fb.font["COLR"] = buildCOLR({"A": [("sq", 0), ("disc", 1), ("bar", FG)], "B": [("tri", 2)]}, version=0)
    fb.font["CPAL"] = buildCPAL(PALETTES)
    _save(fb, "colr0.ttf")


# -- COLR v1 -----------------------------------------------------------------------------


def _solid(i, alpha=1.0):
    return {"Format": ot.PaintFormat.PaintSolid, "PaletteIndex": i, "Alpha": alpha}


def _glyph(shape, paint):
    return {"Format": ot.PaintFormat.PaintGlyph, "Glyph": shape, "Paint": paint}


def _line(extend="pad", stops=((0.0, 0), (0.5, 3), (1.0, 1))):
    return {"Extend": extend, "ColorStop": [{"StopOffset": o, "PaletteIndex": i, "Alpha": 1.0} for o, i in stops]}


def _linear(extend="pad", p0=(300, 0), p1=(700, 0), p2=(300, 400)):
    return {
        "Format": ot.PaintFormat.PaintLinearGradient,
        "ColorLine": _line(extend),
        "x0": p0[0],
        "y0": p0[1],
        "x1": p1[0],
        "y1": p1[1],
        "x2": p2[0],
        "y2": p2[1],
    }


F = ot.PaintFormat
#: name -> (char, paint). Each exercises one paint kind.
COLR1 = {
    "solid": ("a", _glyph("sq", _solid(0, 0.8))),
    "linear_pad": ("b", _glyph("sq", _linear("pad"))),
    "linear_repeat": ("c", _glyph("sq", _linear("repeat"))),
    "linear_reflect": ("d", _glyph("sq", _linear("reflect", p2=(500, 800)))),  # skewed: p2 not perpendicular
    "radial": (
        "e",
        _glyph(
            "sq",
            {
                "Format": F.PaintRadialGradient,
                "ColorLine": _line("pad"),
                "x0": 450,
                "y0": 350,
                "r0": 50,
                "x1": 500,
                "y1": 400,
                "r1": 380,
            },
        ),
    ),
    "radial_repeat": (
        "f",
        _glyph(
            "sq",
            {
                "Format": F.PaintRadialGradient,
                "ColorLine": _line("repeat"),
                "x0": 500,
                "y0": 400,
                "r0": 0,
                "x1": 500,
                "y1": 400,
                "r1": 150,
            },
        ),
    ),
    "sweep": (
        "g",
        _glyph(
            "disc",
            {
                "Format": F.PaintSweepGradient,
                "ColorLine": _line("pad"),
                "centerX": 500,
                "centerY": 400,
                "startAngle": 30.0,
                "endAngle": 300.0,
            },
        ),
    ),
    "layers": (
        "h",
        {
            "Format": F.PaintColrLayers,
            "Layers": [_glyph("sq", _solid(2)), _glyph("disc", _solid(1)), _glyph("bar", _solid(FG))],
        },
    ),
    "transform": (
        "i",
        {
            "Format": F.PaintTransform,
            "Transform": {"xx": 0.8, "yx": 0.2, "xy": -0.3, "yy": 0.9, "dx": 120, "dy": 40},
            "Paint": _glyph("sq", _linear("pad")),
        },
    ),
    "translate_scale": (
        "j",
        {
            "Format": F.PaintTranslate,
            "dx": 100,
            "dy": -50,
            "Paint": {
                "Format": F.PaintScaleAroundCenter,
                "scaleX": 0.6,
                "scaleY": 0.8,
                "centerX": 500,
                "centerY": 400,
                "Paint": _glyph("disc", _solid(0)),
            },
        },
    ),
    "rotate": (
        "k",
        {
            "Format": F.PaintRotateAroundCenter,
            "angle": 30.0,
            "centerX": 500,
            "centerY": 400,
            "Paint": _glyph("bar", _solid(2)),
        },
    ),
    "skew": (
        "l",
        {
            "Format": F.PaintSkewAroundCenter,
            "xSkewAngle": 20.0,
            "ySkewAngle": 0.0,
            "centerX": 500,
            "centerY": 400,
            "Paint": _glyph("small", _solid(3)),
        },
    ),
    "scale_uniform": (
        "m",
        {
            "Format": F.PaintScaleUniform,
            "scale": 0.5,
            "Paint": {"Format": F.PaintRotate, "angle": 10.0, "Paint": _glyph("sq", _solid(0))},
        },
    ),
    "src_in": (
        "n",
        {
            "Format": F.PaintComposite,
            "CompositeMode": "src_in",
            "SourcePaint": _glyph("sq", _linear("pad")),
            "BackdropPaint": _glyph("disc", _solid(0)),
        },
    ),
    "dest_in": (
        "o",
        {
            "Format": F.PaintComposite,
            "CompositeMode": "dest_in",
            "SourcePaint": _glyph("bar", _solid(0)),
            "BackdropPaint": _glyph("disc", _solid(2)),
        },
    ),
    "multiply": (
        "p",
        {
            "Format": F.PaintComposite,
            "CompositeMode": "multiply",
            "SourcePaint": _glyph("disc", _solid(3)),
            "BackdropPaint": _glyph("sq", _linear("pad")),
        },
    ),
    "dest_out": (
        "q",
        {
            "Format": F.PaintComposite,
            "CompositeMode": "dest_out",
            "SourcePaint": _glyph("small", _solid(0)),
            "BackdropPaint": _glyph("sq", _solid(2)),
        },
    ),
    "screen": (
        "r",
        {
            "Format": F.PaintComposite,
            "CompositeMode": "screen",
            "SourcePaint": _glyph("disc", _solid(1)),
            "BackdropPaint": _glyph("sq", _solid(0)),
        },
    ),
    "colr_glyph": (
        "s",
        {
            "Format": F.PaintColrLayers,
            "Layers": [
                {"Format": F.PaintColrGlyph, "Glyph": "layers"},
                {
                    "Format": F.PaintTranslate,
                    "dx": 200,
                    "dy": 0,
                    "Paint": {"Format": F.PaintColrGlyph, "Glyph": "solid"},
                },
            ],
        },
    ),
    "clipped": ("t", _glyph("sq", _linear("pad"))),
    "foreground": ("u", _glyph("tri", _solid(FG, 0.5))),
    "too_deep": ("v", None),  # 40 nested translations: over the paint depth bound (see below)
    "cycle": ("w", {"Format": F.PaintColrGlyph, "Glyph": "cycle"}),
}
CLIPS = {"clipped": (200, 100, 800, 700)}


def _too_deep(n=40):
    p = _glyph("sq", _solid(0))
    for _ in range(n):
        p = {"Format": F.PaintTranslate, "dx": 1, "dy": 0, "Paint": p}
    return p


def colr1() -> None:
    names = {n: c for n, (c, _) in COLR1.items()}
    fb = _builder("GM COLR v1 Test", names, {"too_deep": "sq", "cycle": "tri", "solid": "tri"})
    paints = {n: (p if p is not None else _too_deep()) for n, (_, p) in COLR1.items()}
    fb.font["COLR"] = buildCOLR(paints, version=1, glyphMap=fb.font.getReverseGlyphMap(), clipBoxes=CLIPS)
    fb.font["CPAL"] = buildCPAL(PALETTES)
    _save(fb, "colr1.ttf")


# -- bitmaps: CBDT (subset of Noto Color Emoji) and sbix ------------------------------------

EMOJI = (0x1F600, 0x1F34E)  # grinning face, red apple


def cbdt(emoji_path: Path) -> list[bytes]:
    from fontTools import subset

    font = TTFont(emoji_path)
    opts = subset.Options()
    opts.layout_features = []
    opts.name_IDs = ["*"]
    opts.notdef_outline = True
    sub = subset.Subsetter(opts)
    sub.populate(unicodes=EMOJI)
    sub.subset(font)
    font["head"].created = font["head"].modified = EPOCH
    _save(font, "cbdt.ttf")
    cmap = font.getBestCmap()
    strike = font["CBDT"].strikeData[0]
    return (
        [strike[cmap[cp]].imageData for cp in EMOJI],
        font["CBLC"].strikes[0].bitmapSizeTable.ppemX,
        [strike[cmap[cp]].metrics for cp in EMOJI],
    )


def sbix(pngs, ppem, metrics) -> None:
    from fontTools.ttLib.tables._s_b_i_x import table__s_b_i_x
    from fontTools.ttLib.tables.sbixGlyph import Glyph
    from fontTools.ttLib.tables.sbixStrike import Strike

    names = {"grin": chr(EMOJI[0]), "apple": chr(EMOJI[1]), "pdf": "P", "dupe": "D"}
    fb = _builder("GM sbix Test", names, {"pdf": "sq"})
    table = table__s_b_i_x()
    strike = Strike(ppem=ppem, resolution=72)
    for n in fb.font.getGlyphOrder():
        strike.glyphs[n] = Glyph(glyphName=n)  # empty: no bitmap
    for n, png, m in zip(("grin", "apple"), pngs, metrics):
        # sbix places the bitmap's lower-left corner at (originOffsetX, originOffsetY) px from the pen.
        strike.glyphs[n] = Glyph(
            glyphName=n,
            graphicType="png ",
            imageData=png,
            originOffsetX=m.BearingX,
            originOffsetY=m.BearingY - m.height,
        )
    strike.glyphs["pdf"] = Glyph(glyphName="pdf", graphicType="pdf ", imageData=b"%PDF-1.4 not drawn")
    strike.glyphs["dupe"] = Glyph(glyphName="dupe", graphicType="dupe", referenceGlyphName="apple")
    table.strikes[ppem] = strike
    fb.font["sbix"] = table
    _save(fb, "sbix.ttf")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--emoji",
        type=Path,
        default=Path("/usr/share/fonts/truetype/noto/NotoColorEmoji.ttf"),
        help="Debian's CBDT Noto Color Emoji (fonts-noto-color-emoji)",
    )
    args = ap.parse_args()
    colr0()
    colr1()
    sbix(*cbdt(args.emoji))


if __name__ == "__main__":
    main()

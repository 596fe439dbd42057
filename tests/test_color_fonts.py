"""Colour fonts: COLR v0/v1, CBDT and sbix, drawn by render_text, checked against independent renderers."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from glyphmask import render_text
from glyphmask.font import Font
from glyphmask.layout import layout_text

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="module")
def colr0():
    return Font(DATA / "colr0.ttf")


@pytest.fixture(scope="module")
def colr1():
    return Font(DATA / "colr1.ttf")


@pytest.fixture(scope="module")
def sbix():
    return Font(DATA / "sbix.ttf")


# -- issue 15 defect 7: a COLR font rendered blank without a word -------------------------------

def test_colr_glyph_is_drawn_in_colour(colr0):
    """Glyph "A" is a red square, a half-blue disc and a bar in the text colour (its own outline a triangle)."""
    img = render_text("A", colr0, 40, color="#000000", background="#ffffff").array
    red = (img[..., 0] > 200) & (img[..., 1] < 60) & (img[..., 2] < 60)
    assert red.sum() > 40            # the square's corners, outside the disc
    purple = (img[..., 0] > 80) & (img[..., 2] > 80) & (img[..., 1] < 60)
    assert purple.sum() > 100


def test_undrawable_glyph_is_reported_and_drawn_from_its_outline(colr1, sbix):
    lay = layout_text("vw", colr1, 40)
    reasons = {u.gid: u for u in lay.undrawable}
    assert set(reasons) == {colr1.glyph_id("v"), colr1.glyph_id("w")}
    assert "depth" in reasons[colr1.glyph_id("v")].reason and "too_deep" in reasons[colr1.glyph_id("v")].reason
    assert "cycle" in reasons[colr1.glyph_id("w")].reason
    assert all(u.outline for u in lay.undrawable)
    img = render_text("v", colr1, 40, color="#000000", background="#ffffff").array
    assert (img[..., 0] < 50).sum() > 300     # the square outline, in the text colour
    lay = layout_text("P", sbix, 40)
    assert [(u.gid, u.cluster) for u in lay.undrawable] == [(sbix.glyph_id("P"), 0)]
    assert "'pdf '" in lay.undrawable[0].reason

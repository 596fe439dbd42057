"""The published scene schema (glyphmask.scene.schema) says what the loader accepts: the same item types, the
same fields per type and at the top, defaults the loader applies, and an example that loads and renders."""

import re

import numpy as np
import pytest

from glyphmask.scene import load_scene, render_scene
from glyphmask.scene.items import ITEM_TYPES
from glyphmask.scene.schema import EXAMPLE, ITEM_SCHEMAS, SCENE_SCHEMA

__all__ = []


def accepted_fields(scene: dict) -> set[str]:
    """The fields the loader lists when it refuses an unknown one (its own, authoritative list)."""
    with pytest.raises(ValueError) as e:
        load_scene(scene)
    m = re.search(r"expected one of the fields (.*)$", str(e.value))
    assert m, str(e.value)
    return set(re.findall(r"'([^']+)'", m.group(1)))


def test_item_types_are_the_loaders():
    assert sorted(ITEM_SCHEMAS) == sorted(ITEM_TYPES)


def takes_transform(kind: str) -> bool:
    """Whether the loader takes a "transform" on an item of this kind: a zero transform is refused as
    singular, not as unknown."""
    with pytest.raises(ValueError) as e:
        load_scene({"width": 4, "height": 4, "items": [{"type": kind, "transform": [0, 0, 0, 0, 0, 0]}]})
    return "items[0].transform: got [0, 0, 0, 0, 0, 0], expected an invertible transform" in str(e.value)


@pytest.mark.parametrize("kind", sorted(ITEM_TYPES))
def test_item_fields_are_the_loaders(kind):
    """The schema's fields are the ones the unknown-field message lists ("transform" too, which the scene
    model loads for the item), and "transform" is listed exactly where the loader takes it."""
    fields = accepted_fields({"width": 4, "height": 4, "items": [{"type": kind, "no_such_field": 1}]})
    assert ("transform" in fields) == takes_transform(kind)
    assert set(ITEM_SCHEMAS[kind]["properties"]) == fields
    assert set(ITEM_SCHEMAS[kind]["required"]) <= fields


def test_scene_fields_are_the_loaders():
    assert set(SCENE_SCHEMA["properties"]) == accepted_fields({"width": 4, "height": 4, "no_such_field": 1})


def test_example_uses_every_item_type_and_renders():
    assert {it["type"] for it in EXAMPLE["items"]} == set(ITEM_TYPES)
    img = render_scene(load_scene(EXAMPLE))
    assert img.array.shape == (EXAMPLE["height"], EXAMPLE["width"], 4)
    assert (img.array[..., :3] < 128).any(axis=-1).sum() > 500  # the items drew ink on the white canvas


@pytest.mark.parametrize("kind", ["line", "polyline", "path", "text", "rect", "circle", "stroke"])
def test_defaults_are_what_the_loader_applies(kind):
    """An item with every defaulted field spelled out as the schema's default draws exactly as one without."""
    props = ITEM_SCHEMAS[kind]["properties"]
    defaults = {k: v["default"] for k, v in props.items() if "default" in v}
    example = next(it for it in EXAMPLE["items"] if it["type"] == kind)
    base = {k: v for k, v in example.items() if k not in defaults}
    spelled = {**base, **defaults}
    assert spelled != base
    scenes = [{"width": 160, "height": 96, "items": [item]} for item in (spelled, base)]
    a, b = (render_scene(load_scene(s)).array for s in scenes)
    assert np.array_equal(a, b)

"""Random JSON values in every field of every scene item type and every text parameter, through the real app:
the answer is an image or a JSON error naming the field (422; 404 for a font that is not served), never a 500."""

from __future__ import annotations

import json

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

pytest.importorskip("fastapi", reason="the service extra (fastapi, uvicorn, httpx2) is not installed")

from fastapi.testclient import TestClient  # noqa: E402

from glyphmask.service.app import create_app  # noqa: E402
from glyphmask.service.engine import TEXT_FIELDS  # noqa: E402
from glyphmask.service.settings import Settings  # noqa: E402

__all__: list[str] = []

#: A valid item of each type; the test puts random values into its fields (and into the scene's own fields).
ITEMS = {
    "rect": {
        "type": "rect",
        "x": 1,
        "y": 2,
        "width": 8,
        "height": 6,
        "rx": 2,
        "ry": 1,
        "color": "#f00",
        "transform": [1, 0, 0.5, 1, 0, 0],
    },  # fmt: skip
    "circle": {"type": "circle", "cx": 8, "cy": 8, "r": 5, "color": "#0f0", "transform": [2, 0, 0, 1, -8, 0]},
    "ellipse": {"type": "ellipse", "cx": 8, "cy": 8, "rx": 6, "ry": 3, "color": "#00f"},
    "stroke": {
        "type": "stroke",
        "d": "M1 1 C 8 0 8 16 15 15",
        "width": 2,
        "cap": "round",
        "join": "bevel",
        "miter_limit": 4,
        "dash": [3, 1],
        "dash_offset": 1,
        "color": "#000",
        "transform": [0.8, 0.6, -0.6, 0.8, 4, 0],
    },  # fmt: skip
    "triangle": {"type": "triangle", "points": [[0, 0], [8, 0], [0, 8]], "color": "#f00"},
    "triangles": {"type": "triangles", "points": [[0, 0], [8, 0], [0, 8]], "colors": ["#f00"], "color": "#0f0"},
    "mesh": {
        "type": "mesh",
        "vertices": [[0, 0], [8, 0], [0, 8]],
        "triangles": [[0, 1, 2]],
        "colors": ["#f00"],
        "color": "#00f",
    },
    "line": {"type": "line", "from": [1, 1], "to": [9, 5], "width": 1.5, "cap": "round", "color": "#000"},
    "lines": {
        "type": "lines",
        "segments": [[1, 1, 9, 5]],
        "width": 1.0,
        "widths": [2.0],
        "cap": "butt",
        "colors": ["#123"],
        "color": "#000",
    },
    "polyline": {
        "type": "polyline",
        "points": [[1, 1], [9, 5], [3, 9]],
        "width": 1.0,
        "join": "miter",
        "cap": "square",
        "closed": False,
        "miter_limit": 4,
        "color": "#000",
    },
    "path": {"type": "path", "d": "M1 1H9V9Z", "fill_rule": "nonzero", "color": "#000"},
    "text": {
        "type": "text",
        "text": "Hi",
        "font": "DejaVuSans",
        "size": 8,
        "at": [1, 9],
        "color": "#000",
        "max_width": 20,
        "align": "left",
        "line_height": 1.0,
        "letter_spacing": 0.0,
    },
}
SCENE_FIELDS = ("width", "height", "background", "samples", "compositing", "edge_masks", "items")

HUGE = st.sampled_from(
    [10**400, -(10**400), 2**63, -(2**63) - 1, 2**64, 1e308, -1e308, 5e-324, 1e300, -1e300, 1e18, 2**53 + 1]
)
scalars = (
    st.none()
    | st.booleans()
    | st.integers(-(10**6), 10**6)
    | HUGE
    | st.floats(allow_nan=False, allow_infinity=False)
    | st.text(max_size=30)
    | st.sampled_from(
        [
            "",
            " ",
            "\u2003\u2003",
            "#fff",
            "#ff00ff80",
            "M0 0",
            "nan",
            "inf",
            "1e999",
            "DejaVuSans",
            "../x",
            "round",
            "evenodd",
            "samples",
            "exact",
        ]
    )
)
json_values = st.recursive(
    scalars,
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4),
    max_leaves=12,
)


def _deep(n: int) -> str:
    return "[" * n + "]" * n


@pytest.fixture(scope="module")
def client():
    s = Settings(max_text_chars=200, max_side=256, max_pixels=256 * 256, max_work=5_000_000, render_timeout=10)
    with TestClient(create_app(s), raise_server_exceptions=False) as c:
        yield c


def check(r) -> None:
    assert r.status_code in (200, 404, 422), (r.status_code, r.text[:300])
    if r.status_code != 200:
        body = r.json()
        assert set(body) == {"error", "detail"} and body["detail"], body
        assert r.status_code != 404 or body["error"] == "unknown_font", body


@settings(max_examples=120, deadline=None, suppress_health_check=list(HealthCheck), database=None)
@given(kind=st.sampled_from(sorted(ITEMS)), data=st.data())
def test_random_values_in_scene_item_fields(client, kind, data):
    item = dict(ITEMS[kind])
    for field in data.draw(st.lists(st.sampled_from(sorted(item)), min_size=1, max_size=3, unique=True)):
        item[field] = data.draw(json_values)
    scene = {"width": 16, "height": 16, "items": [item]}
    if data.draw(st.booleans()):
        scene[data.draw(st.sampled_from(SCENE_FIELDS))] = data.draw(json_values)
    check(client.post("/v1/scene", content=json.dumps(scene), headers={"content-type": "application/json"}))


@settings(max_examples=80, deadline=None, suppress_health_check=list(HealthCheck), database=None)
@given(data=st.data())
def test_random_values_in_text_fields(client, data):
    body = {"text": "Hi", "size": 12}
    for field in data.draw(
        st.lists(st.sampled_from([f.name for f in TEXT_FIELDS]), min_size=1, max_size=3, unique=True)
    ):
        body[field] = data.draw(json_values)
    check(client.post("/v1/text", content=json.dumps(body), headers={"content-type": "application/json"}))
    # The same values as query parameters (strings, as a URL carries them).
    query = {k: v if isinstance(v, str) else json.dumps(v) for k, v in body.items()}
    check(client.get("/v1/text", params=query))


@pytest.mark.parametrize(
    "raw",
    [
        _deep(100_000),
        '{"width": 1e999, "height": 4}',
        '{"width": NaN, "height": 4}',
        '{"width": 4, "height": 4, "items": [' + _deep(50_000) + "]}",
        '{"width": 4, "height": 4, "background": [' + "9" * 500 + ", 0, 0]}",
        '"fonts/DejaVuSans.ttf"',
        "\ud800",
        "[]",
        "null",
    ],
)
def test_hostile_bodies(client, raw):
    data = raw.encode("utf-8", "surrogatepass")
    check(client.post("/v1/scene", content=data, headers={"content-type": "application/json"}))
    check(client.post("/v1/text", content=data, headers={"content-type": "application/json"}))

"""GET /docs: the app's OpenAPI document as one self-contained HTML page.

FastAPI's stock /docs loads Swagger UI from a CDN, which an offline deployment cannot reach, and the
Swagger UI that PyPI bundles (swagger-ui-bundle 1.1.0: Swagger UI 4.15) predates OpenAPI 3.1, the
version FastAPI writes. This page is generated on the server from ``app.openapi()`` (the document
/openapi.json serves): no script, no request to any other host.
"""

from __future__ import annotations

import json
from html import escape
from typing import Any

from fastapi import FastAPI
from fastapi.responses import HTMLResponse

__all__ = ["add_docs", "docs_html"]

_METHODS = ("get", "post", "put", "patch", "delete")

_CSS = """
body { font: 14px/1.45 system-ui, sans-serif; margin: 0 auto; max-width: 1000px; padding: 16px 24px; color: #1a1a1a; }
h1 { font-size: 22px; margin: 0; } h2 { font-size: 17px; margin: 28px 0 8px; border-bottom: 1px solid #ddd; }
h3 { font-size: 13px; margin: 12px 0 4px; color: #444; }
code, .path { font: 13px ui-monospace, Menlo, Consolas, monospace; }
.op { border: 1px solid #ccd; border-radius: 6px; margin: 10px 0; background: #fafafc; }
.op > summary { padding: 8px 12px; cursor: pointer; display: flex; gap: 12px; align-items: baseline; }
.op > div { padding: 0 12px 10px; }
.method { font: 600 12px ui-monospace, monospace; color: #fff; border-radius: 4px; padding: 2px 8px; min-width: 40px;
          text-align: center; background: #555; }
.get { background: #1f6feb; } .post { background: #2da44e; } .delete { background: #cf222e; }
.summary { color: #555; }
table { border-collapse: collapse; width: 100%; font-size: 13px; }
th, td { text-align: left; vertical-align: top; padding: 4px 8px; border-bottom: 1px solid #e4e4ea; }
th { font-weight: 600; color: #444; } .req { color: #cf222e; font-size: 11px; }
a { color: #0b5cad; }
pre { background: #f4f4f8; padding: 8px 12px; border-radius: 6px; overflow-x: auto; font-size: 12px; }
"""


def _ref_name(ref: str) -> str:
    return ref.rsplit("/", 1)[-1]


def _type(s: dict[str, Any]) -> str:
    """A schema as short HTML: type, enum values, item types; references link to the schema section."""
    if "$ref" in s:
        name = escape(_ref_name(s["$ref"]))
        return f'<a href="#schema-{name}">{name}</a>'
    for key in ("anyOf", "oneOf"):
        if key in s and all("title" in x for x in s[key]):  # named variants (scene items): link each
            return " | ".join(f'<a href="#item-{escape(x["title"])}">{escape(x["title"])}</a>' for x in s[key])
        if key in s:
            parts = [_type(x) for x in s[key] if x.get("type") != "null"]
            out = " | ".join(dict.fromkeys(parts))
            return out + (" | null" if any(x.get("type") == "null" for x in s[key]) else "")
    if "enum" in s:
        return " | ".join(f"<code>{escape(json.dumps(v))}</code>" for v in s["enum"])
    if "const" in s:
        return f"<code>{escape(json.dumps(s['const']))}</code>"
    t = s.get("type", "any")
    if t == "array":
        return f"array of {_type(s.get('items', {}))}"
    if t == "object" and isinstance(s.get("additionalProperties"), dict):
        return f"object of {_type(s['additionalProperties'])}"
    if isinstance(t, list):
        return " | ".join(escape(str(x)) for x in t)
    return escape(str(t))


def _default(s: dict[str, Any]) -> str:
    """The default in JSON spelling (false, null, "left"), as a client writes it."""
    return f"<code>{escape(json.dumps(s['default']))}</code>" if "default" in s else ""


def _variants(s: dict[str, Any]) -> str:
    """The named object variants of an array field (the scene's item types), each with its own field table."""
    out = []
    for name, v in s.get("properties", {}).items():
        for variant in v.get("items", {}).get("oneOf", ()):
            if "title" in variant:
                title = escape(variant["title"])
                out.append(
                    f'<h3 id="item-{title}"><code>{escape(name)}</code> of type <code>{title}</code></h3>'
                    f"<p>{escape(variant.get('description', ''))}</p>{_properties(variant)}"
                )
    return "".join(out)


def _properties(s: dict[str, Any]) -> str:
    props, required = s.get("properties", {}), set(s.get("required", ()))
    if not props:
        extra = s.get("additionalProperties")
        return f"<p>{_type(s)}{' (any other keys allowed)' if extra is True else ''}</p>"
    rows = "".join(
        f"<tr><td><code>{escape(k)}</code>{' <span class=req>required</span>' if k in required else ''}</td>"
        f"<td>{_type(v)}</td><td>{_default(v)}</td><td>{escape(v.get('description', ''))}</td></tr>"
        for k, v in props.items()
    )
    more = (
        "<p>Other keys are passed on and checked by the library.</p>" if s.get("additionalProperties") is True else ""
    )
    return f"<table><tr><th>field</th><th>type</th><th>default</th><th>description</th></tr>{rows}</table>{more}"


def _operation(path: str, method: str, op: dict[str, Any], schemas: dict[str, Any]) -> str:
    anchor = escape(f"{method}-{path}")
    out = [
        f'<details class="op" open id="{anchor}"><summary><span class="method {method}">{method.upper()}</span>'
        f'<span class="path">{escape(path)}</span><span class="summary">{escape(op.get("summary", ""))}</span>'
        "</summary><div>"
    ]
    if op.get("description"):
        out.append(f"<p>{escape(op['description'])}</p>")
    params = op.get("parameters", [])
    if params:
        rows = "".join(
            f"<tr><td><code>{escape(p['name'])}</code>{' <span class=req>required</span>' if p.get('required') else ''}"
            f"</td><td>{escape(p.get('in', ''))}</td><td>{_type(p.get('schema', {}))}</td>"
            f"<td>{_default(p.get('schema', {}))}</td>"
            f"<td>{escape(p.get('description') or p.get('schema', {}).get('description', ''))}</td></tr>"
            for p in params
        )
        out.append(
            "<h3>Parameters</h3><table><tr><th>name</th><th>in</th><th>type</th><th>default</th>"
            f"<th>description</th></tr>{rows}</table>"
        )
    body = op.get("requestBody")
    if body:
        for media, content in body.get("content", {}).items():
            schema = content.get("schema", {})
            out.append(f"<h3>Request body <code>{escape(media)}</code>: {_type(schema)}</h3>")
            target = schemas.get(_ref_name(schema["$ref"]), {}) if "$ref" in schema else schema
            if target.get("description"):
                out.append(f"<p>{escape(target['description'])}</p>")
            out.append(_properties(target) + _variants(target))
            if "example" in target:
                example = escape(json.dumps(target["example"], indent=1))
                out.append(f"<h3>Example body</h3><pre><code>{example}</code></pre>")
    rows = "".join(
        f"<tr><td><code>{escape(code)}</code></td><td>{escape(r.get('description', ''))}</td>"
        f"<td>{', '.join(f'<code>{escape(m)}</code>' for m in r.get('content', {}))}</td></tr>"
        for code, r in op.get("responses", {}).items()
    )
    out.append(f"<h3>Responses</h3><table><tr><th>status</th><th>description</th><th>content</th></tr>{rows}</table>")
    out.append("</div></details>")
    return "".join(out)


def docs_html(spec: dict[str, Any]) -> str:
    """The HTML page for an OpenAPI document (a dict as ``app.openapi()`` returns it)."""
    info = spec.get("info", {})
    schemas = spec.get("components", {}).get("schemas", {})
    title = escape(f"{info.get('title', 'API')} {info.get('version', '')}".strip())
    ops = [
        _operation(path, m, item[m], schemas)
        for path, item in spec.get("paths", {}).items()
        for m in _METHODS
        if m in item
    ]
    models = "".join(
        f'<h3 id="schema-{escape(name)}">{escape(name)}</h3><p>{escape(s.get("description", ""))}</p>{_properties(s)}'
        for name, s in schemas.items()
    )
    return (
        f'<!doctype html><html lang="en"><head><meta charset="utf-8"><title>{title} API</title>'
        '<link rel="icon" href="data:,">'
        f'<meta name="viewport" content="width=device-width, initial-scale=1"><style>{_CSS}</style></head>'
        f"<body><h1>{title}</h1><p>{escape(info.get('description', ''))}</p>"
        '<p>OpenAPI document: <a href="/openapi.json">/openapi.json</a> (OpenAPI '
        f'{escape(str(spec.get("openapi", "")))}) · <a href="/">playground</a></p>'
        f"<h2>Endpoints</h2>{''.join(ops)}{'<h2>Schemas</h2>' + models if models else ''}</body></html>"
    )


def add_docs(app: FastAPI) -> None:
    """Serve docs_html(app.openapi()) at GET /docs (built on first request, then kept: the routes are fixed)."""
    page: list[str] = []

    @app.get("/docs", include_in_schema=False, response_class=HTMLResponse)
    async def docs() -> HTMLResponse:
        if not page:
            page.append(docs_html(app.openapi()))
        return HTMLResponse(page[0])

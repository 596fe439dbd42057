"""The playground and /docs in a real headless Chromium (Debian's chromium + chromium-driver, via selenium)
against a real uvicorn server on loopback: pages load, previews appear, errors show beside the field, and
no request leaves 127.0.0.1.

Set GLYPHMASK_SCREENSHOTS=DIR to keep a screenshot of each tab there (docs/playground-scene.png comes
from it).
"""

from __future__ import annotations

import os
import urllib.parse
import urllib.request
from pathlib import Path

import pytest

from live_server import running_server

__all__: list[str] = []

CHROMIUM, CHROMEDRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"
if not (os.access(CHROMIUM, os.X_OK) and os.access(CHROMEDRIVER, os.X_OK)):
    pytest.skip(
        f"{CHROMIUM} or {CHROMEDRIVER} is missing: apt-get install chromium chromium-driver (.ci/run installs them)",
        allow_module_level=True,
    )

from selenium import webdriver  # noqa: E402  (the test extra has selenium; only the browser may be absent)
from selenium.webdriver.chrome.service import Service  # noqa: E402
from selenium.webdriver.support.ui import Select, WebDriverWait  # noqa: E402

# Without the background-networking flags Chromium dials out at start (and a closed network refuses it).
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-dev-shm-usage",
    "--window-size=1280,860",
]
# chrome-untrusted: Chromium 150 loads its own internal pages (never the network) under this scheme.
LOCAL_SCHEMES = {"data", "blob", "about", "chrome", "chrome-untrusted", "devtools"}


@pytest.fixture(scope="module")
def server():
    with running_server() as (port, _):
        yield f"http://127.0.0.1:{port}"


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for flag in FLAGS + [f"--user-data-dir={tmp_path_factory.mktemp('chromium-profile')}"]:
        opts.add_argument(flag)
    opts.set_capability("goog:loggingPrefs", {"performance": "ALL", "browser": "ALL"})
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)
    driver.set_page_load_timeout(20)
    driver.set_script_timeout(20)
    try:
        yield driver
    finally:
        driver.quit()


@pytest.fixture
def shots(tmp_path):
    return Path(os.environ.get("GLYPHMASK_SCREENSHOTS") or tmp_path)


def open_page(driver, url: str):
    driver.get("about:blank")  # a fresh load, even where only the #fragment would differ from the last URL
    driver.get(url)


def wait(driver, condition, what: str, timeout: float = 15):
    return WebDriverWait(driver, timeout, poll_frequency=0.05).until(condition, f"timed out waiting for {what}")


def requested_urls(driver) -> list[str]:
    """Every URL the browser requested since the last call (DevTools Network events of the performance log)."""
    import json

    urls = []
    for entry in driver.get_log("performance"):
        msg = json.loads(entry["message"])["message"]
        if msg["method"] == "Network.requestWillBeSent":
            urls.append(msg["params"]["request"]["url"])
    return urls


def foreign(urls) -> list[str]:
    out = []
    for u in urls:
        p = urllib.parse.urlsplit(u)
        if p.scheme not in LOCAL_SCHEMES and p.hostname != "127.0.0.1":
            out.append(u)
    return out


def assert_only_local(driver, min_requests: int = 1):
    urls = requested_urls(driver)
    resources = driver.execute_script("return performance.getEntriesByType('resource').map(e => e.name)")
    assert len(urls) >= min_requests, urls  # the log works: the page's own requests are in it
    assert foreign(urls + resources) == [], "requests to other hosts"
    severe = [e for e in driver.get_log("browser") if e["level"] == "SEVERE" and "/v1/" not in e["message"]]
    assert severe == [], severe  # no script errors (failed /v1/ requests are the error tests' own)


IMAGE_STATE = """
const img = document.getElementById(arguments[0]);
if (!img.complete || !img.naturalWidth || !img.src.startsWith('blob:')) return null;
const c = document.createElement('canvas');
c.width = img.naturalWidth; c.height = img.naturalHeight;
const g = c.getContext('2d');
g.drawImage(img, 0, 0);
const px = g.getImageData(0, 0, c.width, c.height).data, colours = new Set();
for (let i = 0; i < px.length; i += 4) colours.add((px[i] << 24 | px[i + 1] << 16 | px[i + 2] << 8 | px[i + 3]) >>> 0);
return {src: img.src, width: img.naturalWidth, height: img.naturalHeight, colours: colours.size};
"""


def new_image(driver, img_id: str, old_src: str | None, what: str) -> dict:
    """Wait for a freshly loaded preview in <img id=img_id> (a new blob URL) and describe its pixels."""

    def ready(d):
        s = d.execute_script(IMAGE_STATE, img_id)
        return s if s and s["src"] != old_src else False

    return wait(driver, ready, what)


def test_text_tab_previews(server, browser, shots):
    open_page(browser, server + "/")
    assert browser.title == "glyphmask playground"
    state = new_image(browser, "img", None, "the text preview")
    assert state["width"] > 100 and state["height"] > 20 and state["colours"] > 2  # text, antialiased
    assert browser.find_element("id", "url").text.startswith("/v1/text?")
    # An edit previews again (debounced): a larger size gives a larger image.
    size = browser.find_element("name", "size")
    size.clear()
    size.send_keys("96")
    bigger = new_image(browser, "img", state["src"], "the preview after an edit")
    assert bigger["height"] > state["height"]
    # The text-only controls reach the URL: an outline (its colour sent only with a width), anchor, features.
    url = browser.find_element("id", "url")
    assert "stroke_color" not in url.text
    browser.find_element("name", "stroke_width").send_keys("3")
    outlined = new_image(browser, "img", bigger["src"], "the preview with an outline")
    assert "stroke_width=3" in url.text and "stroke_color=%23ffcc00" in url.text
    assert outlined["width"] > bigger["width"]  # the outline grows the image by its width on each side
    Select(browser.find_element("name", "anchor")).select_by_visible_text("mm")
    Select(browser.find_element("name", "direction")).select_by_visible_text("rtl")
    browser.find_element("name", "features").send_keys("liga=0")
    browser.find_element("name", "no_fallback").click()
    wanted = {"anchor=mm", "direction=rtl", "features=liga%3D0", "fallback=false"}
    wait(
        browser,
        lambda d: wanted <= set(url.text.split("?")[1].split("&")),
        "anchor, direction, features, fallback in the URL",
    )
    new_image(browser, "img", outlined["src"], "the preview with anchor, direction, features and no fallback")
    assert not browser.find_element("id", "err").text
    browser.save_screenshot(str(shots / "playground-text.png"))
    assert_only_local(browser, min_requests=3)


def test_scene_examples_render(server, browser, shots):
    open_page(browser, server + "/#scene")
    examples = browser.execute_script("return EXAMPLES")
    assert set(examples) >= {"triangles", "mesh", "lines", "text"}
    select = Select(browser.find_element("id", "example"))
    old = None
    for name in ["triangles", "mesh", "lines", "text"]:
        if name != "triangles":  # the tab opens on the first example
            select.select_by_value(name)
        state = new_image(browser, "scene-img", old, f"the {name!r} example's preview")
        assert (state["width"], state["height"]) == (examples[name]["width"], examples[name]["height"]), name
        assert state["colours"] > 3, name  # the items drew over the background (anti-aliased edges)
        assert browser.find_element("id", "scene-err").text == ""
        old = state["src"]
        browser.save_screenshot(str(shots / f"playground-scene-{name}.png"))
    assert_only_local(browser, min_requests=5)


def edit_scene(driver, transform: str):
    """Replace the editor's text by a JS expression of `t` (the current text) and fire an input event."""
    driver.execute_script(
        f"const ta = document.getElementById('scene'); const t = ta.value; ta.value = {transform};"
        "ta.dispatchEvent(new Event('input'));"
    )


def error_state(driver):
    return driver.execute_script("""
        const e = document.getElementById('scene-err'), m = document.getElementById('hl-mark');
        const ed = document.getElementById('editor').getBoundingClientRect(), r = e.getBoundingClientRect();
        return e.textContent ? {text: e.innerText, mark: m && m.textContent,
                                beside: r.top >= ed.bottom - 1 && r.top - ed.bottom < 40 && r.left < ed.right,
                                stale: document.getElementById('scene-img').classList.contains('stale')} : null;
    """)


def test_invalid_scene_shows_error_beside_field(server, browser, shots):
    open_page(browser, server + "/#scene")
    first = new_image(browser, "scene-img", None, "the first example's preview")

    # The service's 422 names items[0].points[1]: shown beside the editor, that value highlighted.
    edit_scene(browser, "t.replace('[110, 20]', '[110]')")
    err = wait(browser, error_state, "the 422 error")
    assert "422 invalid_field" in err["text"] and "items[0].points[1]" in err["text"], err
    assert err["mark"] == "[110]" and err["beside"] and err["stale"], err
    browser.save_screenshot(str(shots / "playground-scene-error.png"))
    browser.find_element("id", "scene-goto").click()  # selects the field in the textarea
    assert (
        browser.execute_script(
            "const t = document.getElementById('scene');return t.value.slice(t.selectionStart, t.selectionEnd)"
        )
        == "[110]"
    )

    # An unknown key is named after its item; the key itself is highlighted.
    edit_scene(browser, "t.replace('[110]', '[110, 20]').replace('\"color\": \"#268bd2\"', '\"colour\": \"#268bd2\"')")
    err = wait(browser, lambda d: (s := error_state(d)) and "colour" in s["text"] and s, "the unknown-key error")
    assert err["mark"] == '"colour": "#268bd2"', err

    # Invalid JSON is caught in the page (never sent) and its position marked.
    edit_scene(browser, "t.replace('\"colour\"', '\"color\"').replace('\"width\": 320,', '\"width\": 320,,')")
    err = wait(browser, lambda d: (s := error_state(d)) and "invalid_json" in s["text"] and s, "the JSON error")
    assert err["mark"] == ",", err

    # Fixed again: the error clears and a new preview replaces the stale one.
    edit_scene(browser, "t.replace('320,,', '320,')")
    again = new_image(browser, "scene-img", first["src"], "the preview after the fix")
    assert error_state(browser) is None and again["width"] == first["width"]
    assert_only_local(browser, min_requests=3)


def test_docs_page_lists_endpoints_offline(server, browser, shots):
    open_page(browser, server + "/docs")
    ops = browser.execute_script("return [...document.querySelectorAll('.op summary')].map(s => s.innerText)")
    listed = {" ".join(o.split()[:2]) for o in ops}
    assert {"GET /v1/text", "POST /v1/text", "POST /v1/scene", "GET /v1/fonts", "GET /healthz"} <= listed, ops
    scene = browser.find_element("id", "post-/v1/scene").text
    assert "format" in scene and "Request body" in scene and "width" in scene, scene  # parameters, body fields
    assert "max_width" in browser.find_element("id", "get-/v1/text").text
    browser.save_screenshot(str(shots / "docs.png"))
    assert_only_local(browser, min_requests=1)

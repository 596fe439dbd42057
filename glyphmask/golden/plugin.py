"""pytest plugin: golden images for a project's own tests (the ``golden_image`` fixture, ``--golden-update``).

Installed with glyphmask (the ``pytest11`` entry point ``glyphmask.golden.plugin``); nothing to configure::

    def test_badge(golden_image):
        golden_image("badge", glyphmask.render_text("v1.2", None, 24, background="#fff"))

``golden_image(name, image, *, tolerance=None)`` compares ``image`` (a glyphmask Image, a Pillow image, or a
uint8 numpy array of shape (H, W), (H, W, 3) or (H, W, 4)) with the stored ``<golden dir>/<name>.png``
under ``tolerance`` (``ImageTolerance``; the default: no pixel off by more than 32 levels of 1/255 and a mean
difference of at most 1 level over the drawing, premultiplied RGBA). On a mismatch the test fails with the
figures, and the expected | difference | actual triptych and the actual image go to the report folder. A
missing stored image fails too (nothing is written beside the tests unless asked).

``pytest --golden-update`` writes the stored images that are missing or out of tolerance (images within
tolerance are left alone, so an update does not churn files) and lists them at the end of the run (under
pytest-xdist too: each worker hands what it wrote to the controller, which prints one list). A size change is
reported with the expected | actual images side by side; a test that passes again removes its report files.

Options (ini / command line): ``golden_dir`` (default: ``golden/`` beside each test file; an ini value is
relative to the rootdir), ``golden_report_dir`` / ``--golden-report DIR`` (default ``golden-report`` in the
rootdir).
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field

import numpy as np
import pytest

from .cases import GoldenError
from .compare import ImageTolerance, compare_images
from .reference import decode_png
from .report import heat_scale, write_triptych

__all__ = ["GoldenImageMismatch", "GoldenImages", "as_rgba8", "golden_image"]

_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]*(/[A-Za-z0-9_][A-Za-z0-9_.-]*)*")


class GoldenImageMismatch(AssertionError):
    """The image differs from its stored golden image (or there is none): pytest reports it as a failure."""


def as_rgba8(image) -> np.ndarray:
    """A glyphmask Image, a Pillow image or a uint8 (H, W), (H, W, 3), (H, W, 4) array -> straight RGBA uint8.

    >>> as_rgba8(np.zeros((1, 2, 3), np.uint8))[0, 0].tolist()
    [0, 0, 0, 255]
    """
    from ..image import Image

    if isinstance(image, Image):
        return image.array
    if hasattr(image, "convert") and hasattr(image, "mode"):  # a Pillow image, without importing Pillow first
        return np.asarray(image.convert("RGBA"))
    a = image if isinstance(image, np.ndarray) else None
    if a is None or a.dtype != np.uint8 or a.size == 0 or not (a.ndim == 2 or (a.ndim == 3 and a.shape[2] in (3, 4))):
        got = f"{a.dtype} array of shape {a.shape}" if a is not None else type(image).__name__
        raise GoldenError(
            f"image: got {got}, expected a glyphmask Image, a Pillow image or a non-empty uint8 "
            "array of shape (H, W), (H, W, 3) or (H, W, 4)"
        )
    if a.ndim == 2:
        a = np.repeat(a[..., None], 3, axis=-1)
    if a.shape[2] == 3:
        a = np.concatenate([a, np.full(a.shape[:2] + (1,), 255, np.uint8)], axis=-1)
    return a


def _check_name(name) -> str:
    if not isinstance(name, str) or not _NAME.fullmatch(name.removesuffix(".png")) or ".." in name:
        raise GoldenError(
            f"name: got {name!r}, expected a relative name of letters, digits, '_', '-', '.' "
            "and '/' (for example 'buttons/ok')"
        )
    return name.removesuffix(".png")


@dataclass
class GoldenImages:
    """One run's settings and what ``--golden-update`` wrote (kept on the pytest config)."""

    update: bool
    report_dir: str
    golden_dir: str | None  # None: golden/ beside each test file
    written: list = field(default_factory=list)  # (path, "created" | "updated")

    def check(self, folder: str, name: str, image, tolerance=None) -> None:
        __tracebackhide__ = True
        name = _check_name(name)
        tol = ImageTolerance.of(tolerance)
        actual = as_rgba8(image)
        path = os.path.join(folder, name + ".png")
        expected = None
        if os.path.exists(path):
            with open(path, "rb") as f:
                expected = decode_png(f.read())
        diff = None
        if expected is None:
            problem = f"no stored image {path}"
        elif expected.shape != actual.shape:
            problem = (
                f"size {actual.shape[1]}x{actual.shape[0]}, the stored image {path} is "
                f"{expected.shape[1]}x{expected.shape[0]}"
            )
        else:
            result = compare_images(expected, actual, tol)
            if result.ok:
                self._clear_report(name)
                return
            problem, diff = f"differs from {path}: {'; '.join(result.problems)}", result.diff
        if self.update:
            self._write(path, actual, "created" if expected is None else "updated")
            self._clear_report(name)
            return
        written = self._write_report(name, expected, actual, diff, tol)
        raise GoldenImageMismatch(
            f"golden image {name!r}: {problem}\n{written}\nrun pytest --golden-update to store the new image"
        )

    def _write(self, path: str, rgba: np.ndarray, what: str) -> None:
        from PIL import Image as PILImage

        os.makedirs(os.path.dirname(path), exist_ok=True)
        PILImage.fromarray(np.ascontiguousarray(rgba), "RGBA").save(path)
        self.written.append((path, what))

    def _write_report(self, name, expected, actual, diff, tol) -> str:
        from PIL import Image as PILImage

        base = os.path.join(self.report_dir, name)
        os.makedirs(os.path.dirname(base), exist_ok=True)
        PILImage.fromarray(np.ascontiguousarray(actual), "RGBA").save(base + ".actual.png")
        if expected is None:
            return f"actual image: {base}.actual.png"
        write_triptych(base + ".png", expected, actual, diff, tol.max_diff)
        if diff is None:
            return f"expected | actual side by side: {base}.png; actual image: {base}.actual.png"
        scale = heat_scale(diff, tol.max_diff)
        return (
            f"triptych (expected | difference | actual): {base}.png (difference: yellow = {scale:g} levels, "
            f"magenta = over {tol.max_diff:g}); actual image: {base}.actual.png"
        )

    def _clear_report(self, name: str) -> None:
        """A test that passes (or was just updated) leaves no report files of an earlier failure behind."""
        base = os.path.join(self.report_dir, name)
        for path in (base + ".png", base + ".actual.png"):
            if os.path.exists(path):
                os.remove(path)


_KEY = pytest.StashKey[GoldenImages]()


def pytest_addoption(parser):
    group = parser.getgroup("golden", "golden images (glyphmask)")
    group.addoption(
        "--golden-update",
        action="store_true",
        default=False,
        help="write the golden images that are missing or out of tolerance",
    )
    group.addoption(
        "--golden-report",
        default=None,
        metavar="DIR",
        help="folder for triptychs and actual images of failing golden images (default: the "
        "golden_report_dir ini value)",
    )
    parser.addini(
        "golden_dir",
        "folder of stored golden images, relative to the rootdir (default: golden/ beside each test file)",
        default=None,
    )
    parser.addini(
        "golden_report_dir",
        "folder for triptychs of failing golden images, relative to the rootdir",
        default="golden-report",
    )


def pytest_configure(config):
    root = str(config.rootpath)
    report = config.getoption("golden_report") or config.getini("golden_report_dir")
    gdir = config.getini("golden_dir")
    config.stash[_KEY] = GoldenImages(
        update=config.getoption("golden_update"),
        report_dir=os.path.join(root, report),
        golden_dir=os.path.join(root, gdir) if gdir else None,
    )


_WORKER_KEY = "glyphmask_golden_written"


def pytest_sessionfinish(session):
    """An xdist worker hands what it wrote to the controller (execnet carries lists of strings)."""
    state = session.config.stash.get(_KEY, None)
    out = getattr(session.config, "workeroutput", None)
    if state is not None and out is not None:
        out[_WORKER_KEY] = [list(w) for w in state.written]


@pytest.hookimpl(optionalhook=True)  # a pytest-xdist hook: called only where xdist is installed
def pytest_testnodedown(node, error):
    """The controller collects each finished worker's list, so the summary below covers the whole run."""
    state = node.config.stash.get(_KEY, None)
    written = getattr(node, "workeroutput", {}).get(_WORKER_KEY, ())
    if state is not None:
        state.written.extend((path, what) for path, what in written)


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    state = config.stash.get(_KEY, None)
    if state is None or not state.written:
        return
    terminalreporter.section("golden images")
    for path, what in sorted(state.written):
        terminalreporter.write_line(f"{what}: {os.path.relpath(path, config.rootpath)}")
    created = sum(w == "created" for _, w in state.written)
    terminalreporter.write_line(f"{created} created, {len(state.written) - created} updated")


@pytest.fixture
def golden_image(request):
    """``golden_image(name, image, *, tolerance=None)``: compare ``image`` with the stored ``<name>.png`` (see the
    glyphmask.golden.plugin module); fails the test on a mismatch or a missing image."""
    state = request.config.stash[_KEY]
    folder = state.golden_dir or os.path.join(os.path.dirname(str(request.node.path)), "golden")

    def check(name: str, image, *, tolerance=None) -> None:
        __tracebackhide__ = True
        state.check(folder, name, image, tolerance)

    return check

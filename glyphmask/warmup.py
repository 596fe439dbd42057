"""No silent waits: say when numba compiles kernels (first run only) and compile them all ahead of time.

numba compiles a kernel the first time it is called with new argument types and caches the machine code in
``$NUMBA_CACHE_DIR``; later runs load it in milliseconds. ``compile_progress`` listens to numba's
"numba:compile" event, which fires only on a cache miss: on a warm cache it prints nothing; on a cold one it
says so once and then names each kernel as it compiles. ``warmup`` drives the public entry points (fill at
every quality and fill rule, fill_masks, render_text and text_coverage with their compositing options and
mixed-direction text, Canvas, render_scene with every item type, sample count, edge-mask mode and
compositing, polygon_masks) so that whatever kernels those use at the time are compiled, without a list of
kernel names to keep in step.

>>> import io
>>> with compile_progress(io.StringIO()) as p:
...     _ = fill_step(16)  # cached (or compiled, reported to the stream)
>>> p.compiled >= 0
True
"""

from __future__ import annotations

import os
import sys
import time
from contextlib import contextmanager

__all__ = [
    "STEPS",
    "CompileProgress",
    "add_warmup_subcommand",
    "cache_dir",
    "compile_progress",
    "default_jobs",
    "fill_step",
    "is_warm",
    "reports_compiles",
    "scene_step",
    "service_step",
    "text_step",
    "warm_marker",
    "warmup",
    "warmup_command",
]


def reports_compiles(command: str | None = None) -> bool:
    """Whether the command line reports compilations: on a terminal, and always for ``serve`` (its stderr is a
    log); ``GLYPHMASK_COMPILE_PROGRESS=1`` or ``0`` decides instead. Off elsewhere, so scripts reading stderr
    see only errors (bad input stays one line)."""
    env = os.environ.get("GLYPHMASK_COMPILE_PROGRESS", "").strip()
    if env in ("0", "1"):
        return env == "1"
    isatty = getattr(sys.stderr, "isatty", None)
    return command == "serve" or bool(isatty and isatty())


def cache_dir() -> str:
    """The folder numba caches compiled kernels in (``$NUMBA_CACHE_DIR``, set by glyphmask when unset)."""
    return os.environ.get("NUMBA_CACHE_DIR", "")


class CompileProgress:
    """Counts and reports numba compilations (cache misses) while installed; see ``compile_progress``.

    One line per kernel, begun when it starts compiling (so a long compile shows what it waits for) and
    ended with its time. Only outermost compilations count (a kernel compiles the helpers it calls inside its
    own). ``compiled``: how many; ``seconds``: their total time; ``names``: in order.
    """

    def __init__(self, stream=None, label: str = "glyphmask", announce: bool = True, prefix: str | None = None):
        self.stream = stream if stream is not None else sys.stderr
        self.label = label
        self.prefix = prefix  # set: one whole line per kernel as it ends, "  [prefix] name ... 1.2 s" (processes
        # writing to one stream at once would split each other's half lines)
        self.compiled = 0
        self.seconds = 0.0
        self.names: list[str] = []
        self._depth = 0
        self._start = 0.0
        self._said = not announce

    def _write(self, text: str) -> None:
        try:
            self.stream.write(text)
            self.stream.flush()
        except (OSError, ValueError):  # a closed or broken stream must not break a render
            pass

    def start(self, name: str) -> None:
        self._depth += 1
        if self._depth > 1:
            return
        if not self._said:
            self._said = True
            self._write(
                f"{self.label}: compiling kernels (first run only; numba caches them in {cache_dir()}; "
                "'glyphmask warmup' does this ahead of time)\n"
            )
        self._start = time.perf_counter()
        if self.prefix is None:
            self._write(f"  [{self.compiled + 1}] compiling {name} ... ")

    def end(self, name: str) -> None:
        self._depth -= 1
        if self._depth > 0:
            return
        dt = time.perf_counter() - self._start
        self.compiled += 1
        self.seconds += dt
        self.names.append(name)
        if self.prefix is None:
            self._write(f"{dt:.1f} s\n")
        else:
            self._write(f"  [{self.prefix}] compiled {name} ... {dt:.1f} s\n")

    def summary(self) -> None:
        """If anything compiled, print the total."""
        if self.compiled:
            self._write(
                f"{self.label}: compiled {self.compiled} kernels in {self.seconds:.1f} s; "
                "later runs load them from the cache\n"
            )


def _kernel_name(data) -> str:
    disp = data.get("dispatcher") if isinstance(data, dict) else None
    fn = getattr(disp, "py_func", None)
    if fn is None:
        return "kernel"
    mod = fn.__module__.removeprefix("glyphmask.")
    return f"{mod}.{fn.__qualname__}"


@contextmanager
def compile_progress(
    stream=None, label: str = "glyphmask", *, announce: bool = True, summary: bool = True, prefix: str | None = None
):
    """Report numba compilations to ``stream`` (default stderr) while the block runs; yields the
    CompileProgress. Silent when every kernel comes from the cache. ``announce``: say once, before the
    first kernel, that this is the first run's compilation; ``summary``: the total at the end; ``prefix``:
    whole lines, each naming the prefix (see CompileProgress)."""
    from numba.core import event

    progress = CompileProgress(stream, label, announce, prefix)

    class _Listener(event.Listener):
        def on_start(self, ev):
            progress.start(_kernel_name(ev.data))

        def on_end(self, ev):
            progress.end(_kernel_name(ev.data))

    listener = _Listener()
    event.register("numba:compile", listener)
    try:
        yield progress
    finally:
        event.unregister("numba:compile", listener)
        if summary:
            progress.summary()


# -- what warmup runs: the public entry points, every option that selects other kernels ----------------------

_PATH = "M1 1 L13 2 Q15 8 9 13 C6 15 2 12 3 8 Z M5 5 L9 5 L7 9 Z"  # lines, quadratics, cubics, a hole


def fill_step(samples: int) -> int:
    """fill at the quality of ``samples`` and exact area, both fill rules; fill_masks; coverage."""
    from .raster import FILL_RULES, coverage, fill, fill_masks

    n = 0
    for rule in FILL_RULES:
        for quality in (f"mask{samples}", "area"):
            fill(_PATH, 16, 16, fill_rule=rule, quality=quality)
            fill(_PATH, 16, 16, fill_rule=rule, quality=quality, transform=(0.5, 0.1, -0.1, 0.5, 2.25, 1.5))
            n += 2
        coverage(fill_masks(_PATH, 16, 16, fill_rule=rule, samples=samples))
        n += 1
    return n


def text_step(samples: int) -> int:
    """render_text and text_coverage: every bundled font, colour/background/gamma/linear/wrap options,
    mixed-direction and complex-script text with fallback fonts, outline text; Canvas; draw_text and
    composite_layer."""
    import numpy as np

    from .font import Font, emoji_font, list_fonts
    from .image import Canvas, composite_layer
    from .text import draw_text, render_text, text_coverage

    n = 0
    for f in list_fonts():
        render_text("Hamburgefonstiv", f.name, 14.3, samples=samples)
        n += 1
        if f.axes:  # off the default location: gvar deltas (TrueType), blended charstrings (CFF2)
            far = {a.tag: (a.max if a.max != a.default else a.min) for a in f.axes}
            render_text("Hamburgefonstiv", Font(f.path, variations=far), 14.3, samples=samples)
            n += 1
    emoji = emoji_font()
    if emoji is not None:  # colour glyphs
        render_text("Hi \U0001f600\U0001f44d\U0001f3fd", None, 20, fallback=[emoji], samples=samples)
        n += 1
    for background in (None, "#ffffff"):
        for linear in (False, True):
            for gamma in (1.0, 1.6):
                render_text(
                    "Hello, world\nfi ffl 0123",
                    None,
                    17.5,
                    color="#1a4d80c0",
                    background=background,
                    linear=linear,
                    gamma=gamma,
                    samples=samples,
                    max_width=60,
                    align="center",
                    padding=2,
                    letter_spacing=0.5,
                )
                n += 1
    # mixed directions (the bidi algorithm's kernels), an explicit direction, fallback fonts, complex scripts
    render_text(
        "Hello مرحبا (123) שלום!\nنص ثانٍ", None, 16, fallback=["NotoSansArabic-Regular"], max_width=90, samples=samples
    )
    render_text("\u2067abc\u2069 \u202bdef\u202c", None, 16, direction="rtl", samples=samples)
    render_text("नमस्ते", "NotoSansDevanagari-Regular", 16, samples=samples)
    n += 3
    # outline text: the stroke sweep (half-plane tile kernels) and the two-colour shading
    render_text("Outline", None, 15.5, stroke_width=1.25, samples=samples)
    render_text("Outline", None, 15.5, stroke_width=1.25, stroke_color="#c02010", background="#fff", samples=samples)
    n += 2
    text_coverage("Wq", None, 300, samples=samples)  # large glyphs
    cov = text_coverage("Hello", None, 16, samples=samples)
    for linear in (False, True):  # coverage composited by the caller (Canvas)
        canvas = Canvas(cov.shape[1], cov.shape[0], "#fff", linear=linear)
        canvas.draw_coverage(cov, "#204080c0")
        canvas.to_image()
    for channels in (3, 4):  # drawing into images: RGB and RGBA targets, both blending spaces, a layer
        for linear in (False, True):
            target = np.zeros((12, 40, channels), np.uint8)
            draw_text(target, (2, 10), "Hi", None, 12, samples=samples, linear=linear)
            composite_layer(target, np.zeros((2, 2, 4), np.float32), linear=linear)
    return n + 8


def scene_step(samples: int) -> int:
    """render_scene: every item type, opaque and translucent, every edge-mask mode and compositing;
    polygon_masks."""
    from .scene import COMPOSITING, EDGE_MASKS, polygon_masks, render_scene

    items = [
        {"type": "triangle", "points": [[1.3, 1.1], [30.7, 4.2], [6.5, 27.9]], "color": "#c03020"},
        {"type": "triangle", "points": [[40, 2], [60, 30], [34, 30]], "color": "#2060c080"},
        {
            "type": "mesh",
            "vertices": [[2, 34], [30, 34], [30, 60], [2, 60]],
            "triangles": [[0, 1, 2], [0, 2, 3]],
            "colors": ["#208040", "#80204080"],
        },
        {"type": "mesh", "vertices": [[34, 34], [62, 34], [48, 60]], "triangles": [[0, 1, 2]], "color": "#0008"},
        {"type": "line", "from": [2, 62], "to": [62, 40], "width": 2.5, "cap": "round", "color": "#000"},
        {"type": "line", "from": [2, 3], "to": [60, 8], "width": 0.5, "cap": "butt", "color": "#fff8"},
        {
            "type": "polyline",
            "points": [[5, 20], [20, 10], [35, 22], [50, 12]],
            "width": 3,
            "join": "round",
            "cap": "square",
            "color": "#804000",
        },
        {
            "type": "polyline",
            "points": [[10, 40], [30, 50], [50, 40]],
            "width": 2,
            "join": "miter",
            "closed": True,
            "color": "#00000080",
        },
        {"type": "path", "d": _PATH, "fill_rule": "evenodd", "color": "#30a0a0"},
        {
            "type": "triangles",
            "points": [[[2, 2], [10, 3], [4, 12]], [[12, 12], [20, 14], [14, 22]]],
            "colors": ["#f00", "#0000ff80"],
        },
        {
            "type": "lines",
            "segments": [[[2, 40], [30, 50]], [[5, 60], [60, 58]]],
            "widths": [1.5, 4],
            "cap": "round",
            "color": "#0a0",
        },
        {"type": "text", "text": "Scene text", "size": 13, "at": [4, 54], "color": "#202020"},
    ]
    n = 0
    for edge_masks in EDGE_MASKS:
        for compositing in COMPOSITING:
            for background in (None, "#f0f0f0"):
                scene = {
                    "width": 64,
                    "height": 64,
                    "samples": samples,
                    "edge_masks": edge_masks,
                    "compositing": compositing,
                    "items": items,
                }
                if background:
                    scene["background"] = background
                render_scene(scene)
                n += 1
    render_scene({"width": 64, "height": 64, "samples": samples, "items": items}, tiling=False)
    for edge_masks in EDGE_MASKS:  # the masks alone (union of convex polygons)
        polygon_masks(
            [[(1.5, 1.25), (14.5, 3.0), (4.0, 13.75)], [(8, 8), (15, 9), (15, 15), (9, 14)]],
            16,
            16,
            samples=samples,
            edge_masks=edge_masks,
        )
    return n + 1 + len(EDGE_MASKS)


def service_step(samples: int) -> int:
    """The service's own warm-up (glyphmask.service.engine.Engine.warm_up: its requests, every served font,
    both formats) with the fonts and settings of the environment (GLYPHMASK_*), as ``glyphmask serve``
    starts; it needs no service extra."""
    from .service.engine import Engine
    from .service.settings import Settings

    Engine(Settings.from_env()).warm_up(samples=(samples,))
    return 1


#: (name, function of the sample count): what ``warmup`` runs, in order.
STEPS = (("fill", fill_step), ("text", text_step), ("scene", scene_step), ("service", service_step))

#: The order jobs start in parallel: longest first (measured, load 2), and the first of each sample count
#: on different kernels, so that processes seldom wait for one another's compile (kernels/_numbacache.py).
_JOB_ORDER = ("scene", "text", "service", "fill")


def default_jobs() -> int:
    """Processes for a parallel warm-up: the CPU cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def _job(name: str, samples: int, live: bool) -> tuple[int, float, list[str]]:
    """One (step, sample count) in a worker process: (kernels compiled, seconds, their names). ``live``: report
    each kernel on this process's stderr as it ends (the parent's stderr)."""
    fn = dict(STEPS)[name]
    sink = sys.stderr if live else open(os.devnull, "w")
    t = time.perf_counter()
    with compile_progress(sink, announce=False, summary=False, prefix=f"{name} {samples}") as progress:
        fn(samples)
    return progress.compiled, time.perf_counter() - t, progress.names


def warm_marker() -> str:
    """The file a complete warm-up leaves in the cache folder, named for what numba keys its cache on besides
    each function (its version; the CPU name and features, or NUMBA_CPU_NAME / NUMBA_CPU_FEATURES), the
    package's sources and bounds checking: it says "everything is cached" only for what would load from
    there. Computed without importing numba (a ``serve --workers N`` supervisor never loads it)."""
    import hashlib
    from importlib import metadata

    import llvmlite.binding as ll

    from . import _env

    env = os.environ
    cpu = env.get("NUMBA_CPU_NAME") or ll.get_host_cpu_name()
    features = env["NUMBA_CPU_FEATURES"] if "NUMBA_CPU_FEATURES" in env else ll.get_host_cpu_features().flatten()
    key = "-".join((_env.source_digest(), metadata.version("numba"), cpu, features, env.get("NUMBA_BOUNDSCHECK", "")))
    return os.path.join(cache_dir(), f"glyphmask-warm-{hashlib.blake2b(key.encode(), digest_size=8).hexdigest()}")


def is_warm() -> bool:
    """Whether a complete ``warmup`` (every step, every sample count) filled this cache for these sources."""
    return bool(cache_dir()) and os.path.exists(warm_marker())


def warmup(samples=None, steps=None, stream=None, jobs: int = 1) -> dict:
    """Compile (or load from the cache) every kernel the fill, text, scene and service paths use.

    ``samples``: sample counts (default config.SAMPLE_COUNTS); ``steps``: names from STEPS (default all);
    ``jobs``: processes: above 1 the (step, sample count) pairs run in that many new processes at once,
    sharing numba's cache (kernels/_numbacache.py: no two compile the same kernel), this process only
    waiting for them. Reports each step and each kernel compiled to ``stream`` (default stderr); returns
    {"compiled": kernels compiled, "seconds": wall time, "steps": [(step, samples, compiled, seconds)]}.
    A complete run (every step and sample count) leaves ``warm_marker()`` in the cache folder.
    """
    from . import config

    samples = tuple(samples) if samples else tuple(config.SAMPLE_COUNTS)
    names = [s for s, _ in STEPS]
    steps = tuple(steps) if steps else tuple(names)
    for s in samples:
        if s not in config.SAMPLE_COUNTS:
            raise ValueError(f"samples: got {s!r}, expected one of {list(config.SAMPLE_COUNTS)}")
    for s in steps:
        if s not in names:
            raise ValueError(f"steps: got {s!r}, expected some of {names}")
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"jobs: got {jobs!r}, expected an integer >= 1")
    pairs = [(name, s) for name in names if name in steps for s in samples]
    jobs = min(jobs, len(pairs))
    out = stream if stream is not None else sys.stderr
    out.write(
        f"glyphmask warmup: {', '.join(steps)} at {' and '.join(map(str, samples))} samples "
        f"(numba cache: {cache_dir()}" + (f"; {jobs} processes)\n" if jobs > 1 else ")\n")
    )
    out.flush()
    t0 = time.perf_counter()
    report = []

    def said(name, s, k, dt) -> None:
        report.append((name, s, k, dt))
        out.write(
            f"  {name} {s} samples: "
            + (f"compiled {k} kernels in {dt:.1f} s\n" if k else f"nothing to compile ({dt:.2f} s)\n")
        )
        out.flush()

    if jobs > 1:
        compiled = _parallel(pairs, jobs, out is sys.stderr, said)
    else:
        with compile_progress(out, "glyphmask warmup", announce=False, summary=False) as progress:
            for name, s in pairs:
                before, t = progress.compiled, time.perf_counter()
                dict(STEPS)[name](s)
                said(name, s, progress.compiled - before, time.perf_counter() - t)
        compiled = progress.compiled
    total = time.perf_counter() - t0
    if set(steps) == set(names) and set(samples) == set(config.SAMPLE_COUNTS) and cache_dir():
        try:
            with open(warm_marker(), "w") as fh:
                fh.write(f"{time.strftime('%Y-%m-%dT%H:%M:%SZ', time.gmtime())} {compiled} compiled\n")
        except OSError:  # a read-only cache: nothing was written there either
            pass
    if compiled:
        out.write(
            f"glyphmask warmup: compiled {compiled} kernels in {total:.1f} s; later runs load them from the cache\n"
        )
    else:
        out.write(f"glyphmask warmup: nothing to compile, every kernel is in the cache ({total:.1f} s)\n")
    out.flush()
    return {"compiled": compiled, "seconds": total, "steps": report}


def _parallel(pairs, jobs: int, live: bool, said) -> int:
    """Run (step, samples) pairs in ``jobs`` new processes ("spawn": no state copied from this one, which need
    not even have imported numba); the number of kernels compiled."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    order = sorted(pairs, key=lambda p: (p[1], _JOB_ORDER.index(p[0]) if p[0] in _JOB_ORDER else len(_JOB_ORDER)))
    compiled = 0
    with ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
        futures = {pool.submit(_job, name, s, live): (name, s) for name, s in order}
        for fut in as_completed(futures):
            name, s = futures[fut]
            k, dt, _ = fut.result()  # a step's error is raised here, in the caller
            compiled += k
            said(name, s, k, dt)
    return compiled


# -- command line ------------------------------------------------------------------------------------------


def warmup_command(args) -> int:
    """``glyphmask warmup [--samples N ...] [--only STEP ...] [--jobs N]``."""
    warmup(args.samples, args.only, jobs=args.jobs or default_jobs())
    return 0


def add_warmup_subcommand(subparsers) -> None:
    """Add ``glyphmask warmup`` to an argparse subparsers object."""
    from . import config

    w = subparsers.add_parser("warmup", help="compile every kernel ahead of time (into numba's cache)")
    w.add_argument(
        "--samples",
        type=int,
        nargs="+",
        choices=list(config.SAMPLE_COUNTS),
        default=None,
        help="sample counts to compile for (default: all)",
    )
    w.add_argument(
        "--only",
        nargs="+",
        choices=[s for s, _ in STEPS],
        default=None,
        help="only these paths (default: all)",
    )
    w.add_argument(
        "--jobs",
        type=int,
        default=None,
        help="processes compiling at once (default: one per CPU core)",
    )
    w.set_defaults(run=warmup_command)

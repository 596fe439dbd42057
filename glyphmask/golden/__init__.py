"""Golden images: scene cases beside tiny-skia references (through resvg-py), checked against glyphmask.

One module per job: ``cases`` (folder layout, discovery, tolerances), ``reference`` (resvg-py references,
``update``, the manifest), ``exact`` (the exact area reference), ``compare`` (figures and ``check``),
``report`` (triptychs, summary, HTML) and ``cli`` (``glyphmask golden update|check``); ``plugin`` is the
pytest plugin for a project's own golden images (the ``golden_image`` fixture, ``--golden-update``).

A golden folder holds one sub-folder per topic and, per case, three files::

    golden-cases/<topic>/<case>.json   the scene (glyphmask.scene format)
    golden-cases/<topic>/<case>.svg    Scene.to_svg() of it, what the reference was rendered from
    golden-cases/<topic>/<case>.png    the reference: resvg (tiny-skia) rendering of the SVG
    golden-cases/manifest.json        resvg-py / resvg / tiny-skia versions, a sha256 per case

``update`` (re)writes the .svg and .png of cases through resvg-py and never
overwrites a reference whose pixels change unless ``force``; ``check`` renders
every case with glyphmask and compares in premultiplied RGBA with two criteria:

(a) agreement with tiny-skia: the largest per-pixel difference (max over the
    four premultiplied channels, in 1/255 levels) is at most the topic's ``max_diff``;
(b) accuracy: against the exact area reference (each item's exact area
    coverage composited in float), glyphmask's mean error over active pixels is
    at most ``ratio`` x tiny-skia's + ``margin``.

Active pixels are those where the reference, glyphmask or the exact image
differ from the bare background. A case may restrict itself to criterion (b)
(where glyphmask is deliberately different) or carry its own exact reference
path, in a ``"_golden"`` object of its JSON (keys starting with "_" are
ignored by the scene loader)::

    "_golden": {"criteria": ["b"], "why": "hairline: ...",
                "reference": {"d": "M0 0 ...", "fill_rule": "nonzero"}}

The tolerances and their derivation are in golden-cases/README.md. A project can
keep its own goldens with the same tool: ``update(root="my-goldens")``,
``check(root="my-goldens")``.

>>> import tempfile, json, os
>>> root = tempfile.mkdtemp()
>>> os.mkdir(os.path.join(root, "demo"))
>>> with open(os.path.join(root, "demo", "square.json"), "w") as f:
...     json.dump({"width": 8, "height": 8, "items": [{"type": "path", "d": "M2 2H6V6H2Z"}]}, f)
>>> [c.id for c in discover(root)]
['demo/square']
>>> img = exact_image(load_case(discover(root)[0])[0])
>>> img[3, 3].tolist(), img[0, 0].tolist()
([0.0, 0.0, 0.0, 255.0], [0.0, 0.0, 0.0, 0.0])
"""

from .cases import (
    DEFAULT_TOLERANCE,
    TOLERANCES,
    Case,
    GoldenError,
    Tolerance,
    default_root,
    discover,
    load_case,
    tolerance_for,
)
from .cli import add_golden_subcommands, golden_check_command, golden_update_command
from .compare import (
    CaseResult,
    ImageComparison,
    ImageTolerance,
    check,
    check_case,
    compare,
    compare_images,
    premultiply,
)
from .exact import exact_image, premultiply_color
from .reference import (
    KNOWN_RESVG,
    UpdateResult,
    case_hash,
    decode_png,
    manifest,
    reference_fonts,
    render_reference,
    resvg_versions,
    update,
)
from .report import CheckResult, triptych, write_report, write_triptych

__all__ = [
    "DEFAULT_TOLERANCE",
    "KNOWN_RESVG",
    "TOLERANCES",
    "Case",
    "CaseResult",
    "CheckResult",
    "GoldenError",
    "ImageComparison",
    "ImageTolerance",
    "Tolerance",
    "UpdateResult",
    "add_golden_subcommands",
    "case_hash",
    "check",
    "check_case",
    "compare",
    "compare_images",
    "decode_png",
    "default_root",
    "discover",
    "exact_image",
    "golden_check_command",
    "golden_update_command",
    "load_case",
    "manifest",
    "premultiply",
    "premultiply_color",
    "reference_fonts",
    "render_reference",
    "resvg_versions",
    "tolerance_for",
    "triptych",
    "update",
    "write_report",
    "write_triptych",
]

"""The old path of the colour glyph functions (glyphmask 0.1): they live in :mod:`glyphmask.colorfont`."""

from .colorfont import *  # noqa: F403
from .colorfont import __all__  # noqa: F401

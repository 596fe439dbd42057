"""Paths: outlines as verbs and points, from SVG path data, polygons or the fontTools pen protocol (both ways).

A Path is two arrays: ``verbs`` (uint8, one per drawing command) and
``points`` (float64, shape (P, 2)). MOVE and LINE take one point, QUAD two
(control, end), CUBIC three (control, control, end), CLOSE none. Every
contour is closed when filled, whether or not it ends with CLOSE.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Sequence
from typing import Any, NoReturn

import numpy as np
from fontTools.pens.basePen import BasePen
from numpy.typing import ArrayLike

__all__ = ["CLOSE", "CUBIC", "LINE", "MOVE", "QUAD", "Path", "PathPen", "as_path"]

MOVE, LINE, QUAD, CUBIC, CLOSE = 0, 1, 2, 3, 4
#: Points consumed by each verb.
VERB_POINTS = np.array([1, 1, 2, 3, 0], dtype=np.int64)

IDENTITY = (1.0, 0.0, 0.0, 1.0, 0.0, 0.0)


def _check_matrix(matrix: Any) -> tuple[float, ...]:
    """An affine matrix (a, b, c, d, e, f), SVG order: x' = a x + c y + e, y' = b x + d y + f."""
    try:
        m = tuple(float(v) for v in matrix)
    except (TypeError, ValueError):
        raise ValueError(f"transform: got {matrix!r}, expected six numbers (a, b, c, d, e, f)") from None
    if len(m) != 6 or not all(math.isfinite(v) for v in m):
        raise ValueError(f"transform: got {matrix!r}, expected six finite numbers (a, b, c, d, e, f)")
    return m


def _verb_array(verbs: Any) -> np.ndarray:
    """uint8 verb codes, or ValueError naming what was wrong (never a numpy overflow or index error)."""
    if isinstance(verbs, np.ndarray) and verbs.dtype == np.uint8 and verbs.ndim == 1:
        v = np.ascontiguousarray(verbs)
        bad = v.size and int(v.max()) > CLOSE
    else:
        try:
            v = np.asarray(verbs)
        except (TypeError, ValueError, OverflowError):
            v = np.asarray([], object)
        if v.size == 0 and v.dtype != object:
            return np.zeros(0, np.uint8)
        bad = v.dtype.kind not in "iu" or int(v.min()) < MOVE or int(v.max()) > CLOSE
        v = v.reshape(-1)
    if bad:
        shown = np.asarray(verbs, dtype=object).reshape(-1)[:8].tolist() if np.ndim(verbs) else verbs
        raise ValueError(f"verbs: got {shown!r:.80}, expected integer codes 0..4 (MOVE LINE QUAD CUBIC CLOSE)")
    return v.astype(np.uint8).reshape(-1)


def _point_array(points: Any) -> np.ndarray:
    """float64 (P, 2) points, or ValueError naming what was wrong."""
    try:
        p = np.asarray(points, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"points: got {points!r:.80}, expected an (P, 2) array of numbers") from None
    if p.size % 2 or (p.ndim == 2 and p.shape[1] != 2) or p.ndim > 2:
        raise ValueError(f"points: got shape {p.shape}, expected (P, 2)")
    return np.ascontiguousarray(p).reshape(-1, 2)


class Path:
    """A vector outline: contours of lines, quadratic and cubic Bezier curves.

    >>> p = Path.from_svg("M0 0 L10 0 L10 10 Z")
    >>> p.bounds()
    (0.0, 0.0, 10.0, 10.0)
    >>> Path.from_polygons([[(0, 0), (4, 0), (0, 4)]]).verbs.tolist()
    [0, 1, 1, 4]
    """

    __slots__ = ("verbs", "points")

    def __init__(self, verbs: ArrayLike = (), points: ArrayLike = ()) -> None:
        self.verbs = _verb_array(verbs)
        self.points = _point_array(points)
        need = int(VERB_POINTS[self.verbs].sum()) if self.verbs.size else 0
        if need != len(self.points):
            raise ValueError(f"points: verbs need {need} points, got {len(self.points)}")
        if self.verbs.size and self.verbs[0] != MOVE:
            raise ValueError("verbs: a path must start with MOVE")

    # -- construction -------------------------------------------------------

    @classmethod
    def from_svg(cls, d: str) -> Path:
        """Parse SVG path data (M L H V Q T C S A Z, absolute and relative)."""
        return _SvgParser(d).parse()

    @classmethod
    def from_polygons(cls, polygons: Iterable) -> Path:
        """Closed polygons, each an (N, 2) array-like of points."""
        verbs: list[int] = []
        pts: list[np.ndarray] = []
        for i, poly in enumerate(polygons):
            try:
                a = np.asarray(poly, dtype=np.float64)
            except (TypeError, ValueError):
                raise ValueError(f"polygons[{i}]: expected an (N, 2) array of numbers, got {poly!r:.80}") from None
            if a.ndim != 2 or a.shape[1] != 2:
                raise ValueError(f"polygons[{i}]: expected shape (N, 2), got {a.shape}")
            if len(a) == 0:
                continue
            verbs += [MOVE] + [LINE] * (len(a) - 1) + [CLOSE]
            pts.append(a)
        return cls(verbs, np.concatenate(pts) if pts else np.zeros((0, 2)))

    @classmethod
    def concat(cls, paths: Sequence[Path]) -> Path:
        """All contours of ``paths`` in one path."""
        paths = [as_path(p) for p in paths]
        if not paths:
            return cls()
        return cls(np.concatenate([p.verbs for p in paths]), np.concatenate([p.points for p in paths]))

    # -- queries and transforms ---------------------------------------------

    def __len__(self) -> int:
        return int(self.verbs.size)

    def __repr__(self) -> str:
        return f"Path({len(self.verbs)} verbs, {len(self.points)} points)"

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, Path)
            and np.array_equal(self.verbs, other.verbs)
            and np.array_equal(self.points, other.points)
        )

    def bounds(self) -> tuple[float, float, float, float] | None:
        """(xmin, ymin, xmax, ymax) of all points (control points included), or None if empty."""
        if not len(self.points):
            return None
        lo, hi = self.points.min(axis=0), self.points.max(axis=0)
        return (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))

    def transformed(self, matrix: Sequence[float] | np.ndarray) -> Path:
        """This path under the affine ``matrix`` (a, b, c, d, e, f)."""
        a, b, c, d, e, f = _check_matrix(matrix)
        x, y = self.points[:, 0], self.points[:, 1]
        return Path(self.verbs, np.stack([a * x + c * y + e, b * x + d * y + f], axis=1))

    def translated(self, dx: float, dy: float) -> Path:
        return self.transformed((1, 0, 0, 1, dx, dy))

    def scaled(self, sx: float, sy: float | None = None) -> Path:
        return self.transformed((sx, 0, 0, sx if sy is None else sy, 0, 0))

    def pen(self) -> PathPen:
        """A fontTools pen that appends to a new path: ``glyph.draw(pen); pen.path``."""
        return PathPen()

    def draw(self, pen: Any) -> None:  # a fontTools pen (moveTo, lineTo, qCurveTo, curveTo, closePath)
        """Replay this path into any fontTools pen (moveTo, lineTo, qCurveTo, curveTo, closePath, endPath).

        A contour ends with closePath where the path has CLOSE, else with endPath (an open contour, still
        filled as closed); a segment right after CLOSE starts a new contour at the closed one's start
        point, as SVG and the fill have it. Points are tuples of floats. ``path.draw(PathPen())`` gives the
        same path back (where no segment follows a CLOSE directly).

        >>> from fontTools.pens.recordingPen import RecordingPen
        >>> pen = RecordingPen()
        >>> Path.from_svg("M0 0 Q5 5 10 0 Z").draw(pen)
        >>> pen.value
        [('moveTo', ((0.0, 0.0),)), ('qCurveTo', ((5.0, 5.0), (10.0, 0.0))), ('closePath', ())]
        """
        pts = [tuple(p) for p in self.points.tolist()]
        i, open_, start = 0, False, None
        for v in self.verbs.tolist():
            if v == MOVE:
                if open_:
                    pen.endPath()
                start = pts[i]
                pen.moveTo(start)
                i, open_ = i + 1, True
                continue
            if v == CLOSE:
                if open_:  # a second CLOSE in a row has no contour left to close
                    pen.closePath()
                    open_ = False
                continue
            if not open_:
                pen.moveTo(start)
                open_ = True
            if v == LINE:
                pen.lineTo(pts[i])
            elif v == QUAD:
                pen.qCurveTo(pts[i], pts[i + 1])
            else:
                pen.curveTo(pts[i], pts[i + 1], pts[i + 2])
            i += (1, 1, 2, 3)[v]
        if open_:
            pen.endPath()

    def to_svg(self, precision: int = 6) -> str:
        """SVG path data for this path (absolute commands)."""
        out, i = [], 0
        fmt = lambda v: format(float(v), f".{precision}g")  # noqa: E731
        for v in self.verbs.tolist():
            k = int(VERB_POINTS[v])
            pts = " ".join(f"{fmt(x)} {fmt(y)}" for x, y in self.points[i : i + k])
            out.append("MLQCZ"[v] + (" " + pts if pts else ""))
            i += k
        return " ".join(out)


def as_path(obj: Path | str | Iterable) -> Path:
    """A Path from a Path, an SVG path-data string, or a sequence of polygons."""
    if isinstance(obj, Path):
        return obj
    if isinstance(obj, str):
        return Path.from_svg(obj)
    if obj is None:
        raise ValueError("path: got None, expected a Path, SVG path data or a list of polygons")
    try:
        return Path.from_polygons(obj)
    except TypeError:
        raise ValueError(
            f"path: got {type(obj).__name__}, expected a Path, SVG path data or a list of polygons"
        ) from None


class PathPen(BasePen):
    """fontTools pen protocol -> Path. Implements only the underscore methods BasePen asks for.

    >>> pen = PathPen()
    >>> pen.moveTo((0, 0)); pen.qCurveTo((5, 5), (10, 0)); pen.closePath()
    >>> pen.path.verbs.tolist()
    [0, 2, 4]
    """

    def __init__(self, glyphSet: Any = None) -> None:
        super().__init__(glyphSet)
        self._verbs: list[int] = []
        self._points: list[tuple[float, float]] = []

    def _moveTo(self, pt: tuple[float, float]) -> None:
        self._verbs.append(MOVE)
        self._points.append(pt)

    def _lineTo(self, pt: tuple[float, float]) -> None:
        self._verbs.append(LINE)
        self._points.append(pt)

    def _qCurveToOne(self, pt1: tuple[float, float], pt2: tuple[float, float]) -> None:
        self._verbs.append(QUAD)
        self._points += [pt1, pt2]

    def _curveToOne(self, pt1: tuple[float, float], pt2: tuple[float, float], pt3: tuple[float, float]) -> None:
        self._verbs.append(CUBIC)
        self._points += [pt1, pt2, pt3]

    def _closePath(self) -> None:
        self._verbs.append(CLOSE)

    def _endPath(self) -> None:
        # An open contour is still closed when filled; nothing to record.
        pass

    @property
    def path(self) -> Path:
        return Path(self._verbs, np.array(self._points, dtype=np.float64).reshape(-1, 2))


# -- SVG path data -----------------------------------------------------------

_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_SEPARATORS = " \t\r\n\f,"
_ARGS = {"M": 2, "L": 2, "H": 1, "V": 1, "Q": 4, "T": 2, "C": 6, "S": 4, "A": 7, "Z": 0}


class _SvgParser:
    """Recursive-descent reader of SVG path data with positions for error messages."""

    def __init__(self, d: object) -> None:
        if not isinstance(d, str):
            raise ValueError(f"path data: expected a string, got {type(d).__name__}")
        self.d = d
        self.i = 0
        self.verbs: list[int] = []
        self.pts: list[tuple[float, float]] = []

    def error(self, what: str, pos: int | None = None) -> NoReturn:
        pos = self.i if pos is None else pos
        snippet = self.d[pos : pos + 12]
        if not snippet:
            tok = "end of data"
        elif snippet[0].isspace():  # a space SVG does not separate with (Unicode spaces)
            tok = snippet
        else:
            tok = snippet.split()[0]
        raise ValueError(f"path data: {what} at position {pos} (near {tok!r})")

    def skip(self) -> None:
        d, i = self.d, self.i
        while i < len(d) and d[i] in _SEPARATORS:
            i += 1
        self.i = i

    def number(self) -> float:
        self.skip()
        m = _NUMBER.match(self.d, self.i)
        if not m:
            self.error("expected a number")
        self.i = m.end()
        v = float(m.group())
        if not math.isfinite(v):
            self.error("number out of range", m.start())
        return v

    def flag(self) -> bool:
        self.skip()
        if self.i < len(self.d) and self.d[self.i] in "01":
            self.i += 1
            return self.d[self.i - 1] == "1"
        self.error("expected an arc flag (0 or 1)")

    def at_number(self) -> bool:
        self.skip()
        return self.i < len(self.d) and (self.d[self.i].isdigit() or self.d[self.i] in "+-.")

    def emit(self, verb: int, *pts: tuple[float, float]) -> None:
        self.verbs.append(verb)
        self.pts.extend(pts)

    def parse(self) -> Path:
        d = self.d
        cur = start = (0.0, 0.0)
        last_ctrl = None  # reflected control point source for S / T
        last_cmd = ""
        self.skip()
        if self.i < len(d) and d[self.i] not in "Mm":
            self.error("path data must start with M or m")
        while True:
            self.skip()
            if self.i >= len(d):
                break
            ch = d[self.i]
            if ch.upper() in _ARGS:
                cmd = ch
                self.i += 1
                cmd_pos = self.i - 1
            elif last_cmd and self.at_number() and last_cmd.upper() != "Z":
                cmd = {"M": "L", "m": "l"}.get(last_cmd, last_cmd)  # implicit repeat
                cmd_pos = self.i
            else:
                self.error(f"unsupported command {ch!r}" if ch.isalpha() else "unexpected character")
            up, rel = cmd.upper(), cmd.islower()
            ox, oy = cur if rel else (0.0, 0.0)
            if up == "Z":
                self.emit(CLOSE)
                cur = start
                last_ctrl, last_cmd = None, cmd
                continue
            if not self.at_number():
                self.error(f"command {cmd!r} needs {_ARGS[up]} numbers", cmd_pos)
            if up == "M":
                x, y = self.number() + ox, self.number() + oy
                self.emit(MOVE, (x, y))
                cur = start = (x, y)
                last_ctrl = None
            elif up in "LHV":
                if up == "L":
                    x, y = self.number() + ox, self.number() + oy
                elif up == "H":
                    x, y = self.number() + ox, cur[1]
                else:
                    x, y = cur[0], self.number() + oy
                self.emit(LINE, (x, y))
                cur, last_ctrl = (x, y), None
            elif up in "QT":
                if up == "Q":
                    c = (self.number() + ox, self.number() + oy)
                else:
                    # (last_ctrl: set by that Q or T)
                    c = _reflect(last_ctrl, cur) if last_cmd.upper() in "QT" else cur  # type: ignore[arg-type]
                p = (self.number() + ox, self.number() + oy)
                self.emit(QUAD, c, p)
                cur, last_ctrl = p, c
            elif up in "CS":
                if up == "C":
                    c1 = (self.number() + ox, self.number() + oy)
                else:
                    # (last_ctrl: set by that C or S)
                    c1 = _reflect(last_ctrl, cur) if last_cmd.upper() in "CS" else cur  # type: ignore[arg-type]
                c2 = (self.number() + ox, self.number() + oy)
                p = (self.number() + ox, self.number() + oy)
                self.emit(CUBIC, c1, c2, p)
                cur, last_ctrl = p, c2
            else:  # A
                rx, ry, rot = self.number(), self.number(), self.number()
                large, sweep = self.flag(), self.flag()
                p = (self.number() + ox, self.number() + oy)
                if not (math.isfinite(p[0]) and math.isfinite(p[1])):
                    self.error("arc end point out of range", cmd_pos)
                try:
                    cubics = _arc_to_cubics(cur, p, rx, ry, rot, large, sweep)
                except ValueError:
                    self.error(f"arc out of range (radii {rx!r}, {ry!r}, to {p[0]!r}, {p[1]!r})", cmd_pos)
                for c1, c2, q in cubics:
                    self.emit(CUBIC, c1, c2, q)
                if not self.verbs or self.verbs[-1] != CUBIC or self.pts[-1] != p:
                    self.emit(LINE, p)  # degenerate arc: a straight line, per SVG
                cur, last_ctrl = p, None
            last_cmd = cmd
        return Path(self.verbs, np.array(self.pts, dtype=np.float64).reshape(-1, 2))


def _reflect(ctrl: tuple[float, float], about: tuple[float, float]) -> tuple[float, float]:
    return (2 * about[0] - ctrl[0], 2 * about[1] - ctrl[1])


def _arc_to_cubics(
    p0: tuple[float, float], p1: tuple[float, float], rx: float, ry: float, phi_deg: float, large: bool, sweep: bool
) -> list[tuple[tuple[float, float], tuple[float, float], tuple[float, float]]]:
    """SVG endpoint arc -> cubic Beziers, each spanning at most 90 degrees (SVG 1.1 F.6).

    Computed in units of S = the largest of the half chord and the radii, so no square overflows
    or underflows for any finite input, and with points taken relative to p0 (cos(t) - cos(t1) as a
    product of sines), so an arc whose radius dwarfs its chord stays accurate instead of cancelling.
    Raises ValueError when the arc cannot be represented (it would reach beyond finite coordinates).
    """
    (x0, y0), (x1, y1) = p0, p1
    rx, ry = abs(rx), abs(ry)
    if (x0, y0) == (x1, y1) or rx == 0 or ry == 0:
        return []
    phi = math.radians(phi_deg % 360.0)
    cp, sp = math.cos(phi), math.sin(phi)
    dx, dy = x0 / 2 - x1 / 2, y0 / 2 - y1 / 2
    S = max(abs(dx), abs(dy), rx, ry)
    dx, dy, rx, ry = dx / S, dy / S, rx / S, ry / S
    if rx == 0 or ry == 0:  # radii negligible against the chord: scaled up they have no shape
        return []
    x1p, y1p = cp * dx + sp * dy, -sp * dx + cp * dy
    lam = math.hypot(x1p / rx, y1p / ry)
    if not math.isfinite(lam):
        return []
    if lam > 1:  # radii too small: scale up (F.6.6)
        rx, ry = rx * lam, ry * lam
    num = rx * rx * ry * ry - rx * rx * y1p * y1p - ry * ry * x1p * x1p
    den = rx * rx * y1p * y1p + ry * ry * x1p * x1p
    if den == 0:  # the chord vanishes against the radii: the small arc is the chord itself
        if large:
            raise ValueError("arc out of range")
        return []
    coef = math.sqrt(max(0.0, num / den))
    if large == sweep:
        coef = -coef
    cxp, cyp = coef * rx * y1p / ry, -coef * ry * x1p / rx

    def angle(ux: float, uy: float, vx: float, vy: float) -> float:
        return math.atan2(ux * vy - uy * vx, ux * vx + uy * vy)

    t1 = angle(1, 0, (x1p - cxp) / rx, (y1p - cyp) / ry)
    dt = angle((x1p - cxp) / rx, (y1p - cyp) / ry, (-x1p - cxp) / rx, (-y1p - cyp) / ry)
    if not (math.isfinite(t1) and math.isfinite(dt)):
        raise ValueError("arc out of range")
    if not sweep and dt > 0:
        dt -= 2 * math.pi
    elif sweep and dt < 0:
        dt += 2 * math.pi
    if large and abs(dt) < math.pi * (1 - 1e-9):  # a large arc the angles could not resolve
        raise ValueError("arc out of range")
    n = max(1, math.ceil(abs(dt) / (math.pi / 2) - 1e-9))
    step = dt / n
    k = 4.0 / 3.0 * math.tan(step / 4)

    def point(u: float) -> tuple[float, float]:  # p0 + (ellipse point at t1 + u) - (ellipse point at t1)
        h = math.sin(u / 2)
        dc, ds = -2 * math.sin(t1 + u / 2) * h, 2 * math.cos(t1 + u / 2) * h
        return (x0 + S * (rx * cp * dc - ry * sp * ds), y0 + S * (rx * sp * dc + ry * cp * ds))

    def deriv(u: float) -> tuple[float, float]:
        ct, st = math.cos(t1 + u), math.sin(t1 + u)
        return (S * (-rx * cp * st - ry * sp * ct), S * (-rx * sp * st + ry * cp * ct))

    out = []
    for i in range(n):
        pa, pb = point(i * step), point((i + 1) * step)
        da, db = deriv(i * step), deriv((i + 1) * step)
        c1 = (pa[0] + k * da[0], pa[1] + k * da[1])
        c2 = (pb[0] - k * db[0], pb[1] - k * db[1])
        out.append((c1, c2, pb if i < n - 1 else (x1, y1)))
    if not all(math.isfinite(v) for c in out for q in c for v in q):
        raise ValueError("arc out of range")
    return out

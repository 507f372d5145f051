"""The varied parameters of a study: a full grid, a list of points, or random samples.

Each kind knows its names, its number of points, the point at an index (so that a worker can be
given a range of indices without the whole table), and a description for the study fingerprint.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math

import numpy as np

from .._fmu import StudyError


def _plain(v):
    """A numpy scalar as the Python value it holds (values are kept as given otherwise)."""
    return v.item() if isinstance(v, np.generic) else v


def _values_digest(columns):
    h = hashlib.sha256()
    for col in columns:
        h.update(json.dumps([_plain(v) for v in col]).encode())
        h.update(b"\n")
    return h.hexdigest()


class Parameters:
    """Base of the parameter kinds; `names`, `len()`, `point(i)`, `columns()`, `describe()`."""

    names: tuple

    def __len__(self):
        raise NotImplementedError

    def point(self, i):
        raise NotImplementedError

    def columns(self, indices=None):
        """The values of each parameter for the given point indices (all points by default)."""
        idx = range(len(self)) if indices is None else indices
        pts = [self.point(i) for i in idx]
        return [[p[j] for p in pts] for j in range(len(self.names))]

    def describe(self):
        raise NotImplementedError


class Grid(Parameters):
    """The full grid of the given axes; the last parameter varies fastest."""

    def __init__(self, axes):
        if not axes:
            raise StudyError("grid(): no parameters given")
        self.names = tuple(axes)
        self.axes = []
        for name, values in axes.items():
            if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
                raise StudyError(f"grid(): the values of {name} must be a list, got {values!r}")
            vals = [_plain(v) for v in values]
            if not vals:
                raise StudyError(f"grid(): {name} has no values (an empty grid has no runs)")
            self.axes.append(vals)
        self._sizes = [len(a) for a in self.axes]

    def __len__(self):
        return math.prod(self._sizes)

    def point(self, i):
        out = []
        for axis, n in zip(reversed(self.axes), reversed(self._sizes)):
            i, r = divmod(i, n)
            out.append(axis[r])
        return tuple(reversed(out))

    def columns(self, indices=None):
        if indices is None:
            return [list(c) for c in zip(*itertools.product(*self.axes))]
        return super().columns(indices)

    def describe(self):
        return {"kind": "grid", "names": list(self.names), "values": _values_digest(self.axes),
                "sizes": self._sizes}


class Points(Parameters):
    """An explicit list of points, run in the order given."""

    def __init__(self, names, rows, kind="points", extra=None):
        self.names = tuple(names)
        self.rows = [tuple(_plain(v) for v in r) for r in rows]
        self.kind = kind
        self.extra = extra or {}
        if not self.rows:
            raise StudyError(f"{kind}: no points (an empty study has no runs)")
        if not self.names:
            raise StudyError(f"{kind}: the points name no parameter")

    def __len__(self):
        return len(self.rows)

    def point(self, i):
        return self.rows[i]

    def describe(self):
        cols = [[r[j] for r in self.rows] for j in range(len(self.names))]
        return {"kind": self.kind, "names": list(self.names), "values": _values_digest(cols),
                "n": len(self.rows), **self.extra}


def grid(**axes) -> Grid:
    """A full grid: `grid(k=[...], B=[...])` runs every combination, the last name fastest."""
    return Grid(axes)


def points(rows=None, **columns) -> Points:
    """A list of points: `points([{"k": 1e3, "B": 0.0}, ...])` or `points(k=[...], B=[...])`."""
    if rows is not None and columns:
        raise StudyError("points(): give a list of rows or columns, not both")
    if rows is not None:
        rows = list(rows.to_dict("records") if hasattr(rows, "to_dict") else rows)
        if not rows:
            raise StudyError("points(): no points (an empty study has no runs)")
        names = list(rows[0])
        for i, r in enumerate(rows):
            if list(r) != names:
                raise StudyError(f"points(): point {i} has the parameters {list(r)}, point 0 has {names}")
        return Points(names, [[r[n] for n in names] for r in rows])
    lengths = {n: len(v) for n, v in columns.items()}
    if len(set(lengths.values())) > 1:
        raise StudyError(f"points(): the columns differ in length: {lengths}")
    return Points(list(columns), list(zip(*columns.values())))


def _ranges(kind, ranges, log):
    if not ranges:
        raise StudyError(f"{kind}(): no parameter ranges given")
    log = set(log or ())
    unknown = log - set(ranges)
    if unknown:
        raise StudyError(f"{kind}(): log names parameters without a range: {sorted(unknown)}")
    out = []
    for name, r in ranges.items():
        try:
            lo, hi = (float(x) for x in r)
        except Exception:
            raise StudyError(f"{kind}(): the range of {name} must be (low, high), got {r!r}") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise StudyError(f"{kind}(): the range of {name} must have finite low < high, got {r!r}")
        if name in log and lo <= 0:
            raise StudyError(f"{kind}(): a log range needs low > 0 ({name}: {r!r})")
        out.append((name, lo, hi, name in log))
    return out


def _scale(u, lo, hi, is_log):
    if is_log:
        return np.exp(np.log(lo) + u * (np.log(hi) - np.log(lo)))
    return lo + u * (hi - lo)


def _sampled(kind, n, seed, ranges, log, unit):
    if not isinstance(n, int) or isinstance(n, bool) or n < 1:
        raise StudyError(f"{kind}(): n must be a positive integer, got {n!r}")
    if not isinstance(seed, int) or isinstance(seed, bool):
        raise StudyError(f"{kind}(): seed must be an integer, got {seed!r}")
    rs = _ranges(kind, ranges, log)
    u = unit(np.random.Generator(np.random.PCG64(seed)), n, len(rs))
    cols = [_scale(u[:, j], lo, hi, lg) for j, (_, lo, hi, lg) in enumerate(rs)]
    rows = [tuple(float(c[i]) for c in cols) for i in range(n)]
    extra = {"seed": seed, "ranges": [[nm, lo, hi, lg] for nm, lo, hi, lg in rs]}
    return Points([r[0] for r in rs], rows, kind=kind, extra=extra)


def random(n, seed, log=(), **ranges) -> Points:
    """n points drawn uniformly (log-uniformly for the names in `log`) from (low, high) ranges."""
    return _sampled("random", n, seed, ranges, log, lambda g, n, d: g.random((n, d)))


def latin_hypercube(n, seed, log=(), **ranges) -> Points:
    """n points of a Latin hypercube: each range cut into n strata, each stratum used once."""

    def unit(g, n, d):
        u = np.empty((n, d))
        for j in range(d):
            u[:, j] = (g.permutation(n) + g.random(n)) / n
        return u

    return _sampled("latin_hypercube", n, seed, ranges, log, unit)

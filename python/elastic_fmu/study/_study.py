"""The Study: an FMU, fixed start values, varied parameters, times, and what to record per run.

Everything is checked against the model description when the study is made, so that an unknown
variable, a value of the wrong type or an empty set of points fails before any run starts.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from .._fmu import CRASHED, ERROR, OK, TIMEOUT, Plan, Reduction, StudyError, describe, extract
from ._params import Grid, Parameters, Points, points
from ._store import Columns, Store, finish

class _Default:
    def __repr__(self):
        return "DEFAULT"


DEFAULT = _Default()
"""`step=DEFAULT` and `tolerance=DEFAULT` (the defaults) take the FMU's DefaultExperiment values."""

RESERVED = ("run", "status", "message")
_REDUCTION = re.compile(r"^\s*(max|min|mean|integral)\s*\(\s*([^,()]+?)\s*(?:,\s*([^,()]+?)\s*,\s*([^,()]+?)\s*)?\)\s*$")


def parse_output(spec):
    """An output name, or a reduction written `kind(variable)` or `kind(variable, t0, t1)`."""
    if isinstance(spec, Reduction):
        return spec
    if not isinstance(spec, str):
        raise StudyError(f"outputs: {spec!r} is not a variable name or a reduction")
    if "(" not in spec:
        return spec.strip()
    m = _REDUCTION.match(spec)
    if not m:
        raise StudyError(f"outputs: cannot read {spec!r}; a reduction is kind(variable) or kind(variable, t0, t1) "
                         f"with kind one of {', '.join(Reduction.KINDS)}")
    kind, var, t0, t1 = m.groups()
    window = None
    if t0 is not None:
        try:
            window = (float(t0), float(t1))
        except ValueError:
            raise StudyError(f"outputs: the window of {spec!r} must be two numbers") from None
    return Reduction(kind, var, window)


def reduction(kind, variable, window=None, name=None):
    """A reduction of a Real output: kind is max, min, mean or integral; window (t0, t1)."""
    if kind not in Reduction.KINDS:
        raise StudyError(f"reduction: kind must be one of {', '.join(Reduction.KINDS)}, got {kind!r}")
    return Reduction(kind, variable, None if window is None else (float(window[0]), float(window[1])), name)


def _number(what, value):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise StudyError(f"{what}: must be a number, got {value!r}")
    return float(value)


def _dtype(values, name):
    kinds = {type(v) for v in values}
    if kinds <= {bool}:
        return "bool"
    if kinds <= {int}:
        return "int64"
    if kinds <= {int, float}:
        return "float64"
    if kinds <= {str}:
        return "string"
    raise StudyError(f"parameters: the values of {name} mix types ({', '.join(sorted(k.__name__ for k in kinds))})")


class _Job:
    """What the executors need: the plan, the values of each point, and the extracted FMU."""

    def __init__(self, study):
        self.desc = study.desc
        self.plan = study.plan
        self.n_values = len(study.plan.outputs) + len(study.plan.reductions)
        self._converted = study._converted
        self._tmp = None

    def values(self, indices):
        return [self._converted.point(int(i)) for i in indices]

    def unzipdir(self):
        if self._tmp is None:
            self._tmp = tempfile.mkdtemp(prefix="elastic-fmu-study-")
            extract(self.desc.path, Path(self._tmp) / "fmu")
        return Path(self._tmp) / "fmu"

    def cleanup(self):
        if self._tmp is not None:
            shutil.rmtree(self._tmp, ignore_errors=True)
            self._tmp = None


class Study:
    """A parameter study over one FMI 2.0 or 3.0 Co-Simulation FMU.

    parameters: `grid(...)`, `points(...)`, `random(...)`/`latin_hypercube(...)`, or a list of
    dicts. start_values: fixed values set before every run. step: the communication step
    (default: the DefaultExperiment stepSize; None: one doStep from start to stop). outputs:
    variable names, read at the end of each run, and reductions such as "mean(H, 8, 12)".
    """

    def __init__(self, fmu, parameters, start_values=None, stop_time=None, step=DEFAULT, outputs=(),
                 start_time=None, tolerance=DEFAULT):
        self.fmu = str(fmu)
        self.desc = d = describe(fmu)
        if isinstance(parameters, (list, tuple)):
            parameters = points(list(parameters))
        if not isinstance(parameters, Parameters):
            raise StudyError("parameters: give grid(...), points(...), random(...), latin_hypercube(...) "
                             f"or a list of dicts, not {type(parameters).__name__}")
        if len(parameters) == 0:
            raise StudyError("parameters: the study has no points")
        self.parameters = parameters
        start_values = dict(start_values or {})

        varied = [d.settable(n, "parameters") for n in parameters.names]
        for n in parameters.names:
            if n in start_values:
                raise StudyError(f"start_values: {n} is also a varied parameter")
        fixed = []
        for n, v in start_values.items():
            var = d.settable(n, "start_values")
            fixed.append((var, var.convert(v, f"start_values.{n}")))
        fixed = tuple(fixed)
        self.start_values = start_values
        if isinstance(parameters, Grid):
            conv = Grid({v.name: [v.convert(x, f"parameters.{v.name}") for x in axis]
                         for v, axis in zip(varied, parameters.axes)})
        else:
            rows = [tuple(v.convert(x, f"parameters.{v.name} (point {i})") for v, x in zip(varied, row))
                    for i, row in enumerate(parameters.rows)]
            conv = Points(parameters.names, rows, kind=parameters.kind)
        self._converted = conv
        given = parameters.axes if isinstance(parameters, Grid) else parameters.columns()
        self._param_dtypes = [_dtype(col, n) for col, n in zip(given, parameters.names)]

        # times
        t0 = d.start_time if start_time is None else _number("start_time", start_time)
        t0 = 0.0 if t0 is None else t0
        if stop_time is None:
            if d.stop_time is None:
                raise StudyError("stop_time: not given, and the FMU declares no DefaultExperiment stopTime")
            stop_time = d.stop_time
        stop_time = _number("stop_time", stop_time)
        if not (math.isfinite(t0) and math.isfinite(stop_time) and stop_time > t0):
            raise StudyError(f"stop_time: must be finite and after the start time {t0}, got {stop_time}")
        if step is DEFAULT:
            if d.step_size is None:
                raise StudyError("step: not given, and the FMU declares no DefaultExperiment stepSize "
                                 "(give step=<seconds>, or step=None for one doStep to the stop time)")
            step = d.step_size
        if step is not None:
            step = _number("step", step)
            if not math.isfinite(step) or step <= 0:
                raise StudyError(f"step: must be a positive number or None, got {step!r}")
        if tolerance is DEFAULT:
            tolerance = d.tolerance
        if tolerance is not None:
            tolerance = _number("tolerance", tolerance)
        self.start_time, self.stop_time, self.step, self.tolerance = t0, stop_time, step, tolerance

        # outputs and reductions
        outs, reds, labels = [], [], []
        for spec in (outputs if not isinstance(outputs, str) else [outputs]):
            o = parse_output(spec)
            if isinstance(o, Reduction):
                v = d.variable(o.variable, f"outputs: {o.label}")
                if v.kind != "float":
                    raise StudyError(f"outputs: {o.label} reduces {v.name}, which is {v.fmi_type}; "
                                     "reductions need a Real variable")
                if o.kind not in Reduction.KINDS:
                    raise StudyError(f"outputs: unknown reduction {o.kind!r}")
                if step is None:
                    raise StudyError(f"outputs: {o.label} needs communication points; give a step (step=None "
                                     "makes one doStep, with nothing in between to reduce)")
                if o.window is not None:
                    w0, w1 = o.window
                    if not (t0 <= w0 <= w1 <= stop_time):
                        raise StudyError(f"outputs: the window of {o.label} must lie within [{t0}, {stop_time}]")
                reds.append((o, v))
                labels.append(o.label)
            else:
                outs.append(d.variable(o, "outputs"))
                labels.append(o)
        if not labels:
            raise StudyError("outputs: nothing to record; name at least one output")
        for name in labels:
            if name in RESERVED or name in parameters.names:
                raise StudyError(f"outputs: {name!r} would clash with a column of the table")
        dup = {n for n in labels if labels.count(n) > 1}
        if dup:
            raise StudyError(f"outputs: given twice: {sorted(dup)}")
        self.output_labels = labels
        self.plan = Plan(
            fmi_version=d.fmi_version, model_identifier=d.model_identifier, token=d.token,
            varied=tuple(varied), fixed=fixed, start_time=t0, stop_time=stop_time, step=step,
            tolerance=tolerance, outputs=tuple(outs), reductions=tuple(reds),
        )
        # A run's values are the outputs, then the reductions; the table keeps the order given.
        order = [v.name for v in outs] + [r.label for r, _ in reds]
        kinds = dict(zip(order, [v.kind for v in outs] + ["float"] * len(reds)))
        self._columns = Columns(parameters.names, self._param_dtypes, labels, [kinds[n] for n in labels],
                                [order.index(n) for n in labels])
        self.stats = {}

    def __len__(self):
        return len(self.parameters)

    # --- identity ------------------------------------------------------------------------
    def fingerprint_parts(self):
        return {
            "fmu": self.desc.sha256,
            "parameters": self.parameters.describe(),
            "start_values": sorted([n, v] for n, v in ((v.name, x) for v, x in self.plan.fixed)),
            "times": [self.start_time, self.stop_time, self.step, self.tolerance],
            "outputs": [v.name for v in self.plan.outputs] + [r.describe() for r, _ in self.plan.reductions],
        }

    def fingerprint(self):
        return hashlib.sha256(json.dumps(self.fingerprint_parts(), sort_keys=True).encode()).hexdigest()

    # --- running -------------------------------------------------------------------------
    def _executor(self, executor, job, workers, timeout):
        from ._executors import DaskExecutor, LocalExecutor, SerialExecutor, is_dask_client

        if timeout is not None and executor != "local":
            raise StudyError("timeout: only the local executor limits the time of a run")
        if executor == "serial":
            return SerialExecutor(job)
        if executor == "local":
            return LocalExecutor(job, workers, timeout)
        if executor == "dask" or is_dask_client(executor) or (isinstance(executor, str) and (
                "://" in executor or re.match(r"^[\w.\-]+:\d+$", executor))):
            return DaskExecutor(job, executor, workers)
        raise StudyError(f"executor: {executor!r} is not 'serial', 'local', 'dask', a dask.distributed Client "
                         "or a scheduler address")

    def run(self, executor="local", results=None, workers=None, chunk_size=None, progress=None, timeout=None):
        """Runs every point not yet in `results`; returns the table, one row per run in run order.

        executor: "serial", "local" (worker processes, `workers` of them, default one per core),
        "dask" (a LocalCluster with one thread per worker), a dask.distributed Client, or a
        scheduler address. results: a folder (e.g. "study.parquet") that gets one Parquet file
        per finished chunk; a study started again with the same folder runs only what is missing.
        timeout: seconds a run may take (local executor); a run that takes longer is killed with
        its process and recorded with status "timeout".
        """
        if timeout is not None and (isinstance(timeout, bool) or not isinstance(timeout, (int, float))
                                    or not timeout > 0):
            raise StudyError(f"timeout must be a positive number of seconds, got {timeout!r}")
        n = len(self)
        store = None
        done = np.zeros(n, dtype=bool)
        if results is not None:
            store = Store(results, self.fingerprint(), self.fingerprint_parts(), n).open()
            for i in store.done():
                if 0 <= i < n:
                    done[i] = True
        missing = np.flatnonzero(~done)
        self.stats = {"runs": n, "already_done": int(done.sum()), "ran": int(len(missing)), "worker_deaths": 0,
                      "isolated_runs": 0}
        frames = []
        started = time.perf_counter()
        if len(missing):
            job = _Job(self)
            ex = None
            try:
                ex = self._executor(executor, job, workers, timeout)
                size = chunk_size or self._chunk_size(len(missing), ex)
                if not isinstance(size, int) or size < 1:
                    raise StudyError(f"chunk_size must be a positive integer, got {chunk_size!r}")
                bar = _progress(progress, n, int(done.sum()))
                try:
                    for indices, res in ex.execute(_chunks(missing, size)):
                        frame = self._columns.frame(indices, self.parameters.columns(indices), res)
                        if store is not None:
                            store.write(frame)
                        else:
                            frames.append(frame)
                        if bar is not None:
                            bar.update(len(indices))
                finally:
                    if bar is not None:
                        bar.close()
                self.stats.update(worker_deaths=ex.stats.worker_deaths, isolated_runs=ex.stats.isolated_runs)
            finally:
                if ex is not None:
                    ex.close()
                job.cleanup()
        self.stats["seconds"] = time.perf_counter() - started
        df = finish(store.read_all() if store is not None else frames, n, self._columns)
        for s in (OK, ERROR, CRASHED, TIMEOUT):
            self.stats[s] = int((df["status"] == s).sum())
        return df

    @staticmethod
    def _chunk_size(n_missing, ex):
        # Small enough that every worker gets several chunks (and that re-running a chunk one
        # point per process after a crash stays cheap), large enough to keep the per-chunk cost
        # (a message, a Parquet file) small against the runs.
        cap = {"serial": 1000, "local": 256, "dask": 1000}[ex.name]
        return max(1, min(cap, math.ceil(n_missing / (4 * ex.workers))))


def _chunks(indices, size):
    """Consecutive runs of the indices, cut into pieces of at most `size` (file names stay ordered)."""
    start = 0
    n = len(indices)
    while start < n:
        stop = min(start + size, n)
        # cut at a gap too, so that each chunk is a contiguous range of runs
        piece = indices[start:stop]
        gaps = np.flatnonzero(np.diff(piece) != 1)
        if len(gaps):
            stop = start + int(gaps[0]) + 1
            piece = indices[start:stop]
        yield [int(i) for i in piece]
        start = stop


def _progress(progress, total, initial):
    if progress is None:
        progress = sys.stderr.isatty()
    if not progress:
        return None
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, unit="run", smoothing=0.1, file=sys.stderr)

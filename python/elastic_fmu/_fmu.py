"""One FMU as a study sees it: what its model description allows, and a reusable simulator.

`describe` reads the model description of any FMI 2.0 or 3.0 FMU and answers the questions asked
before a study starts (does the variable exist, can it be set, which Python type does it take).
`Simulator` owns one extracted FMU and one fmpy instance, reused for every run with a reset in
between, so that a worker pays for loading the library and instantiating once.
"""

from __future__ import annotations

import ctypes
import hashlib
import math
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

# FMI types grouped by the Python value they take and the fmpy getter/setter pair that moves them.
_FMI2_ACCESS = {
    "Real": ("float", "Real"),
    "Integer": ("int", "Integer"),
    "Enumeration": ("int", "Integer"),
    "Boolean": ("bool", "Boolean"),
    "String": ("str", "String"),
}
_FMI3_ACCESS = {
    "Float64": ("float", "Float64"),
    "Float32": ("float", "Float32"),
    "Int8": ("int", "Int8"),
    "UInt8": ("int", "UInt8"),
    "Int16": ("int", "Int16"),
    "UInt16": ("int", "UInt16"),
    "Int32": ("int", "Int32"),
    "UInt32": ("int", "UInt32"),
    "Int64": ("int", "Int64"),
    "UInt64": ("int", "UInt64"),
    "Enumeration": ("int", "Int64"),
    "Boolean": ("bool", "Boolean"),
    "String": ("str", "String"),
}
SETTABLE_CAUSALITIES = ("parameter", "input", "structuralParameter")


class StudyError(ValueError):
    """A study that cannot run as given; raised before any run starts."""


def sha256_file(path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


@dataclass(frozen=True)
class Variable:
    """What a study needs to know of one model variable (picklable, small)."""

    name: str
    vr: int
    fmi_type: str  # as in the model description: Real, Float64, Int32, Boolean, ...
    kind: str  # the Python type it takes: float, int, bool, str
    access: str  # the fmpy getter/setter suffix: Real, Float64, Integer, Int64, ...
    causality: str
    variability: str
    enum_items: tuple = ()  # (name, value) pairs of an enumeration type

    def convert(self, value, what):
        """The value as this variable's Python type, or a StudyError saying what is wrong."""
        if isinstance(value, np.generic):
            value = value.item()
        bad = StudyError(f"{what}: {value!r} ({type(value).__name__}) is not a valid value for {self.name}, "
                         f"which is {self.fmi_type}")
        if self.kind == "float":
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise bad
            return float(value)
        if self.kind == "int":
            if self.enum_items and isinstance(value, str):
                for n, v in self.enum_items:
                    if n == value:
                        return int(v)
                names = ", ".join(n for n, _ in self.enum_items)
                raise StudyError(f"{what}: {value!r} is not an item of {self.name} ({names})")
            if isinstance(value, bool):
                raise bad
            if isinstance(value, float) and value.is_integer():
                value = int(value)
            if not isinstance(value, int):
                raise bad
            if self.enum_items and value not in {int(v) for _, v in self.enum_items}:
                items = ", ".join(f"{n} = {v}" for n, v in self.enum_items)
                raise StudyError(f"{what}: {value} is not an item of {self.name} ({items})")
            return value
        if self.kind == "bool":
            if not isinstance(value, bool):
                raise bad
            return value
        if not isinstance(value, str):
            raise bad
        return value


@dataclass(frozen=True)
class Description:
    """The parts of a model description a study uses."""

    path: str
    sha256: str
    fmi_version: str  # "2.0" or "3.0"
    model_identifier: str
    token: str  # guid (FMI 2.0) or instantiationToken (FMI 3.0)
    start_time: float | None
    stop_time: float | None
    step_size: float | None
    tolerance: float | None
    variables: dict = field(repr=False)  # name -> Variable

    @property
    def major(self) -> int:
        return int(self.fmi_version.split(".")[0])

    def variable(self, name, what):
        v = self.variables.get(name)
        if v is None:
            close = sorted(n for n in self.variables if n.lower() == str(name).lower())
            hint = f" (did you mean {close[0]}?)" if close else ""
            raise StudyError(f"{what}: {Path(self.path).name} has no variable named {name!r}{hint}")
        return v

    def settable(self, name, what):
        v = self.variable(name, what)
        if v.causality not in SETTABLE_CAUSALITIES or v.variability == "constant":
            raise StudyError(
                f"{what}: {name} cannot be set before a run (causality {v.causality}, "
                f"variability {v.variability}); only parameters and inputs can"
            )
        return v


def describe(fmu_path) -> Description:
    """Reads and checks the model description: FMI 2.0 or 3.0 with Co-Simulation."""
    from fmpy import read_model_description

    path = Path(fmu_path)
    if not path.is_file():
        raise StudyError(f"no FMU at {path}")
    if not zipfile.is_zipfile(path):
        raise StudyError(f"{path} is not an FMU (not a zip archive)")
    try:
        md = read_model_description(str(path), validate=False)
    except Exception as e:
        raise StudyError(f"{path}: cannot read the model description: {e}") from None
    major = md.fmiVersion.split(".")[0] if md.fmiVersion else "?"
    if major not in ("2", "3"):
        raise StudyError(f"{path.name} is an FMI {md.fmiVersion} FMU; studies need FMI 2.0 or 3.0")
    if md.coSimulation is None:
        kinds = [k for k, i in (("Model Exchange", md.modelExchange), ("Scheduled Execution", md.scheduledExecution)) if i]
        raise StudyError(
            f"{path.name} does not provide Co-Simulation (it provides {', '.join(kinds) or 'no interface'});"
            " studies run Co-Simulation FMUs"
        )
    access = _FMI2_ACCESS if major == "2" else _FMI3_ACCESS
    variables = {}
    for mv in md.modelVariables:
        if mv.type not in access or (getattr(mv, "shape", None) or getattr(mv, "dimensions", None)):
            continue  # Binary, Clock and arrays cannot be study parameters or outputs
        kind, acc = access[mv.type]
        items = ()
        if mv.type == "Enumeration" and mv.declaredType is not None:
            items = tuple((it.name, int(it.value)) for it in mv.declaredType.items)
        variables[mv.name] = Variable(
            name=mv.name,
            vr=int(mv.valueReference),
            fmi_type=mv.type,
            kind=kind,
            access=acc,
            causality=mv.causality or "local",
            variability=mv.variability or ("continuous" if kind == "float" else "discrete"),
            enum_items=items,
        )
    de = md.defaultExperiment

    def num(x):
        return None if x is None else float(x)

    return Description(
        path=str(path),
        sha256=sha256_file(path),
        fmi_version=f"{major}.0",
        model_identifier=md.coSimulation.modelIdentifier,
        token=md.guid,
        start_time=num(de.startTime) if de else None,
        stop_time=num(de.stopTime) if de else None,
        step_size=num(de.stepSize) if de else None,
        tolerance=num(de.tolerance) if de else None,
        variables=variables,
    )


@dataclass(frozen=True)
class Reduction:
    """A reduction of one Real output over the communication points in a time window.

    `kind` is max, min, mean or integral; `mean` and `integral` use the trapezoidal rule over the
    communication points inside the window, so the mean is time-weighted even when the last step
    is shorter. Without a window the whole run counts.
    """

    kind: str
    variable: str
    window: tuple | None = None
    name: str | None = None

    KINDS = ("max", "min", "mean", "integral")

    @property
    def label(self):
        if self.name:
            return self.name
        if self.window is None:
            return f"{self.kind}({self.variable})"
        return f"{self.kind}({self.variable}, {_num(self.window[0])}, {_num(self.window[1])})"

    def describe(self):
        return [self.kind, self.variable, None if self.window is None else list(self.window), self.label]


def _num(x):
    return repr(float(x)).removesuffix(".0") if float(x).is_integer() else repr(float(x))


@dataclass(frozen=True)
class Plan:
    """Everything a worker needs to run points: picklable, independent of the client's paths."""

    fmi_version: str
    model_identifier: str
    token: str
    varied: tuple  # Variables, in the order of a point's values
    fixed: tuple  # (Variable, value) pairs set before every run
    start_time: float
    stop_time: float
    step: float | None  # None: one doStep to the stop time
    tolerance: float | None
    outputs: tuple  # Variables read at the end of the run
    reductions: tuple  # (Reduction, Variable)


OK, ERROR, CRASHED, TIMEOUT = "ok", "error", "crashed", "timeout"


class _RunFailed(Exception):
    pass


class Simulator:
    """One loaded FMU and one instance, reused across runs (reset in between).

    A run that fails leaves the instance to be reset, or, if the reset fails too, replaced by a
    fresh one, so that one bad point cannot spoil the next. Log messages of the FMU are collected
    per run (errors are logged by well-behaved FMUs even with logging off) and become the run's
    message.
    """

    def __init__(self, unzipdir, plan: Plan):
        self.unzipdir = str(unzipdir)
        self.plan = plan
        self.fmu = None
        self.fresh = False
        self.log = []
        self._callbacks = None
        self._n_samples = self._sample_count()

    # --- instance management ---------------------------------------------------------------
    def _logger2(self, env, instance, status, category, message):
        self.log.append((int(status), message.decode("utf-8", "replace") if message else ""))

    def _logger3(self, env, status, category, message):
        self.log.append((int(status), message.decode("utf-8", "replace") if message else ""))

    def _instantiate(self):
        p = self.plan
        if p.fmi_version == "2.0":
            from fmpy.fmi2 import (
                FMU2Slave,
                fmi2CallbackAllocateMemoryTYPE,
                fmi2CallbackFreeMemoryTYPE,
                fmi2CallbackFunctions,
                fmi2CallbackLoggerTYPE,
            )
            from fmpy import calloc, free
            from fmpy.logging import addLoggerProxy

            cb = fmi2CallbackFunctions()
            cb.logger = fmi2CallbackLoggerTYPE(self._logger2)
            cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            addLoggerProxy(ctypes.byref(cb))
            self._callbacks = cb
            fmu = FMU2Slave(guid=p.token, unzipDirectory=self.unzipdir, modelIdentifier=p.model_identifier,
                            instanceName="study")
            fmu.instantiate(callbacks=cb, loggingOn=False)
        else:
            from fmpy.fmi3 import FMU3Slave

            fmu = FMU3Slave(guid=p.token, unzipDirectory=self.unzipdir, modelIdentifier=p.model_identifier,
                            instanceName="study")
            fmu.instantiate(loggingOn=False, logMessage=self._logger3)
        self.fmu = fmu
        self.fresh = True

    def _discard_instance(self):
        fmu, self.fmu = self.fmu, None
        if fmu is not None:
            try:
                fmu.freeInstance()
            except Exception:
                pass  # an instance in the fatal state may refuse even this; it is dropped

    def open(self):
        """Loads the library and instantiates once, so that a broken FMU fails before any run."""
        try:
            self._ready()
        except Exception as e:
            raise StudyError(f"cannot instantiate the FMU: {self._message(f'{type(e).__name__}: {e}')}") from None
        return self

    def close(self):
        self._discard_instance()

    def _ready(self):
        """An instance in the instantiated state: fresh, or reset after the previous run."""
        if self.fmu is None:
            self._instantiate()
            return
        if self.fresh:
            return
        try:
            self.fmu.reset()
            self.fresh = True
        except Exception:
            self._discard_instance()
            self._instantiate()

    # --- one run ---------------------------------------------------------------------------
    def _sample_count(self):
        p = self.plan
        if p.step is None:
            return 1
        span = p.stop_time - p.start_time
        n = math.ceil(span / p.step - 1e-9)
        return max(n, 1)

    def _set(self, var, value):
        getattr(self.fmu, "set" + var.access)([var.vr], [value])

    def _get(self, variables):
        out = []
        for v in variables:
            out.append(getattr(self.fmu, "get" + v.access)([v.vr])[0])
        return out

    def _message(self, prefix=""):
        lines = [m for s, m in self.log if s >= 1 and m]
        text = "; ".join(dict.fromkeys(lines))  # each distinct message once, in order
        if prefix:
            return prefix + (f": {text}" if text else "")
        return text

    def run(self, values):
        """Runs one point: returns (status, message, [outputs..., reductions...])."""
        p = self.plan
        self.log = []
        n_out = len(p.outputs) + len(p.reductions)
        try:
            self._ready()
            self.fresh = False
            fmu = self.fmu
            v3 = p.fmi_version == "3.0"
            if not v3:
                fmu.setupExperiment(tolerance=p.tolerance, startTime=p.start_time, stopTime=p.stop_time)
            for var, value in p.fixed:
                self._set(var, value)
            for var, value in zip(p.varied, values):
                self._set(var, value)
            if v3:
                fmu.enterInitializationMode(tolerance=p.tolerance, startTime=p.start_time, stopTime=p.stop_time)
            else:
                fmu.enterInitializationMode()
            fmu.exitInitializationMode()
            red_vars = [v for _, v in p.reductions]
            times = [p.start_time]
            samples = [self._get(red_vars)] if red_vars else None
            t = p.start_time
            note = ""
            for i in range(1, self._n_samples + 1):
                t_next = p.stop_time if (p.step is None or i == self._n_samples) else p.start_time + i * p.step
                if v3:
                    _, terminate, _, _ = fmu.doStep(t, t_next - t)
                else:
                    fmu.doStep(t, t_next - t)
                    terminate = False
                t = t_next
                if red_vars:
                    times.append(t)
                    samples.append(self._get(red_vars))
                if terminate:
                    note = f"the FMU ended the simulation at t = {t!r}"
                    break
            outputs = self._get(p.outputs)
            reduced = [_reduce(r, times, [s[j] for s in samples]) for j, (r, _) in enumerate(p.reductions)]
            fmu.terminate()
            msg = self._message()
            return OK, "; ".join(m for m in (note, msg) if m), outputs + reduced
        except Exception as e:
            self.fresh = False
            from fmpy.fmi1 import FMICallException

            if isinstance(e, FMICallException):
                status = ["OK", "Warning", "Discard", "Error", "Fatal", "Pending"][e.status] if 0 <= e.status < 6 else str(e.status)
                prefix = f"{e.function} returned {status}"
                if e.status >= 4:
                    self._discard_instance()  # a fatal instance must not be called again
            else:
                prefix = f"{type(e).__name__}: {e}"
            return ERROR, self._message(prefix), [None] * n_out


def _reduce(r: Reduction, times, values):
    t = np.asarray(times, dtype=float)
    y = np.asarray(values, dtype=float)
    if r.window is not None:
        t0, t1 = r.window
        eps = 1e-9 * max(1.0, abs(t0), abs(t1))
        keep = (t >= t0 - eps) & (t <= t1 + eps)
        t, y = t[keep], y[keep]
    if len(t) == 0:
        return float("nan")
    if r.kind == "max":
        return float(np.max(y))
    if r.kind == "min":
        return float(np.min(y))
    integral = float(np.sum((y[1:] + y[:-1]) * np.diff(t)) / 2.0)
    if r.kind == "integral":
        return integral
    span = float(t[-1] - t[0])
    return float(y[0]) if span == 0.0 else integral / span


def extract(fmu_path_or_bytes, dest):
    """Extracts an FMU into dest (created); atomic when dest's parent is shared."""
    import io
    import os
    import shutil
    import tempfile

    dest = Path(dest)
    if dest.is_dir():
        return dest
    dest.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=".extract-", dir=dest.parent))
    src = io.BytesIO(fmu_path_or_bytes) if isinstance(fmu_path_or_bytes, (bytes, bytearray)) else fmu_path_or_bytes
    with zipfile.ZipFile(src) as z:
        for name in z.namelist():
            if name.startswith("/") or ".." in Path(name).parts or "\\" in name:
                raise StudyError(f"the FMU contains an unsafe path: {name}")
        z.extractall(tmp)
    try:
        os.rename(tmp, dest)
    except OSError:
        shutil.rmtree(tmp, ignore_errors=True)  # another extraction won the race
        if not dest.is_dir():
            raise
    return dest

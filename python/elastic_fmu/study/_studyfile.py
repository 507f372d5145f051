"""Study files: a study written in TOML, for `python -m elastic_fmu.study run study.toml`.

    fmu = "../target/fmus/Thrower.fmu"     # relative to the study file
    stop_time = 0.5
    step = "none"                          # seconds, "none" (one doStep), or left out (DefaultExperiment)
    outputs = ["v_release", "t_release", "max(v_m)"]
    results = "thrower.parquet"            # default: <study file name>.parquet beside it
    executor = "local"                     # serial, local, dask, or a scheduler address
    workers = 2

    [start_values]
    F_max = 500.0

    [grid]                                 # or [random] / [latin_hypercube], or points = [{...}, ...]
    k = { geomspace = [500.0, 20000.0, 41] }
    B = [0.0, 25.0, 50.0]

Unknown keys are errors (a misspelt key must not be silently ignored).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from .._fmu import StudyError
from ._params import grid, latin_hypercube, points, random
from ._study import DEFAULT, Study

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

TOP_KEYS = {"fmu", "stop_time", "start_time", "step", "tolerance", "outputs", "results", "executor", "workers",
            "chunk_size", "timeout", "start_values", "grid", "points", "random", "latin_hypercube"}
SAMPLE_KEYS = {"n", "seed", "log"}


def _axis(name, spec):
    if isinstance(spec, list):
        return spec
    if isinstance(spec, dict) and len(spec) == 1:
        (how, args), = spec.items()
        if how in ("linspace", "geomspace") and isinstance(args, list) and len(args) == 3:
            start, stop, num = args
            if isinstance(num, bool) or not isinstance(num, int) or num < 0:
                raise StudyError(f"grid.{name}: the number of values must be a non-negative integer, got {num!r}")
            try:
                return [float(x) for x in getattr(np, how)(float(start), float(stop), num)]
            except (TypeError, ValueError) as e:
                raise StudyError(f"grid.{name}: {how} {args!r}: {e}") from None
    raise StudyError(f"grid.{name}: give a list of values, {{ linspace = [start, stop, n] }} or "
                     f"{{ geomspace = [start, stop, n] }}, not {spec!r}")


def _parameters(doc):
    kinds = [k for k in ("grid", "points", "random", "latin_hypercube") if k in doc]
    if len(kinds) != 1:
        raise StudyError("the study file must have exactly one of [grid], points, [random], [latin_hypercube]"
                         + (f" (it has {', '.join(kinds)})" if kinds else ""))
    kind = kinds[0]
    spec = doc[kind]
    if kind == "grid":
        if not isinstance(spec, dict) or not spec:
            raise StudyError("[grid] names no parameter (an empty grid has no runs)")
        return grid(**{name: _axis(name, s) for name, s in spec.items()})
    if kind == "points":
        if not isinstance(spec, list) or not all(isinstance(p, dict) for p in spec):
            raise StudyError("points must be a list of tables, e.g. points = [{ k = 1000.0 }, { k = 2000.0 }]")
        return points(spec)
    if not isinstance(spec, dict):
        raise StudyError(f"[{kind}] must be a table")
    for key in ("n", "seed"):
        if key not in spec:
            raise StudyError(f"[{kind}] needs {key}")
    ranges = {k: v for k, v in spec.items() if k not in SAMPLE_KEYS}
    f = random if kind == "random" else latin_hypercube
    return f(spec["n"], spec["seed"], log=spec.get("log", ()), **ranges)


def load_study_file(path):
    """Reads a study file: returns (Study, run options) with paths relative to the file."""
    path = Path(path)
    try:
        doc = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise StudyError(f"no study file at {path}") from None
    except tomllib.TOMLDecodeError as e:
        raise StudyError(f"{path}: not valid TOML: {e}") from None
    unknown = set(doc) - TOP_KEYS
    if unknown:
        raise StudyError(f"{path.name}: unknown keys {sorted(unknown)} (known: {', '.join(sorted(TOP_KEYS))})")
    if "fmu" not in doc:
        raise StudyError(f"{path.name}: no fmu given")
    base = path.resolve().parent
    step = doc.get("step", DEFAULT)
    if isinstance(step, str):
        if step.lower() != "none":
            raise StudyError(f'{path.name}: step must be a number of seconds or "none", got {step!r}')
        step = None
    outputs = doc.get("outputs", [])
    if not isinstance(outputs, list):
        raise StudyError(f"{path.name}: outputs must be a list")
    start_values = doc.get("start_values", {})
    if not isinstance(start_values, dict):
        raise StudyError(f"{path.name}: [start_values] must be a table")
    study = Study(base / doc["fmu"], parameters=_parameters(doc), start_values=start_values,
                  stop_time=doc.get("stop_time"), step=step, outputs=outputs, start_time=doc.get("start_time"),
                  tolerance=doc.get("tolerance", DEFAULT))
    for key, check in (("workers", lambda v: isinstance(v, int) and not isinstance(v, bool) and v >= 1),
                       ("chunk_size", lambda v: isinstance(v, int) and not isinstance(v, bool) and v >= 1),
                       ("timeout", lambda v: isinstance(v, (int, float)) and not isinstance(v, bool) and v > 0),
                       ("executor", lambda v: isinstance(v, str)), ("results", lambda v: isinstance(v, str))):
        if key in doc and not check(doc[key]):
            raise StudyError(f"{path.name}: {key} = {doc[key]!r} is not valid")
    options = {
        "executor": doc.get("executor", "local"),
        "results": str(base / doc.get("results", path.stem + ".parquet")),
        "workers": doc.get("workers"),
        "chunk_size": doc.get("chunk_size"),
        "timeout": doc.get("timeout"),
    }
    return study, options

"""Results of a study: one Parquet file per finished chunk in a results folder.

The folder is a Parquet dataset (`pandas.read_parquet(folder)` reads it) with a `_study.json`
holding the study's fingerprint. Each chunk is written to a hidden temporary name and renamed into
place, so a writer killed at any moment leaves only whole files; a resumed study reads which runs
are done from the files and checks the fingerprint first, so that results of two different
studies are never mixed.
"""

from __future__ import annotations

import json
import os
import time
import uuid
from pathlib import Path

from .._fmu import StudyError

# pandas and pyarrow are imported where they are used: a study file that is wrong is reported
# without waiting for them.

META_FILE = "_study.json"
META_KEY = b"elastic_fmu.fingerprint"
FORMAT = 1


class Columns:
    """Column names and pandas dtypes of a study's table (the same for every chunk)."""

    def __init__(self, param_names, param_dtypes, output_names, output_kinds, positions):
        """positions[j]: where the j-th output column is in a run's values (outputs come first)."""
        self.param_names = list(param_names)
        self.param_dtypes = list(param_dtypes)
        self.positions = list(positions)
        self.output_names = list(output_names)
        self.output_dtypes = [{"float": "float64", "int": "Int64", "bool": "boolean", "str": "string"}[k]
                              for k in output_kinds]

    def frame(self, indices, param_columns, results):
        """A chunk's table from its run indices, parameter values and (status, message, values)."""
        import pandas as pd

        data = {"run": pd.array(indices, dtype="int64")}
        for name, dtype, col in zip(self.param_names, self.param_dtypes, param_columns):
            data[name] = pd.array(col, dtype=dtype)
        for j, name, dtype in zip(self.positions, self.output_names, self.output_dtypes):
            col = [r[2][j] for r in results]
            if dtype == "float64":
                col = [float("nan") if v is None else v for v in col]
            data[name] = pd.array(col, dtype=dtype)
        data["status"] = pd.array([r[0] for r in results], dtype="string")
        data["message"] = pd.array([r[1] for r in results], dtype="string")
        return pd.DataFrame(data)


def finish(frames, n_runs, columns):
    """The study's table: all chunks in run order, indexed by run, checked complete.

    The dtypes are set again after reading, so that a table read back from Parquet equals one
    made in memory.
    """
    import pandas as pd

    if not frames:
        raise StudyError("the study produced no results")
    df = pd.concat(frames, ignore_index=True)
    dtypes = dict(zip(columns.param_names + columns.output_names, columns.param_dtypes + columns.output_dtypes))
    dtypes.update(run="int64", status="string", message="string")
    df = df.astype({c: t for c, t in dtypes.items() if str(df[c].dtype) != t})
    df = df.sort_values("run", kind="stable").set_index("run")
    if len(df) != n_runs or not (df.index.to_numpy() == range(n_runs)).all():
        raise StudyError(f"the results hold {len(df)} runs, not the study's {n_runs} (duplicate or missing runs)")
    return df


class Store:
    """A results folder bound to one study fingerprint."""

    def __init__(self, path, fingerprint, parts, n_runs):
        self.path = Path(path)
        self.fingerprint = fingerprint
        self.parts = parts
        self.n_runs = n_runs

    def open(self):
        """Creates the folder, or checks that an existing one belongs to this study."""
        meta = self.path / META_FILE
        if self.path.exists() and not self.path.is_dir():
            raise StudyError(f"results: {self.path} exists and is not a folder")
        if self.path.is_dir() and not meta.exists():
            if any(p for p in self.path.iterdir() if not p.name.startswith(".")):
                raise StudyError(f"results: {self.path} is a folder that holds no study (no {META_FILE}); "
                                 "give a new path")
        if meta.exists():
            old = json.loads(meta.read_text())
            if old.get("fingerprint") != self.fingerprint:
                differ = sorted(k for k in set(old.get("parts", {})) | set(self.parts)
                                if old.get("parts", {}).get(k) != self.parts.get(k))
                raise StudyError(
                    f"results: {self.path} holds another study (it differs in: {', '.join(differ) or 'format'}); "
                    "give a new path, or delete the folder to start again"
                )
        else:
            self.path.mkdir(parents=True, exist_ok=True)
            tmp = self.path / f".{META_FILE}.{uuid.uuid4().hex}"
            tmp.write_text(json.dumps({"format": FORMAT, "fingerprint": self.fingerprint, "n_runs": self.n_runs,
                                       "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                                       "parts": self.parts}, indent=1))
            os.replace(tmp, meta)
        for p in self.path.glob(".chunk-*"):
            p.unlink(missing_ok=True)  # left by a writer that was killed mid-write
        return self

    def chunk_files(self):
        return sorted(self.path.glob("chunk-*.parquet"))

    def done(self):
        """The run indices already written."""
        import pyarrow.parquet as pq

        done = set()
        for f in self.chunk_files():
            try:
                pf = pq.ParquetFile(f)
                fp = (pf.schema_arrow.metadata or {}).get(META_KEY, b"").decode()
                runs = pf.read(columns=["run"]).column("run").to_pylist()
            except Exception as e:
                raise StudyError(f"results: cannot read {f}: {e}") from None
            if fp != self.fingerprint:
                raise StudyError(f"results: {f} belongs to another study")
            done.update(runs)
        return done

    def write(self, frame):
        import pyarrow as pa
        import pyarrow.parquet as pq

        first, last = int(frame["run"].iloc[0]), int(frame["run"].iloc[-1])
        name = f"chunk-{first:012d}-{last:012d}.parquet"
        table = pa.Table.from_pandas(frame, preserve_index=False)
        table = table.replace_schema_metadata({**(table.schema.metadata or {}), META_KEY: self.fingerprint.encode()})
        tmp = self.path / f".{name}.{uuid.uuid4().hex}"
        pq.write_table(table, tmp)
        os.replace(tmp, self.path / name)

    def read_all(self):
        import pandas as pd

        return [pd.read_parquet(f) for f in self.chunk_files()]

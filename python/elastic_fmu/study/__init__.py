"""Parameter studies over any FMI 2.0 or 3.0 Co-Simulation FMU.

    from elastic_fmu.study import Study, grid
    study = Study("Thrower.fmu", parameters=grid(k=[...], B=[...]), start_values={"F_max": 500.0},
                  stop_time=0.5, outputs=["v_release", "t_release"])
    df = study.run(executor="local")                         # "serial", "local", "dask" or a Client
    df = study.run(executor=client, results="thrower.parquet")   # resumes from what is written

From a study file: `python -m elastic_fmu.study run study.toml` (see docs/studies.md).
"""

from .._fmu import Reduction, StudyError
from ._params import grid, latin_hypercube, points, random
from ._study import DEFAULT, Study, reduction
from ._studyfile import load_study_file

__all__ = ["Study", "grid", "points", "random", "latin_hypercube", "reduction", "Reduction", "StudyError",
           "DEFAULT", "load_study_file"]

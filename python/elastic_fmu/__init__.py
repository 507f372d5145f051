"""elastic-fmu from Python: parameter studies over FMI 2.0 and 3.0 Co-Simulation FMUs.

`elastic_fmu.study` runs studies (serially, in local worker processes, or on Dask);
`elastic_fmu.bench` measures their throughput.
"""

__version__ = "0.1.0"

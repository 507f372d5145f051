"""Every FMU of the project from fmpy: model description, the HTML page inside, a short run.

Each FMU runs its own DefaultExperiment (cut to 1 s) with default start values and all outputs
recorded, as Co-Simulation and as Model Exchange (fmpy's CVode); the check is that fmpy validates it, the run reaches its stop time and every output is
finite.
"""

import sys
import zipfile
from pathlib import Path

import numpy as np
from fmpy import read_model_description, simulate_fmu

ROOT = Path(__file__).resolve().parents[2]
fmus = sorted((ROOT / "target" / "fmus").glob("*.fmu")) + sorted((ROOT / "target" / "test-fmus").glob("*.fmu"))

ok = len(fmus) >= 7
for path in fmus:
    md = read_model_description(str(path), validate=True)
    cs = md.coSimulation
    ex = md.defaultExperiment
    with zipfile.ZipFile(path) as z:  # every variable documented in documentation/index.html
        html = z.read("documentation/index.html").decode()
    outputs = [v.name for v in md.modelVariables if v.causality == "output" and v.type != "String"]
    stop, step = min(float(ex.stopTime), 1.0), float(ex.stepSize)  # fmpy keeps them as text
    documented = all(v.name in html for v in md.modelVariables)
    for fmi_type in ("CoSimulation", "ModelExchange"):  # both interfaces are in every FMU
        r = simulate_fmu(str(path), fmi_type=fmi_type, stop_time=stop, output_interval=step,
                         output=outputs)
        finite = all(np.isfinite(r[n]).all() for n in outputs)
        good = finite and documented and abs(r["time"][-1] - stop) < 1e-9
        ok = ok and good
        print(
            f"{md.modelName:27s} {fmi_type:14s} {len(md.modelVariables):3d} variables, "
            f"step {step:g} s, "
            f"variable step {'yes' if cs.canHandleVariableCommunicationStepSize else 'no '}, "
            f"{len(r)} samples to {r['time'][-1]:g} s: {'ok' if good else 'FAILED'}"
        )
print("OK" if ok else "FAILED")
sys.exit(0 if ok else 1)

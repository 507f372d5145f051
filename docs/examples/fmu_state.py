"""FMU state with fmpy's low-level API: save at t = 1 s, run on, restore, run again; serialize.

Oscillator.fmu (the exporter's test model) is stepped by hand with FMU2Slave, which is what
`simulate_fmu` does internally; the rerun after fmi2SetFMUstate must be bit-identical, and so must
a second instance restored from the serialized bytes.
"""

import shutil
import sys
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

FMU = Path(__file__).resolve().parents[2] / "target" / "test-fmus" / "Oscillator.fmu"
md = read_model_description(str(FMU))
vr = {v.name: v.valueReference for v in md.modelVariables}
unzipdir = extract(str(FMU))


def new_instance(name):
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName=name)
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0, tolerance=1e-10)
    fmu.enterInitializationMode()
    fmu.setReal([vr["k"]], [9.0])  # parameters are set in initialization mode (or before)
    fmu.exitInitializationMode()
    return fmu


def run(fmu, t0, t1, h=0.01):
    for i in range(round((t1 - t0) / h)):
        fmu.doStep(currentCommunicationPoint=t0 + i * h, communicationStepSize=h)
    return fmu.getReal([vr["x"], vr["v"]])


a = new_instance("a")
run(a, 0.0, 1.0)
state = a.getFMUstate()
first = run(a, 1.0, 2.0)
a.setFMUstate(state)
again = run(a, 1.0, 2.0)
a.setFMUstate(state)
data = a.serializeFMUstate(state)  # bytes: can be stored and read back in another process
a.freeFMUstate(state)
a.terminate()
a.freeInstance()

b = new_instance("b")
restored = b.deSerializeFMUstate(data)
b.setFMUstate(restored)
b.freeFMUstate(restored)
other = run(b, 1.0, 2.0)
b.terminate()
b.freeInstance()
shutil.rmtree(unzipdir, ignore_errors=True)

print(f"x, v at t = 2 s: first run {first}, after setFMUstate {again}, other instance {other}")
print(f"serialized state: {len(data)} bytes")
ok = first == again == other
print("OK" if ok else "FAILED")
sys.exit(0 if ok else 1)

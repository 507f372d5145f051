"""The harness CLI end to end: info, simulate with --set and an input CSV, cosim of a system file.

    HARNESS=path/to/harness python docs/examples/harness_cli.py

The binary defaults to target/release/harness (`cargo build --release -p harness`); without it the
script prints SKIP and exits 0. The results are read back with fmpy's read_csv and checked against
closed forms computed here.
"""

import math
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from fmpy.util import read_csv

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
HARNESS = Path(os.environ.get("HARNESS", ROOT / "target" / "release" / "harness"))
if not HARNESS.is_file():
    print(f"SKIP: no harness binary at {HARNESS} (cargo build --release -p harness, or set HARNESS)")
    sys.exit(0)
OSC = ROOT / "target" / "test-fmus" / "Oscillator.fmu"
ok = True


def harness(*args, expect=0):
    p = subprocess.run([str(HARNESS), *map(str, args)], capture_output=True, text=True, timeout=60)
    print(f"$ harness {' '.join(map(str, args))}  -> exit {p.returncode}")
    if p.returncode != expect:
        print(p.stdout, p.stderr)
        sys.exit(1)
    return p


out = Path(tempfile.mkdtemp())

# 1. info: variables, units, defaults, capabilities.
text = harness("info", OSC).stdout
ok &= "omega0" in text and "canGetAndSetFMUstate                     true" in text
print("   ", text.splitlines()[0], "...", len(text.splitlines()), "lines")

# 2. simulate: parameters by --set, the force F from the CSV, three recorded variables.
h, k = 0.01, 4.0
harness("simulate", OSC, "--stop", 4, "--step", h, "--set", f"k={k}", "--set", "c=0",
        "--input", HERE / "oscillator_input.csv", "--record", "x,v,F_applied", "--out", out / "osc.csv")
r = read_csv(out / "osc.csv")
# The input as the harness reads it: linear between rows, the later row at a repeated time.
t_in = np.array([0, 1, 1, 2, 3.0])
f_in = np.array([0, 0, 2, 2, 0.0])


def force(t):
    i = np.searchsorted(t_in, t + 1e-12, side="right") - 1
    if i + 1 >= len(t_in):
        return f_in[-1]
    return f_in[i] + (t - t_in[i]) / (t_in[i + 1] - t_in[i]) * (f_in[i + 1] - f_in[i])


# The input is sampled at each communication point and held over the following step: propagate
# the undamped oscillator x'' = F - k x (m = 1) exactly over each step. A row shows the input
# sampled at its own time.
w = math.sqrt(k)
x, v, err = 1.0, 0.0, 0.0
for i in range(len(r) - 1):
    F = force(r["time"][i])
    d = x - F / k
    x, v = F / k + d * math.cos(w * h) + v / w * math.sin(w * h), -d * w * math.sin(w * h) + v * math.cos(w * h)
    err = max(err, abs(x - r["x"][i + 1]), abs(r["F_applied"][i + 1] - force(r["time"][i + 1])))
print(f"    {len(r)} rows, columns {r.dtype.names}; max |x - exact ZOH response| = {err:.1e}")
ok &= err < 1e-8

# 3. cosim: the optimal excitation driving the joint, communication points on nextSwitchTime.
system = out / "joint.toml"
system.write_text(f"""
record = ["excitation.u", "joint.epsilon"]
[experiment]
stop = 1.0
step = 0.01
tolerance = 1e-10
[[fmu]]
name = "excitation"
path = "{ROOT / 'target' / 'fmus' / 'OptimalExcitation.fmu'}"
parameters = {{ omega = 10.0, D = 0.0, t_f = 1.0, source = 1 }}
events = ["nextSwitchTime"]
[[fmu]]
name = "joint"
path = "{ROOT / 'target' / 'fmus' / 'ViscoElasticJoint.fmu'}"
parameters = {{ K_J = 100.0, source = 1 }}
[[connection]]
from = "excitation.u"
to = "joint.u"
""")
harness("cosim", system, "--out", out / "joint.csv")
c = read_csv(out / "joint.csv")
switches = 1.0 - np.pi / 10.0 * np.arange(1, 4)
on_grid = all(np.min(np.abs(c["time"] - s)) < 1e-12 for s in switches)
eps = c["joint.epsilon"][-1]
eps_closed = 7.0 - math.cos(10.0 - 3 * math.pi)
print(f"    {len(c)} rows (101 grid points + 3 switching instants: {on_grid}); "
      f"epsilon = {eps:.9f}, closed form {eps_closed:.9f}")
ok &= on_grid and len(c) == 104 and abs(eps - eps_closed) < 1e-9

# 4. errors: a message on stderr and exit code 1 (2 for a malformed command line).
p = harness("simulate", OSC, "--set", "kk=1", "--out", out / "x.csv", expect=1)
print("   ", p.stderr.strip())
ok &= p.stderr.startswith("error:") and "kk" in p.stderr
harness("simulate", OSC, expect=2)

shutil.rmtree(out, ignore_errors=True)
print("OK" if ok else "FAILED")
sys.exit(0 if ok else 1)

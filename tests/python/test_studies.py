"""elastic_fmu.study: parameter studies over FMUs, serially, in local processes and on Dask.

The physics is checked against references computed here or in the independent numpy references
(`thrower_reference`, `arm_reference`); the executors against each other, bit for bit. The Dask
tests start a real cluster (`dask scheduler` and two `dask worker --nthreads 1` on 127.0.0.1).
A small C FMU (`study_fmu/crashing.c`, compiled here) fails with fmi2Error for x < 0 and kills its
process for x == crash_at, as a faulty third-party FMU would.
"""

import json
import math
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
import zipfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import MODEL_FMUS, ROOT, fmu_path
from pandas.testing import assert_frame_equal

import thrower_reference as tref

sys.path.insert(0, str(ROOT / "python"))  # the worktree's package, whether or not it is installed

from elastic_fmu.study import Study, StudyError, grid, latin_hypercube, points, random  # noqa: E402

HERE = Path(__file__).resolve().parent
STUDIES = ROOT / "docs" / "studies"
ENV = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in (str(ROOT / "python"), os.environ.get("PYTHONPATH")) if p))


def same(a, b):
    assert_frame_equal(a, b, check_exact=True)


# --- FMUs ------------------------------------------------------------------------------------
@pytest.fixture(scope="session")
def crashing_fmu(tmp_path_factory):
    import fmpy

    d = tmp_path_factory.mktemp("crashing")
    so = d / "crashing.so"
    cc = os.environ.get("CC", "cc")
    subprocess.run([cc, "-shared", "-fPIC", "-O1", "-I", str(Path(fmpy.__file__).parent / "c-code"),
                    str(HERE / "study_fmu" / "crashing.c"), "-o", str(so)], check=True)
    fmu = d / "Crashing.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        z.write(HERE / "study_fmu" / "modelDescription.xml", "modelDescription.xml")
        z.write(so, "binaries/linux64/crashing.so")
    return str(fmu)


@pytest.fixture(scope="session")
def model_exchange_only_fmu(tmp_path_factory):
    xml = (HERE / "study_fmu" / "modelDescription.xml").read_text()
    xml = xml.replace('<CoSimulation modelIdentifier="crashing"', '<ModelExchange modelIdentifier="crashing"')
    fmu = tmp_path_factory.mktemp("me") / "OnlyME.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        z.writestr("modelDescription.xml", xml)
    return str(fmu)


def thrower(version=2):
    return fmu_path("Thrower") if version == 2 else str(MODEL_FMUS / "fmi3" / "Thrower.fmu")


# --- parameters ------------------------------------------------------------------------------
def test_grid_order_is_last_fastest_and_values_as_given():
    g = grid(a=[1, 2, 3], b=[10.0, 20.0])
    assert len(g) == 6
    assert [g.point(i) for i in range(6)] == [(1, 10.0), (1, 20.0), (2, 10.0), (2, 20.0), (3, 10.0), (3, 20.0)]
    assert g.columns() == [[1, 1, 2, 2, 3, 3], [10.0, 20.0] * 3]


def test_random_and_latin_hypercube_are_seeded_and_in_range():
    a = random(50, seed=3, k=(500.0, 20000.0), B=(0.0, 50.0), log=["k"])
    b = random(50, seed=3, k=(500.0, 20000.0), B=(0.0, 50.0), log=["k"])
    c = random(50, seed=4, k=(500.0, 20000.0), B=(0.0, 50.0), log=["k"])
    assert a.rows == b.rows and a.rows != c.rows
    k, B = np.array(a.columns())
    assert k.min() >= 500 and k.max() <= 20000 and B.min() >= 0 and B.max() <= 50
    n = 40
    lhs = latin_hypercube(n, seed=1, x=(0.0, 1.0), y=(2.0, 4.0))
    x, y = np.array(lhs.columns())
    # every one of the n strata of each range holds exactly one point
    assert sorted(np.floor(x * n).astype(int)) == list(range(n))
    assert sorted(np.floor((y - 2.0) / 2.0 * n).astype(int)) == list(range(n))
    assert latin_hypercube(n, seed=1, x=(0.0, 1.0), y=(2.0, 4.0)).rows == lhs.rows


# --- runs, errors, reductions ----------------------------------------------------------------
def test_reductions_and_an_fmu_error_are_recorded(crashing_fmu):
    xs = [0.5, -1.0, 2.0, 3.0]
    study = Study(crashing_fmu, parameters=grid(x=xs),
                  outputs=["max(y)", "y", "min(y)", "steps", "positive", "mean(y, 0.25, 0.75)", "integral(y)",
                           "integral(y, 0.5, 1)"])
    df = study.run(executor="serial", progress=False)
    assert list(df.index) == [0, 1, 2, 3]
    assert list(df["x"]) == xs
    bad = df.loc[1]
    assert bad["status"] == "error"
    assert "fmi2DoStep returned Error" in bad["message"] and "x = -1 must not be negative" in bad["message"]
    assert all(pd.isna(bad[c]) for c in ["y", "steps", "positive", "max(y)"])
    assert list(df.columns) == ["x", "max(y)", "y", "min(y)", "steps", "positive", "mean(y, 0.25, 0.75)", "integral(y)",
                                "integral(y, 0.5, 1)", "status", "message"]
    good = df[df["status"] == "ok"]
    assert len(good) == 3 and (good["message"] == "").all()
    x = good["x"].to_numpy()
    # y = x t sampled at t = 0, 0.25, ..., 1 (DefaultExperiment stepSize 0.25, four steps)
    assert np.array_equal(good["y"], x) and list(good["steps"]) == [4, 4, 4]
    assert np.array_equal(good["max(y)"], x) and np.array_equal(good["min(y)"], 0 * x)
    assert np.array_equal(good["mean(y, 0.25, 0.75)"], 0.5 * x)  # trapezoids are exact on a line
    assert np.array_equal(good["integral(y)"], 0.5 * x)
    assert np.allclose(good["integral(y, 0.5, 1)"], 0.375 * x, rtol=1e-15)
    assert df["steps"].dtype == "Int64" and df["positive"].dtype == "boolean"


def test_a_crashing_point_costs_no_good_point(crashing_fmu):
    xs = [0.5, 1.0, 13.0, 2.0, -1.0, 3.0, 4.0, 5.0, 6.0, 7.0]
    study = Study(crashing_fmu, parameters=points(x=xs), outputs=["y"])
    df = study.run(executor="local", workers=2, chunk_size=4, progress=False)
    assert list(df["x"]) == xs
    status = dict(zip(xs, df["status"]))
    assert status[13.0] == "crashed" and status[-1.0] == "error"
    assert all(s == "ok" for x, s in status.items() if x not in (13.0, -1.0))
    crashed = df[df["x"] == 13.0].iloc[0]
    assert "SIGSEGV" in crashed["message"], crashed["message"]
    ok = df[df["status"] == "ok"]
    assert np.array_equal(ok["y"], ok["x"])
    # the chunk of 4 that held the crash ran again one point per process; the other chunks did not
    assert study.stats["isolated_runs"] == 4 and study.stats["worker_deaths"] >= 2


def test_a_hanging_point_is_stopped_by_the_time_limit(crashing_fmu):
    study = Study(crashing_fmu, parameters=points(x=[1.0, 17.0, 2.0, 3.0]), outputs=["y"])
    t = time.time()
    df = study.run(executor="local", workers=2, chunk_size=2, timeout=1.0, progress=False)
    assert list(df["status"]) == ["ok", "timeout", "ok", "ok"] and list(df["y"].iloc[[0, 2, 3]]) == [1.0, 2.0, 3.0]
    assert "no result within 1 s" in df["message"].iloc[1]
    assert time.time() - t < 30
    with pytest.raises(StudyError, match="only the local executor"):
        study.run(executor="serial", timeout=1.0)


# --- validation before any run ---------------------------------------------------------------
@pytest.mark.parametrize("kwargs, words", [
    (lambda: dict(parameters=grid(kk=[1.0])), ["no variable named 'kk'"]),
    (lambda: dict(parameters=grid(k=["stiff"])), ["'stiff'", "k", "Real"]),
    (lambda: dict(parameters=grid(velocityLimit=[1.5])), ["1.5", "velocityLimit"]),
    (lambda: dict(parameters=grid(velocityLimit=[7])), ["7 is not an item of velocityLimit"]),
    (lambda: dict(parameters=grid(k=[])), ["k has no values"]),
    (lambda: dict(parameters=grid(v_release=[1.0])), ["v_release cannot be set", "causality output"]),
    (lambda: dict(parameters=grid(k=[1e3]), outputs=["nothing"]), ["no variable named 'nothing'"]),
    (lambda: dict(parameters=grid(k=[1e3]), outputs=["mean(released)"]), ["reductions need a Real"]),
    (lambda: dict(parameters=grid(k=[1e3]), step=None, outputs=["max(v_l)"]), ["needs communication points"]),
    (lambda: dict(parameters=grid(k=[1e3]), outputs=["max(v_l, 0, 9)"]), ["must lie within"]),
    (lambda: dict(parameters=grid(k=[1e3]), start_values={"F_max": True}), ["True", "F_max"]),
    (lambda: dict(parameters=grid(k=[1e3]), start_values={"k": 1.0}), ["also a varied parameter"]),
])
def test_bad_studies_fail_before_any_run(kwargs, words):
    kw = dict(stop_time=0.5, outputs=["v_release"])
    with pytest.raises(StudyError) as e:
        kw.update(kwargs())
        Study(thrower(), **kw)
    for w in words:
        assert w in str(e.value), str(e.value)


def test_fmu_without_co_simulation_is_refused(model_exchange_only_fmu):
    with pytest.raises(StudyError, match="does not provide Co-Simulation"):
        Study(model_exchange_only_fmu, parameters=grid(x=[1.0]), outputs=["y"])


def run_cli(*args, timeout=120):
    return subprocess.run([sys.executable, "-m", "elastic_fmu.study", *args], capture_output=True, text=True,
                          env=ENV, timeout=timeout)


STUDY_FILE = """
fmu = "{fmu}"
stop_time = 2.0
step = "none"
outputs = ["v_release", "t_release"]
executor = "{executor}"
workers = 2
chunk_size = {chunk}

[start_values]
F_max = 500.0

[grid]
k = {{ geomspace = [500.0, 20000.0, {n_k}] }}
B = [0.0, 25.0, 50.0]
"""


@pytest.mark.parametrize("change, words", [
    (("k = {", "kk = {"), ["no variable named 'kk'"]),
    (("F_max = 500.0", 'F_max = "big"'), ["'big'", "F_max"]),
    (("B = [0.0, 25.0, 50.0]", "B = []"), ["B has no values"]),
    (("stop_time", "stop_tme"), ["unknown keys", "stop_tme"]),
    (('step = "none"', 'step = "tiny"'), ["step must be"]),
    (("[grid]", "[grid]\n[random]"), ["exactly one of"]),
    (("stop_time = 2.0", 'stop_time = "late"'), ["stop_time: must be a number"]),
    (("workers = 2", "workers = 0"), ["workers = 0 is not valid"]),
])
def test_bad_study_files_fail_before_any_run(tmp_path, change, words):
    text = STUDY_FILE.format(fmu=thrower(), executor="local", chunk=10, n_k=5).replace(*change)
    f = tmp_path / "bad.toml"
    f.write_text(text)
    for cmd in ("check", "run"):
        p = run_cli(cmd, str(f))
        assert p.returncode == 2, p.stdout + p.stderr
        for w in words:
            assert w in p.stderr, p.stderr
    assert not (tmp_path / "bad.parquet").exists()


def test_study_file_with_samples_runs_with_a_progress_bar(tmp_path):
    f = tmp_path / "lhs.toml"
    f.write_text(f'''fmu = "{thrower()}"
stop_time = 2.0
step = "none"
outputs = ["v_release"]
executor = "serial"
[latin_hypercube]
n = 12
seed = 7
k = [500.0, 20000.0]
B = [0.0, 50.0]
log = ["k"]
''')
    p = run_cli("run", str(f))
    assert p.returncode == 0, p.stdout + p.stderr
    assert "12 runs (0 already done, 12 run now" in p.stdout and "12 ok, 0 error, 0 crashed, 0 timeout" in p.stdout
    assert "12/12" in p.stderr  # the progress bar's last state
    df = pd.read_parquet(tmp_path / "lhs.parquet").sort_values("run")
    expected = latin_hypercube(12, seed=7, k=(500.0, 20000.0), B=(0.0, 50.0), log=["k"])
    assert [tuple(r) for r in df[["k", "B"]].itertuples(index=False)] == expected.rows


def test_the_documented_10_5_study_file_is_valid():
    p = run_cli("check", str(STUDIES / "thrower.toml"))
    assert p.returncode == 0 and "100000 runs" in p.stdout, p.stdout + p.stderr


def test_study_file_without_co_simulation_fmu(tmp_path, model_exchange_only_fmu):
    f = tmp_path / "me.toml"
    f.write_text(f'fmu = "{model_exchange_only_fmu}"\noutputs = ["y"]\n[grid]\nx = [1.0]\n')
    p = run_cli("run", str(f))
    assert p.returncode == 2 and "does not provide Co-Simulation" in p.stderr, p.stderr


# --- the thrower: physics and executors ------------------------------------------------------
def thrower_study(version=2, n_k=6, step=None, **start):
    return Study(thrower(version), parameters=grid(k=np.geomspace(500.0, 20000.0, n_k), B=[0.0, 30.0],
                                                   velocityLimit=[0, 1]),
                 start_values=start, stop_time=2.0, step=step, outputs=["v_release", "t_release", "v_at_stroke"])


@pytest.mark.parametrize("version", [2, 3])
def test_thrower_study_matches_the_closed_form_and_is_bit_identical_serial_and_local(version):
    study = thrower_study(version)
    serial = study.run(executor="serial", progress=False)
    local = study.run(executor="local", workers=2, chunk_size=5, progress=False)
    same(serial, local)
    assert (serial["status"] == "ok").all()
    assert list(serial.columns) == ["k", "B", "velocityLimit", "v_release", "t_release", "v_at_stroke", "status",
                                    "message"]
    assert serial["velocityLimit"].dtype == "int64" and serial["k"].dtype == "float64"
    for _, row in serial.iloc[::3].iterrows():
        th = tref.throw(tref.Params(k=row["k"], B=row["B"], velocityLimit=int(row["velocityLimit"])), 2.0)
        assert row["v_release"] == pytest.approx(th.v_release, rel=1e-9, abs=1e-9)
        assert row["t_release"] == pytest.approx(th.t_release, rel=1e-9, abs=1e-11)


@pytest.mark.parametrize("version", [2, 3])
def test_a_refused_parameter_is_a_row_and_the_instance_recovers(version):
    study = Study(thrower(version), parameters=points(k=[1000.0, -1.0, 1000.0]), stop_time=2.0, step=None,
                  outputs=["v_release"])
    df = study.run(executor="serial", progress=False)
    assert list(df["status"]) == ["ok", "error", "ok"]
    assert f"fmi{version}ExitInitializationMode returned Error" in df["message"][1] and "k = -1" in df["message"][1]
    assert df["v_release"][0] == df["v_release"][2]  # the run after the error: reset from the error state


def test_one_step_per_throw_equals_fine_steps():
    # The FMU locates events inside a step: one doStep to the stop time gives the same event
    # values as 1 ms steps (to rounding).
    one = thrower_study(n_k=3).run(executor="serial", progress=False)
    fine = thrower_study(n_k=3, step=1e-3).run(executor="serial", progress=False)
    for c in ("v_release", "t_release", "v_at_stroke"):
        assert np.allclose(one[c], fine[c], rtol=1e-11, atol=1e-12), c


def chunk_files(folder):
    return sorted(Path(folder).glob("chunk-*.parquet"))


def when_first_chunk_is_written(results, kill):
    """A started thread that calls kill() once the first chunk file exists; it records in `.done`
    how many chunk files there were then (kill() returns False to be called again)."""

    def watch():
        deadline = time.time() + 60
        while time.time() < deadline:
            n = len(chunk_files(results))
            if n and kill() is not False:
                t.done.append(n)
                return
            time.sleep(0.01)

    t = threading.Thread(target=watch)
    t.done = []
    t.start()
    return t


def test_local_worker_killed_mid_study_still_completes(tmp_path):
    import psutil

    study = Study(thrower(), parameters=grid(k=np.geomspace(500.0, 20000.0, 60), B=[0.0, 10.0, 30.0]),
                  stop_time=0.6, step=5e-4, outputs=["v_release", "max(v_l)"])
    reference = study.run(executor="serial", progress=False)
    results = tmp_path / "r.parquet"
    me = psutil.Process()

    def kill_a_worker():
        for child in me.children(recursive=True):
            try:
                if "elastic_fmu._worker" in " ".join(child.cmdline()):
                    child.kill()
                    return True
            except psutil.Error:
                pass  # a process that ended meanwhile
        return False

    t = when_first_chunk_is_written(results, kill_a_worker)
    df = study.run(executor="local", workers=2, chunk_size=10, results=results, progress=False)
    t.join()
    assert t.done and t.done[0] < len(study) // 10, "no worker was killed mid-study"
    same(reference, df)
    assert study.stats["worker_deaths"] >= 1 and (df["status"] == "ok").all()


@pytest.mark.parametrize("how", [signal.SIGINT, signal.SIGKILL], ids=["ctrl-c", "kill"])
def test_interrupted_study_resumes_to_the_same_table(tmp_path, how):
    f = tmp_path / "throws.toml"
    f.write_text(STUDY_FILE.format(fmu=thrower(), executor="local", chunk=4, n_k=80)
                 .replace('step = "none"', "step = 0.001"))
    results = tmp_path / "throws.parquet"
    # A shell starts background jobs with SIGINT ignored and the child would inherit that; the
    # test stands for a terminal's Ctrl-C, so the child starts with the default disposition.
    inherited = signal.getsignal(signal.SIGINT)
    if inherited == signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        p = subprocess.Popen([sys.executable, "-m", "elastic_fmu.study", "run", str(f), "--no-progress"], env=ENV,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    finally:
        signal.signal(signal.SIGINT, inherited)
    deadline = time.time() + 60
    while len(chunk_files(results)) < 3 and time.time() < deadline and p.poll() is None:
        time.sleep(0.01)
    p.send_signal(how)
    out, err = p.communicate(timeout=60)
    assert p.returncode == (130 if how == signal.SIGINT else -signal.SIGKILL), out + err
    written = chunk_files(results)
    assert 3 <= len(written) < 60, "interrupted too late to test a resume"
    for c in written:
        pd.read_parquet(c)  # every file that is there is whole
    p2 = run_cli("run", str(f), "--no-progress")
    assert p2.returncode == 0, p2.stdout + p2.stderr
    done = int(p2.stdout.split("(")[1].split(" already done")[0])
    assert done == 4 * len(written), p2.stdout
    resumed = pd.read_parquet(results).sort_values("run").set_index("run")
    study, _ = __import__("elastic_fmu.study", fromlist=["load_study_file"]).load_study_file(f)
    uninterrupted = study.run(executor="serial", progress=False)
    same(uninterrupted, resumed)
    # a changed study refuses the folder
    f.write_text(f.read_text().replace("F_max = 500.0", "F_max = 600.0"))
    p3 = run_cli("run", str(f))
    assert p3.returncode == 2 and "holds another study" in p3.stderr and "start_values" in p3.stderr, p3.stderr


# --- a real Dask cluster ---------------------------------------------------------------------
@pytest.fixture(scope="module")
def dask_cluster(tmp_path_factory):
    d = tmp_path_factory.mktemp("dask")
    sched_file = d / "scheduler.json"
    dask = str(Path(sys.executable).parent / "dask")
    if not os.path.exists(dask):
        dask = shutil.which("dask")
    procs = []

    def start(*args):
        p = subprocess.Popen([dask, *args], env=ENV, cwd=d, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                             start_new_session=True)
        procs.append(p)
        return p

    try:
        start("scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard", "--scheduler-file",
              str(sched_file))
        deadline = time.time() + 60
        while not sched_file.exists() and time.time() < deadline:
            time.sleep(0.1)
        address = json.loads(sched_file.read_text())["address"]
        workers = [start("worker", address, "--nthreads", "1", "--host", "127.0.0.1", "--no-dashboard",
                         "--local-directory", str(d / f"w{i}")) for i in range(2)]
        from distributed import Client

        with Client(address, timeout="30s") as c:
            c.wait_for_workers(2, timeout=60)
        yield address, workers
    finally:
        for p in procs:
            try:
                os.killpg(p.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()


def test_dask_cluster_gives_the_serial_table_and_survives_a_dead_worker(dask_cluster, tmp_path, crashing_fmu):
    from distributed import Client

    address, workers = dask_cluster
    for version in (2, 3):
        study = thrower_study(version)
        serial = study.run(executor="serial", progress=False)
        same(serial, study.run(executor=address, chunk_size=5, progress=False))  # a scheduler address
    with Client(address) as client:
        # every worker extracted the FMU once, into its own directory, from the shipped bytes
        dirs = client.run(lambda dask_worker: sorted(str(p) for p in
                                                     (Path(dask_worker.local_directory) / "elastic-fmu").iterdir()))
        assert len(dirs) == 2 and all(len(v) == 2 for v in dirs.values())  # the FMI 2.0 and 3.0 Thrower
        assert len({v[0] for v in dirs.values()}) == 2
        # an FMU error is a row, as everywhere
        err = Study(crashing_fmu, parameters=grid(x=[1.0, -2.0, 3.0]), outputs=["y"])
        same(err.run(executor="serial", progress=False), err.run(executor=client, chunk_size=1, progress=False))

        # a point that kills every worker it runs on: the scheduler gives its chunk up
        # (KilledWorker), the chunk runs again as single-point tasks, only that point is lost
        crash = Study(crashing_fmu, parameters=grid(x=[1.0, 13.0, 2.0]), outputs=["y"])
        df = crash.run(executor=client, chunk_size=3, progress=False)
        assert list(df["status"]) == ["ok", "crashed", "ok"] and list(df["y"].iloc[[0, 2]]) == [1.0, 2.0]
        assert "KilledWorker" in df["message"].iloc[1]
        client.wait_for_workers(2, timeout=60)

        # one of the two workers dies mid-study: its tasks move to the other
        study = Study(thrower(), parameters=grid(k=np.geomspace(500.0, 20000.0, 60), B=[0.0, 10.0, 30.0]),
                      stop_time=0.6, step=5e-4, outputs=["v_release", "max(v_l)"])
        reference = study.run(executor="serial", progress=False)
        results = tmp_path / "dask.parquet"
        t = when_first_chunk_is_written(results, lambda: os.killpg(workers[0].pid, signal.SIGKILL))
        df = study.run(executor=client, chunk_size=10, results=results, progress=False)
        t.join()
        assert t.done and t.done[0] < len(study) // 10, "the worker was not killed mid-study"
        same(reference, df)


def test_dask_local_cluster_made_for_the_study(crashing_fmu):
    study = Study(crashing_fmu, parameters=grid(x=[1.0, -2.0, 3.0, 4.0]), outputs=["y", "max(y)"])
    same(study.run(executor="serial", progress=False), study.run(executor="dask", workers=2, chunk_size=1,
                                                                  progress=False))


# --- the documented examples -----------------------------------------------------------------
def run_example(name, tmp_path, *extra):
    p = subprocess.run([sys.executable, str(STUDIES / name), "--small", "--out", str(tmp_path), *extra], env=ENV,
                       capture_output=True, text=True, timeout=240, cwd=tmp_path)
    print(p.stdout)
    assert p.returncode == 0 and p.stdout.strip().splitlines()[-1] == "OK", p.stdout + p.stderr
    return p.stdout


def test_example_thrower_k_B_slice_is_fig5(tmp_path):
    run_example("thrower_k_B.py", tmp_path)
    df = pd.read_parquet(tmp_path / "thrower_k_B.parquet").sort_values("run")
    assert len(df) == 27 and (tmp_path / "studies_thrower_k_B.png").stat().st_size > 10000
    # Fig. 5's curve: eq. 20 at the stroke time of eq. 25, from the independent closed form
    for B in (0.0, 50.0):
        row = df[df["B"] == B]
        for k, v in zip(row["k"], row["v_at_stroke"]):
            th = tref.throw(tref.Params(k=k, B=B), 2.0)
            assert v == pytest.approx(th.v_at_stroke, rel=1e-9), (k, B)


def test_example_thrower_force_velocity(tmp_path):
    run_example("thrower_force_velocity.py", tmp_path)
    df = pd.read_parquet(tmp_path / "thrower_force_velocity.parquet").sort_values("run")
    assert len(df) == 9
    meta = json.loads((tmp_path / "thrower_force_velocity.parquet" / "_study.json").read_text())
    k = dict(meta["parts"]["start_values"])["k"]  # the best k of the script's first sweep
    assert 1000 < k < 10000
    for _, row in df.iterrows():
        th = tref.throw(tref.Params(k=k, F_max=row["F_max"], v_max=row["v_max"], velocityLimit=1), 2.0)
        assert row["v_release"] == pytest.approx(th.v_release, rel=1e-9), dict(row)


def test_example_modal_arm_energy(tmp_path):
    import arm_reference as aref

    run_example("modal_arm_energy.py", tmp_path, "--executor", "serial")
    df = pd.read_parquet(tmp_path / "modal_arm_energy.parquet").sort_values("run")
    assert len(df) == 4
    # one point against the independent reference (scipy DOP853 at 1e-12), the same reduction
    row = df[(df["k_V"] == 1.5) & (df["H_d"] == 0.08)].iloc[0]
    q_d = (math.pi / 6, math.pi / 3)
    setup = aref.ArmSetup(limitCycle=True, mode=1, xi1=0.0, xi2=1.0, H_d=0.08, k_V=1.5, q1_des=q_d[0],
                          q2_des=q_d[1])
    ts = np.linspace(8.0, 12.0, 401)
    sol = aref.simulate(setup, (q_d[0] + 0.05, q_d[1]), (0.0, 0.0), 12.0, t_eval=ts)
    H = aref.trajectory_outputs(setup, sol.t, sol.y)[3]
    mean_ref = np.sum((H[1:] + H[:-1]) * np.diff(ts)) / 2 / 4.0
    assert row["mean(H, 8, 12)"] == pytest.approx(mean_ref, rel=1e-6)
    assert row["max(H, 8, 12)"] == pytest.approx(H.max(), rel=1e-6)
    assert abs(row["mean(H, 8, 12)"] - 0.08) / 0.08 < 1e-3

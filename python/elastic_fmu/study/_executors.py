"""Where a study's runs happen: in this process, in local worker processes, or on Dask.

Each executor takes chunks of run indices and yields `(indices, results)` as chunks finish, in any
order; the study writes each one as it comes. All three run every point through the same
`Simulator`, so a point gives the same bits wherever it runs.

The local executor manages its worker processes itself (a process pool either fails every pending
task when one worker dies or hangs): one thread per worker slot feeds its process over a pipe. When
a process dies, its chunk is run again one point per fresh process, so that only a point that
kills a process on its own is recorded as crashed. On Dask the FMU's bytes travel with a worker
plugin (workers cannot read the client's paths); each worker checks their SHA-256 and extracts them
once into its own directory. A chunk whose workers died there (`KilledWorker`) is split into
single-point tasks in the same way, run one at a time (Dask counts a worker's death against every
task assigned to it, so a good point queued beside the fatal one would be lost with it).
"""

from __future__ import annotations

from collections import deque
import os
import queue
import select
import signal
import subprocess
import sys
import threading
from pathlib import Path

from .._fmu import CRASHED, TIMEOUT, Simulator, StudyError, extract, sha256_file
from .._worker import receive, send


class Stats:
    """Counted from several slot threads: worker processes that died (or Dask tasks given up as
    KilledWorker), and runs that went again one per process because of that."""

    def __init__(self):
        self.worker_deaths = 0
        self.isolated_runs = 0
        self.lock = threading.Lock()

    def add(self, **kw):
        with self.lock:
            for k, v in kw.items():
                setattr(self, k, getattr(self, k) + v)


class _InFlight:
    """The chunks handed out and not yet finished; a chunk split into single points is finished
    when the last of its points comes back."""

    def __init__(self, chunks):
        self.chunks = iter(chunks)
        self.next_id = 0
        self.indices = {}  # chunk id -> run indices
        self.split = {}  # chunk id -> results of its single points so far (None: not back yet)

    def __len__(self):
        return len(self.indices)

    def fill(self, limit, hand_out):
        """Takes chunks until `limit` are in flight, each sent by hand_out(chunk id, indices).

        Chunks are taken as needed, not all at once: a study may hold millions of points."""
        while len(self.indices) < limit:
            indices = next(self.chunks, None)
            if indices is None:
                return
            cid, self.next_id = self.next_id, self.next_id + 1
            self.indices[cid] = indices
            hand_out(cid, indices)

    def split_up(self, cid):
        self.split[cid] = [None] * len(self.indices[cid])
        return self.indices[cid]

    def chunk_done(self, cid):
        return self.indices.pop(cid)

    def point_done(self, cid, pos, result):
        """(indices, results) once every point of the split chunk is back, else None."""
        parts = self.split[cid]
        parts[pos] = result
        if any(r is None for r in parts):
            return None
        del self.split[cid]
        return self.indices.pop(cid), parts


# --- serial ----------------------------------------------------------------------------------
class SerialExecutor:
    name = "serial"
    workers = 1

    def __init__(self, job):
        self.job = job
        self.stats = Stats()

    def execute(self, chunks):
        sim = Simulator(self.job.unzipdir(), self.job.plan).open()
        try:
            for indices in chunks:
                yield indices, [sim.run(v) for v in self.job.values(indices)]
        finally:
            sim.close()

    def close(self):
        pass


# --- local worker processes ------------------------------------------------------------------
class WorkerDied(Exception):
    pass


class TimedOut(WorkerDied):
    pass


def _package_path():
    return str(Path(__file__).resolve().parents[2])


class _Process:
    """One worker process and its pipes."""

    def __init__(self, unzipdir, plan):
        env = dict(os.environ)
        # The worker runs the same elastic_fmu as this process, installed or not.
        env["PYTHONPATH"] = os.pathsep.join(p for p in (_package_path(), env.get("PYTHONPATH")) if p)
        self.p = subprocess.Popen([sys.executable, "-m", "elastic_fmu._worker"],
                                  stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env)
        self.pid = self.p.pid
        try:
            send(self.p.stdin, (str(unzipdir), plan))
        except OSError:
            raise WorkerDied(self.death()) from None
        msg = receive(self.p.stdout)
        if msg is None:
            why = self.death()
            if self.p.returncode < 0:
                raise WorkerDied(why)  # killed from outside while starting: like any other death
            raise StudyError(f"a worker could not start: {why} (its error is above)")
        if msg[0] == "failed":
            self.kill()
            raise StudyError(msg[1])

    def death(self):
        rc = self.p.wait()
        if rc < 0:
            try:
                name = signal.Signals(-rc).name
            except ValueError:
                name = "unknown"
            return f"the worker process died from signal {-rc} ({name})"
        return f"the worker process exited with code {rc}"

    def run(self, values, timeout=None):
        """The results of the points; WorkerDied if the process dies or gives no answer in time."""
        try:
            send(self.p.stdin, ("chunk", values))
        except OSError:
            raise WorkerDied(self.death()) from None
        if timeout is not None:
            ready, _, _ = select.select([self.p.stdout], [], [], timeout)
            if not ready:
                self.kill()
                raise TimedOut(f"no result within {timeout:g} s; the worker process was killed")
        msg = receive(self.p.stdout)
        if msg is None:
            raise WorkerDied(self.death())
        return msg[1]

    def close(self):
        try:
            send(self.p.stdin, ("exit",))
            self.p.stdin.close()
            self.p.wait(timeout=10)
        except Exception:
            self.kill()

    def kill(self):
        try:
            self.p.kill()
            self.p.wait()
        except Exception:
            pass


class LocalExecutor:
    """Worker processes on this machine, one extracted FMU and one instance in each."""

    name = "local"

    def __init__(self, job, workers=None, timeout=None):
        self.job = job
        self.timeout = timeout  # seconds per run; a chunk gets as many times that as it has runs
        self.workers = int(workers or os.cpu_count() or 1)
        if self.workers < 1:
            raise StudyError(f"workers must be at least 1, got {workers}")
        self.stats = Stats()
        self._procs = set()
        self._lock = threading.Lock()
        self._stop = threading.Event()

    def _spawn(self):
        p = _Process(self.job.unzipdir(), self.job.plan)
        with self._lock:
            self._procs.add(p)
            if self._stop.is_set():
                p.kill()
        return p

    def _drop(self, p, kill=False):
        with self._lock:
            self._procs.discard(p)
        p.kill() if kill else p.close()

    def _slot(self, work, out):
        proc = None
        try:
            while not self._stop.is_set():
                item = work.get()
                if item is None:
                    break
                if item[0] == "chunk":
                    _, cid, indices = item
                    values = self.job.values(indices)
                    try:
                        if proc is None:
                            proc = self._spawn()
                        results = proc.run(values, None if self.timeout is None else self.timeout * len(values))
                    except WorkerDied:
                        if self._stop.is_set():
                            break
                        self.stats.add(worker_deaths=1, isolated_runs=len(indices))
                        if proc is not None:
                            self._drop(proc, kill=True)
                        proc = None
                        out.put(("split", cid))
                        for pos, v in enumerate(values):
                            work.put(("point", cid, pos, v))
                        continue
                    out.put(("chunk", cid, results))
                else:
                    _, cid, pos, v = item
                    single = None
                    try:
                        single = self._spawn()
                        result = single.run([v], self.timeout)[0]
                        self._drop(single)
                    except WorkerDied as e:
                        if self._stop.is_set():
                            break
                        self.stats.add(worker_deaths=1)
                        if single is not None:
                            self._drop(single, kill=True)
                        status = TIMEOUT if isinstance(e, TimedOut) else CRASHED
                        result = (status, f"{e} while running this point (run alone in a fresh process)",
                                  [None] * self.job.n_values)
                    out.put(("point", cid, pos, result))
        except BaseException as e:
            out.put(("fatal", e))
        finally:
            if proc is not None:
                self._drop(proc)

    def execute(self, chunks):
        work, out = queue.Queue(), queue.Queue()
        pending = _InFlight(chunks)
        threads = [threading.Thread(target=self._slot, args=(work, out), daemon=True) for _ in range(self.workers)]
        for t in threads:
            t.start()

        def feed():
            # two chunks per worker: every slot busy, the next chunk already waiting
            pending.fill(2 * self.workers, lambda cid, indices: work.put(("chunk", cid, indices)))

        try:
            feed()
            while pending:
                try:
                    msg = out.get(timeout=0.2)
                except queue.Empty:
                    if not any(t.is_alive() for t in threads):
                        raise StudyError("every local worker thread stopped") from None
                    continue
                kind = msg[0]
                if kind == "fatal":
                    raise msg[1]
                if kind == "chunk":
                    _, cid, results = msg
                    yield pending.chunk_done(cid), results
                elif kind == "split":
                    pending.split_up(msg[1])
                else:
                    whole = pending.point_done(*msg[1:])
                    if whole is not None:
                        yield whole
                feed()
        finally:
            self._stop.set()
            for _ in threads:
                work.put(None)
            with self._lock:
                procs = list(self._procs)
            for p in procs:
                if pending:
                    p.kill()  # interrupted: the runs in flight are not needed
            for t in threads:
                t.join(timeout=15)

    def close(self):
        pass


# --- Dask ------------------------------------------------------------------------------------
def _worker_plugin_class():
    from distributed.diagnostics.plugin import WorkerPlugin

    class FmuPlugin(WorkerPlugin):
        """Carries the FMU to every worker (also those that join later) and extracts it once."""

        def __init__(self, sha256, data):
            self.sha256 = sha256
            self.data = data
            self.unzipdir = None

        def setup(self, worker):
            import hashlib

            if hashlib.sha256(self.data).hexdigest() != self.sha256:
                raise StudyError("the FMU's bytes arrived damaged (SHA-256 mismatch)")
            dest = Path(worker.local_directory) / "elastic-fmu" / self.sha256
            self.unzipdir = str(extract(self.data, dest))
            self.data = None
            self._local = threading.local()

        def simulator(self, plan):
            loc = self._local
            if getattr(loc, "plan", None) != plan:
                if getattr(loc, "sim", None) is not None:
                    loc.sim.close()
                loc.sim, loc.plan = Simulator(self.unzipdir, plan).open(), plan
            return loc.sim

    return FmuPlugin


def _dask_chunk(plugin_name, plan, values):
    """A Dask task: runs a chunk on the worker's instance (one per worker thread)."""
    from distributed import get_worker

    plugin = get_worker().plugins[plugin_name]
    sim = plugin.simulator(plan)
    return [sim.run(v) for v in values]


def is_dask_client(obj):
    return hasattr(obj, "submit") and hasattr(obj, "scheduler_info")


class DaskExecutor:
    """A `distributed.Client`, a scheduler address, or a LocalCluster made here."""

    name = "dask"

    def __init__(self, job, target, workers=None):
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise StudyError("the dask executor needs dask.distributed: pip install 'dask[distributed]'") from None
        self.job = job
        self.stats = Stats()
        self._own = []
        if is_dask_client(target):
            self.client = target
        elif target == "dask":
            cluster = LocalCluster(n_workers=int(workers or os.cpu_count() or 1), threads_per_worker=1,
                                   processes=True, dashboard_address=":0")
            self.client = Client(cluster)
            self._own = [self.client, cluster]
        else:
            self.client = Client(target, timeout="20s")
            self._own = [self.client]
        try:
            n = len(self.client.scheduler_info(n_workers=-1)["workers"])
        except TypeError:
            n = len(self.client.scheduler_info()["workers"])
        self.workers = max(1, n)

    def execute(self, chunks):
        from distributed import as_completed
        from distributed.scheduler import KilledWorker

        job = self.job
        data = Path(job.desc.path).read_bytes()
        sha = sha256_file(job.desc.path)
        if sha != job.desc.sha256:
            raise StudyError(f"{job.desc.path} changed since the study was set up")
        name = f"elastic-fmu-{sha[:16]}"
        try:
            self.client.register_plugin(_worker_plugin_class()(sha, data), name=name)
        except Exception as e:
            raise StudyError(f"the Dask workers could not take the FMU ({type(e).__name__}: {e}); every worker "
                             "needs elastic_fmu installed (pip install ./python) and a writable local directory") from e
        futures = {}  # future -> (chunk id, position of the point in a split chunk, or None)
        pending = _InFlight(chunks)
        ac = as_completed()
        # The points of chunks whose workers died, run one at a time: the scheduler counts a death
        # against every task assigned to the dying worker, so a good point queued next to the
        # fatal one would be given up with it.
        isolated = deque()
        alone = [False]

        def submit(cid, values, pos=None):
            f = self.client.submit(_dask_chunk, name, job.plan, values, pure=False)
            futures[f] = (cid, pos)
            ac.add(f)

        def next_alone():
            if isolated and not alone[0]:
                alone[0] = True
                submit(*isolated.popleft())

        def feed():
            pending.fill(3 * self.workers, lambda cid, indices: submit(cid, job.values(indices)))

        try:
            feed()
            for f in ac:
                cid, pos = futures.pop(f)
                try:
                    results = f.result()
                except KilledWorker:
                    if pos is None:
                        indices = pending.split_up(cid)
                        self.stats.add(worker_deaths=1, isolated_runs=len(indices))
                        isolated.extend((cid, [v], p) for p, v in enumerate(job.values(indices)))
                        next_alone()
                        continue
                    self.stats.add(worker_deaths=1)
                    results = [(CRASHED, "every Dask worker that ran this point died (KilledWorker), also with the "
                                "point as a task of its own", [None] * job.n_values)]
                if pos is None:
                    yield pending.chunk_done(cid), results
                else:
                    alone[0] = False
                    next_alone()
                    whole = pending.point_done(cid, pos, results[0])
                    if whole is not None:
                        yield whole
                feed()
        finally:
            for f in list(futures):
                f.cancel()

    def close(self):
        for obj in self._own:
            try:
                obj.close()
            except Exception:
                pass

"""Where a bench's episodes run: local worker processes (``process``) or a Ray cluster (``ray``).

Both backends hand every finished episode's row back to the parent, which alone appends it to
``results.csv`` (:mod:`drake_nav.bench`), so resume and the torn-line rules are the same on
both. Each backend:

- runs an episode again when the worker running it was lost (its process died, or its Ray
  node): no row is lost and none is written twice. An episode whose worker dies
  ``MAX_ATTEMPTS`` times becomes an ``error`` row naming that. On ``process``, the episodes
  that were running when a worker died are re-run one at a time, so the one that kills its
  worker is told apart from the ones it took down with it;
- stops its workers on Ctrl-C (KeyboardInterrupt): the process pool's workers are terminated,
  Ray's tasks cancelled (and a Ray started for the bench shut down).

On ``ray`` an episode's run files are written in a temporary directory of the worker's node,
packed (tar.gz) into the task's return value and unpacked into the parent's ``DIR/runs/``:
the nodes need no shared file system, only the same drake-nav installed.
"""

import concurrent.futures as cf
import io
import multiprocessing
import os
import shutil
import tarfile
import tempfile
import threading
from collections.abc import Callable, Sequence
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

from drake_nav.validation import ConfigError

__all__ = ["BACKENDS", "MAX_ATTEMPTS", "run_jobs"]

#: The bench's backends (``--backend``).
BACKENDS = ("process", "ray")

#: Times an episode may lose its worker before it becomes an ``error`` row.
MAX_ATTEMPTS = 3

#: Environment of every worker: one BLAS thread (the episodes run in parallel instead).
BLAS_ENV = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")

Runner = Callable  # (job, runs_dir: str | None) -> row dict; never raises
OnRow = Callable  # (job, row) -> None, in the parent


def run_jobs(
    todo: Sequence,
    runner: Runner,
    on_row: OnRow,
    error_row: Callable,
    *,
    backend: str = "process",
    jobs: int = 1,
    runs_dir: str | None = None,
    address: str | None = None,
) -> None:
    """Run ``runner(job, runs_dir)`` for every job and call ``on_row(job, row)`` in this
    process as each finishes (in completion order).

    Args:
        todo: the jobs (``drake_nav.bench.BenchJob``; ``key`` and ``run_dir_name`` are used).
        runner: a module-level function (it is pickled by reference to the workers).
        on_row: called in this process with each finished job's row.
        error_row: ``error_row(job, message, wall_s)`` for an episode that could not finish.
        backend: ``process`` or ``ray``.
        jobs: worker processes (``process``), the CPUs of the local Ray started for the bench,
            or (with ``address``) the most episodes in flight at once.
        runs_dir: where the episodes' files go (None: not written).
        address: a Ray cluster to join (``ray`` only; default: start a local one).

    Raises:
        ConfigError: an unknown backend, ``address`` without ``ray``, or Ray not installed.
    """
    if backend not in BACKENDS:
        raise ConfigError(None, "--backend", backend, f"must be one of {', '.join(BACKENDS)}")
    if address is not None and backend != "ray":
        raise ConfigError(None, "--address", address, "is for --backend ray")
    if backend == "ray":
        ray = import_ray()
        _run_ray(ray, todo, runner, on_row, error_row, jobs, runs_dir, address)
    elif jobs == 1 or len(todo) <= 1:
        for job in todo:
            on_row(job, runner(job, runs_dir))
    else:
        _run_processes(todo, runner, on_row, error_row, jobs, runs_dir)


# ---------------------------------------------------------------------------------------------
# process

_STARTED = None  # in a worker: the queue its episodes announce their start on


def _init_worker(started) -> None:
    global _STARTED
    _STARTED = started
    for k in BLAS_ENV:
        os.environ[k] = "1"
    try:  # BLAS pools already started by an import in the spawned child
        from threadpoolctl import threadpool_limits

        threadpool_limits(1)
    except ImportError:  # pragma: no cover - scikit-learn depends on threadpoolctl
        pass


def _announced(runner: Runner, job, runs_dir):
    _STARTED.put(job.key)
    return runner(job, runs_dir)


def _stop_pool(pool: cf.ProcessPoolExecutor) -> None:
    """Kill the pool's workers (an episode has nothing to clean up: its files are written
    atomically) and drop its queued work."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    for p in processes:
        p.kill()
    for p in processes:
        p.join(timeout=5)
    pool.shutdown(wait=False, cancel_futures=True)


def _pool_pass(batch, runner, on_row, error_row, workers, runs_dir) -> tuple[list, set]:
    """Run a batch in one pool: (jobs lost to a dead worker, keys of the ones that started)."""
    ctx = multiprocessing.get_context("spawn")
    started = ctx.SimpleQueue()
    pool = cf.ProcessPoolExecutor(
        max_workers=workers, mp_context=ctx, initializer=_init_worker, initargs=(started,)
    )
    lost, keys, done = [], set(), threading.Event()
    # The starts are read as they come: a pipe holds about 64 kB, and workers whose
    # announcements nobody reads block there, with the parent waiting for their results.
    reader = threading.Thread(target=_collect, args=(started, keys, done), daemon=True)
    reader.start()
    try:
        futures = {pool.submit(_announced, runner, job, runs_dir): job for job in batch}
        for fut in cf.as_completed(futures):
            job = futures[fut]
            try:
                row = fut.result()
            except BrokenProcessPool:
                lost.append(job)
                continue
            except Exception as e:  # the result could not come back (e.g. not picklable)
                row = error_row(job, f"worker failed: {type(e).__name__}: {e}", 0.0)
            on_row(job, row)
    except BaseException:
        _stop_pool(pool)
        raise
    finally:
        done.set()
    pool.shutdown(wait=True, cancel_futures=True)
    reader.join()
    return lost, keys


def _collect(started, keys: set, done: threading.Event) -> None:
    """Add every key announced on ``started`` to ``keys`` until ``done`` is set and nothing is
    left to read (polled: a worker killed while writing may hold the queue's lock, so no
    sentinel is put after the workers)."""
    while True:
        if not started.empty():
            keys.add(started.get())
        elif done.is_set():
            return
        else:
            done.wait(0.05)


def _run_processes(todo, runner, on_row, error_row, jobs, runs_dir) -> None:
    saved = {k: os.environ.get(k) for k in BLAS_ENV}
    for k in BLAS_ENV:  # inherited by the spawned workers before numpy loads
        os.environ[k] = "1"
    try:
        queue, suspects, attempts = list(todo), [], {}
        order = {job.key: i for i, job in enumerate(todo)}
        while queue or suspects:
            if suspects:  # alone, so a death is its own
                batch, workers = [suspects.pop(0)], 1
            else:
                batch, queue = queue, []
                workers = min(jobs, len(batch))
            lost, started = _pool_pass(batch, runner, on_row, error_row, workers, runs_dir)
            for job in lost:
                alone = len(batch) == 1
                if not alone and started and job.key not in started:  # never began
                    queue.append(job)
                    continue
                if alone or not started:  # its own death, or no worker could even start
                    attempts[job.key] = attempts.get(job.key, 0) + 1
                if attempts.get(job.key, 0) >= MAX_ATTEMPTS:
                    message = f"its worker process died {MAX_ATTEMPTS} times (lost each time)"
                    on_row(job, error_row(job, message, 0.0))
                elif alone or started:
                    suspects.append(job)  # ran beside the one that died: re-run alone
                else:
                    queue.append(job)
            queue.sort(key=lambda j: order[j.key])
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


# ---------------------------------------------------------------------------------------------
# ray


def import_ray():
    """The ``ray`` module, or ConfigError naming the extra that installs it."""
    try:
        import ray
    except ImportError:
        raise ConfigError(
            None,
            "--backend",
            "ray",
            "needs Ray, which is not installed: pip install 'drake-nav[distributed]' "
            "(or pip install ray)",
        ) from None
    return ray


def _packed(runner: Runner, job) -> tuple[dict, bytes]:
    """In a Ray worker: run the episode into a temporary directory; (row, its files as
    tar.gz bytes, empty when none were written)."""
    for k in BLAS_ENV:
        os.environ[k] = "1"
    with tempfile.TemporaryDirectory(prefix="drake-nav-") as tmp:
        row = runner(job, tmp)
        run = Path(tmp) / job.run_dir_name
        if not run.is_dir():
            return row, b""
        buf = io.BytesIO()
        with tarfile.open(fileobj=buf, mode="w:gz") as tar:
            tar.add(run, arcname=job.run_dir_name)
        return row, buf.getvalue()


def _unpack(blob: bytes, runs_dir: Path, name: str) -> None:
    """Unpack one episode's files into ``runs_dir/name`` (replacing an earlier copy)."""
    runs_dir.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{name}.", dir=runs_dir))
    try:
        with tarfile.open(fileobj=io.BytesIO(blob), mode="r:gz") as tar:
            tar.extractall(tmp, filter="data")
        target = runs_dir / name
        if target.exists():
            shutil.rmtree(target)
        os.replace(tmp / name, target)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _run_ray(ray, todo, runner, on_row, error_row, jobs, runs_dir, address) -> None:
    started_here = not ray.is_initialized()
    env = {"env_vars": dict.fromkeys(BLAS_ENV, "1")}
    if started_here:
        options = dict(log_to_driver=False, runtime_env=env)
        if address is None:
            options.update(num_cpus=jobs, include_dashboard=False)
        try:
            ray.init(address=address, **options)
        except Exception as e:  # a cluster not reachable, a bad address
            raise ConfigError(
                None, "--address", address or "(local)", f"Ray did not start: {e}"
            ) from None
    window = jobs if jobs else len(todo)
    remote = ray.remote(num_cpus=1, max_retries=MAX_ATTEMPTS - 1)(_packed)
    waiting = list(todo)
    in_flight: dict = {}
    try:
        while waiting or in_flight:
            while waiting and len(in_flight) < window:
                job = waiting.pop(0)
                in_flight[remote.remote(runner, job)] = job
            done, _ = ray.wait(list(in_flight), num_returns=1)
            for ref in done:
                job = in_flight.pop(ref)
                try:
                    row, blob = ray.get(ref)
                    if blob and runs_dir is not None:
                        _unpack(blob, Path(runs_dir), job.run_dir_name)
                except ray.exceptions.RayError as e:  # lost MAX_ATTEMPTS times, or cancelled
                    row = error_row(job, f"ray: {type(e).__name__}: {e}", 0.0)
                on_row(job, row)
    except BaseException:
        for ref in in_flight:
            ray.cancel(ref, force=True)
        raise
    finally:
        if started_here:
            ray.shutdown()

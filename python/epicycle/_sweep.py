"""`epicycle.sweep`: a series as one task per run, on a Dask cluster or a local process
pool. The client holds the series directory's manifest (`_epicycle.SeriesWriter`); each
task runs one point in a worker process (`_epicycle.run_point`), writes its run directory
into the shared output and returns its manifest line, which the client records as the task
finishes. A worker that dies mid-task leaves at most a temporary directory; the scheduler
runs the task again, and the run is recorded once."""

from __future__ import annotations

import concurrent.futures
import json
import os

from . import _epicycle


def _run_point(task):
    """The task of one run (a module-level function, so that it pickles by name)."""
    return _epicycle.run_point(*task)


class _Counts:
    """Runs done, failed and remaining, on a tqdm bar when asked and installed."""

    def __init__(self, total, already, progress, name):
        self.done, self.failed, self.total = 0, 0, total
        self._callback = progress if callable(progress) else None
        self._bar = None
        if progress is True:
            try:
                from tqdm.auto import tqdm
            except ImportError:
                tqdm = None
            if tqdm is not None:
                self._bar = tqdm(total=total, unit="run", desc=name, initial=0)
                if already:
                    self._bar.write(f"{already} run(s) already done: not run again")

    def update(self, ok):
        if ok:
            self.done += 1
        else:
            self.failed += 1
        if self._bar is not None:
            self._bar.update(1)
            self._bar.set_postfix(failed=self.failed, remaining=self.remaining)
        if self._callback is not None:
            self._callback(self.done, self.failed, self.remaining)

    @property
    def remaining(self):
        return self.total - self.done - self.failed

    def close(self):
        if self._bar is not None:
            self._bar.close()


def sweep(
    scenario,
    out,
    config=None,
    *,
    client=None,
    jobs=None,
    restart=False,
    force=False,
    formats=None,
    figures=True,
    retries=1,
    progress=False,
):
    """Run a scenario's series as one task per run and write it at ``out``.

    client: a ``dask.distributed.Client`` (a ``LocalCluster``, a ``dask-jobqueue``
        ``SLURMCluster``/``PBSCluster``, any scheduler): one task per run, ``retries``
        times again if it raises (a worker that dies is replaced and its task rescheduled by
        Dask). Without a client: ``jobs`` runs at once on threads of this process (default:
        one per core; a run does not hold the GIL), which works from a plain script with no
        ``if __name__ == "__main__":`` guard.
    out: the series directory; the workers must see it (a shared file system on a cluster).
        A directory holding the same series resumes: only the runs no manifest lists are
        run; another definition is refused unless ``restart=True``.
    formats, figures: what each run directory holds (default: csv, npz, mat; figures).
    progress: True for a tqdm bar of runs done, failed and remaining, or a callable given
        (done, failed, remaining) after each run.

    Returns ``{"dir", "runs", "ok", "failed": [(name, error)], "missing": [names],
    "damaged": [(name, what differs)]}`` after rebuilding ``series.json`` and
    ``index.csv``. A run whose simulation fails is recorded as failed and the others go on;
    running the sweep again tries it again. When every run the call ran failed for one
    cause, it raises ``SimulationError`` with that cause.
    """
    sc = scenario if isinstance(scenario, _epicycle.Scenario) else _epicycle.Scenario.load(scenario)
    label = "dask" if client is not None else "pool"
    writer = _epicycle.SeriesWriter(
        sc, out, config, label=label, restart=restart, force=force, formats=formats, figures=figures
    )
    try:
        todo = writer.pending()
        counts = _Counts(len(todo), len(writer.names) - len(todo), progress, sc.name)
        try:
            if client is not None:
                _on_dask(client, writer, todo, retries, counts)
            else:
                _on_pool(jobs, writer, todo, counts)
        finally:
            counts.close()
        result = writer.finish()
        _raise_if_all_failed(result, counts)
        return result
    finally:
        writer.close()


def _raise_if_all_failed(result, counts):
    """Every run this call ran failed, for one cause: that is no data set but a mistake
    of the call (a bad parameter, an unwritable folder), raised as such."""
    if counts.failed == 0 or counts.done > 0:
        return
    causes = sorted({error for _, error in result["failed"]})
    if len(causes) == 1:
        raise _epicycle.SimulationError(
            f"every run of the sweep ({counts.failed}) failed: {causes[0]} "
            f"(index.csv in {result['dir']} lists them; running the sweep again tries them again)"
        )


def _record(writer, index, future_result, counts):
    """Record one finished task: its manifest line, or its failure."""
    try:
        line = future_result()
    except (KeyboardInterrupt, SystemExit):
        raise
    except Exception as e:  # noqa: BLE001 - any error of a task is that run failing
        writer.record_failure(index, f"{type(e).__name__}: {e}")
        counts.update(False)
        return
    writer.record(line)
    counts.update(json.loads(line)["status"] == "ok")


def _on_dask(client, writer, todo, retries, counts):
    from distributed import as_completed

    futures = {}
    for i in todo:
        f = client.submit(
            _run_point,
            writer.task(i),
            key=f"epicycle-{writer.names[i]}",
            pure=False,
            retries=retries,
        )
        futures[f] = i
    try:
        for f in as_completed(futures):
            _record(writer, futures[f], f.result, counts)
    except BaseException:
        client.cancel(list(futures))
        raise


def _on_pool(jobs, writer, todo, counts):
    workers = jobs or os.cpu_count() or 1
    # Threads of this process: a run is simulated by the library without the GIL, so
    # `jobs` threads run `jobs` runs at once. Processes started by `spawn` would import
    # the caller's script again, which without an `if __name__ == "__main__":` guard
    # starts the sweep again inside every worker and breaks the pool.
    with concurrent.futures.ThreadPoolExecutor(max_workers=workers) as pool:
        futures = {pool.submit(_run_point, writer.task(i)): i for i in todo}
        try:
            for f in concurrent.futures.as_completed(futures):
                _record(writer, futures[f], f.result, counts)
        except BaseException:
            for f in futures:
                f.cancel()
            raise

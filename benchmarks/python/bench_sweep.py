"""Scaling of `epicycle.sweep` on this machine: the data set of
docs/examples/fault-dataset.toml (every run of it) on a Dask LocalCluster of 1 and 2
worker processes (one thread each), and on the local process pool.

    python benchmarks/python/bench_sweep.py [--workers 1,2] [--json]

For each: the wall time, the speed-up over one worker, the runs' own simulation time
(their `wall_time_s`, summed) and the per-task overhead: (workers x wall - simulation) /
runs, which holds the scheduling, the worker's start of each task, the writing of the run
directory and the manifest. A projection for 10 000 runs on larger machines follows from
the measured per-run cost (assuming one run per core at a time and the same per-core
speed).
"""

import argparse
import csv
import json
import pathlib
import tempfile
import time

import epicycle

ROOT = pathlib.Path(__file__).resolve().parents[2]
DATASET = ROOT / "docs" / "examples" / "fault-dataset.toml"


def simulated_wall(out):
    with (out / "index.csv").open(newline="") as f:
        return sum(float(r["wall_time_s"]) for r in csv.DictReader(f))


def on_dask(workers, out):
    from distributed import Client, LocalCluster

    with (
        LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
        ) as cluster,
        Client(cluster) as client,
    ):
        client.run(lambda: __import__("epicycle"))  # workers import the package before timing
        t0 = time.perf_counter()
        state = epicycle.sweep(DATASET, out, client=client, formats=["npz"], figures=False)
        return time.perf_counter() - t0, state


def on_pool(workers, out):
    t0 = time.perf_counter()
    state = epicycle.sweep(DATASET, out, jobs=workers, formats=["npz"], figures=False)
    return time.perf_counter() - t0, state


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", default="1,2", help="worker counts, comma-separated")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for engine, run in (("dask", on_dask), ("pool", on_pool)):
            for k in (int(x) for x in a.workers.split(",")):
                out = pathlib.Path(tmp) / f"{engine}-{k}"
                wall, state = run(k, out)
                assert state["ok"] == state["runs"], state
                sim = simulated_wall(out)
                rows.append(
                    {
                        "engine": engine,
                        "workers": k,
                        "runs": state["runs"],
                        "wall_s": wall,
                        "simulation_s": sim,
                        "overhead_per_task_s": (k * wall - sim) / state["runs"],
                    }
                )
    for r in rows:
        one = next(x for x in rows if x["engine"] == r["engine"] and x["workers"] == 1)
        r["speedup"] = one["wall_s"] / r["wall_s"]
    per_run = min(r["simulation_s"] / r["runs"] for r in rows)
    overhead = min(r["overhead_per_task_s"] for r in rows if r["engine"] == "dask")
    projection = {
        f"{cores} cores": 10_000 * (per_run + max(overhead, 0.0)) / cores / 60
        for cores in (2, 64, 4 * 64)
    }
    if a.json:
        print(json.dumps({"rows": rows, "per_run_s": per_run, "minutes_for_10000": projection}))
        return
    print(f"{DATASET.name}: {rows[0]['runs']} runs")
    print(" engine  workers  wall [s]  speed-up  simulation [s]  overhead/task [s]")
    for r in rows:
        print(
            f" {r['engine']:<6} {r['workers']:>8} {r['wall_s']:>9.2f} {r['speedup']:>9.2f}"
            f" {r['simulation_s']:>15.2f} {r['overhead_per_task_s']:>18.3f}"
        )
    print(f"per run: {per_run:.3f} s of simulation; 10 000 runs would take:")
    for k, m in projection.items():
        print(f"  {k:>10}: {m:.1f} min")


if __name__ == "__main__":
    main()

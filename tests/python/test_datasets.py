"""Data sets: sweep on the local pool and on a Dask LocalCluster (a worker killed mid-run),
resuming, shards, and the Dataset loader."""

import json
import os
import signal
import threading

import numpy as np
import pytest

import epicycle

# 2 loads x 2 seeds of 2 s at 600 rpm: each run takes a few tenths of a second, long
# enough to kill a worker in the middle of one.
SERIES = {
    "name": "ds",
    "duration_s": 2.0,
    "speed": {"points": [[0.0, 600.0]]},
    "output": {"from_s": 1.5, "channels": ["i_a", "i_b", "motor_speed_rpm", "torque_e"]},
    "series": {"load_n_m": [6.0, 18.0], "repeats": 2},
}
NAMES = [
    "load-006.0Nm-seed-001",
    "load-006.0Nm-seed-002",
    "load-018.0Nm-seed-001",
    "load-018.0Nm-seed-002",
]


def scenario(**changes):
    return epicycle.Scenario.from_dict({**SERIES, **changes})


def npz_bytes(root):
    return {n: (root / n / "signals.npz").read_bytes() for n in NAMES}


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The series by the library runner (run_series), the reference of the others."""
    out = tmp_path_factory.mktemp("ref") / "ds"
    epicycle.run_series(scenario(), out, jobs=2, formats=["npz"], figures=False)
    return out


def test_a_pool_sweep_equals_the_series_runner_and_resumes(reference, tmp_path):
    out = tmp_path / "ds"
    seen = []
    state = epicycle.sweep(
        scenario(), out, jobs=2, formats=["npz"], figures=False, progress=lambda *a: seen.append(a)
    )
    assert state["ok"] == 4 and state["failed"] == [] and state["missing"] == []
    assert seen[-1] == (4, 0, 0)
    assert npz_bytes(out) == npz_bytes(reference)
    index = (out / "index.csv").read_text().splitlines()
    assert len(index) == 5 and all(",ok," in row for row in index[1:])
    # Again: nothing left to run.
    seen.clear()
    assert epicycle.sweep(scenario(), out, jobs=2, formats=["npz"], figures=False)["ok"] == 4
    # Another definition is refused, and taken with restart.
    with pytest.raises(epicycle.OutputError, match="duration_s"):
        epicycle.sweep(scenario(duration_s=1.8), out, formats=["npz"], figures=False)
    state = epicycle.sweep(
        scenario(duration_s=1.8), out, restart=True, formats=["npz"], figures=False
    )
    assert state["ok"] == 4


def test_shards_of_run_series_make_one_series(reference, tmp_path):
    out = tmp_path / "ds"
    a = epicycle.run_series(scenario(), out, shard="1/2", formats=["npz"], figures=False)
    b = epicycle.run_series(scenario(), out, shard="2/2", formats=["npz"], figures=False)
    assert [r["run"] for r in a["runs"]] == NAMES[0::2]
    assert [r["run"] for r in b["runs"]] == NAMES[1::2]
    assert npz_bytes(out) == npz_bytes(reference)
    listed = [e["run"] for e in json.loads((out / "series.json").read_text())]
    assert listed == NAMES
    with pytest.raises(ValueError, match="shard"):
        epicycle.run_series(scenario(), out, shard="3/2")


def test_a_dask_sweep_survives_a_killed_worker(reference, tmp_path):
    distributed = pytest.importorskip("distributed")
    out = tmp_path / "ds"
    killed = []
    with (
        distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            death_timeout=60,
        ) as cluster,
        distributed.Client(cluster, timeout=60) as client,
    ):
        lock = threading.Lock()

        def kill_a_busy_worker(done, failed, remaining):
            # After the first run: kill a worker that is running a task right now.
            with lock:
                if killed or remaining == 0:
                    return
                busy = [w for w, keys in client.processing().items() if keys]
                if not busy:
                    return
                pid = client.run(os.getpid, workers=busy[:1])[busy[0]]
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)

        state = epicycle.sweep(
            scenario(),
            out,
            client=client,
            formats=["npz"],
            figures=False,
            progress=kill_a_busy_worker,
        )
    assert killed, "no worker was busy to be killed"
    assert state["ok"] == 4 and state["failed"] == [] and state["missing"] == [], state
    assert npz_bytes(out) == npz_bytes(reference)
    lines = [json.loads(x) for x in (out / "manifest-dask.jsonl").read_text().splitlines()]
    assert sorted(x["run"] for x in lines) == NAMES  # each run recorded once
    leftovers = [p.name for p in out.iterdir() if p.name.startswith(".") and "partial" in p.name]
    assert leftovers == []


def test_dataset_windows_and_index(reference):
    ds = epicycle.Dataset(reference)
    assert len(ds) == 4 and ds.labels == ["load_n_m", "seed"]
    X, labels = ds.windows(["i_a", "torque_e"], length=1024, hop=512)
    per_run = 1 + (6401 - 1024) // 512
    assert X.dtype == np.float32 and X.shape == (4 * per_run, 2, 1024)
    labels = labels if isinstance(labels, dict) else {k: labels[k].to_numpy() for k in labels}
    assert list(labels["load_n_m"][:per_run]) == [6.0] * per_run
    assert set(labels["seed"]) == {1, 2}
    # A window is the run's samples, in float32.
    run = epicycle.read(reference / NAMES[0] / "signals.npz")
    np.testing.assert_array_equal(X[1, 0], run["signals"]["i_a"][512:1536].astype(np.float32))
    with pytest.raises(KeyError, match="no channel ring_acc_y"):
        ds.windows(["ring_acc_y"])
    with pytest.raises(FileNotFoundError, match="index.csv"):
        epicycle.Dataset(reference / NAMES[0])


def test_a_sweep_runs_from_a_plain_script_without_a_main_guard(tmp_path):
    """The README's line pasted into a file, no `if __name__ == "__main__":`: the local pool
    starts no interpreter that would run the script again."""
    import subprocess
    import sys

    script = tmp_path / "make_set.py"
    script.write_text(
        "import epicycle\n"
        f"s = epicycle.Scenario.from_dict({SERIES!r})\n"
        "state = epicycle.sweep(s, 'out', jobs=2, formats=['npz'], figures=False)\n"
        "print(state['ok'], len(state['failed']))\n"
    )
    done = subprocess.run(
        [sys.executable, str(script)],
        check=False,
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["4", "0"], done.stdout + done.stderr


def test_a_sweep_whose_runs_all_fail_for_one_cause_raises_it(tmp_path):
    # A sensor whose resonance lies above the solver grid's Nyquist frequency is refused
    # by every run as it starts: one cause, every run failed.
    config = (
        '[[sensors]]\nname = "acc_fast"\nkind = "accelerometer"\nangle_deg = 90.0\n'
        "resonance_hz = 400000.0\n"
    )
    channels = [*SERIES["output"]["channels"], "acc_fast"]
    s = scenario(output={"from_s": 1.5, "channels": channels})
    with pytest.raises(epicycle.SimulationError, match="every run of the sweep"):
        epicycle.sweep(s, tmp_path / "ds", config, jobs=2, formats=["npz"], figures=False)
    # The set has no window, and says why instead of giving an empty array.
    with pytest.raises(ValueError, match="no run of the 4"):
        epicycle.Dataset(tmp_path / "ds").windows(["i_a"], length=256)


def test_windows_longer_than_every_run_raise(reference):
    with pytest.raises(ValueError, match="shorter than one window"):
        epicycle.Dataset(reference).windows(["i_a"], length=10**7)

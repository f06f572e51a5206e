"""run_series through the library runner; Ctrl-C stops runs (leaving nothing) and series
(keeping the runs finished)."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

import epicycle

SERIES = {
    "name": "tiny-series",
    "duration_s": 0.3,
    "speed": {"points": [[0.0, 600.0]]},
    "output": {"channels": ["i_a", "motor_speed_rpm", "torque_e"]},
    "series": {"load_n_m": [6.0, 18.0]},
}


def test_run_series_writes_a_directory_per_run(tmp_path):
    seen = []
    out = tmp_path / "s"
    tiny = epicycle.Scenario.from_dict(SERIES)
    result = epicycle.run_series(tiny, out, jobs=2, figures=False, progress=seen.append)
    assert result["is_series"] and result["dir"] == out
    runs = result["runs"]
    assert [r["run"] for r in runs] == ["load-006.0Nm", "load-018.0Nm"]
    assert seen[-1] == 2.0
    listed = json.loads((out / "series.json").read_text())
    assert [r["load_n_m"] for r in listed] == [6.0, 18.0]
    for r in runs:
        assert (r["dir"] / "signals.npz").is_file()
    t = [r["summary"]["torque_n_m"] for r in runs]
    assert t[1] > t[0]
    # The same series again over its own result is allowed; over a foreign directory not.
    epicycle.run_series(tiny, out, jobs=1, figures=False)
    with pytest.raises(epicycle.OutputError):
        epicycle.run_series(tiny, tmp_path, figures=False)


def _interrupted(tmp_path, call):
    """Run `call` in a child Python, send it SIGINT once the call is under way, and return
    (exit code, seconds from the signal to the exit, stdout)."""
    script = textwrap.dedent(
        f"""
        import sys, time, epicycle
        print("ready", flush=True)
        try:
            {call}
        except KeyboardInterrupt:
            print("interrupted", time.monotonic(), flush=True)
            sys.exit(3)
        print("finished", flush=True)
        """
    )
    p = subprocess.Popen(
        [sys.executable, "-c", script],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert p.stdout.readline().strip() == "ready"
        time.sleep(1.5)  # the model is built and the run is under way
        sent = time.monotonic()
        p.send_signal(signal.SIGINT)
        out, _ = p.communicate(timeout=60)
    finally:
        p.kill()
    lines = out.split()
    latency = float(lines[1]) - sent if lines and lines[0] == "interrupted" else None
    return p.returncode, latency, out


def test_ctrl_c_interrupts_a_simulation(tmp_path):
    code, latency, out = _interrupted(tmp_path, 'epicycle.simulate("steady-1200", duration=600.0)')
    assert code == 3, out
    # Measured latency is in benchmarks/python (well under 0.2 s); here only that the
    # 600 s run did not go on to its end.
    assert latency is not None and latency < 5.0, out


def test_ctrl_c_interrupts_a_series_and_keeps_only_finished_runs(tmp_path):
    long = dict(SERIES, duration_s=60.0)
    call = f'epicycle.run_series(epicycle.Scenario.from_dict({long!r}), "out", jobs=2)'
    code, _, out = _interrupted(tmp_path, call)
    assert code == 3, out
    # The series directory, resumable, with no run finished: no run directory, no
    # temporary directory, no lock.
    assert os.listdir(tmp_path) == ["out"], os.listdir(tmp_path)
    left = sorted(os.listdir(tmp_path / "out"))
    assert left == ["epicycle-series.json", "index.csv", "manifest-1-of-1.jsonl", "series.json"], (
        left
    )
    rows = (tmp_path / "out" / "index.csv").read_text().splitlines()[1:]
    assert [r.split(",")[5] for r in rows] == ["missing", "missing"], rows


def test_a_run_releases_the_gil():
    """Python code runs in another thread while a simulation is under way: the first
    progress call wakes the main thread, which finds the run still going. With the GIL
    held through the run, the main thread could only go on once the run had ended."""
    import threading

    started, done = threading.Event(), threading.Event()

    def work():
        epicycle.simulate(
            "steady-1200", duration=3.0, channels=["i_a"], progress=lambda t: started.set()
        )
        done.set()

    t = threading.Thread(target=work)
    t.start()
    assert started.wait(timeout=60)
    under_way = not done.is_set()
    t.join()
    assert under_way

"""What the Python package costs and gains, measured on this machine.

    python benchmarks/python/bench_python.py [--duration 1.0] [--repeats 5] [--json]

1. Overhead: a run of `steady-1200` through `epicycle.simulate` against the same run by the
   command line (`epicycle simulate ... --format npz --no-figures`, whose `wall_time_s` is
   the simulation, model construction included). Both are measured in a fresh process
   (the model's stiffness memo cold, as for the CLI); the Python figure is the wall time of
   the call, arrays included, after `import numpy` (which a first array would otherwise
   pay for: about 0.1 s). Repeated calls in one process (memo warm) are shown apart.
   Medians of --repeats, interleaved.
2. Threads: two runs on two Python threads against one run: the GIL is released while a
   run goes on, so on two cores the pair should take little more than one.
3. Ctrl-C: the time from SIGINT to KeyboardInterrupt in a child Python running a long
   simulation.

The binary is EPICYCLE_BIN, else target/release/epicycle of this checkout.
"""

import argparse
import json
import os
import pathlib
import signal
import statistics
import subprocess
import sys
import tempfile
import textwrap
import threading
import time

import epicycle

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = pathlib.Path(os.environ.get("EPICYCLE_BIN", ROOT / "target" / "release" / "epicycle"))


def python_run(duration):
    t0 = time.perf_counter()
    run = epicycle.simulate("steady-1200", duration=duration)
    wall = time.perf_counter() - t0
    return wall, run.wall_time_s


def python_cold(duration):
    code = (
        "import time, numpy, epicycle; t = time.perf_counter(); "
        f"epicycle.simulate('steady-1200', duration={duration}); "
        "print(time.perf_counter() - t)"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return float(r.stdout)


def cli_run(duration, out):
    t0 = time.perf_counter()
    r = subprocess.run(
        [str(BIN), "simulate", "steady-1200", "--duration", str(duration), "--out", str(out)]
        + ["--format", "npz", "--no-figures", "--force", "--json"],
        capture_output=True,
        text=True,
        check=True,
    )
    process = time.perf_counter() - t0
    return json.loads(r.stdout)["wall_time_s"], process


def threads(duration, repeats):
    """Medians of one run alone and of two runs on two threads, interleaved."""

    def one():
        epicycle.simulate("steady-1200", duration=duration)

    singles, pairs = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        one()
        singles.append(time.perf_counter() - t0)
        pair = [threading.Thread(target=one) for _ in range(2)]
        t0 = time.perf_counter()
        for t in pair:
            t.start()
        for t in pair:
            t.join()
        pairs.append(time.perf_counter() - t0)
    return statistics.median(singles), statistics.median(pairs)


def ctrl_c_latency():
    script = textwrap.dedent(
        """
        import time, epicycle
        print("ready", flush=True)
        try:
            epicycle.simulate("steady-1200", duration=600.0)
        except KeyboardInterrupt:
            print(time.monotonic(), flush=True)
        """
    )
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "ready"
    time.sleep(1.5)
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=60)
    return float(out.split()[0]) - sent


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=1.0, help="simulated time [s]")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    python_run(0.6)  # warm-up: the stiffness memo and the page cache
    py_cold, py_wall, py_sim, cli_sim, cli_process = [], [], [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(a.repeats):
            py_cold.append(python_cold(a.duration))
            w, s = python_run(a.duration)
            py_wall.append(w)
            py_sim.append(s)
            s, p = cli_run(a.duration, pathlib.Path(tmp) / "run")
            cli_sim.append(s)
            cli_process.append(p)
    single, pair = threads(a.duration, a.repeats)
    latency = [ctrl_c_latency() for _ in range(3)]
    m = statistics.median
    report = {
        "duration_s": a.duration,
        "repeats": a.repeats,
        "python_cold_call_wall_s": m(py_cold),
        "cli_simulation_wall_s": m(cli_sim),
        "cli_process_wall_s": m(cli_process),
        "python_overhead_vs_cli": m(py_cold) / m(cli_sim) - 1.0,
        "python_warm_call_wall_s": m(py_wall),
        "python_warm_simulation_wall_s": m(py_sim),
        "binding_overhead_s": m(py_wall) - m(py_sim),
        "one_run_s": single,
        "two_threads_s": pair,
        "two_threads_over_one": pair / single,
        "ctrl_c_latency_s": latency,
    }
    if a.json:
        print(json.dumps(report, indent=2))
        return
    print(f"steady-1200, {a.duration} s simulated, median of {a.repeats} interleaved runs:")
    r = report
    print(f"  Python simulate(), fresh process   {r['python_cold_call_wall_s']:.3f} s")
    print(f"  CLI simulation (its wall_time_s)   {r['cli_simulation_wall_s']:.3f} s")
    print(f"  Python over CLI: {100 * r['python_overhead_vs_cli']:+.1f} %")
    print(f"  CLI process, npz written           {r['cli_process_wall_s']:.3f} s")
    print(
        f"  Python simulate(), repeated        {r['python_warm_call_wall_s']:.3f} s "
        f"(simulation {r['python_warm_simulation_wall_s']:.3f} s, "
        f"binding {1000 * r['binding_overhead_s']:.1f} ms)"
    )
    print(f"two threads: {pair:.3f} s against {single:.3f} s for one ({pair / single:.2f}x)")
    print("Ctrl-C to KeyboardInterrupt: " + ", ".join(f"{x * 1000:.0f} ms" for x in latency))


if __name__ == "__main__":
    main()

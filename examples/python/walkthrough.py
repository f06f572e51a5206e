"""The Python walk-through of docs/python.md, as one script.

    python examples/python/walkthrough.py [OUT_DIR]

Simulates a healthy drive and one with the lower switch of phase a open, plots their
phase-a current spectra (matplotlib, when installed), computes the current indices and runs
a small load series. Figures and the series go to OUT_DIR (default: runs/python-walkthrough).
"""

import pathlib
import sys

import numpy as np

import epicycle

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "runs/python-walkthrough")
out.mkdir(parents=True, exist_ok=True)

# 1. A healthy and a faulty run: 1200 rpm, 12 N m, the switched inverter; the fault (the
#    lower switch of phase a open) is present from the start, and only the settled last
#    second is recorded.
base = epicycle.Scenario.builtin("steady-1200").to_dict()
base.update(name="healthy", duration_s=1.5, drive="foc-switching")
base["output"] = {"from_s": 0.5, "channels": ["i_a", "i_b", "i_c", "f_supply", "ring_acc_y"]}
healthy = epicycle.simulate(epicycle.Scenario.from_dict(base))
faulty = epicycle.simulate(
    epicycle.Scenario.from_dict(
        dict(base, name="a-lower", faults=[{"time_s": 0.0, "switch": "a-lower"}])
    )
)
print(healthy)
print(faulty)


# 2. Their phase-a current spectra: amplitude spectrum with a Hann window, in dB re 1 A.
def spectrum(run, channel="i_a"):
    x = run[channel]
    w = np.hanning(len(x))
    amplitude = 2 * np.abs(np.fft.rfft(x * w)) / w.sum()
    f = np.fft.rfftfreq(len(x), 1 / run.fs)
    return f, 20 * np.log10(np.maximum(amplitude, 1e-9))


try:
    import matplotlib.pyplot as plt
except ImportError:
    plt = None
if plt is not None:
    fig, ax = plt.subplots(figsize=(8, 4))
    for run, label in ((healthy, "healthy"), (faulty, "a-lower open")):
        f, db = spectrum(run)
        ax.plot(f, db, lw=0.8, label=label)
    fe = healthy.summary["summary"]["supply_hz"]
    for k in range(1, 6):
        ax.axvline(k * fe, color="grey", lw=0.5, ls=":")
    ax.set(xlim=(0, 400), ylim=(-100, 25), xlabel="frequency [Hz]", ylabel="i_a [dB re 1 A]")
    ax.set_title(f"phase-a current, 1200 rpm, 12 N m (dotted: harmonics of f_e = {fe:.2f} Hz)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "current_spectra.png", dpi=120)
    print("figure:", out / "current_spectra.png")

# 3. The current indices and the expected lines: the healthy phase currents are balanced
#    sines (crest factor sqrt 2); the open switch removes half of phase a's wave and adds
#    the harmonics of f_e.
for run, label in ((healthy, "healthy"), (faulty, "a-lower open")):
    fe = run.summary["summary"]["supply_hz"]
    a = epicycle.analyze(run["i_a"], run.fs, rpm=1200, supply_hz=fe, name="i_a", unit="A")
    ix = a["summary"]["indices"]
    found = [m["name"] for m in a["summary"]["kinematics"]["matches"] if m["found"]]
    rms = [float(np.sqrt(np.mean(run[c] ** 2))) for c in ("i_a", "i_b", "i_c")]
    print(
        f"{label:>13}: i_a rms {ix['rms']:.2f} A, crest factor {ix['crest_factor']:.2f}, "
        f"kurtosis {ix['kurtosis']:.2f}, mean {ix['mean']:+.2f} A; "
        f"phase rms {rms[0]:.2f} / {rms[1]:.2f} / {rms[2]:.2f} A"
    )
    print(f"{'':>13}  lines found: {', '.join(found[:8])}")
assert healthy.summary["current_indices"]["crest_factor"] < 1.6
assert faulty.summary["current_indices"]["crest_factor"] > 1.8

# 4. A small series: three loads at 900 rpm, on every core, a run directory each.
series = epicycle.Scenario.from_dict(
    {
        "name": "loads",
        "duration_s": 1.0,
        "speed": {"points": [[0.0, 900.0]]},
        "output": {"from_s": 0.5, "channels": ["i_a", "motor_speed_rpm", "torque_e", "f_supply"]},
        "series": {"load_n_m": [6.0, 12.0, 18.0]},
    }
)
result = epicycle.run_series(series, out / "loads", figures=False, force=True)
for r in result["runs"]:
    s = r["summary"]
    print(
        f"{r['run']}: torque {s['torque_n_m']:.2f} N m, slip {s['slip']:.4f}, "
        f"i_a rms {r['current_indices']['rms']:.2f} A -> {r['dir']}"
    )

"""stiffness, modes, drive and analyze through Python give what the commands print."""

import numpy as np
import pytest

import epicycle


def without_files(summary):
    return {k: v for k, v in summary.items() if k not in ("files", "outputs", "figures")}


def test_stiffness_is_the_command_s(cli_json, tmp_path):
    s = epicycle.stiffness()
    theirs = cli_json("stiffness", "--out", tmp_path / "cli")
    assert without_files(s["summary"]) == without_files(theirs)
    table = s["stiffness"]
    assert s["units"]["stiffness"]["sun_planet_energy_n_per_m"] == "N/m"
    k = table["sun_planet_energy_n_per_m"]
    assert k.dtype == np.float64 and len(k) == len(table["mesh_cycle"])
    assert k.min() > 1e8  # N/m: a steel spur mesh
    # The CSV the command writes holds the same columns.
    header = (tmp_path / "cli" / "stiffness.csv").read_text().splitlines()[0]
    assert all(name in header for name in table)


def test_modes_track_each_frequency_to_its_mode(cli_json, tmp_path):
    m = epicycle.modes(speed_rpm=1200)
    theirs = cli_json("modes", "--speed", "1200", "--out", tmp_path)
    assert without_files(m["summary"]) == without_files(theirs)
    rows = m["summary"]["modes"]
    # Each mode's frequency at speed stays near its value at rest (shape tracking).
    for r in rows:
        if r["frequency_hz"] > 1.0:
            assert abs(r["frequency_at_speed_hz"] / r["frequency_hz"] - 1) < 0.05, r
    campbell = m["campbell"]
    assert campbell["sun_speed_rpm"][0] == 0.0
    assert len(campbell["mode_2_hz"]) == len(campbell["sun_speed_rpm"])


def test_drive_returns_the_signals_and_writes_the_run_directory(tmp_path):
    d = epicycle.drive(duration=0.6, faults=[{"time_s": 0.4, "switch": "a-lower"}])
    healthy = epicycle.drive(duration=0.6)
    assert d["summary"]["faults"] == ["a-lower@0.4"]
    sig = d["signals"]
    assert sig["time_s"][0] == 0.0 and d["units"]["signals"]["i_a"] == "A"
    after = sig["time_s"] > 0.45
    # The lower switch of phase a open: i_a keeps its positive half-wave.
    assert sig["i_a"][after].mean() > 5.0
    assert abs(healthy["signals"]["i_a"][after].mean()) < 1.0
    out = tmp_path / "drive"
    again = epicycle.drive(duration=0.6, faults="a-lower@0.4", out=out, figures=False)
    assert np.array_equal(again["signals"]["i_a"], sig["i_a"])
    back = epicycle.read(out / "signals.npz")
    assert np.array_equal(back["signals"]["i_a"], sig["i_a"])


def test_analyze_is_the_command_s(cli_json, tmp_path):
    run = epicycle.simulate("steady-1200", channels=["i_a", "motor_speed_rpm"])
    run.save(tmp_path / "run", formats=["npz"], figures=False)
    fe = run.summary["summary"]["supply_hz"]
    a = epicycle.analyze(run["i_a"], run.fs, rpm=1200, supply_hz=fe, name="i_a", unit="A")
    theirs = cli_json(
        "analyze",
        tmp_path / "run" / "signals.npz",
        "--channel",
        "i_a",
        "--rpm",
        "1200",
        "--supply",
        repr(fe),
    )
    ours, cli_summary = a["summary"], theirs
    assert ours["indices"] == cli_summary["indices"]
    assert ours["peaks"] == cli_summary["peaks"]
    assert ours["kinematics"]["matches"] == cli_summary["kinematics"]["matches"]
    found = {m["name"] for m in ours["kinematics"]["matches"] if m.get("found")}
    assert "f_e" in found
    spectrum = a["spectrum"]
    k = np.argmax(spectrum["amplitude"])
    assert abs(spectrum["frequency_hz"][k] - fe) < 1.0
    assert a["units"]["spectrum"]["amplitude"] == "A"


def test_analyze_options_and_errors(tmp_path):
    fs = 10_000.0
    t = np.arange(20_000) / fs
    x = np.sin(2 * np.pi * 100 * t) * (1 + 0.5 * np.sin(2 * np.pi * 7 * t))
    a = epicycle.analyze(list(x), fs, envelope=True, stft=True, band=(50, 150), out=tmp_path)
    env = a["envelope"]
    assert abs(env["frequency_hz"][np.argmax(env["amplitude"][1:]) + 1] - 7.0) < 0.6
    st = a["stft"]
    assert st["amplitude"].shape == (len(st["times_s"]), len(st["frequency_hz"]))
    assert any(p.suffix == ".png" for p in tmp_path.iterdir())
    with pytest.raises(ValueError, match="empty"):
        epicycle.analyze([], fs)
    with pytest.raises(ValueError, match="positive"):
        epicycle.analyze(x, -1.0)
    with pytest.raises(ValueError, match="one-dimensional"):
        epicycle.analyze(np.ones((3, 3)), fs)
    with pytest.raises(ValueError, match="not finite"):
        epicycle.analyze(np.array([1.0, np.nan] * 100), fs)
    with pytest.raises(ValueError, match="unknown window"):
        epicycle.analyze(x, fs, window="kaiser")
    with pytest.raises(ValueError, match="signal kind"):
        epicycle.analyze(x, fs, rpm=600, kind="torque")


def test_analyze_kurtogram_of_cwru_130_finds_bpfo(cli_json, measured):
    path = measured / "cwru_130_outer_race_12k.mat"
    d = epicycle.read(path, fs=12_000)
    rpm = d["scalars"]["X130RPM"]
    x = d["signals"]["X130_DE_time"]
    a = epicycle.analyze(x, d["fs"], kurtogram=True, bearing="skf-6205", rpm=rpm)
    k = a["summary"]["kurtogram"]
    b = k["bearing"]
    bpfo = b["frequencies"]["bpfo_hz"]
    assert abs(bpfo - 107.30) < 0.01
    assert abs(k["envelope_peaks"][0]["freq_hz"] / bpfo - 1) < 0.015
    assert b["strongest"] == "BPFO"
    # the same band and lines as the command (which takes the rpm from the file)
    theirs = cli_json(
        "analyze",
        path,
        "--fs",
        "12000",
        "--channel",
        "X130_DE_time",
        "--kurtogram",
        "--bearing",
        "skf-6205",
    )["kurtogram"]
    assert k["best"] == theirs["best"]
    assert k["envelope_peaks"] == theirs["envelope_peaks"]
    assert b["lines"] == theirs["bearing"]["lines"]
    # the map: one row per level, its best cell the summary's best band
    m = a["kurtogram"]
    assert m["kurtosis"].shape == (len(m["level"]), len(m["frequency_hz"]))
    r, c = np.unravel_index(np.nanargmax(m["kurtosis"]), m["kurtosis"].shape)
    assert m["level"][r] == k["best"]["level"]
    assert k["best"]["lo_hz"] <= m["frequency_hz"][c] <= k["best"]["hi_hz"]
    env = a["kurtogram_envelope"]
    assert a["units"]["kurtogram_envelope"]["frequency_hz"] == "Hz"
    assert len(env["amplitude"]) == len(env["frequency_hz"])
    # a geometry as a dict gives the same lines
    g = epicycle.analyze(
        x,
        d["fs"],
        kurtogram=True,
        rpm=rpm,
        bearing={"elements": 9, "ball_diameter_mm": 7.94, "pitch_diameter_mm": 39.04},
    )
    assert g["summary"]["kurtogram"]["bearing"]["frequencies"] == pytest.approx(b["frequencies"])


def test_analyze_tsa_of_a_synthetic_shaft():
    # 25 Hz +- 2 Hz shaft, a 17-per-rev component of amplitude 1, a 3 Hz tone of 0.5
    # that is not shaft-locked, a once-per-rev tacho
    fs = 10_000.0
    t = np.arange(20_000) / fs
    rev = 25 * t + 2 * (1 - np.cos(np.pi * t)) / np.pi
    x = np.sin(2 * np.pi * 17 * rev) + 0.5 * np.sin(2 * np.pi * 3 * t)
    tacho = np.where(rev % 1 < 0.1, 5.0, 0.0)
    speed = 60 * (25 + 2 * np.sin(np.pi * t))
    for shaft in ({"tacho": tacho}, {"speed": speed}):
        a = epicycle.analyze(
            x, fs, indicators=True, order=True, cepstrum=True, shaft_teeth=17, **shaft
        )
        s = a["summary"]
        assert 48 <= s["tsa"]["revolutions"] <= 50
        avg = a["tsa"]["average"]
        assert len(avg) == s["tsa"]["samples_per_rev"]
        # the average is the 17th order alone: amplitude 1, the tone gone
        ref = np.sin(2 * np.pi * 17 * a["tsa"]["angle_rev"])
        assert np.max(np.abs(avg - ref)) < 0.1
        assert a["units"]["tsa"]["angle_rev"] == "rev"
        for k in ("fm0", "fm4", "na4", "m6a", "energy_ratio", "residual_kurtosis"):
            assert np.isfinite(s["indicators"][k])
        assert abs(s["order"]["peaks"][0]["order"] - 17) < 0.05
        om = a["order_map"]
        assert om["amplitude"].shape == (len(om["speed_rpm"]), len(om["order"]))
        assert len(a["cepstrum"]["quefrency_s"]) == len(a["cepstrum"]["real"])
    with pytest.raises(ValueError, match="shaft speed"):
        epicycle.analyze(x, fs, tsa=True)
    with pytest.raises(ValueError, match="as many samples"):
        epicycle.analyze(x, fs, tsa=True, tacho=tacho[:100])
    with pytest.raises(ValueError, match="pulses"):
        epicycle.analyze(x, fs, tsa=True, tacho=np.ones_like(x))
    with pytest.raises(ValueError, match="kurtogram_levels"):
        epicycle.analyze(x, fs, kurtogram=True, levels=30)
    with pytest.raises(ValueError, match="unknown bearing"):
        epicycle.analyze(x, fs, kurtogram=True, bearing="ball")


def test_analyze_planetary_tsa_and_baseline():
    # the default gear set (17/34/88, 3 planets) at a sun speed of 1200 rpm: the ring mesh
    # tone at the mesh frequency plus noise
    fs = 12_800.0
    t = np.arange(int(fs * 2.5)) / fs
    carrier = 20 * 17 / 105 * t
    rng = np.random.default_rng(1)
    x = np.sin(2 * np.pi * 88 * carrier) + 0.1 * rng.standard_normal(len(t))
    a = epicycle.analyze(x, fs, rpm=1200, tsa="planetary", indicators=True)
    p = a["summary"]["planetary_tsa"]
    assert "tsa" not in a["summary"]
    assert [v["name"] for v in p["averages"]] == ["sun", "planet 1", "planet 2", "planet 3"]
    assert p["window_teeth"] == pytest.approx(88 / 3)
    assert len(a["planetary_tsa_sun"]["sun"]) == 17 * 16
    assert len(a["planetary_tsa_planets"]["planet_3"]) == 34 * 16
    # the record as its own baseline: the plain NA4
    own = epicycle.analyze(x, fs, rpm=1200, tsa="planetary", indicators=True, baseline=x)
    for u, v in zip(p["averages"], own["summary"]["planetary_tsa"]["averages"]):
        assert v["indicators"]["na4"] == pytest.approx(u["indicators"]["na4"], rel=1e-12)
    # the shaft TSA: a strike once per sun revolution, over the clean record's baseline,
    # gives more than over its own variance
    y = x.copy()
    y[::640] += 5.0
    na4 = epicycle.analyze(y, fs, rpm=1200, indicators=True)["summary"]["indicators"]["na4"]
    based = epicycle.analyze(y, fs, rpm=1200, indicators=True, baseline=x)["summary"]
    assert based["indicators"]["na4"] > na4
    assert "baseline record" in based["indicators"]["baseline"]
    with pytest.raises(ValueError, match="planetary"):
        epicycle.analyze(x, fs, rpm=1200, tsa="ring")
    with pytest.raises(ValueError, match="its own shaft speed"):
        epicycle.analyze(x, fs, speed=np.full_like(x, 1200.0), indicators=True, baseline=x)


def test_study_errors():
    with pytest.raises(ValueError, match="unknown supply `dc`"):
        epicycle.drive(supply="dc")
    with pytest.raises(ValueError, match="speed_rpm = -5"):
        epicycle.modes(speed_rpm=-5)
    with pytest.raises(ValueError, match="not a switch"):
        epicycle.drive(faults=[{"time_s": 0.1, "switch": "z-up"}])
    with pytest.raises(epicycle.ConfigError) as e:
        epicycle.drive(epicycle.Config().with_values({"drive.pwm_frequency_hz": 1.0}))
    assert e.value.path and e.value.path.startswith("drive.")

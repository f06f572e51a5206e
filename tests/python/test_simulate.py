"""simulate, Run and save against the command line: the same scenario gives the same
numbers and the same files."""

import json

import numpy as np
import pytest

import epicycle

# Short enough for CI, long enough to record (steady-1200 records from 0.5 s).
DURATION = 0.6


@pytest.fixture(scope="module")
def run():
    return epicycle.simulate("steady-1200", duration=DURATION)


@pytest.fixture(scope="module")
def cli_dir(cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "steady"
    r = cli("simulate", "steady-1200", "--duration", DURATION, "--out", out, "--no-figures")
    assert r.returncode == 0, r.stderr
    return out


def test_arrays_are_byte_identical_to_the_cli_npz(run, cli_dir):
    d = np.load(cli_dir / "signals.npz")
    names = [str(n) for n in d["channels"]]
    assert names[0] == "time_s"
    assert set(names[1:]) == set(run.signals)
    for name in names[1:]:
        a = run[name]
        assert a.dtype == np.float64
        assert a.tobytes() == d[name].tobytes(), name
    assert run.time.tobytes() == d["time_s"].tobytes()
    assert float(d["fs_hz"]) == run.fs == 12800.0
    assert dict(zip(names, (str(u) for u in d["units"])))["i_a"] == run.units["i_a"] == "A"


def test_save_writes_the_files_the_cli_writes(run, cli_dir, tmp_path):
    report = run.save(tmp_path / "py", figures=False)
    for name in ("signals.csv", "signals.npz", "signals.mat"):
        assert (tmp_path / "py" / name).read_bytes() == (cli_dir / name).read_bytes(), name
    assert sorted(report["files"]) == sorted(p.name for p in cli_dir.iterdir())
    ours = json.loads((tmp_path / "py" / "run.json").read_text())
    theirs = json.loads((cli_dir / "run.json").read_text())
    # Only the wall times differ between two runs.
    for key in ("scenario", "parameters", "channels", "summary", "samples", "start_s"):
        assert ours[key] == theirs[key], key
    # A second save over the first replaces it (an earlier epicycle result); a foreign
    # directory is refused unless forced.
    run.save(tmp_path / "py", formats=["npz"], figures=False)
    assert not (tmp_path / "py" / "signals.csv").exists()
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine")
    with pytest.raises(epicycle.OutputError, match="nothing was written"):
        run.save(foreign)
    assert (foreign / "notes.txt").read_text() == "mine"


def test_summary_matches_run_json(run, cli_dir):
    s = run.summary
    theirs = json.loads((cli_dir / "run.json").read_text())
    assert s["summary"] == theirs["summary"]
    assert s["warnings"] == theirs["warnings"]
    assert abs(s["summary"]["motor_speed_rpm"] - 1200.0) < 1.0
    assert s["current_indices"]["rms"] > 0


def test_run_is_a_read_only_mapping_of_channels(run):
    assert "i_a" in run and "nope" not in run
    assert len(run) == len(run.signals) == len(run.units)
    assert len(run.time) == len(run["i_a"])
    assert run.time[0] == pytest.approx(0.5)
    with pytest.raises(ValueError):
        run["i_a"][0] = 0.0
    with pytest.raises(KeyError, match="no channel `nope`.*i_a"):
        run["nope"]
    assert {c["name"] for c in run.channels} == set(run.signals)
    assert run.solver["mechanical_steps"] > 0
    assert run.real_time_factor > 0
    assert run.scenario.name == "steady-1200" and run.config.source == "<built-in defaults>"


def test_channels_duration_and_progress(tmp_path):
    seen = []
    run = epicycle.simulate(
        "steady-600",
        duration=0.55,
        channels=["i_a", "motor_speed_rpm"],
        progress=seen.append,
    )
    # A chosen list records what it names, no sensor it leaves out.
    assert list(run.signals) == ["i_a", "motor_speed_rpm"]
    assert seen == sorted(seen) and seen[-1] == pytest.approx(0.55, abs=0.01)


def test_config_values_change_the_run():
    base = epicycle.Config()
    stiff = base.with_values({"load.inertia_kg_m2": 0.5})
    assert stiff["load.inertia_kg_m2"] == 0.5 and base["load.inertia_kg_m2"] != 0.5
    kw = {"duration": 0.3, "record_from": 0.0, "channels": ["carrier_speed_rpm"]}
    a = epicycle.simulate("steady-600", base, **kw)
    b = epicycle.simulate("steady-600", stiff, **kw)
    assert not np.array_equal(a["carrier_speed_rpm"], b["carrier_speed_rpm"])


def test_to_pandas():
    pd = pytest.importorskip("pandas")
    run = epicycle.simulate("steady-600", duration=0.2, record_from=0.0, channels=["i_a", "i_b"])
    df = run.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == ["i_a", "i_b"] and df.index.name == "time_s"
    assert np.array_equal(df["i_a"].to_numpy(), run["i_a"])


def test_scenarios_and_templates(tmp_path):
    names = [s["name"] for s in epicycle.scenarios()]
    assert "steady-1200" in names and "load-series" in names
    sc = epicycle.Scenario.builtin("steady-1200")
    again = epicycle.Scenario.from_toml(sc.to_toml())
    assert again.to_dict() == sc.to_dict()
    f = tmp_path / "mine.toml"
    f.write_text(sc.to_toml())
    assert epicycle.Scenario.from_toml(f).name == "steady-1200"
    assert epicycle.Scenario.load(str(f)).duration == sc.duration
    d = epicycle.Scenario.from_dict(
        {"name": "ramp", "duration_s": 0.3, "speed": {"points": [[0.0, 0.0], [0.3, 300.0]]}}
    )
    assert d.name == "ramp" and d.runs == ["ramp"] and not d.is_series
    series = epicycle.Scenario.builtin("load-series")
    assert series.is_series and len(series.runs) == 5
    assert sc.replace(duration=1.0).duration == 1.0 and sc.duration != 1.0
    assert {c["name"] for c in epicycle.channels(4)} >= {"i_a", "sun_mesh_force_4"}
    cfg = epicycle.Config.from_toml(
        '[[sensors]]\nname = "acc_top"\nkind = "accelerometer"\nangle_deg = 90.0\n'
        '[[sensors]]\nname = "i_sense"\nkind = "current"\nphase = "b"\nbandwidth_hz = 20e3\n'
        '[[sensors]]\nname = "t_in"\nkind = "torque"\nshaft = "motor-sun"\n'
    )
    listed = {c["name"]: c for c in epicycle.channels(config=cfg)}
    assert "enc_motor" in {c["name"] for c in epicycle.channels()}
    assert listed["acc_top"]["unit"] == "mV" and "sun_mesh_force_3" in listed
    assert listed["i_sense"]["unit"] == "A" and "phase b" in listed["i_sense"]["description"]
    assert listed["t_in"]["unit"] == "N m"


def test_params_are_the_default_tree_with_units_in_the_keys():
    p = epicycle.params()
    assert p["gear"]["sun"]["teeth"] == epicycle.Config()["gear.sun.teeth"]
    assert "face_width_mm" in p["gear"]["sun"]
    assert epicycle.Config.from_toml(epicycle.Config().to_toml()).to_dict() == p


def test_the_type_stubs_cover_the_module():
    import ast
    import pathlib

    from epicycle import _epicycle

    stub = pathlib.Path(epicycle.__file__).with_name("_epicycle.pyi")
    tree = ast.parse(stub.read_text())
    stubbed = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))} | {
        t.id for n in tree.body if isinstance(n, ast.AnnAssign) for t in [n.target]
    }
    public = {n for n in dir(_epicycle) if not n.startswith("_")} | {"__version__"}
    assert public <= stubbed | {"Array", "PathLike", "Progress"}, public - stubbed
    for cls in ("Config", "Scenario", "Run"):
        node = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == cls)
        methods = {m.name for m in node.body if isinstance(m, ast.FunctionDef)}
        actual = {m for m in dir(getattr(_epicycle, cls)) if not m.startswith("_")}
        assert actual <= methods, (cls, actual - methods)
    assert (stub.parent / "py.typed").is_file()


def test_acquisition_groups_noise_and_adc(tmp_path):
    cfg = epicycle.Config.from_toml(
        """
[[acquisition]]
name = "slow"
rate_hz = 6400

[[sensors]]
name = "acc"
kind = "accelerometer"
angle_deg = 90.0
noise_rms = 0.5
adc_range = 100.0
adc_bits = 12

[[sensors]]
name = "enc"
kind = "encoder"
group = "slow"
"""
    )
    kw = {"duration": 0.2, "record_from": 0.0}
    run = epicycle.simulate("steady-1200", cfg, **kw)
    slow = run.groups["slow"]
    assert slow["fs"] == 6400.0 and "enc" not in run
    assert len(slow["time"]) == len(slow["signals"]["enc"]) == (len(run.time) + 1) // 2
    (acquired,) = run.acquisition
    step = 200.0 / 2**12
    assert acquired["sensor"] == "acc" and acquired["adc"]["step"] == step
    assert acquired["adc"]["clipped_samples"] == 0
    codes = run["acc"] / step
    np.testing.assert_array_equal(codes, np.round(codes))
    # The same run again is the same to the bit; the files carry the group apart.
    np.testing.assert_array_equal(epicycle.simulate("steady-1200", cfg, **kw)["acc"], run["acc"])
    # Another noise seed: other noise over the same run (the model's channels identical).
    other = epicycle.simulate(
        epicycle.Scenario.builtin("steady-1200").replace(noise_seed=9), cfg, **kw
    )
    assert not np.array_equal(other["acc"], run["acc"])
    np.testing.assert_array_equal(other["ring_acc_y"], run["ring_acc_y"])
    run.save(tmp_path / "r", formats=["npz"], figures=False)
    d = np.load(tmp_path / "r" / "signals-slow.npz")
    np.testing.assert_array_equal(d["enc"], slow["signals"]["enc"])
    meta = json.loads((tmp_path / "r" / "run.json").read_text())
    assert meta["groups"][0]["files"] == ["signals-slow.npz"]
    assert meta["acquisition"][0]["noise_rms"] == 0.5


def test_one_channel_by_name_a_mistyped_one_and_a_late_record_from():
    one = epicycle.simulate("steady-600", duration=0.05, channels="i_a", record_from=0.0)
    assert list(one.signals) == ["i_a"]
    with pytest.raises(epicycle.ConfigError, match="did you mean `motor_speed_rpm`"):
        epicycle.simulate("steady-600", duration=0.05, channels=["motor_sped_rpm"], record_from=0)
    # steady-600 records from 0.5 s: a shorter run names the argument that moves it.
    with pytest.raises(epicycle.ConfigError, match="record_from"):
        epicycle.simulate("steady-600", duration=0.3)

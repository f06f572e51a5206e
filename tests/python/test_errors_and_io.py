"""Errors are Python exceptions with the command line's messages; the readers read what the
writers write and the measured rig files."""

import numpy as np
import pytest

import epicycle


def test_config_error_names_the_key_the_rule_and_the_fix():
    with pytest.raises(epicycle.ConfigError) as e:
        epicycle.Config.from_toml("[gear.sun]\nface_width_mm = -3\n")
    assert isinstance(e.value, ValueError)
    assert e.value.path == "gear.sun.face_width_mm"
    text = str(e.value)
    assert "face_width_mm = -3" in text  # the line of the file
    assert "greater than zero" in e.value.help and e.value.help in text


def test_a_misspelt_key_names_the_nearest_one():
    with pytest.raises(epicycle.ConfigError) as e:
        epicycle.Config().with_values({"mesh_error.planet_runot_um": 1.0})
    assert e.value.path == "mesh_error.planet_runot_um"
    assert "mesh_error.planet_runout_um" in e.value.help
    with pytest.raises(epicycle.ConfigError, match=r"unknown key `teth` in \[gear.sun\]") as e:
        epicycle.Config.from_toml("[gear.sun]\nteth = 19\n")
    assert e.value.path == "gear.sun.teth" and "did you mean `teeth`?" in e.value.help


def test_geometry_rules_are_checked_when_a_config_is_made():
    # 23 sun teeth break the coaxial condition with the default planets and ring.
    with pytest.raises(epicycle.ConfigError) as e:
        epicycle.Config().with_values({"gear.sun.teeth": 23})
    assert e.value.path == "gear.working_center_distance_mm"
    assert "centre distance" in str(e.value) and e.value.help in str(e.value)


def test_bad_arguments_raise_value_and_type_errors(tmp_path):
    with pytest.raises(epicycle.ConfigError, match="duration"):
        epicycle.simulate("steady-1200", duration=-1.0)
    # A name shaped like a sensor's is checked against the parameters' sensors by the run;
    # one that no sensor may take, by the scenario's own check.
    with pytest.raises(epicycle.ConfigError, match="unknown channel `i_x`.*acc_top, enc_motor"):
        epicycle.simulate("steady-1200", duration=0.6, channels=["i_x"])
    with pytest.raises(epicycle.ConfigError, match="unknown channel `i-x`"):
        epicycle.simulate("steady-1200", duration=0.6, channels=["i-x"])
    with pytest.raises(ValueError, match="(?s)neither a built-in scenario nor a file.*steady-1200"):
        epicycle.simulate("steady-12000")
    with pytest.raises(ValueError, match="run_series"):
        epicycle.simulate("load-series")
    with pytest.raises(TypeError):
        epicycle.simulate("steady-1200", channels=7)
    with pytest.raises(TypeError, match="a number is needed"):
        epicycle.Config().with_values({"gear.sun.teeth": "19"})
    with pytest.raises(ValueError, match="unknown format"):
        epicycle.run_series("steady-600", tmp_path / "x", formats=["xlsx"])
    with pytest.raises(ValueError, match="the recordings would take"):
        epicycle.simulate("steady-600", duration=0.6, max_memory=1000)
    with pytest.raises(TypeError):
        epicycle.simulate("steady-600", progress="yes")


def test_a_diverging_run_raises_simulation_error():
    sc = epicycle.Scenario.builtin("steady-600").replace(duration=0.2, record_from=0.0)
    d = sc.to_dict()
    d["load"] = {"torque": {"points": [[0.0, 1e12]]}}
    with pytest.raises(epicycle.SimulationError, match="diverged"):
        epicycle.simulate(epicycle.Scenario.from_dict(d))


def test_read_round_trips_the_written_formats(tmp_path):
    run = epicycle.simulate(
        "steady-600", duration=0.3, record_from=0.1, channels=["i_a", "ring_acc_y"]
    )
    run.save(tmp_path / "r", figures=False)
    for name in ("signals.csv", "signals.npz", "signals.mat"):
        d = epicycle.read(tmp_path / "r" / name)
        assert d["fs"] == pytest.approx(run.fs)
        assert d["units"]["i_a"] == "A"
        # The CSV holds fixed decimals; the binary formats the exact values.
        tol = 1e-5 if name.endswith("csv") else 0.0
        np.testing.assert_allclose(d["signals"]["i_a"], run["i_a"], rtol=0, atol=tol)
    one = epicycle.read(tmp_path / "r" / "signals.npz", "ring_acc_y")
    assert list(one["signals"]) == ["ring_acc_y"]
    with pytest.raises(KeyError, match="no channel `nope`"):
        epicycle.read(tmp_path / "r" / "signals.npz", "nope")


def test_read_measured_rig_files(measured):
    cwru = epicycle.read(measured / "cwru_130_outer_race_12k.mat", fs=12000.0)
    de = [k for k in cwru["signals"] if k.endswith("DE_time")]
    assert de and len(cwru["signals"][de[0]]) > 100_000
    assert cwru["scalars"]["X130RPM"] == pytest.approx(1797, abs=1)
    uff = epicycle.read(measured / "uff58_ascii_65536hz.uff")
    assert uff["fs"] == pytest.approx(65536.0)
    assert all(np.isfinite(v).all() for v in uff["signals"].values())


def test_read_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        epicycle.read(tmp_path / "absent.csv")
    bad = tmp_path / "bad.xyz"
    bad.write_text("1,2\n")
    with pytest.raises(epicycle.ReadError, match="unknown extension"):
        epicycle.read(bad)
    with pytest.raises(ValueError, match="sampling rate"):
        epicycle.read(bad, fs=-1.0)
    garbage = tmp_path / "garbage.npz"
    garbage.write_bytes(b"not a zip")
    with pytest.raises(epicycle.ReadError):
        epicycle.read(garbage)

"""Bad input raises ValueError with the command line's message; nothing panics."""

import pytest

import hpea
from conftest import run_cli


def cli_error(*args):
    status, out, err = run_cli(*args, check=False)
    assert status == 2 and out == ""
    assert err.startswith("error: ")
    return err[len("error: "):].rstrip("\n")


def test_out_of_range_speed_has_the_cli_message():
    with pytest.raises(ValueError) as e:
        hpea.impact(speed_m_per_s=-1.0)
    assert str(e.value) == cli_error("impact", "--speed", "-1", "--format", "json")
    assert "simulation.speed_m_per_s" in str(e.value)


def test_non_finite_input_is_refused():
    with pytest.raises(ValueError, match="simulation.dt_s"):
        hpea.impact(simulation={"dt_s": float("nan")})


def test_unknown_scenario_field_is_rejected_in_a_dict():
    with pytest.raises(ValueError, match="unknown field `speed`"):
        hpea.impact(scenario={"simulation": {"speed": 0.3}})
    with pytest.raises(ValueError, match="unknown field `simulatoin`"):
        hpea.impact(simulatoin={"speed_m_per_s": 0.3})


def test_unknown_field_message_matches_the_file(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text("[simulation]\nspeed = 0.3\n")
    with pytest.raises(ValueError) as e:
        hpea.impact(scenario=f)
    assert str(e.value) == cli_error("impact", f)


def test_bad_names():
    with pytest.raises(ValueError, match="actuator"):
        hpea.impact(actuator="steam")
    with pytest.raises(ValueError, match="model"):
        hpea.impact(model="quantum")
    with pytest.raises(ValueError, match="body_region"):
        hpea.max_speed("electric", "elbow")
    with pytest.raises(ValueError, match="body_regions"):
        hpea.sweep(body_regions=["elbow"])
    with pytest.raises(ValueError, match="scenario"):
        hpea.impact(scenario=42)
    with pytest.raises(ValueError, match="scenario"):
        hpea.impact(scenario="/nonexistent/scenario.toml")


def test_sweep_axes_and_shards(tmp_path):
    # a value listed twice: the message of the same axis in a scenario's [sweep] section
    f = tmp_path / "dup.toml"
    f.write_text("[sweep]\nspeeds_m_per_s = [0.1, 0.2, 0.1]\n")
    with pytest.raises(ValueError) as e:
        hpea.sweep(speeds_m_per_s=[0.1, 0.2, 0.1])
    assert str(e.value) == cli_error("sweep", f, "--out", tmp_path / "never-written")
    assert "speeds" in str(e.value) and "0.1" in str(e.value)
    assert not (tmp_path / "never-written").exists()
    with pytest.raises(ValueError, match="shard"):
        hpea.sweep(shard=(0, 3))
    with pytest.raises(ValueError, match="shard"):
        hpea.sweep(shard="4/3")
    with pytest.raises(ValueError, match="threads"):
        hpea.sweep(threads=0)
    with pytest.raises(ValueError, match="speeds_m_per_s"):
        hpea.sweep(speeds_m_per_s="fast")


def test_simulation_error_is_a_runtime_error():
    assert issubclass(hpea.SimulationError, RuntimeError)
    assert not issubclass(hpea.SimulationError, ValueError)

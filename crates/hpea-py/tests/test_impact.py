"""hpea.impact against `hpea impact --format json`: the same keys and numbers."""

import json
import math

import numpy as np
import pytest

import hpea
from conftest import cli_json


def test_fig7_peaks_equal_the_cli_json_exactly(cli):
    py = hpea.impact(actuator="all")
    ref = cli_json("impact", "--actuator", "all", "--format", "json")
    assert isinstance(py, list) and len(py) == 3
    assert py == ref
    # and the Fig. 7 numbers are the paper's: electric 63.12 N observed until settled, the
    # 0.1 s window peaks beside it
    electric = py[0]
    assert electric["actuator"] == "electric"
    assert round(electric["peak_force_n"], 2) == 63.12
    assert [round(r["window"]["peak_force_n"], 1) for r in py] == [63.1, 36.7, 31.6]


def test_default_call_is_the_electric_paper_impact(cli):
    d = hpea.impact()
    assert isinstance(d, dict)
    assert d == cli_json("impact", "--actuator", "electric", "--format", "json")[0]
    assert d["iso15066"]["verdict"] == "PASS"
    assert list(d) == list(cli_json("impact", "--actuator", "electric", "--format", "json")[0])


def test_speed_distance_and_overrides_match_the_cli_flags(cli):
    py = hpea.impact(
        actuator="hybrid",
        speed_m_per_s=0.4,
        contact_distance_m=0.5,
        payload={"mass_kg": 1.0, "distance_m": 0.5},
        contact_surface={"radius_m": 0.04},
    )
    ref = cli_json(
        "impact", "--actuator", "hybrid", "--speed", "0.4", "--contact-distance", "0.5",
        "--payload-kg", "1", "--payload-distance", "0.5", "--contact-radius-m", "0.04",
        "--format", "json",
    )[0]
    assert py == ref
    assert py["iso15066"]["pressure_checked"] is True


def test_scenario_as_path_and_as_dict(cli, repo, tmp_path):
    path = repo / "scenarios" / "two-link-payload.toml"
    ref = cli_json("impact", path, "--actuator", "electric", "--format", "json")[0]
    assert hpea.impact(scenario=path) == ref
    assert hpea.impact(scenario=str(path)) == ref


def test_dict_scenario_equals_the_same_file(cli, tmp_path):
    text = '[scenario]\nname = "dict-test"\n[simulation]\nspeed_m_per_s = 0.35\n[check]\nbody_region = "chest"\n'
    f = tmp_path / "s.toml"
    f.write_text(text)
    ref = cli_json("impact", f, "--actuator", "electric", "--format", "json")[0]
    d = {"scenario": {"name": "dict-test"}, "simulation": {"speed_m_per_s": 0.35},
         "check": {"body_region": "chest"}}
    assert hpea.impact(scenario=d) == ref
    # overrides merge into a dict scenario and into a file alike
    assert hpea.impact(scenario=f, check={"body_region": "chest"}) == ref
    assert hpea.impact(scenario={"scenario": {"name": "dict-test"}},
                       simulation={"speed_m_per_s": 0.35}, check={"body_region": "chest"}) == ref


def test_trace_arrays_dtype_and_shape():
    d = hpea.impact(actuator="pneumatic", trace=True)
    t = d["trace"]
    names = ["time_s", "desired_position_m", "arm_position_m", "arm_velocity_m_per_s",
             "piston_position_m", "impact_force_n", "actuator_force_n", "motor_force_n",
             "friction_force_n"]
    assert list(t) == names
    n = len(t["time_s"])
    assert 1000 < n <= 20_001
    for k in names:
        assert isinstance(t[k], np.ndarray), k
        assert t[k].dtype == np.float64, k
        assert t[k].shape == (n,), k
    assert np.all(np.diff(t["time_s"]) > 0)
    # the trace keeps the peak the summary reports
    assert t["impact_force_n"].max() == d["peak_force_n"]
    # electric has no piston: an empty array
    e = hpea.impact(trace=True)["trace"]
    assert e["piston_position_m"].shape == (0,)
    # a trace does not change the result
    plain = hpea.impact(actuator="pneumatic")
    assert {k: v for k, v in d.items() if k != "trace"} == plain


def test_max_speed_equals_the_cli(cli):
    py = hpea.max_speed("electric", "chest")
    ref = cli_json("max-speed", "--actuator", "electric", "--body-region", "chest", "--format", "json")
    assert py == ref
    assert 0.0 < py["max_speed_m_per_s"] < 2.0


def test_validate_lists_every_case():
    cases = hpea.validate()
    assert isinstance(cases, list) and len(cases) > 50
    assert all({"id", "status"} <= set(c) for c in cases)
    failed = [c["id"] for c in cases if c["status"] == "FAIL"]
    assert failed == []


def test_report_writes_the_files_and_returns_report_json(tmp_path):
    small = {
        "scenario": {"actuators": ["electric"]},
        "sweep": {"speeds_m_per_s": [0.2, 0.3], "contact_distances_m": [0.7]},
    }
    out = tmp_path / "report"
    r = hpea.report(small, out)
    assert (out / "index.html").is_file()
    on_disk = json.loads((out / "report.json").read_text())
    assert r == on_disk
    assert r["operating_point_verdict"] in {"PASS", "INCONCLUSIVE", "FAIL", "NOT-PERMISSIBLE", "ERROR"}

"""hpea.Robot: the URDF arms of issue 10 from Python, equal to ``hpea robot`` exactly."""

import json

import numpy as np
import pytest

import hpea
from conftest import REPO, run_cli

UR5E = REPO / "robots" / "ur5e.urdf"
PAPER = REPO / "robots" / "hpea-paper-arm.urdf"


def test_reflected_mass_equals_the_cli_json():
    q = [0.1, -1.2, 1.0, -0.5, 1.4, 0.3]
    r = hpea.Robot.from_urdf(UR5E)
    assert r.dof == 6 and len(r.free_joints) == 6
    got = r.reflected_mass(q, "tool0", [0.0, 0.0, 0.05], [1.0, 0.0, 0.0])
    _, out, _ = run_cli(
        "robot", "reflected-mass", UR5E, "--q", ",".join(map(str, q)), "--link", "tool0",
        "--point", "0,0,0.05", "--direction", "1,0,0", "--format", "json",
    )
    cli = json.loads(out)
    assert got["reflected_mass_kg"] == cli["reflected_mass_kg"]
    assert got["point_base_m"].tolist() == cli["point_base_m"]
    assert got["mass_matrix"].shape == (6, 6) and got["mass_matrix"].dtype == np.float64
    assert got["mass_matrix"].tolist() == cli["mass_matrix"]
    assert np.array_equal(r.mass_matrix(q), got["mass_matrix"])


def test_a_payload_equals_the_cli_and_never_lowers_the_mass():
    q = [0.0, -1.0, 1.2, 0.0, 0.5, 0.0]
    r = hpea.Robot.from_urdf(UR5E)
    bare = r.reflected_mass(q, "tool0", [0, 0, 0], [0, 0, 1])["reflected_mass_kg"]
    loaded = r.reflected_mass(
        q, "tool0", [0, 0, 0], [0, 0, 1], payload_kg=2.0, payload_link="tool0",
        payload_com=[0, 0, 0.05],
    )["reflected_mass_kg"]
    _, out, _ = run_cli(
        "robot", "reflected-mass", UR5E, "--q", ",".join(map(str, q)), "--link", "tool0",
        "--point", "0,0,0", "--direction", "0,0,1", "--payload-kg", "2",
        "--payload-link", "tool0", "--payload-com", "0,0,0.05", "--format", "json",
    )
    assert loaded == json.loads(out)["reflected_mass_kg"]
    assert loaded > bare


def test_bad_input_is_a_value_error_naming_the_field():
    r = hpea.Robot.from_urdf(UR5E)
    with pytest.raises(ValueError, match="direction"):
        r.reflected_mass([0.0] * 6, "tool0", [0, 0, 0], [0, 0, 0])
    with pytest.raises(ValueError, match="point"):
        r.reflected_mass([0.0] * 6, "tool0", [0, 0], [1, 0, 0])
    with pytest.raises(ValueError, match="payload"):
        r.reflected_mass([0.0] * 6, "tool0", [0, 0, 0], [1, 0, 0], payload_kg=1.0)
    with pytest.raises(ValueError):
        hpea.Robot.from_urdf(REPO / "robots" / "no-such-robot.urdf")


def test_the_paper_arm_is_eq_30():
    # Eq. 30 for the hybrid at d_i = 0.7 m: (0.018 + 0.068) / 0.49 kg (validation case
    # reflected-mass-paper-arm).
    # At theta = 90 deg the point 0.7 m down the arm moves along the base z axis.
    r = hpea.Robot.from_urdf(PAPER)
    m = r.reflected_mass([np.pi / 2], "arm", [0.0, 0.0, -0.7], [0.0, 0.0, 1.0])
    assert m["reflected_mass_kg"] == pytest.approx((0.018 + 0.068) / 0.49, rel=1e-12)

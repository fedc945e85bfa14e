"""hpea.check_trajectory against `hpea check-trajectory`: the columns of its `results.csv`
and its `summary.json`, on a small one-link cell (the CLI suite's) and on the shipped
scenarios/ur5e-cell.toml."""

import json
import math

import numpy as np
import pytest

import hpea
from test_sweep import read_results

# One revolute joint about z, a 0.7 m link along +x, I = 0.068 kg m^2 about the axis
# (crates/hpea-cli/tests/cli/check_trajectory.rs).
ARM = """<robot name="one-link">
  <link name="base"/>
  <link name="arm">
    <inertial><origin xyz="0 0 0"/><mass value="0.416"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.068" iyz="0" izz="0.068"/></inertial>
    <collision><origin xyz="0.35 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="0.7"/></geometry></collision>
  </link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="40" velocity="5"/></joint>
</robot>"""

# The arm sweeping from 0 to 2.4 rad at 0.8 rad/s, a hand on a table a quarter turn ahead
# (constrained) and a chest beyond it (free); a coarse speed search keeps it quick.
CELL = """[scenario]
name = "one-link-cell"
actuators = ["electric", "hybrid"]

[robot]
urdf = "arm.urdf"
{extra_robot}
[robot.motion]
waypoints = [[0.0], [2.4]]
joint_speed_rad_per_s = 0.8
sample_period_s = 0.1

[[robot.covers]]
link = "*"
thickness_m = 0.01
stiffness_n_per_m = 25000.0

[robot.stop]
category = 1
reaction_time_s = 0.1
braking = {{ stopping_time_s = 0.3 }}

[robot.check]
search_scan_points = 40
search_rel_tol = 0.02

[[person.regions]]
name = "hand"
region = "hand-and-fingers"
constrained = true
shape = "box"
center_m = [0.0, 0.5, 0.0]
half_extents_m = [0.05, 0.05, 0.02]

[[person.regions]]
name = "chest"
region = "chest"
constrained = false
shape = "sphere"
center_m = [-0.45, 0.3, 0.0]
radius_m = 0.1
"""

COUNT = {"sample"}
FLAG = {"constrained"}
TEXT = {"segment", "actuator", "link", "region", "body_region", "contact_type",
        "driving_joint", "verdict", "detector", "model", "note"}


def cell(tmp_path, extra_robot=""):
    (tmp_path / "arm.urdf").write_text(ARM)
    path = tmp_path / "cell.toml"
    path.write_text(CELL.format(extra_robot=extra_robot))
    return path


def assert_rows_equal(one, two):
    assert list(one) == list(two)
    for name, a in one.items():
        b = two[name]
        assert a.dtype == b.dtype, name
        if a.dtype == np.float64:
            assert np.array_equal(a, b, equal_nan=True), name
        else:
            assert a.tolist() == b.tolist(), name


def assert_equals_cli(got, out_dir):
    header, text = read_results(out_dir / "results.csv")
    cols = got["rows"]
    assert list(cols) == header
    n = len(text[header[0]])
    assert n > 0
    for name in header:
        a, cells = cols[name], text[name]
        assert isinstance(a, np.ndarray) and a.shape == (n,), name
        if name in COUNT:
            assert a.dtype == np.uint64
            assert a.tolist() == [int(c) for c in cells], name
        elif name in FLAG:
            assert a.dtype == np.bool_
            assert a.tolist() == [c == "true" for c in cells], name
        elif name in TEXT:
            assert a.dtype == object
            assert a.tolist() == cells, name
        else:
            assert a.dtype == np.float64, name
            want = np.array([float(c) if c else math.nan for c in cells])
            # exactly: the CSV holds the shortest round-trip text of each f64
            assert np.array_equal(a, want, equal_nan=True), name
    summary = json.loads((out_dir / "summary.json").read_text())
    assert list(got["summary"]) == list(summary)
    assert got["summary"] == summary


def test_columns_and_summary_equal_the_cli(cli, tmp_path):
    path = cell(tmp_path)
    status, _, err = cli("check-trajectory", path, "--out", tmp_path / "out", check=False)
    assert status in (0, 3), err
    got = hpea.check_trajectory(str(path))
    assert_equals_cli(got, tmp_path / "out")
    s = got["summary"]
    assert s["rows"] == len(got["rows"]["time_s"])
    # both regions are reached, with both actuators: a test of something
    assert set(got["rows"]["region"]) == {"hand", "chest"}
    assert set(got["rows"]["actuator"]) == {"electric", "hybrid"}
    # the overall verdict is the worst row's
    assert s["verdict"] in set(got["rows"]["verdict"])


def test_a_trajectory_file_and_a_path_object(cli, tmp_path):
    path = cell(tmp_path)
    motion = tmp_path / "motion.csv"
    motion.write_text("time_s,j\n" + "".join(f"{0.1 * k:.1f},{0.2 * k:.1f}\n" for k in range(13)))
    status, _, err = cli("check-trajectory", path, "--trajectory", motion, "--out",
                         tmp_path / "out", check=False)
    assert status in (0, 3), err
    assert_equals_cli(hpea.check_trajectory(path, trajectory=str(motion)), tmp_path / "out")


def test_threads_1_and_2_give_equal_results(tmp_path):
    path = cell(tmp_path)
    one = hpea.check_trajectory(path, threads=1)
    two = hpea.check_trajectory(path, threads=2)
    assert one["summary"] == two["summary"]
    assert_rows_equal(one["rows"], two["rows"])


def test_a_dict_scenario_equals_the_file(tmp_path):
    path = cell(tmp_path)
    tomllib = pytest.importorskip("tomllib")
    table = tomllib.loads(path.read_text())
    table["robot"]["urdf"] = str(tmp_path / "arm.urdf")
    from_dict = hpea.check_trajectory(table)
    from_file = hpea.check_trajectory(path)
    assert_rows_equal(from_file["rows"], from_dict["rows"])
    assert from_dict["summary"]["verdict"] == from_file["summary"]["verdict"]


@pytest.mark.parametrize("extra_robot, needle", [
    ('colour = "red"\n', "colour"),
    ("armature_kg_m2 = { j = -1.0 }\n", "armature_kg_m2"),
    ("locked_joints = { elbow = 0.0 }\n", "elbow"),
])
def test_a_bad_robot_raises_value_error_with_the_cli_message(cli, tmp_path, extra_robot, needle):
    path = cell(tmp_path, extra_robot)
    status, _, err = cli("check-trajectory", path, "--out", tmp_path / "out", check=False)
    assert status == 2, err
    assert not (tmp_path / "out").exists()
    with pytest.raises(ValueError) as e:
        hpea.check_trajectory(path)
    assert needle in str(e.value)
    assert err.strip() == f"error: {e.value}"


def test_a_missing_urdf_and_bad_threads_raise_value_error(tmp_path):
    path = cell(tmp_path)
    (tmp_path / "arm.urdf").unlink()
    with pytest.raises(ValueError, match="arm.urdf"):
        hpea.check_trajectory(path)
    path = cell(tmp_path)
    with pytest.raises(ValueError, match="threads"):
        hpea.check_trajectory(path, threads=0)
    # the paper's scenario (None) has no [robot]
    with pytest.raises(ValueError, match=r"\[robot\]"):
        hpea.check_trajectory(None)


def test_the_shipped_ur5e_cell_equals_the_cli(cli, repo, tmp_path):
    scenario = repo / "scenarios" / "ur5e-cell.toml"
    status, _, err = cli("check-trajectory", scenario, "--out", tmp_path / "out", check=False)
    assert status in (0, 3), err
    assert_equals_cli(hpea.check_trajectory(scenario), tmp_path / "out")


def test_ctrl_c_stops_a_long_check(repo, tmp_path):
    import signal
    import subprocess
    import sys
    import time

    # The shipped cell at 1001 samples: about 16 s on two idle cores, 89 contacts of which
    # 68 clamped, each its own simulation and speed search (under half a second). As in the
    # sweep's Ctrl-C test, the child installs Python's own SIGINT handler and says "started"
    # just before the call.
    lines = (repo / "scenarios" / "ur5e-cell-trajectory.csv").read_text().splitlines()
    header = [l for l in lines if not l.startswith("#")][0]
    names = header.split(",")[2:]
    legs = [
        ("approach", [0, -1.5708, 1.5708, -1.5708, -1.5708, 0], [1.2, -1.2, 1.6, -1.97, -1.5708, 0], 1.5),
        ("transfer", [1.2, -1.2, 1.6, -1.97, -1.5708, 0], [0, -0.75, 1.95, -2.77, -1.5708, 0], 1.2),
        ("transfer", [0, -0.75, 1.95, -2.77, -1.5708, 0], [-1.2, -1.2, 1.6, -1.97, -1.5708, 0], 1.2),
    ]
    rows, t0 = ["time_s,segment," + ",".join(names)], 0.0
    for k, (seg, a, b, T) in enumerate(legs):
        n = round(T / 0.004)
        for i in range(0 if k == 0 else 1, n + 1):
            s = i / n
            h = 10 * s**3 - 15 * s**4 + 6 * s**5
            rows.append(f"{t0 + T * s:.4f},{seg}," + ",".join(f"{x + (y - x) * h:.6f}" for x, y in zip(a, b)))
        t0 += T
    motion = tmp_path / "long.csv"
    motion.write_text("\n".join(rows) + "\n")
    code = (
        "import signal, sys, hpea\n"
        "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "print('started', flush=True)\n"
        f"hpea.check_trajectory({str(repo / 'scenarios' / 'ur5e-cell.toml')!r}, trajectory={str(motion)!r})\n"
        "print('finished', flush=True)\n"
    )
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "started"
    time.sleep(1.5)
    t0 = time.perf_counter()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=300)
    waited = time.perf_counter() - t0
    assert "finished" not in out, (out, err)
    assert p.returncode != 0 and "KeyboardInterrupt" in err, err
    # a few searches under way at most, not the whole check (tens of seconds)
    assert waited < 8, waited

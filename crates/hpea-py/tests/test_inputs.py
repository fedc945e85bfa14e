"""Inputs that broke the bindings (issue 24, items 13 and 14): a bool given for a number, and
Ctrl-C during ``hpea.report`` and ``hpea.validate``."""

import pathlib
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import hpea

REPO = pathlib.Path(__file__).resolve().parents[3]
UR5E = REPO / "robots" / "ur5e.urdf"

# Every numeric argument of every function, given a bool: (call, the argument's name).
BOOL_CALLS = [
    (lambda b: hpea.impact(speed_m_per_s=b), "speed_m_per_s"),
    (lambda b: hpea.impact(contact_distance_m=b), "contact_distance_m"),
    (lambda b: hpea.sweep(actuators=["electric"], speeds_m_per_s=b), "speeds_m_per_s"),
    (lambda b: hpea.sweep(actuators=["electric"], speeds_m_per_s=[0.25, b]), "speeds_m_per_s"),
    (lambda b: hpea.sweep(actuators=["electric"], contact_distances_m=[b]), "contact_distances_m"),
    (lambda b: hpea.sweep(actuators=["electric"], payloads_kg=b), "payloads_kg"),
    (lambda b: hpea.sweep(actuators=["electric"], threads=b), "threads"),
    (lambda b: hpea.max_speed("electric", "chest", contact_distance_m=b), "contact_distance_m"),
    (lambda b: hpea.max_speed("electric", "chest", payload_kg=b), "payload_kg"),
    (lambda b: hpea.check_trajectory(None, threads=b), "threads"),
    (lambda b: hpea._hpea._sweep_shard((b, 1), actuators=["electric"]), "shard"),
    (lambda b: hpea.Robot.from_urdf(UR5E, locked={"shoulder_pan_joint": b}), "locked"),
    (lambda b: hpea.Robot.from_urdf(UR5E).mass_matrix([b, 0, 0, 0, 0, 0]), "q"),
    (
        lambda b: hpea.Robot.from_urdf(UR5E).reflected_mass(
            [0, -1.5, 1.5, 0, 0, 0], "wrist_3_link", [0, 0, 0], [1, 0, b]
        ),
        "direction",
    ),
    (
        lambda b: hpea.Robot.from_urdf(UR5E).reflected_mass(
            [0, -1.5, 1.5, 0, 0, 0], "wrist_3_link", [0, 0, 0], [1, 0, 0],
            payload_kg=b, payload_link="wrist_3_link", payload_com=[0, 0, 0],
        ),
        "payload_kg",
    ),
]


@pytest.mark.parametrize("call,name", BOOL_CALLS, ids=[f"{i}-{n}" for i, (_, n) in enumerate(BOOL_CALLS)])
@pytest.mark.parametrize("value", [True, False, np.True_], ids=["True", "False", "numpy-True"])
def test_a_bool_is_not_taken_for_a_number(call, name, value):
    # `True` is the int 1 to Python: `hpea.impact(speed_m_per_s=True)` ran at 1 m/s.
    with pytest.raises((TypeError, ValueError)) as e:
        call(value)
    assert name in str(e.value) and "bool" in str(e.value), str(e.value)


def test_numbers_of_every_kind_are_still_numbers():
    r = hpea.impact(speed_m_per_s=np.float64(0.25), contact_distance_m=1)
    assert r["speed_m_per_s"] == 0.25 and r["contact_distance_m"] == 1.0
    assert hpea.impact(speed_m_per_s=0.25)["peak_force_n"] == hpea.impact()["peak_force_n"]


def interrupted(code, started="started", settle_s=0.5):
    """Runs `code` in a child Python with Python's own SIGINT handler (a runner that ignores
    SIGINT would pass that on, as in the sweep's Ctrl-C test), waits for it to print
    `started`, sends SIGINT `settle_s` later, and returns (stdout lines, stderr, seconds
    from the signal to the child's end)."""
    p = subprocess.Popen(
        [sys.executable, "-c", "import signal, time, hpea\n"
         "signal.signal(signal.SIGINT, signal.default_int_handler)\n" + code],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    lines = []
    while True:
        line = p.stdout.readline()
        assert line, p.communicate()
        lines.append(line.strip())
        if line.strip() == started:
            break
    time.sleep(settle_s)
    t0 = time.perf_counter()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=300)
    waited = time.perf_counter() - t0
    assert p.returncode != 0 and "KeyboardInterrupt" in err, err
    return lines + out.splitlines(), err, waited


def test_ctrl_c_stops_validate_at_the_next_case():
    # The child times a whole run first, then is interrupted early in a second one: it
    # must stop within a small part of that time (one case), not finish the run.
    lines, err, waited = interrupted(
        "t0 = time.perf_counter(); hpea.validate()\n"
        "print(time.perf_counter() - t0, flush=True)\n"
        "print('started', flush=True)\n"
        "hpea.validate()\n"
        "print('finished', flush=True)\n",
        settle_s=0.2,
    )
    full = float(lines[0])
    assert "finished" not in lines, (lines, err)
    assert waited < 0.5 * full, (waited, full)


def test_ctrl_c_stops_report_at_the_next_section(tmp_path):
    # As for validate; and the report is not written: the signal comes before its last
    # section ("writing").
    scenario = REPO / "scenarios" / "paper-fig7.toml"
    lines, err, waited = interrupted(
        f"t0 = time.perf_counter(); hpea.report({str(scenario)!r}, {str(tmp_path / 'full')!r})\n"
        "print(time.perf_counter() - t0, flush=True)\n"
        "print('started', flush=True)\n"
        f"hpea.report({str(scenario)!r}, {str(tmp_path / 'cut')!r})\n"
        "print('finished', flush=True)\n",
        settle_s=0.2,
    )
    full = float(lines[0])
    assert (tmp_path / "full" / "report.json").is_file()
    assert "finished" not in lines, (lines, err)
    assert not (tmp_path / "cut" / "report.json").exists()
    assert waited < 0.5 * full, (waited, full)

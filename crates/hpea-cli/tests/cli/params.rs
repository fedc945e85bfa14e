//! Parameter checks as `hpea impact` and `hpea sweep` report them (issue 24, "Inputs that
//! break it", items 8-10): a run checks what its actuators use, and the message names the
//! field that is wrong.

use crate::common::*;
use serde_json::Value;

/// Item 8: `[link] inertia_kg_m2 = 0` leaves the electric arm its drive's inertia, so an
/// electric run runs (it was refused for `pneumatic.piston_equivalent_mass_kg`); a
/// pneumatic run is refused, naming the link and the least inertia allowed.
#[test]
fn a_massless_link_refuses_the_pneumatic_run_only() {
    let sb = Sandbox::new("link0");
    sb.write("s.toml", "[link]\ninertia_kg_m2 = 0.0\n");
    let args = [
        "impact",
        "s.toml",
        "--actuator",
        "electric",
        "--format",
        "json",
    ];
    let out = sb.hpea(&args);
    assert_success(&args, &out);
    let rows: Vec<Value> = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(rows.len(), 1);
    assert_eq!(field(&rows[0], "actuator"), "electric");
    let sweep = [
        "sweep",
        "s.toml",
        "--actuators",
        "electric",
        "--speeds",
        "0.25",
        "--out",
        "out",
    ];
    let out = sb.hpea(&sweep);
    assert_success(&sweep, &out);
    for a in ["pneumatic", "hybrid"] {
        let err = assert_one_line_bad_input_in(
            &sb,
            &["impact", "s.toml", "--actuator", a],
            &["`link.inertia_kg_m2`: 0 (allowed: a finite number > "],
        );
        assert!(!err.contains("piston_equivalent_mass_kg`"), "{err}");
    }
    // The scenario's own list of actuators (all three) is what a run without
    // `--actuator` uses.
    assert_one_line_bad_input_in(&sb, &["impact", "s.toml"], &["`link.inertia_kg_m2`"]);
}

/// Item 9: a step of 1e-12 s is named as the step (it was reported against
/// `simulation.settling.max_observation_s`), with the range the other fields give it.
#[test]
fn a_step_too_small_is_named_as_the_step() {
    let sb = Sandbox::new("dt");
    sb.write("s.toml", "[simulation]\ndt_s = 1e-12\n");
    let err = assert_one_line_bad_input_in(
        &sb,
        &["impact", "s.toml", "--actuator", "electric"],
        &[
            "`simulation.dt_s`: 1e-12 (allowed: a finite number in [",
            ", 0.001] s",
        ],
    );
    assert!(!err.contains("`simulation.settling"), "{err}");
}

/// Item 10: kinetic friction above static friction was run (and passed); now it is
/// refused for either actuator's friction, naming the static value it may not exceed.
#[test]
fn kinetic_friction_above_static_friction_is_refused() {
    for a in ["electric", "pneumatic"] {
        let sb = Sandbox::new("friction");
        sb.write(
            "s.toml",
            &format!("[{a}.friction]\nkinetic_torque_nm = 10\nstatic_torque_nm = 1\nviscous_nm_s_per_rad = 0.02\n"),
        );
        assert_one_line_bad_input_in(
            &sb,
            &["impact", "s.toml", "--actuator", a],
            &[
                &format!("`{a}.friction.kinetic_torque_nm`: 10 (allowed:"),
                &format!("at most {a}.friction.static_torque_nm = 1 N m"),
            ],
        );
    }
}

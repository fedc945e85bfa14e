//! Parameter validation as a run sees it (issue 24, "Inputs that break it", items 8-10): a
//! run checks what its actuator uses, and a bad value is reported against the field that
//! is wrong, with the range that follows from the other fields.

use hpea_impact::params::FrictionParams;
use hpea_impact::{Actuator, ContactPointModel, ImpactParams};

fn message(r: Result<impl std::fmt::Debug, hpea_impact::ImpactError>) -> String {
    r.expect_err("should be refused").to_string()
}

/// A bad value in one actuator's own section refuses that actuator's run (naming it) and
/// no other's: the electric actuator has no pistons, the pneumatic one no `[electric]`
/// drive, and only the hybrid has the `[hybrid]` motor.
#[test]
fn a_run_is_refused_only_for_the_sections_its_actuator_uses() {
    type Set = fn(&mut ImpactParams);
    let cases: [(&str, Set, &[Actuator]); 4] = [
        (
            "electric.bandwidth_hz",
            |p| p.electric.bandwidth_hz = 0.0,
            &[Actuator::Electric],
        ),
        (
            "pneumatic.piston_equivalent_mass_kg",
            |p| p.pneumatic.piston_equivalent_mass_kg = -1.0,
            &[Actuator::Pneumatic, Actuator::Hybrid],
        ),
        (
            "pneumatic.force_delay_s",
            |p| p.pneumatic.force_delay_s = 1.5e-5,
            &[Actuator::Pneumatic, Actuator::Hybrid],
        ),
        (
            "hybrid.motor_peak_torque_nm",
            |p| p.hybrid.motor_peak_torque_nm = f64::NAN,
            &[Actuator::Hybrid],
        ),
    ];
    for (field, set, users) in cases {
        let mut p = ImpactParams::paper();
        set(&mut p);
        // `validate` still checks every section.
        assert!(message(p.validate()).contains(&format!("`{field}`")));
        for a in Actuator::ALL {
            if users.contains(&a) {
                let e = message(ContactPointModel::new(&p, a));
                assert!(
                    e.starts_with(&format!("invalid value for `{field}`: ")),
                    "{a}: {e}"
                );
                assert!(message(p.validate_for(a)).contains(&format!("`{field}`")));
            } else {
                assert_eq!(p.validate_for(a), Ok(()), "{a} does not use {field}");
                ContactPointModel::new(&p, a)
                    .unwrap_or_else(|e| panic!("{a} does not use {field}, refused: {e}"));
            }
        }
    }
}

/// Item 8: a link without inertia leaves the electric arm its drive's inertia (a valid
/// model), but the pneumatic arm `M_r - M_p` (eq. 42) no mass: that run names the link,
/// with the least inertia that the other fields allow.
#[test]
fn a_massless_pneumatic_arm_names_the_field_that_departs_from_the_preset() {
    let mut p = ImpactParams::paper();
    p.link.inertia_kg_m2 = 0.0;
    let electric = ContactPointModel::new(&p, Actuator::Electric).unwrap();
    assert!(electric.arm_mass_kg > 0.0);
    let d2 = p.simulation.contact_distance_m.powi(2);
    let least = p.pneumatic.piston_equivalent_mass_kg * d2 - p.pneumatic.actuator_inertia_kg_m2;
    assert!(least > 0.0);
    for a in [Actuator::Pneumatic, Actuator::Hybrid] {
        let e = message(ContactPointModel::new(&p, a));
        assert!(
            e.starts_with(&format!(
                "invalid value for `link.inertia_kg_m2`: 0 (allowed: a finite number > {} kg m^2",
                hpea_fmt::rounded(least)
            )),
            "{a}: {e}"
        );
    }
    // At the least inertia the arm has no mass yet; just above it, it has.
    p.link.inertia_kg_m2 = least * (1.0 + 1e-9);
    assert!(
        ContactPointModel::new(&p, Actuator::Pneumatic)
            .unwrap()
            .arm_mass_kg
            > 0.0
    );

    // A long lever arm makes the arm massless too: then the distance is named, with the
    // longest one allowed.
    let mut p = ImpactParams::paper();
    p.simulation.contact_distance_m = 3.0;
    let longest = ((p.pneumatic.actuator_inertia_kg_m2 + p.link.inertia_kg_m2)
        / p.pneumatic.piston_equivalent_mass_kg)
        .sqrt();
    let e = message(ContactPointModel::new(&p, Actuator::Pneumatic));
    assert!(
        e.starts_with(&format!(
            "invalid value for `simulation.contact_distance_m`: 3 (allowed: a finite number < {} m",
            hpea_fmt::rounded(longest)
        )),
        "{e}"
    );
    // A lever arm the preset allows, with a small pneumatic actuator inertia that it does
    // not: the inertia is named, with the least one allowed at that lever arm.
    let mut p = ImpactParams::paper();
    p.simulation.contact_distance_m = 1.2;
    ContactPointModel::new(&p, Actuator::Hybrid).unwrap();
    p.pneumatic.actuator_inertia_kg_m2 = 1e-6;
    let least = p.pneumatic.piston_equivalent_mass_kg * 1.44 - p.link.inertia_kg_m2;
    let e = message(ContactPointModel::new(&p, Actuator::Hybrid));
    assert!(
        e.starts_with(&format!(
            "invalid value for `pneumatic.actuator_inertia_kg_m2`: 1e-6 (allowed: a finite number > {} kg m^2",
            hpea_fmt::rounded(least)
        )),
        "{e}"
    );
    // A heavy piston is still named as the piston.
    let mut p = ImpactParams::paper();
    p.pneumatic.piston_equivalent_mass_kg = 5.0;
    let e = message(ContactPointModel::new(&p, Actuator::Pneumatic));
    assert!(
        e.starts_with("invalid value for `pneumatic.piston_equivalent_mass_kg`: 5 "),
        "{e}"
    );
}

/// Item 9: a step too small for the step-count bound names the step, with its range from
/// the observation times and the controller period; so does a step above the period.
#[test]
fn a_step_out_of_range_is_named_as_the_step_with_its_range() {
    for dt in [1e-12, 2e-3] {
        let mut p = ImpactParams::paper();
        p.simulation.dt_s = dt;
        let s = &p.simulation;
        let lo = s.settling.max_observation_s.max(s.window_s) / 1e9;
        let e = message(p.validate_for(Actuator::Electric));
        assert!(
            e.starts_with(&format!(
                "invalid value for `simulation.dt_s`: {} (allowed: a finite number in [{}, {}] s",
                hpea_fmt::short(dt),
                hpea_fmt::rounded(lo),
                hpea_fmt::short(s.controller_period_s)
            )),
            "dt = {dt}: {e}"
        );
        assert!(e.contains("whole steps"), "{e}");
    }
    // The bound follows the longest observation: a fixed window longer than the settling
    // limit raises it.
    let mut p = ImpactParams::paper();
    p.simulation.window_s = 2.0 * p.simulation.settling.max_observation_s;
    p.simulation.dt_s = 1e-9 * p.simulation.settling.max_observation_s * 1.5;
    let e = message(p.validate());
    assert!(e.contains("`simulation.dt_s`"), "{e}");
    assert!(
        e.contains(&format!(
            "= {} s (at most",
            hpea_fmt::rounded(p.simulation.window_s / 1e9)
        )),
        "{e}"
    );
}

/// Item 10: kinetic friction above static friction is refused for both friction sets,
/// naming the kinetic value and the static value it may not exceed; equal values (the
/// paper's) and a kinetic value below the static one are accepted.
#[test]
fn kinetic_friction_above_static_friction_is_refused() {
    type Friction = fn(&mut ImpactParams) -> &mut FrictionParams;
    let sets: [(&str, Friction, Actuator); 2] = [
        ("electric", |p| &mut p.electric.friction, Actuator::Electric),
        (
            "pneumatic",
            |p| &mut p.pneumatic.friction,
            Actuator::Pneumatic,
        ),
    ];
    for (name, friction, actuator) in sets {
        let mut p = ImpactParams::paper();
        let f = friction(&mut p);
        assert_eq!(f.kinetic_torque_nm, f.static_torque_nm);
        f.kinetic_torque_nm = 10.0;
        f.static_torque_nm = 1.0;
        for e in [
            message(p.validate()),
            message(ContactPointModel::new(&p, actuator)),
        ] {
            assert!(
                e.starts_with(&format!(
                    "invalid value for `{name}.friction.kinetic_torque_nm`: 10 (allowed: a finite number in [0, 1] N m: at most {name}.friction.static_torque_nm = 1 N m"
                )),
                "{e}"
            );
        }
        let f = friction(&mut p);
        f.kinetic_torque_nm = 0.5;
        assert_eq!(p.validate(), Ok(()));
    }
    // The hybrid uses the pneumatic friction.
    let mut p = ImpactParams::paper();
    p.pneumatic.friction.kinetic_torque_nm = 2.0 * p.pneumatic.friction.static_torque_nm;
    assert!(message(p.validate_for(Actuator::Hybrid))
        .contains("`pneumatic.friction.kinetic_torque_nm`"));
    assert_eq!(p.validate_for(Actuator::Electric), Ok(()));
}

/// A force delay too long for a step count (1e300 s is a whole multiple of any step) is
/// refused with its range, never run: the simulation's step sums overflowed (a panic in a
/// debug build; wrapped step counts, so a wrong stop decision, in a release build). Issue 24's
/// fuzz harness found it (scenarios/paper-fig7.toml, `force_delay_s = 1e300`).
#[test]
fn a_force_delay_beyond_any_run_is_refused_with_its_range() {
    for t_d in [1e300, 11.0] {
        let mut p = ImpactParams::paper();
        p.pneumatic.force_delay_s = t_d;
        let e = message(ContactPointModel::new(&p, Actuator::Pneumatic));
        assert!(
            e.starts_with("invalid value for `pneumatic.force_delay_s`: ") && e.contains("[0, 10]"),
            "{e}"
        );
    }
}

//! The cover that bottoms out (`contact.cover_thickness_m`, `hpea_contact`): in the lumped
//! impact models a cover of thickness `t_c` compresses by at most `t_c`; past the force
//! `K_c t_c` the link behind it (`contact.link_stiffness_n_per_m`, rigid by default) carries
//! the load. Before this, the thickness was not part of the contact law at all: a 0 mm cover
//! at 25 kN/m compressed 4 mm at 100 N.
//!
//! No expected value is produced by the code under test: the references are the same model
//! with another thickness, the bare-link law written as a cover of the link's stiffness, and
//! long runs of the same impact.

use hpea_impact::params::FrictionParams;
use hpea_impact::{simulate, Actuator, ImpactParams, ImpactResult, Observation, RunOptions};
use proptest::prelude::*;

fn run(p: &ImpactParams, a: Actuator) -> ImpactResult {
    simulate(p, a, RunOptions::default()).unwrap_or_else(|e| panic!("{a}: {e}"))
}

fn no_friction() -> FrictionParams {
    FrictionParams {
        kinetic_torque_nm: 0.0,
        static_torque_nm: 0.0,
        viscous_nm_s_per_rad: 0.0,
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// A thinner cover of the same stiffness never lowers the peak force of the same impact
    /// at the same speed, for every actuator's mechanics (the arm, and the piston on its air
    /// spring), with the controllers off: the impact the contact law alone decides. The
    /// cover bottoms out sooner and the contact only stiffens. The thicker one may be unset
    /// (the paper's law). Fails on the old law, where the thickness changed nothing, through
    /// the bottomed-out check below: a thin cover at a speed that bottoms it out must hit
    /// harder than the unbounded cover.
    ///
    /// With the controllers on this does **not** hold, and is not asserted: the closed loop
    /// can push less on a stiffer contact. This proptest, run with the controllers on, found
    /// the hybrid at 0.216 m/s (K_c = 5 kN/m, K_h = 75 kN/m) peaking at 62.2 N on a bare
    /// rigid link and 64.1 N on the unbounded cover, and the electric at 0.230 m/s (K_c =
    /// 12.6 kN/m) at 74.5 N with a 3.31 mm cover and 75.1 N with a 3.41 mm one.
    #[test]
    fn a_thinner_cover_never_lowers_the_peak(
        a in 0usize..3,
        speed in 0.05f64..1.0,
        k_c in 5e3f64..1e5,
        k_h in 7.5e4f64..1.5e5,
        t_thin in prop_oneof![1 => Just(0.0), 4 => 0.0f64..0.008],
        extra in prop::option::of(1e-4f64..0.01),
        k_link in prop::option::of(1e5f64..1e7),
    ) {
        let actuator = Actuator::ALL[a];
        let mut p = ImpactParams::paper();
        p.simulation.controllers_enabled = false;
        p.simulation.speed_m_per_s = speed;
        p.contact.cover_stiffness_n_per_m = k_c;
        p.contact.body_stiffness_n_per_m = k_h;
        p.contact.link_stiffness_n_per_m = k_link.map(|k: f64| k.max(k_c));
        let mut thin = p.clone();
        thin.contact.cover_thickness_m = Some(t_thin);
        let mut thick = p;
        thick.contact.cover_thickness_m = extra.map(|e| t_thin + e);
        let (r_thin, r_thick) = (run(&thin, actuator), run(&thick, actuator));
        prop_assert!(
            r_thin.peak_force_n >= r_thick.peak_force_n,
            "{actuator} at {speed} m/s: {} mm cover {} N < {:?} mm cover {} N",
            t_thin * 1e3, r_thin.peak_force_n, thick.contact.cover_thickness_m.map(|t| t * 1e3),
            r_thick.peak_force_n
        );
        // A cover that bottomed out where the unbounded one did not hit harder.
        if thick.contact.cover_thickness_m.is_none() && r_thin.cover_bottomed_out == Some(true) {
            prop_assert!(r_thin.peak_force_n > r_thick.peak_force_n);
        }
    }
}

/// The paper's 10 mm-class impacts never bottom out a 1 m cover (`F_b` = 25 kN): with it,
/// every number of the result is the bits of the unset thickness (the knee is present in the
/// law but never passed), and the result says the cover did not bottom out.
#[test]
fn a_cover_that_never_bottoms_out_changes_no_bit() {
    for a in Actuator::ALL {
        for speed in [0.1, 0.25, 0.4] {
            let mut p = ImpactParams::paper();
            p.simulation.speed_m_per_s = speed;
            let unset = run(&p, a);
            p.contact.cover_thickness_m = Some(1.0);
            let mut thick = run(&p, a);
            assert_eq!(unset.cover_bottomed_out, None);
            assert_eq!(thick.cover_bottomed_out, Some(false));
            thick.cover_bottomed_out = None;
            assert_eq!(
                format!("{unset:?}"),
                format!("{thick:?}"),
                "{a} at {speed} m/s"
            );
        }
    }
}

/// A zero-thickness cover is the bare link: the same impact as a cover of the link's own
/// stiffness with no thickness, to the rounding of the law (the laws differ by a few ulps).
/// Before, a 0 mm cover at 25 kN/m gave the soft cover's peak, far below the bare link's.
#[test]
fn a_zero_thickness_cover_is_the_bare_link() {
    for a in Actuator::ALL {
        for k_link in [1e5, 1e6] {
            let mut bare = ImpactParams::paper();
            bare.simulation.speed_m_per_s = 0.3;
            bare.contact.cover_stiffness_n_per_m = k_link;
            let mut zero = ImpactParams::paper();
            zero.simulation.speed_m_per_s = 0.3;
            zero.contact.cover_thickness_m = Some(0.0);
            zero.contact.link_stiffness_n_per_m = Some(k_link);
            let (rb, rz) = (run(&bare, a), run(&zero, a));
            let rel = (rz.peak_force_n - rb.peak_force_n).abs() / rb.peak_force_n;
            assert!(
                rel < 1e-9,
                "{a} K_link {k_link}: {} vs {}",
                rz.peak_force_n,
                rb.peak_force_n
            );
            assert_eq!(rz.cover_bottomed_out, Some(true));
            // The cover's deflection is the link's share alone (0 mm of cover).
            let share = rz.peak_force_n / k_link;
            assert!((rz.max_cover_deflection_m - share).abs() <= 1e-12 * share);
        }
    }
}

/// The settling bound with a bottoming cover: a free mass (controllers off, no friction)
/// hitting a 0, 2 or 3 mm cover at 25 kN/m (`F_b` = 0, 50, 75 N) at 0.4 m/s, observed for
/// at most 2 ms, before the peak. The drive is fixed, so the run ends settled by
/// the energy bound, and the force its verdict is taken on must bound the peak that a long
/// window shows. The soft slope's bound, `v sqrt(m K_hc)` (checked here to be below that
/// peak), would not: kept, this test fails.
#[test]
fn the_energy_bound_holds_when_the_cover_bottoms_out() {
    for t in [0.0, 0.002, 0.003] {
        let mut p = ImpactParams::paper();
        p.simulation.controllers_enabled = false;
        p.simulation.speed_m_per_s = 0.4;
        p.electric.friction = no_friction();
        p.contact.cover_thickness_m = Some(t);
        let mut long = p.clone();
        long.simulation.observation = Observation::Window;
        long.simulation.window_s = 0.1;
        let truth = run(&long, Actuator::Electric);
        assert_eq!(truth.cover_bottomed_out, Some(true), "t {t}");
        p.simulation.settling.max_observation_s = 2e-3;
        let short = run(&p, Actuator::Electric);
        assert!(
            short.peak_force_n < truth.peak_force_n - 1.0,
            "t {t}: cut before the peak ({} N in {} s; {} N at {} s)",
            short.peak_force_n,
            short.observed_s,
            truth.peak_force_n,
            truth.time_of_peak_s
        );
        let bound = short
            .settling
            .force_bound_n
            .expect("settled by the energy bound");
        // To the settling criterion's band: the integrator's energy error (velocity Verlet,
        // 1e-4 N here) is what the band is for.
        let band = p.simulation.settling.band_n(truth.peak_force_n);
        assert!(
            short.assessed_force_n() + band >= truth.peak_force_n,
            "t {t}: bound {bound} N below the peak {} N",
            truth.peak_force_n
        );
        // The soft slope's bound is below the true peak: the piecewise bound is needed.
        let m = short.model.equivalent_mass_kg;
        let k_hc = p.contact.model().series_stiffness_n_per_m;
        assert!(0.4 * (m * k_hc).sqrt() + band < truth.peak_force_n, "t {t}");
    }
}

/// Bad thicknesses and link stiffnesses are refused, naming the field, the value and the
/// range.
#[test]
fn bad_cover_parameters_name_the_field() {
    type Set = fn(&mut ImpactParams);
    let cases: [(&str, Set, &str); 5] = [
        (
            "contact.cover_thickness_m",
            |p| p.contact.cover_thickness_m = Some(-1e-3),
            "-0.001",
        ),
        (
            "contact.cover_thickness_m",
            |p| p.contact.cover_thickness_m = Some(f64::NAN),
            "NaN",
        ),
        (
            "contact.cover_thickness_m",
            |p| p.contact.cover_thickness_m = Some(f64::INFINITY),
            "inf",
        ),
        (
            "contact.link_stiffness_n_per_m",
            |p| p.contact.link_stiffness_n_per_m = Some(1e4),
            "10000",
        ),
        (
            "contact.link_stiffness_n_per_m",
            |p| p.contact.link_stiffness_n_per_m = Some(f64::INFINITY),
            "inf",
        ),
    ];
    for (field, set, value) in cases {
        let mut p = ImpactParams::paper();
        set(&mut p);
        let e = p.validate().unwrap_err().to_string();
        assert!(
            e.starts_with(&format!("invalid value for `{field}`: {value} (allowed: ")),
            "{e}"
        );
    }
    let mut ok = ImpactParams::paper();
    ok.contact.cover_thickness_m = Some(0.0);
    ok.contact.link_stiffness_n_per_m = Some(25e3);
    ok.validate().unwrap();
}

//! The trajectory check on motions with known answers.

use hpea_cell::{
    ActuatorInertia, BrakingParams, Cell, Check, CoverParams, RegionParams, RegionShapeKind,
    StopParams,
};
use hpea_contact::{ContactSurface, PressureMeasure};
use hpea_impact::{Actuator, ImpactParams, Lumped, Simulator};
use hpea_iso15066::{BodyRegion, LimitSet, Outcome};
use hpea_robot::{Robot, Trajectory};
use hpea_sweep::SpeedSearch;

/// One revolute joint about z, a 0.7 m link along +x with I = 0.068 kg m^2 about the axis
/// (Table 2) and no actuator inertia of its own (the impact model adds it).
const ARM: &str = r#"<robot name="one-link">
  <link name="base"/>
  <link name="arm">
    <inertial><origin xyz="0 0 0"/><mass value="0.416"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.068" iyz="0" izz="0.068"/></inertial>
    <collision><origin xyz="0.35 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="0.7"/></geometry></collision>
  </link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="40" velocity="5"/></joint>
</robot>"#;

fn search() -> SpeedSearch {
    SpeedSearch {
        start: 0.01,
        stop: 4.0,
        scan_points: 60,
        rel_tol: 0.01,
        unit: "m/s",
    }
}

fn head_ahead(constrained: bool) -> RegionParams {
    // A head whose surface is met by the link 0.6 m out, a quarter turn ahead (+y).
    RegionParams {
        name: "head".into(),
        region: if constrained {
            BodyRegion::HandAndFingers
        } else {
            BodyRegion::Chest
        },
        constrained,
        shape: RegionShapeKind::Sphere,
        center_m: Some([0.0, 0.6, 0.0]),
        radius_m: Some(0.05),
        a_m: None,
        b_m: None,
        half_extents_m: None,
        yaw_deg: None,
    }
}

/// The one-link arm, its 10 mm cover (25 kN/m) and the head ahead, with a category 1 stop
/// (0.1 s reaction, 3 s stopping time).
fn one_link_cell(constrained: bool) -> (Robot, Cell, StopParams) {
    one_link_cell_stopping(constrained, 3.0)
}

/// [`one_link_cell`] with another stopping time, s.
fn one_link_cell_stopping(constrained: bool, stopping_time_s: f64) -> (Robot, Cell, StopParams) {
    let robot = Robot::from_urdf_str(ARM, &[]).unwrap();
    let covers = [CoverParams {
        link: "*".into(),
        thickness_m: 0.01,
        stiffness_n_per_m: 25_000.0,
        contact_radius_m: None,
    }];
    let cell = Cell::new(&robot, &covers, &[head_ahead(constrained)]).unwrap();
    let stop = StopParams {
        category: 1,
        reaction_time_s: 0.1,
        braking: BrakingParams {
            deceleration_rad_per_s2: None,
            stopping_time_s: Some(stopping_time_s),
            table: None,
        },
    };
    (robot, cell, stop)
}

fn run(constrained: bool, omega: f64) -> (hpea_cell::CheckResult, f64) {
    run_from(constrained, omega, std::f64::consts::FRAC_PI_2 - 1.2)
}

fn run_from(constrained: bool, omega: f64, start: f64) -> (hpea_cell::CheckResult, f64) {
    run_stopping(constrained, omega, start, 3.0)
}

fn run_stopping(
    constrained: bool,
    omega: f64,
    start: f64,
    stopping_time_s: f64,
) -> (hpea_cell::CheckResult, f64) {
    let (robot, cell, stop) = one_link_cell_stopping(constrained, stopping_time_s);
    // Rotating at omega towards +y, from `start` (1.2 rad before the head in `run`).
    let traj = Trajectory {
        time_s: vec![0.0, 0.01],
        q: vec![vec![start], vec![start + omega * 0.01]],
        segment: vec!["motion".into(); 2],
    };
    let check = Check {
        robot: &robot,
        cell: &cell,
        stop: &stop,
        base: ImpactParams::paper(),
        actuators: vec![Actuator::Electric],
        link_surfaces: vec![ContactSurface::NotGiven; robot.links.len()],
        pressure_measure: PressureMeasure::default(),
        limits: LimitSet::default_shared(),
        search: search(),
        actuator_inertia: ActuatorInertia::Added,
        // A frictionless contact, as the lumped model these motions are compared with.
        whole_arm: hpea_cell::arm::WholeArm {
            tangential_friction_coefficient: 0.0,
            ..Default::default()
        },
    };
    (check.run(&traj, &Lumped::default(), &|| {}).unwrap(), start)
}

/// The trivial motion (one joint, a region straight ahead) gives the contact that geometry
/// gives, and its whole-arm row is the lumped impact at that point (the `n = 1` case of
/// issue 23): the reflected mass is eq. 30's `I / d^2`, and the row's peak is
/// `hpea_impact::simulate`'s at that lever arm with `I = 0.068 kg m^2`, the URDF's torque
/// limit and the joint's zero-velocity band at the contact point, computed without the URDF.
#[test]
fn a_trivial_motion_is_the_lumped_impact_at_the_point() {
    let (r, _) = run(true, 0.5);
    // One contact per sample: both samples of the motion reach the head.
    assert_eq!(r.rows.len(), 2, "{:?}", r.rows);
    let row = &r.rows[0];
    assert_eq!(row.model, "whole-arm");
    let d = row.contact.lever_arm_m;
    // The link (radius 0.02 + 0.01 cover) meets the sphere 0.05 m in radius centred 0.6 m
    // out: the touch is about sqrt(0.6^2 - 0.08^2)... within a few mm of 0.6 m.
    assert!((d - 0.6).abs() < 0.01, "lever arm {d}");
    let m_u = *row.contact.reflected_mass_kg.as_ref().unwrap();
    assert!((m_u - 0.068 / (d * d)).abs() < 1e-9 * m_u, "{m_u} vs I/d^2");
    assert!((row.contact.approach_speed_m_per_s - 0.5 * d).abs() < 1e-6 * d);
    let mut p = ImpactParams::paper();
    p.link.inertia_kg_m2 = 0.068;
    p.electric.max_torque_nm = 40.0;
    p.simulation.contact_distance_m = d;
    p.simulation.speed_m_per_s = row.contact.approach_speed_m_per_s;
    p.simulation.zero_velocity_band_m_per_s = hpea_cell::arm::DEFAULT_JOINT_BAND_RAD_PER_S * d;
    p.simulation.observation = hpea_impact::Observation::Window;
    p.simulation.window_s = 0.5;
    // The row's stop: the momentum observer of category 1, 0.1 s reaction, the joint's
    // braking (3 s from its speed); the holding brake only acts once power is off, long after.
    let mut stop = hpea_impact::ProtectiveStopParams::with_category(hpea_impact::StopCategory::One);
    stop.reaction_time_s = 0.1;
    stop.deceleration_rad_per_s2 = row.stop_deceleration_rad_per_s2.unwrap();
    p.stop = Some(stop);
    p.contact.body_stiffness_n_per_m = 75_000.0;
    let lumped = hpea_impact::simulate(&p, Actuator::Electric, Default::default()).unwrap();
    let peak = row.peak_force_n.unwrap();
    assert!(
        (peak - lumped.peak_force_n).abs() <= 1e-9 * peak,
        "whole arm {peak} vs lumped {}",
        lumped.peak_force_n
    );
    assert!(row.speed_scale.is_some(), "{}", row.note);
    assert!((row.speed_scale.unwrap() - row.max_speed_m_per_s.unwrap() / (0.5 * d)).abs() < 1e-12);
}

/// A free region: the verdict is the simulated impact with the drive on; the Annex A
/// two-body figure with the cover, `F = v sqrt(mu k)`, is beside it (the closed form computed
/// here from Table A.3: chest k = 25 N/mm, m_H = 40 kg), and the drive that keeps pushing
/// can only add to it.
#[test]
fn a_free_region_is_simulated_with_the_drive_on() {
    let (r, _) = run(false, 0.5);
    assert_eq!(r.rows.len(), 2);
    let row = &r.rows[0];
    assert_eq!(row.model, "whole-arm");
    let d = row.contact.lever_arm_m;
    let v = row.contact.approach_speed_m_per_s;
    // eq. 30 with the paper's electric actuator inertia on the joint.
    let p = ImpactParams::paper();
    let m_r = (p.electric.actuator_inertia_kg_m2 + 0.068) / (d * d);
    let mu = 40.0 * m_r / (40.0 + m_r);
    let k = 25_000.0 * 25_000.0 / (25_000.0 + 25_000.0);
    let f = v * (mu * k).sqrt();
    let two_body = row.two_body_force_n.unwrap();
    assert!((two_body - f).abs() < 1e-9 * f, "{two_body} vs {f}");
    let peak = row.peak_force_n.unwrap();
    assert!(
        peak >= f * (1.0 - 1e-6),
        "drive on {peak} below the two-body {f}"
    );
    let v_max = 280.0 / (mu * 25_000.0_f64).sqrt();
    assert!((row.annex_a_max_speed_m_per_s.unwrap() - v_max).abs() < 1e-6 * v_max);
}

/// Too fast for the free region: FAIL, and a speed scale below 1 that makes it pass.
#[test]
fn a_fast_hit_fails_and_its_scale_passes() {
    let (r, _) = run(false, 6.0);
    let row = &r.rows[0];
    assert_eq!(row.verdict, Outcome::Fail, "{}", row.note);
    let s = row.speed_scale.unwrap();
    assert!(s < 1.0);
    assert_eq!(r.summary.verdict, Outcome::Fail);
    let smallest = r
        .rows
        .iter()
        .map(|x| x.speed_scale.unwrap())
        .fold(f64::INFINITY, f64::min);
    assert_eq!(
        r.summary.segments[0].1.as_ref().unwrap().speed_scale,
        Some(smallest)
    );
    assert_eq!(r.summary.speed_scale, Some(smallest));
}

/// Moving away from the region: no contact, and the summary says so.
#[test]
fn moving_away_reaches_nothing() {
    let (r, _) = run(true, -0.5);
    assert!(r.rows.is_empty());
    assert_eq!(r.summary.verdict, Outcome::Pass);
    assert!(
        r.summary.note.contains("no body region is reachable"),
        "{}",
        r.summary.note
    );
}

/// A PASS without a contact surface says it is by force only.
#[test]
fn a_pass_without_pressure_says_force_only() {
    // 0.1 rad before the chest, a 0.3 s stop: the arm is at rest soon after the push.
    let (r, _) = run_stopping(false, 0.5, std::f64::consts::FRAC_PI_2 - 0.2, 0.3);
    assert_eq!(r.summary.verdict, Outcome::Pass, "{}", r.summary.note);
    assert!(r.summary.note.contains("force only"), "{}", r.summary.note);
}

/// A programmed pose inside the person, at rest or moving out: never dropped, never a PASS.
#[test]
fn a_pose_inside_the_person_is_not_a_pass() {
    for omega in [0.0, -0.5] {
        let (r, _) = run_from(true, omega, std::f64::consts::FRAC_PI_2);
        assert!(!r.rows.is_empty(), "omega {omega}: the overlap is a row");
        assert_eq!(
            r.summary.verdict,
            Outcome::Inconclusive,
            "{}",
            r.summary.note
        );
        assert!(
            r.rows[0].note.contains("inside region head"),
            "{}",
            r.rows[0].note
        );
    }
}

/// `actuator_inertia = "in-urdf"` on the paper's arm (`robots/hpea-paper-arm.urdf`, whose
/// output link holds the actuator's 0.018 kg m^2): the robot mass of the impact is the URDF's
/// reflected mass, eq. 30's `(I_actuator + I_link)/d^2`, not that plus the actuator again.
#[test]
fn actuator_inertia_in_the_urdf_is_not_counted_twice() {
    let robot =
        Robot::from_urdf_str(include_str!("../../../robots/hpea-paper-arm.urdf"), &[]).unwrap();
    let covers = [CoverParams {
        link: "*".into(),
        thickness_m: 0.01,
        stiffness_n_per_m: 25_000.0,
        contact_radius_m: None,
    }];
    // The arm hangs along -z and turns about y; at theta = pi/2 it points along -x. A free
    // chest just ahead of its motion there, 0.6 m from the axis.
    let chest = RegionParams {
        name: "chest".into(),
        region: BodyRegion::Chest,
        constrained: false,
        shape: RegionShapeKind::Sphere,
        center_m: Some([-0.6 * 0.5f64.cos(), 0.0, 0.6 * 0.5f64.sin() + 0.0]),
        radius_m: Some(0.05),
        a_m: None,
        b_m: None,
        half_extents_m: None,
        yaw_deg: None,
    };
    let cell = Cell::new(&robot, &covers, &[chest]).unwrap();
    let stop = StopParams {
        category: 1,
        reaction_time_s: 0.1,
        braking: BrakingParams {
            deceleration_rad_per_s2: None,
            stopping_time_s: Some(3.0),
            table: None,
        },
    };
    let q0 = 1.0;
    let traj = Trajectory {
        time_s: vec![0.0, 0.01],
        q: vec![vec![q0], vec![q0 + 0.005]],
        segment: vec!["motion".into(); 2],
    };
    for (mode, actuator) in [
        (ActuatorInertia::InUrdf, Actuator::Hybrid),
        (ActuatorInertia::InUrdf, Actuator::Pneumatic),
    ] {
        let check = Check {
            robot: &robot,
            cell: &cell,
            stop: &stop,
            base: ImpactParams::paper(),
            actuators: vec![actuator],
            link_surfaces: vec![ContactSurface::NotGiven; robot.links.len()],
            pressure_measure: PressureMeasure::default(),
            limits: LimitSet::default_shared(),
            search: search(),
            actuator_inertia: mode,
            whole_arm: Default::default(),
        };
        let r = check.run(&traj, &Lumped::default(), &|| {}).unwrap();
        let row = r
            .rows
            .first()
            .unwrap_or_else(|| panic!("{actuator}: no contact: {:?}", r.summary));
        let m_u = *row.contact.reflected_mass_kg.as_ref().unwrap();
        let d = row.contact.lever_arm_m;
        assert!(
            (m_u - 0.086 / (d * d)).abs() < 1e-9 * m_u,
            "{m_u} vs eq. 30 at d = {d}"
        );
        let mu = 40.0 * m_u / (40.0 + m_u);
        let f = row.contact.approach_speed_m_per_s * (mu * 12_500.0).sqrt();
        let peak = row
            .peak_force_n
            .unwrap_or_else(|| panic!("{actuator}: {}", row.note));
        assert!((peak - f).abs() < 1e-9 * f, "{actuator}: {peak} vs {f}");
    }
}

/// A cancelled run returns `Cancelled`, not a result.
#[test]
fn a_cancelled_run_has_no_result() {
    let (robot, cell, stop) = one_link_cell(true);
    let start = std::f64::consts::FRAC_PI_2 - 1.2;
    let traj = Trajectory {
        time_s: vec![0.0, 0.01],
        q: vec![vec![start], vec![start + 0.005]],
        segment: vec!["motion".into(); 2],
    };
    let check = Check {
        robot: &robot,
        cell: &cell,
        stop: &stop,
        base: ImpactParams::paper(),
        actuators: vec![Actuator::Electric],
        link_surfaces: vec![ContactSurface::NotGiven; robot.links.len()],
        pressure_measure: PressureMeasure::default(),
        limits: LimitSet::default_shared(),
        search: search(),
        actuator_inertia: ActuatorInertia::Added,
        whole_arm: Default::default(),
    };
    let e = check
        .run_cancellable(&traj, &Lumped::default(), &|| {}, &|| true)
        .unwrap_err();
    assert!(matches!(e, hpea_cell::CellError::Cancelled), "{e}");
    assert!(check
        .run_cancellable(&traj, &Lumped::default(), &|| {}, &|| false)
        .is_ok());
}

/// The one-link arm speeding up towards the clamped head (every sample a different approach
/// speed, more clamped rows than one group of lanes holds), for the three actuators.
fn accelerating_into_the_head() -> Trajectory {
    let start = std::f64::consts::FRAC_PI_2 - 1.2;
    let n = 10;
    let time_s: Vec<f64> = (0..n).map(|k| 0.01 * k as f64).collect();
    let q = time_s
        .iter()
        .map(|&t| vec![start + 0.5 * 20.0 * t * t])
        .collect();
    Trajectory {
        time_s,
        q,
        segment: vec!["motion".into(); n],
    }
}

/// The check of [`accelerating_into_the_head`] in `one_link_cell(true)`, three actuators,
/// with a coarse speed search (the searches are not what those tests are about).
fn three_actuator_check<'a>(robot: &'a Robot, cell: &'a Cell, stop: &'a StopParams) -> Check<'a> {
    Check {
        robot,
        cell,
        stop,
        base: ImpactParams::paper(),
        actuators: vec![Actuator::Hybrid, Actuator::Electric, Actuator::Pneumatic],
        link_surfaces: vec![ContactSurface::NotGiven; robot.links.len()],
        pressure_measure: PressureMeasure::default(),
        limits: LimitSet::default_shared(),
        search: SpeedSearch {
            scan_points: 6,
            rel_tol: 0.2,
            ..search()
        },
        actuator_inertia: ActuatorInertia::Added,
        whole_arm: Default::default(),
    }
}

/// The impacts at the programmed speeds go through `Simulator::simulate_many` in groups
/// (the lumped model's lanes, mixed actuators sorted into kinds): every row equals the row
/// of a simulator that runs each impact alone (`simulate`, the trait's default
/// `simulate_many`), bit for bit, over more contacts than one group holds; and a simulator
/// that tags each result with the speed and actuator it was given shows every row holding
/// its own impact (a result booked to another job fails it).
#[test]
fn grouped_impacts_equal_impacts_run_alone() {
    let (robot, cell, stop) = one_link_cell(true);
    let traj = accelerating_into_the_head();
    let check = three_actuator_check(&robot, &cell, &stop);
    let grouped = check.run(&traj, &Lumped::default(), &|| {}).unwrap();
    let alone = |p: &ImpactParams, a: Actuator| Lumped::default().simulate(p, a);
    let one_by_one = check.run(&traj, &alone, &|| {}).unwrap();
    let simulated = grouped
        .rows
        .iter()
        .filter(|r| r.peak_force_n.is_some_and(f64::is_finite))
        .count();
    assert!(
        simulated > 2 * hpea_impact::batch::LANES,
        "{simulated} simulated rows: too few to fill several groups"
    );
    let speeds: std::collections::BTreeSet<u64> = grouped
        .rows
        .iter()
        .map(|r| r.contact.approach_speed_m_per_s.to_bits())
        .collect();
    assert!(speeds.len() > 5, "{} distinct speeds", speeds.len());
    assert_eq!(format!("{grouped:?}"), format!("{one_by_one:?}"));
    // Each row is booked with its own impact: a simulator that tags the peak with the
    // speed and actuator it was given.
    let tag = |v: f64, a: Actuator| {
        let kind = match a {
            Actuator::Electric => 0.0,
            Actuator::Pneumatic => 0.25,
            _ => 0.5,
        };
        1.0 + 100.0 * v + kind
    };
    let tagging = |p: &ImpactParams, a: Actuator| {
        let mut r = Lumped::default().simulate(p, a)?;
        r.peak_force_n = tag(p.simulation.speed_m_per_s, a);
        Ok(r)
    };
    let tagged = check.run(&traj, &tagging, &|| {}).unwrap();
    let lumped_rows = tagged.rows.iter().filter(|r| r.model == "driving-joint");
    assert!(lumped_rows.clone().count() > hpea_impact::batch::LANES);
    for r in lumped_rows {
        let speed = r.contact.approach_speed_m_per_s.min(10.0);
        assert_eq!(r.peak_force_n, Some(tag(speed, r.actuator)), "{r:?}");
    }
}

/// A simulator whose `simulate_many` gives fewer results than it was asked for (the last of
/// each group dropped) cannot say which result is whose: every row of such a group is an
/// ERROR that says so, never a PASS, including rows that pass with their own impact (the
/// electric arm's slower contacts); a result shifted onto another row would have given
/// that row another speed's verdict.
#[test]
fn rows_of_a_group_the_simulator_miscounted_are_errors_not_passes() {
    struct DropsTheLast;
    impl Simulator for DropsTheLast {
        fn simulate(
            &self,
            p: &ImpactParams,
            a: Actuator,
        ) -> Result<hpea_impact::ImpactResult, hpea_impact::SimulationError> {
            Lumped::default().simulate(p, a)
        }
        fn simulate_many(
            &self,
            jobs: &[(&ImpactParams, Actuator)],
        ) -> Vec<Result<hpea_impact::ImpactResult, hpea_impact::SimulationError>> {
            let mut r = Lumped::default().simulate_many(jobs);
            r.pop();
            r
        }
    }
    let (robot, cell, stop) = one_link_cell(true);
    let traj = accelerating_into_the_head();
    let check = three_actuator_check(&robot, &cell, &stop);
    let whole = check.run(&traj, &Lumped::default(), &|| {}).unwrap();
    let short = check.run(&traj, &DropsTheLast, &|| {}).unwrap();
    assert_eq!(whole.rows.len(), short.rows.len());
    // The lumped rows (pneumatic and hybrid; electric rows are the whole-arm model's) are
    // at best INCONCLUSIVE: the ones judged with their own impact must become ERRORs.
    let judged_with_their_impact = whole
        .rows
        .iter()
        .filter(|r| r.model == "driving-joint" && r.verdict != Outcome::Error)
        .count();
    assert!(
        judged_with_their_impact >= 1,
        "no lumped row has a verdict of its own: the test would not see one kept without it"
    );
    for s in short.rows.iter().filter(|r| r.model == "driving-joint") {
        assert_eq!(s.verdict, Outcome::Error, "{s:?}");
        assert_eq!(s.peak_force_n, None, "{s:?}");
        assert!(
            s.note.contains("results for") && s.note.contains("so none of them can be booked"),
            "{}",
            s.note
        );
    }
}

/// A contact faster than the lumped model's 10 m/s range (issue 24 item 2) was simulated at
/// 10 m/s while the row showed its own speed. The whole-arm row is simulated at its own
/// speed (its force above the 10 m/s one), and a lumped row above the range is an ERROR
/// that says so, never a force computed at another speed.
#[test]
fn a_row_faster_than_10_m_per_s_is_never_given_the_10_m_per_s_force() {
    // 25 rad/s at the 0.59 m lever: about 15 m/s.
    let (r, _) = run(true, 25.0);
    let row = &r.rows[0];
    let v = row.contact.approach_speed_m_per_s;
    assert!(v > 10.0, "approach {v} m/s");
    assert_eq!(row.model, "whole-arm");
    let mut p = ImpactParams::paper();
    p.link.inertia_kg_m2 = 0.068;
    p.electric.max_torque_nm = 40.0;
    p.simulation.contact_distance_m = row.contact.lever_arm_m;
    p.simulation.speed_m_per_s = 10.0;
    p.simulation.observation = hpea_impact::Observation::Window;
    p.simulation.window_s = 0.05;
    p.contact.body_stiffness_n_per_m = 75_000.0;
    let at_10 = hpea_impact::simulate(&p, Actuator::Electric, Default::default()).unwrap();
    assert!(
        row.peak_force_n.unwrap() > at_10.peak_force_n * 1.2,
        "{:?} N at {v} m/s against {} N at 10 m/s",
        row.peak_force_n,
        at_10.peak_force_n
    );
    // The lumped path (pneumatic): an ERROR naming the range.
    let (robot, cell, stop) = one_link_cell(true);
    let start = std::f64::consts::FRAC_PI_2 - 1.2;
    let traj = Trajectory {
        time_s: vec![0.0, 0.01],
        q: vec![vec![start], vec![start + 25.0 * 0.01]],
        segment: vec!["motion".into(); 2],
    };
    let mut check = three_actuator_check(&robot, &cell, &stop);
    check.actuators = vec![Actuator::Pneumatic];
    let r = check.run(&traj, &Lumped::default(), &|| {}).unwrap();
    let fast: Vec<_> = r
        .rows
        .iter()
        .filter(|x| x.contact.approach_speed_m_per_s > 10.0)
        .collect();
    assert!(!fast.is_empty());
    for x in fast {
        assert_eq!(x.verdict, Outcome::Error, "{}", x.note);
        assert_eq!(x.peak_force_n, None);
        assert!(
            x.note.contains("above the lumped model's range"),
            "{}",
            x.note
        );
    }
}

/// A row judged on the driving joint alone (pneumatic and hybrid: no whole-arm drive model)
/// leaves out the other joints and gravity, so it is never a PASS: rows that pass on their
/// own lumped impact are INCONCLUSIVE and say why (without the cap they would be PASSes).
#[test]
fn a_driving_joint_row_is_never_a_pass() {
    // Slow into a free chest: the two-body closed form (about 53 N) is far below 280 N.
    let (robot, cell, stop) = one_link_cell(false);
    let start = std::f64::consts::FRAC_PI_2 - 1.2;
    let traj = Trajectory {
        time_s: vec![0.0, 0.01],
        q: vec![vec![start], vec![start + 0.5 * 0.01]],
        segment: vec!["motion".into(); 2],
    };
    let mut check = three_actuator_check(&robot, &cell, &stop);
    check.actuators = vec![Actuator::Pneumatic, Actuator::Hybrid];
    let r = check.run(&traj, &Lumped::default(), &|| {}).unwrap();
    let lumped: Vec<_> = r
        .rows
        .iter()
        .filter(|x| x.model == "driving-joint")
        .collect();
    assert!(!lumped.is_empty());
    for x in &lumped {
        assert_ne!(x.verdict, Outcome::Pass, "{x:?}");
    }
    let capped = lumped
        .iter()
        .filter(|x| {
            x.verdict == Outcome::Inconclusive
                && x.note.contains("lumped model on the driving joint alone")
        })
        .count();
    assert!(
        capped >= 1,
        "no row passed on its own impact: the cap is untested"
    );
    assert_ne!(r.summary.verdict, Outcome::Pass);
}

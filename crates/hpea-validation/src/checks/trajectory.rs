//! The trajectory check (`hpea-cell`): a trivial motion against `hpea max-speed` at the same
//! point, and the transient two-body force against ISO/TS 15066 Annex A by hand.

use hpea_cell::{
    ActuatorInertia, BrakingParams, Cell, Check as CellCheck, CheckResult, CoverParams,
    RegionParams, RegionShapeKind, StopParams,
};
use hpea_impact::Lumped;
use hpea_iso15066::LimitSet;
use hpea_robot::{Robot, Trajectory};
use hpea_sweep::SpeedSearch;
use std::ops::Mul;

use super::*;

const UR5E: &str = include_str!("../../../../robots/ur5e.urdf");

/// One revolute joint about z, a 0.7 m link along +x, `I = 0.068 kg m^2` about the axis
/// (Table 2), no actuator inertia in the file.
const ONE_LINK: &str = r#"<robot name="one-link"><link name="base"/>
  <link name="arm"><inertial><origin xyz="0 0 0"/><mass value="0.416"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.068" iyz="0" izz="0.068"/></inertial>
    <collision><origin xyz="0.35 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="0.7"/></geometry></collision></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="40" velocity="5"/></joint></robot>"#;

/// The search of both sides of the comparison: `hpea max-speed`'s own default.
const SEARCH: SpeedSearch = SpeedSearch::MAX_SPEED;

fn sphere(name: &str, region: BodyRegion, constrained: bool, c: [f64; 3], r: f64) -> RegionParams {
    RegionParams {
        name: name.into(),
        region,
        constrained,
        shape: RegionShapeKind::Sphere,
        center_m: Some(c),
        radius_m: Some(r),
        a_m: None,
        b_m: None,
        half_extents_m: None,
        yaw_deg: None,
    }
}

fn check(
    robot: &Robot,
    region: RegionParams,
    q0: Vec<f64>,
    qdot: Vec<f64>,
    actuator: Actuator,
    mu: f64,
) -> Result<CheckResult, String> {
    let covers = [CoverParams {
        link: "*".into(),
        thickness_m: 0.01,
        stiffness_n_per_m: 25_000.0,
        contact_radius_m: None,
    }];
    let cell = Cell::new(robot, &covers, &[region]).map_err(|e| err(&e))?;
    let stop = StopParams {
        category: 1,
        reaction_time_s: 0.1,
        braking: BrakingParams {
            deceleration_rad_per_s2: None,
            stopping_time_s: Some(3.0),
            table: None,
        },
    };
    let dt = 1e-3;
    let q1: Vec<f64> = q0.iter().zip(&qdot).map(|(q, v)| q + v * dt).collect();
    let traj = Trajectory {
        time_s: vec![0.0, dt],
        q: vec![q0, q1],
        segment: vec!["motion".into(); 2],
    };
    let c = CellCheck {
        robot,
        cell: &cell,
        stop: &stop,
        base: ImpactParams::paper(),
        actuators: vec![actuator],
        link_surfaces: vec![hpea_contact::ContactSurface::NotGiven; robot.links.len()],
        pressure_measure: Default::default(),
        limits: LimitSet::default_shared(),
        search: SEARCH,
        actuator_inertia: ActuatorInertia::Added,
        whole_arm: hpea_cell::arm::WholeArm {
            tangential_friction_coefficient: mu,
            ..Default::default()
        },
    };
    c.run(&traj, &Lumped::default(), &|| {})
        .map_err(|e| err(&e))
}

/// `Check::TrajectoryCheckLumpedPeak`: the one-link arm turning at 0.5 rad/s towards a hand
/// (constrained) a quarter turn ahead, judged by the whole-arm model; the row's peak force
/// against `hpea_impact::simulate` (the lumped model) for the paper's parameters at the lever
/// arm the geometry gave (eq. 30 with `I_link = 0.068 kg m^2`, no URDF, no reflected-mass
/// code), the URDF's 40 N m torque limit, the joint band at the contact point and the
/// row's stop, over a 0.5 s window (the peak comes long before the stop acts).
pub(crate) fn lumped_peak() -> Result<Value, String> {
    let robot = Robot::from_urdf_str(ONE_LINK, &[]).map_err(|e| err(&e))?;
    let start = std::f64::consts::FRAC_PI_2 - 1.2;
    let hand = sphere(
        "hand",
        BodyRegion::HandAndFingers,
        true,
        [0.0, 0.6, 0.0],
        0.05,
    );
    let r = check(
        &robot,
        hand,
        vec![start],
        vec![0.5],
        Actuator::Electric,
        0.0,
    )?;
    let row = r.rows.first().ok_or("the motion reaches no region")?;
    let d = row.contact.lever_arm_m;
    let mut p = ImpactParams::paper();
    p.link.inertia_kg_m2 = 0.068;
    p.electric.max_torque_nm = 40.0;
    p.simulation.contact_distance_m = d;
    p.simulation.speed_m_per_s = row.contact.approach_speed_m_per_s;
    p.simulation.zero_velocity_band_m_per_s = hpea_cell::arm::DEFAULT_JOINT_BAND_RAD_PER_S * d;
    p.simulation.observation = hpea_impact::Observation::Window;
    p.simulation.window_s = 0.5;
    p.contact.body_stiffness_n_per_m = 75_000.0;
    let mut stop = hpea_impact::ProtectiveStopParams::with_category(hpea_impact::StopCategory::One);
    stop.reaction_time_s = 0.1;
    stop.deceleration_rad_per_s2 = row
        .stop_deceleration_rad_per_s2
        .ok_or("the row has no stop deceleration")?;
    p.stop = Some(stop);
    let lumped = simulate(&p, Actuator::Electric, RunOptions::default()).map_err(|e| err(&e))?;
    Ok(Value::Against {
        value: row.peak_force_n.ok_or("the row has no peak force")?,
        reference: lumped.peak_force_n,
        detail: format!(
            "lever arm {d:.4} m from the geometry, {} model, speed scale {:.3} at {:.3} m/s",
            row.model,
            row.speed_scale.unwrap_or(f64::NAN),
            row.contact.approach_speed_m_per_s
        ),
    })
}

/// `Check::TrajectoryTwoBodyAnnexA`: the UR5e-class arm at `q = (0, -1.0, 1.7, -2.27,
/// -1.5708, 0)`, the shoulder pan turning at 0.5 rad/s, a free chest (sphere r = 0.15 m)
/// in the wrist's way; the row's Annex A figure beside the simulated verdict
/// (`two_body_force_n`) against `v sqrt(mu k)` written out here with Table A.3's chest
/// values (K = 25 N/mm, m_H = 40 kg) and the cover (25 kN/m) in series, `m_R` the arm's mass
/// along the normal with the paper's electric actuator inertia (Table 1) on every joint,
/// `1 / (a^T (M + I_motor)^-1 a)` from `hpea-robot`'s `M(q)` and point Jacobian.
pub(crate) fn two_body_annex_a() -> Result<Value, String> {
    let robot = Robot::from_urdf_str(UR5E, &[]).map_err(|e| err(&e))?;
    let q = vec![0.0, -1.0, 1.7, -2.27, -std::f64::consts::FRAC_PI_2, 0.0];
    let chest = sphere(
        "chest",
        BodyRegion::Chest,
        false,
        [-0.55, -0.45, 0.25],
        0.15,
    );
    let mut qdot = vec![0.0; 6];
    qdot[0] = 0.5;
    let r = check(
        &robot,
        chest,
        q.clone(),
        qdot.clone(),
        Actuator::Electric,
        0.5,
    )?;
    let row = r.rows.first().ok_or("the motion reaches no region")?;
    if row.sample != 0 {
        return Err(format!(
            "the first row is at sample {}, not at q",
            row.sample
        ));
    }
    let v = row.contact.approach_speed_m_per_s;
    let i_motor = ImpactParams::paper().electric.actuator_inertia_kg_m2;
    let mut m = robot.mass_matrix(&q).map_err(|e| err(&e))?;
    for i in 0..m.nrows() {
        m[(i, i)] += i_motor;
    }
    let link = &robot.links[row.contact.link].name;
    let rm = robot
        .reflected_mass(
            &q,
            link,
            &hpea_robot::Vector3::from(row.contact.point_link_m),
            &hpea_robot::Unit::new_normalize(hpea_robot::Vector3::from(row.contact.normal)),
        )
        .map_err(|e| err(&e))?;
    let a = rm.jacobian.transpose() * hpea_robot::Vector3::from(row.contact.normal);
    let m_r = 1.0 / a.dot(&m.clone().try_inverse().ok_or("M not invertible")?.mul(&a));
    let (k_h, m_h, k_c) = (25_000.0, 40.0, 25_000.0);
    let mu = m_h * m_r / (m_h + m_r);
    let k = k_h * k_c / (k_h + k_c);
    Ok(Value::Against {
        value: row.two_body_force_n.ok_or("no two-body force")?,
        reference: v * (mu * k).sqrt(),
        detail: format!(
            "m_R = {m_r:.3} kg, v = {v:.3} m/s; simulated with the drive on {:.1} N ({}); Annex A speed (no cover) {:.3} m/s",
            row.peak_force_n.unwrap_or(f64::NAN),
            row.verdict,
            row.annex_a_max_speed_m_per_s.unwrap_or(f64::NAN),
        ),
    })
}

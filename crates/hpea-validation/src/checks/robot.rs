//! Robot arms from URDF (`hpea-robot`): the reflected mass and the mass matrix against
//! closed forms and against a computation that shares nothing with the composite-rigid-body
//! algorithm.

use hpea_robot::{Robot, Vector3};

use super::*;

const UR5E: &str = include_str!("../../../../robots/ur5e.urdf");
const PANDA: &str = include_str!("../../../../robots/panda.urdf");
const PAPER_ARM: &str = include_str!("../../../../robots/hpea-paper-arm.urdf");

fn inertial(mass: f64, x: f64, i_c: [f64; 3]) -> String {
    format!(
        r#"<inertial><origin xyz="{x} 0 0" rpy="0 0 0"/><mass value="{mass}"/><inertia ixx="{}" ixy="0" ixz="0" iyy="{}" iyz="0" izz="{}"/></inertial>"#,
        i_c[0], i_c[1], i_c[2]
    )
}

fn revolute(name: &str, parent: &str, child: &str, x: f64) -> String {
    format!(
        r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/><origin xyz="{x} 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3.2" upper="3.2" effort="1" velocity="1"/></joint>"#
    )
}

/// `Check::ReflectedMassSingleLink`: m = 2 kg, c = 0.3 m, I_c = 0.02 kg m^2 about z, the
/// point at d = 0.8 m pushed tangentially at q = 0.4 rad.
pub(crate) fn single_link() -> Result<Value, String> {
    let (m, c, i_c, d, q) = (2.0, 0.3, 0.02, 0.8, 0.4_f64);
    let urdf = format!(
        r#"<robot name="one"><link name="base"/><link name="arm">{}</link>{}</robot>"#,
        inertial(m, c, [0.001, i_c, i_c]),
        revolute("j", "base", "arm", 0.0)
    );
    let r = Robot::from_urdf_str(&urdf, &[]).map_err(|e| err(&e))?;
    let u = Vector3::new(-q.sin(), q.cos(), 0.0);
    let got = r
        .reflected_mass(&[q], "arm", &Vector3::new(d, 0.0, 0.0), &u)
        .map_err(|e| err(&e))?;
    Ok(Value::Against {
        value: got.reflected_mass_kg,
        reference: (i_c + m * c * c) / (d * d),
        detail: format!("m = {m} kg, c = {c} m, I_c = {i_c} kg m^2, d = {d} m"),
    })
}

/// `Check::ReflectedMassTwoLink`: a planar arm (axes z), links 0.5 and 0.4 m; the tip along
/// u = (0.6, 0.8, 0). Reference: `M(q)` of Spong, Hutchinson, Vidyasagar, *Robot Modeling
/// and Control* (2006), section 7.4.1, and the planar tip Jacobian, inverted by hand.
pub(crate) fn two_link(case: &Case) -> Result<Value, String> {
    let q = case
        .q_rad
        .as_deref()
        .filter(|q| q.len() == 2)
        .ok_or("case needs q_rad = [q1, q2]")?;
    let (m1, lc1, i1, l1) = (2.0, 0.25, 0.03, 0.5);
    let (m2, lc2, i2, l2) = (1.2, 0.2, 0.01, 0.4);
    let urdf = format!(
        r#"<robot name="two"><link name="base"/><link name="l1">{}</link><link name="l2">{}</link>{}{}</robot>"#,
        inertial(m1, lc1, [0.001, i1, i1]),
        inertial(m2, lc2, [0.001, i2, i2]),
        revolute("j1", "base", "l1", 0.0),
        revolute("j2", "l1", "l2", l1),
    );
    let r = Robot::from_urdf_str(&urdf, &[]).map_err(|e| err(&e))?;
    let u = [0.6, 0.8];
    let got = r
        .reflected_mass(
            q,
            "l2",
            &Vector3::new(l2, 0.0, 0.0),
            &Vector3::new(u[0], u[1], 0.0),
        )
        .map_err(|e| err(&e))?;
    let (c2, s1, c1) = (q[1].cos(), q[0].sin(), q[0].cos());
    let (s12, c12) = ((q[0] + q[1]).sin(), (q[0] + q[1]).cos());
    let m11 = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + i1 + i2;
    let m12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
    let m22 = m2 * lc2 * lc2 + i2;
    let j = [
        [-l1 * s1 - l2 * s12, -l2 * s12],
        [l1 * c1 + l2 * c12, l2 * c12],
    ];
    let jt_u = [
        j[0][0] * u[0] + j[1][0] * u[1],
        j[0][1] * u[0] + j[1][1] * u[1],
    ];
    let det = m11 * m22 - m12 * m12;
    let x = [
        (m22 * jt_u[0] - m12 * jt_u[1]) / det,
        (-m12 * jt_u[0] + m11 * jt_u[1]) / det,
    ];
    let reference = 1.0 / (jt_u[0] * x[0] + jt_u[1] * x[1]);
    Ok(Value::Against {
        value: got.reflected_mass_kg,
        reference,
        detail: format!("q = ({}, {}) rad, u = (0.6, 0.8, 0)", q[0], q[1]),
    })
}

/// `Check::MassMatrixKineticEnergy`: for fixed `(q, qdot)` pairs, `T = sum_l (m_l |v_c|^2 +
/// omega^T I_l omega) / 2` with `v_c` and `omega` from central differences (step 1e-6) of the
/// forward kinematics along `qdot`, against `qdot^T M(q) qdot / 2`. Returns the largest
/// relative difference.
pub(crate) fn kinetic_energy(case: &Case) -> Result<Value, String> {
    let text = match case.robot.as_deref() {
        Some("ur5e") => UR5E,
        Some("panda") => PANDA,
        other => {
            return Err(format!(
                "case needs robot = \"ur5e\" or \"panda\", got {other:?}"
            ))
        }
    };
    let r = Robot::from_urdf_str(text, &[]).map_err(|e| err(&e))?;
    let n = r.dof();
    // Deterministic configurations and velocities inside every joint's limits.
    let mut worst = 0.0_f64;
    for k in 0..4 {
        let q: Vec<f64> = (0..n)
            .map(|i| {
                let lim = r
                    .free_joints()
                    .nth(i)
                    .and_then(|j| j.limits)
                    .expect("limits");
                let t = 0.5 + 0.4 * ((1.7 * (i + 1) as f64 + 2.3 * k as f64).sin());
                lim.lower + t * (lim.upper - lim.lower)
            })
            .collect();
        let qd: Vec<f64> = (0..n)
            .map(|i| (0.9 * (i + 2) as f64 + 1.1 * k as f64).cos())
            .collect();
        let m = r.mass_matrix(&q).map_err(|e| err(&e))?;
        let qdv = hpea_robot::DMatrix::from_column_slice(n, 1, &qd);
        let t_crba = 0.5 * (qdv.transpose() * &m * &qdv)[(0, 0)];
        let h = 1e-6;
        let shifted = |s: f64| -> Result<Vec<hpea_robot::Isometry3<f64>>, String> {
            let qs: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + s * b).collect();
            r.link_poses(&qs).map_err(|e| err(&e))
        };
        let (plus, minus, at) = (shifted(h)?, shifted(-h)?, shifted(0.0)?);
        let mut t_fd = 0.0;
        for (l, link) in r.links.iter().enumerate() {
            let b = &link.mass;
            let com = |p: &hpea_robot::Isometry3<f64>| (p * nalgebra_point(&b.com_m)).coords;
            let v = (com(&plus[l]) - com(&minus[l])) / (2.0 * h);
            let w = (plus[l].rotation * minus[l].rotation.inverse()).scaled_axis() / (2.0 * h);
            let rot = at[l].rotation.to_rotation_matrix().into_inner();
            let i_world = rot * b.inertia_kg_m2 * rot.transpose();
            t_fd += 0.5 * b.mass_kg * v.norm_squared() + 0.5 * w.dot(&(i_world * w));
        }
        worst = worst.max(((t_crba - t_fd) / t_fd).abs());
    }
    Ok(Value::Number(
        worst,
        format!("{n} joints, 4 configurations, central differences with step 1e-6"),
    ))
}

fn nalgebra_point(v: &Vector3<f64>) -> hpea_robot::Point3<f64> {
    hpea_robot::Point3::from(*v)
}

/// `Check::ReflectedMassPaperArm`: the URDF at the paper's contact distance, pushed
/// tangentially at theta = 90 deg, against `ContactPointModel::equivalent_mass_kg` (eq. 30)
/// for the hybrid actuator with the paper's parameters.
pub(crate) fn paper_arm() -> Result<Value, String> {
    let r = Robot::from_urdf_str(PAPER_ARM, &[]).map_err(|e| err(&e))?;
    let p = ImpactParams::paper();
    let d = p.simulation.contact_distance_m;
    let got = r
        .reflected_mass(
            &[std::f64::consts::FRAC_PI_2],
            "arm",
            &Vector3::new(0.0, 0.0, -d),
            &Vector3::z(),
        )
        .map_err(|e| err(&e))?;
    let model = ContactPointModel::new(&p, Actuator::Hybrid).map_err(|e| err(&e))?;
    Ok(Value::Against {
        value: got.reflected_mass_kg,
        reference: model.equivalent_mass_kg,
        detail: format!("d_i = {d} m, eq. 30 (I_actuator + I_link)/d_i^2"),
    })
}

//! The reflected mass of real arms from their URDF (`robots/`): the UR5e-class arm's flange
//! along the base axes at a documented pose, with and without a 2 kg payload, and the paper's
//! one-joint HPEA arm beside eq. 30.
//!
//! [`hpea::robot::Robot`] computes `M(q)` by the composite-rigid-body algorithm and
//! `m_u = 1 / (u^T J M^-1 J^T u)` (Khatib 1995) at any point on any link along any direction.
//!
//! `cargo run --release -p hpea --example reflected_mass`

use hpea::impact::{Actuator, ContactPointModel, ImpactParams};
use hpea::robot::{MassProperties, Matrix3, Payload, Robot, Vector3};

const UR5E: &str = include_str!("../../../robots/ur5e.urdf");
const PAPER_ARM: &str = include_str!("../../../robots/hpea-paper-arm.urdf");

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let ur = Robot::from_urdf_str(UR5E, &[])?;
    // UR's "home" pose: upper arm up, forearm horizontal, tool pointing down.
    let h = std::f64::consts::FRAC_PI_2;
    let q = [0.0, -h, h, -h, -h, 0.0];
    let payload = ur.with_payload(&Payload {
        link: "tool0".into(),
        mass: MassProperties {
            mass_kg: 2.0,
            com_m: Vector3::new(0.0, 0.0, 0.05),
            inertia_kg_m2: Matrix3::zeros(),
        },
    })?;
    println!("UR5e-class arm at q = {q:?} rad, the flange (tool0 origin):");
    println!(
        "{:<10} {:>14} {:>22}",
        "direction", "m_u (kg)", "with 2 kg payload (kg)"
    );
    for (name, u) in [
        ("x", Vector3::x()),
        ("y", Vector3::y()),
        ("z", Vector3::z()),
    ] {
        let bare = ur.reflected_mass(&q, "tool0", &Vector3::zeros(), &u)?;
        let heavy = payload.reflected_mass(&q, "tool0", &Vector3::zeros(), &u)?;
        println!(
            "{name:<10} {:>14.4} {:>22.4}",
            bare.reflected_mass_kg, heavy.reflected_mass_kg
        );
    }

    let arm = Robot::from_urdf_str(PAPER_ARM, &[])?;
    let params = ImpactParams::paper();
    let d = params.simulation.contact_distance_m;
    let urdf = arm.reflected_mass(
        &[std::f64::consts::FRAC_PI_2],
        "arm",
        &Vector3::new(0.0, 0.0, -d),
        &Vector3::z(),
    )?;
    let eq30 = ContactPointModel::new(&params, Actuator::Hybrid)?.equivalent_mass_kg;
    println!();
    println!(
        "paper HPEA arm at d_i = {d} m: URDF {:.6} kg, eq. 30 {:.6} kg",
        urdf.reflected_mass_kg, eq30
    );
    Ok(())
}

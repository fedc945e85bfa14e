//! Example scenes, as pure data.
//!
//! * [`paper_single_link`]: the paper's set-up (Rouzbeh et al. 2019, section VII): one
//!   0.7 m link whose inertia about the joint is the paper's 0.068 kg m^2, and the
//!   constrained head touched by the cover at the tip.
//! * [`two_link_with_payload`]: a shoulder-elbow arm with a 1 kg payload sweeping past a
//!   standing person's hand, chest and head, each first reached by a different part.
//!
//! Both sweep in the x-y plane from the configured angle; `direction = +1` is
//! counter-clockwise seen from +z.

use hpea_iso15066::BodyRegion;

use crate::params::{
    BodyParams, BodyShape, LinkParams, LinkShape, PayloadParams, SceneParams, PAPER_LINK_MASS_KG,
};

/// The paper's single link and constrained head (this is [`SceneParams::default`]).
///
/// * Joint at the origin; the link starts at 0 deg, along +x.
/// * The link: a 0.7 m capsule of 0.03 m radius with a 10 mm cover of 25 kN/m, of mass
///   [`PAPER_LINK_MASS_KG`] (0.4038 kg), chosen so that its inertia about the joint is the
///   paper's `I_link = 0.068 kg m^2`
///   ([`PAPER_LINK_INERTIA_KG_M2`](crate::params::PAPER_LINK_INERTIA_KG_M2)).
/// * The head: `skull-and-forehead`, a constrained sphere of 0.1 m radius at
///   (-0.14, 0.7, 0) m. When the link points along +y (a +90 deg sweep), the cover
///   (outer radius 0.03 + 0.01 m) touches it side-on at the tip, 0.7 m along the link:
///   the contact's lever arm is 0.7 m and its normal is the link's direction of motion.
pub fn paper_single_link() -> SceneParams {
    SceneParams {
        base_position_m: [0.0, 0.0, 0.0],
        links: vec![LinkParams {
            mass_kg: Some(PAPER_LINK_MASS_KG),
            ..LinkParams::default()
        }],
        driven_joint: 0,
        payload: None,
        bodies: vec![BodyParams::default()],
    }
}

/// A two-link arm with a payload and a standing person in the cell.
///
/// * Joint 0 (the shoulder, driven) at the origin at 0 deg; link 0: a 0.4 m capsule of
///   0.04 m radius, 1.2 kg. Joint 1 (the elbow, held) at 30 deg; link 1: a 0.35 m capsule of
///   0.035 m radius, 0.8 kg. Both with a 10 mm cover of 25 kN/m.
/// * A 1.0 kg payload sphere of 0.05 m radius at the tip of link 1 (it carries link 1's
///   cover).
/// * The person, in the sweep plane (a top view through the arm's height; the positions
///   are chosen so that each body is first reached by a different part of the arm, not
///   from anthropometric data):
///   - `hand` (`hand-and-fingers`, free): a 0.05 m sphere at (0.52, 0.52, 0) m on the
///     payload's path, reached first, by the payload, about 0.72 m from the shoulder;
///   - `chest` (`chest`, free): a box 0.2 m deep (x), 0.16 m wide (y), 0.4 m high at
///     (-0.10, 0.55, 0) m, between the reach of link 0 and the payload's path, reached
///     next, by link 1 (the forearm);
///   - `head` (`skull-and-forehead`, constrained: against a wall): a 0.1 m sphere at
///     (-0.19, 0.11, 0) m, close to the shoulder, reached last, by link 0, with the
///     shortest lever arm and so the largest effective mass.
pub fn two_link_with_payload() -> SceneParams {
    let link = |length_m: f64, radius_m: f64, mass_kg: f64, joint_angle_deg: f64| LinkParams {
        length_m,
        shape: LinkShape::Capsule,
        radius_m,
        cover_thickness_m: 0.01,
        cover_stiffness_n_per_m: 25_000.0,
        mass_kg: Some(mass_kg),
        joint_angle_deg,
        ..LinkParams::default()
    };
    SceneParams {
        base_position_m: [0.0, 0.0, 0.0],
        links: vec![link(0.4, 0.04, 1.2, 0.0), link(0.35, 0.035, 0.8, 30.0)],
        driven_joint: 0,
        payload: Some(PayloadParams {
            mass_kg: 1.0,
            position_along_last_link_m: 0.35,
            radius_m: 0.05,
        }),
        bodies: vec![
            BodyParams {
                name: "hand".to_string(),
                region: BodyRegion::HandAndFingers,
                shape: BodyShape::Sphere,
                radius_m: 0.05,
                position_m: [0.52, 0.52, 0.0],
                constrained: false,
                ..BodyParams::default()
            },
            BodyParams {
                name: "chest".to_string(),
                region: BodyRegion::Chest,
                shape: BodyShape::Box,
                half_extents_m: [0.10, 0.08, 0.20],
                position_m: [-0.10, 0.55, 0.0],
                constrained: false,
                ..BodyParams::default()
            },
            BodyParams {
                name: "head".to_string(),
                region: BodyRegion::SkullAndForehead,
                shape: BodyShape::Sphere,
                radius_m: 0.1,
                position_m: [-0.19, 0.11, 0.0],
                constrained: true,
                ..BodyParams::default()
            },
        ],
    }
}

//! First contacts of the sweep.

use std::f64::consts::{PI, TAU};

use hpea_iso15066::{BodyRegion, ContactType};
use hpea_scene::{
    presets, BodyParams, BodyShape, ContactInfo, LinkParams, LinkShape, Scene, SceneError,
    SceneParams,
};

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn check_consistent(scene: &Scene, contacts: &[ContactInfo], max_sweep: f64) {
    let axis = scene.driven_joint_position_m();
    for w in contacts.windows(2) {
        assert!(w[0].sweep_angle_rad <= w[1].sweep_angle_rad);
    }
    for c in contacts {
        assert!((norm(c.normal) - 1.0).abs() < 1e-9, "{c:?}");
        assert!(c.sweep_angle_rad >= 0.0 && c.sweep_angle_rad <= max_sweep);
        let r = [c.point_m[0] - axis[0], c.point_m[1] - axis[1]];
        let d = (r[0] * r[0] + r[1] * r[1]).sqrt();
        assert!((c.contact_distance_m - d).abs() < 1e-12);
        assert!(c.lever_arm_m <= c.contact_distance_m + 1e-12);
        let m = scene.driven_inertia_kg_m2() / (c.lever_arm_m * c.lever_arm_m);
        assert!((c.effective_mass_kg - m).abs() <= 1e-12 * m);
        assert!(c.cover_radius_m > 0.0 && c.cover_stiffness_n_per_m > 0.0);
    }
}

#[test]
fn paper_head_is_hit_at_the_tip_after_a_quarter_turn() {
    let scene = Scene::new(&presets::paper_single_link()).unwrap();
    let contacts = scene.first_contacts(1.0, PI).unwrap();
    check_consistent(&scene, &contacts, PI);
    assert_eq!(contacts.len(), 1);
    let c = &contacts[0];
    assert_eq!(c.body, "head");
    assert_eq!(c.region, BodyRegion::SkullAndForehead);
    assert!(c.constrained);
    assert_eq!(c.contact_type(), ContactType::QuasiStatic);
    assert_eq!(c.link_index, Some(0));
    // The link starts along +x; the head sits beside the tip when the link points along +y.
    assert!(
        (c.sweep_angle_rad.to_degrees() - 90.0).abs() < 0.05,
        "{}",
        c.sweep_angle_rad.to_degrees()
    );
    assert!((c.lever_arm_m - 0.7).abs() < 0.007, "{}", c.lever_arm_m);
    assert!((c.contact_distance_m - 0.7).abs() < 0.007);
    let m = scene.driven_inertia_kg_m2() / (c.lever_arm_m * c.lever_arm_m);
    assert!((c.effective_mass_kg - m).abs() < 1e-12);
    assert!((c.effective_mass_kg - 0.068 / 0.49).abs() < 0.02 * 0.068 / 0.49);
    // On the cover's side at the tip, pushing along -x (the tip's direction of motion).
    assert!((c.point_m[0] + 0.04).abs() < 1e-6 && (c.point_m[1] - 0.7).abs() < 1e-6);
    assert!((c.normal[0] + 1.0).abs() < 1e-6);
    assert!((c.cover_radius_m - 0.04).abs() < 1e-12);
    assert_eq!(c.cover_stiffness_n_per_m, 25_000.0);
    assert_eq!(scene.first_contact(1.0, PI).unwrap().as_ref(), Some(c));
}

#[test]
fn the_wrong_direction_does_not_reach_the_head() {
    let scene = Scene::new(&presets::paper_single_link()).unwrap();
    assert!(scene.first_contacts(-1.0, PI).unwrap().is_empty());
    assert_eq!(scene.first_contact(-1.0, PI).unwrap(), None);
    // Going the long way round, it gets there from the other side.
    let c = scene.first_contact(-1.0, TAU).unwrap().unwrap();
    assert!(c.sweep_angle_rad > PI);
    assert!(c.normal[0] > 0.0);
    // And a sweep that stops short reaches nothing.
    assert!(scene
        .first_contacts(1.0, 80f64.to_radians())
        .unwrap()
        .is_empty());
}

#[test]
fn bodies_out_of_reach_are_absent() {
    let mut params = presets::paper_single_link();
    let far = |name: &str, position_m: [f64; 3]| BodyParams {
        name: name.to_string(),
        region: BodyRegion::Chest,
        position_m,
        constrained: false,
        ..BodyParams::default()
    };
    params.bodies.push(far("far", [3.0, 2.0, 0.0]));
    params.bodies.push(far("above", [0.0, 0.5, 0.5]));
    params.bodies.push(far("inside-the-reach", [0.0, 0.3, 0.0]));
    let scene = Scene::new(&params).unwrap();
    let contacts = scene.first_contacts(1.0, TAU).unwrap();
    check_consistent(&scene, &contacts, TAU);
    let names: Vec<&str> = contacts.iter().map(|c| c.body.as_str()).collect();
    // The body at 0.3 m on +y is reached before the head.
    assert_eq!(names, ["inside-the-reach", "head"]);
}

#[test]
fn two_link_sweep_reaches_hand_chest_and_head_in_order() {
    let scene = Scene::new(&presets::two_link_with_payload()).unwrap();
    let contacts = scene.first_contacts(1.0, PI).unwrap();
    check_consistent(&scene, &contacts, PI);
    let names: Vec<&str> = contacts.iter().map(|c| c.body.as_str()).collect();
    assert_eq!(names, ["hand", "chest", "head"]);
    let (hand, chest, head) = (&contacts[0], &contacts[1], &contacts[2]);
    // Each by a different part: the payload, the forearm, the upper arm.
    assert_eq!(hand.link_index, None);
    assert_eq!(chest.link_index, Some(1));
    assert_eq!(head.link_index, Some(0));
    assert!((hand.cover_radius_m - 0.06).abs() < 1e-12);
    assert!((chest.cover_radius_m - 0.045).abs() < 1e-12);
    assert!((head.cover_radius_m - 0.05).abs() < 1e-12);
    // Further from the shoulder means a longer lever arm and a smaller reflected mass.
    assert!(hand.lever_arm_m > chest.lever_arm_m && chest.lever_arm_m > head.lever_arm_m);
    assert!(hand.effective_mass_kg < chest.effective_mass_kg);
    assert!(chest.effective_mass_kg < head.effective_mass_kg);
    // The hand is hit head-on near the tip (0.72 m from the shoulder).
    assert!((hand.contact_distance_m - 0.72).abs() < 0.02);
    assert!(hand.lever_arm_m > 0.99 * hand.contact_distance_m);
    // The payload reflects the arm's 0.855 kg m^2 to well under 2 kg at the hand.
    assert!(hand.effective_mass_kg < 2.0);
    // Contact types follow the constraint.
    assert_eq!(hand.contact_type(), ContactType::Transient);
    assert_eq!(chest.contact_type(), ContactType::Transient);
    assert_eq!(head.contact_type(), ContactType::QuasiStatic);
    // Every contact pushes the body the way the arm moves (counter-clockwise).
    let axis = scene.driven_joint_position_m();
    for c in &contacts {
        let r = [c.point_m[0] - axis[0], c.point_m[1] - axis[1]];
        let along = -r[1] * c.normal[0] + r[0] * c.normal[1];
        assert!(along > 0.0, "{c:?}");
    }
}

#[test]
fn driving_the_elbow_sweeps_only_the_forearm() {
    let mut params = presets::two_link_with_payload();
    params.driven_joint = 1;
    let scene = Scene::new(&params).unwrap();
    let contacts = scene.first_contacts(1.0, TAU).unwrap();
    check_consistent(&scene, &contacts, TAU);
    assert!(contacts.iter().all(|c| c.link_index != Some(0)));
    let elbow = scene.driven_joint_position_m();
    assert!((elbow[0] - 0.4).abs() < 1e-12 && elbow[1].abs() < 1e-12);
}

#[test]
fn box_links_and_capsule_bodies_are_swept() {
    let params = SceneParams {
        base_position_m: [0.0, 0.0, 0.0],
        links: vec![LinkParams {
            length_m: 0.5,
            shape: LinkShape::Box,
            width_m: 0.06,
            height_m: 0.04,
            cover_thickness_m: 0.005,
            ..LinkParams::default()
        }],
        driven_joint: 0,
        payload: None,
        bodies: vec![BodyParams {
            name: "forearm".to_string(),
            region: BodyRegion::LowerArmAndWrist,
            shape: BodyShape::Capsule,
            radius_m: 0.04,
            half_height_m: 0.2,
            position_m: [0.0, -0.4, 0.0],
            constrained: false,
            ..BodyParams::default()
        }],
    };
    let scene = Scene::new(&params).unwrap();
    let c = scene.first_contact(-1.0, PI).unwrap().unwrap();
    check_consistent(&scene, std::slice::from_ref(&c), PI);
    // The box's leading face (0.03 + 0.005 m from its axis) touches the vertical capsule
    // (0.04 m, centred 0.4 m from the joint) when the link's axis passes 0.075 m from the
    // capsule's centre: the sweep stops short of 90 deg by asin(0.075 / 0.4), and the
    // lever arm is the distance along the link, sqrt(0.4^2 - 0.075^2).
    let expected = 90f64.to_radians() - (0.075f64 / 0.4).asin();
    assert!((c.sweep_angle_rad - expected).abs() < 1e-6, "{c:?}");
    let lever = (0.4f64 * 0.4 - 0.075 * 0.075).sqrt();
    assert!((c.lever_arm_m - lever).abs() < 1e-6);
    assert!((c.cover_radius_m - 0.025).abs() < 1e-12);
    assert_eq!(scene.first_contact(1.0, PI).unwrap(), None);
}

#[test]
fn a_body_overlapping_the_arm_at_the_start_is_an_error() {
    let mut params = presets::paper_single_link();
    params.bodies[0].position_m = [0.5, 0.05, 0.0];
    let scene = Scene::new(&params).unwrap();
    let err = scene.first_contacts(1.0, PI).unwrap_err();
    assert!(matches!(err, SceneError::StartsInContact { .. }), "{err}");
    assert!(err.to_string().contains("head"));
}

#[test]
fn bad_sweep_arguments_are_errors() {
    let scene = Scene::new(&presets::paper_single_link()).unwrap();
    for d in [0.0, 0.5, -2.0, f64::NAN, f64::INFINITY] {
        let err = scene.first_contacts(d, PI).unwrap_err();
        assert_eq!(err.field(), Some("direction"), "{err}");
    }
    for m in [0.0, -1.0, 7.0, f64::NAN, f64::INFINITY] {
        let err = scene.first_contacts(1.0, m).unwrap_err();
        assert_eq!(err.field(), Some("max_sweep_rad"), "{err}");
        assert!(err.to_string().contains("(0, 2 pi]"));
    }
}

#[test]
fn builds_are_deterministic() {
    for params in [
        presets::paper_single_link(),
        presets::two_link_with_payload(),
    ] {
        let a = Scene::new(&params).unwrap();
        let b = Scene::new(&params).unwrap();
        for d in [1.0, -1.0] {
            let ca = a.first_contacts(d, TAU).unwrap();
            let cb = b.first_contacts(d, TAU).unwrap();
            assert_eq!(ca, cb);
            // Bit for bit.
            for (x, y) in ca.iter().zip(&cb) {
                assert_eq!(x.sweep_angle_rad.to_bits(), y.sweep_angle_rad.to_bits());
                assert_eq!(x.point_m.map(f64::to_bits), y.point_m.map(f64::to_bits));
            }
        }
        assert_eq!(a.driven_inertia_kg_m2(), b.driven_inertia_kg_m2());
        assert_eq!(a.summary(), b.summary());
        assert_eq!(a.outline(), b.outline());
    }
}

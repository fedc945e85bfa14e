//! Driven inertia and kinematics against hand-computed values.

use hpea_scene::{
    presets, BodyParams, LinkParams, LinkShape, PayloadParams, Scene, SceneParams,
    PAPER_LINK_INERTIA_KG_M2, PAPER_LINK_MASS_KG,
};

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-12)
}

/// A box link of `mass_kg`, `side_m` square cross-section, no cover.
fn bar(length_m: f64, side_m: f64, mass_kg: f64, joint_angle_deg: f64) -> LinkParams {
    LinkParams {
        length_m,
        shape: LinkShape::Box,
        width_m: side_m,
        height_m: side_m,
        cover_thickness_m: 0.0,
        mass_kg: Some(mass_kg),
        joint_angle_deg,
        ..LinkParams::default()
    }
}

fn scene(links: Vec<LinkParams>, driven_joint: usize, payload: Option<PayloadParams>) -> Scene {
    Scene::new(&SceneParams {
        base_position_m: [0.3, -0.2, 0.1],
        links,
        driven_joint,
        payload,
        bodies: vec![],
    })
    .expect("valid scene")
}

#[test]
fn paper_link_has_the_papers_inertia() {
    let s = Scene::new(&presets::paper_single_link()).unwrap();
    assert!(close(
        s.driven_inertia_kg_m2(),
        PAPER_LINK_INERTIA_KG_M2,
        1e-9
    ));
    let summary = s.summary();
    assert!(close(summary.links[0].mass_kg, PAPER_LINK_MASS_KG, 1e-12));
    assert!((0.39..0.42).contains(&summary.links[0].mass_kg));
    // A thin rod of the same inertia would weigh 3 I / L^2.
    assert!(summary.links[0].mass_kg < 3.0 * 0.068 / 0.49);
    assert_eq!(SceneParams::default(), presets::paper_single_link());
}

#[test]
fn thin_rod_is_m_l_squared_over_three() {
    // A thin box: I = m (L^2 + w^2) / 12 + m (L/2)^2 = m L^2 / 3 + m w^2 / 12.
    let (l, w, m) = (1.2, 1e-3, 2.5);
    let s = scene(vec![bar(l, w, m, 37.0)], 0, None);
    assert!(close(s.driven_inertia_kg_m2(), m * l * l / 3.0, 1e-6));
    assert!(close(
        s.driven_inertia_kg_m2(),
        m * (l * l + w * w) / 12.0 + m * l * l / 4.0,
        1e-12
    ));
    // A thin capsule is close to the rod too (its ends stick out by the radius).
    let capsule = LinkParams {
        length_m: l,
        radius_m: 1e-3,
        mass_kg: Some(m),
        ..LinkParams::default()
    };
    let s = scene(vec![capsule], 0, None);
    assert!(close(s.driven_inertia_kg_m2(), m * l * l / 3.0, 5e-3));
}

#[test]
fn density_gives_the_mass() {
    let link = LinkParams {
        length_m: 0.5,
        shape: LinkShape::Box,
        width_m: 0.04,
        height_m: 0.02,
        density_kg_per_m3: 2700.0,
        mass_kg: None,
        ..LinkParams::default()
    };
    let s = scene(vec![link], 0, None);
    let m = 2700.0 * 0.5 * 0.04 * 0.02;
    assert!(close(s.summary().links[0].mass_kg, m, 1e-12));
    let i = m * (0.5f64.powi(2) + 0.04f64.powi(2)) / 12.0 + m * 0.25f64.powi(2);
    assert!(close(s.driven_inertia_kg_m2(), i, 1e-12));
}

#[test]
fn point_like_payload_is_m_d_squared() {
    let (mp, d) = (2.0, 0.45);
    let payload = PayloadParams {
        mass_kg: mp,
        position_along_last_link_m: d,
        radius_m: 1e-3,
    };
    let s = scene(vec![bar(0.6, 1e-3, 1e-6, 0.0)], 0, Some(payload));
    assert!(close(s.driven_inertia_kg_m2(), mp * d * d, 1e-5));

    // A solid sphere: 2/5 m r^2 + m d^2, plus the link.
    let payload = PayloadParams {
        mass_kg: mp,
        position_along_last_link_m: d,
        radius_m: 0.1,
    };
    let (l, w, ml) = (0.6, 0.01, 0.5);
    let s = scene(vec![bar(l, w, ml, 0.0)], 0, Some(payload));
    let link = ml * (l * l + w * w) / 12.0 + ml * l * l / 4.0;
    let sphere = 0.4 * mp * 0.01 + mp * d * d;
    assert!(close(s.driven_inertia_kg_m2(), link + sphere, 1e-12));
    assert!(close(s.summary().arm_mass_kg, ml + mp, 1e-12));
}

#[test]
fn two_links_use_the_parallel_axis_theorem() {
    let (l0, l1, m0, m1, w) = (0.4, 0.35, 1.5, 0.8, 1e-3);
    for elbow_deg in [0.0f64, 30.0, 90.0, -120.0] {
        let s = scene(
            vec![bar(l0, w, m0, 15.0), bar(l1, w, m1, elbow_deg)],
            0,
            None,
        );
        let c = elbow_deg.to_radians().cos();
        // Link 1's centre of mass from the shoulder: |E + L1/2 u|^2.
        let com2 = l0 * l0 + l1 * l1 / 4.0 + l0 * l1 * c;
        let expected = m0 * l0 * l0 / 3.0 + m1 * l1 * l1 / 12.0 + m1 * com2;
        assert!(
            close(s.driven_inertia_kg_m2(), expected, 1e-5),
            "elbow {elbow_deg}: {} vs {expected}",
            s.driven_inertia_kg_m2()
        );
        // Driving the elbow moves link 1 only.
        let s = scene(
            vec![bar(l0, w, m0, 15.0), bar(l1, w, m1, elbow_deg)],
            1,
            None,
        );
        assert!(close(s.driven_inertia_kg_m2(), m1 * l1 * l1 / 3.0, 1e-5));
    }
}

#[test]
fn forward_kinematics_places_the_links() {
    let base = [0.3, -0.2, 0.1];
    let (a0, a1, a2) = (20.0f64, 45.0f64, -100.0f64);
    let (l0, l1, l2) = (0.5, 0.3, 0.2);
    let s = scene(
        vec![
            bar(l0, 0.02, 1.0, a0),
            bar(l1, 0.02, 1.0, a1),
            bar(l2, 0.02, 1.0, a2),
        ],
        1,
        None,
    );
    let mut angle = 0.0f64;
    let mut p = base;
    let joints = s.joint_positions_m();
    let ends = s.link_end_positions_m();
    for (i, (l, a)) in [(l0, a0), (l1, a1), (l2, a2)].into_iter().enumerate() {
        for k in 0..3 {
            assert!((joints[i][k] - p[k]).abs() < 1e-12, "joint {i}: {joints:?}");
        }
        angle += a.to_radians();
        p = [p[0] + l * angle.cos(), p[1] + l * angle.sin(), p[2]];
        for k in 0..3 {
            assert!((ends[i][k] - p[k]).abs() < 1e-12, "end {i}: {ends:?}");
        }
        let world = s.summary().links[i].world_angle_deg;
        let wrapped = (angle.to_degrees() + 180.0).rem_euclid(360.0) - 180.0;
        assert!(
            (world - wrapped).abs() < 1e-9,
            "link {i}: {world} vs {wrapped}"
        );
    }
    assert_eq!(s.driven_joint_position_m(), joints[1]);
    let summary = s.summary();
    assert!(!summary.links[0].moves_with_driven_joint);
    assert!(summary.links[1].moves_with_driven_joint);
    assert!(summary.links[2].moves_with_driven_joint);
    // Joint chain in rapier: a fixed base and three dynamic links.
    assert_eq!(s.rigid_bodies().len(), 4);
    assert_eq!(s.multibody_joints().multibodies().count(), 1);
}

#[test]
fn summary_serialises() {
    let s = Scene::new(&presets::two_link_with_payload()).unwrap();
    let summary = s.summary();
    assert_eq!(summary.links.len(), 2);
    assert_eq!(summary.bodies.len(), 3);
    assert!(summary.payload.is_some());
    assert!(close(summary.arm_mass_kg, 1.2 + 0.8 + 1.0, 1e-12));
    assert!(close(
        summary.driven_inertia_kg_m2,
        s.driven_inertia_kg_m2(),
        0.0
    ));
    let json = serde_json::to_string(&summary).unwrap();
    assert!(json.contains("\"region\":\"skull-and-forehead\""));
    assert!(json.contains("\"contact_type\":\"quasi-static\""));
    assert!(json.contains("rapier3d-f64"));
    // Annex A effective mass of the head region, from hpea-iso15066.
    let head = summary.bodies.iter().find(|b| b.name == "head").unwrap();
    assert!(head.annex_a_effective_mass_kg > 0.0);
    let _ = BodyParams::default();
}

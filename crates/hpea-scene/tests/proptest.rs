//! `Scene::new` and `first_contacts` never panic on valid-range parameters, and what they
//! return is consistent.

use hpea_iso15066::BodyRegion;
use hpea_scene::{
    BodyParams, BodyShape, LinkParams, LinkShape, PayloadParams, Scene, SceneError, SceneParams,
};
use proptest::prelude::*;

fn link(size: std::ops::Range<f64>) -> impl Strategy<Value = LinkParams> {
    (
        0.05f64..1.5,
        any::<bool>(),
        size.clone(),
        size.clone(),
        size,
        0.0f64..0.03,
        prop::option::of(0.01f64..20.0),
        -360.0f64..360.0,
    )
        .prop_map(
            |(length_m, is_box, radius_m, width_m, height_m, cover, mass_kg, angle)| LinkParams {
                length_m,
                shape: if is_box {
                    LinkShape::Box
                } else {
                    LinkShape::Capsule
                },
                radius_m,
                width_m,
                height_m,
                cover_thickness_m: cover,
                mass_kg,
                joint_angle_deg: angle,
                ..LinkParams::default()
            },
        )
}

fn body(size: std::ops::Range<f64>) -> impl Strategy<Value = BodyParams> {
    (
        0usize..3,
        0usize..BodyRegion::ALL.len(),
        size.clone(),
        [size.clone(), size.clone(), size],
        0.0f64..0.3,
        // Polar position about the base as a fraction of the arm's reach, angle, z.
        [0.0f64..1.3, -3.2f64..3.2, -0.3f64..0.3],
        any::<bool>(),
    )
        .prop_map(
            |(shape, region, radius_m, half_extents_m, half_height_m, position_m, constrained)| {
                BodyParams {
                    name: String::new(),
                    region: BodyRegion::ALL[region],
                    shape: [BodyShape::Sphere, BodyShape::Capsule, BodyShape::Box][shape],
                    radius_m,
                    half_extents_m,
                    half_height_m,
                    position_m,
                    constrained,
                }
            },
        )
}

fn scene(size: std::ops::Range<f64>) -> impl Strategy<Value = SceneParams> {
    (
        [-1.0f64..1.0, -1.0f64..1.0, -0.1f64..0.1],
        prop::collection::vec(link(size.clone()), 1..=3),
        0usize..3,
        prop::option::of((0.01f64..5.0, 0.0f64..=1.0, size.clone())),
        prop::collection::vec(body(size), 0..=4),
    )
        .prop_map(|(base, links, driven, payload, mut bodies)| {
            let reach: f64 = links.iter().map(|l| l.length_m).sum();
            for (i, b) in bodies.iter_mut().enumerate() {
                b.name = format!("body {i}");
                let [r, angle, z] = b.position_m;
                b.position_m = [
                    base[0] + r * reach * angle.cos(),
                    base[1] + r * reach * angle.sin(),
                    base[2] + z,
                ];
            }
            let last = links.last().map_or(0.1, |l| l.length_m);
            SceneParams {
                base_position_m: base,
                driven_joint: driven % links.len(),
                links,
                payload: payload.map(|(mass_kg, at, radius_m)| PayloadParams {
                    mass_kg,
                    position_along_last_link_m: at * last,
                    radius_m,
                }),
                bodies,
            }
        })
}

fn check(params: &SceneParams, direction: f64, max_sweep: f64) {
    params
        .validate()
        .expect("the strategy makes valid parameters");
    let scene = Scene::new(params).expect("valid parameters build");
    let inertia = scene.driven_inertia_kg_m2();
    assert!(inertia.is_finite() && inertia > 0.0);
    let _ = scene.outline_at(max_sweep);
    let _ = scene.summary();
    match scene.first_contacts(direction, max_sweep) {
        Ok(contacts) => {
            for w in contacts.windows(2) {
                assert!(w[0].sweep_angle_rad <= w[1].sweep_angle_rad);
            }
            for c in &contacts {
                let n = c.normal;
                let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
                assert!((len - 1.0).abs() < 1e-6, "{c:?}");
                assert!(c.sweep_angle_rad > 0.0 && c.sweep_angle_rad <= max_sweep);
                assert!(c.point_m.iter().all(|x| x.is_finite()));
                assert!(c.lever_arm_m <= c.contact_distance_m + 1e-9);
                assert!(c.effective_mass_kg > 0.0);
            }
            let mut names: Vec<&str> = contacts.iter().map(|c| c.body.as_str()).collect();
            names.sort_unstable();
            names.dedup();
            assert_eq!(names.len(), contacts.len());
        }
        Err(SceneError::StartsInContact { .. }) => {}
        Err(other) => panic!("unexpected error: {other}"),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn realistic_scenes_never_panic(
        params in scene(0.005..0.3),
        ccw in any::<bool>(),
        max_sweep in 0.01f64..std::f64::consts::TAU,
    ) {
        check(&params, if ccw { 1.0 } else { -1.0 }, max_sweep);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    /// Features down to the 1 mm minimum: the finest sweep steps.
    #[test]
    fn tiny_features_never_panic(
        params in scene(0.001..0.01),
        max_sweep in 0.01f64..1.0,
    ) {
        check(&params, 1.0, max_sweep);
    }
}

//! Top-view (x-y) outlines of the scene, for plotting elsewhere.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use hpea_iso15066::BodyRegion;
use rapier3d::math::{Pose, Rotation, Vector};
use serde::Serialize;

use crate::params::{BodyShape, LinkShape};
use crate::scene::Scene;

/// Points per half circle of a rounded outline.
const ARC_POINTS: usize = 16;

/// What an [`OutlineItem`] draws.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
#[non_exhaustive]
pub enum OutlineKind {
    /// A link's covered shape.
    Link {
        /// Index from the base.
        index: usize,
        /// Whether it moves with the driven joint.
        moving: bool,
    },
    /// The payload's covered sphere.
    Payload,
    /// A body of the person.
    Body {
        /// Its body region.
        region: BodyRegion,
        /// Whether it is constrained.
        constrained: bool,
    },
}

/// One closed outline: the last point repeats the first.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct OutlineItem {
    /// `link 0`, `payload`, or the body's name.
    pub label: String,
    /// What it is.
    pub kind: OutlineKind,
    /// The closed polyline, world x-y, in m.
    pub points_m: Vec<(f64, f64)>,
}

/// The top view of a scene ([`Scene::outline`], [`Scene::outline_at`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct SceneOutline {
    /// The driven joint's rotation from its configured angle, in rad.
    pub angle_offset_rad: f64,
    /// Links, then the payload, then the bodies.
    pub items: Vec<OutlineItem>,
    /// World x-y of the driven joint, in m.
    pub driven_joint_m: (f64, f64),
    /// World x-y of every joint, from the base outwards, in m (joints distal to the driven
    /// one rotated by the offset).
    pub joints_m: Vec<(f64, f64)>,
}

fn arc(center: (f64, f64), radius: f64, from: f64, to: f64, out: &mut Vec<(f64, f64)>) {
    let n = ((to - from).abs() / PI * ARC_POINTS as f64).ceil().max(1.0) as usize;
    for k in 0..=n {
        let a = from + (to - from) * k as f64 / n as f64;
        out.push((center.0 + radius * a.cos(), center.1 + radius * a.sin()));
    }
}

/// A rectangle of half extents `(hx, hy)` about the origin with corners rounded by `r`
/// (the Minkowski sum of the rectangle and a disc), counter-clockwise.
fn rounded_rectangle(hx: f64, hy: f64, r: f64) -> Vec<(f64, f64)> {
    let mut pts = Vec::new();
    if r > 0.0 {
        arc((hx, -hy), r, -FRAC_PI_2, 0.0, &mut pts);
        arc((hx, hy), r, 0.0, FRAC_PI_2, &mut pts);
        arc((-hx, hy), r, FRAC_PI_2, PI, &mut pts);
        arc((-hx, -hy), r, PI, 1.5 * PI, &mut pts);
    } else {
        pts.extend([(hx, -hy), (hx, hy), (-hx, hy), (-hx, -hy)]);
    }
    pts
}

fn circle(radius: f64) -> Vec<(f64, f64)> {
    let mut pts = Vec::new();
    arc((0.0, 0.0), radius, 0.0, TAU, &mut pts);
    pts.pop();
    pts
}

/// Local outline points placed by `pose`, projected on x-y and closed.
fn place(local: Vec<(f64, f64)>, pose: &Pose) -> Vec<(f64, f64)> {
    let mut pts: Vec<(f64, f64)> = local
        .into_iter()
        .map(|(x, y)| {
            let p = pose.transform_point(Vector::new(x, y, 0.0));
            (p.x, p.y)
        })
        .collect();
    if let Some(&first) = pts.first() {
        pts.push(first);
    }
    pts
}

impl Scene {
    /// The top view at the configured angles: [`Scene::outline_at`]`(0.0)`.
    pub fn outline(&self) -> SceneOutline {
        self.outline_at(0.0)
    }

    /// The top view with the driven joint rotated by `angle_offset_rad` about +z from its
    /// configured angle (for a contact of a sweep in `direction`, pass
    /// `direction * contact.sweep_angle_rad`): a closed polyline for each link's covered
    /// shape, the payload and each body (spheres and z capsules as circles, boxes as
    /// rectangles). A non-finite offset is taken as 0.
    pub fn outline_at(&self, angle_offset_rad: f64) -> SceneOutline {
        let offset = if angle_offset_rad.is_finite() {
            angle_offset_rad
        } else {
            0.0
        };
        let axis = self.driven_joint_point();
        let turn = Pose::from_translation(axis)
            * Pose::from_rotation(Rotation::from_rotation_z(offset))
            * Pose::from_translation(-axis);
        let driven = self.params.driven_joint;
        let moved = |pose: Pose, moving: bool| if moving { turn * pose } else { pose };

        let mut items = Vec::new();
        for (i, (link, p)) in self.links.iter().zip(&self.params.links).enumerate() {
            let body_pose = moved(*self.bodies[link.body].position(), i >= driven);
            let r = p.cover_thickness_m;
            let local = match p.shape {
                LinkShape::Capsule => {
                    let outer = p.radius_m + r;
                    let mut pts = Vec::new();
                    arc((p.length_m, 0.0), outer, -FRAC_PI_2, FRAC_PI_2, &mut pts);
                    arc((0.0, 0.0), outer, FRAC_PI_2, 1.5 * PI, &mut pts);
                    pts
                }
                LinkShape::Box => {
                    let half = p.length_m / 2.0;
                    rounded_rectangle(half, p.width_m / 2.0, r)
                        .into_iter()
                        .map(|(x, y)| (x + half, y))
                        .collect()
                }
            };
            items.push(OutlineItem {
                label: format!("link {i}"),
                kind: OutlineKind::Link {
                    index: i,
                    moving: i >= driven,
                },
                points_m: place(local, &body_pose),
            });
        }
        if let (Some(handle), Some(p)) = (self.payload, &self.params.payload) {
            let pose = turn * *self.colliders[handle].position();
            let last = &self.params.links[self.params.links.len() - 1];
            items.push(OutlineItem {
                label: "payload".to_string(),
                kind: OutlineKind::Payload,
                points_m: place(circle(p.radius_m + last.cover_thickness_m), &pose),
            });
        }
        for (person, b) in self.person.iter().zip(&self.params.bodies) {
            let pose = *self.colliders[person.collider].position();
            let local = match b.shape {
                BodyShape::Sphere | BodyShape::Capsule => circle(b.radius_m),
                BodyShape::Box => rounded_rectangle(b.half_extents_m[0], b.half_extents_m[1], 0.0),
            };
            items.push(OutlineItem {
                label: b.name.clone(),
                kind: OutlineKind::Body {
                    region: b.region,
                    constrained: b.constrained,
                },
                points_m: place(local, &pose),
            });
        }

        let joints_m = (0..self.links.len())
            .map(|i| {
                let p = self.joint_point(i);
                let p = if i > driven {
                    turn.transform_point(p)
                } else {
                    p
                };
                (p.x, p.y)
            })
            .collect();
        SceneOutline {
            angle_offset_rad: offset,
            items,
            driven_joint_m: (axis.x, axis.y),
            joints_m,
        }
    }
}

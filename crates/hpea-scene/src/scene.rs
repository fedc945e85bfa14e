//! Building the rapier scene, the driven inertia and the summary.

use hpea_iso15066::{region_data, BodyRegion, ContactType};
use rapier3d::dynamics::{
    MassProperties, MultibodyJointHandle, MultibodyJointSet, RevoluteJointBuilder,
    RigidBodyBuilder, RigidBodyHandle, RigidBodySet,
};
use rapier3d::geometry::{ColliderBuilder, ColliderHandle, ColliderSet, SharedShape};
use rapier3d::math::{Matrix, Pose, Real, Vector};
use serde::Serialize;

use crate::error::SceneError;
use crate::params::{BodyShape, LinkShape, SceneParams};

/// A part of the arm that moves with the driven joint.
#[derive(Debug, Clone)]
pub(crate) struct MovingPart {
    /// `link 2`, `payload`.
    pub label: String,
    pub collider: ColliderHandle,
    /// `None` for the payload.
    pub link_index: Option<usize>,
    /// Outer radius of the covered part at a contact (capsule: radius + cover; box: half
    /// height + cover; payload: radius + cover).
    pub cover_radius_m: f64,
    pub cover_stiffness_n_per_m: f64,
    /// Smallest half dimension of the contact shape, for the sweep step.
    pub min_feature_m: f64,
}

/// A body of the person.
#[derive(Debug, Clone)]
pub(crate) struct PersonPart {
    pub collider: ColliderHandle,
    pub min_feature_m: f64,
}

/// A link of the chain.
#[derive(Debug, Clone)]
pub(crate) struct LinkPart {
    pub body: RigidBodyHandle,
    pub collider: ColliderHandle,
}

/// The arm and the person, built in rapier (f64): see the crate documentation.
///
/// The rapier sets are kept as built (links at their configured joint angles) and can be
/// read through [`Scene::rigid_bodies`], [`Scene::colliders`] and
/// [`Scene::multibody_joints`]; the sweep never modifies them.
#[derive(Debug, Clone)]
pub struct Scene {
    pub(crate) params: SceneParams,
    pub(crate) bodies: RigidBodySet,
    pub(crate) colliders: ColliderSet,
    pub(crate) multibody_joints: MultibodyJointSet,
    pub(crate) links: Vec<LinkPart>,
    pub(crate) payload: Option<ColliderHandle>,
    pub(crate) moving: Vec<MovingPart>,
    pub(crate) person: Vec<PersonPart>,
    pub(crate) driven_inertia_kg_m2: f64,
}

/// Core (uncovered) mass properties of a link, in the collider's frame.
fn link_mass_properties(link: &crate::params::LinkParams) -> MassProperties {
    let rho = link.density_kg_per_m3;
    let mut mp = match link.shape {
        LinkShape::Capsule => MassProperties::from_capsule(
            rho,
            Vector::ZERO,
            Vector::new(link.length_m, 0.0, 0.0),
            link.radius_m,
        ),
        LinkShape::Box => MassProperties::from_cuboid(
            rho,
            Vector::new(link.length_m / 2.0, link.width_m / 2.0, link.height_m / 2.0),
        ),
    };
    if let Some(m) = link.mass_kg {
        mp.set_mass(m, true);
    }
    mp
}

/// Inertia about the world z axis through `axis_point` of a collider's mass properties.
pub(crate) fn inertia_about_z(mp: &MassProperties, pose: &Pose, axis_point: Vector) -> f64 {
    let rot = Matrix::from_quat(pose.rotation);
    let world = rot * mp.reconstruct_inertia_matrix() * rot.transpose();
    let com = pose.transform_point(mp.local_com);
    let d = com - axis_point;
    world.z_axis.z + mp.mass() * (d.x * d.x + d.y * d.y)
}

fn to_array(v: Vector) -> [f64; 3] {
    [v.x, v.y, v.z]
}

impl Scene {
    /// Validates `params` ([`SceneParams::validate`]) and builds the scene: a fixed base body
    /// at `base_position_m`, one dynamic rigid body per link joined by revolute multibody
    /// joints about z, forward kinematics at the configured joint angles, the link colliders
    /// (inflated by the cover), the payload collider on the last link and one static
    /// collider per body of the person.
    ///
    /// # Errors
    /// [`SceneError::InvalidParameter`] for the first bad value;
    /// [`SceneError::Build`] if rapier refuses the chain (not expected).
    pub fn new(params: &SceneParams) -> Result<Scene, SceneError> {
        params.validate()?;

        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let mut multibody_joints = MultibodyJointSet::new();

        let base_position = Vector::from_array(params.base_position_m);
        let base = bodies.insert(RigidBodyBuilder::fixed().translation(base_position));

        let mut links = Vec::with_capacity(params.links.len());
        let mut moving = Vec::new();
        let mut parent = base;
        let mut anchor = Vector::ZERO;
        let mut last_joint: Option<MultibodyJointHandle> = None;
        for (i, link) in params.links.iter().enumerate() {
            let body = bodies.insert(RigidBodyBuilder::dynamic().can_sleep(false));
            let cover = link.cover_thickness_m;
            let (builder, cover_radius_m, min_feature_m) = match link.shape {
                LinkShape::Capsule => {
                    let shape = SharedShape::capsule(
                        Vector::ZERO,
                        Vector::new(link.length_m, 0.0, 0.0),
                        link.radius_m + cover,
                    );
                    (
                        ColliderBuilder::new(shape),
                        link.radius_m + cover,
                        link.radius_m + cover,
                    )
                }
                LinkShape::Box => {
                    let (hx, hy, hz) =
                        (link.length_m / 2.0, link.width_m / 2.0, link.height_m / 2.0);
                    let shape = if cover > 0.0 {
                        SharedShape::round_cuboid(hx, hy, hz, cover)
                    } else {
                        SharedShape::cuboid(hx, hy, hz)
                    };
                    (
                        ColliderBuilder::new(shape).translation(Vector::new(hx, 0.0, 0.0)),
                        hz + cover,
                        hx.min(hy).min(hz) + cover,
                    )
                }
            };
            let collider = colliders.insert_with_parent(
                builder.mass_properties(link_mass_properties(link)).build(),
                body,
                &mut bodies,
            );
            let joint = RevoluteJointBuilder::new(Vector::Z)
                .local_anchor1(anchor)
                .local_anchor2(Vector::ZERO)
                .contacts_enabled(false);
            let handle = multibody_joints
                .insert(parent, body, joint, false)
                .ok_or_else(|| SceneError::Build(format!("joint {i} was refused")))?;
            last_joint = Some(handle);
            links.push(LinkPart { body, collider });
            if i >= params.driven_joint {
                moving.push(MovingPart {
                    label: format!("link {i}"),
                    collider,
                    link_index: Some(i),
                    cover_radius_m,
                    cover_stiffness_n_per_m: link.cover_stiffness_n_per_m,
                    min_feature_m,
                });
            }
            parent = body;
            anchor = Vector::new(link.length_m, 0.0, 0.0);
        }

        let last = params.links.len() - 1;
        let payload = match &params.payload {
            Some(p) => {
                let link = &params.links[last];
                let radius = p.radius_m + link.cover_thickness_m;
                let mut mp = MassProperties::from_ball(1.0, p.radius_m);
                mp.set_mass(p.mass_kg, true);
                let collider = colliders.insert_with_parent(
                    ColliderBuilder::ball(radius)
                        .translation(Vector::new(p.position_along_last_link_m, 0.0, 0.0))
                        .mass_properties(mp)
                        .build(),
                    links[last].body,
                    &mut bodies,
                );
                moving.push(MovingPart {
                    label: "payload".to_string(),
                    collider,
                    link_index: None,
                    cover_radius_m: radius,
                    cover_stiffness_n_per_m: link.cover_stiffness_n_per_m,
                    min_feature_m: radius,
                });
                Some(collider)
            }
            None => None,
        };

        // Forward kinematics. The root starts as a free joint (6 dofs) and becomes fixed,
        // leaving one dof per revolute joint, only in the first `forward_kinematics`: only
        // then do the generalised coordinates line up with the joints.
        let last_joint = last_joint.ok_or_else(|| SceneError::Build("no joint".into()))?;
        let (multibody, _) = multibody_joints
            .get_mut(last_joint)
            .ok_or_else(|| SceneError::Build("the multibody was not found".into()))?;
        multibody.forward_kinematics(&bodies, true);
        if multibody.ndofs() != params.links.len() {
            return Err(SceneError::Build(format!(
                "the chain has {} degrees of freedom, expected {}",
                multibody.ndofs(),
                params.links.len()
            )));
        }
        let mut displacement: Vec<Real> = vec![0.0; multibody.ndofs()];
        for mb_link in multibody.links() {
            if mb_link.is_root() {
                continue;
            }
            let Some(i) = links
                .iter()
                .position(|l| l.body == mb_link.rigid_body_handle())
            else {
                return Err(SceneError::Build("a chain link has no body".into()));
            };
            let dof = mb_link.assembly_id();
            if dof >= displacement.len() {
                return Err(SceneError::Build(
                    "a joint coordinate is out of range".into(),
                ));
            }
            displacement[dof] = params.links[i].joint_angle_deg.to_radians();
        }
        multibody.apply_displacements(&displacement);
        multibody.forward_kinematics(&bodies, true);
        multibody.update_rigid_bodies(&mut bodies, true);

        // Attached colliders follow their bodies when a pipeline steps; no pipeline runs
        // here, so place them now.
        let attached: Vec<ColliderHandle> =
            links.iter().map(|l| l.collider).chain(payload).collect();
        for handle in attached {
            let Some(collider) = colliders.get(handle) else {
                continue;
            };
            let (Some(parent), Some(local)) = (collider.parent(), collider.position_wrt_parent())
            else {
                continue;
            };
            let pose = *bodies[parent].position() * *local;
            if let Some(collider) = colliders.get_mut(handle) {
                collider.set_position(pose);
            }
        }

        let person = params
            .bodies
            .iter()
            .map(|b| {
                let (builder, min_feature_m) = match b.shape {
                    BodyShape::Sphere => (ColliderBuilder::ball(b.radius_m), b.radius_m),
                    BodyShape::Capsule => (
                        ColliderBuilder::capsule_z(b.half_height_m, b.radius_m),
                        b.radius_m,
                    ),
                    BodyShape::Box => {
                        let [hx, hy, hz] = b.half_extents_m;
                        (ColliderBuilder::cuboid(hx, hy, hz), hx.min(hy).min(hz))
                    }
                };
                let collider = colliders.insert(
                    builder
                        .translation(Vector::from_array(b.position_m))
                        .build(),
                );
                PersonPart {
                    collider,
                    min_feature_m,
                }
            })
            .collect();

        let mut scene = Scene {
            params: params.clone(),
            bodies,
            colliders,
            multibody_joints,
            links,
            payload,
            moving,
            person,
            driven_inertia_kg_m2: 0.0,
        };
        scene.driven_inertia_kg_m2 = scene.compute_driven_inertia();
        Ok(scene)
    }

    fn compute_driven_inertia(&self) -> f64 {
        let axis = self.driven_joint_point();
        self.moving
            .iter()
            .map(|part| {
                let c = &self.colliders[part.collider];
                inertia_about_z(&c.mass_properties(), c.position(), axis)
            })
            .sum()
    }

    /// The parameters the scene was built from.
    pub fn params(&self) -> &SceneParams {
        &self.params
    }

    /// The rigid bodies: the fixed base first, then one dynamic body per link (its origin
    /// at the link's joint, its x axis along the link), at the configured angles.
    pub fn rigid_bodies(&self) -> &RigidBodySet {
        &self.bodies
    }

    /// The colliders: per link its covered shape, then the payload, then one static
    /// collider per body of the person.
    pub fn colliders(&self) -> &ColliderSet {
        &self.colliders
    }

    /// The revolute multibody chain.
    pub fn multibody_joints(&self) -> &MultibodyJointSet {
        &self.multibody_joints
    }

    pub(crate) fn joint_point(&self, i: usize) -> Vector {
        self.bodies[self.links[i].body].position().translation
    }

    pub(crate) fn driven_joint_point(&self) -> Vector {
        self.joint_point(self.params.driven_joint)
    }

    /// World position of the driven joint (a point on its axis, which is world z), in m.
    pub fn driven_joint_position_m(&self) -> [f64; 3] {
        to_array(self.driven_joint_point())
    }

    /// World positions of all joints, from the base outwards, in m.
    pub fn joint_positions_m(&self) -> Vec<[f64; 3]> {
        (0..self.links.len())
            .map(|i| to_array(self.joint_point(i)))
            .collect()
    }

    /// World position of the distal end of each link (the next joint, or the tip), in m.
    pub fn link_end_positions_m(&self) -> Vec<[f64; 3]> {
        self.links
            .iter()
            .zip(&self.params.links)
            .map(|(l, p)| {
                to_array(
                    self.bodies[l.body]
                        .position()
                        .transform_point(Vector::new(p.length_m, 0.0, 0.0)),
                )
            })
            .collect()
    }

    /// Inertia about the driven joint's axis of everything distal to it (the links from
    /// the driven one outwards and the payload), the other joints held rigid at their
    /// angles, in kg m^2.
    ///
    /// Each link contributes the inertia of its uniform core shape (the cover is massless),
    /// from its density or its given mass, moved to the driven axis by the parallel-axis
    /// theorem; the payload contributes that of a solid sphere, `2/5 m r^2 + m d^2`.
    pub fn driven_inertia_kg_m2(&self) -> f64 {
        self.driven_inertia_kg_m2
    }

    /// A serialisable description: links, masses, inertia, bodies.
    pub fn summary(&self) -> SceneSummary {
        let driven = self.params.driven_joint;
        let ends = self.link_end_positions_m();
        let links = self
            .params
            .links
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let body = &self.bodies[self.links[i].body];
                let c = &self.colliders[self.links[i].collider];
                let mp = c.mass_properties();
                let direction = body.position().rotation * Vector::X;
                LinkSummary {
                    index: i,
                    shape: p.shape,
                    length_m: p.length_m,
                    mass_kg: mp.mass(),
                    inertia_about_own_joint_kg_m2: inertia_about_z(
                        &mp,
                        c.position(),
                        self.joint_point(i),
                    ),
                    joint_position_m: to_array(self.joint_point(i)),
                    end_position_m: ends[i],
                    world_angle_deg: direction.y.atan2(direction.x).to_degrees(),
                    cover_thickness_m: p.cover_thickness_m,
                    cover_stiffness_n_per_m: p.cover_stiffness_n_per_m,
                    moves_with_driven_joint: i >= driven,
                }
            })
            .collect();
        let payload = self.payload.and_then(|h| {
            let p = self.params.payload.as_ref()?;
            Some(PayloadSummary {
                mass_kg: p.mass_kg,
                radius_m: p.radius_m,
                position_m: to_array(self.colliders[h].position().translation),
            })
        });
        let bodies = self
            .params
            .bodies
            .iter()
            .map(|b| BodySummary {
                name: b.name.clone(),
                region: b.region,
                shape: b.shape,
                position_m: b.position_m,
                constrained: b.constrained,
                contact_type: contact_type(b.constrained),
                annex_a_effective_mass_kg: region_data(b.region).effective_mass_kg,
            })
            .collect();
        let arm_mass_kg = self
            .links
            .iter()
            .map(|l| self.colliders[l.collider].mass_properties().mass())
            .sum::<f64>()
            + self.params.payload.as_ref().map_or(0.0, |p| p.mass_kg);
        SceneSummary {
            engine: "rapier3d-f64 0.36 (parry3d-f64 0.31), f64".to_string(),
            driven_joint: driven,
            driven_joint_position_m: self.driven_joint_position_m(),
            driven_inertia_kg_m2: self.driven_inertia_kg_m2,
            arm_mass_kg,
            links,
            payload,
            bodies,
        }
    }
}

/// The ISO/TS 15066 contact type of a body: quasi-static when constrained (clamped),
/// transient when free.
pub fn contact_type(constrained: bool) -> ContactType {
    if constrained {
        ContactType::QuasiStatic
    } else {
        ContactType::Transient
    }
}

/// A serialisable description of a [`Scene`] ([`Scene::summary`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct SceneSummary {
    /// The physics engine and precision.
    pub engine: String,
    /// Index of the driven joint.
    pub driven_joint: usize,
    /// World position of the driven joint, in m.
    pub driven_joint_position_m: [f64; 3],
    /// [`Scene::driven_inertia_kg_m2`].
    pub driven_inertia_kg_m2: f64,
    /// Mass of all links and the payload, in kg.
    pub arm_mass_kg: f64,
    /// The links, from the base outwards.
    pub links: Vec<LinkSummary>,
    /// The payload, if any.
    pub payload: Option<PayloadSummary>,
    /// The bodies of the person.
    pub bodies: Vec<BodySummary>,
}

/// One link in a [`SceneSummary`].
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct LinkSummary {
    /// Index from the base.
    pub index: usize,
    /// Cross-section.
    pub shape: LinkShape,
    /// Joint-to-joint length, in m.
    pub length_m: f64,
    /// Mass (from the density or as given), in kg.
    pub mass_kg: f64,
    /// Inertia of this link alone about its own joint, in kg m^2.
    pub inertia_about_own_joint_kg_m2: f64,
    /// World position of its joint, in m.
    pub joint_position_m: [f64; 3],
    /// World position of its distal end, in m.
    pub end_position_m: [f64; 3],
    /// Direction of the link in the world x-y plane, in degrees from +x, in (-180, 180].
    pub world_angle_deg: f64,
    /// Cover thickness, in m.
    pub cover_thickness_m: f64,
    /// Cover stiffness, in N/m.
    pub cover_stiffness_n_per_m: f64,
    /// Whether the link is distal to (moves with) the driven joint.
    pub moves_with_driven_joint: bool,
}

/// The payload in a [`SceneSummary`].
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct PayloadSummary {
    /// Mass, in kg.
    pub mass_kg: f64,
    /// Radius of the sphere (without cover), in m.
    pub radius_m: f64,
    /// World position of its centre, in m.
    pub position_m: [f64; 3],
}

/// One body in a [`SceneSummary`].
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct BodySummary {
    /// Name.
    pub name: String,
    /// ISO/TS 15066 body region.
    pub region: BodyRegion,
    /// Shape.
    pub shape: BodyShape,
    /// World position of the centre, in m.
    pub position_m: [f64; 3],
    /// Constrained (clamped) or free.
    pub constrained: bool,
    /// Quasi-static when constrained, transient when free.
    pub contact_type: ContactType,
    /// The region's effective mass `m_H` of ISO/TS 15066 Table A.3, in kg.
    pub annex_a_effective_mass_kg: f64,
}

//! The robot as loaded from a URDF: links with their mass properties, joints with their role
//! (free, locked, mimic, fixed), the tree, and the collision geometry.

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::error::RobotError;
use crate::mesh::MeshLocator;

/// Mass properties of one rigid body, in its link's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct MassProperties {
    /// Mass.
    pub mass_kg: f64,
    /// Centre of mass in the link frame.
    pub com_m: Vector3<f64>,
    /// Inertia tensor about the centre of mass, in the link frame's axes (the URDF's tensor
    /// rotated by its inertial `rpy`: `R I R^T`).
    pub inertia_kg_m2: Matrix3<f64>,
}

impl MassProperties {
    /// No mass, no inertia.
    pub fn zero() -> Self {
        MassProperties {
            mass_kg: 0.0,
            com_m: Vector3::zeros(),
            inertia_kg_m2: Matrix3::zeros(),
        }
    }

    /// Whether the body has neither mass nor inertia.
    pub fn is_zero(&self) -> bool {
        self.mass_kg == 0.0 && self.inertia_kg_m2.iter().all(|&x| x == 0.0)
    }

    /// The two bodies as one rigid body (masses add, the centre of mass is the weighted mean,
    /// the inertias add after the parallel-axis theorem `I + m ([d]^T [d])`).
    pub fn combined(&self, other: &MassProperties) -> MassProperties {
        let m = self.mass_kg + other.mass_kg;
        let com = if m > 0.0 {
            (self.com_m * self.mass_kg + other.com_m * other.mass_kg) / m
        } else {
            self.com_m
        };
        let shift = |b: &MassProperties| {
            let d = b.com_m - com;
            b.inertia_kg_m2
                + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * b.mass_kg
        };
        MassProperties {
            mass_kg: m,
            com_m: com,
            inertia_kg_m2: shift(self) + shift(other),
        }
    }

    /// Checks the body is physical: finite, mass `>= 0`, the tensor symmetric, its principal
    /// moments `>= 0` and satisfying the triangle inequality (`I_a <= I_b + I_c`). A zero
    /// tensor (a point mass) is accepted. `what` names the body in the message.
    pub fn validate(&self, what: &str) -> Result<(), RobotError> {
        let bad = |message: String| RobotError::Inertial {
            link: what.to_string(),
            message,
        };
        if !self.mass_kg.is_finite() || self.mass_kg < 0.0 {
            return Err(bad(format!(
                "mass {} kg (allowed: a finite number >= 0)",
                hpea_fmt::short(self.mass_kg)
            )));
        }
        if self
            .com_m
            .iter()
            .chain(self.inertia_kg_m2.iter())
            .any(|x| !x.is_finite())
        {
            return Err(bad("a non-finite centre of mass or inertia".into()));
        }
        let i = &self.inertia_kg_m2;
        let scale = i.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
        if scale == 0.0 {
            return Ok(());
        }
        let tol = 1e-9 * scale;
        if (i - i.transpose()).iter().any(|x| x.abs() > tol) {
            return Err(bad("the inertia tensor is not symmetric".into()));
        }
        let eig = i.symmetric_eigenvalues();
        let (a, b, c) = (eig[0], eig[1], eig[2]);
        if a < -tol || b < -tol || c < -tol {
            return Err(bad(format!(
                "the inertia tensor is not positive definite (principal moments {}, {}, {} kg m^2)",
                hpea_fmt::rounded(a),
                hpea_fmt::rounded(b),
                hpea_fmt::rounded(c)
            )));
        }
        if a > b + c + tol || b > a + c + tol || c > a + b + tol {
            return Err(bad(format!(
                "the principal moments {}, {}, {} kg m^2 violate the triangle inequality (no rigid body has them)",
                hpea_fmt::rounded(a),
                hpea_fmt::rounded(b),
                hpea_fmt::rounded(c)
            )));
        }
        Ok(())
    }
}

/// A URDF joint type this crate models.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis within limits.
    Revolute,
    /// Rotation about the axis without limits.
    Continuous,
    /// Translation along the axis within limits.
    Prismatic,
    /// No motion.
    Fixed,
}

impl JointKind {
    /// The URDF name.
    pub fn name(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
            JointKind::Fixed => "fixed",
        }
    }

    /// Whether the joint has a coordinate.
    pub fn is_movable(self) -> bool {
        self != JointKind::Fixed
    }

    /// The unit of the joint coordinate: `rad` or `m`.
    pub fn unit(self) -> &'static str {
        if self == JointKind::Prismatic {
            "m"
        } else {
            "rad"
        }
    }
}

/// Joint limits as the URDF states them (position limits in rad or m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lower position limit; `-inf` for a continuous joint.
    pub lower: f64,
    /// Upper position limit; `+inf` for a continuous joint.
    pub upper: f64,
    /// Effort limit (N m or N) as stated.
    pub effort: f64,
    /// Velocity limit (rad/s or m/s) as stated.
    pub velocity: f64,
}

/// What a joint's coordinate is.
#[derive(Debug, Clone, PartialEq)]
pub enum JointRole {
    /// A fixed joint: no coordinate.
    Fixed,
    /// A free joint: component `index` of `q`.
    Free {
        /// Its position in `q` (file order of the free joints).
        index: usize,
    },
    /// Held at `value` (`--lock`, `[robot] locked_joints`).
    Locked {
        /// The position it is held at.
        value: f64,
    },
    /// Follows `leader`: `q = multiplier q_leader + offset`.
    Mimic {
        /// Index of the leading joint in [`Robot::joints`].
        leader: usize,
        /// URDF `multiplier` (default 1).
        multiplier: f64,
        /// URDF `offset` (default 0).
        offset: f64,
    },
}

impl JointRole {
    /// `free`, `locked`, `mimic` or `fixed`.
    pub fn name(&self) -> &'static str {
        match self {
            JointRole::Fixed => "fixed",
            JointRole::Free { .. } => "free",
            JointRole::Locked { .. } => "locked",
            JointRole::Mimic { .. } => "mimic",
        }
    }
}

/// One joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Name as in the URDF.
    pub name: String,
    /// Type.
    pub kind: JointKind,
    /// Index of the parent link in [`Robot::links`].
    pub parent: usize,
    /// Index of the child link in [`Robot::links`].
    pub child: usize,
    /// Pose of the joint frame in the parent link frame (`<origin xyz rpy>`).
    pub origin: Isometry3<f64>,
    /// Unit axis in the joint frame (normalised from `<axis xyz>`).
    pub axis: Unit<Vector3<f64>>,
    /// Limits (`None` for fixed joints; infinite position limits for continuous ones).
    pub limits: Option<JointLimits>,
    /// Free, locked, mimic or fixed.
    pub role: JointRole,
    /// Inertia added to this joint's own diagonal of the mass matrix, kg m^2 (revolute) or
    /// kg (prismatic): the motor rotor's inertia reflected through the gear, `I_rotor N^2`
    /// ("armature"), which a URDF cannot state. Default 0; set it with
    /// [`Robot::with_armature`].
    pub armature: f64,
}

/// A collision shape as the URDF states it.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A box with these full side lengths.
    Box {
        /// Side lengths along x, y, z.
        size_m: [f64; 3],
    },
    /// A cylinder along z.
    Cylinder {
        /// Radius.
        radius_m: f64,
        /// Full length.
        length_m: f64,
    },
    /// A capsule along z (URDF 1.2).
    Capsule {
        /// Radius.
        radius_m: f64,
        /// Length of the cylindrical part.
        length_m: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius.
        radius_m: f64,
    },
    /// A mesh file, resolved later and only where the geometry is needed.
    Mesh {
        /// The filename as written (`package://...`, relative or absolute).
        filename: String,
        /// Scale per axis.
        scale: [f64; 3],
    },
}

impl Shape {
    /// Checks that every dimension of the shape is a finite number above 0 (sizes and radii
    /// in m, a mesh's scale per axis): a zero, negative or non-finite size describes no solid,
    /// and parry3d, which builds the cast shapes, panics on some of them (a negative cylinder
    /// radius) and silently builds others (a negative box side smaller than the cover) as
    /// shapes that are not the link. `link` and `element` (`collision`, `visual`) name it in
    /// the message, e.g. "link `forearm_link`: collision cylinder radius = -0.045: must be a
    /// finite number > 0 m".
    pub fn validate(&self, link: &str, element: &str) -> Result<(), RobotError> {
        let xyz = ["x", "y", "z"];
        let mut fields: Vec<(String, f64, &str)> = Vec::new();
        match self {
            Shape::Box { size_m } => {
                for (k, &x) in size_m.iter().enumerate() {
                    fields.push((format!("box size {}", xyz[k]), x, " m"));
                }
            }
            Shape::Cylinder { radius_m, length_m } => {
                fields.push(("cylinder radius".into(), *radius_m, " m"));
                fields.push(("cylinder length".into(), *length_m, " m"));
            }
            Shape::Capsule { radius_m, length_m } => {
                fields.push(("capsule radius".into(), *radius_m, " m"));
                fields.push(("capsule length".into(), *length_m, " m"));
            }
            Shape::Sphere { radius_m } => fields.push(("sphere radius".into(), *radius_m, " m")),
            Shape::Mesh { filename, scale } => {
                for (k, &x) in scale.iter().enumerate() {
                    fields.push((format!("mesh `{filename}` scale {}", xyz[k]), x, ""));
                }
            }
        }
        for (field, value, unit) in fields {
            if !(value.is_finite() && value > 0.0) {
                return Err(RobotError::Geometry {
                    link: link.to_string(),
                    message: format!(
                        "{element} {field} = {}: must be a finite number > 0{unit}",
                        hpea_fmt::short(value)
                    ),
                });
            }
        }
        Ok(())
    }
}

/// One collision (or visual) element of a link.
#[derive(Debug, Clone, PartialEq)]
pub struct Collision {
    /// Pose of the shape in the link frame.
    pub origin: Isometry3<f64>,
    /// The shape.
    pub shape: Shape,
}

/// One link.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// Name as in the URDF.
    pub name: String,
    /// Mass properties in the link frame (zero for a link without an inertial).
    pub mass: MassProperties,
    /// Collision elements (every dimension checked by [`Shape::validate`]).
    pub collision: Vec<Collision>,
    /// Visual elements, as written and not checked: they are geometry only where
    /// [`Robot::with_collision_from_visual`] makes them so (which checks them then).
    pub visual: Vec<Collision>,
    /// The joint whose child this link is (`None` for the root).
    pub parent_joint: Option<usize>,
}

/// A payload: a rigid body attached to a named link.
#[derive(Debug, Clone, PartialEq)]
pub struct Payload {
    /// The link that carries it.
    pub link: String,
    /// Its mass properties in that link's frame (a point mass when the tensor is zero).
    pub mass: MassProperties,
}

impl Payload {
    /// A point mass of `mass_kg` at `com_m` in `link`'s frame (no rotational inertia of its
    /// own): the payload `hpea robot reflected-mass --payload-*` and Python's
    /// `Robot.reflected_mass(payload_*=...)` describe.
    pub fn point(link: impl Into<String>, mass_kg: f64, com_m: Vector3<f64>) -> Payload {
        Payload {
            link: link.into(),
            mass: MassProperties {
                mass_kg,
                com_m,
                inertia_kg_m2: Matrix3::zeros(),
            },
        }
    }
}

/// A robot loaded from a URDF, with its locked joints.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// `<robot name>`.
    pub name: String,
    /// The links, in file order.
    pub links: Vec<Link>,
    /// The joints, in file order.
    pub joints: Vec<Joint>,
    /// Link indices with every parent before its children (the root first).
    pub(crate) order: Vec<usize>,
    /// Joint indices of the free joints, in file order: `q[i]` is joint `free[i]`.
    pub(crate) free: Vec<usize>,
    /// Joint indices of the movable joints (free, locked, mimic), in file order.
    pub(crate) movable: Vec<usize>,
    /// What was loaded with a caveat (a moving link without an inertial).
    pub warnings: Vec<String>,
}

fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = p.xyz.0;
    let [r, pi, yw] = p.rpy.0;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_euler_angles(r, pi, yw)),
    )
}

fn all_finite(p: &urdf_rs::Pose) -> bool {
    p.xyz.0.iter().chain(p.rpy.0.iter()).all(|x| x.is_finite())
}

fn three(v: &[f64; 3]) -> String {
    v.iter()
        .map(|&x| hpea_fmt::short(x))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The first non-finite part of an `<origin>`, as "origin xyz = NaN 0 0" (None: finite).
fn non_finite_origin(p: &urdf_rs::Pose) -> Option<String> {
    for (name, v) in [("xyz", &p.xyz.0), ("rpy", &p.rpy.0)] {
        if v.iter().any(|x| !x.is_finite()) {
            return Some(format!("origin {name} = {}", three(v)));
        }
    }
    None
}

/// The shapes of `<collision>` or `<visual>` elements as this crate holds them.
fn shape_of(g: &urdf_rs::Geometry) -> Shape {
    match g {
        urdf_rs::Geometry::Box { size } => Shape::Box { size_m: size.0 },
        urdf_rs::Geometry::Cylinder { radius, length } => Shape::Cylinder {
            radius_m: *radius,
            length_m: *length,
        },
        urdf_rs::Geometry::Capsule { radius, length } => Shape::Capsule {
            radius_m: *radius,
            length_m: *length,
        },
        urdf_rs::Geometry::Sphere { radius } => Shape::Sphere { radius_m: *radius },
        urdf_rs::Geometry::Mesh { filename, scale } => Shape::Mesh {
            filename: filename.clone(),
            scale: scale.map(|s| s.0).unwrap_or([1.0; 3]),
        },
    }
}

/// The `type` of every `<joint ...>` tag, found by a plain scan of the text, so that a type
/// urdf-rs would reject with a generic message is reported with the joint's name.
fn scan_joint_types(text: &str) -> Vec<(String, String)> {
    fn attr(tag: &str, key: &str) -> Option<String> {
        let mut rest = tag;
        while let Some(at) = rest.find(key) {
            let before_ok = at == 0 || rest.as_bytes()[at - 1].is_ascii_whitespace();
            let after = rest[at + key.len()..].trim_start();
            if before_ok {
                if let Some(after) = after.strip_prefix('=') {
                    let after = after.trim_start();
                    let quote = after.chars().next()?;
                    if quote == '"' || quote == '\'' {
                        let body = &after[1..];
                        return body.find(quote).map(|end| body[..end].to_string());
                    }
                }
            }
            rest = &rest[at + key.len()..];
        }
        None
    }
    let mut found = Vec::new();
    let mut rest = text;
    while let Some(start) = rest.find("<joint") {
        let tail = &rest[start + 6..];
        if !tail.starts_with(|c: char| c.is_ascii_whitespace()) {
            rest = tail;
            continue;
        }
        let end = tail.find('>').unwrap_or(tail.len());
        let tag = &tail[..end];
        if let (Some(name), Some(t)) = (attr(tag, "name"), attr(tag, "type")) {
            found.push((name, t));
        }
        rest = &tail[end..];
    }
    found
}

/// The index of `name` among `names`, or an error listing them.
fn find_name<'a>(
    what: &'static str,
    name: &str,
    names: impl Iterator<Item = &'a str> + Clone,
) -> Result<usize, RobotError> {
    names
        .clone()
        .position(|n| n == name)
        .ok_or_else(|| RobotError::UnknownName {
            what,
            name: name.to_string(),
            known: names.collect::<Vec<_>>().join(", "),
        })
}

const KNOWN_TYPES: [&str; 4] = ["revolute", "continuous", "prismatic", "fixed"];

impl Robot {
    /// Reads and loads the URDF at `path` (the crate's only file read besides the mesh
    /// look-up of [`MeshLocator`]). See [`Robot::from_urdf_str`].
    pub fn load(path: &std::path::Path, locked: &[(String, f64)]) -> Result<Robot, RobotError> {
        let text = std::fs::read_to_string(path).map_err(|e| RobotError::Read {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Robot::from_urdf_str(&text, locked)
    }

    /// Loads a URDF from its text, holding the joints of `locked` at their values.
    ///
    /// Revolute, continuous, prismatic and fixed joints; limits; inertials with their `rpy`
    /// and full tensor; mimic joints follow their leader; the free joints (movable, not
    /// locked, not mimic) are `q` in file order. A link without an inertial is massless: on
    /// a fixed joint (`tool0`, `flange`) silently, on a movable one with a warning naming
    /// it. Rejected, naming the link or joint: a URDF without links, an unsupported joint
    /// type, a zero or non-finite axis, a non-finite joint origin or limit (or a negative
    /// velocity or effort limit), a collision size that is not a finite number above 0
    /// ([`Shape::validate`]), a non-physical inertial, a loop or a link with two parents, a
    /// free joint that moves no mass or inertia, a mimic of an unknown joint, a lock of a
    /// joint that is not movable.
    pub fn from_urdf_str(text: &str, locked: &[(String, f64)]) -> Result<Robot, RobotError> {
        for (joint, t) in scan_joint_types(text) {
            if !KNOWN_TYPES.contains(&t.as_str()) {
                return Err(RobotError::UnsupportedJointType {
                    joint,
                    joint_type: t,
                });
            }
        }
        let urdf = urdf_rs::read_from_string(text).map_err(|e| RobotError::Parse {
            message: e.to_string(),
        })?;
        Robot::from_urdf(&urdf, locked)
    }

    /// Loads an already parsed [`urdf_rs::Robot`]; see [`Robot::from_urdf_str`].
    pub fn from_urdf(urdf: &urdf_rs::Robot, locked: &[(String, f64)]) -> Result<Robot, RobotError> {
        if urdf.links.is_empty() {
            return Err(RobotError::NotATree {
                message: format!(
                    "robot `{}` has no links (a URDF needs at least one <link>)",
                    urdf.name
                ),
            });
        }
        let mut links = Vec::with_capacity(urdf.links.len());
        for l in &urdf.links {
            if links.iter().any(|k: &Link| k.name == l.name) {
                return Err(RobotError::NotATree {
                    message: format!("link `{}` is defined twice", l.name),
                });
            }
            let inertial = &l.inertial;
            if !all_finite(&inertial.origin) {
                return Err(RobotError::Inertial {
                    link: l.name.clone(),
                    message: "a non-finite inertial origin".into(),
                });
            }
            let i = &inertial.inertia;
            let tensor = Matrix3::new(
                i.ixx, i.ixy, i.ixz, //
                i.ixy, i.iyy, i.iyz, //
                i.ixz, i.iyz, i.izz,
            );
            let frame = pose(&inertial.origin);
            let r = frame.rotation.to_rotation_matrix().into_inner();
            let mass = MassProperties {
                mass_kg: inertial.mass.value,
                com_m: frame.translation.vector,
                inertia_kg_m2: r * tensor * r.transpose(),
            };
            mass.validate(&l.name)?;
            let mut collision = Vec::new();
            for c in &l.collision {
                if let Some(what) = non_finite_origin(&c.origin) {
                    return Err(RobotError::Geometry {
                        link: l.name.clone(),
                        message: format!("collision {what}: must be finite numbers"),
                    });
                }
                let shape = shape_of(&c.geometry);
                shape.validate(&l.name, "collision")?;
                collision.push(Collision {
                    origin: pose(&c.origin),
                    shape,
                });
            }
            let visual = l
                .visual
                .iter()
                .map(|v| Collision {
                    origin: pose(&v.origin),
                    shape: shape_of(&v.geometry),
                })
                .collect();
            links.push(Link {
                name: l.name.clone(),
                mass,
                collision,
                visual,
                parent_joint: None,
            });
        }
        let link_index = |joint: &str, name: &str, links: &[Link]| {
            links
                .iter()
                .position(|l| l.name == name)
                .ok_or_else(|| RobotError::NotATree {
                    message: format!("joint `{joint}` names link `{name}`, which is not defined"),
                })
        };
        let mut joints: Vec<Joint> = Vec::with_capacity(urdf.joints.len());
        for j in &urdf.joints {
            if joints.iter().any(|k| k.name == j.name) {
                return Err(RobotError::Joint {
                    joint: j.name.clone(),
                    message: "defined twice".into(),
                });
            }
            let kind = match j.joint_type {
                urdf_rs::JointType::Revolute => JointKind::Revolute,
                urdf_rs::JointType::Continuous => JointKind::Continuous,
                urdf_rs::JointType::Prismatic => JointKind::Prismatic,
                urdf_rs::JointType::Fixed => JointKind::Fixed,
                ref other => {
                    return Err(RobotError::UnsupportedJointType {
                        joint: j.name.clone(),
                        joint_type: format!("{other:?}").to_lowercase(),
                    })
                }
            };
            let parent = link_index(&j.name, &j.parent.link, &links)?;
            let child = link_index(&j.name, &j.child.link, &links)?;
            if let Some(what) = non_finite_origin(&j.origin) {
                return Err(RobotError::Joint {
                    joint: j.name.clone(),
                    message: format!("{what}: must be finite numbers (m, rad)"),
                });
            }
            let a = Vector3::from(j.axis.xyz.0);
            let axis = if kind.is_movable() {
                if a.iter().any(|x| !x.is_finite()) {
                    return Err(RobotError::Joint {
                        joint: j.name.clone(),
                        message: format!(
                            "axis xyz = {}: not finite (give three finite numbers, not all zero)",
                            three(&j.axis.xyz.0)
                        ),
                    });
                }
                if a.norm() <= 1e-12 {
                    return Err(RobotError::ZeroAxis {
                        joint: j.name.clone(),
                        axis: format!("{} {} {}", a.x, a.y, a.z),
                    });
                }
                Unit::new_normalize(a)
            } else {
                Vector3::x_axis()
            };
            if kind.is_movable() {
                // The URDF states `effort` and `velocity` for every movable joint (0 when
                // absent, urdf-rs's default); a negative or non-finite one is no limit.
                let unit = kind.unit();
                for (name, value, unit) in [
                    (
                        "effort",
                        j.limit.effort,
                        if unit == "m" { "N" } else { "N m" },
                    ),
                    (
                        "velocity",
                        j.limit.velocity,
                        if unit == "m" { "m/s" } else { "rad/s" },
                    ),
                ] {
                    if !(value.is_finite() && value >= 0.0) {
                        return Err(RobotError::Joint {
                            joint: j.name.clone(),
                            message: format!(
                                "limit {name} = {}: must be a finite number >= 0 {unit}",
                                hpea_fmt::short(value)
                            ),
                        });
                    }
                }
            }
            let limits = match kind {
                JointKind::Fixed => None,
                JointKind::Continuous => Some(JointLimits {
                    lower: f64::NEG_INFINITY,
                    upper: f64::INFINITY,
                    effort: j.limit.effort,
                    velocity: j.limit.velocity,
                }),
                _ => {
                    let (lo, hi) = (j.limit.lower, j.limit.upper);
                    for (name, value) in [("lower", lo), ("upper", hi)] {
                        if !value.is_finite() {
                            return Err(RobotError::Joint {
                                joint: j.name.clone(),
                                message: format!(
                                    "limit {name} = {}: must be a finite number, {} (a {} joint needs both limits)",
                                    hpea_fmt::short(value),
                                    kind.unit(),
                                    kind.name()
                                ),
                            });
                        }
                    }
                    if lo > hi {
                        return Err(RobotError::Joint {
                            joint: j.name.clone(),
                            message: format!(
                                "lower limit {} above upper limit {}",
                                hpea_fmt::short(lo),
                                hpea_fmt::short(hi)
                            ),
                        });
                    }
                    Some(JointLimits {
                        lower: lo,
                        upper: hi,
                        effort: j.limit.effort,
                        velocity: j.limit.velocity,
                    })
                }
            };
            if let Some(prev) = links[child].parent_joint {
                return Err(RobotError::NotATree {
                    message: format!(
                        "link `{}` is the child of joints `{}` and `{}` (a loop or two parents)",
                        links[child].name, joints[prev].name, j.name
                    ),
                });
            }
            links[child].parent_joint = Some(joints.len());
            joints.push(Joint {
                name: j.name.clone(),
                kind,
                parent,
                child,
                origin: pose(&j.origin),
                axis,
                limits,
                armature: 0.0,
                role: if kind.is_movable() {
                    JointRole::Free { index: 0 }
                } else {
                    JointRole::Fixed
                },
            });
        }
        // Mimic joints (after all joints are known, a leader may come later in the file).
        for (j, u) in urdf.joints.iter().enumerate() {
            if let Some(m) = &u.mimic {
                if !joints[j].kind.is_movable() {
                    continue;
                }
                let leader = joints
                    .iter()
                    .position(|k| k.name == m.joint)
                    .filter(|&k| joints[k].kind.is_movable())
                    .ok_or_else(|| RobotError::Joint {
                        joint: u.name.clone(),
                        message: format!("mimics `{}`, which is not a movable joint", m.joint),
                    })?;
                let multiplier = m.multiplier.unwrap_or(1.0);
                let offset = m.offset.unwrap_or(0.0);
                if !multiplier.is_finite() || !offset.is_finite() {
                    return Err(RobotError::Joint {
                        joint: u.name.clone(),
                        message: "a non-finite mimic multiplier or offset".into(),
                    });
                }
                joints[j].role = JointRole::Mimic {
                    leader,
                    multiplier,
                    offset,
                };
            }
        }
        // Mimic chains must end at a joint that is not a mimic.
        for j in 0..joints.len() {
            let mut k = j;
            for _ in 0..=joints.len() {
                match joints[k].role {
                    JointRole::Mimic { leader, .. } => k = leader,
                    _ => break,
                }
            }
            if matches!(joints[k].role, JointRole::Mimic { .. }) {
                return Err(RobotError::Joint {
                    joint: joints[j].name.clone(),
                    message: "its mimic chain is a loop".into(),
                });
            }
        }
        // The tree: exactly one root, every link reachable from it.
        let roots: Vec<usize> = (0..links.len())
            .filter(|&l| links[l].parent_joint.is_none())
            .collect();
        if roots.len() != 1 {
            let names: Vec<&str> = roots.iter().map(|&l| links[l].name.as_str()).collect();
            return Err(RobotError::NotATree {
                message: if names.is_empty() {
                    "every link has a parent joint (a loop)".to_string()
                } else {
                    format!("{} root links: {}", names.len(), names.join(", "))
                },
            });
        }
        let mut order = vec![roots[0]];
        let mut next = 0;
        while next < order.len() {
            let l = order[next];
            next += 1;
            for j in &joints {
                if j.parent == l {
                    order.push(j.child);
                }
            }
        }
        if order.len() != links.len() {
            let lost: Vec<&str> = (0..links.len())
                .filter(|l| !order.contains(l))
                .map(|l| links[l].name.as_str())
                .collect();
            return Err(RobotError::NotATree {
                message: format!("a loop through links {}", lost.join(", ")),
            });
        }
        let mut robot = Robot {
            name: urdf.name.clone(),
            links,
            joints,
            order,
            free: Vec::new(),
            movable: Vec::new(),
            warnings: Vec::new(),
        };
        robot.apply_locks(locked)?;
        robot.check_moves_mass()?;
        for j in &robot.joints {
            if j.kind.is_movable() && robot.links[j.child].mass.is_zero() {
                robot.warnings.push(format!(
                    "link `{}` moves (joint `{}`) but has no inertial (or a zero one): taken as massless",
                    robot.links[j.child].name, j.name
                ));
            }
        }
        Ok(robot)
    }

    fn apply_locks(&mut self, locked: &[(String, f64)]) -> Result<(), RobotError> {
        for (name, value) in locked {
            let j = self.joint_index(name)?;
            let joint = &self.joints[j];
            if !joint.kind.is_movable() {
                return Err(RobotError::Joint {
                    joint: name.clone(),
                    message: "is fixed: only a movable joint can be locked".into(),
                });
            }
            if matches!(joint.role, JointRole::Mimic { .. }) {
                return Err(RobotError::Joint {
                    joint: name.clone(),
                    message: "is a mimic joint: lock its leader instead".into(),
                });
            }
            self.check_position(j, *value, &format!("--lock {name}"))?;
            self.joints[j].role = JointRole::Locked { value: *value };
        }
        self.free.clear();
        self.movable.clear();
        for (j, joint) in self.joints.iter_mut().enumerate() {
            if let JointRole::Free { index } = &mut joint.role {
                *index = self.free.len();
                self.free.push(j);
            }
            if joint.kind.is_movable() {
                self.movable.push(j);
            }
        }
        Ok(())
    }

    /// Rejects a free joint whose motion (with its mimic followers) carries neither mass nor
    /// inertia: its column of the mass matrix would be zero.
    fn check_moves_mass(&self) -> Result<(), RobotError> {
        for &j in &self.free {
            let mut moved = vec![j];
            for (k, joint) in self.joints.iter().enumerate() {
                if let JointRole::Mimic { .. } = joint.role {
                    if self.ultimate_leader(k) == j {
                        moved.push(k);
                    }
                }
            }
            let any_mass = moved.iter().any(|&k| {
                self.subtree(self.joints[k].child)
                    .iter()
                    .any(|&l| !self.links[l].mass.is_zero())
            });
            if !any_mass {
                return Err(RobotError::MovesNoMass {
                    joint: self.joints[j].name.clone(),
                });
            }
        }
        Ok(())
    }

    /// The joint that a mimic chain from `j` ends at (`j` itself if it is not a mimic).
    pub(crate) fn ultimate_leader(&self, mut j: usize) -> usize {
        while let JointRole::Mimic { leader, .. } = self.joints[j].role {
            j = leader;
        }
        j
    }

    /// `link` and every link below it.
    pub(crate) fn subtree(&self, link: usize) -> Vec<usize> {
        let mut out = vec![link];
        let mut next = 0;
        while next < out.len() {
            let l = out[next];
            next += 1;
            for j in &self.joints {
                if j.parent == l {
                    out.push(j.child);
                }
            }
        }
        out
    }

    /// Checks `value` is a finite position within joint `j`'s limits; `field` names it.
    pub(crate) fn check_position(
        &self,
        j: usize,
        value: f64,
        field: &str,
    ) -> Result<(), RobotError> {
        let joint = &self.joints[j];
        let lim = joint
            .limits
            .as_ref()
            .map_or((0.0, 0.0), |l| (l.lower, l.upper));
        if !value.is_finite() || value < lim.0 || value > lim.1 {
            let allowed = if lim.0.is_finite() {
                format!(
                    "a position of {} joint `{}` in [{}, {}] {}",
                    joint.kind.name(),
                    joint.name,
                    hpea_fmt::short(lim.0),
                    hpea_fmt::short(lim.1),
                    joint.kind.unit()
                )
            } else {
                format!(
                    "a finite position of continuous joint `{}`, rad",
                    joint.name
                )
            };
            return Err(hpea_fmt::InvalidParameter::new(field, value, allowed).into());
        }
        Ok(())
    }

    /// The number of free joints (the length of `q`).
    pub fn dof(&self) -> usize {
        self.free.len()
    }

    /// The free joints, in the order of `q` (file order).
    pub fn free_joints(&self) -> impl Iterator<Item = &Joint> {
        self.free.iter().map(|&j| &self.joints[j])
    }

    /// Total mass of all links.
    pub fn total_mass_kg(&self) -> f64 {
        self.links.iter().map(|l| l.mass.mass_kg).sum()
    }

    /// Index of the link called `name`.
    pub fn link_index(&self, name: &str) -> Result<usize, RobotError> {
        find_name("link", name, self.links.iter().map(|l| l.name.as_str()))
    }

    /// Index of the joint called `name`.
    pub fn joint_index(&self, name: &str) -> Result<usize, RobotError> {
        find_name("joint", name, self.joints.iter().map(|j| j.name.as_str()))
    }

    /// The robot with `payload` rigidly attached to its link (mass properties combined).
    pub fn with_payload(&self, payload: &Payload) -> Result<Robot, RobotError> {
        let l = self.link_index(&payload.link)?;
        hpea_fmt::non_negative("payload.mass_kg", payload.mass.mass_kg)?;
        payload
            .mass
            .validate(&format!("payload on {}", payload.link))?;
        let mut out = self.clone();
        out.links[l].mass = out.links[l].mass.combined(&payload.mass);
        Ok(out)
    }

    /// The robot with `armature` (kg m^2 for a revolute joint, kg for a prismatic one) added
    /// to the diagonal of movable joint `joint` in the mass matrix: the drive's rotor inertia
    /// reflected through its gear, `I_rotor N^2`. A URDF has no place for it, and for geared
    /// arms it can dominate the reflected mass (the paper's electric actuator: 0.90 kg m^2 at
    /// the output against the link's 0.068, Table 1-2), so a reflected mass from the URDF
    /// alone underestimates the impact of such an arm. The diagonal term neglects the
    /// rotor's gyroscopic coupling (the usual approximation, e.g. Featherstone 2008, 9.6).
    pub fn with_armature(&self, joint: &str, armature: f64) -> Result<Robot, RobotError> {
        let j = self.joint_index(joint)?;
        if !self.joints[j].kind.is_movable() {
            return Err(RobotError::Joint {
                joint: joint.to_string(),
                message: "is fixed: an armature needs a movable joint".into(),
            });
        }
        let value = hpea_fmt::non_negative(format_args!("armature of {joint}"), armature)?;
        let mut out = self.clone();
        out.joints[j].armature = value;
        Ok(out)
    }

    /// The robot with the visual geometry taken as collision geometry where a link has
    /// visual elements and no collision element, and the names of those links (URDF order).
    ///
    /// Published URDFs often carry only visual meshes; the trajectory check needs collision
    /// geometry and refuses a robot without it. A link's visual meshes are then cast as their
    /// convex hulls (as collision meshes are), primitives as they are: an envelope of what is
    /// drawn, which is what a person can touch. It is an opt-in (`[robot]
    /// collision_from_visual`), since a visual element may be a simplified or a decorative
    /// one. Each element used is checked as a collision element is ([`Shape::validate`], a
    /// finite origin); links with collision elements keep them.
    pub fn with_collision_from_visual(&self) -> Result<(Robot, Vec<String>), RobotError> {
        let mut out = self.clone();
        let mut used = Vec::new();
        for link in &mut out.links {
            if !link.collision.is_empty() || link.visual.is_empty() {
                continue;
            }
            for v in &link.visual {
                let finite = v.origin.translation.vector.iter().all(|x| x.is_finite())
                    && v.origin.rotation.coords.iter().all(|x| x.is_finite());
                if !finite {
                    return Err(RobotError::Geometry {
                        link: link.name.clone(),
                        message: "visual origin: must be finite numbers".into(),
                    });
                }
                v.shape.validate(&link.name, "visual")?;
            }
            link.collision = link.visual.clone();
            used.push(link.name.clone());
        }
        Ok((out, used))
    }

    /// The collision geometry of every link with its meshes resolved by `locator`: an error
    /// naming the link and the file for the first mesh that cannot be found. Mass properties
    /// never need this.
    pub fn resolved_collision(
        &self,
        locator: &MeshLocator,
    ) -> Result<Vec<(usize, Collision, Option<std::path::PathBuf>)>, RobotError> {
        let mut out = Vec::new();
        for (i, l) in self.links.iter().enumerate() {
            for c in &l.collision {
                let path = match &c.shape {
                    Shape::Mesh { filename, .. } => Some(locator.resolve(filename).ok_or_else(
                        || RobotError::MeshNotFound {
                            link: l.name.clone(),
                            file: filename.clone(),
                            searched: locator.searched(filename),
                        },
                    )?),
                    _ => None,
                };
                out.push((i, c.clone(), path));
            }
        }
        Ok(out)
    }
}

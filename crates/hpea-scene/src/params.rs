//! Scene parameters: plain, serialisable data with SI units in every name.
//!
//! Every struct is `#[serde(deny_unknown_fields, default)]`, so a TOML table may leave out any
//! field (it takes the value of the struct's `Default`) but may not misspell one. The defaults
//! of the element structs are chosen so that a missing field is harmless:
//!
//! * [`LinkParams::default`] is the paper's link *without* a fixed mass (`mass_kg` unset,
//!   aluminium density), so a link given in a file with only a density really uses it. The
//!   paper preset ([`crate::presets::paper_single_link`], = [`SceneParams::default`]) sets
//!   `mass_kg` explicitly.
//! * [`BodyParams::default`] is the paper's constrained head.
//!
//! [`SceneParams::validate`] checks every number against the ranges listed on the fields;
//! [`Scene::new`](crate::Scene::new) calls it first.

use hpea_iso15066::BodyRegion;
use serde::{Deserialize, Serialize};

use crate::error::SceneError;

/// Most links a chain may have.
pub const MAX_LINKS: usize = 8;
/// Most bodies a scene may have.
pub const MAX_BODIES: usize = 64;
/// Largest coordinate magnitude accepted for positions, in m.
pub const MAX_COORDINATE_M: f64 = 100.0;
/// Smallest size accepted for any length, radius or half extent, in m (sizes below it would
/// make the sweep step, which is a fraction of the smallest feature, needlessly fine).
pub const MIN_SIZE_M: f64 = 1e-3;

/// The mass of the paper's link, in kg: the value that gives the 0.7 m x 0.03 m capsule
/// (uniform density, cover massless) the paper's inertia about its joint,
/// `I_link = 0.068 kg m^2`. A thin rod would need `3 I / L^2 = 0.4163 kg`; the capsule's
/// radius and hemispherical ends carry part of the inertia, hence slightly less.
pub const PAPER_LINK_MASS_KG: f64 = 0.403_786_758_009_066;

/// The paper's link inertia about the joint, in kg m^2 (Table 2, `I_link`).
pub const PAPER_LINK_INERTIA_KG_M2: f64 = 0.068;

/// The whole scene: an arm of revolute links about world z and the bodies of a person.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SceneParams {
    /// World position of the first joint (the base), in m; each coordinate in
    /// [-100, 100].
    pub base_position_m: [f64; 3],
    /// The links from the base outwards: 1 to 8.
    pub links: Vec<LinkParams>,
    /// Index of the joint the actuator drives (joint `i` is at the proximal end of link
    /// `i`); the other joints are held at their angles. In `0..links.len()`.
    pub driven_joint: usize,
    /// A payload held by the last link, if any.
    pub payload: Option<PayloadParams>,
    /// The bodies of the person in the cell: 0 to 64, names unique.
    pub bodies: Vec<BodyParams>,
}

impl Default for SceneParams {
    /// The paper's single link and constrained head: [`crate::presets::paper_single_link`].
    fn default() -> Self {
        crate::presets::paper_single_link()
    }
}

/// The cross-section of a link.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LinkShape {
    /// A capsule: a cylinder of `radius_m` from the proximal joint to the distal end, with
    /// hemispherical ends (the ends stick out by `radius_m` beyond both joints).
    Capsule,
    /// A box from the proximal joint to the distal end, `width_m` wide in the motion plane
    /// and `height_m` high along z.
    Box,
}

/// One link of the arm, in its own frame: the link runs along its local x axis from its
/// proximal joint (local origin) to its distal end at `length_m`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LinkParams {
    /// Distance from this link's joint to the next joint (or the tip), in m: [0.001, 5].
    pub length_m: f64,
    /// `capsule` or `box`.
    pub shape: LinkShape,
    /// Radius of a capsule link, in m: [0.001, 1].
    pub radius_m: f64,
    /// In-plane width of a box link, in m: [0.001, 1].
    pub width_m: f64,
    /// Height (along z) of a box link, in m: [0.001, 1].
    pub height_m: f64,
    /// Thickness of the soft cover over the link, in m: [0, 0.2]. The contact shape is the
    /// link inflated by this thickness; the cover has no mass.
    pub cover_thickness_m: f64,
    /// Stiffness of the cover, in N/m: (0, 1e9].
    pub cover_stiffness_n_per_m: f64,
    /// Density of the link, in kg/m^3: (0, 1e5]. Used when `mass_kg` is not given.
    pub density_kg_per_m3: f64,
    /// Mass of the link, in kg: (0, 1e4]. Overrides the density; the inertia is that of
    /// the uniform shape with this mass.
    pub mass_kg: Option<f64>,
    /// Joint angle of this link relative to the previous link (link 0: relative to the
    /// world x axis), about +z, in degrees: [-360, 360]. For the driven joint, this is the
    /// angle the sweep starts from.
    pub joint_angle_deg: f64,
}

impl Default for LinkParams {
    /// The paper's 0.7 m capsule link (0.03 m radius, 10 mm cover of 25 kN/m) at 0 deg,
    /// with aluminium density (2700 kg/m^3) and no fixed mass.
    fn default() -> Self {
        LinkParams {
            length_m: 0.7,
            shape: LinkShape::Capsule,
            radius_m: 0.03,
            width_m: 0.06,
            height_m: 0.06,
            cover_thickness_m: 0.01,
            cover_stiffness_n_per_m: 25_000.0,
            density_kg_per_m3: 2700.0,
            mass_kg: None,
            joint_angle_deg: 0.0,
        }
    }
}

/// A payload: a solid sphere on the axis of the last link.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PayloadParams {
    /// Mass, in kg: (0, 1e4].
    pub mass_kg: f64,
    /// Position of the sphere's centre along the last link from its joint, in m:
    /// [0, length of the last link].
    pub position_along_last_link_m: f64,
    /// Radius of the sphere, in m: [0.001, 1]. Its contact shape carries the last link's
    /// cover (inflated by its thickness, with its stiffness).
    pub radius_m: f64,
}

impl Default for PayloadParams {
    /// 1 kg, 0.05 m radius, at 0.7 m (the tip of the paper's link).
    fn default() -> Self {
        PayloadParams {
            mass_kg: 1.0,
            position_along_last_link_m: 0.7,
            radius_m: 0.05,
        }
    }
}

/// The shape of a body of the person.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BodyShape {
    /// A sphere of `radius_m`.
    Sphere,
    /// A capsule along world z: a segment of half length `half_height_m` with `radius_m`.
    Capsule,
    /// An axis-aligned box of `half_extents_m`.
    Box,
}

/// One body of the person (head, chest, hand, ...), fixed in the world during the sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BodyParams {
    /// Name, unique in the scene, used in the contacts; not empty.
    pub name: String,
    /// ISO/TS 15066 body region, kebab case (`skull-and-forehead`, `chest`, ...).
    pub region: BodyRegion,
    /// `sphere`, `capsule` (along z) or `box` (axis-aligned).
    pub shape: BodyShape,
    /// Radius of a sphere or capsule, in m: [0.001, 5].
    pub radius_m: f64,
    /// Half extents of a box along x, y, z, in m: each in [0.001, 5].
    pub half_extents_m: [f64; 3],
    /// Half length of a capsule's segment (along z), in m: [0, 5].
    pub half_height_m: f64,
    /// World position of the centre, in m; each coordinate in [-100, 100].
    pub position_m: [f64; 3],
    /// Whether the body is constrained (against a wall, a table: a quasi-static, clamping
    /// contact) or free (a transient contact).
    pub constrained: bool,
}

impl Default for BodyParams {
    /// The paper's constrained head: a 0.1 m sphere (`skull-and-forehead`) at
    /// (-0.14, 0.7, 0) m, where the paper link's cover touches it at the tip when the link
    /// points along +y.
    fn default() -> Self {
        BodyParams {
            name: "head".to_string(),
            region: BodyRegion::SkullAndForehead,
            shape: BodyShape::Sphere,
            radius_m: 0.1,
            half_extents_m: [0.1, 0.1, 0.1],
            half_height_m: 0.1,
            position_m: [-0.14, 0.7, 0.0],
            constrained: true,
        }
    }
}

fn check(field: impl FnOnce() -> String, v: f64, lo: f64, hi: f64) -> Result<(), SceneError> {
    // Written so that NaN fails.
    if v >= lo && v <= hi {
        Ok(())
    } else {
        Err(SceneError::invalid(
            field(),
            v,
            &format!("a finite number in [{lo}, {hi}]"),
        ))
    }
}

fn check_positive(field: impl FnOnce() -> String, v: f64, hi: f64) -> Result<(), SceneError> {
    if v > 0.0 && v <= hi {
        Ok(())
    } else {
        Err(SceneError::invalid(
            field(),
            v,
            &format!("a finite number in (0, {hi}]"),
        ))
    }
}

fn check_position(field: &str, p: &[f64; 3]) -> Result<(), SceneError> {
    for (i, &c) in p.iter().enumerate() {
        check(
            || format!("{field}[{i}]"),
            c,
            -MAX_COORDINATE_M,
            MAX_COORDINATE_M,
        )?;
    }
    Ok(())
}

impl LinkParams {
    fn validate(&self, i: usize) -> Result<(), SceneError> {
        let f = |name: &str| format!("links[{i}].{name}");
        check(|| f("length_m"), self.length_m, MIN_SIZE_M, 5.0)?;
        check(|| f("radius_m"), self.radius_m, MIN_SIZE_M, 1.0)?;
        check(|| f("width_m"), self.width_m, MIN_SIZE_M, 1.0)?;
        check(|| f("height_m"), self.height_m, MIN_SIZE_M, 1.0)?;
        check(|| f("cover_thickness_m"), self.cover_thickness_m, 0.0, 0.2)?;
        check_positive(
            || f("cover_stiffness_n_per_m"),
            self.cover_stiffness_n_per_m,
            1e9,
        )?;
        check_positive(|| f("density_kg_per_m3"), self.density_kg_per_m3, 1e5)?;
        if let Some(m) = self.mass_kg {
            check_positive(|| f("mass_kg"), m, 1e4)?;
        }
        check(|| f("joint_angle_deg"), self.joint_angle_deg, -360.0, 360.0)?;
        Ok(())
    }
}

impl BodyParams {
    fn validate(&self, i: usize) -> Result<(), SceneError> {
        let f = |name: &str| format!("bodies[{i}].{name}");
        if self.name.trim().is_empty() {
            return Err(SceneError::invalid(
                f("name"),
                format!("{:?}", self.name),
                "a non-empty name",
            ));
        }
        check(|| f("radius_m"), self.radius_m, MIN_SIZE_M, 5.0)?;
        for (k, &h) in self.half_extents_m.iter().enumerate() {
            check(
                || format!("bodies[{i}].half_extents_m[{k}]"),
                h,
                MIN_SIZE_M,
                5.0,
            )?;
        }
        check(|| f("half_height_m"), self.half_height_m, 0.0, 5.0)?;
        check_position(&f("position_m"), &self.position_m)?;
        Ok(())
    }
}

impl SceneParams {
    /// Checks every value; the error names the first bad field, its value and the allowed
    /// range. Fields a shape does not use (a capsule link's `width_m`, a sphere's
    /// `half_extents_m`) are checked too, so that a typo never passes silently.
    pub fn validate(&self) -> Result<(), SceneError> {
        check_position("base_position_m", &self.base_position_m)?;
        if self.links.is_empty() || self.links.len() > MAX_LINKS {
            return Err(SceneError::invalid(
                "links",
                format!("{} links", self.links.len()),
                &format!("1 to {MAX_LINKS} links"),
            ));
        }
        for (i, link) in self.links.iter().enumerate() {
            link.validate(i)?;
        }
        if self.driven_joint >= self.links.len() {
            return Err(SceneError::invalid(
                "driven_joint",
                self.driven_joint,
                &format!(
                    "a joint index in 0..={} (one joint per link)",
                    self.links.len() - 1
                ),
            ));
        }
        if let Some(p) = &self.payload {
            let last = self.links.len() - 1;
            check_positive(|| "payload.mass_kg".into(), p.mass_kg, 1e4)?;
            check(
                || "payload.position_along_last_link_m".into(),
                p.position_along_last_link_m,
                0.0,
                self.links[last].length_m,
            )?;
            check(|| "payload.radius_m".into(), p.radius_m, MIN_SIZE_M, 1.0)?;
        }
        if self.bodies.len() > MAX_BODIES {
            return Err(SceneError::invalid(
                "bodies",
                format!("{} bodies", self.bodies.len()),
                &format!("at most {MAX_BODIES} bodies"),
            ));
        }
        for (i, body) in self.bodies.iter().enumerate() {
            body.validate(i)?;
            if let Some(j) = self.bodies[..i].iter().position(|b| b.name == body.name) {
                return Err(SceneError::invalid(
                    format!("bodies[{i}].name"),
                    format!("{:?}", body.name),
                    &format!("a name not used by another body (bodies[{j}] has it)"),
                ));
            }
        }
        Ok(())
    }
}

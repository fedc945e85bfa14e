//! The cell's shapes (parry3d through rapier3d-f64) and the first touch of each robot link
//! with each body region along the link's instantaneous motion.
//!
//! **Robot parts.** Every `<collision>` element of a link (box, cylinder, capsule, sphere)
//! becomes a parry shape inflated by its link's cover thickness `t` (a rounded offset
//! surface: `round_cuboid`, `round_cylinder`, a capsule or ball with `r + t`), posed in the
//! link frame by the element's origin (a URDF cylinder's axis is z, parry's y: a quarter
//! turn about x maps one to the other). A mesh element is cast as the convex hull of its
//! vertices (scaled as the URDF says; `round_convex_hull` with the cover): an envelope of the
//! mesh, which reaches a region no later than the mesh would, with the hull's contact point
//! and normal. The vertices come in as values ([`MeshPoints`], read by the caller); a mesh
//! whose vertices were not given is refused by name, never skipped.
//!
//! **Regions** are spheres, capsules and boxes fixed in the base frame.
//!
//! **The cast.** At a sample with configuration `q` and joint velocity `qdot`, each link
//! moves rigidly with its twist `(omega, v)` (from [`hpea_robot::Configuration`]): parry's
//! `cast_shapes_nonlinear` with a `NonlinearRigidMotion` (the link's angular velocity about
//! the shape's origin, the origin's velocity) finds the first time of impact in
//! `[0, horizon]` against each region. Steps are short enough that no point of the part moves
//! more than half its smallest feature or turns more than 0.05 rad within one, and each
//! step's end is tested for an overlap the cast did not report (then bisected), as in
//! `hpea-scene`; while the part is farther from the region than it can move in a step, the
//! time is advanced by the gap over its largest point speed instead (conservative
//! advancement: it cannot touch sooner). A part that already overlaps a region at the sample touches it at time 0.
//! A motion that needs more than [`MAX_CAST_STEPS`] such steps within the horizon is not
//! cast (parry's nonlinear cast has no iteration budget, and coarser steps can make it loop
//! for minutes): that touch is unresolved, an ERROR row in the check.
//! The touch's point is carried into the link frame, its normal (from the robot into the
//! region) back to the link's attitude at the sample: the contact is evaluated at the
//! sample's configuration and speed.

use hpea_robot::{Configuration, Isometry3, Robot, Shape, Vector3};
use rapier3d::math::{Pose, Rotation, Vector};
use rapier3d::parry::query::{self, cast_shapes_nonlinear, NonlinearRigidMotion, ShapeCastStatus};
use rapier3d::parry::shape::SharedShape;

use crate::error::CellError;
use crate::params::{CoverParams, RegionParams, RegionShapeKind};

/// The vertices of each mesh a URDF names, keyed by the filename as written there (m, in the
/// mesh's own frame, before the URDF's scale).
pub type MeshPoints = std::collections::BTreeMap<String, Vec<[f64; 3]>>;

/// Largest rotation within one cast step, rad.
pub const MAX_STEP_RAD: f64 = 0.05;
/// Gap at which the contact geometry is evaluated just before the touch, m.
const GEOMETRY_GAP_M: f64 = 1e-7;
/// Distance at which a non-converged cast still counts as a touch, m.
const GRAZE_M: f64 = 1e-9;

/// The most cast steps one part may take against one region within the reach horizon.
///
/// parry3d's nonlinear shape cast (`cast_shapes_nonlinear`, parry3d-f64 0.31) has no
/// iteration budget of its own: its conservative advancement loops until the time of impact
/// stops moving by more than `10 f64::EPSILON`, and over a step in which the part turns
/// several radians it can loop for minutes (issue 24 item 4: the shipped motion retimed
/// 10^5 times faster ran over 60 s in it, printing nothing). So the motion each cast sees is
/// bounded instead: each step turns the part at most [`MAX_STEP_RAD`] and moves no point of
/// it more than half its (or the region's) smallest feature, and a part whose motion over
/// the horizon would need more than this many such steps is not cast at all: its touch is
/// unresolved ([`Touch::unresolved`]), which the check makes an ERROR row naming the
/// reason, never a miss and never a hang. The UR5e cell's fastest part needs a few hundred.
pub const MAX_CAST_STEPS: usize = 10_000;

/// One castable piece of a link.
#[derive(Clone)]
pub struct Part {
    /// Index of the link in [`Robot::links`].
    pub link: usize,
    /// The inflated shape.
    shape: SharedShape,
    /// The shape's pose in the link frame.
    local: Isometry3<f64>,
    /// Radius of a sphere about the shape's origin that holds it, m.
    reach_m: f64,
    /// Half its smallest dimension, m.
    min_feature_m: f64,
    /// The link's cover.
    pub cover: CoverParams,
}

/// One body region with its shape.
#[derive(Clone)]
pub struct Region {
    /// As stated or placed by a posture.
    pub params: RegionParams,
    shape: SharedShape,
    pose: Pose,
    center: Vector3<f64>,
    radius_m: f64,
    min_feature_m: f64,
}

/// The robot's castable parts and the person's regions.
#[derive(Clone)]
pub struct Cell {
    /// Parts, link by link in URDF order.
    pub parts: Vec<Part>,
    /// Regions in the given order.
    pub regions: Vec<Region>,
}

/// The first touch of one link with one region.
#[derive(Debug, Clone, PartialEq)]
pub struct Touch {
    /// Index of the link.
    pub link: usize,
    /// Index of the region.
    pub region: usize,
    /// Time of impact along the instantaneous motion, s (0: overlapping at the sample).
    pub time_s: f64,
    /// The contact point on the link's cover, link frame, m.
    pub point_link_m: Vector3<f64>,
    /// The unit normal from the robot into the region, base frame, at the sample's attitude.
    pub normal: Vector3<f64>,
    /// Where the touch happens: the contact point in the base frame at the time of impact.
    pub touch_base_m: Vector3<f64>,
    /// Why the cast could not tell whether and where the link touches the region (its
    /// motion needs more than [`MAX_CAST_STEPS`] steps); then the time, the point and the
    /// normal are NaN. A link with any unresolved part is unresolved for that region.
    pub unresolved: Option<String>,
}

/// What the cast of one part against one region found.
enum Cast {
    /// No touch within the horizon.
    Miss,
    /// The time, point (world, at that time) and normal (world, at that time) of the first
    /// touch.
    Hit(f64, Vector3<f64>, Vector3<f64>),
    /// The cast cannot follow the motion: why.
    Unresolved(String),
}

fn to_pose(iso: &Isometry3<f64>) -> Pose {
    let t = iso.translation.vector;
    let q = iso.rotation.quaternion();
    Pose::from_parts(
        Vector::new(t.x, t.y, t.z),
        Rotation::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

fn v3(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

fn vr(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

fn finite3(field: &str, v: [f64; 3]) -> Result<[f64; 3], CellError> {
    for (i, &x) in v.iter().enumerate() {
        hpea_fmt::within(format_args!("{field}[{i}]"), x, -100.0, 100.0)?;
    }
    Ok(v)
}

/// The cover of `link`: its own, else the `*` default (none: neither is given).
pub fn cover_of<'a>(covers: &'a [CoverParams], link: &str) -> Option<&'a CoverParams> {
    covers
        .iter()
        .find(|c| c.link == link)
        .or_else(|| covers.iter().find(|c| c.link == "*"))
}

impl Cell {
    /// Builds the parts of every link with collision geometry (each needs a cover: its own or
    /// the `*` default) and the regions (names unique, shapes valid).
    pub fn new(
        robot: &Robot,
        covers: &[CoverParams],
        regions: &[RegionParams],
    ) -> Result<Cell, CellError> {
        Cell::with_meshes(robot, covers, regions, &MeshPoints::new())
    }

    /// [`Cell::new`] for a robot with mesh collision elements: `meshes` holds their
    /// vertices (module docs).
    pub fn with_meshes(
        robot: &Robot,
        covers: &[CoverParams],
        regions: &[RegionParams],
        meshes: &MeshPoints,
    ) -> Result<Cell, CellError> {
        for (i, c) in covers.iter().enumerate() {
            let f = |n: &str| format!("robot.covers[{i}].{n}");
            if c.link != "*" {
                robot.link_index(&c.link).map_err(|_| {
                    CellError::invalid(f("link"), c.link.as_str(), "a link of the URDF, or *")
                })?;
            }
            if covers[..i].iter().any(|d| d.link == c.link) {
                return Err(CellError::invalid(
                    f("link"),
                    c.link.as_str(),
                    "each link once",
                ));
            }
            hpea_fmt::within(f("thickness_m"), c.thickness_m, 0.0, 0.5)?;
            hpea_fmt::within(f("stiffness_n_per_m"), c.stiffness_n_per_m, 1.0, 1e9)?;
            if let Some(r) = c.contact_radius_m {
                hpea_fmt::within(f("contact_radius_m"), r, 1e-4, 10.0)?;
            }
        }
        let mut parts = Vec::new();
        for (l, link) in robot.links.iter().enumerate() {
            if link.collision.is_empty() {
                continue;
            }
            let cover = cover_of(covers, &link.name).ok_or_else(|| CellError::Geometry {
                link: link.name.clone(),
                message: "has collision geometry but no cover: give it a [[robot.covers]] entry, or one with link = \"*\"".into(),
            })?;
            let t = cover.thickness_m;
            for c in &link.collision {
                // Every size checked before parry builds a shape: it panics on some bad
                // ones (a negative cylinder radius) and builds others silently.
                c.shape.validate(&link.name, "collision")?;
                let (shape, extra, reach, feature) = match &c.shape {
                    Shape::Box { size_m } => {
                        let h = [size_m[0] / 2.0, size_m[1] / 2.0, size_m[2] / 2.0];
                        let shape = if t > 0.0 {
                            SharedShape::round_cuboid(h[0], h[1], h[2], t)
                        } else {
                            SharedShape::cuboid(h[0], h[1], h[2])
                        };
                        let reach = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt() + t;
                        (
                            shape,
                            Isometry3::identity(),
                            reach,
                            h.iter().copied().fold(f64::INFINITY, f64::min) + t,
                        )
                    }
                    Shape::Cylinder { radius_m, length_m } => {
                        let hh = length_m / 2.0;
                        let shape = if t > 0.0 {
                            SharedShape::round_cylinder(hh, *radius_m, t)
                        } else {
                            SharedShape::cylinder(hh, *radius_m)
                        };
                        // parry's cylinder axis is y; the URDF's is z.
                        let turn = Isometry3::rotation(Vector3::x() * std::f64::consts::FRAC_PI_2);
                        (
                            shape,
                            turn,
                            (hh * hh + radius_m * radius_m).sqrt() + t,
                            hh.min(*radius_m) + t,
                        )
                    }
                    Shape::Capsule { radius_m, length_m } => {
                        let hh = length_m / 2.0;
                        (
                            SharedShape::capsule_z(hh, radius_m + t),
                            Isometry3::identity(),
                            hh + radius_m + t,
                            radius_m + t,
                        )
                    }
                    Shape::Sphere { radius_m } => (
                        SharedShape::ball(radius_m + t),
                        Isometry3::identity(),
                        radius_m + t,
                        radius_m + t,
                    ),
                    Shape::Mesh { filename, scale } => {
                        let fail = |message: String| CellError::Geometry {
                            link: link.name.clone(),
                            message,
                        };
                        let points = meshes.get(filename).ok_or_else(|| {
                            fail(format!(
                                "collision mesh `{filename}`: its vertices were not loaded"
                            ))
                        })?;
                        let pts: Vec<Vector> = points
                            .iter()
                            .map(|p| Vector::new(p[0] * scale[0], p[1] * scale[1], p[2] * scale[2]))
                            .collect();
                        if pts
                            .iter()
                            .any(|p| !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()))
                        {
                            return Err(fail(format!(
                                "collision mesh `{filename}`: a vertex is not finite"
                            )));
                        }
                        let hull = if t > 0.0 {
                            SharedShape::round_convex_hull(&pts, t)
                        } else {
                            SharedShape::convex_hull(&pts)
                        }
                        .ok_or_else(|| {
                            fail(format!(
                                "collision mesh `{filename}` ({} vertices): no convex hull (flat or degenerate)",
                                pts.len()
                            ))
                        })?;
                        let reach = pts.iter().map(|p| p.length()).fold(0.0, f64::max) + t;
                        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
                        for p in &pts {
                            for (k, x) in [p.x, p.y, p.z].into_iter().enumerate() {
                                lo[k] = lo[k].min(x);
                                hi[k] = hi[k].max(x);
                            }
                        }
                        let feature = (0..3)
                            .map(|k| (hi[k] - lo[k]) / 2.0)
                            .fold(f64::INFINITY, f64::min)
                            + t;
                        (hull, Isometry3::identity(), reach, feature)
                    }
                };
                if !(reach.is_finite() && feature > 0.0) {
                    return Err(CellError::Geometry {
                        link: link.name.clone(),
                        message: "a collision element of zero size".into(),
                    });
                }
                parts.push(Part {
                    link: l,
                    shape,
                    local: c.origin * extra,
                    reach_m: reach,
                    min_feature_m: feature,
                    cover: cover.clone(),
                });
            }
        }
        if parts.is_empty() {
            let visual = robot.links.iter().any(|l| !l.visual.is_empty());
            return Err(CellError::Check {
                message: format!(
                    "the robot has no collision geometry: nothing to check (add <collision> elements to its links{})",
                    if visual {
                        ", or set [robot] collision_from_visual = true to use its visual elements"
                    } else {
                        ""
                    }
                ),
            });
        }
        let mut out = Vec::new();
        for (i, r) in regions.iter().enumerate() {
            out.push(build_region(i, r)?);
            if regions[..i].iter().any(|o| o.name == r.name) {
                return Err(CellError::invalid(
                    format!("person.regions[{i}].name"),
                    r.name.as_str(),
                    "a name used once in the cell",
                ));
            }
        }
        if out.is_empty() {
            return Err(CellError::Check {
                message:
                    "the cell has no body regions: give [person.posture] or [[person.regions]]"
                        .into(),
            });
        }
        Ok(Cell {
            parts,
            regions: out,
        })
    }

    /// The first touch of every link with every region within `horizon_s` of the sample's
    /// instantaneous motion (module docs), in (link, region) order; pairs that do not touch
    /// are absent. A link's touch is the earliest over its parts.
    pub fn touches(&self, config: &Configuration, horizon_s: f64) -> Result<Vec<Touch>, CellError> {
        let mut out: Vec<Touch> = Vec::new();
        for part in &self.parts {
            let link_pose = *config.link_pose(part.link);
            let pose = link_pose * part.local;
            let origin = pose.translation.vector;
            let w = config.angular_velocity(part.link);
            let v = config.velocity_at(part.link, &origin);
            let speed = v.norm() + w.norm() * part.reach_m;
            for (ri, region) in self.regions.iter().enumerate() {
                // Bounding spheres: what the part can sweep in the horizon.
                let gap = (origin - region.center).norm() - part.reach_m - region.radius_m;
                if gap > speed * horizon_s + 1e-9 {
                    continue;
                }
                let (time_s, point_w, normal_w) =
                    match first_touch(part, region, &pose, v, w, speed, horizon_s)? {
                        Cast::Miss => continue,
                        Cast::Hit(t, p, n) => (t, p, n),
                        Cast::Unresolved(reason) => {
                            let nan = Vector3::repeat(f64::NAN);
                            let touch = Touch {
                                link: part.link,
                                region: ri,
                                time_s: f64::NAN,
                                point_link_m: nan,
                                normal: nan,
                                touch_base_m: nan,
                                unresolved: Some(reason),
                            };
                            match out
                                .iter_mut()
                                .find(|o| o.link == part.link && o.region == ri)
                            {
                                Some(o) if o.unresolved.is_none() => *o = touch,
                                Some(_) => {}
                                None => out.push(touch),
                            }
                            continue;
                        }
                    };
                // The link's pose at the touch, then back to the sample.
                let moved = motion(&pose, v, w).position_at_time(time_s);
                let link_then = pose_to_iso(&moved) * part.local.inverse();
                let point_link = link_then
                    .inverse_transform_point(&hpea_robot::Point3::from(point_w))
                    .coords;
                let back = link_pose.rotation * link_then.rotation.inverse();
                let normal = (back * normal_w).normalize();
                let touch = Touch {
                    link: part.link,
                    region: ri,
                    time_s,
                    point_link_m: point_link,
                    normal,
                    touch_base_m: point_w,
                    unresolved: None,
                };
                match out
                    .iter_mut()
                    .find(|o| o.link == part.link && o.region == ri)
                {
                    Some(o) if o.unresolved.is_none() && touch.time_s < o.time_s => *o = touch,
                    Some(_) => {}
                    None => out.push(touch),
                }
            }
        }
        out.sort_by_key(|t| (t.link, t.region));
        Ok(out)
    }
}

fn pose_to_iso(p: &Pose) -> Isometry3<f64> {
    let t = p.translation;
    let r = p.rotation;
    let q =
        hpea_robot::UnitQuaternion::new_normalize(hpea_robot::Quaternion::new(r.w, r.x, r.y, r.z));
    Isometry3::from_parts(hpea_robot::Translation3::new(t.x, t.y, t.z), q)
}

/// The motion at a constant twist: a screw about the instantaneous axis. parry's
/// `NonlinearRigidMotion` turns about `local_center` while that point moves at `linvel`;
/// with the centre on the twist's axis, `a = o + (omega x v_o) / |omega|^2`, whose velocity
/// `v_o + omega x (a - o)` is `v_o`'s component along `omega`, the motion is the rigid
/// screw the twist generates (a point off the axis moves on a circle about it, as a link
/// turning about its joint does); without rotation it is a translation.
fn motion(pose: &Isometry3<f64>, v: Vector3<f64>, w: Vector3<f64>) -> NonlinearRigidMotion {
    let o = pose.translation.vector;
    let w2 = w.norm_squared();
    if w2 < 1e-24 {
        return NonlinearRigidMotion::new(to_pose(pose), Vector::ZERO, vr(&v), Vector::ZERO);
    }
    let a = o + w.cross(&v) / w2;
    let v_axis = w * (w.dot(&v) / w2);
    let local = pose
        .inverse_transform_point(&hpea_robot::Point3::from(a))
        .coords;
    NonlinearRigidMotion::new(to_pose(pose), vr(&local), vr(&v_axis), vr(&w))
}

fn unsupported(part: &Part, region: &Region) -> CellError {
    CellError::Check {
        message: format!(
            "parry cannot cast link {} against region `{}`",
            part.link, region.params.name
        ),
    }
}

/// The first touch of `part` with `region` within the horizon (module docs), or why the
/// cast cannot follow the motion ([`MAX_CAST_STEPS`]).
fn first_touch(
    part: &Part,
    region: &Region,
    pose: &Isometry3<f64>,
    v: Vector3<f64>,
    w: Vector3<f64>,
    speed: f64,
    horizon_s: f64,
) -> Result<Cast, CellError> {
    let m = motion(pose, v, w);
    let fixed = NonlinearRigidMotion::constant_position(region.pose);
    let at = |t: f64| m.position_at_time(t);
    let intersecting = |t: f64| {
        query::intersection_test(
            &at(t),
            part.shape.as_ref(),
            &region.pose,
            region.shape.as_ref(),
        )
        .map(|i| i.intersecting)
        .map_err(|_| unsupported(part, region))
    };
    let touch_at = |t: f64| -> Result<Cast, CellError> {
        let back = if speed > 0.0 {
            (GEOMETRY_GAP_M / speed).min(t)
        } else {
            0.0
        };
        let c = query::contact(
            &at(t - back),
            part.shape.as_ref(),
            &region.pose,
            region.shape.as_ref(),
            1.0,
        )
        .map_err(|_| unsupported(part, region))?;
        Ok(c.map_or(Cast::Miss, |c| Cast::Hit(t, v3(c.point1), v3(c.normal1))))
    };
    if intersecting(0.0)? {
        return touch_at(0.0);
    }
    if speed <= 0.0 || horizon_s <= 0.0 {
        return Ok(Cast::Miss);
    }
    let feature = part.min_feature_m.min(region.min_feature_m);
    let mut step = 0.5 * feature / speed;
    if w.norm() > 0.0 {
        step = step.min(MAX_STEP_RAD / w.norm());
    }
    // The cast's work budget: a motion that needs more steps than this is not cast (a
    // coarser step would let parry's cast loop, or tunnel through the region).
    let budget = MAX_CAST_STEPS as f64;
    if step.is_nan() || step * budget < horizon_s {
        return Ok(Cast::Unresolved(format!(
            "shape cast did not converge within {MAX_CAST_STEPS} steps: over the {} s reach horizon the part turns {} rad and moves up to {} m, more than {MAX_CAST_STEPS} steps of at most {MAX_STEP_RAD} rad and {} m (half the smallest feature) can follow; the motion is faster than the cell can be checked at (check the trajectory's timing and the URDF's velocity limits)",
            hpea_fmt::rounded(horizon_s),
            hpea_fmt::rounded(w.norm() * horizon_s),
            hpea_fmt::rounded(speed * horizon_s),
            hpea_fmt::rounded(0.5 * feature),
        )));
    }
    let distance_at = |t: f64| {
        query::distance(
            &at(t),
            part.shape.as_ref(),
            &region.pose,
            region.shape.as_ref(),
        )
        .map(|d| d.distance)
        .map_err(|_| unsupported(part, region))
    };
    let mut t0 = 0.0;
    // Every pass below advances `t0` by at least `step` (a skip is longer than a step), so
    // there are at most MAX_CAST_STEPS + 1 of them; the count holds that against rounding.
    let mut passes = 0usize;
    while t0 < horizon_s {
        passes += 1;
        if passes > 2 * MAX_CAST_STEPS + 2 {
            return Ok(Cast::Unresolved(format!(
                "shape cast did not converge within {MAX_CAST_STEPS} steps over the {} s reach horizon",
                hpea_fmt::rounded(horizon_s)
            )));
        }
        // Conservative advancement: no point of the part moves faster than `speed`, so a gap
        // `g` cannot close before `g / speed`; skip there without casting.
        let gap = distance_at(t0)?;
        if gap > speed * step {
            t0 += gap / speed;
            continue;
        }
        let t1 = (t0 + step).min(horizon_s);
        let hit = cast_shapes_nonlinear(
            &m,
            part.shape.as_ref(),
            &fixed,
            region.shape.as_ref(),
            t0,
            t1,
            true,
        )
        .map_err(|_| unsupported(part, region))?;
        if let Some(hit) = hit {
            let converged = matches!(
                hit.status,
                ShapeCastStatus::Converged | ShapeCastStatus::OutOfIterations
            );
            let toi = hit.time_of_impact.clamp(t0, t1);
            let near = query::distance(
                &at(toi),
                part.shape.as_ref(),
                &region.pose,
                region.shape.as_ref(),
            )
            .map_err(|_| unsupported(part, region))?
            .distance
                <= GRAZE_M;
            if converged || near {
                return touch_at(toi);
            }
        }
        if intersecting(t1)? {
            let (mut lo, mut hi) = (t0, t1);
            for _ in 0..64 {
                if hi - lo <= 1e-12 * (1.0 + hi) {
                    break;
                }
                let mid = 0.5 * (lo + hi);
                if intersecting(mid)? {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return touch_at(0.5 * (lo + hi));
        }
        t0 = t1;
    }
    Ok(Cast::Miss)
}

fn build_region(i: usize, r: &RegionParams) -> Result<Region, CellError> {
    let f = |n: &str| format!("person.regions[{i}].{n}");
    let need3 = |n: &str, v: Option<[f64; 3]>| {
        v.ok_or_else(|| {
            CellError::invalid(
                f(n),
                "missing",
                &format!("three numbers, m, for a {:?} region", r.shape),
            )
        })
        .and_then(|v| finite3(&f(n), v))
    };
    let radius = |v: Option<f64>| {
        v.ok_or_else(|| CellError::invalid(f("radius_m"), "missing", "a radius in (0, 2] m"))
            .and_then(|x| Ok(hpea_fmt::within(f("radius_m"), x, 1e-4, 2.0)?))
    };
    let unused = |n: &str, present: bool| {
        if present {
            Err(CellError::invalid(
                f(n),
                "given",
                &format!("not used by a {:?} region: remove it", r.shape),
            ))
        } else {
            Ok(())
        }
    };
    if r.name.is_empty() {
        return Err(CellError::invalid(f("name"), "\"\"", "a non-empty name"));
    }
    let (shape, pose, center, bound, feature) = match r.shape {
        RegionShapeKind::Sphere => {
            unused("a_m", r.a_m.is_some())?;
            unused("b_m", r.b_m.is_some())?;
            unused("half_extents_m", r.half_extents_m.is_some())?;
            unused("yaw_deg", r.yaw_deg.is_some())?;
            let c = need3("center_m", r.center_m)?;
            let rad = radius(r.radius_m)?;
            (
                SharedShape::ball(rad),
                Pose::from_translation(Vector::new(c[0], c[1], c[2])),
                Vector3::from(c),
                rad,
                rad,
            )
        }
        RegionShapeKind::Capsule => {
            unused("center_m", r.center_m.is_some())?;
            unused("half_extents_m", r.half_extents_m.is_some())?;
            unused("yaw_deg", r.yaw_deg.is_some())?;
            let a = need3("a_m", r.a_m)?;
            let b = need3("b_m", r.b_m)?;
            let rad = radius(r.radius_m)?;
            let (a, b) = (Vector3::from(a), Vector3::from(b));
            let c = (a + b) / 2.0;
            (
                SharedShape::capsule(vr(&(a - c)), vr(&(b - c)), rad),
                Pose::from_translation(vr(&c)),
                c,
                (b - a).norm() / 2.0 + rad,
                rad,
            )
        }
        RegionShapeKind::Box => {
            unused("a_m", r.a_m.is_some())?;
            unused("b_m", r.b_m.is_some())?;
            unused("radius_m", r.radius_m.is_some())?;
            let c = need3("center_m", r.center_m)?;
            let h = need3("half_extents_m", r.half_extents_m)?;
            for (k, &x) in h.iter().enumerate() {
                hpea_fmt::within(format_args!("{}[{k}]", f("half_extents_m")), x, 1e-4, 5.0)?;
            }
            let yaw = hpea_fmt::within(f("yaw_deg"), r.yaw_deg.unwrap_or(0.0), -360.0, 360.0)?;
            let iso = Isometry3::new(Vector3::from(c), Vector3::z() * yaw.to_radians());
            (
                SharedShape::cuboid(h[0], h[1], h[2]),
                to_pose(&iso),
                Vector3::from(c),
                (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt(),
                h.iter().copied().fold(f64::INFINITY, f64::min),
            )
        }
    };
    Ok(Region {
        params: r.clone(),
        shape,
        pose,
        center,
        radius_m: bound,
        min_feature_m: feature,
    })
}

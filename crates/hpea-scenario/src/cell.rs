//! `[robot]` and `[person]`: a URDF robot in a cell with a person, and what
//! `hpea check-trajectory` (and the report's trajectory section) need to check its motion:
//! [`CellSetup::load`] reads the URDF and the trajectory (this crate's I/O, beside the
//! scenario file itself), [`CellSetup::check`] hands `hpea-cell` its inputs.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use hpea_cell::{ActuatorInertia, Cell, Check, CheckOptions, CoverParams, StopParams};
use hpea_robot::{MeshLocator, Payload, Robot, Trajectory, Vector3};
use serde::{Deserialize, Serialize};

use crate::{Scenario, ScenarioError};

/// A payload on a named link (a point mass, no rotational inertia of its own).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotPayload {
    /// The link that carries it (e.g. `tool0`).
    pub link: String,
    /// Its mass, kg.
    pub mass_kg: f64,
    /// Its centre of mass in that link's frame, m.
    pub com_m: [f64; 3],
}

/// A motion as waypoints with a joint speed ([`Trajectory::from_waypoints`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaypointMotion {
    /// Free-joint configurations in URDF order, rad (m for prismatic joints).
    pub waypoints: Vec<Vec<f64>>,
    /// The largest joint speed, rad/s.
    pub joint_speed_rad_per_s: f64,
    /// The sampling period of the check, s.
    pub sample_period_s: f64,
}

/// `[robot]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSection {
    /// The URDF, relative to the scenario file.
    pub urdf: PathBuf,
    /// Where `package://` meshes are looked for (besides `ROS_PACKAGE_PATH`).
    #[serde(default)]
    pub package_paths: Vec<PathBuf>,
    /// Joints held at a value (e.g. a gripper), rad or m.
    #[serde(default)]
    pub locked_joints: BTreeMap<String, f64>,
    /// The payload.
    #[serde(default)]
    pub payload: Option<RobotPayload>,
    /// Rotor inertia reflected through the gear per joint (`I_rotor N^2`, kg m^2), which a
    /// URDF cannot state ([`Robot::with_armature`]); without it a geared arm's reflected mass
    /// is a lower bound.
    #[serde(default)]
    pub armature_kg_m2: BTreeMap<String, f64>,
    /// Where the driving actuator's inertia is (default `added`: not in the URDF).
    #[serde(default)]
    pub actuator_inertia: ActuatorInertia,
    /// Use a link's visual elements as its collision geometry where it has no
    /// `<collision>` element (default `false`: such a link is not in the cell, and a robot
    /// with no collision geometry at all is refused). Published URDFs often carry only visual
    /// meshes; with this set, visual meshes are cast as their convex hulls (an envelope of
    /// what is drawn) and visual primitives as they are ([`Robot::with_collision_from_visual`]).
    /// The check's summary and the report name the links it was used for. (Not written
    /// when `false`, so that the parameter hash of a scenario without it is unchanged.)
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub collision_from_visual: bool,
    /// The covers of the links.
    pub covers: Vec<CoverParams>,
    /// Each free joint's drive for the whole-arm model (`[robot.drives.<joint>]`: torque
    /// limit, bandwidth, damping ratio, friction); unstated values come from the URDF
    /// `effort` and the scenario's `[electric]` (`hpea_cell::arm`).
    #[serde(default)]
    pub drives: BTreeMap<String, hpea_cell::arm::DriveParams>,
    /// Coulomb friction coefficient between the cover and the person, across the contact
    /// normal (default [`hpea_cell::arm::DEFAULT_TANGENTIAL_FRICTION_COEFFICIENT`]).
    #[serde(default)]
    pub tangential_friction_coefficient: Option<f64>,
    /// The stop behaviour.
    pub stop: StopParams,
    /// The motion as a CSV trajectory (`time_s`, the free joints, optional `segment`),
    /// relative to the scenario file; `--trajectory` replaces it.
    #[serde(default)]
    pub trajectory: Option<PathBuf>,
    /// The motion as waypoints (instead of `trajectory`).
    #[serde(default)]
    pub motion: Option<WaypointMotion>,
    /// The check's options.
    #[serde(default)]
    pub check: CheckOptions,
    /// Whether the scenario's `[stop]` states `deceleration_rad_per_s2` (set by the loader
    /// from the file: a stated value equal to the default is still a second deceleration
    /// beside `robot.stop.braking`, refused by `StopParams::agrees_with`).
    #[serde(skip)]
    pub(crate) stop_deceleration_stated: bool,
}

impl RobotSection {
    /// The whole-arm model's options, every value checked: `[robot.drives]` names free
    /// joints only, each value finite and in range, static friction at least the kinetic.
    pub fn whole_arm(&self, robot: &Robot) -> Result<hpea_cell::arm::WholeArm, String> {
        let free: Vec<String> = robot.free_joints().map(|j| j.name.clone()).collect();
        for (joint, d) in &self.drives {
            if !free.contains(joint) {
                return Err(hpea_fmt::InvalidParameter::new(
                    format!("robot.drives.{joint}"),
                    joint.as_str(),
                    format!("a free joint of the URDF ({})", free.join(", ")),
                )
                .to_string());
            }
            let f = |name: &str| format!("robot.drives.{joint}.{name}");
            let check = |name: &str, v: Option<f64>, positive: bool| -> Result<(), String> {
                match v {
                    Some(x) if positive => hpea_fmt::positive(f(name), x).map(|_| ()),
                    Some(x) => hpea_fmt::non_negative(f(name), x).map(|_| ()),
                    None => Ok(()),
                }
                .map_err(|e| e.to_string())
            };
            check("torque_limit_nm", d.torque_limit_nm, true)?;
            check("bandwidth_hz", d.bandwidth_hz, true)?;
            check("damping_ratio", d.damping_ratio, true)?;
            check("kinetic_friction_nm", d.kinetic_friction_nm, false)?;
            check("static_friction_nm", d.static_friction_nm, false)?;
            check(
                "viscous_friction_nm_s_per_rad",
                d.viscous_friction_nm_s_per_rad,
                false,
            )?;
            check("brake_torque_nm", d.brake_torque_nm, false)?;
            if let (Some(k), Some(st)) = (d.kinetic_friction_nm, d.static_friction_nm) {
                if st < k {
                    return Err(hpea_fmt::InvalidParameter::new(
                        f("kinetic_friction_nm"),
                        k,
                        format!("<= static_friction_nm = {st} (Karnopp's model needs f_s >= f_k)"),
                    )
                    .to_string());
                }
            }
        }
        let mu = self
            .tangential_friction_coefficient
            .unwrap_or(hpea_cell::arm::DEFAULT_TANGENTIAL_FRICTION_COEFFICIENT);
        hpea_fmt::within("robot.tangential_friction_coefficient", mu, 0.0, 2.0)
            .map_err(|e| e.to_string())?;
        let scan = self.check.whole_arm_scan_points;
        if !(2..=10_000).contains(&scan) {
            return Err(hpea_fmt::InvalidParameter::new(
                "robot.check.whole_arm_scan_points",
                scan as f64,
                "2 to 10000",
            )
            .to_string());
        }
        Ok(hpea_cell::arm::WholeArm {
            drives: self.drives.clone(),
            tangential_friction_coefficient: mu,
            scan_points: scan,
        })
    }
}

/// The robot, the cell and the motion of a scenario, loaded.
pub struct CellSetup {
    /// The robot with its payload and locked joints.
    pub robot: Robot,
    /// The URDF's path as resolved.
    pub urdf_path: PathBuf,
    /// The cell.
    pub cell: Cell,
    /// The motion.
    pub trajectory: Trajectory,
    /// Where the motion came from (a path, or `[robot.motion] waypoints`).
    pub trajectory_origin: String,
    /// `[robot]` as written.
    pub section: RobotSection,
    /// Warnings of the URDF loader (massless moving links).
    pub warnings: Vec<String>,
    /// The links whose collision geometry is their visual geometry (`[robot]
    /// collision_from_visual`), in URDF order; empty when it is not used.
    pub collision_from_visual: Vec<String>,
}

fn err(scenario: &Scenario, message: impl std::fmt::Display) -> ScenarioError {
    ScenarioError::InvalidHpea {
        origin: scenario.origin.clone(),
        message: message.to_string(),
    }
}

impl CellSetup {
    /// Loads the URDF, builds the cell and reads the motion (`trajectory` replaces the
    /// scenario's). Every problem is an error naming the section and field or file.
    pub fn load(
        scenario: &Scenario,
        trajectory: Option<&Path>,
    ) -> Result<CellSetup, ScenarioError> {
        let section = scenario
            .robot
            .as_ref()
            .ok_or_else(|| {
                err(
                    scenario,
                    "no [robot] section: hpea check-trajectory needs a URDF robot in the cell",
                )
            })?
            .clone();
        let urdf_path = scenario.base_dir.join(&section.urdf);
        let locked: Vec<(String, f64)> = section
            .locked_joints
            .iter()
            .map(|(k, v)| (k.clone(), *v))
            .collect();
        let mut robot = Robot::load(&urdf_path, &locked)
            .map_err(|e| err(scenario, format!("[robot] urdf: {e}")))?;
        // The URDF's names are shown in the check's tables beside the scenario's own.
        crate::check_name(&scenario.origin, "[robot] urdf: robot name", &robot.name)?;
        for link in &robot.links {
            crate::check_name(&scenario.origin, "[robot] urdf: link name", &link.name)?;
        }
        if let Some(p) = &section.payload {
            robot = robot
                .with_payload(&Payload::point(
                    p.link.clone(),
                    p.mass_kg,
                    Vector3::from(p.com_m),
                ))
                .map_err(|e| err(scenario, format!("[robot.payload] {e}")))?;
        }
        for (joint, a) in &section.armature_kg_m2 {
            robot = robot
                .with_armature(joint, *a)
                .map_err(|e| err(scenario, format!("[robot.armature_kg_m2] {e}")))?;
        }
        let mut from_visual = Vec::new();
        if section.collision_from_visual {
            (robot, from_visual) = robot
                .with_collision_from_visual()
                .map_err(|e| err(scenario, format!("[robot] collision_from_visual: {e}")))?;
        }
        let warnings = robot.warnings.clone();
        // Meshes are resolved only to name a missing one; the cell refuses meshes anyway.
        let mut packages: Vec<PathBuf> = section
            .package_paths
            .iter()
            .map(|p| scenario.base_dir.join(p))
            .collect();
        if let Ok(env) = std::env::var("ROS_PACKAGE_PATH") {
            packages.extend(std::env::split_paths(&env));
        }
        let locator = MeshLocator::new(urdf_path.parent().unwrap_or(Path::new(".")), packages);
        // The collision meshes, read here (the cell does no I/O): a missing or unreadable one
        // is an error naming the link and the file.
        let mut meshes = hpea_cell::MeshPoints::new();
        for (l, c, path) in robot
            .resolved_collision(&locator)
            .map_err(|e| err(scenario, format!("[robot] {e}")))?
        {
            let (hpea_robot::Shape::Mesh { filename, .. }, Some(path)) = (&c.shape, path) else {
                continue;
            };
            if meshes.contains_key(filename) {
                continue;
            }
            let link = &robot.links[l].name;
            let element = if from_visual.contains(link) {
                "visual mesh (collision_from_visual)"
            } else {
                "collision mesh"
            };
            let stl = path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("stl"));
            if !stl {
                return Err(err(
                    scenario,
                    format!(
                        "[robot] link `{link}`: {element} {}: only STL meshes are read (convert it to STL, or give the link primitive collision elements)",
                        path.display()
                    ),
                ));
            }
            let mesh = std::fs::File::open(&path)
                .and_then(|mut f| stl_io::read_stl(&mut f))
                .map_err(|e| {
                    err(
                        scenario,
                        format!("[robot] link `{link}`: {element} {}: {e}", path.display()),
                    )
                })?;
            let points = mesh
                .vertices
                .iter()
                .map(|v| [f64::from(v[0]), f64::from(v[1]), f64::from(v[2])])
                .collect();
            meshes.insert(filename.clone(), points);
        }
        section
            .stop
            .validate(
                &robot
                    .free_joints()
                    .map(|j| j.name.clone())
                    .collect::<Vec<_>>(),
            )
            .map_err(|e| err(scenario, format!("[robot.stop] {e}")))?;
        // The clamped contacts react by the robot's stop: the scenario's [stop] may add a
        // detector and `after`, never a second category, reaction time or deceleration.
        section
            .stop
            .agrees_with(
                scenario.params.stop.as_ref(),
                section.stop_deceleration_stated,
            )
            .map_err(|e| err(scenario, e))?;
        let person = scenario.person.clone().unwrap_or_default();
        let mut regions = match &person.posture {
            Some(p) => hpea_cell::posture::regions(p)
                .map_err(|e| err(scenario, format!("[person.posture] {e}")))?,
            None => Vec::new(),
        };
        regions.extend(person.regions.iter().cloned());
        let cell = Cell::with_meshes(&robot, &section.covers, &regions, &meshes)
            .map_err(|e| err(scenario, format!("[robot]/[person] {e}")))?;
        let (trajectory, trajectory_origin) = match (trajectory, &section.trajectory, &section.motion) {
            (Some(path), _, _) => (read_trajectory(scenario, &robot, path)?, path.display().to_string()),
            (None, Some(_), Some(_)) => {
                return Err(err(scenario, "[robot] trajectory and [robot.motion]: give one motion, not both"))
            }
            (None, Some(path), None) => {
                let path = scenario.base_dir.join(path);
                (read_trajectory(scenario, &robot, &path)?, path.display().to_string())
            }
            (None, None, Some(m)) => (
                Trajectory::from_waypoints(&robot, &m.waypoints, m.joint_speed_rad_per_s, m.sample_period_s)
                    .map_err(|e| err(scenario, format!("[robot.motion] {e}")))?,
                "[robot.motion] waypoints".to_string(),
            ),
            (None, None, None) => {
                return Err(err(scenario, "[robot]: no motion: give trajectory = \"FILE.csv\", [robot.motion] waypoints, or --trajectory"))
            }
        };
        section.check.search().map_err(|e| err(scenario, e))?;
        section.whole_arm(&robot).map_err(|e| err(scenario, e))?;
        Ok(CellSetup {
            robot,
            urdf_path,
            cell,
            trajectory,
            trajectory_origin,
            section,
            warnings,
            collision_from_visual: from_visual,
        })
    }

    /// The check of this cell with the scenario's impact model, limits and surfaces.
    pub fn check<'a>(&'a self, scenario: &Scenario) -> Result<Check<'a>, ScenarioError> {
        let params = scenario.validated_params()?.clone();
        let mut link_surfaces = Vec::with_capacity(self.robot.links.len());
        for link in &self.robot.links {
            let cover = hpea_cell::geometry::cover_of(&self.section.covers, &link.name);
            let surface = match cover.and_then(|c| c.contact_radius_m) {
                Some(r) => {
                    let mut cs = scenario.contact_surface.clone();
                    cs.radius_m = Some(r);
                    cs.surface().map_err(|e| {
                        err(scenario, format!("[robot.covers] link {}: {e}", link.name))
                    })?
                }
                None => scenario.contact_surface()?,
            };
            link_surfaces.push(surface);
        }
        Ok(Check {
            robot: &self.robot,
            cell: &self.cell,
            stop: &self.section.stop,
            base: params,
            actuators: scenario.meta.actuators.clone(),
            link_surfaces,
            pressure_measure: scenario.contact_surface.pressure_measure,
            limits: Arc::clone(&scenario.check.limits),
            search: self.section.check.search().map_err(|e| err(scenario, e))?,
            actuator_inertia: self.section.actuator_inertia,
            whole_arm: self
                .section
                .whole_arm(&self.robot)
                .map_err(|e| err(scenario, e))?,
        })
    }
}

fn read_trajectory(
    scenario: &Scenario,
    robot: &Robot,
    path: &Path,
) -> Result<Trajectory, ScenarioError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| err(scenario, format!("trajectory {}: {e}", path.display())))?;
    Trajectory::from_csv_str(&text, robot, &path.display().to_string())
        .map_err(|e| err(scenario, e))
}

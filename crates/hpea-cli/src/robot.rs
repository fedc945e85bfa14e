//! `hpea robot info` and `hpea robot reflected-mass`: a URDF arm's joints, masses and the
//! reflected mass at a point along a direction (hpea-robot).

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use hpea_robot::{JointRole, MeshLocator, Payload, Robot, Vector3};
use serde_json::{json, Value};

use crate::{Failure, TableJson};

#[derive(Args)]
pub struct RobotArgs {
    #[command(subcommand)]
    command: RobotCommand,
}

#[derive(Subcommand)]
enum RobotCommand {
    /// The free, locked and mimic joints, their limits, and the links' masses.
    Info(InfoArgs),
    /// The reflected mass m_u = 1/(u^T J M^-1 J^T u) at a point on a link along a direction.
    ReflectedMass(Box<ReflectedArgs>),
}

/// What both subcommands share: the URDF, the locked joints, the package paths.
#[derive(Args)]
struct RobotFile {
    /// The robot description (URDF).
    urdf: PathBuf,
    /// Joints held fixed, NAME=VALUE (rad or m), comma-separated or repeated.
    #[arg(
        long,
        value_name = "NAME=VALUE,..",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    lock: Vec<String>,
    /// Directory to resolve package:// meshes in (repeatable; then ROS_PACKAGE_PATH).
    #[arg(long, value_name = "DIR")]
    package_path: Vec<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = TableJson::Table)]
    format: TableJson,
}

#[derive(Args)]
struct InfoArgs {
    #[command(flatten)]
    file: RobotFile,
}

#[derive(Args)]
struct ReflectedArgs {
    #[command(flatten)]
    file: RobotFile,
    /// Positions of the free joints (movable, not locked, not mimic) in file order, rad or m.
    #[arg(
        long,
        value_name = "Q1,..,QN",
        value_delimiter = ',',
        allow_hyphen_values = true,
        required = true
    )]
    q: Vec<f64>,
    /// The link the point is on.
    #[arg(long, value_name = "LINK")]
    link: String,
    /// The point in the link's frame, m.
    #[arg(
        long,
        value_name = "X,Y,Z",
        value_delimiter = ',',
        allow_hyphen_values = true,
        required = true
    )]
    point: Vec<f64>,
    /// The direction u in the base frame (normalised).
    #[arg(
        long,
        value_name = "UX,UY,UZ",
        value_delimiter = ',',
        allow_hyphen_values = true,
        required = true
    )]
    direction: Vec<f64>,
    /// Rotor inertia reflected through the gear, added to a joint's diagonal of M(q),
    /// NAME=VALUE in kg m^2 (kg for a prismatic joint), comma-separated or repeated. A URDF
    /// cannot state it; without it a geared arm's reflected mass is underestimated.
    #[arg(
        long,
        value_name = "NAME=KG_M2,..",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    armature: Vec<String>,
    /// Payload mass, kg (with --payload-link and --payload-com; a point mass).
    #[arg(long, value_name = "KG", allow_hyphen_values = true, requires_all = ["payload_link", "payload_com"])]
    payload_kg: Option<f64>,
    /// The link that carries the payload.
    #[arg(long, value_name = "LINK", requires = "payload_kg")]
    payload_link: Option<String>,
    /// The payload's centre of mass in that link's frame, m.
    #[arg(
        long,
        value_name = "X,Y,Z",
        value_delimiter = ',',
        allow_hyphen_values = true,
        requires = "payload_kg"
    )]
    payload_com: Option<Vec<f64>>,
}

pub fn robot(args: &RobotArgs) -> Result<(), Failure> {
    match &args.command {
        RobotCommand::Info(a) => info(a),
        RobotCommand::ReflectedMass(a) => reflected_mass(a),
    }
}

/// `NAME=VALUE` pairs of the option `option`; `unit` says what VALUE is.
fn parse_pairs(option: &str, items: &[String], unit: &str) -> Result<Vec<(String, f64)>, Failure> {
    items
        .iter()
        .map(|item| {
            let (name, value) = item.split_once('=').ok_or_else(|| {
                Failure::input(format!(
                    "invalid value for `{option}`: {item} (allowed: NAME=VALUE, VALUE {unit})"
                ))
            })?;
            let v: f64 = value.trim().parse().map_err(|_| {
                Failure::input(format!(
                    "invalid value for `{option} {name}`: {value} (allowed: a number, {unit})"
                ))
            })?;
            Ok((name.trim().to_string(), v))
        })
        .collect()
}

fn vector(field: &str, v: &[f64]) -> Result<Vector3<f64>, Failure> {
    if v.len() != 3 || v.iter().any(|x| !x.is_finite()) {
        return Err(Failure::input(format!(
            "invalid value for `{field}`: {} (allowed: three finite numbers X,Y,Z)",
            v.iter()
                .map(|x| hpea_fmt::short(*x))
                .collect::<Vec<_>>()
                .join(",")
        )));
    }
    Ok(Vector3::new(v[0], v[1], v[2]))
}

fn load(file: &RobotFile) -> Result<Robot, Failure> {
    let locks = parse_pairs("--lock", &file.lock, "rad or m")?;
    let robot = Robot::load(&file.urdf, &locks).map_err(Failure::input)?;
    for w in &robot.warnings {
        errln!("warning: {w}");
    }
    Ok(robot)
}

/// `--package-path` directories, then those of `ROS_PACKAGE_PATH`.
fn locator(file: &RobotFile) -> MeshLocator {
    let mut paths = file.package_path.clone();
    if let Some(env) = std::env::var_os("ROS_PACKAGE_PATH") {
        paths.extend(std::env::split_paths(&env).filter(|p| !p.as_os_str().is_empty()));
    }
    let dir = file.urdf.parent().unwrap_or(Path::new(".")).to_path_buf();
    MeshLocator::new(dir, paths)
}

fn limits_json(j: &hpea_robot::Joint) -> Value {
    match &j.limits {
        None => Value::Null,
        Some(l) => json!({
            "lower": l.lower.is_finite().then_some(l.lower),
            "upper": l.upper.is_finite().then_some(l.upper),
            "unit": j.kind.unit(),
            "effort": l.effort,
            "velocity": l.velocity,
        }),
    }
}

fn info(args: &InfoArgs) -> Result<(), Failure> {
    let robot = load(&args.file)?;
    let locator = locator(&args.file);
    let mut meshes = Vec::new();
    for l in &robot.links {
        for c in &l.collision {
            if let hpea_robot::Shape::Mesh { filename, .. } = &c.shape {
                meshes.push((l.name.clone(), filename.clone(), locator.resolve(filename)));
            }
        }
    }
    let role = |j: &hpea_robot::Joint| -> (String, Value) {
        match &j.role {
            JointRole::Fixed => ("fixed".into(), Value::Null),
            JointRole::Free { index } => {
                (format!("free (q{})", index + 1), json!({"q_index": index}))
            }
            JointRole::Locked { value } => (
                format!("locked at {}", hpea_fmt::short(*value)),
                json!({"value": value}),
            ),
            JointRole::Mimic {
                leader,
                multiplier,
                offset,
            } => (
                format!(
                    "mimic {} x {} + {}",
                    hpea_fmt::short(*multiplier),
                    robot.joints[*leader].name,
                    hpea_fmt::short(*offset)
                ),
                json!({"leader": robot.joints[*leader].name, "multiplier": multiplier, "offset": offset}),
            ),
        }
    };
    match args.file.format {
        TableJson::Json => {
            let joints: Vec<Value> = robot
                .joints
                .iter()
                .map(|j| {
                    let (_, detail) = role(j);
                    json!({
                        "name": j.name,
                        "type": j.kind.name(),
                        "parent": robot.links[j.parent].name,
                        "child": robot.links[j.child].name,
                        "limits": limits_json(j),
                        "role": j.role.name(),
                        "role_detail": detail,
                    })
                })
                .collect();
            let v = json!({
                "robot": robot.name,
                "dof": robot.dof(),
                "free_joints": robot.free_joints().map(|j| j.name.clone()).collect::<Vec<_>>(),
                "joints": joints,
                "links": robot.links.iter().map(|l| json!({"name": l.name, "mass_kg": l.mass.mass_kg})).collect::<Vec<_>>(),
                "total_mass_kg": robot.total_mass_kg(),
                "meshes": meshes.iter().map(|(l, f, p)| json!({"link": l, "file": f, "resolved": p.as_ref().map(|p| p.display().to_string())})).collect::<Vec<_>>(),
                "warnings": robot.warnings,
            });
            outln!(
                "{}",
                serde_json::to_string_pretty(&v).map_err(Failure::output)?
            );
        }
        TableJson::Table => {
            outln!(
                "robot `{}`: {} free joints ({}), total mass {} kg",
                robot.name,
                robot.dof(),
                robot
                    .free_joints()
                    .map(|j| j.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
                hpea_fmt::rounded(robot.total_mass_kg())
            );
            outln!();
            outln!("{:<28} {:<11} {:<32} role", "joint", "type", "limits");
            for j in &robot.joints {
                let limits = match &j.limits {
                    None => "-".to_string(),
                    Some(l) if !l.lower.is_finite() => "unlimited".to_string(),
                    Some(l) => format!(
                        "[{}, {}] {}",
                        hpea_fmt::rounded(l.lower),
                        hpea_fmt::rounded(l.upper),
                        j.kind.unit()
                    ),
                };
                outln!(
                    "{:<28} {:<11} {:<32} {}",
                    j.name,
                    j.kind.name(),
                    limits,
                    role(j).0
                );
            }
            outln!();
            outln!("{:<28} mass_kg", "link");
            for l in &robot.links {
                outln!("{:<28} {}", l.name, hpea_fmt::rounded(l.mass.mass_kg));
            }
            if !meshes.is_empty() {
                outln!();
                outln!("collision meshes (needed only for shape casting):");
                for (l, f, p) in &meshes {
                    match p {
                        Some(p) => outln!("  {l}: {f} -> {}", p.display()),
                        None => outln!("  {l}: {f} -> NOT FOUND ({})", locator.searched(f)),
                    }
                }
            }
        }
    }
    Ok(())
}

fn reflected_mass(args: &ReflectedArgs) -> Result<(), Failure> {
    let point = vector("--point", &args.point)?;
    let direction = vector("--direction", &args.direction)?;
    let mut robot = load(&args.file)?;
    for (joint, value) in parse_pairs("--armature", &args.armature, "kg m^2 or kg")? {
        robot = robot.with_armature(&joint, value).map_err(Failure::input)?;
    }
    let mut payload_json = Value::Null;
    if let (Some(kg), Some(link), Some(com)) =
        (args.payload_kg, &args.payload_link, &args.payload_com)
    {
        let com = vector("--payload-com", com)?;
        hpea_fmt::non_negative("--payload-kg", kg).map_err(Failure::input)?;
        robot = robot
            .with_payload(&Payload::point(link.as_str(), kg, com))
            .map_err(Failure::input)?;
        payload_json = json!({"mass_kg": kg, "link": link, "com_m": [com.x, com.y, com.z]});
    }
    let r = robot
        .reflected_mass(&args.q, &args.link, &point, &direction)
        .map_err(|e| match e {
            // The library names q by its components; on the command line it is --q.
            hpea_robot::RobotError::InvalidParameter(mut p) if p.field.starts_with('q') => {
                p.field = format!("--{}", p.field);
                Failure::input(p)
            }
            e => Failure::input(e),
        })?;
    let n = r.mass_matrix.nrows();
    let rows: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| r.mass_matrix[(i, j)]).collect())
        .collect();
    let p = r.point_base_m;
    let u = r.direction.into_inner();
    match args.file.format {
        TableJson::Json => {
            let v = json!({
                "robot": robot.name,
                "free_joints": robot.free_joints().map(|j| j.name.clone()).collect::<Vec<_>>(),
                "q": args.q,
                "link": args.link,
                "point_link_m": [point.x, point.y, point.z],
                "point_base_m": [p.x, p.y, p.z],
                "direction": [u.x, u.y, u.z],
                "payload": payload_json,
                "reflected_mass_kg": r.reflected_mass_kg,
                "mass_matrix": rows,
            });
            outln!(
                "{}",
                serde_json::to_string_pretty(&v).map_err(Failure::output)?
            );
        }
        TableJson::Table => {
            let v3 = |v: &Vector3<f64>| {
                format!(
                    "({}, {}, {})",
                    hpea_fmt::rounded(v.x),
                    hpea_fmt::rounded(v.y),
                    hpea_fmt::rounded(v.z)
                )
            };
            outln!(
                "reflected mass {} kg at {} m on `{}` = {} m in the base frame, along u = {}",
                hpea_fmt::rounded(r.reflected_mass_kg),
                v3(&point),
                args.link,
                v3(&p),
                v3(&u)
            );
            outln!(
                "mass matrix M(q) over {}:",
                robot
                    .free_joints()
                    .map(|j| j.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            for row in rows {
                outln!(
                    "  {}",
                    row.iter()
                        .map(|x| format!("{:>12.6}", x))
                        .collect::<Vec<_>>()
                        .join(" ")
                );
            }
        }
    }
    Ok(())
}

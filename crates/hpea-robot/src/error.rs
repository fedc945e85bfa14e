//! The errors of this crate: every one names the file, link or joint at fault.

use hpea_fmt::InvalidParameter;

/// What can go wrong loading a robot description or evaluating it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RobotError {
    /// A value outside its allowed range (a joint position, a payload, a direction).
    #[error(transparent)]
    InvalidParameter(#[from] InvalidParameter),
    /// The URDF file could not be read.
    #[error("cannot read the URDF {path}: {message}")]
    Read {
        /// The file as given.
        path: String,
        /// The operating system's reason.
        message: String,
    },
    /// The text is not a URDF urdf-rs can parse.
    #[error("not a valid URDF: {message}")]
    Parse {
        /// urdf-rs's message.
        message: String,
    },
    /// A joint type this crate does not model.
    #[error(
        "joint `{joint}` has type `{joint_type}` (allowed: revolute, continuous, prismatic, fixed)"
    )]
    UnsupportedJointType {
        /// The joint.
        joint: String,
        /// Its type as written.
        joint_type: String,
    },
    /// A link's collision (or visual, where it is used as collision) element is unusable:
    /// a size that is not a finite number above 0, a non-finite origin.
    #[error("link `{link}`: {message}")]
    Geometry {
        /// The link.
        link: String,
        /// The element, the field, its value and the allowed range.
        message: String,
    },
    /// A movable joint whose axis has zero length.
    #[error("joint `{joint}` has an axis of zero length (axis xyz = {axis})")]
    ZeroAxis {
        /// The joint.
        joint: String,
        /// The axis as written.
        axis: String,
    },
    /// A link's inertial is not physical.
    #[error("link `{link}` has an invalid inertial: {message}")]
    Inertial {
        /// The link.
        link: String,
        /// What is wrong.
        message: String,
    },
    /// A joint's numbers are unusable (non-finite origin, lower limit above upper, ...).
    #[error("joint `{joint}`: {message}")]
    Joint {
        /// The joint.
        joint: String,
        /// What is wrong.
        message: String,
    },
    /// The links do not form one tree: a loop, a link with two parents, an unknown link, two
    /// roots.
    #[error("the links do not form a tree: {message}")]
    NotATree {
        /// Which links and joints break it.
        message: String,
    },
    /// A free joint that moves no mass and no inertia: the mass matrix would be singular.
    #[error("free joint `{joint}` moves no mass or inertia: the mass matrix would be singular (lock it with --lock {joint}=VALUE or give its links an inertial)")]
    MovesNoMass {
        /// The joint.
        joint: String,
    },
    /// The mass matrix is not positive definite at this configuration.
    #[error("the mass matrix is not positive definite at this configuration (joint `{joint}`): the free joints are not independent here")]
    SingularMassMatrix {
        /// The first joint whose pivot failed in the Cholesky factorisation.
        joint: String,
    },
    /// The point cannot move along the direction at this configuration: the reflected mass is
    /// unbounded (not a number that can be assessed).
    #[error("the point on link `{link}` cannot move along the direction at this configuration (J^T u = 0): the reflected mass is unbounded")]
    CannotMoveAlong {
        /// The link.
        link: String,
    },
    /// A name that is not in the robot.
    #[error("{what} `{name}` is not in the robot (known: {known})")]
    UnknownName {
        /// `link` or `joint`.
        what: &'static str,
        /// The name as given.
        name: String,
        /// The names it has.
        known: String,
    },
    /// A mesh that geometry needs cannot be found.
    #[error("link `{link}`: mesh `{file}` not found (searched: {searched})")]
    MeshNotFound {
        /// The link whose collision geometry needs it.
        link: String,
        /// The filename as written in the URDF.
        file: String,
        /// Where it was looked for.
        searched: String,
    },
    /// A result that is not finite: never a number to assess.
    #[error("non-finite result: {what}")]
    NonFinite {
        /// Which quantity.
        what: String,
    },
}

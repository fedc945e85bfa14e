//! One configuration of the robot, evaluated once and queried many times: the link poses,
//! the link velocities for a joint velocity, the mass matrix and its factor, and the
//! reflected mass at any point along any direction. A trajectory check asks these questions
//! for every robot part and body region at every sample; [`Robot::reflected_mass`] would
//! redo the forward kinematics and the composite-rigid-body pass for each.
//!
//! Poses, the mass matrix and the reflected mass are the numbers the single-shot methods
//! give ([`Robot::link_poses`], [`Robot::mass_matrix`], [`Robot::reflected_mass`]) bit for
//! bit: the same passes in the same order. A point velocity is `v_O + omega x x` from the
//! link's twist, equal to [`Robot::point_velocity`]'s `J qdot` up to rounding (tests below).

use nalgebra::{Cholesky, DMatrix, DVector, Dyn, Isometry3, Matrix3xX, Unit, Vector3};

use crate::dynamics::ReflectedMass;
use crate::error::RobotError;
use crate::model::Robot;

/// The robot at one configuration `q` (free joints), with a joint velocity `qdot`.
#[derive(Debug, Clone)]
pub struct Configuration<'a> {
    robot: &'a Robot,
    poses: Vec<Isometry3<f64>>,
    frames: Vec<Isometry3<f64>>,
    mass_matrix: DMatrix<f64>,
    factor: Cholesky<f64, Dyn>,
    /// `(omega, v_O)` of every link (base frame; `v_O` the velocity of the body point at the
    /// base origin), for `qdot`.
    link_twists: Vec<(Vector3<f64>, Vector3<f64>)>,
}

impl Robot {
    /// Evaluates the robot at `q` moving at `qdot` (both over the free joints): errors as
    /// [`Robot::joint_positions`] for `q`, a `qdot` of the wrong length or not finite, a mass
    /// matrix that is not positive definite (naming the joint).
    pub fn configuration(&self, q: &[f64], qdot: &[f64]) -> Result<Configuration<'_>, RobotError> {
        if qdot.len() != self.dof() || qdot.iter().any(|x| !x.is_finite()) {
            return Err(hpea_fmt::InvalidParameter::new(
                "qdot",
                format!("{} values", qdot.len()),
                format!("{} finite values", self.dof()),
            )
            .into());
        }
        let pos = self.joint_positions(q)?;
        let (poses, frames) = self.poses_at(&pos);
        let mass_matrix = self.mass_matrix_at(&poses, &frames);
        let factor = self.factor(&mass_matrix)?;
        let movable_qdot = self.selection() * DVector::from_column_slice(qdot);
        let twists = self.twists(&frames);
        let link_twists = (0..self.links.len())
            .map(|l| {
                let mut w = Vector3::zeros();
                let mut v = Vector3::zeros();
                for (col, &j) in self.movable.iter().enumerate() {
                    if self.moves(j, l) {
                        w += twists[col].0 * movable_qdot[col];
                        v += twists[col].1 * movable_qdot[col];
                    }
                }
                (w, v)
            })
            .collect();
        Ok(Configuration {
            robot: self,
            poses,
            frames,
            mass_matrix,
            factor,
            link_twists,
        })
    }
}

impl Configuration<'_> {
    /// The pose of link `l` (index into [`Robot::links`]) in the base frame.
    pub fn link_pose(&self, l: usize) -> &Isometry3<f64> {
        &self.poses[l]
    }

    /// The angular velocity of link `l`, rad/s, base frame.
    pub fn angular_velocity(&self, l: usize) -> Vector3<f64> {
        self.link_twists[l].0
    }

    /// The velocity (m/s, base frame) of the point of link `l` that is at `x_base_m` (base
    /// frame) now: `v_O + omega x x`.
    pub fn velocity_at(&self, l: usize, x_base_m: &Vector3<f64>) -> Vector3<f64> {
        let (w, v) = self.link_twists[l];
        v + w.cross(x_base_m)
    }

    /// `M(q)` over the free joints.
    pub fn mass_matrix(&self) -> &DMatrix<f64> {
        &self.mass_matrix
    }

    /// The point's linear-velocity Jacobian (3 x n) and its base-frame position.
    pub fn point_jacobian(
        &self,
        l: usize,
        point_link_m: &Vector3<f64>,
    ) -> (Vector3<f64>, Matrix3xX<f64>) {
        self.robot
            .point_jacobian_at(&self.poses, &self.frames, l, point_link_m)
    }

    /// The reflected mass at `point_link_m` on link `l` along the unit `direction` (base
    /// frame), as [`Robot::reflected_mass`] computes it (Khatib 1995); the mass matrix is not
    /// copied into the result (it is [`Configuration::mass_matrix`]).
    pub fn reflected_mass(
        &self,
        l: usize,
        point_link_m: &Vector3<f64>,
        direction: &Unit<Vector3<f64>>,
    ) -> Result<ReflectedMass, RobotError> {
        let link = &self.robot.links[l].name;
        let (x, jac) = self.point_jacobian(l, point_link_m);
        let jt_u = jac.transpose() * direction.into_inner();
        if jt_u.norm() <= 1e-12 * (1.0 + jac.norm()) {
            return Err(RobotError::CannotMoveAlong { link: link.clone() });
        }
        let inverse_mass = jt_u.dot(&self.factor.solve(&jt_u));
        let m_u = 1.0 / inverse_mass;
        if !m_u.is_finite() || m_u <= 0.0 {
            return Err(RobotError::NonFinite {
                what: format!("reflected mass on `{link}` ({m_u})"),
            });
        }
        Ok(ReflectedMass {
            reflected_mass_kg: m_u,
            point_base_m: x,
            direction: *direction,
            mass_matrix: DMatrix::zeros(0, 0),
            jacobian: jac,
        })
    }

    /// The gravity torques `g(q)` over the free joints, N m: the torques that hold the arm
    /// still, `g = dV/dq = -sum_l m_l J_l^T g_0` (`J_l` the linear Jacobian of link `l`'s
    /// centre of mass, `g_0` the gravitational acceleration in the base frame, e.g.
    /// `(0, 0, -9.80665)` m/s^2 with the base's z axis up, as REP 103 puts it), so that
    /// `M(q) q'' + g(q) = tau` at rest (Featherstone 2008, section 5.3). The payload counts
    /// when it is attached ([`Robot::with_payload`]).
    pub fn gravity_torque_nm(&self, g0_m_per_s2: &Vector3<f64>) -> DVector<f64> {
        let mut g = DVector::zeros(self.robot.dof());
        for (l, link) in self.robot.links.iter().enumerate() {
            if link.mass.mass_kg == 0.0 {
                continue;
            }
            let (_, jac) = self.point_jacobian(l, &link.mass.com_m);
            g -= link.mass.mass_kg * (jac.transpose() * g0_m_per_s2);
        }
        g
    }

    /// The joint frame of joint `j` (its origin and axis before its own motion), base frame:
    /// the axis `a_j` and a point `p_j` on it.
    pub fn joint_axis(&self, j: usize) -> (Vector3<f64>, Vector3<f64>) {
        let joint = &self.robot.joints[j];
        let f = &self.frames[j];
        (f.rotation * joint.axis.into_inner(), f.translation.vector)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ARM: &str = include_str!("../../../robots/ur5e.urdf");

    /// The cached configuration gives the single-shot methods' numbers exactly.
    #[test]
    fn equals_the_single_shot_methods() {
        let robot = Robot::from_urdf_str(ARM, &[]).unwrap();
        let q = [0.3, -1.2, 1.1, -0.4, 0.9, 0.2];
        let qdot = [0.5, -0.3, 0.8, 0.1, -0.6, 1.0];
        let c = robot.configuration(&q, &qdot).unwrap();
        assert_eq!(c.mass_matrix(), &robot.mass_matrix(&q).unwrap());
        let p = Vector3::new(0.01, -0.02, 0.05);
        for (l, link) in robot.links.iter().enumerate() {
            assert_eq!(c.link_pose(l), &robot.link_poses(&q).unwrap()[l]);
            let x = (c.link_pose(l) * nalgebra::Point3::from(p)).coords;
            let v1 = c.velocity_at(l, &x);
            let v2 = robot.point_velocity(&q, &qdot, &link.name, &p).unwrap();
            assert!(
                (v1 - v2).norm() <= 1e-12 * (1.0 + v2.norm()),
                "{}: {v1} {v2}",
                link.name
            );
            let u = Unit::new_normalize(Vector3::new(0.3, -0.5, 0.8));
            match (
                c.reflected_mass(l, &p, &u),
                robot.reflected_mass(&q, &link.name, &p, &u),
            ) {
                (Ok(a), Ok(b)) => assert_eq!(a.reflected_mass_kg, b.reflected_mass_kg),
                (Err(_), Err(_)) => {}
                (a, b) => panic!("{}: {a:?} vs {b:?}", link.name),
            }
        }
    }

    /// `g(q)` is the gradient of the potential energy `sum_l m_l g0 z_l`, computed here by
    /// central differences from the link poses alone (no Jacobian).
    #[test]
    fn gravity_torque_is_the_gradient_of_the_potential() {
        let robot = Robot::from_urdf_str(ARM, &[]).unwrap();
        let q = [0.3, -1.2, 1.1, -0.4, 0.9, 0.2];
        let g0 = Vector3::new(0.0, 0.0, -9.80665);
        let c = robot.configuration(&q, &[0.0; 6]).unwrap();
        let g = c.gravity_torque_nm(&g0);
        let potential = |q: &[f64]| -> f64 {
            let poses = robot.link_poses(q).unwrap();
            robot
                .links
                .iter()
                .zip(&poses)
                .map(|(l, p)| {
                    let x = p * nalgebra::Point3::from(l.mass.com_m);
                    -l.mass.mass_kg * g0.dot(&x.coords)
                })
                .sum()
        };
        let h = 1e-6;
        for i in 0..6 {
            let (mut a, mut b) = (q, q);
            a[i] += h;
            b[i] -= h;
            let fd = (potential(&a) - potential(&b)) / (2.0 * h);
            assert!(
                (fd - g[i]).abs() <= 1e-6 * (1.0 + fd.abs()),
                "joint {i}: {fd} vs {}",
                g[i]
            );
        }
        assert!(
            g.norm() > 1.0,
            "the UR5e at this pose is loaded by gravity: {g}"
        );
    }

    #[test]
    fn a_bad_qdot_names_the_field() {
        let robot = Robot::from_urdf_str(ARM, &[]).unwrap();
        let e = robot.configuration(&[0.0; 6], &[0.0; 5]).unwrap_err();
        assert!(e.to_string().contains("qdot"), "{e}");
        let e = robot.configuration(&[0.0; 6], &[f64::NAN; 6]).unwrap_err();
        assert!(e.to_string().contains("qdot"), "{e}");
    }
}

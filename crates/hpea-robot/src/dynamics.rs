//! Forward kinematics, the joint-space mass matrix by the composite-rigid-body algorithm, the
//! point Jacobian and the reflected mass along a direction (Khatib 1995).
//!
//! Everything is computed in the base frame. A movable joint `j` with unit axis `a_j` through
//! `p_j` (base frame, at the current configuration) has the twist `s_j = (omega, v_O)`:
//! `(a_j, p_j x a_j)` if revolute or continuous, `(0, a_j)` if prismatic, where `v_O` is the
//! velocity of the body point at the base origin. The mass matrix over all movable joints is
//! (Featherstone, *Rigid Body Dynamics Algorithms*, 2008, section 6.2, in the base frame):
//!
//! `M_ij = s_i . (I^C_k s_j)`, `k` the deeper of the two joints' child links, zero unless one
//! joint is an ancestor of the other,
//!
//! with `I^C_k` the composite inertia of the subtree below link `k`: mass `m`, first moment
//! `h = sum m_l c_l`, rotational inertia about the origin `I_O = sum (I_l + m_l [c_l]^T [c_l])`,
//! whose momentum under a twist `(omega, v)` is `p = m v + omega x h`, `L = I_O omega + h x v`,
//! and `s_i . (p, L) = omega_i . L + v_i . p`. Locked and mimic joints are then eliminated
//! through the selection `S` (`qdot_movable = S qdot_free`: a free joint's row is a unit row,
//! a mimic joint's row its multiplier times its leader's row, a locked joint's row zero):
//! `M(q) = S^T M_movable S`, `J(q) = J_movable S`. A joint's armature (the rotor inertia
//! reflected through its gear, [`Robot::with_armature`]) is added to its own diagonal of
//! `M_movable` first.

use nalgebra::{Cholesky, DMatrix, Isometry3, Matrix3, Matrix3xX, Unit, UnitQuaternion, Vector3};

use crate::error::RobotError;
use crate::model::{JointKind, JointRole, Robot};

/// The reflected mass at a point along a direction, with what it was computed from.
#[derive(Debug, Clone, PartialEq)]
pub struct ReflectedMass {
    /// `m_u = 1 / (u^T J M^-1 J^T u)` (Khatib 1995, eq. 11 for a one-dimensional task).
    pub reflected_mass_kg: f64,
    /// The point in the base frame.
    pub point_base_m: Vector3<f64>,
    /// The unit direction `u` in the base frame.
    pub direction: Unit<Vector3<f64>>,
    /// `M(q)` over the free joints (n x n).
    pub mass_matrix: DMatrix<f64>,
    /// The point's linear-velocity Jacobian over the free joints (3 x n).
    pub jacobian: Matrix3xX<f64>,
}

impl Robot {
    /// The position of every joint (by index into [`Robot::joints`]; 0 for fixed joints) for
    /// the free-joint positions `q`: free joints from `q`, locked ones at their value, mimic
    /// ones `multiplier q_leader + offset`. `q` must have [`Robot::dof`] finite entries within
    /// the joints' limits.
    pub fn joint_positions(&self, q: &[f64]) -> Result<Vec<f64>, RobotError> {
        if q.len() != self.dof() {
            let names: Vec<&str> = self.free_joints().map(|j| j.name.as_str()).collect();
            return Err(hpea_fmt::InvalidParameter::new(
                "q",
                format!("{} values", q.len()),
                format!("{} values, for {}", self.dof(), names.join(", ")),
            )
            .into());
        }
        for (i, &j) in self.free.iter().enumerate() {
            self.check_position(j, q[i], &format!("q[{}]", self.joints[j].name))?;
        }
        Ok((0..self.joints.len())
            .map(|j| self.position_of(j, q))
            .collect())
    }

    fn position_of(&self, j: usize, q: &[f64]) -> f64 {
        match self.joints[j].role {
            JointRole::Fixed => 0.0,
            JointRole::Free { index } => q[index],
            JointRole::Locked { value } => value,
            JointRole::Mimic {
                leader,
                multiplier,
                offset,
            } => multiplier * self.position_of(leader, q) + offset,
        }
    }

    /// The pose of every link in the base (root link) frame at `q`.
    pub fn link_poses(&self, q: &[f64]) -> Result<Vec<Isometry3<f64>>, RobotError> {
        let pos = self.joint_positions(q)?;
        Ok(self.poses_at(&pos).0)
    }

    /// Link poses and, per joint, the joint frame in the base frame (before its motion).
    pub(crate) fn poses_at(&self, pos: &[f64]) -> (Vec<Isometry3<f64>>, Vec<Isometry3<f64>>) {
        let mut link = vec![Isometry3::identity(); self.links.len()];
        let mut frame = vec![Isometry3::identity(); self.joints.len()];
        for &l in self.order.iter().skip(1) {
            let Some(j) = self.links[l].parent_joint else {
                continue;
            };
            let joint = &self.joints[j];
            let f = link[joint.parent] * joint.origin;
            frame[j] = f;
            let motion = match joint.kind {
                JointKind::Revolute | JointKind::Continuous => Isometry3::from_parts(
                    nalgebra::Translation3::identity(),
                    UnitQuaternion::from_axis_angle(&joint.axis, pos[j]),
                ),
                JointKind::Prismatic => Isometry3::from_parts(
                    nalgebra::Translation3::from(joint.axis.into_inner() * pos[j]),
                    UnitQuaternion::identity(),
                ),
                JointKind::Fixed => Isometry3::identity(),
            };
            link[l] = f * motion;
        }
        (link, frame)
    }

    /// The twist `(omega, v_O)` of each movable joint (in [`Robot::movable`] order).
    pub(crate) fn twists(&self, frames: &[Isometry3<f64>]) -> Vec<(Vector3<f64>, Vector3<f64>)> {
        self.movable
            .iter()
            .map(|&j| {
                let joint = &self.joints[j];
                let a = frames[j].rotation * joint.axis.into_inner();
                let p = frames[j].translation.vector;
                match joint.kind {
                    JointKind::Prismatic => (Vector3::zeros(), a),
                    _ => (a, p.cross(&a)),
                }
            })
            .collect()
    }

    /// `S`: movable joint velocities from free joint velocities (module docs).
    pub(crate) fn selection(&self) -> DMatrix<f64> {
        let mut s = DMatrix::zeros(self.movable.len(), self.dof());
        for (row, &j) in self.movable.iter().enumerate() {
            let mut k = j;
            let mut factor = 1.0;
            loop {
                match self.joints[k].role {
                    JointRole::Free { index } => {
                        s[(row, index)] = factor;
                        break;
                    }
                    JointRole::Mimic {
                        leader, multiplier, ..
                    } => {
                        factor *= multiplier;
                        k = leader;
                    }
                    JointRole::Locked { .. } | JointRole::Fixed => break,
                }
            }
        }
        s
    }

    /// Whether movable joint `j` moves link `l` (`l` is in the subtree of `j`'s child).
    pub(crate) fn moves(&self, j: usize, l: usize) -> bool {
        let mut link = l;
        while let Some(pj) = self.links[link].parent_joint {
            if pj == j {
                return true;
            }
            link = self.joints[pj].parent;
        }
        false
    }

    /// The joint-space mass matrix `M(q)` over the free joints (n x n, symmetric), by the
    /// composite-rigid-body algorithm (module docs).
    ///
    /// Errors: `q` outside the limits, or a matrix that is not finite: finite URDF values can
    /// still overflow (a joint origin of 1e300 m squares to infinity, and infinity less
    /// infinity is NaN), and a NaN mass matrix is never a model to assess (issue 24).
    pub fn mass_matrix(&self, q: &[f64]) -> Result<DMatrix<f64>, RobotError> {
        let pos = self.joint_positions(q)?;
        let (poses, frames) = self.poses_at(&pos);
        let m = self.mass_matrix_at(&poses, &frames);
        if m.iter().any(|x| !x.is_finite()) {
            return Err(RobotError::NonFinite {
                what: format!(
                    "the mass matrix of `{}` at q = {q:?} (a URDF origin, mass or inertia too large for the arithmetic: check them)",
                    self.name
                ),
            });
        }
        Ok(m)
    }

    pub(crate) fn mass_matrix_at(
        &self,
        poses: &[Isometry3<f64>],
        frames: &[Isometry3<f64>],
    ) -> DMatrix<f64> {
        // Composite inertia of each link's subtree, accumulated leaves first.
        let mut mass = vec![0.0; self.links.len()];
        let mut first = vec![Vector3::zeros(); self.links.len()];
        let mut about_origin = vec![Matrix3::zeros(); self.links.len()];
        for (l, link) in self.links.iter().enumerate() {
            let b = &link.mass;
            let r = poses[l].rotation.to_rotation_matrix().into_inner();
            let c = poses[l] * nalgebra::Point3::from(b.com_m);
            let c = c.coords;
            mass[l] = b.mass_kg;
            first[l] = c * b.mass_kg;
            about_origin[l] = r * b.inertia_kg_m2 * r.transpose()
                + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * b.mass_kg;
        }
        for &l in self.order.iter().rev() {
            if let Some(j) = self.links[l].parent_joint {
                let p = self.joints[j].parent;
                mass[p] += mass[l];
                first[p] = first[p] + first[l];
                about_origin[p] = about_origin[p] + about_origin[l];
            }
        }
        let twists = self.twists(frames);
        let n = self.movable.len();
        let mut m_full = DMatrix::zeros(n, n);
        for b in 0..n {
            let jb = self.movable[b];
            let k = self.joints[jb].child;
            let (w, v) = twists[b];
            let momentum = mass[k] * v + w.cross(&first[k]);
            let angular = about_origin[k] * w + first[k].cross(&v);
            for a in 0..n {
                let ja = self.movable[a];
                if ja == jb || self.moves(ja, k) {
                    let (wa, va) = twists[a];
                    let value = wa.dot(&angular) + va.dot(&momentum);
                    m_full[(a, b)] = value;
                    m_full[(b, a)] = value;
                }
            }
        }
        for (a, &j) in self.movable.iter().enumerate() {
            m_full[(a, a)] += self.joints[j].armature;
        }
        let s = self.selection();
        s.transpose() * m_full * s
    }

    /// The linear-velocity Jacobian (3 x n, base frame) of the point `point_link_m` (in the
    /// frame of link `link`) over the free joints: column `j` is `a_j x (x - p_j)` for a
    /// revolute joint and `a_j` for a prismatic one, through the selection `S`.
    pub fn point_jacobian(
        &self,
        q: &[f64],
        link: &str,
        point_link_m: &Vector3<f64>,
    ) -> Result<Matrix3xX<f64>, RobotError> {
        let l = self.link_index(link)?;
        let pos = self.joint_positions(q)?;
        let (poses, frames) = self.poses_at(&pos);
        Ok(self.point_jacobian_at(&poses, &frames, l, point_link_m).1)
    }

    pub(crate) fn point_jacobian_at(
        &self,
        poses: &[Isometry3<f64>],
        frames: &[Isometry3<f64>],
        l: usize,
        point_link_m: &Vector3<f64>,
    ) -> (Vector3<f64>, Matrix3xX<f64>) {
        let x = (poses[l] * nalgebra::Point3::from(*point_link_m)).coords;
        let twists = self.twists(frames);
        let mut j_full = Matrix3xX::zeros(self.movable.len());
        for (col, &j) in self.movable.iter().enumerate() {
            if self.moves(j, l) {
                let (w, v) = twists[col];
                j_full.set_column(col, &(v + w.cross(&x)));
            }
        }
        (x, j_full * self.selection())
    }

    /// The reflected mass at `point_link_m` on `link` along `direction` (base frame, any
    /// non-zero length: it is normalised): `m_u = 1 / (u^T J M^-1 J^T u)` (Khatib, "Inertial
    /// properties in robotic manipulation: an object-level framework", IJRR 14(1), 1995).
    ///
    /// Errors: an unknown link, `q` outside the limits, a zero direction, a mass matrix that
    /// is not positive definite (naming the joint), a point that cannot move along `u` (the
    /// reflected mass would be unbounded), a non-finite result.
    pub fn reflected_mass(
        &self,
        q: &[f64],
        link: &str,
        point_link_m: &Vector3<f64>,
        direction: &Vector3<f64>,
    ) -> Result<ReflectedMass, RobotError> {
        let l = self.link_index(link)?;
        if point_link_m.iter().any(|x| !x.is_finite()) {
            return Err(hpea_fmt::InvalidParameter::new(
                "point",
                format!("{} {} {}", point_link_m.x, point_link_m.y, point_link_m.z),
                "three finite numbers, m, in the link's frame",
            )
            .into());
        }
        let norm = direction.norm();
        if !norm.is_finite() || norm < 1e-12 {
            return Err(hpea_fmt::InvalidParameter::new(
                "direction",
                format!("{} {} {}", direction.x, direction.y, direction.z),
                "a finite, non-zero vector in the base frame",
            )
            .into());
        }
        let u = Unit::new_normalize(*direction);
        // One configuration at rest (the reflected mass does not depend on the velocity).
        let config = self.configuration(q, &vec![0.0; self.dof()])?;
        let mut out = config.reflected_mass(l, point_link_m, &u)?;
        out.mass_matrix = config.mass_matrix().clone();
        Ok(out)
    }

    /// The Cholesky factor of `m`, or the first free joint whose leading minor fails.
    pub(crate) fn factor(
        &self,
        m: &DMatrix<f64>,
    ) -> Result<Cholesky<f64, nalgebra::Dyn>, RobotError> {
        if m.iter().any(|x| !x.is_finite()) {
            return Err(RobotError::NonFinite {
                what: "mass matrix".into(),
            });
        }
        if let Some(c) = Cholesky::new(m.clone()) {
            return Ok(c);
        }
        let n = m.nrows();
        let bad = (1..=n)
            .find(|&k| Cholesky::new(m.view((0, 0), (k, k)).into_owned()).is_none())
            .unwrap_or(n)
            - 1;
        Err(RobotError::SingularMassMatrix {
            joint: self.joints[self.free[bad]].name.clone(),
        })
    }
}

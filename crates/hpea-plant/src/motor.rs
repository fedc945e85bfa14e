//! The motor's calibration map `f_m` (eq. 9) and its inverse `f_m'` (eq. 18).

use crate::error::PlantError;

/// A piecewise-linear, odd-symmetric, non-decreasing map from amplifier command (V) to
/// torque (N m), given by its points for `u >= 0`.
#[derive(Debug, Clone, PartialEq)]
pub struct MotorMap {
    points: Vec<(f64, f64)>,
}

impl MotorMap {
    /// Checks and stores the points: they start at (0, 0), the commands increase strictly,
    /// the torques never decrease and the last torque is positive.
    pub fn new(points: &[(f64, f64)]) -> Result<Self, PlantError> {
        let field = "motor.calibration_v_nm";
        let bad = |why: &str| PlantError::invalid(field, format!("{points:?}"), why);
        if points.len() < 2 {
            return Err(bad("at least two (command V, torque N m) points"));
        }
        if points[0] != (0.0, 0.0) {
            return Err(bad("a first point of (0, 0)"));
        }
        for w in points.windows(2) {
            let ((u0, t0), (u1, t1)) = (w[0], w[1]);
            if !(u1.is_finite() && t1.is_finite() && u1 > u0 && t1 >= t0) {
                return Err(bad(
                    "finite points with strictly increasing commands and non-decreasing torques",
                ));
            }
        }
        if points[points.len() - 1].1 <= 0.0 {
            return Err(bad("a positive torque at the largest command"));
        }
        Ok(MotorMap {
            points: points.to_vec(),
        })
    }

    /// `tau = f_m(u)`; commands beyond the last point give the last torque.
    pub fn torque_nm(&self, command_v: f64) -> f64 {
        let u = command_v.abs();
        let mut prev = self.points[0];
        for &p in &self.points[1..] {
            if u <= p.0 {
                let f = (u - prev.0) / (p.0 - prev.0);
                return command_v.signum() * (prev.1 + f * (p.1 - prev.1));
            }
            prev = p;
        }
        command_v.signum() * prev.1
    }

    /// `u = f_m'(tau)` (eq. 18): the smallest command giving `tau`; torques beyond the map's
    /// range give the largest command. Zero torque gives zero command.
    pub fn command_v(&self, torque_nm: f64) -> f64 {
        let t = torque_nm.abs();
        if t == 0.0 || !t.is_finite() {
            return 0.0;
        }
        let mut prev = self.points[0];
        for &p in &self.points[1..] {
            if t <= p.1 && p.1 > prev.1 {
                let f = (t - prev.1) / (p.1 - prev.1);
                return torque_nm.signum() * (prev.0 + f * (p.0 - prev.0));
            }
            prev = p;
        }
        torque_nm.signum() * prev.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::MotorParams;

    #[test]
    fn inverse_undoes_the_map_outside_the_dead_band() {
        let m = MotorMap::new(&MotorParams::default().calibration_v_nm).unwrap();
        for tau in [-3.2, -1.0, -0.01, 0.01, 0.5, 1.09, 3.0] {
            let u = m.command_v(tau);
            assert!((m.torque_nm(u) - tau).abs() < 1e-12, "tau {tau}: u {u}");
        }
        assert_eq!(m.torque_nm(0.03), 0.0, "dead band");
        assert_eq!(m.torque_nm(20.0), 3.25, "saturates at the last point");
    }

    #[test]
    fn bad_maps_are_rejected() {
        assert!(MotorMap::new(&[(0.0, 0.0)]).is_err());
        assert!(MotorMap::new(&[(0.1, 0.0), (1.0, 1.0)]).is_err());
        assert!(MotorMap::new(&[(0.0, 0.0), (1.0, 1.0), (0.5, 2.0)]).is_err());
        assert!(MotorMap::new(&[(0.0, 0.0), (1.0, 1.0), (2.0, 0.5)]).is_err());
        assert!(MotorMap::new(&[(0.0, 0.0), (1.0, f64::NAN)]).is_err());
    }
}

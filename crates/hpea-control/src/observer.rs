//! Collision detection from the robot's own signals: the generalized-momentum observer of
//! De Luca and Mattone (2005), "Sensorless robot collision detection and hybrid
//! force/motion control", ICRA 2005, on the HPEA's single joint.
//!
//! With `p = I omega` the joint's momentum, eq. 1 reads
//! `p' = tau_m + tau_p - tau_g(theta) - tau_f(omega) + tau_ext`, and the residual
//!
//! ```text
//! r(t) = K_O [ p(t) - p(0) - int_0^t (tau_m + tau_p - tau_g - tau_f + r) ds ]
//! ```
//!
//! obeys `r' = K_O (tau_ext - r)`: a first-order estimate of the external torque with the
//! time constant `1/K_O`, needing no acceleration. The observer sees only what the
//! controller sees: the encoder angle (differentiated as the controller does: backward
//! difference, first-order filter at `controller.velocity_filter_hz`), the commanded motor
//! torque, and the pneumatic torque estimated from the sensed chamber pressures (eq. 2,
//! `tau_p = A_g r_p (P_1 - P_2)`); gravity (eq. 10), the inertia and the friction
//! (`tau_f^+`, `tau_f^-` of Table 3, by the sign of the velocity) are the controller's
//! nominal model. Integrated by the rectangle rule at the controller's sample period.

use hpea_plant::{PlantParams, Sensed};

/// The observer's state.
#[derive(Debug, Clone)]
pub struct MomentumObserver {
    gain_per_s: f64,
    period_s: f64,
    inertia_kg_m2: f64,
    /// The cylinders the controller assumes: the pneumatic torque of eq. 2.
    geometry: hpea_pneumatics::RackAndPinion,
    gravity_nm: f64,
    friction_nm: (f64, f64),
    filter_gain: f64,
    omega_rad_per_s: f64,
    prev_theta_rad: Option<f64>,
    p0: Option<f64>,
    integral: f64,
    residual_nm: f64,
}

impl MomentumObserver {
    /// An observer with gain `K_O = gain_per_s` for the controller `ctrl` and its model of
    /// the plant `model` (the controller's nominal values: `A_g`, `r_p`).
    pub fn new(gain_per_s: f64, ctrl: &crate::Controller, model: &PlantParams) -> Self {
        let p = ctrl.params();
        let model = p.model.applied_to(model);
        let (inertia, payload) = ctrl.payload_model();
        let period = p.period_s;
        MomentumObserver {
            gain_per_s,
            period_s: period,
            inertia_kg_m2: inertia,
            geometry: model.cylinders.rack_and_pinion(),
            gravity_nm: p.nominal_payload_distance_m
                * payload
                * hpea_plant::params::GRAVITY_M_PER_S2,
            friction_nm: (p.friction.positive_torque_nm, p.friction.negative_torque_nm),
            filter_gain: 1.0 - (-2.0 * std::f64::consts::PI * p.velocity_filter_hz * period).exp(),
            omega_rad_per_s: 0.0,
            prev_theta_rad: None,
            p0: None,
            integral: 0.0,
            residual_nm: 0.0,
        }
    }

    /// One sample: the sensed signals and the motor torque commanded over the last sample
    /// interval. Returns the external torque estimate `r`, N m.
    pub fn update(&mut self, sensed: &Sensed, motor_torque_nm: f64) -> f64 {
        let t = self.period_s;
        let prev = self.prev_theta_rad.unwrap_or(sensed.theta_rad);
        self.omega_rad_per_s +=
            self.filter_gain * ((sensed.theta_rad - prev) / t - self.omega_rad_per_s);
        self.prev_theta_rad = Some(sensed.theta_rad);
        let w = self.omega_rad_per_s;
        let momentum = self.inertia_kg_m2 * w;
        let p0 = *self.p0.get_or_insert(momentum);
        let tau_p = self.geometry.torque_nm(sensed.p1_pa, sensed.p2_pa);
        let tau_g = self.gravity_nm * sensed.theta_rad.sin();
        let tau_f = if w > 0.0 {
            self.friction_nm.0
        } else if w < 0.0 {
            self.friction_nm.1
        } else {
            0.0
        };
        self.integral += t * (motor_torque_nm + tau_p - tau_g - tau_f + self.residual_nm);
        self.residual_nm = self.gain_per_s * (momentum - p0 - self.integral);
        self.residual_nm
    }

    /// The last external torque estimate, N m.
    pub fn residual_nm(&self) -> f64 {
        self.residual_nm
    }
}

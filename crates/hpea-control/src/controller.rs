//! The HPEA controller at 1 kHz (Fig. 4): model-based pneumatic position control (eq. 12)
//! with the adaptive friction compensator (eq. 13), desired chamber pressures (eqs. 14-16),
//! the motor PD (eqs. 17-18), and the model-based pressure controllers (eqs. 19-23).

use hpea_plant::params::GRAVITY_M_PER_S2;
use hpea_plant::{MotorMap, PlantParams, Sensed};
use serde::{Deserialize, Serialize};

use crate::error::ControlError;
use crate::inverse_valve::InverseValveModel;
use crate::trajectory::Setpoint;

/// Friction compensator of eq. 13 (Tables 3-4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FrictionCompensatorParams {
    /// `tau_f^+`, used while `theta_d' > 0` (Table 3: 0.2 N m).
    pub positive_torque_nm: f64,
    /// `tau_f^-`, used while `theta_d' < 0` (Table 3: -0.5 N m).
    pub negative_torque_nm: f64,
    /// `lambda^+` (Table 4: 0.004 N m per sample).
    pub increment_positive_nm: f64,
    /// `lambda^-` (Table 4: 0.004 N m per sample).
    pub increment_negative_nm: f64,
    /// `delta` (Table 4: 8e-5 rad, about one encoder count).
    pub threshold_rad: f64,
    /// `tau*_f,min` (Table 4: -1.5 N m).
    pub min_torque_nm: f64,
    /// `tau*_f,max` (Table 4: 1.5 N m).
    pub max_torque_nm: f64,
}

impl Default for FrictionCompensatorParams {
    fn default() -> Self {
        FrictionCompensatorParams {
            positive_torque_nm: 0.2,
            negative_torque_nm: -0.5,
            increment_positive_nm: 0.004,
            increment_negative_nm: 0.004,
            threshold_rad: 8e-5,
            min_torque_nm: -1.5,
            max_torque_nm: 1.5,
        }
    }
}

/// The controller's model of the actuator (`[controller.model]` in a scenario): the nominal
/// values it computes with (eqs. 2, 7, 3 and 9 inside eqs. 14-23), separate from the
/// plant's true values (`[plant]`). Every field left out takes the plant's value, so by
/// default the model and the plant agree exactly, as the paper's simulation assumes; a
/// field that is given is a mismatch between the data sheet the controller was written
/// with and the machine it drives (issue 14).
///
/// The friction the controller compensates (`controller.friction`) and the inertia and
/// payload of the gravity and acceleration feedforward in tracking
/// (`controller.nominal_*`) were already separate from the plant; the two payload fields
/// here are what an impact's controller assumes (by default it is told the impact's true
/// payload, see `hpea_coupled::impact_controller`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NominalModelParams {
    /// `A_g` of eq. 2 the controller assumes (default: the plant's, from its bore and rod).
    pub chamber_area_m2: Option<f64>,
    /// Pinion radius `r_p` (default: the plant's).
    pub pinion_radius_m: Option<f64>,
    /// CG1 volume at theta = 0, `V_01` (the dead volume of eq. 7; default: the plant's).
    pub cg1_volume_at_zero_m3: Option<f64>,
    /// CG2 volume at theta = 0, `V_02` (default: the plant's).
    pub cg2_volume_at_zero_m3: Option<f64>,
    /// Supply pressure, absolute (default: the plant's).
    pub supply_pressure_pa: Option<f64>,
    /// Atmospheric pressure, absolute (default: the plant's).
    pub atmospheric_pressure_pa: Option<f64>,
    /// Air temperature in eq. 3 (default: the plant's).
    pub temperature_k: Option<f64>,
    /// Ratio of specific heats `k` in eq. 3 (default: the plant's).
    pub heat_capacity_ratio: Option<f64>,
    /// Motor peak torque, the limit of eq. 17 (default: the plant's).
    pub motor_peak_torque_nm: Option<f64>,
    /// The motor calibration map `f_m` the controller inverts (eq. 9; default: the plant's
    /// true map).
    pub motor_calibration_v_nm: Option<Vec<(f64, f64)>>,
    /// Inertia of everything but the payload that an impact's controller assumes (default:
    /// the plant's `mechanics.base_inertia_kg_m2`).
    pub base_inertia_kg_m2: Option<f64>,
    /// Payload mass an impact's controller assumes (default: the impact's true payload).
    pub payload_mass_kg: Option<f64>,
}

impl NominalModelParams {
    /// Whether every value is the plant's (no field given).
    pub fn is_plant(&self) -> bool {
        *self == NominalModelParams::default()
    }

    /// Checks the given values; fields are named as in a scenario (`controller.model.*`).
    pub fn validate(&self) -> Result<(), ControlError> {
        for (f, v) in [
            ("controller.model.chamber_area_m2", self.chamber_area_m2),
            ("controller.model.pinion_radius_m", self.pinion_radius_m),
            (
                "controller.model.cg1_volume_at_zero_m3",
                self.cg1_volume_at_zero_m3,
            ),
            (
                "controller.model.cg2_volume_at_zero_m3",
                self.cg2_volume_at_zero_m3,
            ),
            (
                "controller.model.supply_pressure_pa",
                self.supply_pressure_pa,
            ),
            (
                "controller.model.atmospheric_pressure_pa",
                self.atmospheric_pressure_pa,
            ),
            ("controller.model.temperature_k", self.temperature_k),
            (
                "controller.model.motor_peak_torque_nm",
                self.motor_peak_torque_nm,
            ),
            (
                "controller.model.base_inertia_kg_m2",
                self.base_inertia_kg_m2,
            ),
        ] {
            if let Some(v) = v {
                hpea_fmt::positive(f, v)?;
            }
        }
        if let Some(k) = self.heat_capacity_ratio {
            hpea_fmt::within("controller.model.heat_capacity_ratio", k, 1.0, 1.67)?;
        }
        if let Some(m) = self.payload_mass_kg {
            hpea_fmt::non_negative("controller.model.payload_mass_kg", m)?;
        }
        if let Some(map) = &self.motor_calibration_v_nm {
            MotorMap::new(map)?;
        }
        Ok(())
    }

    /// The plant's true values with the given fields replaced: what the controller
    /// computes with. Only the fields the controller reads are changed.
    pub fn applied_to(&self, plant: &PlantParams) -> PlantParams {
        let mut m = plant.clone();
        let c = &mut m.cylinders;
        if let Some(area) = self.chamber_area_m2 {
            // A_g = 4 A_p - 2 A_r: keep the rod, choose the bore that gives this area.
            c.bore_m = hpea_pneumatics::bore_for_chamber_group_area_m(area, c.rod_diameter_m);
        }
        if let Some(r) = self.pinion_radius_m {
            c.pinion_radius_m = r;
        }
        if let Some(v) = self.cg1_volume_at_zero_m3 {
            c.cg1_volume_at_zero_m3 = v;
        }
        if let Some(v) = self.cg2_volume_at_zero_m3 {
            c.cg2_volume_at_zero_m3 = v;
        }
        let a = &mut m.air;
        if let Some(p) = self.supply_pressure_pa {
            a.supply_pressure_pa = p;
        }
        if let Some(p) = self.atmospheric_pressure_pa {
            a.atmospheric_pressure_pa = p;
        }
        if let Some(t) = self.temperature_k {
            a.temperature_k = t;
        }
        if let Some(k) = self.heat_capacity_ratio {
            a.heat_capacity_ratio = k;
        }
        if let Some(t) = self.motor_peak_torque_nm {
            m.motor.peak_torque_nm = t;
        }
        if let Some(map) = &self.motor_calibration_v_nm {
            m.motor.calibration_v_nm = map.clone();
        }
        if let Some(i) = self.base_inertia_kg_m2 {
            m.mechanics.base_inertia_kg_m2 = i;
        }
        if let Some(p) = self.payload_mass_kg {
            m.mechanics.payload_mass_kg = p;
        }
        m
    }
}

/// Controller parameters (Table 4 and this project's named choices).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerParams {
    /// Sampling period `T_s` (1 ms, Fig. 4's 1 kHz).
    pub period_s: f64,
    /// `K_P` (Table 4: 500 N m/rad).
    pub position_gain_nm_per_rad: f64,
    /// `K_D` (Table 4: 6 N m s/rad).
    pub derivative_gain_nm_s_per_rad: f64,
    /// `K_P,m` (Table 4: 700 N m/rad).
    pub motor_position_gain_nm_per_rad: f64,
    /// `K_D,m` (Table 4: 5 N m s/rad).
    pub motor_derivative_gain_nm_s_per_rad: f64,
    /// `K'_P` (Table 4: 70 1/s).
    pub pressure_gain_per_s: f64,
    /// `K_I` (Table 4: 50 1/s^2).
    pub pressure_integral_gain_per_s2: f64,
    /// Bound on the integrated pressure error `E_P` (this project's choice: 1000 Pa s, so
    /// `K_I E_P` can add at most 50 kPa/s).
    pub pressure_integral_limit_pa_s: f64,
    /// Adaptive friction compensation.
    pub friction: FrictionCompensatorParams,
    /// Cut-off of the first-order filter on the backward-difference velocity (this
    /// project's choice: 100 Hz).
    pub velocity_filter_hz: f64,
    /// Cut-off of the first-order filters on the backward-difference derivatives of the
    /// desired pressures, `P_d'` and `P_d''` (this project's choice: 100 Hz).
    pub pressure_derivative_filter_hz: f64,
    /// Motor on (hybrid) or off (pneumatic only).
    pub motor_enabled: bool,
    /// Nominal total inertia `I_total` the controller assumes (Table 3: 0.773 kg m^2).
    pub nominal_inertia_kg_m2: f64,
    /// Nominal payload mass for the gravity feedforward (1.4 kg).
    pub nominal_payload_mass_kg: f64,
    /// Nominal payload distance (0.7 m).
    pub nominal_payload_distance_m: f64,
    /// The controller's model of the actuator (`[controller.model]`; default: the plant's
    /// true values).
    pub model: NominalModelParams,
}

impl Default for ControllerParams {
    fn default() -> Self {
        ControllerParams {
            period_s: 1e-3,
            position_gain_nm_per_rad: 500.0,
            derivative_gain_nm_s_per_rad: 6.0,
            motor_position_gain_nm_per_rad: 700.0,
            motor_derivative_gain_nm_s_per_rad: 5.0,
            pressure_gain_per_s: 70.0,
            pressure_integral_gain_per_s2: 50.0,
            pressure_integral_limit_pa_s: 1000.0,
            friction: FrictionCompensatorParams::default(),
            velocity_filter_hz: 100.0,
            pressure_derivative_filter_hz: 100.0,
            motor_enabled: true,
            nominal_inertia_kg_m2: 0.773,
            nominal_payload_mass_kg: 1.4,
            nominal_payload_distance_m: 0.7,
            model: NominalModelParams::default(),
        }
    }
}

impl ControllerParams {
    /// Checks the values that must agree with the plant: the sample period is a whole
    /// number of plant steps and equals the PWM period (one duty per sample).
    pub fn validate_with_plant(&self, plant: &PlantParams) -> Result<(), ControlError> {
        let dt = plant.integration.dt_s;
        let ratio = self.period_s / dt;
        if ratio < 1.0 - 1e-9 || (ratio - ratio.round()).abs() > 1e-6 {
            return Err(ControlError::invalid(
                "controller.period_s",
                self.period_s,
                &format!("a whole multiple of plant.integration.dt_s = {dt} s"),
            ));
        }
        if (plant.valves.pwm_period_s - self.period_s).abs() > 1e-9 * self.period_s {
            return Err(ControlError::invalid(
                "plant.valves.pwm_period_s",
                plant.valves.pwm_period_s,
                &format!(
                    "equal to controller.period_s = {} s (one PWM period per controller sample)",
                    self.period_s
                ),
            ));
        }
        Ok(())
    }

    /// Checks every value; the error names the field.
    pub fn validate(&self) -> Result<(), ControlError> {
        let pos = |f: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(ControlError::invalid(f, v, "a finite number > 0"))
            }
        };
        let nonneg = |f: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(ControlError::invalid(f, v, "a finite number >= 0"))
            }
        };
        pos("controller.period_s", self.period_s)?;
        nonneg(
            "controller.position_gain_nm_per_rad",
            self.position_gain_nm_per_rad,
        )?;
        nonneg(
            "controller.derivative_gain_nm_s_per_rad",
            self.derivative_gain_nm_s_per_rad,
        )?;
        nonneg(
            "controller.motor_position_gain_nm_per_rad",
            self.motor_position_gain_nm_per_rad,
        )?;
        nonneg(
            "controller.motor_derivative_gain_nm_s_per_rad",
            self.motor_derivative_gain_nm_s_per_rad,
        )?;
        nonneg("controller.pressure_gain_per_s", self.pressure_gain_per_s)?;
        nonneg(
            "controller.pressure_integral_gain_per_s2",
            self.pressure_integral_gain_per_s2,
        )?;
        nonneg(
            "controller.pressure_integral_limit_pa_s",
            self.pressure_integral_limit_pa_s,
        )?;
        pos("controller.velocity_filter_hz", self.velocity_filter_hz)?;
        pos(
            "controller.pressure_derivative_filter_hz",
            self.pressure_derivative_filter_hz,
        )?;
        pos(
            "controller.nominal_inertia_kg_m2",
            self.nominal_inertia_kg_m2,
        )?;
        nonneg(
            "controller.nominal_payload_mass_kg",
            self.nominal_payload_mass_kg,
        )?;
        nonneg(
            "controller.nominal_payload_distance_m",
            self.nominal_payload_distance_m,
        )?;
        let f = &self.friction;
        nonneg(
            "controller.friction.increment_positive_nm",
            f.increment_positive_nm,
        )?;
        nonneg(
            "controller.friction.increment_negative_nm",
            f.increment_negative_nm,
        )?;
        nonneg("controller.friction.threshold_rad", f.threshold_rad)?;
        for (name, v) in [
            (
                "controller.friction.positive_torque_nm",
                f.positive_torque_nm,
            ),
            (
                "controller.friction.negative_torque_nm",
                f.negative_torque_nm,
            ),
            ("controller.friction.min_torque_nm", f.min_torque_nm),
            ("controller.friction.max_torque_nm", f.max_torque_nm),
        ] {
            if !v.is_finite() {
                return Err(ControlError::invalid(name, v, "a finite number"));
            }
        }
        self.model.validate()?;
        if f.min_torque_nm > f.max_torque_nm {
            return Err(ControlError::invalid(
                "controller.friction.min_torque_nm",
                f.min_torque_nm,
                "at most controller.friction.max_torque_nm",
            ));
        }
        Ok(())
    }
}

/// What the controller sends to the plant, and its internal signals for traces.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Command {
    /// CG1 supply duty.
    pub duty_cg1: f64,
    /// CG2 supply duty.
    pub duty_cg2: f64,
    /// Motor command (V).
    pub motor_command_v: f64,
    /// Desired pneumatic torque, eq. 12.
    pub desired_pneumatic_torque_nm: f64,
    /// Desired motor torque, eq. 17 (after the peak limit).
    pub desired_motor_torque_nm: f64,
    /// Desired CG1 pressure, eq. 14.
    pub desired_p1_pa: f64,
    /// Desired CG2 pressure, eq. 15.
    pub desired_p2_pa: f64,
    /// Friction compensation in force, eq. 13.
    pub friction_compensation_nm: f64,
    /// Sensed position error `theta_hat - theta_d`.
    pub position_error_rad: f64,
    /// What the controller read at this sample.
    pub sensed: Option<Sensed>,
}

impl Command {
    /// The plant inputs of this command (valves under PWM, none shut).
    pub fn inputs(&self) -> hpea_plant::Inputs {
        hpea_plant::Inputs {
            duty_cg1: self.duty_cg1,
            duty_cg2: self.duty_cg2,
            motor_command_v: self.motor_command_v,
            shut_all_valves: false,
        }
    }
}

/// Model constants the controller takes from the plant's data sheet (not its state).
#[derive(Debug, Clone)]
struct ActuatorModel {
    /// The cylinders and rack and pinion the controller assumes (eqs. 2, 7).
    geometry: hpea_pneumatics::RackAndPinion,
    /// The supply it assumes.
    supply: hpea_pneumatics::Supply,
    krt: f64,
    k: f64,
    motor_peak_nm: f64,
}

/// First-order low-pass filter discretised for a sample period.
#[derive(Debug, Clone, Copy)]
struct LowPass {
    gain: f64,
    value: f64,
}

impl LowPass {
    fn new(cutoff_hz: f64, period_s: f64, value: f64) -> Self {
        LowPass {
            gain: 1.0 - (-2.0 * std::f64::consts::PI * cutoff_hz * period_s).exp(),
            value,
        }
    }
    fn update(&mut self, x: f64) -> f64 {
        self.value += self.gain * (x - self.value);
        self.value
    }
}

/// Per chamber group: desired pressure, its filtered derivatives and the integral.
#[derive(Debug, Clone)]
struct PressureLoop {
    prev_desired_pa: f64,
    rate: LowPass,
    prev_rate: f64,
    accel: LowPass,
    integral_pa_s: f64,
}

/// The controller.
#[derive(Debug, Clone)]
pub struct Controller {
    p: ControllerParams,
    m: ActuatorModel,
    valves: [InverseValveModel; 2],
    motor: MotorMap,
    prev_theta_rad: f64,
    velocity: LowPass,
    friction_comp_nm: f64,
    loops: [PressureLoop; 2],
    payload_mass_kg: f64,
    inertia_kg_m2: f64,
    started: bool,
}

impl Controller {
    /// A controller for the plant described by `plant` (geometry, supply, motor map: the
    /// data sheet, not the state) with the inverse valve models of both chamber groups.
    /// The controller computes with `plant` as its model `params.model` changes it
    /// ([`NominalModelParams::applied_to`]); with the default model, the plant's values.
    pub fn new(
        params: &ControllerParams,
        plant: &PlantParams,
        valves: [InverseValveModel; 2],
    ) -> Result<Self, ControlError> {
        params.validate()?;
        plant.validate()?;
        params.validate_with_plant(plant)?;
        let model = params.model.applied_to(plant);
        model.validate().map_err(|e| {
            ControlError::invalid(
                "controller.model",
                "the plant with the model's values",
                &format!("a consistent actuator model ({e})"),
            )
        })?;
        let plant = &model;
        let a = &plant.air;
        let t = params.period_s;
        Ok(Controller {
            m: ActuatorModel {
                geometry: plant.cylinders.rack_and_pinion(),
                supply: a.supply(),
                krt: a.heat_capacity_ratio * a.gas_constant_j_per_kg_k * a.temperature_k,
                k: a.heat_capacity_ratio,
                motor_peak_nm: plant.motor.peak_torque_nm,
            },
            valves,
            motor: MotorMap::new(&plant.motor.calibration_v_nm)?,
            prev_theta_rad: 0.0,
            velocity: LowPass::new(params.velocity_filter_hz, t, 0.0),
            friction_comp_nm: 0.0,
            loops: std::array::from_fn(|_| PressureLoop {
                prev_desired_pa: 0.0,
                rate: LowPass::new(params.pressure_derivative_filter_hz, t, 0.0),
                prev_rate: 0.0,
                accel: LowPass::new(params.pressure_derivative_filter_hz, t, 0.0),
                integral_pa_s: 0.0,
            }),
            payload_mass_kg: params.nominal_payload_mass_kg,
            inertia_kg_m2: params.nominal_inertia_kg_m2,
            started: false,
            p: params.clone(),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &ControllerParams {
        &self.p
    }

    /// Replaces the payload model (the offline payload estimator's output, section VI).
    pub fn set_payload_model(&mut self, inertia_kg_m2: f64, payload_mass_kg: f64) {
        self.inertia_kg_m2 = inertia_kg_m2;
        self.payload_mass_kg = payload_mass_kg;
    }

    /// The payload model in use: (`I_total`, `m_p`).
    pub fn payload_model(&self) -> (f64, f64) {
        (self.inertia_kg_m2, self.payload_mass_kg)
    }

    /// Gravity torque the model predicts at `theta_rad` (eq. 10 with the estimated payload).
    pub fn gravity_torque_nm(&self, theta_rad: f64) -> f64 {
        self.p.nominal_payload_distance_m
            * self.payload_mass_kg
            * GRAVITY_M_PER_S2
            * theta_rad.sin()
    }

    fn volumes(&self, theta_rad: f64) -> (f64, f64) {
        self.m.geometry.volumes_m3(theta_rad)
    }

    /// Desired pressures for a desired pneumatic torque, eqs. 14-16, limited so both stay
    /// within [P_0, P_s].
    pub fn desired_pressures_pa(&self, torque_nm: f64) -> (f64, f64) {
        let (p0, ps) = (
            self.m.supply.atmospheric_pressure_pa,
            self.m.supply.supply_pressure_pa,
        );
        let span = ps - p0;
        let dp = self
            .m
            .geometry
            .pressure_difference_pa(torque_nm)
            .clamp(-span, span);
        let mid = p0 + ps;
        (0.5 * (mid + dp), 0.5 * (mid - dp))
    }

    /// One controller sample: eqs. 12-23.
    pub fn update(&mut self, sp: &Setpoint, s: &Sensed) -> Command {
        let t = self.p.period_s;
        if !self.started {
            self.prev_theta_rad = s.theta_rad;
        }
        // Velocity: backward difference of the encoder, low-pass filtered.
        let vel = self
            .velocity
            .update((s.theta_rad - self.prev_theta_rad) / t);
        self.prev_theta_rad = s.theta_rad;
        let e = s.theta_rad - sp.angle_rad;
        let de = vel - sp.velocity_rad_per_s;

        // Eq. 13.
        let f = &self.p.friction;
        self.friction_comp_nm = if sp.velocity_rad_per_s > 0.0 {
            f.positive_torque_nm
        } else if sp.velocity_rad_per_s < 0.0 {
            f.negative_torque_nm
        } else if e > f.threshold_rad && self.friction_comp_nm > f.min_torque_nm {
            self.friction_comp_nm - f.increment_positive_nm
        } else if e < -f.threshold_rad && self.friction_comp_nm < f.max_torque_nm {
            self.friction_comp_nm + f.increment_negative_nm
        } else {
            self.friction_comp_nm
        };

        // Eq. 12.
        let tau_pd = self.inertia_kg_m2 * sp.acceleration_rad_per_s2
            + self.gravity_torque_nm(s.theta_rad)
            + self.friction_comp_nm
            - self.p.position_gain_nm_per_rad * e
            - self.p.derivative_gain_nm_s_per_rad * de;
        let (p1d, p2d) = self.desired_pressures_pa(tau_pd);

        // Eqs. 21-23 and 19 for each chamber group.
        let (v1, v2) = self.volumes(s.theta_rad);
        let swept = self.m.geometry.displacement_m3_per_rad();
        let groups = [
            (
                p1d,
                s.p1_pa,
                v1,
                swept * vel,
                swept * sp.acceleration_rad_per_s2,
            ),
            (
                p2d,
                s.p2_pa,
                v2,
                -swept * vel,
                -swept * sp.acceleration_rad_per_s2,
            ),
        ];
        let mut duty = [0.0; 2];
        for (j, &(pd, p, v, v_dot, v_ddot)) in groups.iter().enumerate() {
            let l = &mut self.loops[j];
            if !self.started {
                l.prev_desired_pa = pd;
            }
            let pd_rate = l.rate.update((pd - l.prev_desired_pa) / t);
            let pd_accel = l.accel.update((pd_rate - l.prev_rate) / t);
            l.prev_desired_pa = pd;
            l.prev_rate = pd_rate;
            let ep = p - pd;
            let lim = self.p.pressure_integral_limit_pa_s;
            l.integral_pa_s = (l.integral_pa_s + ep * t).clamp(-lim, lim);
            // Eq. 21.
            let p_rate = pd_rate
                - self.p.pressure_gain_per_s * ep
                - self.p.pressure_integral_gain_per_s2 * l.integral_pa_s;
            // Eqs. 22-23 (from eq. 3): mdot = (P' V + k P V') / (k R T).
            let k = self.m.k;
            let mdot = (p_rate * v + k * p * v_dot) / self.m.krt;
            let mddot = (k * p * v_ddot + pd_accel * v + (1.0 + k) * p_rate * v_dot) / self.m.krt;
            // Eq. 19, with the inputs kept inside the identified range (the polynomial must
            // not extrapolate).
            let model = &self.valves[j];
            let clampv = |x: f64, r: (f64, f64)| x.clamp(r.0, r.1);
            duty[j] = model.duty(
                clampv(mdot, model.scaling.mdot.range()),
                clampv(mddot, model.scaling.mddot.range()),
                clampv(p, model.scaling.pressure.range()),
            );
        }

        // Eqs. 17-18.
        let (tau_md, u_m) = if self.p.motor_enabled {
            let tau = (-self.p.motor_position_gain_nm_per_rad * e
                - self.p.motor_derivative_gain_nm_s_per_rad * de)
                .clamp(-self.m.motor_peak_nm, self.m.motor_peak_nm);
            (tau, self.motor.command_v(tau))
        } else {
            (0.0, 0.0)
        };
        self.started = true;
        Command {
            duty_cg1: duty[0],
            duty_cg2: duty[1],
            motor_command_v: u_m,
            desired_pneumatic_torque_nm: tau_pd,
            desired_motor_torque_nm: tau_md,
            desired_p1_pa: p1d,
            desired_p2_pa: p2d,
            friction_compensation_nm: self.friction_comp_nm,
            position_error_rad: e,
            sensed: Some(*s),
        }
    }

    /// One pressure-control sample for a single chamber group with a given desired pressure
    /// and its derivatives (the Fig. 8 set-up: arm fixed, `theta_rad` constant).
    pub fn pressure_only_update(
        &mut self,
        group: usize,
        desired: (f64, f64, f64),
        sensed_pa: f64,
        theta_rad: f64,
    ) -> f64 {
        let t = self.p.period_s;
        let (pd, pd_rate, pd_accel) = desired;
        let v = if group == 0 {
            self.volumes(theta_rad).0
        } else {
            self.volumes(theta_rad).1
        };
        let l = &mut self.loops[group];
        let ep = sensed_pa - pd;
        let lim = self.p.pressure_integral_limit_pa_s;
        l.integral_pa_s = (l.integral_pa_s + ep * t).clamp(-lim, lim);
        let p_rate = pd_rate
            - self.p.pressure_gain_per_s * ep
            - self.p.pressure_integral_gain_per_s2 * l.integral_pa_s;
        let mdot = p_rate * v / self.m.krt;
        let mddot = pd_accel * v / self.m.krt;
        let model = &self.valves[group];
        model.duty(
            mdot.clamp(model.scaling.mdot.range().0, model.scaling.mdot.range().1),
            mddot.clamp(model.scaling.mddot.range().0, model.scaling.mddot.range().1),
            sensed_pa.clamp(
                model.scaling.pressure.range().0,
                model.scaling.pressure.range().1,
            ),
        )
    }
}

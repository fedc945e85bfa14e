//! Plant parameters with the paper's values as defaults (Tables 1 and 3, section II) and this
//! project's documented choices where the paper is silent.

use serde::{Deserialize, Serialize};

use crate::error::{non_negative, positive, within, PlantError};

/// Standard gravity.
pub const GRAVITY_M_PER_S2: f64 = 9.80665;

/// Everything the simulated actuator needs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct PlantParams {
    /// Link, payload, friction, stroke.
    pub mechanics: MechanicsParams,
    /// The four cylinders, rack and pinion, chamber-group volumes.
    pub cylinders: CylinderParams,
    /// Supply, atmosphere and the gas.
    pub air: AirParams,
    /// The four 2/2 on/off valves.
    pub valves: ValveParams,
    /// Pressure sensors and encoder.
    pub sensors: SensorParams,
    /// The direct-drive motor (SM3430D).
    pub motor: MotorParams,
    /// Integration.
    pub integration: IntegrationParams,
}

/// Rotational dynamics (eq. 1), gravity (eq. 10) and friction (eq. 8 with a Karnopp band).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MechanicsParams {
    /// Inertia of everything that turns except the payload: pinion, racks, counterweighted
    /// link, motor rotor. 0.087 kg m^2 = I_total 0.773 kg m^2 (Table 3) minus the nominal
    /// payload 1.4 kg x (0.7 m)^2.
    pub base_inertia_kg_m2: f64,
    /// Payload mass `m_p` (section VIII: nominal 1.40 kg).
    pub payload_mass_kg: f64,
    /// Distance of the payload's centre of mass from the axis, `d_p` (Table 3: 0.7 m).
    pub payload_distance_m: f64,
    /// Kinetic friction while turning positively, `tau_f^+` (Table 3: 0.2 N m).
    pub positive_kinetic_friction_nm: f64,
    /// Magnitude of the kinetic friction while turning negatively, `|tau_f^-|` (Table 3:
    /// 0.5 N m).
    pub negative_kinetic_friction_nm: f64,
    /// Breakaway (static) friction; Table 1 gives 0.23 N m. Used for both directions, and at
    /// least the kinetic value of the direction of motion.
    pub static_friction_nm: f64,
    /// Viscous friction (this project's value: Table 2's 0.047 N s/m at 0.7 m, i.e.
    /// 0.023 N m s/rad).
    pub viscous_friction_nm_s_per_rad: f64,
    /// Karnopp zero-velocity band: speeds with `|omega| <= band` count as at rest.
    pub zero_velocity_band_rad_per_s: f64,
}

impl Default for MechanicsParams {
    fn default() -> Self {
        MechanicsParams {
            base_inertia_kg_m2: 0.087,
            payload_mass_kg: 1.4,
            payload_distance_m: 0.7,
            positive_kinetic_friction_nm: 0.2,
            negative_kinetic_friction_nm: 0.5,
            static_friction_nm: 0.23,
            viscous_friction_nm_s_per_rad: 0.023,
            zero_velocity_band_rad_per_s: 1e-4,
        }
    }
}

/// Cylinders (SMC NCMB106 x 4), rack and pinion, chamber-group volumes (eqs. 2, 7).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CylinderParams {
    /// Bore (1-1/16 in = 27 mm).
    pub bore_m: f64,
    /// Rod diameter (5/16 in = 7.94 mm for the NCM 106 series; this gives
    /// `A_g = 4 A_p - 2 A_r = 2.19e-3 m^2`, Table 3's 0.0022 m^2 to its printed digits).
    pub rod_diameter_m: f64,
    /// Stroke (152 mm). The stroke is centred on theta = 90 deg, where the chamber groups
    /// are nearly equal (Table 3 volumes), which gives the angle limits.
    pub stroke_m: f64,
    /// Pinion pitch radius `r_p` (Table 3: 0.0315 m).
    pub pinion_radius_m: f64,
    /// CG1 volume at theta = 0, `V_01` (Table 3).
    pub cg1_volume_at_zero_m3: f64,
    /// CG2 volume at theta = 0, `V_02` (Table 3).
    pub cg2_volume_at_zero_m3: f64,
}

impl Default for CylinderParams {
    fn default() -> Self {
        CylinderParams {
            bore_m: 0.027,
            rod_diameter_m: 0.3125 * 0.0254,
            stroke_m: 0.152,
            pinion_radius_m: 0.0315,
            cg1_volume_at_zero_m3: 1.50e-4,
            cg2_volume_at_zero_m3: 3.65e-4,
        }
    }
}

impl CylinderParams {
    /// `A_g = 4 A_p - 2 A_r` (eq. 2, [`hpea_pneumatics::chamber_group_area_m2`]).
    pub fn chamber_area_m2(&self) -> f64 {
        hpea_pneumatics::chamber_group_area_m2(self.bore_m, self.rod_diameter_m)
    }

    /// The chamber groups on the rack and pinion (eqs. 2, 7) that these cylinders make.
    pub fn rack_and_pinion(&self) -> hpea_pneumatics::RackAndPinion {
        hpea_pneumatics::RackAndPinion {
            chamber_area_m2: self.chamber_area_m2(),
            pinion_radius_m: self.pinion_radius_m,
            cg1_volume_at_zero_m3: self.cg1_volume_at_zero_m3,
            cg2_volume_at_zero_m3: self.cg2_volume_at_zero_m3,
        }
    }

    /// Chamber-group volumes at `theta_rad`, eq. 7.
    pub fn volumes_m3(&self, theta_rad: f64) -> (f64, f64) {
        self.rack_and_pinion().volumes_m3(theta_rad)
    }

    /// The angle range the stroke allows, centred on 90 deg.
    pub fn angle_limits_rad(&self) -> (f64, f64) {
        let half = 0.5 * self.stroke_m / self.pinion_radius_m;
        let mid = std::f64::consts::FRAC_PI_2;
        (mid - half, mid + half)
    }
}

/// How the chamber gas responds to flow and volume change.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub enum Thermodynamics {
    /// Eq. 6: adiabatic, `P' = (k R T mdot - k P V') / V`.
    #[default]
    Adiabatic,
    /// Polytropic compromise (Richer and Hurmuzlu 2000):
    /// `P' = (R T / V)(alpha_in mdot_in - alpha_out mdot_out) - alpha P V' / V`.
    Polytropic {
        /// Charging exponent (k = 1.4).
        alpha_in: f64,
        /// Discharging exponent (1.0).
        alpha_out: f64,
        /// Compression exponent (1.2).
        alpha: f64,
    },
}

/// Supply, atmosphere, gas constants.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AirParams {
    /// Supply pressure, absolute (Table 3: 675 kPa).
    pub supply_pressure_pa: f64,
    /// Atmospheric pressure, absolute.
    pub atmospheric_pressure_pa: f64,
    /// Air temperature (supply and chambers; eq. 3 assumes it constant).
    pub temperature_k: f64,
    /// Specific gas constant of air.
    pub gas_constant_j_per_kg_k: f64,
    /// Ratio of specific heats `k`.
    pub heat_capacity_ratio: f64,
    /// Chamber model.
    pub thermodynamics: Thermodynamics,
}

impl AirParams {
    /// The supply these parameters describe.
    pub fn supply(&self) -> hpea_pneumatics::Supply {
        hpea_pneumatics::Supply {
            supply_pressure_pa: self.supply_pressure_pa,
            atmospheric_pressure_pa: self.atmospheric_pressure_pa,
        }
    }

    /// The exponent of the volume-change term of the chamber model with shut valves,
    /// `P' = -n P V'/V`: the heat-capacity ratio `k` for eq. 6 (adiabatic), `alpha` for the
    /// polytropic compromise. It is the `polytropic_index` of
    /// [`hpea_pneumatics::RackAndPinion::locked_air_stiffness_nm_per_rad`].
    pub fn volume_change_index(&self) -> f64 {
        match self.thermodynamics {
            Thermodynamics::Adiabatic => self.heat_capacity_ratio,
            Thermodynamics::Polytropic { alpha, .. } => alpha,
        }
    }
}

impl Default for AirParams {
    fn default() -> Self {
        AirParams {
            supply_pressure_pa: 675e3,
            atmospheric_pressure_pa: 101_325.0,
            temperature_k: 293.15,
            gas_constant_j_per_kg_k: 287.0,
            heat_capacity_ratio: 1.4,
            thermodynamics: Thermodynamics::Adiabatic,
        }
    }
}

/// How PWM switching is simulated.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub enum Switching {
    /// Flow averaged over the PWM period: `u mdot_supply - (1 - u) mdot_exhaust`.
    #[default]
    Averaged,
    /// Each valve opened and closed explicitly, with delays after each commanded edge.
    Explicit {
        /// Delay from the command to open until the valve is open.
        opening_delay_s: f64,
        /// Delay from the command to close until the valve is shut.
        closing_delay_s: f64,
    },
}

/// The FESTO MHJ10 2/2 valves (one supply and one exhaust per chamber group), ISO 6358 flow.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ValveParams {
    /// Sonic conductance `C` (0.4 l/(s bar) = 4e-9 m^3/(s Pa); third-party model, see
    /// `pneumatics.md`).
    pub sonic_conductance_m3_per_s_pa: f64,
    /// Critical pressure ratio `b` (0.38).
    pub critical_pressure_ratio: f64,
    /// Pressure ratio above which the flow is laminar (linear in the pressure difference,
    /// matched in value): 0.999.
    pub laminar_pressure_ratio: f64,
    /// ISO 6358 reference density (1.185 kg/m^3).
    pub reference_density_kg_per_m3: f64,
    /// ISO 6358 reference temperature (293.15 K).
    pub reference_temperature_k: f64,
    /// PWM period (this project's default: 1 ms, one controller period).
    pub pwm_period_s: f64,
    /// Averaged or explicit switching.
    pub switching: Switching,
}

impl Default for ValveParams {
    fn default() -> Self {
        ValveParams {
            sonic_conductance_m3_per_s_pa: 0.4e-8,
            critical_pressure_ratio: 0.38,
            laminar_pressure_ratio: 0.999,
            reference_density_kg_per_m3: 1.185,
            reference_temperature_k: 293.15,
            pwm_period_s: 1e-3,
            switching: Switching::Averaged,
        }
    }
}

/// Sensors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorParams {
    /// Cut-off of the first-order low-pass filter on each pressure signal (95 Hz).
    pub pressure_filter_hz: f64,
    /// Standard deviation of white Gaussian noise added to each sampled pressure (default
    /// 0; a typical piezoresistive transducer: about 1 kPa RMS).
    pub pressure_noise_pa: f64,
    /// Quantisation step of each sampled pressure (the ADC's resolution; default 0: none).
    /// Applied after the noise: `P = round((P_hat + n) / q) q`. A 12-bit converter over a
    /// 0-1 MPa transducer is about 244 Pa.
    pub pressure_resolution_pa: f64,
    /// Encoder counts per revolution (8e4, quadrature).
    pub encoder_counts_per_rev: f64,
    /// Seed of the noise generator (ChaCha8), so runs are reproducible. The sample rate is
    /// the reader's: the controller's `controller.period_s`, the identification's
    /// `identification.period_s`.
    pub noise_seed: u64,
}

impl Default for SensorParams {
    fn default() -> Self {
        SensorParams {
            pressure_filter_hz: 95.0,
            pressure_noise_pa: 0.0,
            pressure_resolution_pa: 0.0,
            encoder_counts_per_rev: 8e4,
            noise_seed: 15066,
        }
    }
}

/// The motor, eq. 9: `tau_m = f_m(u_m)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MotorParams {
    /// Peak torque (3.25 N m).
    pub peak_torque_nm: f64,
    /// Continuous torque (1.09 N m): results report the RMS motor torque against it.
    pub continuous_torque_nm: f64,
    /// Command range of the amplifier input, +/- this many volts.
    pub command_limit_v: f64,
    /// The true calibration map `f_m` as (command V, torque N m) points, increasing in both,
    /// linearly interpolated, odd-symmetric (only `u >= 0` is listed). This project's
    /// stand-in for the calibration the paper measured: a 0.05 V dead band and a 4 % gain
    /// compression towards full command.
    pub calibration_v_nm: Vec<(f64, f64)>,
}

impl Default for MotorParams {
    fn default() -> Self {
        MotorParams {
            peak_torque_nm: 3.25,
            continuous_torque_nm: 1.09,
            command_limit_v: 10.0,
            calibration_v_nm: vec![
                (0.0, 0.0),
                (0.05, 0.0),
                (2.5, 0.83),
                (5.0, 1.65),
                (7.5, 2.45),
                (10.0, 3.25),
            ],
        }
    }
}

/// Integration of the plant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IntegrationParams {
    /// Plant step (10 us; must divide the PWM period).
    pub dt_s: f64,
}

impl Default for IntegrationParams {
    fn default() -> Self {
        IntegrationParams { dt_s: 1e-5 }
    }
}

impl PlantParams {
    /// The paper's actuator with the nominal 1.4 kg payload.
    pub fn paper() -> Self {
        Self::default()
    }

    /// Total inertia `I_total` (eq. 1) with the configured payload.
    pub fn total_inertia_kg_m2(&self) -> f64 {
        let m = &self.mechanics;
        m.base_inertia_kg_m2 + m.payload_mass_kg * m.payload_distance_m.powi(2)
    }

    /// Checks every value; the error names the field.
    pub fn validate(&self) -> Result<(), PlantError> {
        let m = &self.mechanics;
        positive("mechanics.base_inertia_kg_m2", m.base_inertia_kg_m2)?;
        non_negative("mechanics.payload_mass_kg", m.payload_mass_kg)?;
        non_negative("mechanics.payload_distance_m", m.payload_distance_m)?;
        non_negative(
            "mechanics.positive_kinetic_friction_nm",
            m.positive_kinetic_friction_nm,
        )?;
        non_negative(
            "mechanics.negative_kinetic_friction_nm",
            m.negative_kinetic_friction_nm,
        )?;
        non_negative("mechanics.static_friction_nm", m.static_friction_nm)?;
        non_negative(
            "mechanics.viscous_friction_nm_s_per_rad",
            m.viscous_friction_nm_s_per_rad,
        )?;
        non_negative(
            "mechanics.zero_velocity_band_rad_per_s",
            m.zero_velocity_band_rad_per_s,
        )?;
        let c = &self.cylinders;
        positive("cylinders.bore_m", c.bore_m)?;
        non_negative("cylinders.rod_diameter_m", c.rod_diameter_m)?;
        if c.rod_diameter_m >= c.bore_m {
            return Err(PlantError::invalid(
                "cylinders.rod_diameter_m",
                c.rod_diameter_m,
                "smaller than cylinders.bore_m",
            ));
        }
        positive("cylinders.stroke_m", c.stroke_m)?;
        positive("cylinders.pinion_radius_m", c.pinion_radius_m)?;
        positive("cylinders.cg1_volume_at_zero_m3", c.cg1_volume_at_zero_m3)?;
        positive("cylinders.cg2_volume_at_zero_m3", c.cg2_volume_at_zero_m3)?;
        let (lo, hi) = c.angle_limits_rad();
        for theta in [lo, hi] {
            let (v1, v2) = c.volumes_m3(theta);
            if v1 <= 0.0 || v2 <= 0.0 {
                return Err(PlantError::invalid(
                    "cylinders.stroke_m",
                    c.stroke_m,
                    &format!("a stroke over which both chamber volumes stay positive (at {:.1} deg: V1 = {v1:.3e}, V2 = {v2:.3e} m^3)", theta.to_degrees()),
                ));
            }
        }
        let a = &self.air;
        positive("air.atmospheric_pressure_pa", a.atmospheric_pressure_pa)?;
        positive("air.supply_pressure_pa", a.supply_pressure_pa)?;
        if a.supply_pressure_pa <= a.atmospheric_pressure_pa {
            return Err(PlantError::invalid(
                "air.supply_pressure_pa",
                a.supply_pressure_pa,
                "above air.atmospheric_pressure_pa (absolute)",
            ));
        }
        positive("air.temperature_k", a.temperature_k)?;
        positive("air.gas_constant_j_per_kg_k", a.gas_constant_j_per_kg_k)?;
        within("air.heat_capacity_ratio", a.heat_capacity_ratio, 1.0, 1.67)?;
        if let Thermodynamics::Polytropic {
            alpha_in,
            alpha_out,
            alpha,
        } = a.thermodynamics
        {
            within("air.thermodynamics.alpha_in", alpha_in, 1.0, 1.67)?;
            within("air.thermodynamics.alpha_out", alpha_out, 1.0, 1.67)?;
            within("air.thermodynamics.alpha", alpha, 1.0, 1.67)?;
        }
        let v = &self.valves;
        positive(
            "valves.sonic_conductance_m3_per_s_pa",
            v.sonic_conductance_m3_per_s_pa,
        )?;
        within(
            "valves.critical_pressure_ratio",
            v.critical_pressure_ratio,
            0.0,
            0.99,
        )?;
        if !(v.laminar_pressure_ratio > v.critical_pressure_ratio && v.laminar_pressure_ratio < 1.0)
        {
            return Err(PlantError::invalid(
                "valves.laminar_pressure_ratio",
                v.laminar_pressure_ratio,
                "between valves.critical_pressure_ratio and 1 (exclusive)",
            ));
        }
        positive(
            "valves.reference_density_kg_per_m3",
            v.reference_density_kg_per_m3,
        )?;
        positive("valves.reference_temperature_k", v.reference_temperature_k)?;
        positive("valves.pwm_period_s", v.pwm_period_s)?;
        positive("integration.dt_s", self.integration.dt_s)?;
        let dt = self.integration.dt_s;
        let ratio = v.pwm_period_s / dt;
        if dt > v.pwm_period_s || (ratio - ratio.round()).abs() > 1e-6 {
            return Err(PlantError::invalid(
                "valves.pwm_period_s",
                v.pwm_period_s,
                &format!("a whole multiple of integration.dt_s = {dt} s"),
            ));
        }
        if let Switching::Explicit {
            opening_delay_s,
            closing_delay_s,
        } = v.switching
        {
            within(
                "valves.switching.opening_delay_s",
                opening_delay_s,
                0.0,
                v.pwm_period_s,
            )?;
            within(
                "valves.switching.closing_delay_s",
                closing_delay_s,
                0.0,
                v.pwm_period_s,
            )?;
        }
        let s = &self.sensors;
        positive("sensors.pressure_filter_hz", s.pressure_filter_hz)?;
        non_negative("sensors.pressure_noise_pa", s.pressure_noise_pa)?;
        non_negative("sensors.pressure_resolution_pa", s.pressure_resolution_pa)?;
        positive("sensors.encoder_counts_per_rev", s.encoder_counts_per_rev)?;
        let mo = &self.motor;
        positive("motor.peak_torque_nm", mo.peak_torque_nm)?;
        positive("motor.continuous_torque_nm", mo.continuous_torque_nm)?;
        positive("motor.command_limit_v", mo.command_limit_v)?;
        crate::motor::MotorMap::new(&mo.calibration_v_nm)?;
        Ok(())
    }
}

//! The pneumatic half of the HPEA, described once: four double-acting cylinders in two
//! chamber groups driving a rack and pinion (Rouzbeh et al. 2019, section IV, eqs. 2 and 7,
//! Table 3), the supply, and the stiffness of the air with the valves shut (eq. 6 linearised).
//!
//! Every crate that needs these truths takes them from here:
//!
//! * `hpea-plant` simulates the chambers (eq. 6 with flow) on this geometry;
//! * `hpea-control`'s model-based controller inverts eq. 2 (eqs. 14-16) on it;
//! * `hpea-impact`'s air-stiffness variants (eqs. 45-49) are this geometry's locked-air
//!   stiffness reduced to the contact point;
//! * `hpea-coupled` compares its simulated locked-valve test against the same linearisation.
//!
//! The numbers themselves (Table 3's `A_g = 0.0022 m^2` or the cylinder bore it comes from)
//! stay with the parameter sets of those crates, which cite their sources; this crate holds
//! the equations. Pure functions, no I/O.
//!
//! ```
//! use hpea_pneumatics::{RackAndPinion, Supply};
//! // Table 3 geometry at the impact angle of section VII (90 deg).
//! let g = RackAndPinion {
//!     chamber_area_m2: 0.0022,
//!     pinion_radius_m: 0.0315,
//!     cg1_volume_at_zero_m3: 1.50e-4,
//!     cg2_volume_at_zero_m3: 3.65e-4,
//! };
//! let (v1, v2) = g.volumes_m3(std::f64::consts::FRAC_PI_2);
//! assert!((v1 - 2.589e-4).abs() < 5e-8 && (v2 - 2.561e-4).abs() < 5e-8);
//! let supply = Supply { supply_pressure_pa: 675e3, atmospheric_pressure_pa: 101_325.0 };
//! // The largest torque: one group at supply, the other at atmosphere (39.7 N m).
//! assert!((g.torque_limit_nm(&supply) - 39.75).abs() < 0.01);
//! ```

#![warn(missing_docs)]

use serde::Serialize;

/// `A_g = 4 A_p - 2 A_r` (eq. 2): the effective area of one chamber group of the four
/// double-acting cylinders, two of which act with their rod side (bore `bore_m`, rod
/// diameter `rod_diameter_m`).
pub fn chamber_group_area_m2(bore_m: f64, rod_diameter_m: f64) -> f64 {
    let a_p = std::f64::consts::PI * 0.25 * bore_m * bore_m;
    let a_r = std::f64::consts::PI * 0.25 * rod_diameter_m * rod_diameter_m;
    4.0 * a_p - 2.0 * a_r
}

/// The bore that gives a chamber group the area `area_m2` with rods of `rod_diameter_m`:
/// eq. 2 solved for the bore, `A_p = (A_g + 2 A_r) / 4`.
pub fn bore_for_chamber_group_area_m(area_m2: f64, rod_diameter_m: f64) -> f64 {
    let a_r = std::f64::consts::PI * 0.25 * rod_diameter_m * rod_diameter_m;
    let a_p = 0.25 * (area_m2 + 2.0 * a_r);
    (4.0 * a_p / std::f64::consts::PI).sqrt()
}

/// The chamber groups on the rack and pinion: what turns pressures into torque (eq. 2) and
/// the arm angle into volumes (eq. 7).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RackAndPinion {
    /// Effective area of each chamber group `A_g` (eq. 2).
    pub chamber_area_m2: f64,
    /// Pinion pitch radius `r_p`.
    pub pinion_radius_m: f64,
    /// CG1 volume at theta = 0, `V_01`, dead volume included.
    pub cg1_volume_at_zero_m3: f64,
    /// CG2 volume at theta = 0, `V_02`, dead volume included.
    pub cg2_volume_at_zero_m3: f64,
}

impl RackAndPinion {
    /// The volume one group gains (and the other loses) per radian, `A_g r_p` (eq. 7).
    #[inline]
    pub fn displacement_m3_per_rad(&self) -> f64 {
        self.chamber_area_m2 * self.pinion_radius_m
    }

    /// Chamber-group volumes at `theta_rad`, eq. 7: `V1 = V01 + A_g r_p theta`,
    /// `V2 = V02 - A_g r_p theta`.
    #[inline]
    pub fn volumes_m3(&self, theta_rad: f64) -> (f64, f64) {
        let swept = self.displacement_m3_per_rad() * theta_rad;
        (
            self.cg1_volume_at_zero_m3 + swept,
            self.cg2_volume_at_zero_m3 - swept,
        )
    }

    /// The pneumatic torque of eq. 2, `tau_p = r_p A_g (P1 - P2)`.
    #[inline]
    pub fn torque_nm(&self, p1_pa: f64, p2_pa: f64) -> f64 {
        self.pinion_radius_m * self.chamber_area_m2 * (p1_pa - p2_pa)
    }

    /// The pressure difference `P1 - P2` that gives `torque_nm` (eq. 2 inverted, as eqs.
    /// 14-16 use it).
    #[inline]
    pub fn pressure_difference_pa(&self, torque_nm: f64) -> f64 {
        torque_nm / (self.chamber_area_m2 * self.pinion_radius_m)
    }

    /// The largest torque: one group at supply, the other at atmosphere,
    /// `A_g r_p (P_s - P_0)`.
    pub fn torque_limit_nm(&self, supply: &Supply) -> f64 {
        self.chamber_area_m2
            * self.pinion_radius_m
            * (supply.supply_pressure_pa - supply.atmospheric_pressure_pa)
    }

    /// The joint stiffness of the air with every valve shut, from eq. 6 linearised at a
    /// state: with no flow `dP_j / P_j = -n dV_j / V_j` and `dV_1 = -dV_2 = A_g r_p dtheta`
    /// (eq. 7), so the torque of eq. 2 changes by
    /// `-d tau_p / d theta = n A_g^2 r_p^2 (P1/V1 + P2/V2)`.
    ///
    /// `polytropic_index` is `n`: the heat-capacity ratio `k` for the adiabatic law of eq. 6,
    /// 1 for an isothermal compression. Pressures absolute.
    pub fn locked_air_stiffness_nm_per_rad(
        &self,
        theta_rad: f64,
        polytropic_index: f64,
        p1_pa: f64,
        p2_pa: f64,
    ) -> f64 {
        let a = self.chamber_area_m2;
        let r = self.pinion_radius_m;
        let (v1, v2) = self.volumes_m3(theta_rad);
        polytropic_index * a * a * r * r * (p1_pa / v1 + p2_pa / v2)
    }

    /// The locked-air stiffness seen at a contact `contact_distance_m` from the joint:
    /// the joint stiffness over `d_i^2` (a displacement `dx` turns the joint by `dx/d_i`,
    /// and the torque acts as a force `tau/d_i`).
    pub fn locked_air_stiffness_at_contact_n_per_m(
        &self,
        theta_rad: f64,
        polytropic_index: f64,
        p1_pa: f64,
        p2_pa: f64,
        contact_distance_m: f64,
    ) -> f64 {
        self.locked_air_stiffness_nm_per_rad(theta_rad, polytropic_index, p1_pa, p2_pa)
            / (contact_distance_m * contact_distance_m)
    }
}

/// The air supply: supply and atmospheric pressure, both absolute.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Supply {
    /// Supply pressure `P_s`, absolute.
    pub supply_pressure_pa: f64,
    /// Atmospheric pressure `P_0`, absolute.
    pub atmospheric_pressure_pa: f64,
}

impl Supply {
    /// The mid pressure `P_mid = (P_0 + P_s)/2`, absolute: both groups there is the
    /// pre-collision state of section VII (assumption 1) and the controller's neutral point
    /// (eqs. 14-16).
    #[inline]
    pub fn mid_pressure_pa(&self) -> f64 {
        0.5 * (self.atmospheric_pressure_pa + self.supply_pressure_pa)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table3() -> RackAndPinion {
        RackAndPinion {
            chamber_area_m2: 0.0022,
            pinion_radius_m: 0.0315,
            cg1_volume_at_zero_m3: 1.50e-4,
            cg2_volume_at_zero_m3: 3.65e-4,
        }
    }

    /// Eq. 2 from the NCM 106 bore and rod (27 mm, 5/16 in) gives Table 3's 0.0022 m^2 to
    /// its printed digits.
    #[test]
    fn chamber_area_from_bore_matches_table_3() {
        let a = chamber_group_area_m2(0.027, 0.3125 * 0.0254);
        assert!((a - 0.0022).abs() < 0.00005, "A_g = {a}");
    }

    /// The linearised stiffness equals a central finite difference of the isentropic
    /// torque `tau(theta) = r_p A_g (P1 (V1_0/V1)^n - P2 (V2_0/V2)^n)`, computed here from
    /// eq. 7 and `P V^n = const` directly.
    #[test]
    fn locked_air_stiffness_is_the_derivative_of_the_isentropic_torque() {
        let g = table3();
        let (theta0, n, p1, p2) = (1.3, 1.4, 420e3, 310e3);
        let (v10, v20) = g.volumes_m3(theta0);
        let torque = |theta: f64| {
            let (v1, v2) = g.volumes_m3(theta);
            g.torque_nm(p1 * (v10 / v1).powf(n), p2 * (v20 / v2).powf(n))
        };
        let h = 1e-6;
        let k_fd = -(torque(theta0 + h) - torque(theta0 - h)) / (2.0 * h);
        let k = g.locked_air_stiffness_nm_per_rad(theta0, n, p1, p2);
        assert!(
            (k - k_fd).abs() < 1e-6 * k,
            "K = {k}, finite difference {k_fd}"
        );
    }

    #[test]
    fn bore_for_area_inverts_eq_2() {
        let rod = 0.3125 * 0.0254;
        let bore = bore_for_chamber_group_area_m(0.0022, rod);
        assert!((chamber_group_area_m2(bore, rod) - 0.0022).abs() < 1e-15);
    }

    #[test]
    fn torque_and_pressure_difference_are_inverse() {
        let g = table3();
        let dp = g.pressure_difference_pa(12.5);
        assert!((g.torque_nm(dp, 0.0) - 12.5).abs() < 1e-12);
    }
}

//! Equivalent air stiffness of the pneumatic actuator at the impact point (eqs. 45-49).
//!
//! Assumptions of the paper: both chamber groups at `P_mid = (P_0 + P_s)/2` before the
//! collision, small displacements (local linearisation). Three variants are offered, see
//! [`AirStiffnessModel`]:
//!
//! * `paper-table`: the Table 2 value (490 N/m), which eq. 49 gives only with the *gauge*
//!   mid pressure (485 N/m);
//! * `eq49-printed`: eq. 49 as printed with the absolute mid pressure (657 N/m);
//! * `impact-point`: the same small-displacement argument carried out consistently at the
//!   impact point. A displacement `dx` there turns the pinion by `dx/d_i` and changes each
//!   volume by `dV = A_g r_p dx/d_i` (eq. 45); with `P V^n` constant the pressure difference
//!   changes by `n P_mid (1/V1 + 1/V2) dV`, which gives a joint torque `r_p A_g dP` and so a
//!   force `r_p A_g dP / d_i` at the impact point:
//!   `K_air = n P_mid A_g^2 r_p^2 (V1 + V2) / (d_i^2 V1 V2)` (eq. 49 times `n r_p/d_i`).

//!
//! The geometry (eqs. 2, 7) and the locked-air linearisation of eq. 6 are
//! `hpea_pneumatics`'s, the one description of the pneumatic hardware that the full plant
//! (`hpea-plant`) and its identification (`hpea-coupled`) use as well.

use crate::params::{AirParams, AirStiffnessModel};

/// Chamber-group volumes at the configured arm angle, eq. 7:
/// `V1 = V01 + A_g r_p theta`, `V2 = V02 - A_g r_p theta`.
pub fn chamber_volumes_m3(air: &AirParams) -> (f64, f64) {
    air.rack_and_pinion()
        .volumes_m3(air.arm_angle_deg.to_radians())
}

/// The mid pressure `P_mid = (P_0 + P_s)/2`, absolute, assumption 1 of section VII.
pub fn mid_pressure_pa(air: &AirParams) -> f64 {
    air.supply().mid_pressure_pa()
}

/// Eq. 49 as printed: `P_mid A_g^2 r_p (V1 + V2) / (d_i V1 V2)`, with `P_mid` absolute.
pub fn eq49_printed_n_per_m(air: &AirParams, contact_distance_m: f64) -> f64 {
    let (v1, v2) = chamber_volumes_m3(air);
    mid_pressure_pa(air) * air.chamber_area_m2.powi(2) * air.pinion_radius_m * (v1 + v2)
        / (contact_distance_m * v1 * v2)
}

/// The impact-point-consistent stiffness `n P_mid A_g^2 r_p^2 (V1 + V2) / (d_i^2 V1 V2)`:
/// the locked-air stiffness of [`hpea_pneumatics::RackAndPinion`] with both groups at
/// `P_mid`, reduced to the contact point.
pub fn impact_point_n_per_m(air: &AirParams, contact_distance_m: f64) -> f64 {
    let p_mid = mid_pressure_pa(air);
    air.rack_and_pinion()
        .locked_air_stiffness_at_contact_n_per_m(
            air.arm_angle_deg.to_radians(),
            air.polytropic_index,
            p_mid,
            p_mid,
            contact_distance_m,
        )
}

/// The stiffness the chosen variant gives at `contact_distance_m`.
pub fn air_stiffness_n_per_m(air: &AirParams, contact_distance_m: f64) -> f64 {
    match air.model {
        AirStiffnessModel::PaperTable => air.table_stiffness_n_per_m,
        AirStiffnessModel::Eq49Printed => eq49_printed_n_per_m(air, contact_distance_m),
        AirStiffnessModel::ImpactPoint => impact_point_n_per_m(air, contact_distance_m),
        // `validate` guarantees the value is set for this variant.
        AirStiffnessModel::Given => air
            .given_stiffness_n_per_m
            .unwrap_or(air.table_stiffness_n_per_m),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn volumes_at_90_deg_match_paper_notes() {
        let (v1, v2) = chamber_volumes_m3(&AirParams::default());
        assert!((v1 - 2.589e-4).abs() < 5e-8, "V1 = {v1}");
        assert!((v2 - 2.561e-4).abs() < 5e-8, "V2 = {v2}");
    }

    #[test]
    fn eq49_with_absolute_and_gauge_mid_pressure() {
        let air = AirParams::default();
        let k = eq49_printed_n_per_m(&air, 0.7);
        assert!((k - 657.0).abs() < 1.0, "eq. 49 absolute: {k}");
        // Gauge mid pressure (P_s - P_0)/2 = 286.8 kPa gives the table's ~490 N/m.
        let gauge = k * 0.5 * (air.supply_pressure_pa - air.atmospheric_pressure_pa)
            / mid_pressure_pa(&air);
        assert!((gauge - 485.0).abs() < 1.0, "eq. 49 gauge: {gauge}");
    }

    #[test]
    fn impact_point_is_eq49_times_n_rp_over_di() {
        let air = AirParams::default();
        let k = impact_point_n_per_m(&air, 0.7);
        let expected = 1.4 * eq49_printed_n_per_m(&air, 0.7) * 0.0315 / 0.7;
        assert!((k - expected).abs() < 1e-9);
        assert!((k - 41.4).abs() < 0.5, "impact-point K_air = {k}");
    }
}

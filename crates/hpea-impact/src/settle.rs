//! When has an impact been watched long enough? The one criterion every command uses.
//!
//! A verdict on a contact force is only as good as the observation behind it: a force that
//! dips and comes back, or a contact that is lost and hits again, makes the peak of a short
//! window a lower bound, not the peak. The simulation therefore runs **until the contact has
//! settled**, and a result that has not settled is never a PASS (issue 9, item 1).
//!
//! # The criterion
//! At every controller sample the run is *settled* when one of the following holds; the
//! first that holds ends the observation (in [`Observation::Settled`] mode):
//!
//! 1. **Energy bound** (constrained body, fixed drive). The actuator forces can no longer
//!    change: the controllers are off, the power was removed or the pressures held after a
//!    protective stop, or every command is saturated and provably stays saturated (below).
//!    The arm, piston, air spring and contact spring are then a mechanical system driven by
//!    constant forces and damped by friction and contact damping, so its energy
//!
//!    ```text
//!    V = m_r v_r^2/2 + m_p v_p^2/2 + K_air (x_p - x_r)^2/2 + K_hc max(x_r, 0)^2/2
//!        - F_a x_p - F_m x_r                 (pneumatic and hybrid; F_a on the piston)
//!    V = m_r v_r^2/2 + K_hc max(x_r, 0)^2/2 - F_a x_r                       (electric)
//!    ```
//!
//!    can only decrease. Minimising the potential over the piston position for a given
//!    `x_r` (`x_p = x_r + F_a/K_air`) gives, with `F = F_a + F_m` and `c = F_a^2/(2 K_air)`
//!    (0 for the electric), the largest spring force any future state can have:
//!
//!    ```text
//!    F_bound = F + sqrt(F^2 + 2 K_hc (V + c))
//!    ```
//!
//!    A cover that bottoms out (`contact.cover_thickness_m`) makes the contact spring
//!    piecewise linear and hardening (`hpea_contact`): `K_hc x^2/2` in `V` is then its stored
//!    energy `U(x)`, and `F_bound` the force where `U(x) - F x = V + c` on its stiff branch,
//!    `F + sqrt((F - F_b)^2 + 2 K_hl (V + c + F x_b - F_b x_b/2))`
//!    ([`hpea_contact::Bottoming::largest_force_n`]); the soft slope's `F_bound` would
//!    understate the force once the energy reaches the knee. `x_r` and `v_max` keep the soft
//!    slope's bounds, which are larger.
//!
//!    To it is added, with contact damping, the damping force at the largest speed the energy allows,
//!    `v_max = sqrt(2 (V - P_min) / m_r)` with `P_min = -F^2/(2 K_hc) - c`. The run is
//!    settled as soon as `F_bound <= peak + band` (no later force can exceed what was
//!    already seen by more than the band) and the peak has been passed (the force is more
//!    than the band below it, or `F_bound` is within the band of the static force `F`: at rest
//!    at the equilibrium).
//!    The verdict is taken on `max(peak, F_bound)` ([`Settling::force_bound_n`]). If the
//!    energy has not decayed that far when the observation's upper bound is reached, the run
//!    still counts as settled by the energy bound, with the larger `F_bound` as the force the
//!    verdict is taken on: every later force is bounded by it.
//!
//!    *Saturation that stays*: with the desired position moving into the body at `v_0`, the
//!    unclipped command `F_ff - K_P (x_r - x_d) - K_D (x_r' - v_0)` is bounded below, for all
//!    later times, by its value at `x_r = F_bound/K_hc`, `x_r' = v_max` and today's `x_d`
//!    (which only grows). When that lower bound is at or above the force limit for the main
//!    actuator and the hybrid's motor, and the delayed pneumatic force has delivered the
//!    limit for longer than the delay, the drive is fixed for good. A configured protective
//!    stop that has not fired counts as fixed only if it can never fire: a force detector
//!    whose threshold is above `F_bound` (a position-error detector always fires in the end,
//!    since the desired position keeps moving).
//!
//!    *Stick*: Karnopp's stuck branch sets the arm's velocity and acceleration to zero
//!    (Karnopp 1985), so a stuck arm does not creep and friction does no work: the energy
//!    can only decrease. A stuck arm (and, for the pneumatic and hybrid arms, a piston at
//!    rest) under a drive fixed for good is at a fixed point: its force is every later
//!    force, and that is the bound.
//! 2. **Stationary** (the desired position no longer moves: zero approach speed, or frozen
//!    by a protective stop with `track`). For the whole hold time [`SettlingParams::hold_s`]
//!    the contact force stayed within the band, and at every sample every velocity (relative
//!    to the body) stayed within [`SettlingParams::velocity_band_m_per_s`]. A system at rest
//!    against a fixed set point stays at rest.
//! 3. **Separated** (free body only). For the whole hold time the arm was out of contact,
//!    no command was saturated, the body moved away from the arm faster than the velocity
//!    band, and at least as fast as the desired trajectory: the body has no force on it, so
//!    the gap keeps opening.
//!
//! The band is `max(force_band_n, force_band_fraction * peak)`.
//!
//! A run that is not settled after [`SettlingParams::max_observation_s`] (default 5 s), or
//! whose arm moves further than [`SettlingParams::max_excursion_m`] from the contact (a
//! growing, unstable response, such as the linear pneumatic model's free-space mode), is
//! **not settled**, and its verdict is at best INCONCLUSIVE, with the reason.
//!
//! [`Observation::Window`] observes a fixed window instead (the paper's Fig. 7 curves over
//! 0.1 s). The same criterion is evaluated, but the run is not cut short and a run that had
//! not settled by the end of the window is reported as not settled.

use serde::{Deserialize, Serialize};

use crate::error::{positive, within, ImpactError};

/// How long a run is observed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Observation {
    /// Until the contact has settled (module docs), at most
    /// [`SettlingParams::max_observation_s`]. The default, and the only mode a PASS can come
    /// from unless a window run happens to settle.
    #[default]
    Settled,
    /// A fixed window of `simulation.window_s` (the paper's Fig. 7: 0.1 s). For reproducing
    /// published curves; a verdict on an unsettled window is never a PASS.
    Window,
}

/// The thresholds of the settling criterion (module docs). Every value is a modelling
/// choice no source fixes; the defaults are this project's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SettlingParams {
    /// Hold time of the *stationary* and *separated* tests. Default 0.5 s: longer than the
    /// slowest oscillation of the paper's models (the air spring against the arm, about
    /// 0.3 s) and 500 controller periods.
    pub hold_s: f64,
    /// Absolute force band. Default 0.5 N.
    pub force_band_n: f64,
    /// Force band as a fraction of the peak so far. Default 0.005 (0.5 %).
    pub force_band_fraction: f64,
    /// Velocity band of the *stationary* test (relative to the body). Default 2e-3 m/s, twice
    /// the Karnopp zero-velocity band, so that a joint creeping inside that band counts as
    /// at rest.
    pub velocity_band_m_per_s: f64,
    /// Upper bound of the observation. Default 5 s; a run not settled by then is
    /// INCONCLUSIVE.
    pub max_observation_s: f64,
    /// A run whose arm moves further than this from the contact surface (either way, at the
    /// contact point) is unbounded and ends at once. Default 1 m.
    pub max_excursion_m: f64,
}

impl Default for SettlingParams {
    fn default() -> Self {
        SettlingParams {
            hold_s: 0.5,
            force_band_n: 0.5,
            force_band_fraction: 0.005,
            velocity_band_m_per_s: 2e-3,
            max_observation_s: 5.0,
            max_excursion_m: 1.0,
        }
    }
}

impl SettlingParams {
    /// Checks every value; `prefix` is the scenario section (`simulation.settling`).
    pub fn validate(&self, prefix: &str) -> Result<(), ImpactError> {
        within(format_args!("{prefix}.hold_s"), self.hold_s, 1e-3, 10.0)?;
        within(
            format_args!("{prefix}.force_band_n"),
            self.force_band_n,
            1e-6,
            100.0,
        )?;
        within(
            format_args!("{prefix}.force_band_fraction"),
            self.force_band_fraction,
            0.0,
            0.1,
        )?;
        within(
            format_args!("{prefix}.velocity_band_m_per_s"),
            self.velocity_band_m_per_s,
            1e-9,
            0.1,
        )?;
        within(
            format_args!("{prefix}.max_observation_s"),
            self.max_observation_s,
            1e-3,
            60.0,
        )?;
        positive(
            format_args!("{prefix}.max_excursion_m"),
            self.max_excursion_m,
        )?;
        within(
            format_args!("{prefix}.max_excursion_m"),
            self.max_excursion_m,
            1e-3,
            100.0,
        )?;
        Ok(())
    }

    /// The force band for a peak so far of `peak_n`.
    pub fn band_n(&self, peak_n: f64) -> f64 {
        self.force_band_n.max(self.force_band_fraction * peak_n)
    }
}

/// How a run settled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SettledBy {
    /// Fixed drive, and the energy bound is within the band of the peak.
    EnergyBound,
    /// At rest against a fixed set point for the hold time.
    Stationary,
    /// A free body moving away from the arm for the hold time.
    Separated,
}

/// The outcome of the settling criterion for one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Settling {
    /// Whether the run settled (module docs). Only a settled run can PASS.
    pub settled: bool,
    /// Which test settled it.
    pub settled_by: Option<SettledBy>,
    /// When it settled (time since contact onset).
    pub settled_at_s: Option<f64>,
    /// With [`SettledBy::EnergyBound`]: the largest contact force any later state can have.
    /// The verdict is taken on `max(peak, bound)`.
    pub force_bound_n: Option<f64>,
    /// Why the run did not settle.
    pub reason: Option<String>,
}

/// The constant drive and the mechanical constants of the energy bound (module docs).
#[derive(Debug, Clone, Copy)]
pub(crate) struct EnergyBound {
    /// `K_hc`.
    pub k_contact: f64,
    /// Where the cover bottoms out and the spring past it ([`hpea_contact::Bottoming`];
    /// `NEVER` for the paper's law).
    pub bottoming: hpea_contact::Bottoming,
    /// `K_air` (0 for the electric).
    pub k_air: f64,
    /// `m_r`.
    pub m_arm: f64,
    /// `m_p` (unused for the electric).
    pub m_piston: f64,
    /// Contact damping: (linear coefficient N s/m, Hunt-Crossley alpha s/m).
    pub damping: (f64, f64),
}

/// The state the bound is evaluated at, and the held forces.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Snapshot {
    pub x_r: f64,
    pub v_r: f64,
    pub x_p: f64,
    pub v_p: f64,
    /// Main actuator force (on the piston when pneumatic, on the arm otherwise).
    pub f_a: f64,
    /// Hybrid motor force (on the arm).
    pub f_m: f64,
    pub pneumatic: bool,
}

/// The energy bound: `(F_bound, x_r_max, v_r_max)`.
pub(crate) fn energy_bound(c: &EnergyBound, s: &Snapshot) -> (f64, f64, f64) {
    let k = c.k_contact;
    let pen = s.x_r.max(0.0);
    // The contact spring's stored energy: `K_hc pen^2/2` (these bits) until the cover
    // bottoms out, the hardening spring's past it.
    let u_contact = c.bottoming.energy_j(k, pen);
    let (v, offset) = if s.pneumatic {
        let u = s.x_p - s.x_r;
        let v = 0.5 * c.m_arm * s.v_r * s.v_r
            + 0.5 * c.m_piston * s.v_p * s.v_p
            + 0.5 * c.k_air * u * u
            + u_contact
            - s.f_a * s.x_p
            - s.f_m * s.x_r;
        (v, s.f_a * s.f_a / (2.0 * c.k_air))
    } else {
        let v = 0.5 * c.m_arm * s.v_r * s.v_r + u_contact - s.f_a * s.x_r;
        (v, 0.0)
    };
    let f = s.f_a + s.f_m;
    // P_min over every position (F > 0: inside the contact; F <= 0: at the surface).
    let p_min = if f > 0.0 {
        -f * f / (2.0 * k) - offset
    } else {
        -offset
    };
    // The soft slope's bound, `f_spring_soft`, and `x_max` from it: the hardening spring
    // stores at least as much energy at every penetration, so it reaches no further. Its
    // force there is larger: `largest_force_n` inverts the piecewise energy.
    let f_spring = c.bottoming.largest_force_n(k, f, v + offset);
    let x_max = (f.max(0.0) + (f * f + 2.0 * k * (v + offset)).max(0.0).sqrt()) / k;
    let v_max = (2.0 * (v - p_min).max(0.0) / c.m_arm).sqrt();
    let (c_lin, alpha) = c.damping;
    let f_bound = f_spring + c_lin * v_max + f_spring * alpha * v_max;
    (f_bound, x_max, v_max)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn electric() -> EnergyBound {
        EnergyBound {
            k_contact: 2.0e4,
            bottoming: hpea_contact::Bottoming::NEVER,
            k_air: 0.0,
            m_arm: 3.0,
            m_piston: 1.0,
            damping: (0.0, 0.0),
        }
    }

    #[test]
    fn free_mass_on_a_spring_is_bounded_by_its_closed_form_peak() {
        // No drive: F_bound = v sqrt(m K), the closed-form peak of a mass hitting a spring.
        let c = electric();
        let s = Snapshot {
            x_r: 0.0,
            v_r: 0.25,
            x_p: 0.0,
            v_p: 0.0,
            f_a: 0.0,
            f_m: 0.0,
            pneumatic: false,
        };
        let (f, _, vmax) = energy_bound(&c, &s);
        let expected = 0.25 * (3.0_f64 * 2.0e4).sqrt();
        assert!((f - expected).abs() < 1e-9 * expected, "{f} vs {expected}");
        assert!((vmax - 0.25).abs() < 1e-12);
    }

    #[test]
    fn constant_force_at_rest_from_the_surface_doubles_the_static_force() {
        // A step force F applied at the surface with zero speed overshoots to 2F (undamped).
        let c = electric();
        let s = Snapshot {
            x_r: 0.0,
            v_r: 0.0,
            x_p: 0.0,
            v_p: 0.0,
            f_a: 40.0,
            f_m: 0.0,
            pneumatic: false,
        };
        let (f, _, _) = energy_bound(&c, &s);
        assert!((f - 80.0).abs() < 1e-9, "{f}");
        // At rest at the equilibrium the bound is the static force itself.
        let eq = Snapshot {
            x_r: 40.0 / 2.0e4,
            ..s
        };
        let (f, _, vmax) = energy_bound(&c, &eq);
        assert!((f - 40.0).abs() < 1e-6, "{f}");
        assert!(vmax < 1e-9);
    }

    #[test]
    fn pneumatic_bound_at_equilibrium_is_the_total_force() {
        let c = EnergyBound {
            k_air: 490.0,
            ..electric()
        };
        let (fa, fm) = (60.0, 6.0);
        let x_r = (fa + fm) / c.k_contact;
        let s = Snapshot {
            x_r,
            v_r: 0.0,
            x_p: x_r + fa / c.k_air,
            v_p: 0.0,
            f_a: fa,
            f_m: fm,
            pneumatic: true,
        };
        let (f, _, _) = energy_bound(&c, &s);
        // The energy is a difference of large terms: a relative 1e-6 of the total force.
        assert!((f - 66.0).abs() < 66.0e-6, "{f}");
        // Any motion adds to the bound.
        let moving = Snapshot { v_p: 0.1, ..s };
        assert!(energy_bound(&c, &moving).0 > 66.0 + 1.0);
    }

    #[test]
    fn defaults_validate_and_bad_values_name_the_field() {
        SettlingParams::default()
            .validate("simulation.settling")
            .unwrap();
        let bad = SettlingParams {
            hold_s: -1.0,
            ..Default::default()
        };
        let e = bad.validate("simulation.settling").unwrap_err().to_string();
        assert!(e.contains("simulation.settling.hold_s"), "{e}");
    }

    /// The field names are written out only for an error (`format_args!`): each bad value
    /// still names its own field, under the prefix given, with the value and the range.
    #[test]
    fn every_bad_value_names_its_own_field_in_full() {
        type Set = fn(&mut SettlingParams);
        let cases: [(&str, Set); 6] = [
            ("hold_s", |s| s.hold_s = 0.0),
            ("force_band_n", |s| s.force_band_n = f64::NAN),
            ("force_band_fraction", |s| s.force_band_fraction = 0.5),
            ("velocity_band_m_per_s", |s| s.velocity_band_m_per_s = -1.0),
            ("max_observation_s", |s| s.max_observation_s = 1e3),
            ("max_excursion_m", |s| s.max_excursion_m = f64::INFINITY),
        ];
        for (field, set) in cases {
            let mut bad = SettlingParams::default();
            set(&mut bad);
            let e = bad.validate("a.b").unwrap_err().to_string();
            assert!(
                e.starts_with(&format!("invalid value for `a.b.{field}`: ")),
                "{field}: {e}"
            );
            assert!(e.contains("(allowed: a finite number"), "{field}: {e}");
        }
    }
}

//! Flow through a valve, ISO 6358 with a laminar region near equal pressures
//! (`pneumatics.md`), and the PWM switching of a valve pair.

use crate::params::ValveParams;

/// Mass flow from `p_up` to `p_down` (both absolute) through a fully open valve, ISO 6358:
///
/// * choked, `r = p_down/p_up <= b`: `mdot = C rho0 p_up sqrt(T0/T_up)`;
/// * subsonic, `b < r <= beta_lam`: `mdot = C rho0 p_up sqrt(T0/T_up) sqrt(1 - ((r - b)/(1 - b))^2)`;
/// * laminar, `r > beta_lam`: linear in `1 - r`, matched in value at `beta_lam`, which
///   removes the infinite slope of the subsonic law at `r = 1`.
///
/// Negative when `p_down > p_up` (reverse flow, same law with the roles swapped). The law
/// is [`FlowLaw`], built for this one call; a caller that evaluates it many times at one
/// upstream temperature (the plant, every step) keeps the [`FlowLaw`], with the same result
/// bit for bit.
#[inline]
pub fn iso6358_mass_flow_kg_per_s(v: &ValveParams, p_up: f64, p_down: f64, t_up_k: f64) -> f64 {
    FlowLaw::new(v, t_up_k).mass_flow_kg_per_s(p_up, p_down)
}

/// The ISO 6358 law of [`iso6358_mass_flow_kg_per_s`] for one valve at one upstream
/// temperature, written without a division so that the plant step's latency chain (the
/// pressure, its flows, the next pressure) holds no division:
///
/// * the regions are told apart by `p_down <= b p_up` and `p_down <= beta_lam p_up`
///   (`r <= b` and `r <= beta_lam` multiplied by `p_up > 0`);
/// * subsonic: `p_up^2 (1 - ((r - b)/(1 - b))^2) = ((1 - b)^2 p_up^2 - (p_down - b p_up)^2)
///   / (1 - b)^2`, and the difference of squares factors as
///   `(p_up - p_down) (p_down + (1 - 2 b) p_up)`, so
///   `mdot = C rho0 sqrt(T0/T_up) / (1 - b) * sqrt((p_up - p_down) (p_down + (1 - 2 b) p_up))`;
/// * laminar: `mdot = C rho0 sqrt(T0/T_up) sqrt(1 - ((beta_lam - b)/(1 - b))^2) / (1 - beta_lam)
///   * (p_up - p_down)` (`p_up (1 - r) = p_up - p_down`).
///
/// The constant factors are computed once. This is the same law as the per-ratio form; the
/// result differs from it only by rounding (a few units in the last place; near `r = 1`
/// this form is the more accurate one, since `p_up - p_down` is exact there while
/// `1 - x^2` of the ratio form cancels). The unit tests hold the two within 1e-13 relative
/// in every region and the law continuous at both region boundaries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlowLaw {
    /// `C rho0 sqrt(T0/T_up)`: the choked flow per pascal upstream.
    choked_per_pa: f64,
    /// `C rho0 sqrt(T0/T_up) / (1 - b)`: the subsonic factor.
    subsonic_factor: f64,
    /// `b`.
    critical_ratio: f64,
    /// `1 - 2 b`.
    one_minus_two_critical: f64,
    /// `beta_lam`.
    laminar_ratio: f64,
    /// `C rho0 sqrt(T0/T_up) sqrt(1 - ((beta_lam - b)/(1 - b))^2) / (1 - beta_lam)`: the
    /// laminar flow per pascal of pressure difference.
    laminar_per_pa: f64,
}

impl FlowLaw {
    /// The law of the valve `v` with upstream gas at `t_up_k`.
    pub fn new(v: &ValveParams, t_up_k: f64) -> Self {
        let b = v.critical_pressure_ratio;
        let beta = v.laminar_pressure_ratio;
        let x = (beta - b) / (1.0 - b);
        let choked_per_pa = v.sonic_conductance_m3_per_s_pa
            * v.reference_density_kg_per_m3
            * (v.reference_temperature_k / t_up_k).sqrt();
        FlowLaw {
            choked_per_pa,
            subsonic_factor: choked_per_pa / (1.0 - b),
            critical_ratio: b,
            one_minus_two_critical: 1.0 - 2.0 * b,
            laminar_ratio: beta,
            laminar_per_pa: choked_per_pa * (1.0 - x * x).sqrt() / (1.0 - beta),
        }
    }

    /// Mass flow from `p_up` to `p_down`, as [`iso6358_mass_flow_kg_per_s`] says.
    #[inline]
    pub fn mass_flow_kg_per_s(&self, p_up: f64, p_down: f64) -> f64 {
        if p_up < p_down {
            -self.forward(p_down, p_up)
        } else {
            self.forward(p_up, p_down)
        }
    }

    /// The flow for `p_up >= p_down` (or a NaN pressure, which gives NaN).
    #[inline]
    fn forward(&self, p_up: f64, p_down: f64) -> f64 {
        if p_up <= 0.0 {
            0.0
        } else if p_down <= self.critical_ratio * p_up {
            self.choked_per_pa * p_up
        } else if p_down <= self.laminar_ratio * p_up {
            self.subsonic_factor
                * ((p_up - p_down) * (p_down + self.one_minus_two_critical * p_up)).sqrt()
        } else {
            self.laminar_per_pa * (p_up - p_down)
        }
    }
}

/// [`FlowLaw`] from a fixed upstream pressure (the supply) to `p_down`, with the products of
/// that pressure kept: `b p_up`, `beta_lam p_up`, `(1 - 2 b) p_up` and the choked flow are
/// the same products the per-call form computes, so the flow is the same bits
/// ([`FlowLaw::mass_flow_kg_per_s`] with `p_up` the supply; a unit test holds them equal).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlowFrom {
    law: FlowLaw,
    /// `p_up`.
    p_up: f64,
    /// `b p_up`.
    choked_below_pa: f64,
    /// `beta_lam p_up`.
    laminar_above_pa: f64,
    /// `(1 - 2 b) p_up`.
    subsonic_offset_pa: f64,
    /// `C rho0 sqrt(T0/T_up) p_up`.
    choked_kg_per_s: f64,
}

impl FlowFrom {
    /// The law `law` from `p_up`.
    pub fn new(law: FlowLaw, p_up: f64) -> Self {
        FlowFrom {
            law,
            p_up,
            choked_below_pa: law.critical_ratio * p_up,
            laminar_above_pa: law.laminar_ratio * p_up,
            subsonic_offset_pa: law.one_minus_two_critical * p_up,
            choked_kg_per_s: law.choked_per_pa * p_up,
        }
    }

    /// Mass flow from the kept upstream pressure to `p_down`.
    #[inline]
    pub fn mass_flow_kg_per_s(&self, p_down: f64) -> f64 {
        let p_up = self.p_up;
        if p_up < p_down {
            -self.law.forward(p_down, p_up)
        } else if p_up <= 0.0 {
            0.0
        } else if p_down <= self.choked_below_pa {
            self.choked_kg_per_s
        } else if p_down <= self.laminar_above_pa {
            self.law.subsonic_factor * ((p_up - p_down) * (p_down + self.subsonic_offset_pa)).sqrt()
        } else {
            self.law.laminar_per_pa * (p_up - p_down)
        }
    }
}

/// Two half-open time intervals `[lo, hi)`.
type Pieces = [(f64, f64); 2];

/// Opening of one valve over time under PWM, for explicit switching.
///
/// The command of period `k` is open on `[k T, k T + w_k)` (supply valve, `w = u T`) or on
/// `[k T + w_k, (k + 1) T)` (exhaust valve, duty `1 - u`). The valve follows each commanded
/// opening after `d_on` and each closing after `d_off`: with `d_on <= d_off` it is open at
/// `t` if the command was open at some instant of `[t - d_off, t - d_on]`; with
/// `d_on > d_off`, if it was open at every instant of `[t - d_on, t - d_off]`. A commanded
/// pulse `[a, b)` therefore opens the valve on `[a + d_on, b + d_off)`, and a pulse shorter
/// than `d_on - d_off` does not open it at all.
#[derive(Debug, Clone)]
pub struct PwmValve {
    /// Duties of the current and the previous period (index 0 = current).
    duty: [f64; 2],
    /// Start time of the current period.
    period_start_s: f64,
    /// Whether this is the exhaust valve (commanded open for `1 - u`).
    exhaust: bool,
}

impl PwmValve {
    /// A valve at rest with duty `u0` (for the supply valve; the exhaust gets `1 - u0`).
    pub fn new(exhaust: bool, u0: f64) -> Self {
        PwmValve {
            duty: [u0, u0],
            period_start_s: 0.0,
            exhaust,
        }
    }

    /// Starts a new PWM period at `t_s` with supply duty `u`.
    pub fn start_period(&mut self, t_s: f64, u: f64) {
        self.duty[1] = self.duty[0];
        self.duty[0] = u;
        self.period_start_s = t_s;
    }

    /// The bounds of the command's pieces over the previous and the current period, in
    /// absolute time: the start of the previous period, the end of its supply pulse, the
    /// start of the current period, the end of its pulse and the start of the next period.
    ///
    /// The last commanded duty repeats every period until the next command: for a time `t_s`
    /// more than one period after the last command, the "current" period is the one that
    /// contains `t_s`, and the one before it has the same duty.
    #[inline]
    fn bounds(&self, t_s: f64, period_s: f64) -> [f64; 5] {
        let periods = (t_s - self.period_start_s) / period_s;
        // `floor(x) >= 1` exactly when `x >= 1`: the floor only where it is used.
        let (s0, w1) = if periods >= 1.0 {
            (
                self.period_start_s + periods.floor() * period_s,
                self.duty[0] * period_s,
            )
        } else {
            (self.period_start_s, self.duty[1] * period_s)
        };
        let s1 = s0 - period_s;
        let w0 = self.duty[0] * period_s;
        [s1, s1 + w1, s0, s0 + w0, s0 + period_s]
    }

    /// The command's open and closed pieces over the previous and the current period,
    /// `[lo, hi)` in absolute time (empty pieces have `hi <= lo`), between the
    /// [`PwmValve::bounds`].
    fn pieces(&self, t_s: f64, period_s: f64) -> (Pieces, Pieces) {
        self.pieces_between(self.bounds(t_s, period_s))
    }

    /// [`PwmValve::pieces`] from the bounds.
    #[inline]
    fn pieces_between(&self, [s1, e1, s0, e0, s2]: [f64; 5]) -> (Pieces, Pieces) {
        let first = [(s1, e1), (s0, e0)];
        let second = [(e1, s0), (e0, s2)];
        if self.exhaust {
            (second, first)
        } else {
            (first, second)
        }
    }

    /// Whether the command is open somewhere in `[a, b]` (`any`) or everywhere in it.
    /// `[a, b]` must lie within the previous and the current period (delays are at most
    /// one period, which `PlantParams::validate` checks).
    fn command_over(&self, a: f64, b: f64, period_s: f64, any: bool) -> bool {
        let (open, closed) = self.pieces(b, period_s);
        let hits = |set: &Pieces| set.iter().any(|&(lo, hi)| hi > lo && lo <= b && hi > a);
        if any {
            hits(&open)
        } else {
            !hits(&closed)
        }
    }

    /// Whether the valve is open at `t_s` with delays `d_on`, `d_off`.
    pub fn is_open(&self, t_s: f64, period_s: f64, d_on: f64, d_off: f64) -> bool {
        if d_on <= d_off {
            self.command_over(t_s - d_off, t_s - d_on, period_s, true)
        } else {
            self.command_over(t_s - d_on, t_s - d_off, period_s, false)
        }
    }

    /// Whether this valve and its complement are open at `t_s` with delays `d_on`, `d_off`:
    /// the complement is the other valve of the chamber group, driven by the same duties and
    /// periods and commanded open exactly when this one is commanded shut (the exhaust valve
    /// of a supply valve). The same as [`PwmValve::is_open`] of each of the two, from one
    /// look-up of the command's pieces.
    pub fn is_open_with_complement(
        &self,
        t_s: f64,
        period_s: f64,
        d_on: f64,
        d_off: f64,
    ) -> (bool, bool) {
        self.states_until(t_s, period_s, d_on, d_off).0
    }

    /// A time up to which (exclusive) [`PwmValve::is_open_with_complement`] gives what it
    /// gives at `t_s`, until the next [`PwmValve::start_period`]: the pair's states change
    /// only where a commanded edge (a bound of a piece, the start of a period included)
    /// plus `d_on` or `d_off` is passed, so this is the earliest such instant after `t_s`,
    /// less [`SWITCH_GUARD_S`] (plus 1e-12 of `|t_s|`), which stays clear of the rounding
    /// of the look-up's own comparisons. An instant within the guard behind `t_s` counts
    /// too (the answer is then at most `t_s`: look up again). So a caller that looks the
    /// states up only when its time reaches this instant gets the same states, bit for
    /// bit, as one that looks them up at every step.
    pub fn unchanged_before_s(&self, t_s: f64, period_s: f64, d_on: f64, d_off: f64) -> f64 {
        self.states_until(t_s, period_s, d_on, d_off).1
    }

    /// [`PwmValve::is_open_with_complement`] and [`PwmValve::unchanged_before_s`] from one
    /// look-up of the command's pieces.
    pub fn states_until(
        &self,
        t_s: f64,
        period_s: f64,
        d_on: f64,
        d_off: f64,
    ) -> ((bool, bool), f64) {
        let (a, b, any) = if d_on <= d_off {
            (t_s - d_off, t_s - d_on, true)
        } else {
            (t_s - d_on, t_s - d_off, false)
        };
        // The complement's open pieces are this valve's closed ones, and the other way round.
        let bounds = self.bounds(b, period_s);
        let (open, closed) = self.pieces_between(bounds);
        let hits = |set: &Pieces| set.iter().any(|&(lo, hi)| hi > lo && lo <= b && hi > a);
        let states = if any {
            (hits(&open), hits(&closed))
        } else {
            (!hits(&closed), !hits(&open))
        };
        let guard = SWITCH_GUARD_S + 1e-12 * t_s.abs();
        let mut next = f64::INFINITY;
        // Every bound of a piece is one of these five (the pieces tile the two periods).
        for bound in bounds {
            for edge in [bound + d_on, bound + d_off] {
                if edge > t_s - guard {
                    next = earlier(next, edge - guard);
                }
            }
        }
        (states, next)
    }
}

/// `b` where it is before `a`, else `a` (one instruction, `minsd`; neither is NaN here).
#[inline(always)]
fn earlier(a: f64, b: f64) -> f64 {
    if b < a {
        b
    } else {
        a
    }
}

/// How close (in seconds) a look-up time may come to one of a valve's switching instants
/// before [`PwmValve::unchanged_before_s`] asks for a new look-up: far above the rounding
/// of those instants (units in the last place of the time, about 1e-15 s at 10 s) and far
/// below a plant step (10 us). A numerical guard, not a model parameter: it changes when
/// the states are looked up, never what they are.
pub const SWITCH_GUARD_S: f64 = 1e-9;

#[cfg(test)]
mod tests {
    use super::*;

    fn valves() -> ValveParams {
        ValveParams::default()
    }

    #[test]
    fn choked_flow_at_supply_matches_part_data() {
        // pneumatics.md: about 3 g/s choked at 675 kPa abs.
        let m = iso6358_mass_flow_kg_per_s(&valves(), 675e3, 101_325.0, 293.15);
        assert!((m - 3.2e-3).abs() < 0.1e-3, "{m}");
    }

    #[test]
    fn flow_is_continuous_at_b_and_at_the_laminar_switch() {
        let v = valves();
        let p_up = 500e3;
        for r in [v.critical_pressure_ratio, v.laminar_pressure_ratio] {
            let lo = iso6358_mass_flow_kg_per_s(&v, p_up, p_up * (r - 1e-9), 293.15);
            let hi = iso6358_mass_flow_kg_per_s(&v, p_up, p_up * (r + 1e-9), 293.15);
            assert!((lo - hi).abs() < 1e-9, "r = {r}: {lo} vs {hi}");
        }
        assert_eq!(iso6358_mass_flow_kg_per_s(&v, p_up, p_up, 293.15), 0.0);
    }

    /// The division-free law is the per-ratio law of ISO 6358 (written out here as it
    /// reads, `r = p_down/p_up`, `x = (r - b)/(1 - b)`) to rounding, in every region
    /// (choked, subsonic, laminar, reverse, zero and negative upstream pressure), on both
    /// sides of each region boundary and at other temperatures; a zero flow is the same
    /// zero (its sign included).
    #[test]
    fn flow_law_is_the_per_ratio_law_to_rounding() {
        let v = valves();
        let b = v.critical_pressure_ratio;
        let beta = v.laminar_pressure_ratio;
        let mut ratios = vec![0.0, 0.2, 0.6, 0.9, 0.99, 0.999_5, 1.0];
        for edge in [b, beta] {
            for d in [-1e-6, -1e-12, 0.0, 1e-12, 1e-6] {
                ratios.push(edge + d);
            }
        }
        for k in 1..200 {
            ratios.push(k as f64 / 200.0);
        }
        let mut largest = 0.0_f64;
        for t in [250.0, 293.15, 330.0] {
            let law = FlowLaw::new(&v, t);
            // The per-ratio law, as ISO 6358 writes it.
            let reference = |p_up: f64, p_down: f64| -> f64 {
                let (s, p_up, p_down) = if p_up < p_down {
                    (-1.0, p_down, p_up)
                } else {
                    (1.0, p_up, p_down)
                };
                if p_up <= 0.0 {
                    return s * 0.0;
                }
                let choked = v.sonic_conductance_m3_per_s_pa
                    * v.reference_density_kg_per_m3
                    * p_up
                    * (v.reference_temperature_k / t).sqrt();
                let r = p_down / p_up;
                let m = if r <= b {
                    choked
                } else if r <= beta {
                    let x = (r - b) / (1.0 - b);
                    choked * (1.0 - x * x).sqrt()
                } else {
                    let x = (beta - b) / (1.0 - b);
                    choked * (1.0 - x * x).sqrt() * (1.0 - r) / (1.0 - beta)
                };
                s * m
            };
            let mut p = 0.5e5;
            while p < 8e5 {
                let mut downstream: Vec<f64> = ratios.iter().map(|r| r * p).collect();
                downstream.extend([101_325.0, 675e3, -1.0]);
                for q in downstream {
                    for (up, down) in [(p, q), (q, p)] {
                        let new = law.mass_flow_kg_per_s(up, down);
                        let old = reference(up, down);
                        assert_eq!(
                            new.to_bits(),
                            iso6358_mass_flow_kg_per_s(&v, up, down, t).to_bits()
                        );
                        if old == 0.0 {
                            assert_eq!(new.to_bits(), old.to_bits(), "{up} -> {down}");
                        } else {
                            // The per-ratio form rounds `r` and then takes `1 - r`, which
                            // magnifies that rounding by `1/(1 - r)` near `r = 1`; the
                            // tolerance is ten units of 1.1e-16 times that condition.
                            let r = up.min(down) / up.max(down);
                            let tol = 1.1e-15 * (1.0 + 1.0 / (1.0 - r));
                            let rel = (new - old).abs() / old.abs();
                            largest = largest.max(rel);
                            assert!(rel < tol, "{up} -> {down}: {new} vs {old} ({rel:e})");
                        }
                    }
                }
                p *= 1.013;
            }
        }
        // Not the same bits everywhere: this is a different rounding, not a copy.
        assert!(largest > 0.0);
    }

    /// The flow from a kept upstream pressure is the per-call law's, bit for bit, in every
    /// region, reverse flow and zero or negative upstream pressures included.
    #[test]
    fn flow_from_a_kept_upstream_pressure_is_the_per_call_flow() {
        let v = valves();
        let mut regions = [0usize; 4];
        for t in [250.0, 293.15] {
            let law = FlowLaw::new(&v, t);
            for p_up in [675e3, 400e3, 101_325.0, 0.0, -5.0] {
                let from = FlowFrom::new(law, p_up);
                for k in 0..=4000 {
                    let p_down = 1.2 * p_up.max(1e3) * k as f64 / 4000.0;
                    for q in [p_down, -p_down, f64::NAN] {
                        let (a, b) = (from.mass_flow_kg_per_s(q), law.mass_flow_kg_per_s(p_up, q));
                        assert!(a.to_bits() == b.to_bits(), "{p_up} -> {q}: {a} vs {b}");
                    }
                    let r = p_down / p_up;
                    regions[usize::from(r > v.critical_pressure_ratio)
                        + usize::from(r > v.laminar_pressure_ratio)
                        + usize::from(r > 1.0)] += 1;
                }
            }
        }
        assert!(regions.iter().all(|&n| n > 10), "{regions:?}");
    }

    #[test]
    fn reverse_flow_is_antisymmetric() {
        let v = valves();
        let a = iso6358_mass_flow_kg_per_s(&v, 300e3, 200e3, 293.15);
        let b = iso6358_mass_flow_kg_per_s(&v, 200e3, 300e3, 293.15);
        assert!(a > 0.0);
        assert_eq!(a, -b);
    }

    fn open_fraction(valve: &PwmValve, t0: f64, period: f64, d_on: f64, d_off: f64) -> f64 {
        let n = 10_000;
        (0..n)
            .filter(|i| {
                valve.is_open(
                    t0 + period * (*i as f64 + 0.5) / n as f64,
                    period,
                    d_on,
                    d_off,
                )
            })
            .count() as f64
            / n as f64
    }

    #[test]
    fn explicit_pwm_without_delays_is_open_for_the_duty() {
        let t = 1e-3;
        let mut s = PwmValve::new(false, 0.3);
        let mut e = PwmValve::new(true, 0.3);
        s.start_period(t, 0.3);
        e.start_period(t, 0.3);
        assert!((open_fraction(&s, t, t, 0.0, 0.0) - 0.3).abs() < 1e-3);
        assert!((open_fraction(&e, t, t, 0.0, 0.0) - 0.7).abs() < 1e-3);
    }

    /// The pair look-up gives what each valve of the pair gives on its own, at every
    /// instant of several periods, with opening delays longer and shorter than the closing
    /// ones, and duties at and between 0 and 1.
    #[test]
    fn a_valve_and_its_complement_agree_with_two_valves() {
        let t = 1e-3;
        for (d_on, d_off) in [(0.0, 0.0), (3e-4, 2e-4), (1e-4, 4e-4), (0.0, 1e-3)] {
            let mut s = PwmValve::new(false, 0.2);
            let mut e = PwmValve::new(true, 0.2);
            for (k, u) in [0.0, 0.35, 1.0, 0.7, 0.05, 0.0, 0.5]
                .into_iter()
                .enumerate()
            {
                let t0 = t * k as f64;
                s.start_period(t0, u);
                e.start_period(t0, u);
                for i in 0..400 {
                    // Beyond the period too: the last command repeats.
                    let tm = t0 + 2.0 * t * i as f64 / 400.0;
                    assert_eq!(
                        s.is_open_with_complement(tm, t, d_on, d_off),
                        (s.is_open(tm, t, d_on, d_off), e.is_open(tm, t, d_on, d_off)),
                        "delays {d_on} {d_off}, period {k}, t {tm}"
                    );
                }
            }
        }
    }

    /// Looking the pair's states up only when `unchanged_before_s` says so gives the
    /// states of a look-up at every step, over many periods of random duties (0 and 1
    /// included), with opening delays longer and shorter than the closing ones, with
    /// commands that stop (the last duty repeats) and at large times.
    #[test]
    fn looking_up_at_the_switching_instants_only_gives_every_steps_states() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(13);
        let period = 1e-3;
        let dt = 1e-5;
        let mut lookups = 0usize;
        let mut steps = 0usize;
        for (d_on, d_off) in [
            (0.0, 0.0),
            (3e-4, 2e-4),
            (1e-4, 4e-4),
            (0.0, 1e-3),
            (5e-5, 5e-5),
        ] {
            for t_start in [0.0, 3599.0] {
                let mut valve = PwmValve::new(false, 0.0);
                let mut time = t_start;
                let mut cached = (false, false);
                let mut until = f64::NEG_INFINITY;
                for k in 0..400 {
                    // Every fifth period sends no command: the last duty repeats.
                    if k % 5 != 4 {
                        let u = match rng.random_range(0..6) {
                            0 => 0.0,
                            1 => 1.0,
                            _ => rng.random_range(0.0..1.0),
                        };
                        valve.start_period(time, u);
                        until = f64::NEG_INFINITY;
                    }
                    for _ in 0..100 {
                        let tm = time + 0.5 * dt;
                        if tm >= until {
                            cached = valve.is_open_with_complement(tm, period, d_on, d_off);
                            until = valve.unchanged_before_s(tm, period, d_on, d_off);
                            lookups += 1;
                        }
                        steps += 1;
                        assert_eq!(
                            cached,
                            valve.is_open_with_complement(tm, period, d_on, d_off),
                            "delays {d_on} {d_off}, t {tm}"
                        );
                        time += dt;
                    }
                }
            }
        }
        // Each period has at most a few switching instants per valve.
        assert!(lookups * 10 < steps, "{lookups} look-ups in {steps} steps");
    }

    /// The next switching instant from the five bounds is the one from every bound of
    /// every piece (the long form: each piece's `lo` and `hi` plus each delay), bit for bit,
    /// for supply and exhaust valves, times inside and beyond the period and both delay
    /// orders.
    #[test]
    fn next_instant_from_the_five_bounds_is_the_one_from_every_piece() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(6358);
        let period = 1e-3;
        let mut finite = 0usize;
        for _ in 0..20_000 {
            let mut valve = PwmValve::new(rng.random_range(0..2) == 1, rng.random_range(0.0..1.0));
            let t0 = rng.random_range(0.0..100.0);
            valve.start_period(
                t0,
                [0.0, 1.0, rng.random_range(0.0..1.0)][rng.random_range(0..3)],
            );
            let (d_on, d_off) = (rng.random_range(0.0..5e-4), rng.random_range(0.0..5e-4));
            let t = t0 + rng.random_range(-1e-4..3e-3);
            let (_, next) = valve.states_until(t, period, d_on, d_off);
            let b = if d_on <= d_off { t - d_on } else { t - d_off };
            let (open, closed) = valve.pieces(b, period);
            let guard = SWITCH_GUARD_S + 1e-12 * t.abs();
            let mut long = f64::INFINITY;
            for &(lo, hi) in open.iter().chain(closed.iter()) {
                for edge in [lo + d_on, lo + d_off, hi + d_on, hi + d_off] {
                    if edge > t - guard {
                        long = earlier(long, edge - guard);
                    }
                }
            }
            assert_eq!(
                next.to_bits(),
                long.to_bits(),
                "t {t}, delays {d_on} {d_off}"
            );
            finite += usize::from(next.is_finite());
        }
        assert!(finite > 19_000);
    }

    #[test]
    fn delays_shift_and_shorten_pulses() {
        let t = 1e-3;
        // Pulse of 0.4 ms, opening 0.3 ms late and closing 0.1 ms late: open 0.2 ms.
        let mut s = PwmValve::new(false, 0.4);
        s.start_period(t, 0.4);
        let f = open_fraction(&s, t, t, 0.3e-3, 0.1e-3);
        assert!((f - 0.2).abs() < 2e-3, "{f}");
        // A pulse shorter than d_on - d_off never opens the valve.
        let mut s = PwmValve::new(false, 0.1);
        s.start_period(t, 0.1);
        assert_eq!(open_fraction(&s, t, t, 0.3e-3, 0.1e-3), 0.0);
        // Fully open command stays open across period boundaries.
        let mut s = PwmValve::new(false, 1.0);
        s.start_period(t, 1.0);
        assert_eq!(open_fraction(&s, t, t, 0.3e-3, 0.1e-3), 1.0);
    }
}

//! A scenario's Monte Carlo over the machine's spread ([`hpea_coupled::robustness`]) and the
//! impact verdict at a percentile of its samples: the one rule behind `hpea robustness` and
//! the report's `[report] percentile`.
//!
//! The verdict at percentile `p` ([`verdict_at_percentile`]) is conservative by
//! construction:
//!
//! - a sample's verdict is [`Scenario::assess`] of its full-model impact (the same check as
//!   every other run); a sample whose run failed is ERROR;
//! - the samples are ranked by their peak force. A sample whose peak is not known (its
//!   verdict is INCONCLUSIVE, an unsettled run whose peak may still grow, or ERROR, no run)
//!   ranks above every known peak: its peak could be anything;
//! - the percentile's peak is the one at the nearest rank `ceil(p/100 N)`
//!   ([`hpea_coupled::robustness::nearest_rank`]), unknown when that sample's is;
//! - the verdict is the worst ([`hpea_iso15066::worst`]) of the verdicts of every sample
//!   at or below that rank (so at least `p` % of the samples are no worse than it, even
//!   when a smaller peak fails, by clamping or pressure) and of every sample whose peak is
//!   unknown, wherever it ranks: a Monte Carlo with unsettled or failed samples is partial,
//!   and is never a PASS.

use hpea_control::trajectory::TrajectoryKind;
use hpea_coupled::robustness::{nearest_rank, Nominal, SampleResult};
use hpea_impact::Actuator;
use hpea_iso15066::{worst, Outcome};

use crate::run::RunError;
use crate::Scenario;

/// The trajectory every sample tracks when none is named (`hpea robustness --trajectory`;
/// the report uses it).
pub const DEFAULT_TRAJECTORY: TrajectoryKind = TrajectoryKind::MulticycloidalFast;

/// The nominal machine of `scenario` for `actuator` (pneumatic or hybrid) and `trajectory`:
/// the scenario's plant, controller, impact and full-model settings, and the valve models
/// identified on the nominal plant (the controller's data sheet).
pub fn nominal(
    scenario: &Scenario,
    actuator: Actuator,
    trajectory: TrajectoryKind,
) -> Result<Nominal, RunError> {
    scenario.validated_params()?;
    let h = scenario.validated_hpea()?;
    let tracking_valves = hpea_control::identify_valves(&h.plant, &h.identification)?;
    let impact_plant = hpea_coupled::impact_plant(&scenario.params, &h.plant);
    let impact_valves = hpea_control::identify_valves(&impact_plant, &h.identification)?;
    Ok(Nominal {
        plant: h.plant.clone(),
        controller: h.controller.clone(),
        impact: scenario.params.clone(),
        full: h.full.clone(),
        tracking_valves,
        impact_valves,
        trajectory,
        actuator,
    })
}

/// A sample's impact verdict: [`Scenario::assess`] of its impact (force, clamping and
/// pressure together); ERROR when a run of the sample failed or the check could not be made.
pub fn sample_verdict(scenario: &Scenario, sample: &SampleResult) -> Outcome {
    match &sample.impact {
        Some(imp) if sample.error.is_none() => scenario
            .assess(imp)
            .map(|a| a.contact_verdict())
            .unwrap_or(Outcome::Error),
        _ => Outcome::Error,
    }
}

/// One sample as the percentile rule sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RankedSample {
    /// The sample's index.
    pub index: u64,
    /// Its verdict ([`sample_verdict`]).
    pub verdict: Outcome,
    /// Its impact's peak force (None: no impact).
    pub peak_force_n: Option<f64>,
}

impl RankedSample {
    /// The sample of a Monte Carlo with its verdict.
    pub fn new(sample: &SampleResult, verdict: Outcome) -> Self {
        RankedSample {
            index: sample.draw.index,
            verdict,
            peak_force_n: sample.impact.as_ref().map(|i| i.peak_force_n),
        }
    }

    /// The peak, when it is known: a finite peak of a run with a decided verdict (PASS,
    /// FAIL, NOT-PERMISSIBLE).
    pub fn known_peak_n(&self) -> Option<f64> {
        match self.verdict {
            Outcome::Pass | Outcome::Fail | Outcome::NotPermissible => {
                self.peak_force_n.filter(|f| f.is_finite())
            }
            Outcome::Inconclusive | Outcome::Error => None,
        }
    }
}

/// The impact verdict at a percentile of the samples (see the module docs for the rule).
#[derive(Debug, Clone, PartialEq)]
pub struct PercentileVerdict {
    /// The percentile, in (0, 100].
    pub percentile: f64,
    /// Number of samples.
    pub samples: u64,
    /// The nearest rank, 1-based: `ceil(percentile / 100 * samples)`.
    pub rank: u64,
    /// The index of the sample at that rank.
    pub sample_at_rank: u64,
    /// Its peak force: the percentile's peak (None: that sample's peak is not known).
    pub peak_force_n: Option<f64>,
    /// Samples whose peak is not known (INCONCLUSIVE or ERROR).
    pub unknown_samples: u64,
    /// The verdict: the worst of the samples at or below the rank and of every sample whose
    /// peak is not known.
    pub verdict: Outcome,
    /// How it was reached, and why it is not a PASS when it is not.
    pub note: String,
}

/// The impact verdict at percentile `p` (in (0, 100]) of `samples`: see the module docs.
/// `None` for no samples or a `p` out of range.
pub fn verdict_at_percentile(samples: &[RankedSample], p: f64) -> Option<PercentileVerdict> {
    let rank = nearest_rank(samples.len(), p)?;
    let mut order = samples.to_vec();
    // Known peaks in increasing order; unknown ones above them all (mildest verdict first),
    // ties by index: the order does not depend on the input's order.
    order.sort_by(|a, b| match (a.known_peak_n(), b.known_peak_n()) {
        (Some(x), Some(y)) => x.total_cmp(&y).then(a.index.cmp(&b.index)),
        (Some(_), None) => std::cmp::Ordering::Less,
        (None, Some(_)) => std::cmp::Ordering::Greater,
        (None, None) => a.verdict.cmp(&b.verdict).then(a.index.cmp(&b.index)),
    });
    let at = order[rank - 1];
    let unknown: Vec<&RankedSample> = order
        .iter()
        .filter(|s| s.known_peak_n().is_none())
        .collect();
    let verdict = worst(
        order[..rank]
            .iter()
            .chain(unknown.iter().copied())
            .map(|s| s.verdict),
    )
    .unwrap_or(Outcome::Error);
    let p_text = hpea_fmt::short(p);
    let mut note = format!(
        "the impact verdict at the {p_text}th percentile of {} samples: nearest rank {rank} (ceil({p_text} % of {})) is sample {} ({}), samples ranked by peak force; the verdict is the worst of the {rank} samples at or below it",
        samples.len(),
        samples.len(),
        at.index,
        at.known_peak_n()
            .map_or("peak not known".to_string(), |f| format!("{f:.2} N")),
    );
    if !unknown.is_empty() {
        let worst_unknown = worst(unknown.iter().map(|s| s.verdict)).unwrap_or(Outcome::Error);
        note.push_str(&format!(
            "; {} of the samples have no known peak (INCONCLUSIVE: not settled, or ERROR: the run failed; worst {}): they rank above every known peak and the Monte Carlo is partial, so the verdict is at best {}",
            unknown.len(),
            worst_unknown,
            worst_unknown
        ));
    }
    Some(PercentileVerdict {
        percentile: p,
        samples: samples.len() as u64,
        rank: rank as u64,
        sample_at_rank: at.index,
        peak_force_n: at.known_peak_n(),
        unknown_samples: unknown.len() as u64,
        verdict,
        note,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use Outcome::*;

    fn s(index: u64, verdict: Outcome, peak: Option<f64>) -> RankedSample {
        RankedSample {
            index,
            verdict,
            peak_force_n: peak,
        }
    }

    /// 19 samples that pass with peaks 50-68 N, and one more.
    fn nineteen_passes_and(last: RankedSample) -> Vec<RankedSample> {
        let mut v: Vec<RankedSample> = (0..19).map(|i| s(i, Pass, Some(50.0 + i as f64))).collect();
        v.push(last);
        v
    }

    #[test]
    fn one_failing_sample_in_the_tail_leaves_p95_a_pass_and_makes_p100_a_fail() {
        let v = nineteen_passes_and(s(19, Fail, Some(150.0)));
        let p95 = verdict_at_percentile(&v, 95.0).unwrap();
        assert_eq!(
            (p95.verdict, p95.rank, p95.peak_force_n),
            (Pass, 19, Some(68.0))
        );
        assert_eq!(p95.unknown_samples, 0);
        let p100 = verdict_at_percentile(&v, 100.0).unwrap();
        assert_eq!((p100.verdict, p100.peak_force_n), (Fail, Some(150.0)));
    }

    #[test]
    fn an_unsettled_sample_is_never_hidden_in_the_tail() {
        // Ordered by verdict severity, the INCONCLUSIVE sample would be the 20th of 20 and
        // p95 (rank 19) a PASS. Its peak is not known, so the Monte Carlo is partial.
        for peak in [Some(10.0), Some(120.0), None] {
            let v = nineteen_passes_and(s(19, Inconclusive, peak));
            let p95 = verdict_at_percentile(&v, 95.0).unwrap();
            assert_eq!(p95.verdict, Inconclusive, "peak {peak:?}");
            assert_eq!(p95.unknown_samples, 1);
            assert!(p95.note.contains("partial"), "{}", p95.note);
            // Its low observed peak does not lower the percentile: it ranks above.
            assert_eq!(p95.peak_force_n, Some(68.0));
        }
        let v = nineteen_passes_and(s(19, Error, None));
        assert_eq!(verdict_at_percentile(&v, 95.0).unwrap().verdict, Error);
    }

    #[test]
    fn a_failing_sample_below_the_rank_fails_the_percentile() {
        // A clamping FAIL with a small peak, ranked first by its peak.
        let mut v = nineteen_passes_and(s(19, Pass, Some(70.0)));
        v[3].verdict = Fail;
        let p95 = verdict_at_percentile(&v, 95.0).unwrap();
        assert_eq!(p95.verdict, Fail);
    }

    #[test]
    fn the_unknown_samples_fill_the_top_ranks() {
        // 2 of 3 unsettled: rank 3 of 3 is one of them; the peak is not known.
        let v = vec![
            s(0, Pass, Some(40.0)),
            s(1, Inconclusive, Some(20.0)),
            s(2, Inconclusive, None),
        ];
        let p = verdict_at_percentile(&v, 95.0).unwrap();
        assert_eq!((p.verdict, p.peak_force_n, p.rank), (Inconclusive, None, 3));
        assert!(verdict_at_percentile(&v, 0.0).is_none());
        assert!(verdict_at_percentile(&[], 50.0).is_none());
    }

    #[test]
    fn the_order_of_the_input_does_not_matter() {
        let mut v = nineteen_passes_and(s(19, Fail, Some(150.0)));
        let a = verdict_at_percentile(&v, 95.0).unwrap();
        v.reverse();
        assert_eq!(verdict_at_percentile(&v, 95.0).unwrap(), a);
    }

    /// A `[robustness]` section with every spread 0: each sample is the nominal machine
    /// (every factor 1, no sensor noise), so its tracking RMSE and impact equal the nominal
    /// run's bit for bit, whatever the distribution.
    ///
    /// Catches: a spread of 0 that still moves a value (a distribution centred elsewhere
    /// than 1, a truncation that leaks), and a section that is not what the samples draw.
    #[test]
    fn a_zero_spread_gives_every_sample_the_nominal_run() {
        use hpea_coupled::robustness::{monte_carlo, nominal_draw, run_sample};
        let text = "[robustness]\nfriction = 0\ninertia = 0\npayload = 0\nvalve_conductance = 0\ncritical_pressure_ratio = 0\ndead_volume = 0\nsupply_pressure = 0\nmax_pressure_noise_pa = 0\ndistribution = \"truncated-normal\"\n[robustness.distributions]\nfriction = \"uniform\"\n";
        let sc = Scenario::from_toml_str(text, "<test>").unwrap();
        let n = nominal(&sc, Actuator::Hybrid, DEFAULT_TRAJECTORY).unwrap();
        let reference = run_sample(&n, &nominal_draw(&n));
        let key = |r: &SampleResult| {
            let i = r.impact.as_ref().expect("an impact");
            (
                r.tracking_rmse_deg.map(f64::to_bits),
                i.peak_force_n.to_bits(),
                i.final_force_n.to_bits(),
                i.settled,
                r.error.clone(),
            )
        };
        let samples = monte_carlo(&n, &sc.spread(), 11, 2, Some(2)).unwrap();
        for r in &samples {
            assert_eq!(key(r), key(&reference), "sample {}", r.draw.index);
        }
    }
}

//! The largest passing speed: the largest `v` for which **every** speed from the start of
//! the search up to `v` passes.
//!
//! The peak contact force need not grow monotonically with the speed (the pneumatic arm at
//! `d = 0.4 m` has four drops between 0.02 and 0.06 m/s; several regions fail in a band and
//! pass again above it), so a bisection alone can return a speed below which some speed
//! fails. [`largest_passing_speed`] therefore
//!
//! 1. **scans** a geometric grid of [`SpeedSearch::scan_points`] speeds from
//!    [`SpeedSearch::start`] to [`SpeedSearch::stop`] (a constant ratio between neighbours,
//!    i.e. the same relative resolution at every speed), in ascending chunks of
//!    [`SCAN_CHUNK`] evaluated in parallel, up to the chunk that holds the first non-PASS;
//! 2. **refines** by bisection between the last passing and the first non-passing scan speed
//!    to the relative tolerance [`SpeedSearch::rel_tol`];
//! 3. **decides** from every evaluation made (scan and refinement, in speed order): the answer
//!    is the last speed of the run of PASSes that starts at the lowest speed, and the bracket's
//!    upper end is the lowest non-PASS. Any non-PASS below a candidate makes the answer lower;
//!    an INCONCLUSIVE or ERROR is a non-PASS like a FAIL and is never skipped over.
//!
//! A failing band narrower than the grid spacing (about 1 % of the speed with the defaults)
//! can still fall between two scan speeds: the scan resolution is the resolution of the
//! claim "every speed below passes", and it is a named parameter.
//!
//! The search knows nothing about impacts: it calls an evaluator `Fn(f64) -> T` whose result
//! has a typed [`Outcome`] ([`Evaluation`]), so the same rule serves the contact speed of
//! [`crate::max_speed`] and a speed scale of trajectory checks. Evaluations run in a fixed
//! order of chunks, so the result does not depend on the number of threads.

use hpea_iso15066::Outcome;
use rayon::prelude::*;
use serde::Serialize;

use crate::{invalid, SweepError};

/// Speeds evaluated per parallel chunk of the scan. The scan stops after the chunk that
/// holds its first non-PASS; the chunks are fixed, so the evaluations made are the same
/// whatever the thread count.
pub const SCAN_CHUNK: usize = 64;

/// Upper bound on the bisection steps of the refinement (a bracket of one grid step needs
/// about `log2(step / rel_tol)`, 4 with the defaults).
pub const MAX_REFINEMENTS: usize = 64;

/// What the search needs from one evaluation: its verdict and why.
pub trait Evaluation {
    /// The verdict; only [`Outcome::Pass`] counts as passing.
    fn outcome(&self) -> Outcome;
    /// Why the verdict is what it is (may be empty).
    fn note(&self) -> &str {
        ""
    }
}

impl Evaluation for Outcome {
    fn outcome(&self) -> Outcome {
        *self
    }
}

impl Evaluation for (Outcome, String) {
    fn outcome(&self) -> Outcome {
        self.0
    }
    fn note(&self) -> &str {
        &self.1
    }
}

/// The grid and tolerance of a [`largest_passing_speed`] search. `start` and `stop` are in
/// the evaluator's unit (m/s for [`crate::max_speed`]; a dimensionless factor for a speed
/// scale), named in [`SpeedSearch::unit`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SpeedSearch {
    /// The smallest speed evaluated (> 0): nothing below it is searched, and if it does not
    /// pass there is no passing speed.
    pub start: f64,
    /// The largest speed evaluated: if every scan speed passes, the answer is `stop`, a
    /// lower bound, and the search is not converged.
    pub stop: f64,
    /// Number of scan speeds, geometrically spaced from `start` to `stop` inclusive (ratio
    /// `(stop/start)^(1/(scan_points-1))` between neighbours); at least 2.
    pub scan_points: usize,
    /// Relative width `(hi - lo) / hi` at which the bisection stops, in (0, 0.5).
    pub rel_tol: f64,
    /// The unit of the speeds, for notes (`"m/s"`, or `""` for a scale factor).
    pub unit: &'static str,
}

impl SpeedSearch {
    /// The default of [`crate::max_speed`]: 0.005 to 10 m/s (the sweep's speed range) in 800
    /// geometric steps (a ratio of 1.0096: 0.4 mm/s at 0.04 m/s, fine enough for the
    /// 1 mm/s-wide drops of the pneumatic arm's peak at `d = 0.4 m`, 8 mm/s at 0.85 m/s),
    /// refined to 0.1 %.
    pub const MAX_SPEED: SpeedSearch = SpeedSearch {
        start: 0.005,
        stop: 10.0,
        scan_points: 800,
        rel_tol: 1e-3,
        unit: "m/s",
    };

    /// Checks the grid: `0 < start < stop`, both finite, `2 <= scan_points <= 1e6`,
    /// `0 < rel_tol < 0.5`.
    pub fn validate(&self) -> Result<(), SweepError> {
        if !(self.start.is_finite() && self.start > 0.0) {
            return Err(invalid("search start", self.start, "a finite speed > 0"));
        }
        if !(self.stop.is_finite() && self.stop > self.start) {
            return Err(invalid(
                "search stop",
                self.stop,
                "a finite speed above the search start",
            ));
        }
        if !(2..=1_000_000).contains(&self.scan_points) {
            return Err(invalid("scan points", self.scan_points, "2 to 1e6"));
        }
        if !(self.rel_tol.is_finite() && self.rel_tol > 0.0 && self.rel_tol < 0.5) {
            return Err(invalid("tolerance", self.rel_tol, "in (0, 0.5)"));
        }
        Ok(())
    }

    /// The rule in words, for reports: e.g. "every speed from 0.005 m/s up to it passes: 800
    /// speeds in geometric steps of 0.96 % from 0.005 to 10 m/s are scanned up to the first
    /// that does not pass, then the bracket is bisected to 0.1 %".
    pub fn describe(&self) -> String {
        let step =
            ((self.stop / self.start).powf(1.0 / (self.scan_points - 1) as f64) - 1.0) * 100.0;
        let u = self.unit;
        format!(
            "every speed from {} {u} up to it passes: {} speeds in geometric steps of {step:.2} % from {} to {} {u} are scanned up to the first that does not pass (a FAIL, or an INCONCLUSIVE or ERROR, never skipped over), then the bracket is bisected to {} %",
            self.start,
            self.scan_points,
            self.start,
            self.stop,
            self.rel_tol * 100.0
        )
    }

    /// The scan speeds: `start * (stop/start)^(i/(n-1))` for `i = 0..n`, the last exactly
    /// `stop`.
    pub fn scan_speeds(&self) -> Vec<f64> {
        let n = self.scan_points;
        let ratio = self.stop / self.start;
        (0..n)
            .map(|i| {
                if i + 1 == n {
                    self.stop
                } else {
                    self.start * ratio.powf(i as f64 / (n - 1) as f64)
                }
            })
            .collect()
    }
}

impl Default for SpeedSearch {
    fn default() -> Self {
        SpeedSearch::MAX_SPEED
    }
}

/// One evaluation of the search.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpeedSample<T> {
    /// The speed evaluated.
    pub speed: f64,
    /// What the evaluator returned.
    pub evaluation: T,
}

/// The result of [`largest_passing_speed`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpeedSearchResult<T> {
    /// The largest evaluated speed below which every evaluated speed (scan and refinement)
    /// passes, itself passing; `None` when the smallest speed searched does not pass.
    pub largest_passing: Option<f64>,
    /// The lowest evaluated speed that does not pass: the upper end of the bracket (`None`
    /// when every scan speed passes).
    pub lowest_non_pass: Option<SpeedSample<T>>,
    /// The scan evaluations in ascending speed, up to the chunk with the first non-PASS.
    pub scan: Vec<SpeedSample<T>>,
    /// The bisection evaluations in the order made.
    pub refinement: Vec<SpeedSample<T>>,
    /// Whether the bracket `[largest_passing, lowest_non_pass]` is narrower than `rel_tol`.
    pub converged: bool,
    /// `(hi - lo) / hi` of the bracket; NaN without one.
    pub relative_bracket: f64,
    /// Why there is no answer, why it is bounded by a non-FAIL, or that it is a lower bound.
    pub note: String,
}

/// The largest speed for which every speed from `search.start` up passes (module docs):
/// scan, refine by bisection, decide from every evaluation in speed order.
///
/// `eval` must be deterministic for the result to be; it is called from several threads
/// during the scan.
pub fn largest_passing_speed<T, F>(
    eval: F,
    search: &SpeedSearch,
) -> Result<SpeedSearchResult<T>, SweepError>
where
    F: Fn(f64) -> T + Sync,
    T: Evaluation + Clone + Send,
{
    largest_passing_speed_many(
        &eval,
        |speeds: &[f64]| speeds.iter().map(|&v| eval(v)).collect(),
        search,
    )
}

/// [`largest_passing_speed`] with `eval_many`, which evaluates several speeds at once (the
/// evaluations `eval` would give, in order): the scan hands it groups of
/// [`hpea_impact::batch::LANES`] speeds, in parallel; the refinement calls `eval`. The
/// result is the same as with `eval` alone.
pub fn largest_passing_speed_many<T, F, M>(
    eval: F,
    eval_many: M,
    search: &SpeedSearch,
) -> Result<SpeedSearchResult<T>, SweepError>
where
    F: Fn(f64) -> T + Sync,
    M: Fn(&[f64]) -> Vec<T> + Sync,
    T: Evaluation + Clone + Send,
{
    search.validate()?;
    let sample = |v: f64| SpeedSample {
        speed: v,
        evaluation: eval(v),
    };
    let mut scan: Vec<SpeedSample<T>> = Vec::new();
    for chunk in search.scan_speeds().chunks(SCAN_CHUNK) {
        let done: Vec<SpeedSample<T>> = chunk
            .par_chunks(hpea_impact::batch::LANES)
            .map(|speeds| {
                speeds
                    .iter()
                    .zip(eval_many(speeds))
                    .map(|(&speed, evaluation)| SpeedSample { speed, evaluation })
                    .collect::<Vec<_>>()
            })
            .collect::<Vec<_>>()
            .into_iter()
            .flatten()
            .collect();
        let stop = done.iter().any(|s| !s.evaluation.outcome().is_pass());
        scan.extend(done);
        if stop {
            break;
        }
    }
    let mut refinement = Vec::new();
    if let Some(i) = scan.iter().position(|s| !s.evaluation.outcome().is_pass()) {
        if i > 0 {
            let (mut lo, mut hi) = (scan[i - 1].speed, scan[i].speed);
            while hi - lo > search.rel_tol * hi && refinement.len() < MAX_REFINEMENTS {
                let s = sample(0.5 * (lo + hi));
                if s.evaluation.outcome().is_pass() {
                    lo = s.speed;
                } else {
                    hi = s.speed;
                }
                refinement.push(s);
            }
        }
    }
    Ok(decide(scan, refinement, search))
}

/// The answer from every evaluation made: in ascending speed, the last PASS of the run of
/// PASSes from the lowest speed, and the first non-PASS after it.
fn decide<T: Evaluation + Clone>(
    scan: Vec<SpeedSample<T>>,
    refinement: Vec<SpeedSample<T>>,
    search: &SpeedSearch,
) -> SpeedSearchResult<T> {
    let mut all: Vec<&SpeedSample<T>> = scan.iter().chain(&refinement).collect();
    all.sort_by(|a, b| a.speed.total_cmp(&b.speed));
    let first_bad = all.iter().position(|s| !s.evaluation.outcome().is_pass());
    let passing = match first_bad {
        Some(0) => None,
        Some(i) => Some(all[i - 1].speed),
        None => all.last().map(|s| s.speed),
    };
    let upper = first_bad.map(|i| all[i].clone());
    let u = search.unit;
    let describe = |s: &SpeedSample<T>| {
        let o = s.evaluation.outcome();
        let why = s.evaluation.note();
        if why.is_empty() {
            format!("{o} at {:.4} {u}", s.speed)
        } else {
            format!("{o} at {:.4} {u} ({why})", s.speed)
        }
    };
    let mut notes = Vec::new();
    let (converged, relative_bracket) = match (passing, &upper) {
        (Some(lo), Some(hi)) => {
            let rel = (hi.speed - lo) / hi.speed;
            (rel <= search.rel_tol, rel)
        }
        _ => (false, f64::NAN),
    };
    match (passing, &upper) {
        (None, Some(hi)) => notes.push(format!(
            "{} (the smallest speed searched): no passing speed is known",
            describe(hi)
        )),
        (Some(_), Some(hi)) => {
            if hi.evaluation.outcome() != Outcome::Fail {
                notes.push(format!(
                    "{}: not a pass, so the answer is the largest passing speed below it",
                    describe(hi)
                ));
            }
            // The scan's own first non-PASS, if the refinement found a lower one of another kind.
            let scan_bad = scan.iter().find(|s| !s.evaluation.outcome().is_pass());
            if let Some(b) = scan_bad {
                if b.speed != hi.speed && b.evaluation.outcome() != hi.evaluation.outcome() {
                    notes.push(format!("the scan's first non-pass: {}", describe(b)));
                }
            }
            if !converged {
                notes.push(format!(
                    "the bracket did not narrow to {} in {MAX_REFINEMENTS} steps",
                    search.rel_tol
                ));
            }
        }
        (Some(v), None) => notes.push(format!(
            "every scan speed from {:.4} to {v:.4} {u} passes: the answer is the end of the search, a lower bound",
            search.start
        )),
        (None, None) => {}
    }
    SpeedSearchResult {
        largest_passing: passing,
        lowest_non_pass: upper,
        scan,
        refinement,
        converged,
        relative_bracket,
        note: notes.join("; "),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn search() -> SpeedSearch {
        SpeedSearch {
            start: 0.01,
            stop: 10.0,
            scan_points: 700,
            rel_tol: 1e-3,
            unit: "m/s",
        }
    }

    /// The bisection of the old `max_speed` (bracket by doubling from 0.05 m/s, then halve),
    /// kept here to show the synthetic cases would have fooled it.
    fn old_bisection(eval: impl Fn(f64) -> Outcome) -> f64 {
        let (mut lo, mut hi) = (0.0_f64, 0.05_f64);
        while eval(hi).is_pass() {
            lo = hi;
            hi *= 2.0;
        }
        while hi - lo > 1e-3 * hi {
            let mid = 0.5 * (lo + hi);
            if eval(mid).is_pass() {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }

    #[test]
    fn a_narrow_failing_band_below_the_last_failure_bounds_the_answer() {
        // Passes, fails in 0.30-0.31, passes again, fails for good from 0.80.
        let eval = |v: f64| {
            if (0.30..0.31).contains(&v) || v >= 0.80 {
                Outcome::Fail
            } else {
                Outcome::Pass
            }
        };
        let old = old_bisection(eval);
        assert!(
            old > 0.79,
            "the old bisection returns above the band: {old}"
        );
        let r = largest_passing_speed(eval, &search()).unwrap();
        let v = r.largest_passing.unwrap();
        assert!(v < 0.30 && v > 0.30 * (1.0 - 1e-3), "{v} ({})", r.note);
        assert!(r.converged);
        let upper = r.lowest_non_pass.as_ref().unwrap();
        assert_eq!(upper.evaluation, Outcome::Fail);
        assert!(upper.speed >= 0.30 && upper.speed < 0.30 * (1.0 + 1e-3) + 1e-12);
        // Every evaluation below the answer passed.
        for s in r.scan.iter().chain(&r.refinement) {
            if s.speed <= v {
                assert_eq!(s.evaluation, Outcome::Pass, "{}", s.speed);
            }
        }
        // The scan stopped after the chunk with the first failure.
        assert!(r.scan.len() < search().scan_points);
    }

    #[test]
    fn an_inconclusive_speed_in_the_middle_is_never_skipped_over() {
        // INCONCLUSIVE in a band that old bisection never samples, FAIL from 0.8.
        let eval = |v: f64| {
            if (0.12..0.125).contains(&v) {
                (Outcome::Inconclusive, "not settled".to_string())
            } else if v >= 0.8 {
                (Outcome::Fail, String::new())
            } else {
                (Outcome::Pass, String::new())
            }
        };
        assert!(old_bisection(|v| eval(v).0) > 0.79);
        let r = largest_passing_speed(eval, &search()).unwrap();
        let v = r.largest_passing.unwrap();
        assert!(v < 0.12 && v > 0.12 * (1.0 - 1e-3), "{v}");
        let upper = r.lowest_non_pass.as_ref().unwrap();
        assert_eq!(upper.evaluation.0, Outcome::Inconclusive);
        assert!(
            r.note.contains("INCONCLUSIVE") && r.note.contains("not settled"),
            "{}",
            r.note
        );
        // ERROR alike.
        let eval = |v: f64| {
            if (0.12..0.125).contains(&v) {
                Outcome::Error
            } else {
                Outcome::Pass
            }
        };
        let r = largest_passing_speed(eval, &search()).unwrap();
        assert!(r.largest_passing.unwrap() < 0.12);
        assert!(r.note.contains("ERROR"), "{}", r.note);
    }

    #[test]
    fn a_refinement_that_finds_a_lower_non_pass_lowers_the_answer() {
        // FAIL from 0.5, but an INCONCLUSIVE sliver just below it that only the bisection
        // samples: the answer is below the sliver whatever the grid.
        let s = search();
        let grid = s.scan_speeds();
        let k = grid.iter().position(|&v| v >= 0.5).unwrap();
        let (a, b) = (grid[k - 1], grid[k]);
        let mid = 0.5 * (a + b);
        let eval = move |v: f64| {
            if v >= b {
                Outcome::Fail
            } else if v >= mid {
                Outcome::Inconclusive
            } else {
                Outcome::Pass
            }
        };
        let r = largest_passing_speed(eval, &s).unwrap();
        assert!(r.largest_passing.unwrap() < mid);
        assert_eq!(r.lowest_non_pass.unwrap().speed, mid);
        assert!(r.note.contains("INCONCLUSIVE") && r.note.contains("FAIL"));
    }

    #[test]
    fn no_pass_at_the_start_and_all_passing_are_reported_for_what_they_are() {
        let r = largest_passing_speed(|_| Outcome::Fail, &search()).unwrap();
        assert_eq!(r.largest_passing, None);
        assert!(!r.converged);
        assert_eq!(r.scan.len(), SCAN_CHUNK);
        assert!(r.refinement.is_empty());
        assert!(r.note.contains("smallest speed searched"), "{}", r.note);
        let r = largest_passing_speed(|_| Outcome::Pass, &search()).unwrap();
        assert_eq!(r.largest_passing, Some(10.0));
        assert!(!r.converged);
        assert!(r.lowest_non_pass.is_none());
        assert!(r.note.contains("lower bound"), "{}", r.note);
    }

    #[test]
    fn the_grid_is_geometric_and_bad_grids_are_rejected() {
        let s = SpeedSearch::MAX_SPEED;
        let g = s.scan_speeds();
        assert_eq!(g.len(), 800);
        assert_eq!((g[0], g[799]), (0.005, 10.0));
        assert!(
            s.describe()
                .contains("800 speeds in geometric steps of 0.96 % from 0.005 to 10 m/s"),
            "{}",
            s.describe()
        );
        let r = g[1] / g[0];
        assert!((r - 2000f64.powf(1.0 / 799.0)).abs() < 1e-12);
        assert!(g.windows(2).all(|w| (w[1] / w[0] - r).abs() < 1e-9));
        for bad in [
            SpeedSearch { start: 0.0, ..s },
            SpeedSearch { stop: 0.001, ..s },
            SpeedSearch {
                stop: f64::INFINITY,
                ..s
            },
            SpeedSearch {
                scan_points: 1,
                ..s
            },
            SpeedSearch { rel_tol: 0.0, ..s },
            SpeedSearch {
                rel_tol: f64::NAN,
                ..s
            },
        ] {
            assert!(
                largest_passing_speed(|_| Outcome::Pass, &bad).is_err(),
                "{bad:?}"
            );
        }
    }

    #[test]
    fn the_result_does_not_depend_on_the_thread_count() {
        let eval = |v: f64| {
            if (0.3..0.31).contains(&v) || v > 0.8 {
                Outcome::Fail
            } else {
                Outcome::Pass
            }
        };
        let run = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| largest_passing_speed(eval, &search()).unwrap())
        };
        assert_eq!(run(1), run(3));
    }
}

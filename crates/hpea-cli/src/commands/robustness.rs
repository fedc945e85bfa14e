//! `hpea robustness`: Monte Carlo over the spread of the real machine (issue 14): per sample
//! the tracking RMSE, the full-model impact peak and its ISO/TS 15066 verdict; the
//! percentiles p50, p95, p99 with plots; the impact verdict at a chosen percentile.

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;
use hpea_coupled::robustness::{
    monte_carlo, percentile, SampleResult, Spread, DEFAULT_PERCENTILE, DEFAULT_SAMPLES,
    DEFAULT_SEED,
};
use hpea_impact::Actuator;
use hpea_iso15066::Outcome;
use hpea_scenario::robustness::{sample_verdict, verdict_at_percentile, RankedSample};

use crate::Failure;

#[derive(Args)]
pub struct RobustnessArgs {
    /// Scenario file (TOML): [plant], [controller], [identification], [full], the impact
    /// and the check; `[robustness]` states each parameter's spread and distribution;
    /// `[report] percentile` sets the verdict's percentile.
    scenario: Option<PathBuf>,
    /// Number of samples [default: the scenario's `[report] samples`, else 20].
    #[arg(long)]
    samples: Option<u64>,
    /// Seed of the draws (ChaCha8; sample i uses stream i) [default: the scenario's
    /// `[report] seed`, else 15066].
    #[arg(long)]
    seed: Option<u64>,
    /// Worker threads [default: one per core]; the results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// pneumatic or hybrid (the full model).
    #[arg(long, default_value = "hybrid")]
    actuator: String,
    /// Table 5 trajectory tracked by every sample.
    #[arg(long, default_value = "multicycloidal-fast")]
    trajectory: String,
    /// The percentile at which the impact verdict is taken [default: the scenario's
    /// `[report] percentile`, else 95].
    #[arg(long, allow_hyphen_values = true)]
    percentile: Option<f64>,
    /// Output directory: samples.csv, summary.json, percentiles.svg.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Write into --out even if it holds files that hpea did not write (those of the same
    /// names are replaced) [default: refuse such a directory].
    #[arg(long)]
    force: bool,
}

fn parse<T: serde::de::DeserializeOwned>(
    field: &str,
    v: &str,
    allowed: &str,
) -> Result<T, Failure> {
    serde_json::from_value(serde_json::Value::String(v.to_string())).map_err(|_| {
        Failure::input(format!(
            "invalid value for `{field}`: {v} (allowed: {allowed})"
        ))
    })
}

/// Runs `hpea robustness`.
pub fn robustness(args: &RobustnessArgs) -> Result<(), Failure> {
    let scenario = super::load_scenario(&args.scenario)?;
    scenario.validated_params().map_err(Failure::input)?;
    scenario.validated_hpea().map_err(Failure::input)?;
    let actuator: Actuator = parse("--actuator", &args.actuator, "pneumatic, hybrid")?;
    if !actuator.is_pneumatic() {
        return Err(Failure::input(format!(
            "invalid value for `--actuator`: {} (allowed: pneumatic, hybrid: the Monte Carlo runs the full HPEA model)",
            args.actuator
        )));
    }
    let trajectory = parse(
        "--trajectory",
        &args.trajectory,
        "sine-0.5hz, sine-1hz, multicycloidal-fast, multicycloidal-slow-step",
    )?;
    let p = args
        .percentile
        .or(scenario.report.percentile)
        .unwrap_or(DEFAULT_PERCENTILE);
    if !(p.is_finite() && p > 0.0 && p <= 100.0) {
        return Err(Failure::input(format!(
            "invalid value for `--percentile`: {} (allowed: a number in (0, 100])",
            hpea_fmt::short(p)
        )));
    }
    crate::check_out_dir(&args.out, Some(args.force))?;
    let spread = scenario.spread();
    spread.validate().map_err(Failure::input)?;
    let samples = args
        .samples
        .or(scenario.report.samples)
        .unwrap_or(DEFAULT_SAMPLES);
    let seed = args.seed.or(scenario.report.seed).unwrap_or(DEFAULT_SEED);
    if !(1..=1_000_000).contains(&samples) {
        return Err(Failure::input(format!(
            "invalid value for `--samples`: {samples} (allowed: 1 to 1000000)"
        )));
    }
    if args.threads.is_some_and(|t| !(1..=1024).contains(&t)) {
        return Err(Failure::input(format!(
            "invalid value for `--threads`: {} (allowed: 1 to 1024)",
            args.threads.unwrap_or(0)
        )));
    }
    errln!("robustness: identifying the nominal valve models");
    let nominal = hpea_scenario::robustness::nominal(&scenario, actuator, trajectory)
        .map_err(Failure::input)?;
    errln!(
        "robustness: {samples} samples, seed {seed}, {} threads",
        args.threads.map_or("all".to_string(), |t| t.to_string())
    );
    let results =
        monte_carlo(&nominal, &spread, seed, samples, args.threads).map_err(Failure::input)?;
    let verdicts: Vec<Outcome> = results
        .iter()
        .map(|r| sample_verdict(&scenario, r))
        .collect();
    write_outputs(args, &spread, seed, &results, &verdicts, p, actuator)
}

fn write_outputs(
    args: &RobustnessArgs,
    spread: &Spread,
    seed: u64,
    results: &[SampleResult],
    verdicts: &[Outcome],
    p: f64,
    actuator: Actuator,
) -> Result<(), Failure> {
    let io = |what: &str, e: &dyn std::fmt::Display| {
        Failure::output(format!(
            "cannot write {}: {e}",
            args.out.join(what).display()
        ))
    };
    std::fs::create_dir_all(&args.out).map_err(|e| io("", &e))?;
    let mut csv = String::from(
        "sample,friction,inertia,payload,valve_conductance,critical_pressure_ratio,dead_volume,supply_pressure,pressure_noise_pa,tracking_rmse_deg,peak_force_n,settled,verdict,error,detector,detection_time_s,stop_category,vent_time_s,settled_by,settling_reason\n",
    );
    let mut rmse = Vec::new();
    let mut peaks = Vec::new();
    let mut ranked = Vec::new();
    let (mut detections, mut vents) = (Vec::new(), Vec::new());
    let mut unsettled: Vec<(String, u64)> = Vec::new();
    let text = |x: Option<f64>| x.map_or(String::new(), |v| v.to_string());
    let quoted = |s: &str| format!("\"{}\"", s.replace('"', "'"));
    for (r, v) in results.iter().zip(verdicts) {
        let d = &r.draw;
        let imp = r.impact.as_ref();
        let peak = imp.map(|i| i.peak_force_n);
        let settling = imp.map(|i| &i.settling);
        let reason = settling.and_then(|s| s.reason.clone()).unwrap_or_default();
        if imp.is_some_and(|i| !i.settled) {
            match unsettled.iter_mut().find(|(t, _)| *t == reason) {
                Some((_, n)) => *n += 1,
                None => unsettled.push((reason.clone(), 1)),
            }
        }
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            d.index,
            d.factors().map(|x| x.to_string()).join(","),
            d.pressure_noise_pa,
            r.tracking_rmse_deg.map_or(String::new(), |x| x.to_string()),
            peak.map_or(String::new(), |x| x.to_string()),
            r.impact.as_ref().is_some_and(|i| i.settled),
            v,
            quoted(r.error.as_deref().unwrap_or("")),
            imp.and_then(|i| i.detector).map_or("", |d| d.name()),
            text(imp.and_then(|i| i.detection_time_s)),
            imp.and_then(|i| i.stop_category)
                .map_or(String::new(), |c| u8::from(c).to_string()),
            text(r.vent_time_s),
            settling
                .and_then(|s| s.settled_by)
                .map_or(String::new(), settled_by_name),
            quoted(&reason),
        );
        detections.extend(imp.and_then(|i| i.detection_time_s));
        vents.extend(r.vent_time_s);
        if let Some(x) = r.tracking_rmse_deg {
            rmse.push(x);
        }
        if let Some(x) = peak {
            peaks.push(x);
        }
        ranked.push(RankedSample::new(r, *v));
    }
    std::fs::write(args.out.join("samples.csv"), csv).map_err(|e| io("samples.csv", &e))?;
    let pct = |v: &[f64]| -> serde_json::Value {
        serde_json::json!({
            "p50": percentile(v, 50.0),
            "p95": percentile(v, 95.0),
            "p99": percentile(v, 99.0),
            "count": v.len(),
        })
    };
    let at = verdict_at_percentile(&ranked, p)
        .ok_or_else(|| Failure::output("no samples to take a percentile of"))?;
    let failed = results.iter().filter(|r| r.error.is_some()).count();
    // Every sample runs the scenario's one protective stop.
    let first_impact = results.iter().find_map(|r| r.impact.as_ref());
    let summary = serde_json::json!({
        "samples": results.len(),
        "seed": seed,
        "actuator": actuator.name(),
        "trajectory": args.trajectory,
        "spread": spread,
        "distributions": spread.describe(),
        "tracking_rmse_deg": pct(&rmse),
        "peak_force_n": pct(&peaks),
        "failed_samples": failed,
        "verdict_percentile": p,
        "verdict": at.verdict,
        "verdict_peak_force_n": at.peak_force_n,
        "verdict_note": at.note,
        "detector": first_impact.and_then(|i| i.detector).map(|d| d.name()),
        "stop_category": first_impact.and_then(|i| i.stop_category).map(u8::from),
        "detection_time_s": pct(&detections),
        "vent_time_s": pct(&vents),
        "unsettled_samples": unsettled.iter().map(|(_, n)| n).sum::<u64>(),
        "unsettled_reasons": unsettled
            .iter()
            .map(|(reason, n)| serde_json::json!({ "samples": n, "reason": reason }))
            .collect::<Vec<_>>(),
    });
    let text = serde_json::to_string_pretty(&summary).map_err(|e| io("summary.json", &e))?;
    std::fs::write(args.out.join("summary.json"), text + "\n")
        .map_err(|e| io("summary.json", &e))?;
    // The empirical distributions, sorted, against the percentile of each sample.
    let cdf = |v: &[f64], label: &str| {
        let mut s = v.to_vec();
        s.sort_by(f64::total_cmp);
        let n = s.len() as f64;
        let x: Vec<f64> = (1..=s.len()).map(|k| 100.0 * k as f64 / n).collect();
        hpea_plot::Panel {
            y_label: label.to_string(),
            x_label: "percentile of the samples (%)".to_string(),
            lines: vec![super::line(label, &x, s, (31, 119, 180), false)],
        }
    };
    let mut panels = Vec::new();
    if !rmse.is_empty() {
        panels.push(cdf(&rmse, "tracking RMSE (deg)"));
    }
    if !peaks.is_empty() {
        panels.push(cdf(&peaks, "impact peak force (N)"));
    }
    if !panels.is_empty() {
        let svg = hpea_plot::render_svg(&panels, "Monte Carlo: sorted samples")
            .map_err(|e| io("percentiles.svg", &e))?;
        std::fs::write(args.out.join("percentiles.svg"), svg)
            .map_err(|e| io("percentiles.svg", &e))?;
    }
    let f = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.4}"));
    outln!(
        "hpea robustness: {} samples, seed {}, {}, trajectory {}\n\
         tracking RMSE deg   p50 {}  p95 {}  p99 {}\n\
         impact peak N       p50 {}  p95 {}  p99 {}\n\
         failed samples      {}\n\
         impact verdict at the {}th percentile: {}\n\
         files: {}",
        results.len(),
        seed,
        actuator.name(),
        args.trajectory,
        f(percentile(&rmse, 50.0)),
        f(percentile(&rmse, 95.0)),
        f(percentile(&rmse, 99.0)),
        f(percentile(&peaks, 50.0)),
        f(percentile(&peaks, 95.0)),
        f(percentile(&peaks, 99.0)),
        failed,
        p,
        at.verdict,
        args.out.display()
    );
    Ok(())
}

/// The name of a settling test as in report.json (`energy-bound`, `stationary`,
/// `separated`).
fn settled_by_name(s: hpea_impact::SettledBy) -> String {
    serde_json::to_value(s)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

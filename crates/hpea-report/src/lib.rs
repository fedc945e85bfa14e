//! The safety sign-off report: `index.html` (self-contained: inline SVG plots with axis
//! units, inline CSS with an A4 print style, nothing loaded from the network), its
//! machine-readable twin `report.json` (every number in the HTML, with the same verdicts;
//! JSON Schema in `report.schema.json`, from [`schema`]) and the CSV tables.
//!
//! Contents: the header (scenario, tool version and commit, SHA-256 of the resolved
//! parameters, date, sign-off fields), the verdict summary first (per actuator and body
//! region: peak force and pressure against the limit that applies, margin, verdict, largest
//! permissible speed beside the ISO/TS 15066 Annex A speed and the two-body speed with the
//! cover), the evidence (Fig. 7-style curves,
//! sweep heat maps with the limit contour, the fastest passing speed along the arm), the
//! assumptions and limitations of the options used, and the validation results.

#![warn(missing_docs)]

pub mod compute;
pub mod html;
pub mod model;
pub mod plots;
pub mod trajectory;

use std::path::{Path, PathBuf};

use hpea_iso15066::{worst, Outcome};
use hpea_scenario::Scenario;

pub use model::{Report, SCHEMA_VERSION};

/// Why a report could not be made.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// Bad scenario or parameters.
    #[error("{0}")]
    Input(String),
    /// A file could not be written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// What went wrong (an `std::io::Error`, a CSV error, a figure that cannot be drawn).
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A bug.
    #[error("internal error: {0}")]
    Internal(String),
    /// The run was cancelled (Ctrl-C from Python).
    #[error("cancelled")]
    Cancelled,
}

fn io(path: &Path, e: impl Into<Box<dyn std::error::Error + Send + Sync>>) -> ReportError {
    ReportError::Io {
        path: path.display().to_string(),
        source: e.into(),
    }
}

/// The JSON Schema of `report.json`.
pub fn schema() -> serde_json::Value {
    serde_json::to_value(schemars::schema_for!(Report)).unwrap_or(serde_json::Value::Null)
}

/// What [`write_report`] wrote.
#[derive(Debug, Clone)]
pub struct Written {
    /// The report.
    pub report: Report,
    /// Files written.
    pub files: Vec<PathBuf>,
}

/// Inline SVG: drop an XML declaration if the writer put one.
fn inline_svg(text: String) -> String {
    match text.find("<svg") {
        Some(i) => text[i..].to_string(),
        None => text,
    }
}

fn write_csv<T: serde::Serialize>(path: &Path, rows: &[T]) -> Result<(), ReportError> {
    let mut w = csv::Writer::from_path(path).map_err(|e| io(path, e))?;
    for r in rows {
        w.serialize(r).map_err(|e| io(path, e))?;
    }
    w.flush().map_err(|e| io(path, e))
}

/// How [`write_report_with`] runs; nothing here changes a number of the report.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ReportOptions {
    /// Worker threads of the Monte Carlo of `[report] percentile` (default: one per core).
    pub threads: Option<usize>,
}

/// Builds the report for `scenario` and writes it to `out_dir`. `progress` receives a line
/// per step.
pub fn write_report(
    scenario: &Scenario,
    out_dir: &Path,
    progress: &dyn Fn(&str),
) -> Result<Written, ReportError> {
    write_report_with(scenario, out_dir, ReportOptions::default(), progress)
}

/// [`write_report`] with options.
pub fn write_report_with(
    scenario: &Scenario,
    out_dir: &Path,
    options: ReportOptions,
    progress: &dyn Fn(&str),
) -> Result<Written, ReportError> {
    write_report_cancellable(scenario, out_dir, options, progress, &|| false)
}

/// [`write_report_with`] that stops with [`ReportError::Cancelled`] at the next section
/// (and between the trajectory check's contacts) once `cancel` returns true: Python's
/// `hpea.report` passes Ctrl-C on this way, as `hpea.sweep` does between chunks (issue 24,
/// item 14: the report ran to its end first). Nothing more is computed or written after
/// the section at which it is seen; a section already written stays.
pub fn write_report_cancellable(
    scenario: &Scenario,
    out_dir: &Path,
    options: ReportOptions,
    progress: &dyn Fn(&str),
    cancel: &(dyn Fn() -> bool + Sync),
) -> Result<Written, ReportError> {
    let section = |what: &str| -> Result<(), ReportError> {
        if cancel() {
            return Err(ReportError::Cancelled);
        }
        progress(what);
        Ok(())
    };
    // Every input is checked before the first file is written: bad input writes nothing.
    scenario
        .validated_params()
        .map_err(|e| ReportError::Input(e.to_string()))?;
    compute::validated_sweep_spec(scenario)?;
    compute::robustness_actuators(scenario, options.threads)?;
    if !scenario.report.tracking.is_empty() {
        scenario
            .validated_hpea()
            .map_err(|e| ReportError::Input(e.to_string()))?;
    }
    // The trajectory check runs before anything is written too: its inputs (the URDF, the
    // cell, the motion) are checked by running it.
    let cell_check = match &scenario.robot {
        Some(_) => {
            section("trajectory check of the [robot] in the cell")?;
            Some(trajectory::run_cancellable(scenario, None, &|| {}, cancel)?)
        }
        None => None,
    };
    section("impacts at the scenario's speed")?;
    // Simulated before the directory is made: a run refused as bad input (a stop category
    // in the lumped model, say) writes nothing.
    let impacts = compute::impacts(scenario)?;
    let robustness = compute::robustness(scenario, options.threads, progress)?;
    std::fs::create_dir_all(out_dir).map_err(|e| io(out_dir, e))?;
    let mut files = Vec::new();
    let mut figures = Vec::new();
    let mut svgs = Vec::new();
    let fig_impact = out_dir.join("impact.svg");
    let impact_svg = plots::impact_svg(scenario, impacts.iter().map(|(r, _)| r), &fig_impact)?;
    std::fs::write(&fig_impact, &impact_svg).map_err(|e| io(&fig_impact, e))?;
    figures.push(model::Figure {
        id: "fig-impact".into(),
        title: "Impact force and arm position against time".into(),
        file: "impact.svg".into(),
        caption: format!(
            "Constrained impact at {} m/s and d_i = {} m for each actuator (Fig. 7 of the paper): contact force F_i [N] above, arm position x_r and desired position x_d [mm] below, against time since contact onset [ms].",
            scenario.params.simulation.speed_m_per_s, scenario.params.simulation.contact_distance_m
        ),
    });
    svgs.push(inline_svg(impact_svg));

    section("verdict summary and largest permissible speeds")?;
    let summary = compute::summary(scenario, progress)?;

    section("design-space sweep")?;
    let (spec, sweep) = compute::sweep(scenario, out_dir)?;
    files.push(out_dir.join("results.csv"));
    let sweep_figs = plots::sweep_plots(&spec, out_dir, &hpea_impact::Lumped::default())?;
    for f in sweep_figs {
        svgs.push(inline_svg(f.svg));
        figures.push(model::Figure {
            id: f.id,
            title: f.title,
            file: f.file,
            caption: f.caption,
        });
    }

    let mut tracking = Vec::new();
    if !scenario.report.tracking.is_empty() {
        section("closed-loop tracking")?;
        let rows = compute::tracking(scenario)?;
        for (kind, results) in &rows {
            let file = format!("tracking_{}.svg", kind.name());
            let svg = plots::tracking_plot(*kind, results, &out_dir.join(&file))?;
            svgs.push(inline_svg(svg));
            figures.push(model::Figure {
                id: format!("fig-track-{}", kind.name()),
                title: format!("Tracking {}", kind.name()),
                file,
                caption: format!(
                    "Table 5 trajectory {} ({}): desired and encoder angle [deg] and tracking error [deg] against time [s], pneumatic-only and hybrid, full simulated HPEA.",
                    kind.table5_number(),
                    kind.name()
                ),
            });
            for r in results {
                tracking.push(model::TrackingRow {
                    trajectory: r.trajectory.clone(),
                    actuator: r.actuator.name().into(),
                    rmse_deg: r.rmse_deg,
                    max_abs_error_deg: r.max_abs_error_deg,
                    steady_state_error_deg: r.steady_state_error_deg,
                });
            }
        }
    }

    let mut trajectory_part = None;
    if let Some((setup, result)) = &cell_check {
        let write = |name: &str, bytes: &[u8]| -> Result<std::path::PathBuf, ReportError> {
            let path = out_dir.join(name);
            std::fs::write(&path, bytes).map_err(|e| io(&path, e))?;
            Ok(path)
        };
        files.push(write(
            "trajectory_results.csv",
            &trajectory::results_csv(setup, result)?,
        )?);
        let summary_text =
            serde_json::to_string_pretty(&trajectory::summary_json(scenario, setup, result))
                .map_err(|e| ReportError::Internal(e.to_string()))?;
        files.push(write("trajectory_summary.json", summary_text.as_bytes())?);
        for (id, file, title, svg, caption) in [
            (
                "fig-trajectory-scale",
                "trajectory_speed_scale.svg",
                "Speed scale and reflected mass along the trajectory",
                trajectory::speed_scale_svg(scenario, setup, result)?,
                "Above: the largest factor on the programmed speed at which every contact of the sample passes (the smallest over its contacts, capped at 10), against time [s]; 1 is the motion as programmed. Below: the largest reflected mass [kg] at a contact, and that of the last link along its own velocity.",
            ),
            (
                "fig-trajectory-cell-3d",
                "trajectory_cell_3d.svg",
                "The cell in 3D",
                trajectory::cell_3d_svg(setup, result)?,
                "The same in an isometric projection seen from above the -x, -y corner of the base frame: horizontal (x - y)/sqrt 2 [m], vertical (x + y + 2z)/sqrt 6 [m].",
            ),
            (
                "fig-trajectory-cell",
                "trajectory_cell.svg",
                "The cell from above",
                trajectory::cell_svg(setup, result)?,
                "The body regions (red: constrained, blue: free), the path of each link's origin over the motion and the worst contact of each region, seen from above (x, y in the robot's base frame [m]).",
            ),
        ] {
            write(file, svg.as_bytes())?;
            svgs.push(inline_svg(svg));
            figures.push(model::Figure {
                id: id.into(),
                title: title.into(),
                file: file.into(),
                caption: caption.into(),
            });
        }
        trajectory_part = Some(trajectory::part(setup, result)?);
    }

    section("validation cases")?;
    let validation = compute::validation()?;

    // One rule for every verdict the report shows: the worst (`hpea_iso15066::worst`). The
    // verdict at a percentile comes beside the nominal ones, never instead of them.
    let monte_carlo = robustness.iter().flat_map(|m| m.verdicts());
    let operating = worst(
        summary
            .iter()
            .map(|r| r.verdict)
            .chain(impacts.iter().map(|(_, r)| r.verdict))
            .chain(monte_carlo),
    )
    .unwrap_or(Outcome::Inconclusive);
    let design_space = sweep.verdict;
    let mut overall = operating.worse(design_space);
    if let Some(t) = &trajectory_part {
        overall = overall.worse(t.verdict);
    }
    if validation.failed > 0 {
        // A failing validation case means the models cannot be trusted: never a PASS.
        overall = overall.worse(Outcome::Inconclusive);
    }
    let overall_verdict = overall.as_str().to_string();
    // Force only when any verdict shown had no pressure check.
    let force_only = summary.iter().any(|r| r.pressure_verdict.is_none())
        || sweep.pressure_not_assessed_points > 0;
    let verdict_scope = if force_only {
        format!("force only; {}", hpea_sweep::PRESSURE_NOT_ASSESSED)
    } else {
        "force and pressure".to_string()
    };
    let meta = &scenario.meta;
    let report = Report {
        schema_version: SCHEMA_VERSION.into(),
        header: model::Header {
            scenario_name: meta.name.clone(),
            scenario_file: scenario.origin.clone(),
            description: meta.description.clone(),
            tool_version: env!("CARGO_PKG_VERSION").into(),
            git_commit: env!("HPEA_GIT_COMMIT").into(),
            parameter_hash_sha256: compute::parameter_hash(scenario)?,
            limits: compute::limits(scenario),
            generated_utc: compute::utc_now(),
            project: meta.project.clone(),
            reviewer: meta.reviewer.clone(),
            notes: meta.notes.clone(),
        },
        overall_verdict,
        operating_point_verdict: operating.as_str().into(),
        design_space_verdict: design_space.as_str().into(),
        verdict_scope,
        summary,
        impacts: impacts.into_iter().map(|(_, r)| r).collect(),
        robustness,
        sweep,
        tracking,
        assumptions: compute::assumptions(scenario),
        validation,
        figures,
        trajectory: trajectory_part,
    };

    section("writing")?;
    let index = out_dir.join("index.html");
    std::fs::write(&index, html::render(&report, &svgs)).map_err(|e| io(&index, e))?;
    let json = out_dir.join("report.json");
    let text =
        serde_json::to_string_pretty(&report).map_err(|e| ReportError::Internal(e.to_string()))?;
    std::fs::write(&json, text + "\n").map_err(|e| io(&json, e))?;
    let schema_path = out_dir.join("report.schema.json");
    let schema_text = serde_json::to_string_pretty(&schema())
        .map_err(|e| ReportError::Internal(e.to_string()))?;
    std::fs::write(&schema_path, schema_text + "\n").map_err(|e| io(&schema_path, e))?;
    let summary_csv = out_dir.join("summary.csv");
    write_csv(&summary_csv, &report.summary)?;
    let impacts_csv = out_dir.join("impacts.csv");
    write_csv(&impacts_csv, &report.impacts)?;
    let validation_csv = out_dir.join("validation.csv");
    write_csv(&validation_csv, &report.validation.cases)?;
    files.extend([
        index,
        json,
        schema_path,
        summary_csv,
        impacts_csv,
        validation_csv,
    ]);
    files.extend(report.figures.iter().map(|f| out_dir.join(&f.file)));
    Ok(Written { report, files })
}

/// Looks for a Chromium on the PATH.
pub fn find_chromium() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    for dir in std::env::split_paths(&path) {
        for name in ["chromium", "chromium-browser", "google-chrome", "chrome"] {
            let p = dir.join(name);
            if p.is_file() {
                return Some(p);
            }
        }
    }
    None
}

/// Prints `index.html` to `report.pdf` with headless Chromium. `Ok(None)` when no Chromium
/// is installed.
pub fn write_pdf(out_dir: &Path) -> Result<Option<PathBuf>, ReportError> {
    let Some(chromium) = find_chromium() else {
        return Ok(None);
    };
    let index = out_dir
        .join("index.html")
        .canonicalize()
        .map_err(|e| io(&out_dir.join("index.html"), e))?;
    let pdf = out_dir.join("report.pdf");
    let profile = std::env::temp_dir().join(format!("hpea-chromium-{}", std::process::id()));
    let status = std::process::Command::new(&chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            "--no-pdf-header-footer",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--print-to-pdf={}", pdf.display()))
        .arg(format!("file://{}", index.display()))
        .output()
        .map_err(|e| io(&chromium, e))?;
    let _ = std::fs::remove_dir_all(&profile);
    if !status.status.success() || !pdf.is_file() {
        return Err(ReportError::Io {
            path: pdf.display().to_string(),
            source: format!(
                "Chromium did not print the PDF: {}",
                String::from_utf8_lossy(&status.stderr)
                    .lines()
                    .last()
                    .unwrap_or("")
            )
            .into(),
        });
    }
    Ok(Some(pdf))
}

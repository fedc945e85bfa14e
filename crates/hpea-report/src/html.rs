//! The HTML document: self-contained (inline CSS, inline SVG, a few lines of inline
//! JavaScript that only inspect the page), nothing loaded from the network, a print style
//! sheet for A4.

use std::fmt::Write as _;

use crate::model::*;

/// Escapes text for HTML.
pub fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            // A control character from a user's name (NUL, ESC) is no text of the page
            // (HTML forbids most of them) and would colour a terminal showing the file: it
            // is written visibly as its escape, as the CLI writes it (issue 24, item 11).
            c if c.is_control() && c != '\n' && c != '\t' => {
                out.push_str(&format!("\\u{:04x}", u32::from(c)));
            }
            c => out.push(c),
        }
    }
    out
}

fn num(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "&ndash;".to_string(), |x| format!("{x:.digits$}"))
}

fn verdict(v: &str) -> String {
    let class = match v {
        "PASS" => "pass",
        "INCONCLUSIVE" => "inconclusive",
        _ => "fail",
    };
    format!("<span class=\"verdict {class}\">{}</span>", esc(v))
}

const STYLE: &str = r#"
body { font-family: "DejaVu Sans", Arial, Helvetica, sans-serif; margin: 2em auto; max-width: 1100px; color: #111; line-height: 1.35; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; } h2 { border-bottom: 2px solid #333; padding-bottom: 0.15em; margin-top: 1.6em; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 0.88em; }
th, td { border: 1px solid #999; padding: 0.25em 0.5em; text-align: left; vertical-align: top; }
th { background: #eee; } td.n { text-align: right; font-variant-numeric: tabular-nums; }
.verdict { font-weight: bold; padding: 0.05em 0.4em; border-radius: 3px; }
.verdict.pass { color: #fff; background: #1b7a2e; } .verdict.fail { color: #fff; background: #c0161b; }
.verdict.inconclusive { color: #000; background: #f2c230; }
.overall { font-size: 1.3em; margin: 0.6em 0; }
figure { margin: 1em 0; page-break-inside: avoid; } figure svg { width: 100%; height: auto; border: 1px solid #ccc; }
figcaption { font-size: 0.85em; color: #333; }
.meta td:first-child { font-weight: bold; } .small { font-size: 0.8em; color: #444; }
@media print {
  @page { size: A4; margin: 14mm; }
  body { margin: 0; max-width: none; font-size: 10pt; }
  section { page-break-before: always; } section#summary { page-break-before: avoid; }
  tr, figure { page-break-inside: avoid; } a { color: #000; text-decoration: none; }
}
"#;

/// On load, record how many inline figures actually rendered (non-empty boxes), so a
/// headless browser can check the page: `data-figures-total` and `data-figures-rendered` on
/// `<body>`. Nothing is fetched.
const SCRIPT: &str = r#"
window.addEventListener('load', function () {
  var figs = document.querySelectorAll('figure svg');
  var ok = 0;
  figs.forEach(function (s) { var b = s.getBoundingClientRect(); if (b.width > 10 && b.height > 10 && s.childElementCount > 0) { ok += 1; } });
  document.body.setAttribute('data-figures-total', String(figs.length));
  document.body.setAttribute('data-figures-rendered', String(ok));
});
"#;

/// Renders the report. `svgs` holds the SVG text of each figure in `report.figures` order.
pub fn render(report: &Report, svgs: &[String]) -> String {
    let h = &report.header;
    let mut o = String::new();
    let _ = write!(
        o,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><meta name=\"viewport\" content=\"width=device-width\">\
         <title>Impact assessment: {}</title><style>{STYLE}</style></head>\n<body data-overall-verdict=\"{}\">\n",
        esc(&h.scenario_name),
        esc(&report.overall_verdict)
    );
    let _ = write!(
        o,
        "<header><h1>ISO/TS 15066 impact assessment: {}</h1><p>{}</p><table class=\"meta\">",
        esc(&h.scenario_name),
        esc(&h.description)
    );
    let meta: Vec<(&str, String)> = vec![
        ("Scenario file", h.scenario_file.clone()),
        (
            "Tool",
            format!("hpea {} (commit {})", h.tool_version, h.git_commit),
        ),
        ("Parameter hash (SHA-256)", h.parameter_hash_sha256.clone()),
        (
            "Limit set",
            format!(
                "{} ({}; {}), SHA-256 {}. Source: {}",
                h.limits.name, h.limits.version, h.limits.origin, h.limits.sha256, h.limits.source
            ),
        ),
        ("Generated (UTC)", h.generated_utc.clone()),
        ("Project", h.project.clone().unwrap_or_default()),
        ("Reviewer", h.reviewer.clone().unwrap_or_default()),
        ("Notes", h.notes.clone().unwrap_or_default()),
    ];
    for (k, v) in meta {
        let _ = write!(o, "<tr><td>{k}</td><td>{}</td></tr>", esc(&v));
    }
    o.push_str("<tr><td>Sign-off</td><td>Name, date, signature: ______________________________</td></tr></table></header>\n");

    // 1. Summary.
    let _ = write!(
        o,
        "<section id=\"summary\"><h2>1. Verdict summary</h2><p class=\"overall\">Overall verdict: {} <span id=\"verdict-scope\">({})</span></p>",
        verdict(&report.overall_verdict),
        esc(&report.verdict_scope)
    );
    if report.overall_verdict != "PASS" {
        o.push_str("<p><strong>Not every case passes: see the rows marked FAIL, NOT-PERMISSIBLE or INCONCLUSIVE below.</strong></p>");
    }
    o.push_str("<table id=\"verdict-table\"><thead><tr><th>actuator</th><th>body region</th><th>contact</th><th>speed [m/s]</th><th>d<sub>i</sub> [m]</th><th>peak force [N]</th><th>limit [N]</th><th>margin [N]</th><th>peak pressure [N/cm&sup2;]</th><th>limit [N/cm&sup2;]</th><th>verdict</th><th>largest permissible speed, simulated [m/s]</th><th>ISO/TS 15066 Annex A speed [m/s]</th><th>two-body speed with cover [m/s]</th><th>note</th></tr></thead><tbody>");
    for r in &report.summary {
        let _ = write!(
            o,
            "<tr data-actuator=\"{}\" data-body-region=\"{}\" data-verdict=\"{}\"><td>{}</td><td>{}</td><td>{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"v\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"small\">{}</td></tr>",
            esc(r.actuator.name()),
            esc(r.body_region.as_str()),
            esc(r.verdict.as_str()),
            esc(r.actuator.name()),
            esc(&match &r.contact {
                Some(body) => format!("{} ([scene] body {body})", r.body_region.as_str()),
                None => r.body_region.as_str().to_string(),
            }),
            esc(r.contact_type.as_str()),
            r.speed_m_per_s,
            r.contact_distance_m,
            num(r.peak_force_n, 2),
            num(r.force_limit_n, 0),
            num(r.force_margin_n, 2),
            num(r.peak_pressure_pa.map(|p| p / 1e4), 1),
            num(r.pressure_limit_pa.map(|p| p / 1e4), 0),
            verdict(r.verdict.as_str()),
            num(r.max_speed_m_per_s, 3),
            num(r.annex_a_max_speed_m_per_s, 3),
            num(r.two_body_with_cover_max_speed_m_per_s, 3),
            esc(&[r.note.as_str(), r.max_speed_note.as_str()].iter().filter(|s| !s.is_empty()).copied().collect::<Vec<_>>().join("; "))
        );
    }
    o.push_str("</tbody></table>");
    if let Some(m) = &report.robustness {
        percentile_summary(&mut o, m);
    }
    o.push_str(&format!("<p class=\"small\">Limits: ISO/TS 15066:2016 Annex A (force: Table A.2; quasi-static for constrained regions, twice that for transient contact, none for transient contact with the head or face). The largest permissible speed is the largest simulated speed for which {}. The Annex A speed is ISO/TS 15066 Annex A's F/&radic;(&mu;k) with the region's Table A.3 spring constant alone (free: &mu; = (1/m<sub>H</sub> + 1/m<sub>R</sub>)<sup>-1</sup> and the transient limit; constrained: &mu; = m<sub>R</sub> and the quasi-static limit). The two-body speed with cover is the same formula with the cover and region springs in series, what the simulation gives with controllers and friction off; it is higher than the standard's figure and not a limit.</p></section>\n", esc(&hpea_sweep::SpeedSearch::MAX_SPEED.describe())));

    // 2. Impacts.
    o.push_str("<section id=\"impacts\"><h2>2. Impacts at the scenario's speed</h2><table id=\"impact-table\"><thead><tr><th>actuator</th><th>speed [m/s]</th><th>d<sub>i</sub> [m]</th><th>window [s]</th><th>peak [N]</th><th>at [ms]</th><th>first-contact peak [N]</th><th>skull deflection [mm]</th><th>contact lost</th><th>final force [N]</th><th>K<sub>air</sub> [N/m]</th><th>stop detector</th><th>detected at [ms]</th><th>verdict</th><th>note</th></tr></thead><tbody>");
    for r in &report.impacts {
        let _ = write!(
            o,
            "<tr><td>{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{:.3}</td><td class=\"n\">{:.2}</td><td class=\"n\">{:.1}</td><td class=\"n\">{:.2}</td><td class=\"n\">{:.3}</td><td>{}</td><td class=\"n\">{:.2}</td><td class=\"n\">{}</td><td>{}</td><td class=\"n\">{}</td><td>{}</td><td class=\"small\">{}</td></tr>",
            esc(r.actuator.name()),
            r.speed_m_per_s,
            r.contact_distance_m,
            r.window_s,
            r.peak_force_n,
            r.time_of_peak_s * 1e3,
            r.first_contact_peak_force_n,
            r.max_body_deflection_m * 1e3,
            if r.contact_lost { "yes" } else { "no" },
            r.final_force_n,
            num(r.air_stiffness_n_per_m, 1),
            esc(r.detector.as_deref().unwrap_or("none")),
            num(r.detection_time_s.map(|t| t * 1e3), 1),
            verdict(r.verdict.as_str()),
            esc(&r.note)
        );
    }
    o.push_str("</tbody></table>");
    figure(&mut o, report, svgs, "fig-impact");
    o.push_str("</section>\n");
    if let Some(m) = &report.robustness {
        monte_carlo_section(&mut o, m);
    }

    // 3. Sweep.
    let s = &report.sweep;
    let _ = write!(
        o,
        "<section id=\"sweep\"><h2>3. Design-space sweep</h2><p>{} points: speeds {} m/s, contact distances {} m, payloads {} kg. Every point is in <code>results.csv</code>.</p>",
        s.points,
        list(&s.speeds_m_per_s),
        list(&s.contact_distances_m),
        list(&s.payloads_kg)
    );
    o.push_str("<table id=\"sweep-table\"><thead><tr><th>actuator</th><th>body region</th><th>points</th><th>PASS</th><th>FAIL</th><th>NOT-PERMISSIBLE</th><th>INCONCLUSIVE</th><th>ERROR</th><th>max peak [N]</th><th>min margin [N]</th></tr></thead><tbody>");
    for g in &s.groups {
        let _ = write!(
            o,
            "<tr><td>{}</td><td>{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td></tr>",
            esc(g.actuator.name()),
            esc(g.body_region.as_str()),
            g.points,
            g.pass,
            g.fail,
            g.not_permissible,
            g.inconclusive,
            g.error,
            num(g.max_peak_force_n, 2),
            num(g.min_margin_n, 2)
        );
    }
    o.push_str("</tbody></table>");
    figure(&mut o, report, svgs, "fig-heatmap");
    figure(&mut o, report, svgs, "fig-speed");
    figure(&mut o, report, svgs, "fig-grid-speed");
    o.push_str("</section>\n");

    if !report.tracking.is_empty() {
        o.push_str("<section id=\"tracking\"><h2>4. Closed-loop tracking</h2><table><thead><tr><th>trajectory</th><th>actuator</th><th>RMSE [deg]</th><th>MaxAE [deg]</th><th>steady-state error [deg]</th></tr></thead><tbody>");
        for t in &report.tracking {
            let _ = write!(
                o,
                "<tr><td>{}</td><td>{}</td><td class=\"n\">{:.4}</td><td class=\"n\">{:.4}</td><td class=\"n\">{}</td></tr>",
                esc(&t.trajectory),
                esc(&t.actuator),
                t.rmse_deg,
                t.max_abs_error_deg,
                num(t.steady_state_error_deg, 4)
            );
        }
        o.push_str("</tbody></table>");
        for f in report
            .figures
            .iter()
            .filter(|f| f.id.starts_with("fig-track"))
        {
            let id = f.id.clone();
            figure(&mut o, report, svgs, &id);
        }
        o.push_str("</section>\n");
    }

    if let Some(t) = &report.trajectory {
        let _ = write!(
            o,
            "<section id=\"trajectory\"><h2>5. Trajectory check of the robot in the cell</h2><p>Robot <code>{}</code> (<code>{}</code>, SHA-256 {}), motion {}{}: {} samples, {} contacts, {} rows; reach horizon {:.3} to {:.3} s. Verdict {}; smallest speed scale {}. {}</p><p>Every row is in <code>trajectory_results.csv</code>.</p>",
            esc(&t.robot),
            esc(&t.urdf),
            esc(&t.urdf_sha256),
            esc(&t.trajectory),
            t.trajectory_sha256.as_deref().map_or(String::new(), |h| format!(" (SHA-256 {})", esc(h))),
            t.samples,
            t.contacts,
            t.rows,
            t.reach_horizon_s[0],
            t.reach_horizon_s[1],
            verdict(t.verdict.as_str()),
            num(t.speed_scale, 3),
            esc(&t.note)
        );
        if !t.collision_from_visual.is_empty() {
            let _ = write!(
                o,
                "<p>Collision geometry from the visual elements (<code>[robot] collision_from_visual</code>; meshes as their convex hulls) for the links without a collision element: {}.</p>",
                esc(&t.collision_from_visual.join(", "))
            );
        }
        for (title, id, groups) in [
            ("segment", "trajectory-segments", &t.segments),
            ("region", "trajectory-regions", &t.regions),
        ] {
            let _ = write!(o, "<table id=\"{id}\"><thead><tr><th>{title}</th><th>rows</th><th>verdict</th><th>speed scale</th><th>worst at [s]</th><th>link</th><th>region</th><th>peak force [N]</th><th>limit [N]</th><th>note</th></tr></thead><tbody>");
            for g in groups.iter() {
                let _ = write!(
                    o,
                    "<tr><td>{}</td><td class=\"n\">{}</td><td>{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td>{}</td><td>{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"small\">{}</td></tr>",
                    esc(&g.name),
                    g.rows,
                    g.verdict.map_or("no contact reachable".to_string(), |v| verdict(v.as_str())),
                    num(g.speed_scale, 3),
                    num(g.worst_time_s, 2),
                    esc(g.worst_link.as_deref().unwrap_or("")),
                    esc(g.worst_region.as_deref().unwrap_or("")),
                    num(g.worst_peak_force_n, 1),
                    num(g.worst_limit_n, 0),
                    esc(g.worst_note.as_deref().unwrap_or(""))
                );
            }
            o.push_str("</tbody></table>");
        }
        figure(&mut o, report, svgs, "fig-trajectory-scale");
        figure(&mut o, report, svgs, "fig-trajectory-cell");
        figure(&mut o, report, svgs, "fig-trajectory-cell-3d");
        o.push_str("<p class=\"small\">Free regions: ISO/TS 15066 Annex A two-body model with the cover in series, against the transient limit. Constrained regions: the lumped impact model with the scenario's actuator on the driving joint, judged as a sweep point; the speed scale is the largest permissible speed (every speed from the search start up passes) over the approach speed.</p></section>\n");
    }
    o.push_str("<section id=\"assumptions\"><h2>Assumptions and limitations</h2><ul>");
    for a in &report.assumptions {
        let _ = write!(o, "<li>{}</li>", esc(a));
    }
    o.push_str("</ul></section>\n");

    let v = &report.validation;
    let _ = write!(
        o,
        "<section id=\"validation\"><h2>Validation (<code>hpea validate</code>)</h2><p>{} gated cases within tolerance, {} outside, {} reported beside the paper only.</p><table id=\"validation-table\"><thead><tr><th>case</th><th>status</th><th>value</th><th>reference</th><th>tolerance</th><th>unit</th><th>detail</th></tr></thead><tbody>",
        v.passed, v.failed, v.reported
    );
    for c in &v.cases {
        let status = if c.status == "INFO" {
            "<span class=\"small\">reported</span>".to_string()
        } else {
            verdict(&c.status)
        };
        let _ = write!(
            o,
            "<tr><td>{}</td><td>{status}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td>{}</td><td>{}</td><td class=\"small\">{}</td></tr>",
            esc(&c.id),
            num(c.value, 6),
            num(c.reference, 6),
            esc(&c.tolerance),
            esc(&c.unit),
            esc(&c.detail)
        );
    }
    o.push_str("</tbody></table></section>\n");
    let _ = write!(o, "<script>{SCRIPT}</script>\n</body></html>\n");
    o
}

/// `p95` for 95, `p99.5` for 99.5.
fn p_name(p: f64) -> String {
    format!("p{}", hpea_fmt::short(p))
}

/// The verdict at the percentile in the summary, beside the nominal verdicts.
fn percentile_summary(o: &mut String, m: &RobustnessPart) {
    let _ = write!(
        o,
        "<p id=\"percentile-verdict\" data-verdict=\"{}\">Impact verdict at {} of {} samples, seed {} (Monte Carlo over the machine's spread, full HPEA model): {}.",
        esc(m.verdict.as_str()),
        p_name(m.percentile),
        m.samples,
        m.seed,
        verdict(m.verdict.as_str())
    );
    for a in &m.actuators {
        let _ = write!(
            o,
            " {}: {} at {} N; nominal {} at {} N.",
            esc(a.actuator.name()),
            verdict(a.verdict.as_str()),
            num(a.peak_force_n, 2),
            verdict(a.nominal.verdict.as_str()),
            num(a.nominal.peak_force_n, 2)
        );
    }
    o.push_str(" The operating-point verdict is the worst of these and the nominal rows above; see section 2b.</p>");
}

/// The Monte Carlo: per actuator the verdict at the percentile beside the nominal run, and
/// every sample with its stop (detector, detection time, category, venting time).
fn monte_carlo_section(o: &mut String, m: &RobustnessPart) {
    let pn = p_name(m.percentile);
    let _ = write!(
        o,
        "<section id=\"monte-carlo\"><h2>2b. The machine's spread: impact verdict at {pn}</h2><p>{} samples per actuator from seed {} (sample i draws from ChaCha8 stream i: the same draws as <code>hpea robustness --seed {}</code>, whatever the thread count), tracking {} and then the full-model impact at the scenario's speed. Spread: {}.</p><p class=\"small\">Rule: {}.{}</p>",
        m.samples,
        m.seed,
        m.seed,
        esc(&m.trajectory),
        esc(&m.spread),
        esc(&m.rule),
        if m.note.is_empty() { String::new() } else { format!(" Note: {}.", esc(&m.note)) }
    );
    let _ = write!(
        o,
        "<table id=\"percentile-table\"><thead><tr><th>actuator</th><th>run</th><th>peak force [N]</th><th>verdict</th><th>stop detector</th><th>detected at [ms]</th><th>stop category</th><th>vent time [s]</th><th>note</th></tr></thead><tbody>"
    );
    for a in &m.actuators {
        let n = &a.nominal;
        let _ = write!(
            o,
            "<tr data-actuator=\"{0}\" data-run=\"{1}\"><td>{0}</td><td>{1} (rank {2} of {3}: sample {4})</td><td class=\"n\">{5}</td><td>{6}</td><td colspan=\"4\"></td><td class=\"small\">{7}</td></tr>",
            esc(a.actuator.name()),
            pn,
            a.rank,
            m.samples,
            a.sample_at_rank,
            num(a.peak_force_n, 2),
            verdict(a.verdict.as_str()),
            esc(&a.note)
        );
        let _ = write!(
            o,
            "<tr data-actuator=\"{0}\" data-run=\"nominal\"><td>{0}</td><td>nominal</td><td class=\"n\">{1}</td><td>{2}</td>{3}<td class=\"small\">{4}</td></tr>",
            esc(a.actuator.name()),
            num(n.peak_force_n, 2),
            verdict(n.verdict.as_str()),
            stop_cells(n),
            esc(n.error.as_deref().unwrap_or(if n.settled { "" } else { "not settled" }))
        );
    }
    o.push_str("</tbody></table><table id=\"sample-table\"><thead><tr><th>actuator</th><th>sample</th><th>tracking RMSE [deg]</th><th>peak force [N]</th><th>settled</th><th>verdict</th><th>stop detector</th><th>detected at [ms]</th><th>stop category</th><th>vent time [s]</th><th>error</th></tr></thead><tbody>");
    for a in &m.actuators {
        for r in &a.sample_runs {
            let _ = write!(
                o,
                "<tr><td>{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td>{}</td><td>{}</td>{}<td class=\"small\">{}</td></tr>",
                esc(a.actuator.name()),
                r.index,
                num(r.tracking_rmse_deg, 4),
                num(r.peak_force_n, 2),
                if r.settled { "yes" } else { "no" },
                verdict(r.verdict.as_str()),
                stop_cells(r),
                esc(r.error.as_deref().unwrap_or(""))
            );
        }
    }
    o.push_str("</tbody></table></section>\n");
}

/// Detector, detection time, stop category and venting time of a run, as table cells.
fn stop_cells(r: &MonteCarloRun) -> String {
    format!(
        "<td>{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td>",
        esc(r.detector.as_deref().unwrap_or("none")),
        num(r.detection_time_s.map(|t| t * 1e3), 1),
        r.stop_category
            .map_or_else(|| "&ndash;".to_string(), |c| c.to_string()),
        num(r.vent_time_s, 3)
    )
}

/// Axis values as entered: rounded to their meaningful digits ([`hpea_fmt::rounded`]), so a
/// computed `0.30000000000000004` reads `0.3`.
fn list(v: &[f64]) -> String {
    v.iter()
        .map(|&x| hpea_fmt::rounded(x))
        .collect::<Vec<_>>()
        .join(", ")
}

fn figure(o: &mut String, report: &Report, svgs: &[String], id: &str) {
    if let Some((i, f)) = report.figures.iter().enumerate().find(|(_, f)| f.id == id) {
        let svg = svgs.get(i).map_or("", |s| s.as_str());
        let _ = write!(
            o,
            "<figure id=\"{}\">{}<figcaption><strong>{}.</strong> {} (<code>{}</code>)</figcaption></figure>",
            esc(&f.id),
            svg,
            esc(&f.title),
            esc(&f.caption),
            esc(&f.file)
        );
    }
}

#[cfg(test)]
mod tests {
    use super::{esc, list};

    /// Markup and control characters of a user's name reach the page as text: no tag, no
    /// raw ESC or NUL (which `cat index.html` would send to the terminal).
    #[test]
    fn markup_and_control_characters_are_escaped() {
        let e = esc("<script>alert(\"x\")</script>\u{1b}[31m\0&\u{9b}ok\n");
        assert_eq!(
            e,
            "&lt;script&gt;alert(&quot;x&quot;)&lt;/script&gt;\\u001b[31m\\u0000&amp;\\u009bok\n"
        );
        assert!(!e.chars().any(|c| c.is_control() && c != '\n'), "{e:?}");
    }

    #[test]
    fn axis_values_are_printed_as_entered() {
        let computed = [0.1 + 0.2, 0.1 * 7.0, 0.3 + 0.6, 1e-3, 2.5, 1.0 / 3.0];
        assert_eq!(list(&computed), "0.3, 0.7, 0.9, 0.001, 2.5, 0.333333333333");
        assert_eq!(list(&[0.1, 0.2]), "0.1, 0.2");
    }
}

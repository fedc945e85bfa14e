//! The report as a reader gets it: written files, the JSON against its schema, the HTML
//! rendered in headless Chromium (verdict table against report.json, every figure drawn),
//! nothing loaded from the network, and a failing scenario saying FAIL.
//!
//! The browser test needs Debian's `chromium`; `.ci/run` installs it and sets
//! `HPEA_REQUIRE_BROWSER=1`, which turns a missing browser into a failure. Without that
//! variable (a developer machine without Chromium) the browser part is skipped with a
//! message; everything else still runs.

use std::path::{Path, PathBuf};
use std::process::Command;

use hpea_iso15066::Outcome;
use hpea_scenario::Scenario;

/// A directory `name` (not yet created) inside a fresh temporary directory, which is removed
/// when the returned guard drops.
fn out_dir(name: &str) -> (tempfile::TempDir, PathBuf) {
    let tmp = tempfile::tempdir().expect("temporary directory");
    let d = tmp.path().join(name);
    (tmp, d)
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn write(scenario: &Scenario, name: &str) -> (tempfile::TempDir, PathBuf, hpea_report::Report) {
    let (tmp, dir) = out_dir(name);
    let w = hpea_report::write_report(scenario, &dir, &|_| {}).expect("report");
    (tmp, dir, w.report)
}

fn failing_scenario() -> Scenario {
    // At 1 m/s the electric arm hits the clamped head far above 130 N.
    Scenario::from_toml_str(
        "[scenario]\nname = \"too-fast\"\nactuators = [\"electric\"]\n[simulation]\nspeed_m_per_s = 1.0\n[sweep]\nspeeds_m_per_s = [0.5, 1.0]\ncontact_distances_m = [0.7]\n",
        "<test>",
    )
    .unwrap()
}

/// Runs headless Chromium on `index.html` and returns the DOM after load (scripts run).
fn rendered_dom(index: &Path) -> Option<String> {
    let chromium = hpea_report::find_chromium();
    let Some(chromium) = chromium else {
        assert!(
            std::env::var_os("HPEA_REQUIRE_BROWSER").is_none(),
            "HPEA_REQUIRE_BROWSER is set but no Chromium is on the PATH"
        );
        eprintln!("SKIPPED browser check: no Chromium on the PATH (install Debian's chromium)");
        return None;
    };
    let (_profile_tmp, profile) = out_dir("chromium-profile");
    let out = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            "--virtual-time-budget=5000",
            "--dump-dom",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!(
            "file://{}",
            index.canonicalize().unwrap().display()
        ))
        .output()
        .expect("run chromium");
    let _ = std::fs::remove_dir_all(&profile);
    assert!(
        out.status.success(),
        "chromium failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    Some(String::from_utf8(out.stdout).unwrap())
}

fn attr(dom: &str, name: &str) -> Option<String> {
    let key = format!("{name}=\"");
    let i = dom.find(&key)? + key.len();
    Some(dom[i..].split('"').next()?.to_string())
}

#[test]
fn report_files_are_written_and_the_json_matches_its_schema() {
    let (_tmp, dir, report) = write(&Scenario::paper(), "paper");
    for f in [
        "index.html",
        "report.json",
        "report.schema.json",
        "summary.csv",
        "impacts.csv",
        "validation.csv",
        "results.csv",
        "impact.svg",
        "peak_force.svg",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    let schema = json(&dir.join("report.schema.json"));
    let instance = json(&dir.join("report.json"));
    let validator = jsonschema::validator_for(&schema).expect("a valid JSON Schema");
    let errors: Vec<String> = validator
        .iter_errors(&instance)
        .map(|e| e.to_string())
        .collect();
    assert!(
        errors.is_empty(),
        "report.json does not match its schema: {errors:?}"
    );
    // The schema can fail: a report without its verdict does not validate.
    let mut broken = instance.clone();
    broken.as_object_mut().unwrap().remove("overall_verdict");
    assert!(!validator.is_valid(&broken));
    // The JSON is the report.
    let back: hpea_report::Report = serde_json::from_value(instance).unwrap();
    assert_eq!(back, report);
    assert_eq!(report.header.parameter_hash_sha256.len(), 64);
    let builtin = hpea_iso15066::LimitSet::iso_ts_15066_2016();
    assert_eq!(report.header.limits.name, "iso-ts-15066-2016");
    assert_eq!(report.header.limits.sha256, builtin.sha256());
    assert_eq!(report.header.limits.source, builtin.source());
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    assert!(html.contains(builtin.sha256()) && html.contains("Limit set"));
    assert!(
        report.validation.failed == 0,
        "validation failures in the report"
    );
    assert_eq!(report.summary.len(), 3);
    // The Annex A speed (the region's spring alone) and the two-body speed with the cover
    // are separate fields and columns, each named for what it is; nothing says "closed form".
    for row in &report.summary {
        let (a, c) = (
            row.annex_a_max_speed_m_per_s.expect("Annex A speed"),
            row.two_body_with_cover_max_speed_m_per_s
                .expect("two-body speed"),
        );
        assert!(a > 0.0 && a < c, "{row:?}");
    }
    let j = json(&dir.join("report.json"));
    assert!(j["summary"][0]["annex_a_max_speed_m_per_s"].is_number());
    assert!(j["summary"][0]
        .get("closed_form_max_speed_m_per_s")
        .is_none());
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    assert!(html.contains("ISO/TS 15066 Annex A speed [m/s]"));
    assert!(html.contains("two-body speed with cover [m/s]"));
    assert!(!html.contains("Annex A closed form"), "a stale label");
}

#[test]
fn html_loads_nothing_from_the_network() {
    let (_tmp, dir, _) = write(&Scenario::paper(), "offline");
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    for needle in [
        "src=\"http",
        "href=\"http",
        "src='http",
        "url(http",
        "<link",
        "<script src",
        "<img src=\"http",
        "@import",
    ] {
        assert!(!html.contains(needle), "index.html references `{needle}`");
    }
    assert!(html.contains("<svg"), "figures are inline SVG");
    assert!(
        html.contains("@media print") && html.contains("size: A4"),
        "print style sheet"
    );
}

#[test]
fn rendered_report_agrees_with_report_json_and_draws_every_figure() {
    let (_tmp, dir, report) = write(&Scenario::paper(), "browser");
    let Some(dom) = rendered_dom(&dir.join("index.html")) else {
        return;
    };
    assert!(
        dom.contains("id=\"verdict-table\""),
        "verdict table present"
    );
    let total: usize = attr(&dom, "data-figures-total")
        .expect("script ran")
        .parse()
        .unwrap();
    let rendered: usize = attr(&dom, "data-figures-rendered")
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(total, report.figures.len(), "one inline SVG per figure");
    assert_eq!(rendered, total, "every figure rendered with a size");
    assert_eq!(
        attr(&dom, "data-overall-verdict").unwrap(),
        report.overall_verdict
    );
    for row in &report.summary {
        let key = format!(
            "data-actuator=\"{}\" data-body-region=\"{}\" data-verdict=\"{}\"",
            row.actuator, row.body_region, row.verdict
        );
        assert!(dom.contains(&key), "rendered table lacks {key}");
    }
}

#[test]
fn a_failing_scenario_says_fail_in_red_and_in_words() {
    let (_tmp, dir, report) = write(&failing_scenario(), "fail");
    assert_eq!(report.overall_verdict, "FAIL");
    assert!(report.summary.iter().any(|r| r.verdict == Outcome::Fail));
    let j = json(&dir.join("report.json"));
    assert_eq!(j["overall_verdict"], "FAIL");
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    assert!(html.contains("Overall verdict: <span class=\"verdict fail\">FAIL</span>"));
    assert!(
        html.contains(".verdict.fail { color: #fff; background: #c0161b; }"),
        "FAIL is red"
    );
    if let Some(dom) = rendered_dom(&dir.join("index.html")) {
        assert_eq!(attr(&dom, "data-overall-verdict").unwrap(), "FAIL");
    }
}

#[test]
fn without_a_contact_surface_the_report_says_force_only_and_with_one_uses_the_pressure_model() {
    let base = "[scenario]\nname = \"p\"\nactuators = [\"electric\"]\n[sweep]\nspeeds_m_per_s = [0.25]\ncontact_distances_m = [0.7]\n";
    let s = Scenario::from_toml_str(base, "<test>").unwrap();
    let (_tmp, dir, r) = write(&s, "force-only");
    assert_eq!(r.overall_verdict, "PASS");
    assert_eq!(
        r.verdict_scope,
        "force only; pressure not assessed: no contact surface given"
    );
    assert!(r
        .summary
        .iter()
        .all(|row| row.peak_pressure_pa.is_none() && row.pressure_verdict.is_none()));
    assert!(r.assumptions.iter().any(|a| a.starts_with("Force only")));
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    assert!(
        html.contains("force only; pressure not assessed"),
        "no scope in the HTML"
    );
    let _ = std::fs::remove_dir_all(&dir);

    // A 0.5 mm edge: the same force passes, the pressure (the sweep's model) fails.
    let edge =
        format!("{base}[contact_surface]\nshape = \"edge\"\nradius_m = 0.0005\nlength_m = 0.01\n");
    let s = Scenario::from_toml_str(&edge, "<test>").unwrap();
    let (_tmp, dir, r) = write(&s, "edge");
    assert_eq!(r.verdict_scope, "force and pressure");
    assert_eq!(r.overall_verdict, "FAIL");
    let row = &r.summary[0];
    assert!(row.force_margin_n.unwrap() > 0.0, "{row:?}");
    assert_eq!(row.pressure_verdict, Some(Outcome::Fail));
    let spec = hpea_report::compute::validated_sweep_spec(&s).unwrap();
    let point = hpea_sweep::evaluate(&spec, &spec.point(0), &hpea_impact::Lumped::default());
    assert_eq!(point.peak_pressure_pa, row.peak_pressure_pa);
    assert!(r
        .impacts
        .iter()
        .all(|i| i.pressure_verdict == Some(Outcome::Fail)));
    assert!(r.assumptions.iter().any(|a| a.contains("Hertz")));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The shipped paper scene with its head moved so that the arm meets it at a lever arm of
/// about 0.45 m (not the scenario's 0.7 m contact distance), and a second, free body (a
/// hand) further out: the report must check the scene's two contacts, as `hpea sweep` does.
fn scene_scenario() -> Scenario {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-single-link-scene.toml"),
    )
    .unwrap();
    let text = text.replace(
        "position_m = [-0.14, 0.7, 0.0]",
        "position_m = [-0.16, 0.45, 0.0]",
    );
    assert!(
        text.contains("0.45, 0.0]"),
        "the shipped scene changed: adapt this test"
    );
    let text = text.replace(
        "actuators = [\"electric\", \"pneumatic\", \"hybrid\"]",
        "actuators = [\"electric\"]",
    ) + "\n[[scene.bodies]]\nname = \"hand\"\nregion = \"hand-and-fingers\"\nshape = \"sphere\"\nradius_m = 0.05\nposition_m = [-0.12, 0.6, 0.0]\nconstrained = false\n";
    Scenario::from_toml_str(&text, "<scene test>").unwrap()
}

#[test]
fn a_scene_scenario_reports_the_scenes_contacts_not_a_grid_of_distances() {
    let s = scene_scenario();
    let scene = hpea_scenario::run::scene_contacts(&s).unwrap();
    assert_eq!(scene.contact_points.len(), 2, "{:?}", scene.contact_points);
    // The sweep: the scene's contacts (lever arm, region, constrained, cover) at every speed
    // of [sweep], with the scene arm's driven inertia; not regions x 0.3..0.9 m.
    let spec = hpea_report::compute::validated_sweep_spec(&s).unwrap();
    assert_eq!(spec.contact_points, scene.contact_points);
    assert_eq!(spec.base.link.inertia_kg_m2, scene.driven_inertia_kg_m2);
    assert_eq!(spec.speeds_m_per_s, s.sweep.speeds_m_per_s.clone().unwrap());
    // The summary: one row per contact, named, at its own lever arm and constraint.
    let rows = hpea_report::compute::summary(&s, &|_| {}).unwrap();
    assert_eq!(rows.len(), 2);
    for (r, c) in rows.iter().zip(&scene.contact_points) {
        assert_eq!(r.contact.as_deref(), Some(c.label.as_str()));
        assert_eq!(r.body_region, c.body_region);
        assert_eq!(r.contact_distance_m, c.contact_distance_m);
        assert_eq!(r.contact_type, c.contact_type());
        assert!((r.contact_distance_m - 0.7).abs() > 0.05, "{r:?}");
    }
    // Each row's verdict is what the sweep engine gives for that contact alone.
    for (r, c) in rows.iter().zip(&scene.contact_points) {
        let one = hpea_sweep::SweepSpec {
            contact_points: vec![c.clone()],
            speeds_m_per_s: vec![s.params.simulation.speed_m_per_s],
            payloads_kg: vec![s.params.payload.mass_kg],
            ..spec.clone()
        };
        let row = hpea_sweep::evaluate(&one, &one.point(0), &hpea_impact::Lumped::default());
        assert_eq!(r.verdict, row.verdict);
        assert_eq!(r.peak_force_n, row.peak_force_n);
    }
}

#[test]
fn without_a_scene_the_summary_rows_name_no_scene_body() {
    let rows = hpea_report::compute::summary(&failing_scenario(), &|_| {}).unwrap();
    assert!(rows.iter().all(|r| r.contact.is_none()));
    let spec = hpea_report::compute::validated_sweep_spec(&failing_scenario()).unwrap();
    assert_eq!(spec.contact_points.len(), 1);
    assert_eq!(spec.contact_points[0].contact_distance_m, 0.7);
}

/// The largest-permissible-speed figure searches at most `MAX_SPEED_PLOT_DISTANCES` of the
/// sweep's contact distances (each a full search), evenly spread with both ends, and its
/// caption says how many of how many; the sweep's rows keep every distance. The simulator
/// records the distances it is asked for (and runs every impact at 1 m/s, which fails at
/// once, so that each search ends after its first scan chunk).
#[test]
fn the_max_speed_figure_searches_at_most_the_capped_distances_and_says_so() {
    use hpea_impact::{
        simulate, Actuator, ImpactParams, ImpactResult, RunOptions, SimulationError,
    };
    use std::collections::BTreeSet;
    use std::sync::Mutex;

    let cap = hpea_report::plots::MAX_SPEED_PLOT_DISTANCES;
    let n = cap + 4;
    let dists: Vec<f64> = (0..n).map(|i| 0.3 + 0.025 * i as f64).collect();
    let spec = hpea_sweep::SweepSpec {
        base: ImpactParams::paper(),
        actuators: vec![Actuator::Electric],
        contact_points: dists
            .iter()
            .map(|&d| hpea_sweep::ContactPoint {
                label: format!("d={d}"),
                contact_distance_m: d,
                body_region: hpea_iso15066::BodyRegion::SkullAndForehead,
                constrained: true,
                surface: hpea_sweep::ContactSurface::NotGiven,
                cover_stiffness_n_per_m: None,
                cover_thickness_m: None,
            })
            .collect(),
        payloads_kg: vec![0.0],
        speeds_m_per_s: vec![0.1],
        pressure_measure: Default::default(),
        limits: hpea_iso15066::LimitSet::default_shared(),
    };
    let lumped = hpea_impact::Lumped::default();
    let rows =
        hpea_sweep::evaluate_points(&spec, &lumped, hpea_sweep::Shard::ALL, Some(1)).unwrap();
    let (_tmp, dir) = out_dir("many");
    std::fs::create_dir_all(&dir).unwrap();
    let mut w = csv::Writer::from_path(dir.join("results.csv")).unwrap();
    for r in &rows {
        w.serialize(r).unwrap();
    }
    w.flush().unwrap();
    assert_eq!(rows.len(), n, "every distance is a sweep row");

    let asked = Mutex::new(BTreeSet::new());
    let sim = |p: &ImpactParams, a: Actuator| -> Result<ImpactResult, SimulationError> {
        asked
            .lock()
            .unwrap()
            .insert(p.simulation.contact_distance_m.to_bits());
        let mut fast = p.clone();
        fast.simulation.speed_m_per_s = 1.0;
        Ok(simulate(&fast, a, RunOptions::default())?)
    };
    let figs = hpea_report::plots::sweep_plots(&spec, &dir, &sim).unwrap();
    let searched: Vec<f64> = asked
        .into_inner()
        .unwrap()
        .into_iter()
        .map(f64::from_bits)
        .collect();
    assert_eq!(
        searched,
        hpea_report::plots::max_speed_plot_distances(&dists),
        "the searches run at the picked distances only"
    );
    assert_eq!(searched.len(), cap);
    assert_eq!((searched[0], searched[cap - 1]), (dists[0], dists[n - 1]));
    let fig = figs
        .iter()
        .find(|f| f.id == "fig-speed")
        .expect("the largest-permissible-speed figure");
    let said = format!("at {cap} of the sweep's {n} contact distances");
    assert!(fig.caption.contains(&said), "{}", fig.caption);
}

//! Python bindings of hpea-safety: the extension module `hpea._hpea`, wrapped by the Python
//! package `hpea` (`python/hpea`). Every function is a library call of the workspace, the
//! same one the `hpea` command line makes:
//!
//! - `impact`: [`hpea_scenario::run::run_impacts`], shaped by
//!   [`hpea_scenario::run::impact_json`] (the objects of `hpea impact --format json`);
//! - `sweep`: [`hpea_scenario::run::scenario_sweep_spec`] (the grid rule of `hpea sweep`,
//!   with a `[scene]`'s contact points), [`hpea_scenario::run::sweep_simulator`] (the lumped
//!   or the full model) and [`hpea_sweep::evaluate_into`], in memory, as the columns of
//!   `results.csv`;
//! - `_sweep_shard` and `_merge_shards` (for `hpea.distributed`): one shard's
//!   [`hpea_sweep::run_sweep`] output and [`hpea_sweep::merge`] of all of them, with the
//!   sweep crate's merge rules;
//! - `max_speed`: [`hpea_scenario::run::max_speed_spec`] (the point of `hpea max-speed`) and
//!   [`hpea_sweep::max_speed`]; `validate`: [`hpea_validation::run_all`];
//!   `report`: [`hpea_report::write_report`];
//! - `check_trajectory`: [`hpea_report::trajectory::run`] (the check of `hpea
//!   check-trajectory`), its `results.csv` columns
//!   ([`hpea_report::trajectory::results_columns`]) and its `summary.json`
//!   ([`hpea_report::trajectory::summary_json`]).
//!
//! Long calls release the GIL (`Python::allow_threads`) and run on rayon; a sweep checks
//! for Ctrl-C (`Python::check_signals`) after every chunk of [`hpea_sweep::CHUNK`] points,
//! `validate` after every case and `report` before every section
//! ([`hpea_report::write_report_cancellable`]). Every number argument goes through one
//! conversion (`Real`, `Whole`) that refuses a bool with a `TypeError`.
//! Bad input raises `ValueError` with the command line's message (field, value, allowed
//! range); a run that went non-finite raises `hpea.SimulationError`.

#![warn(missing_docs)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use hpea_impact::{Actuator, ImpactParams, Trace};
use hpea_iso15066::BodyRegion;
use hpea_scenario::run::{
    impact_json, max_speed_spec, run_impacts, scenario_sweep_spec, sweep_run, sweep_simulator,
    ImpactModel, ImpactRunOptions, RunError, SweepAxes,
};
use hpea_scenario::Scenario;
use hpea_sweep::{PointResult, Shard, Sink, SpeedSearch, SweepError, SweepRun};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::{PyKeyboardInterrupt, PyOSError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyList, PyTuple};

pyo3::create_exception!(
    hpea,
    SimulationError,
    PyRuntimeError,
    "A simulation went non-finite (NaN or infinite state): no result, never a PASS."
);

/// Refuses a bool where a number is asked for: Python's `True` is the int 1 (and numpy's
/// bools convert to 1.0), so `hpea.impact(speed_m_per_s=True)` ran at 1 m/s (issue 24,
/// item 13). A `TypeError`; as an argument, PyO3 prefixes it with the argument's name.
fn refuse_bool(ob: &Bound<'_, PyAny>) -> PyResult<()> {
    let numpy_bool = ob
        .get_type()
        .name()
        .is_ok_and(|n| matches!(n.to_string().as_str(), "bool" | "bool_"));
    if ob.is_instance_of::<PyBool>() || numpy_bool {
        return Err(PyTypeError::new_err(format!(
            "{} is a bool (allowed: a number, int or float)",
            ob.repr().map_or_else(|_| "?".into(), |r| r.to_string())
        )));
    }
    Ok(())
}

/// A real-number argument (an int, a float or anything with `__float__`, such as a numpy
/// scalar) that is not a bool ([`refuse_bool`]): the one conversion of every float
/// argument and list element of this module.
#[derive(Debug, Clone, Copy)]
struct Real(f64);

impl<'py> FromPyObject<'py> for Real {
    fn extract_bound(ob: &Bound<'py, PyAny>) -> PyResult<Self> {
        refuse_bool(ob)?;
        ob.extract().map(Real)
    }
}

/// A whole-number argument (a thread count, a shard number) that is not a bool.
#[derive(Debug, Clone, Copy)]
struct Whole<T>(T);

impl<'py, T: FromPyObject<'py>> FromPyObject<'py> for Whole<T> {
    fn extract_bound(ob: &Bound<'py, PyAny>) -> PyResult<Self> {
        refuse_bool(ob)?;
        ob.extract().map(Whole)
    }
}

fn reals(v: Vec<Real>) -> Vec<f64> {
    v.into_iter().map(|Real(x)| x).collect()
}

/// Bad input: `ValueError` with the message the command line prints after `error: `.
fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn run_error(e: RunError) -> PyErr {
    if e.is_non_finite() {
        SimulationError::new_err(e.to_string())
    } else {
        value_error(e)
    }
}

fn sweep_error(e: SweepError) -> PyErr {
    match e {
        SweepError::Io { .. } => PyOSError::new_err(e.to_string()),
        SweepError::Cancelled => PyKeyboardInterrupt::new_err(e.to_string()),
        other => value_error(other),
    }
}

/// Deep-merges `over` into `base` (tables key by key, anything else replaced).
fn merge_toml(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge_toml(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

fn to_table(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<toml::Table> {
    pythonize::depythonize::<toml::Table>(obj)
        .map_err(|e| value_error(format!("{what}: not a scenario's structure ({e})")))
}

/// The scenario of a call: `None` (the paper's), a path (`str` or `os.PathLike`) or a
/// `dict` with the scenario file's structure, with `overrides` (sections of the file)
/// merged in. A dict goes through the same TOML parser and validation as a file: unknown
/// fields are rejected with the field's name.
fn load_scenario(
    scenario: Option<&Bound<'_, PyAny>>,
    overrides: Option<&Bound<'_, PyDict>>,
) -> PyResult<Scenario> {
    let over = match overrides {
        Some(d) if !d.is_empty() => Some(to_table(d.as_any(), "overrides")?),
        _ => None,
    };
    let parse = |table: toml::Table, origin: &str, base_dir: &Path| {
        let text = toml::to_string(&table).map_err(|e| value_error(format!("{origin}: {e}")))?;
        Scenario::from_toml_str_in(&text, origin, base_dir).map_err(value_error)
    };
    match scenario {
        None => match over {
            None => Ok(Scenario::paper()),
            Some(o) => parse(o, "<overrides>", Path::new(".")),
        },
        Some(obj) if obj.is_instance_of::<PyDict>() => {
            let mut table = to_table(obj, "scenario")?;
            if let Some(o) = over {
                merge_toml(&mut table, o);
            }
            parse(table, "<dict>", Path::new("."))
        }
        Some(obj) => {
            let path: PathBuf = obj.extract().map_err(|_| {
                value_error(format!(
                    "scenario: {} (allowed: None, a path to a scenario file, or a dict)",
                    obj.repr().map_or_else(|_| "?".into(), |r| r.to_string())
                ))
            })?;
            // The file's own checks (size, kind, syntax) first, as on the command line.
            let loaded = Scenario::load(&path).map_err(value_error)?;
            let Some(o) = over else {
                return Ok(loaded);
            };
            let text = std::fs::read_to_string(&path).map_err(|e| {
                value_error(format!("cannot read scenario file {}: {e}", path.display()))
            })?;
            let mut table: toml::Table = toml::from_str(&text).map_err(value_error)?;
            merge_toml(&mut table, o);
            parse(
                table,
                &path.display().to_string(),
                path.parent().unwrap_or(Path::new(".")),
            )
        }
    }
}

fn parse_actuator(field: &str, text: &str) -> PyResult<Actuator> {
    text.parse::<Actuator>()
        .map_err(|e| value_error(format!("{field}: {e}")))
}

/// A serialisable value as `json.loads` of its JSON, the command line's output: the same
/// key order, and NaN as `None`, as serde_json writes it.
fn to_py<'py, T: serde::Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

fn trace_dict<'py>(py: Python<'py>, t: &Trace) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let columns: [(&str, &Vec<f64>); 9] = [
        ("time_s", &t.time_s),
        ("desired_position_m", &t.desired_position_m),
        ("arm_position_m", &t.arm_position_m),
        ("arm_velocity_m_per_s", &t.arm_velocity_m_per_s),
        ("piston_position_m", &t.piston_position_m),
        ("impact_force_n", &t.impact_force_n),
        ("actuator_force_n", &t.actuator_force_n),
        ("motor_force_n", &t.motor_force_n),
        ("friction_force_n", &t.friction_force_n),
    ];
    for (name, v) in columns {
        d.set_item(name, PyArray1::from_slice(py, v))?;
    }
    Ok(d)
}

/// One impact (or one per actuator), as `hpea impact --format json`.
#[pyfunction]
#[pyo3(signature = (actuator="electric", speed_m_per_s=None, contact_distance_m=None, scenario=None, model="lumped", trace=false, **overrides))]
#[allow(clippy::too_many_arguments)]
fn impact<'py>(
    py: Python<'py>,
    actuator: &str,
    speed_m_per_s: Option<Real>,
    contact_distance_m: Option<Real>,
    scenario: Option<&Bound<'py, PyAny>>,
    model: &str,
    trace: bool,
    overrides: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut scenario = load_scenario(scenario, overrides)?;
    let model: ImpactModel = model.parse().map_err(value_error)?;
    let actuators = match actuator {
        "all" => Actuator::ALL.to_vec(),
        a => vec![parse_actuator("actuator", a)?],
    };
    if let Some(Real(v)) = speed_m_per_s {
        scenario.params.simulation.speed_m_per_s = v;
    }
    if let Some(Real(v)) = contact_distance_m {
        scenario.params.simulation.contact_distance_m = v;
    }
    scenario.meta.actuators = actuators.clone();
    // As `hpea impact`: the paper's scenario also shows the fixed-window (Fig. 7) peaks, and
    // a window given (`simulation={"window_s": ...}`) adds that run.
    let window_given = overrides
        .and_then(|o| o.get_item("simulation").ok().flatten())
        .and_then(|s| s.downcast_into::<PyDict>().ok())
        .is_some_and(|s| s.contains("window_s").unwrap_or(false));
    let options = ImpactRunOptions {
        traces: trace,
        model,
        window: window_given || scenario.params == ImpactParams::paper(),
        window_traces: false,
    };
    let runs = py
        .allow_threads(|| run_impacts(&scenario, &actuators, options))
        .map_err(run_error)?;
    py.check_signals()?;
    let mut out = Vec::with_capacity(runs.len());
    for run in &runs {
        let d = to_py(py, &impact_json(&scenario, run))?;
        if trace {
            if let Some(t) = &run.result.trace {
                d.set_item("trace", trace_dict(py, t)?)?;
            }
        }
        out.push(d);
    }
    if actuator == "all" {
        Ok(PyList::new(py, out)?.into_any())
    } else {
        Ok(out.remove(0))
    }
}

/// Collects a sweep's rows and checks for Ctrl-C after every chunk.
#[derive(Default)]
struct Collect {
    rows: Vec<PointResult>,
    interrupt: Option<PyErr>,
}

impl Sink for Collect {
    fn add(&mut self, rows: &[PointResult]) -> Result<(), SweepError> {
        self.rows.extend_from_slice(rows);
        if let Err(e) = Python::with_gil(|py| py.check_signals()) {
            self.interrupt = Some(e);
            return Err(SweepError::Cancelled);
        }
        Ok(())
    }
}

fn shard_arg(shard: Option<&Bound<'_, PyAny>>) -> PyResult<Shard> {
    let Some(s) = shard else {
        return Ok(Shard::ALL);
    };
    let text = if s.is_instance_of::<PyTuple>() {
        let (Whole(k), Whole(n)) = s
            .extract::<(Whole<i64>, Whole<i64>)>()
            .map_err(|e| value_error(format!("shard: {}", e.value(s.py()))))?;
        format!("{k}/{n}")
    } else if let Ok(t) = s.extract::<String>() {
        t
    } else {
        s.repr()?.to_string()
    };
    Shard::parse("shard", &text).map_err(value_error)
}

fn f64_list(obj: Option<&Bound<'_, PyAny>>, field: &str) -> PyResult<Option<Vec<f64>>> {
    obj.map(|o| {
        if let Ok(Real(v)) = o.extract::<Real>() {
            return Ok(vec![v]);
        }
        o.extract::<Vec<Real>>().map(reals).map_err(|_| {
            value_error(format!(
                "{field}: {} (allowed: a number or a sequence of numbers, not bools)",
                o.repr().map_or_else(|_| "?".into(), |r| r.to_string())
            ))
        })
    })
    .transpose()
}

fn str_list(obj: Option<&Bound<'_, PyAny>>, field: &str) -> PyResult<Option<Vec<String>>> {
    obj.map(|o| {
        if let Ok(v) = o.extract::<String>() {
            return Ok(v.split(',').map(|s| s.trim().to_string()).collect());
        }
        o.extract::<Vec<String>>().map_err(|_| {
            value_error(format!(
                "{field}: {} (allowed: a string or a sequence of strings)",
                o.repr().map_or_else(|_| "?".into(), |r| r.to_string())
            ))
        })
    })
    .transpose()
}

/// The sweep spec of a call from its Python arguments (the axes of `hpea sweep`).
///
/// `axes`: actuators, speeds, contact distances, payloads, body regions.
fn spec_from_args(
    scenario: &Scenario,
    axes: [Option<&Bound<'_, PyAny>>; 5],
    constrained: Option<bool>,
) -> PyResult<hpea_sweep::SweepSpec> {
    let [actuators, speeds_m_per_s, contact_distances_m, payloads_kg, body_regions] = axes;
    let axes = SweepAxes {
        actuators: str_list(actuators, "actuators")?
            .map(|v| v.iter().map(|a| parse_actuator("actuators", a)).collect())
            .transpose()?,
        speeds_m_per_s: f64_list(speeds_m_per_s, "speeds_m_per_s")?,
        contact_distances_m: f64_list(contact_distances_m, "contact_distances_m")?,
        payloads_kg: f64_list(payloads_kg, "payloads_kg")?,
        body_regions: str_list(body_regions, "body_regions")?
            .map(|v| {
                v.iter()
                    .map(|r| {
                        r.parse::<BodyRegion>()
                            .map_err(|e| value_error(format!("body_regions: {e}")))
                    })
                    .collect()
            })
            .transpose()?,
        constrained,
        window_s: None,
    };
    // With a [scene] and no contact distances, the contact points are the scene's
    // (`hpea sweep`'s rule, one implementation).
    scenario_sweep_spec(scenario, &axes).map_err(run_error)
}

fn parse_model(model: &str) -> PyResult<ImpactModel> {
    model.parse().map_err(value_error)
}

/// The run of a sweep of `model` (the manifest's model and its parameters) with `shard` and
/// `threads`, checked.
fn run_of(
    scenario: &Scenario,
    model: ImpactModel,
    shard: Shard,
    threads: Option<usize>,
) -> PyResult<SweepRun> {
    let run = SweepRun {
        shard,
        threads,
        ..sweep_run(scenario, model)
    };
    run.validate().map_err(value_error)?;
    Ok(run)
}

fn np_array<'py, T: numpy::Element>(py: Python<'py>, v: Vec<T>) -> Bound<'py, PyAny> {
    PyArray1::from_vec(py, v).into_any()
}

/// Strings as a numpy object array.
fn np_strings<'py>(py: Python<'py>, v: Vec<&str>) -> PyResult<Bound<'py, PyAny>> {
    let np = py.import("numpy")?;
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", np.getattr("object_")?)?;
    np.call_method("array", (PyList::new(py, v)?,), Some(&kwargs))
}

/// The rows as the columns of `results.csv`, in its column order: numbers as `float64`
/// (`NaN` where the CSV cell is empty), `index` as `uint64`, `settled` as `bool`, text as
/// object arrays of `str` (`""` where the CSV cell is empty).
fn columns<'py>(py: Python<'py>, rows: &[PointResult]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let f = |g: &dyn Fn(&PointResult) -> f64| rows.iter().map(g).collect::<Vec<f64>>();
    let o = |g: &dyn Fn(&PointResult) -> Option<f64>| {
        rows.iter()
            .map(|r| g(r).unwrap_or(f64::NAN))
            .collect::<Vec<f64>>()
    };
    let s = |g: &dyn Fn(&PointResult) -> &str| rows.iter().map(g).collect::<Vec<&str>>();
    d.set_item(
        "index",
        np_array(py, rows.iter().map(|r| r.index).collect()),
    )?;
    d.set_item("actuator", np_strings(py, s(&|r| r.actuator.name()))?)?;
    d.set_item("speed_m_per_s", np_array(py, f(&|r| r.speed_m_per_s)))?;
    d.set_item(
        "contact_distance_m",
        np_array(py, f(&|r| r.contact_distance_m)),
    )?;
    d.set_item("payload_kg", np_array(py, f(&|r| r.payload_kg)))?;
    d.set_item(
        "body_region",
        np_strings(py, s(&|r| r.body_region.as_str()))?,
    )?;
    d.set_item("contact_point", np_strings(py, s(&|r| &r.contact_point))?)?;
    d.set_item(
        "contact_type",
        np_strings(py, s(&|r| r.contact_type.as_str()))?,
    )?;
    d.set_item("peak_force_n", np_array(py, o(&|r| r.peak_force_n)))?;
    d.set_item(
        "settled",
        np_array(py, rows.iter().map(|r| r.settled).collect()),
    )?;
    d.set_item("observed_s", np_array(py, o(&|r| r.observed_s)))?;
    d.set_item("force_bound_n", np_array(py, o(&|r| r.force_bound_n)))?;
    d.set_item("limit_n", np_array(py, o(&|r| r.limit_n)))?;
    d.set_item("margin_n", np_array(py, o(&|r| r.margin_n)))?;
    d.set_item("peak_pressure_pa", np_array(py, o(&|r| r.peak_pressure_pa)))?;
    d.set_item(
        "pressure_limit_pa",
        np_array(py, o(&|r| r.pressure_limit_pa)),
    )?;
    d.set_item(
        "pressure_margin_pa",
        np_array(py, o(&|r| r.pressure_margin_pa)),
    )?;
    d.set_item(
        "pressure_verdict",
        np_strings(py, s(&|r| r.pressure_verdict.map_or("", |v| v.as_str())))?,
    )?;
    d.set_item("verdict", np_strings(py, s(&|r| r.verdict.as_str()))?)?;
    d.set_item("note", np_strings(py, s(&|r| &r.note))?)?;
    Ok(d)
}

/// A design-space sweep in memory: the columns of `results.csv`.
#[pyfunction]
#[pyo3(signature = (actuators=None, speeds_m_per_s=None, contact_distances_m=None, payloads_kg=None, body_regions=None, scenario=None, threads=None, shard=None, constrained=None, model="lumped", **overrides))]
#[allow(clippy::too_many_arguments)]
fn sweep<'py>(
    py: Python<'py>,
    actuators: Option<&Bound<'py, PyAny>>,
    speeds_m_per_s: Option<&Bound<'py, PyAny>>,
    contact_distances_m: Option<&Bound<'py, PyAny>>,
    payloads_kg: Option<&Bound<'py, PyAny>>,
    body_regions: Option<&Bound<'py, PyAny>>,
    scenario: Option<&Bound<'py, PyAny>>,
    threads: Option<Whole<usize>>,
    shard: Option<&Bound<'py, PyAny>>,
    constrained: Option<bool>,
    model: &str,
    overrides: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let threads = threads.map(|Whole(t)| t);
    let model = parse_model(model)?;
    let scenario = load_scenario(scenario, overrides)?;
    let spec = spec_from_args(
        &scenario,
        [
            actuators,
            speeds_m_per_s,
            contact_distances_m,
            payloads_kg,
            body_regions,
        ],
        constrained,
    )?;
    let shard = shard_arg(shard)?;
    run_of(&scenario, model, shard, threads)?;
    let sim = py
        .allow_threads(|| sweep_simulator(&scenario, model, &spec.payloads_kg, &spec.actuators))
        .map_err(run_error)?;
    let mut sink = Collect::default();
    let done = py.allow_threads(|| {
        hpea_sweep::evaluate_into(
            &spec,
            sim.as_ref(),
            shard,
            threads,
            &mut [&mut sink],
            &|_, _| {},
        )
    });
    if let Some(e) = sink.interrupt.take() {
        return Err(e);
    }
    done.map_err(sweep_error)?;
    columns(py, &sink.rows)
}

/// The number of points of a sweep: its arguments checked (as [`sweep`]) without running it.
#[pyfunction]
#[pyo3(signature = (actuators=None, speeds_m_per_s=None, contact_distances_m=None, payloads_kg=None, body_regions=None, scenario=None, threads=None, constrained=None, model="lumped", **overrides))]
#[allow(clippy::too_many_arguments)]
fn _sweep_points<'py>(
    actuators: Option<&Bound<'py, PyAny>>,
    speeds_m_per_s: Option<&Bound<'py, PyAny>>,
    contact_distances_m: Option<&Bound<'py, PyAny>>,
    payloads_kg: Option<&Bound<'py, PyAny>>,
    body_regions: Option<&Bound<'py, PyAny>>,
    scenario: Option<&Bound<'py, PyAny>>,
    threads: Option<Whole<usize>>,
    constrained: Option<bool>,
    model: &str,
    overrides: Option<&Bound<'py, PyDict>>,
) -> PyResult<u64> {
    let threads = threads.map(|Whole(t)| t);
    let model = parse_model(model)?;
    let scenario = load_scenario(scenario, overrides)?;
    let spec = spec_from_args(
        &scenario,
        [
            actuators,
            speeds_m_per_s,
            contact_distances_m,
            payloads_kg,
            body_regions,
        ],
        constrained,
    )?;
    run_of(&scenario, model, Shard::ALL, threads)?;
    Ok(spec.len())
}

/// One shard of a sweep as `hpea sweep --shard K/N` writes it: (`results.csv`,
/// `summary.json`) as bytes, for `hpea.distributed`.
#[pyfunction]
#[pyo3(signature = (shard, actuators=None, speeds_m_per_s=None, contact_distances_m=None, payloads_kg=None, body_regions=None, scenario=None, threads=None, constrained=None, model="lumped", **overrides))]
#[allow(clippy::too_many_arguments)]
fn _sweep_shard<'py>(
    py: Python<'py>,
    shard: &Bound<'py, PyAny>,
    actuators: Option<&Bound<'py, PyAny>>,
    speeds_m_per_s: Option<&Bound<'py, PyAny>>,
    contact_distances_m: Option<&Bound<'py, PyAny>>,
    payloads_kg: Option<&Bound<'py, PyAny>>,
    body_regions: Option<&Bound<'py, PyAny>>,
    scenario: Option<&Bound<'py, PyAny>>,
    threads: Option<Whole<usize>>,
    constrained: Option<bool>,
    model: &str,
    overrides: Option<&Bound<'py, PyDict>>,
) -> PyResult<(Vec<u8>, Vec<u8>)> {
    let threads = threads.map(|Whole(t)| t);
    let model = parse_model(model)?;
    let scenario = load_scenario(scenario, overrides)?;
    let spec = spec_from_args(
        &scenario,
        [
            actuators,
            speeds_m_per_s,
            contact_distances_m,
            payloads_kg,
            body_regions,
        ],
        constrained,
    )?;
    let run = run_of(&scenario, model, shard_arg(Some(shard))?, threads)?;
    let sim = py
        .allow_threads(|| sweep_simulator(&scenario, model, &spec.payloads_kg, &spec.actuators))
        .map_err(run_error)?;
    let dir = tempfile::tempdir().map_err(|e| PyOSError::new_err(e.to_string()))?;
    let out = dir.path().join("shard");
    py.allow_threads(|| hpea_sweep::run_sweep(&spec, sim.as_ref(), &run, &out, &|_, _| {}))
        .map_err(sweep_error)?;
    let read = |name: &str| {
        std::fs::read(out.join(name)).map_err(|e| PyOSError::new_err(format!("{name}: {e}")))
    };
    Ok((read("results.csv")?, read("summary.json")?))
}

/// Merges shard outputs ((`results.csv`, `summary.json`) bytes, any order) by
/// [`hpea_sweep::merge`]'s rules (a missing, repeated or foreign shard is a `ValueError`)
/// and returns the merged sweep's columns.
#[pyfunction]
fn _merge_shards<'py>(
    py: Python<'py>,
    parts: Vec<(Vec<u8>, Vec<u8>)>,
) -> PyResult<Bound<'py, PyDict>> {
    let rows = py
        .allow_threads(|| -> Result<Vec<PointResult>, SweepError> {
            let dir = tempfile::tempdir().map_err(|e| SweepError::Io {
                path: "temporary directory".into(),
                source: e.into(),
            })?;
            let io = |p: &Path, e: std::io::Error| SweepError::Io {
                path: p.display().to_string(),
                source: e.into(),
            };
            let mut dirs = Vec::new();
            for (i, (csv, summary)) in parts.iter().enumerate() {
                let d = dir.path().join(format!("part-{}", i + 1));
                std::fs::create_dir(&d).map_err(|e| io(&d, e))?;
                std::fs::write(d.join("results.csv"), csv).map_err(|e| io(&d, e))?;
                std::fs::write(d.join("summary.json"), summary).map_err(|e| io(&d, e))?;
                dirs.push(d);
            }
            let out = dir.path().join("merged");
            hpea_sweep::merge(&dirs, &out, false)?;
            let path = out.join("results.csv");
            let mut reader = csv::Reader::from_path(&path).map_err(|e| SweepError::Io {
                path: path.display().to_string(),
                source: e.into(),
            })?;
            reader
                .deserialize::<PointResult>()
                .map(|r| {
                    r.map_err(|e| SweepError::Io {
                        path: path.display().to_string(),
                        source: e.into(),
                    })
                })
                .collect()
        })
        .map_err(sweep_error)?;
    columns(py, &rows)
}

/// The largest permissible speed of one actuator at one contact point, as `hpea max-speed`
/// ([`hpea_scenario::run::max_speed_spec`], [`hpea_sweep::max_speed`]).
#[pyfunction]
#[pyo3(signature = (actuator, body_region, contact_distance_m=None, payload_kg=None, constrained=None, scenario=None, model="lumped", **overrides))]
#[allow(clippy::too_many_arguments)]
fn max_speed<'py>(
    py: Python<'py>,
    actuator: &str,
    body_region: &str,
    contact_distance_m: Option<Real>,
    payload_kg: Option<Real>,
    constrained: Option<bool>,
    scenario: Option<&Bound<'py, PyAny>>,
    model: &str,
    overrides: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let model = parse_model(model)?;
    let scenario = load_scenario(scenario, overrides)?;
    let a = parse_actuator("actuator", actuator)?;
    let p = scenario.validated_params_for(&[a]).map_err(value_error)?;
    let region: BodyRegion = body_region
        .parse()
        .map_err(|e| value_error(format!("body_region: {e}")))?;
    let payload = payload_kg.map_or(p.payload.mass_kg, |Real(m)| m);
    let d = contact_distance_m.map_or(p.simulation.contact_distance_m, |Real(d)| d);
    let spec = max_speed_spec(&scenario, a, region, d, payload, constrained).map_err(run_error)?;
    let m = py
        .allow_threads(|| {
            let sim = sweep_simulator(&scenario, model, &[payload], &[a])?;
            hpea_sweep::max_speed(&spec, a, 0, payload, sim.as_ref(), &SpeedSearch::MAX_SPEED)
                .map_err(RunError::from)
        })
        .map_err(run_error)?;
    py.check_signals()?;
    to_py(py, &m)
}

/// Every validation case (`validation/cases.toml`), as `hpea validate --format json`
/// ([`hpea_validation::run_all`], case by case): Ctrl-C stops it at the next case (issue
/// 24, item 14: it ran all cases first).
#[pyfunction]
fn validate(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    let cases = hpea_validation::cases().map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let mut outcomes = Vec::with_capacity(cases.len());
    for case in &cases {
        outcomes.push(py.allow_threads(|| hpea_validation::run_case(case)));
        py.check_signals()?;
    }
    to_py(py, &outcomes)
}

/// A cancel callback for a long call that runs with the GIL released on this (the
/// calling) thread: it takes the GIL to look for Ctrl-C (`Python::check_signals`, which
/// sees signals on the main thread only; elsewhere it is never true) and keeps the
/// `KeyboardInterrupt` to raise once the call has stopped.
struct Interrupt(std::sync::Mutex<Option<PyErr>>);

impl Interrupt {
    fn new() -> Self {
        Interrupt(std::sync::Mutex::new(None))
    }

    /// Whether Ctrl-C was seen (now or before).
    fn seen(&self) -> bool {
        let mut kept = self.0.lock().unwrap_or_else(|e| e.into_inner());
        if kept.is_none() {
            if let Err(e) = Python::with_gil(|py| py.check_signals()) {
                *kept = Some(e);
            }
        }
        kept.is_some()
    }

    fn take(self) -> Option<PyErr> {
        self.0.into_inner().unwrap_or_else(|e| e.into_inner())
    }
}

/// Writes the sign-off report into `out_dir`; returns `report.json` as a dict.
#[pyfunction]
#[pyo3(signature = (scenario, out_dir, **overrides))]
fn report<'py>(
    py: Python<'py>,
    scenario: Option<&Bound<'py, PyAny>>,
    out_dir: PathBuf,
    overrides: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let scenario = load_scenario(scenario, overrides)?;
    // Ctrl-C stops the report at its next section (issue 24, item 14: it ran to its end).
    let interrupt = Interrupt::new();
    let written = py.allow_threads(|| {
        hpea_report::write_report_cancellable(
            &scenario,
            &out_dir,
            hpea_report::ReportOptions::default(),
            &|_| {},
            &|| interrupt.seen(),
        )
    });
    if let Some(e) = interrupt.take() {
        return Err(e);
    }
    let written = written.map_err(report_error)?;
    py.check_signals()?;
    to_py(py, &written.report)
}

fn report_error(e: hpea_report::ReportError) -> PyErr {
    match e {
        hpea_report::ReportError::Input(m) => value_error(m),
        hpea_report::ReportError::Io { .. } => PyOSError::new_err(e.to_string()),
        hpea_report::ReportError::Cancelled => PyKeyboardInterrupt::new_err("cancelled"),
        other => PyRuntimeError::new_err(other.to_string()),
    }
}

/// The power-and-force-limiting check of a scenario's `[robot]` motion in its `[person]`
/// cell, as `hpea check-trajectory` ([`hpea_report::trajectory::run`]), in memory: `rows`,
/// the columns of its `results.csv` ([`hpea_report::trajectory::results_columns`]), and
/// `summary`, its `summary.json` ([`hpea_report::trajectory::summary_json`]). Rows without
/// a verdict (`ERROR`, the command line's exit status 3) are returned with their `note`,
/// not raised.
#[pyfunction]
#[pyo3(signature = (scenario, trajectory=None, threads=None))]
fn check_trajectory<'py>(
    py: Python<'py>,
    scenario: Option<&Bound<'py, PyAny>>,
    trajectory: Option<PathBuf>,
    threads: Option<Whole<usize>>,
) -> PyResult<Bound<'py, PyDict>> {
    let threads = threads.map(|Whole(t)| t);
    use hpea_report::trajectory::{self as tr, ColumnValues};
    // None is the paper's scenario, which has no [robot]: the check's own message says so.
    let scenario = load_scenario(scenario, None)?;
    if let Some(t) = threads.filter(|&t| t == 0 || t > 1024) {
        return Err(value_error(hpea_fmt::InvalidParameter::new(
            "threads",
            t,
            "1 to 1024",
        )));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    // The check runs on a thread of its own; this (the calling) thread waits with the GIL
    // released and takes it every 50 ms to look for Ctrl-C (signals reach only the main
    // thread), which cancels the check between contacts.
    let cancelled = std::sync::atomic::AtomicBool::new(false);
    let mut interrupt: Option<PyErr> = None;
    let outcome = py.allow_threads(|| {
        std::thread::scope(|scope| {
            let worker = scope.spawn(|| {
                pool.install(|| {
                    tr::run_cancellable(&scenario, trajectory.as_deref(), &|| {}, &|| {
                        cancelled.load(std::sync::atomic::Ordering::Relaxed)
                    })
                })
            });
            while !worker.is_finished() {
                std::thread::sleep(std::time::Duration::from_millis(50));
                if interrupt.is_none() {
                    if let Err(e) = Python::with_gil(|py| py.check_signals()) {
                        interrupt = Some(e);
                        cancelled.store(true, std::sync::atomic::Ordering::Relaxed);
                    }
                }
            }
            worker.join()
        })
    });
    if let Some(e) = interrupt {
        return Err(e);
    }
    let (setup, result) = outcome
        .map_err(|_| PyRuntimeError::new_err("internal error: the trajectory check panicked"))?
        .map_err(report_error)?;
    py.check_signals()?;
    let rows = PyDict::new(py);
    for c in tr::results_columns(&setup, &result) {
        let values = match c.values {
            ColumnValues::Number(v) => np_array(
                py,
                v.into_iter()
                    .map(|x| x.unwrap_or(f64::NAN))
                    .collect::<Vec<f64>>(),
            ),
            ColumnValues::Count(v) => np_array(py, v.into_iter().map(|x| x as u64).collect()),
            ColumnValues::Flag(v) => np_array(py, v),
            ColumnValues::Text(v) => np_strings(py, v.iter().map(String::as_str).collect())?,
        };
        rows.set_item(c.name, values)?;
    }
    let out = PyDict::new(py);
    out.set_item("rows", rows)?;
    out.set_item(
        "summary",
        to_py(py, &tr::summary_json(&scenario, &setup, &result))?,
    )?;
    Ok(out)
}

/// A robot arm from a URDF (`hpea_robot::Robot`): `hpea.Robot.from_urdf(path)`.
#[pyclass(name = "Robot", module = "hpea", frozen)]
struct PyRobot {
    robot: hpea_robot::Robot,
}

fn robot_error(e: hpea_robot::RobotError) -> PyErr {
    value_error(e)
}

/// A matrix as a 2-D numpy array, row by row.
fn matrix<'py>(
    py: Python<'py>,
    m: &hpea_robot::DMatrix<f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows: Vec<Vec<f64>> = m.row_iter().map(|r| r.iter().copied().collect()).collect();
    Ok(PyArray2::from_vec2(py, &rows)?)
}

fn vector3(field: &str, v: &[f64]) -> PyResult<hpea_robot::Vector3<f64>> {
    match v {
        [x, y, z] => Ok(hpea_robot::Vector3::new(*x, *y, *z)),
        _ => Err(value_error(hpea_fmt::InvalidParameter::new(
            field,
            format!("{} numbers", v.len()),
            "three numbers (x, y, z)",
        ))),
    }
}

#[pymethods]
impl PyRobot {
    /// Loads a URDF as `hpea robot info` does; `locked` holds joints fixed
    /// (`{"finger_joint": 0.0}`, the command line's `--lock`).
    #[staticmethod]
    #[pyo3(signature = (path, locked=None))]
    fn from_urdf(path: PathBuf, locked: Option<BTreeMap<String, Real>>) -> PyResult<Self> {
        let locked: Vec<(String, f64)> = locked
            .unwrap_or_default()
            .into_iter()
            .map(|(k, Real(v))| (k, v))
            .collect();
        hpea_robot::Robot::load(&path, &locked)
            .map(|robot| PyRobot { robot })
            .map_err(robot_error)
    }

    /// The robot's name (`<robot name>`).
    #[getter]
    fn name(&self) -> String {
        self.robot.name.clone()
    }

    /// The number of free joints (movable, not locked, not mimic).
    #[getter]
    fn dof(&self) -> usize {
        self.robot.dof()
    }

    /// The free joints' names, in the order `q` takes them (the file's order).
    #[getter]
    fn free_joints(&self) -> Vec<String> {
        self.robot.free_joints().map(|j| j.name.clone()).collect()
    }

    /// The sum of the link masses, kg.
    #[getter]
    fn total_mass_kg(&self) -> f64 {
        self.robot.total_mass_kg()
    }

    /// The joint-space mass matrix `M(q)` over the free joints (n x n numpy array).
    fn mass_matrix<'py>(&self, py: Python<'py>, q: Vec<Real>) -> PyResult<Bound<'py, PyAny>> {
        let q = reals(q);
        let m = self.robot.mass_matrix(&q).map_err(robot_error)?;
        Ok(matrix(py, &m)?.into_any())
    }

    /// The reflected mass `m_u = 1 / (u^T J M^-1 J^T u)` (Khatib 1995) at `point` (m, in
    /// `link`'s frame) along `direction` (base frame), with an optional point payload of
    /// `payload_kg` at `payload_com` (m) in `payload_link`'s frame, as
    /// `hpea robot reflected-mass`: a dict with `reflected_mass_kg`, `point_base_m`
    /// (numpy, 3) and `mass_matrix` (numpy, n x n).
    #[pyo3(signature = (q, link, point, direction, payload_kg=None, payload_link=None, payload_com=None))]
    #[allow(clippy::too_many_arguments)]
    fn reflected_mass<'py>(
        &self,
        py: Python<'py>,
        q: Vec<Real>,
        link: &str,
        point: Vec<Real>,
        direction: Vec<Real>,
        payload_kg: Option<Real>,
        payload_link: Option<String>,
        payload_com: Option<Vec<Real>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (q, point, direction) = (reals(q), reals(point), reals(direction));
        let payload_kg = payload_kg.map(|Real(m)| m);
        let payload_com = payload_com.map(reals);
        let point = vector3("point", &point)?;
        let direction = vector3("direction", &direction)?;
        let robot = match (payload_kg, payload_link, payload_com) {
            (None, None, None) => None,
            (Some(kg), Some(link), Some(com)) => {
                hpea_fmt::non_negative("payload_kg", kg).map_err(value_error)?;
                let com = vector3("payload_com", &com)?;
                Some(
                    self.robot
                        .with_payload(&hpea_robot::Payload::point(link, kg, com))
                        .map_err(robot_error)?,
                )
            }
            _ => {
                return Err(value_error(hpea_fmt::InvalidParameter::new(
                    "payload_kg, payload_link, payload_com",
                    "some of them",
                    "all three or none",
                )))
            }
        };
        let robot = robot.as_ref().unwrap_or(&self.robot);
        let r = robot
            .reflected_mass(&q, link, &point, &direction)
            .map_err(robot_error)?;
        let p = r.point_base_m;
        let out = PyDict::new(py);
        out.set_item("reflected_mass_kg", r.reflected_mass_kg)?;
        out.set_item("point_base_m", PyArray1::from_vec(py, vec![p.x, p.y, p.z]))?;
        out.set_item("mass_matrix", matrix(py, &r.mass_matrix)?)?;
        Ok(out)
    }
}

/// The extension module `hpea._hpea`.
#[pymodule]
fn _hpea(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SimulationError", m.py().get_type::<SimulationError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("CHUNK", hpea_sweep::CHUNK)?;
    m.add_function(wrap_pyfunction!(impact, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(_sweep_shard, m)?)?;
    m.add_function(wrap_pyfunction!(_sweep_points, m)?)?;
    m.add_function(wrap_pyfunction!(_merge_shards, m)?)?;
    m.add_function(wrap_pyfunction!(max_speed, m)?)?;
    m.add_function(wrap_pyfunction!(validate, m)?)?;
    m.add_function(wrap_pyfunction!(report, m)?)?;
    m.add_function(wrap_pyfunction!(check_trajectory, m)?)?;
    m.add_class::<PyRobot>()?;
    Ok(())
}

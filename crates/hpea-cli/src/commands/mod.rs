//! One file per closed-loop subcommand, and what they share: loading the scenario and the
//! inverse valve models, and the plotted lines.

pub mod identify_air;
pub mod identify_valves;
pub mod pressure_track;
pub mod robustness;
pub mod track;

use std::path::PathBuf;

use hpea_control::ValveModels;
use hpea_plot::Line;
use hpea_scenario::Scenario;

use crate::Failure;

pub(crate) fn load_scenario(path: &Option<PathBuf>) -> Result<Scenario, Failure> {
    match path {
        Some(p) => Scenario::load(p).map_err(Failure::input),
        None => Ok(Scenario::paper()),
    }
}

pub(crate) fn load_or_identify(
    scenario: &Scenario,
    file: &Option<PathBuf>,
) -> Result<ValveModels, Failure> {
    match file {
        Some(path) => {
            let text = std::fs::read_to_string(path).map_err(|e| {
                Failure::input(format!(
                    "cannot read --valve-models {}: {e}",
                    path.display()
                ))
            })?;
            ValveModels::from_json(&text)
                .map_err(|e| Failure::input(format!("--valve-models {}: {e}", path.display())))
        }
        None => hpea_control::identify_valves(&scenario.hpea.plant, &scenario.hpea.identification)
            .map_err(Failure::input),
    }
}

pub(crate) fn line(label: &str, x: &[f64], y: Vec<f64>, color: (u8, u8, u8), dashed: bool) -> Line {
    Line {
        label: label.to_string(),
        x: x.to_vec(),
        y,
        color: Some(color),
        dashed,
    }
}

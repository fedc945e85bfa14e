//! The end-to-end tests of the `hpea` binary, in one test binary (one link, one run):
//! every module is a topic, and every test runs the binary in a fresh temporary directory
//! of its own (`common::Sandbox`), so tests run in parallel and leave nothing behind.
//!
//! Run one topic with `cargo test -p hpea-cli --test cli sweep::`.

mod common;

mod check_trajectory;
mod full_impact;
mod fuzz;
mod impact;
mod limits;
mod monte_carlo;
mod names;
mod out_dir;
mod params;
mod pressure;
mod report_percentile;
mod robot;
mod robustness;
mod stop_detectors;
mod sweep;
mod terminal;
mod track;

//! hpea-scenario

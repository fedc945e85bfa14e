//! The simulation a sweep (or a speed search) runs at each design point, as a trait: the
//! lumped model here ([`Lumped`]), the full plant-and-controller model in `hpea-coupled`
//! (`hpea_coupled::FullModel`), or a closure.

use crate::{
    simulate, simulate_batch, Actuator, ImpactError, ImpactParams, ImpactResult, RunOptions,
};

/// Why one simulation at a design point failed. The message is the underlying error's, so
/// a sweep row's `note` reads the same whatever model produced it.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum SimulationError {
    /// The lumped impact engine (a bad parameter, or a run that went non-finite).
    #[error(transparent)]
    Impact(#[from] ImpactError),
    /// Another model's error (e.g. `hpea_coupled::CoupledError`).
    #[error(transparent)]
    Model(Box<dyn std::error::Error + Send + Sync + 'static>),
}

impl SimulationError {
    /// Wraps another model's error.
    pub fn model(e: impl std::error::Error + Send + Sync + 'static) -> Self {
        SimulationError::Model(Box::new(e))
    }
}

/// One impact simulation at a design point: the parameters (speed, contact distance,
/// payload and body region already applied) and the actuator. `Sync`, so that a sweep can
/// evaluate points in parallel.
pub trait Simulator: Sync {
    /// Simulates one impact.
    fn simulate(
        &self,
        params: &ImpactParams,
        actuator: Actuator,
    ) -> Result<ImpactResult, SimulationError>;

    /// Simulates several impacts, the results in job order, each the one
    /// [`Simulator::simulate`] gives. The default runs them one after the other; [`Lumped`]
    /// integrates them side by side in lanes ([`crate::batch`]), with the same results bit
    /// for bit.
    fn simulate_many(
        &self,
        jobs: &[(&ImpactParams, Actuator)],
    ) -> Vec<Result<ImpactResult, SimulationError>> {
        jobs.iter().map(|&(p, a)| self.simulate(p, a)).collect()
    }
}

/// The lumped model of section VII (eqs. 28-44, [`simulate`]) with [`RunOptions`] (default:
/// no trace).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Lumped {
    /// How each run is made.
    pub options: RunOptions,
}

impl Simulator for Lumped {
    fn simulate(
        &self,
        params: &ImpactParams,
        actuator: Actuator,
    ) -> Result<ImpactResult, SimulationError> {
        Ok(simulate(params, actuator, self.options)?)
    }

    fn simulate_many(
        &self,
        jobs: &[(&ImpactParams, Actuator)],
    ) -> Vec<Result<ImpactResult, SimulationError>> {
        simulate_batch(jobs, self.options)
            .into_iter()
            .map(|r| r.map_err(SimulationError::from))
            .collect()
    }
}

/// Any `Sync` closure with the signature of [`Simulator::simulate`] is a simulator.
impl<F> Simulator for F
where
    F: Fn(&ImpactParams, Actuator) -> Result<ImpactResult, SimulationError> + Sync,
{
    fn simulate(
        &self,
        params: &ImpactParams,
        actuator: Actuator,
    ) -> Result<ImpactResult, SimulationError> {
        self(params, actuator)
    }
}

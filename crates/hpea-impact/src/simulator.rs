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

/// What [`simulate_each`] gives every job of a [`Simulator::simulate_many`] call that
/// returned another number of results than it was given jobs: which result belongs to which
/// job is then unknown, so none is booked to any.
#[derive(Debug, thiserror::Error)]
#[error("the simulator returned {returned} results for {asked} impacts, so none of them can be booked to its impact")]
pub struct ResultCountMismatch {
    /// The results returned.
    pub returned: usize,
    /// The jobs given.
    pub asked: usize,
}

/// [`Simulator::simulate_many`] held to its contract: exactly one result per job, in job
/// order. A simulator that returns more or fewer results cannot say which is whose (a
/// result of another job, another speed, could stand for this one), so then every job gets
/// the error [`ResultCountMismatch`]: an ERROR row, never a verdict from another job's
/// impact. Every caller that books results to jobs goes through this.
pub fn simulate_each<S: Simulator + ?Sized>(
    sim: &S,
    jobs: &[(&ImpactParams, Actuator)],
) -> Vec<Result<ImpactResult, SimulationError>> {
    let results = sim.simulate_many(jobs);
    if results.len() == jobs.len() {
        return results;
    }
    let returned = results.len();
    jobs.iter()
        .map(|_| {
            Err(SimulationError::model(ResultCountMismatch {
                returned,
                asked: jobs.len(),
            }))
        })
        .collect()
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A simulator that returns its lumped results with `extra` more (a copy of the last)
    /// or fewer (negative) at the end.
    struct Miscounts(isize);

    impl Simulator for Miscounts {
        fn simulate(&self, p: &ImpactParams, a: Actuator) -> Result<ImpactResult, SimulationError> {
            Lumped::default().simulate(p, a)
        }
        fn simulate_many(
            &self,
            jobs: &[(&ImpactParams, Actuator)],
        ) -> Vec<Result<ImpactResult, SimulationError>> {
            let mut r = Lumped::default().simulate_many(jobs);
            if self.0 < 0 {
                r.truncate(r.len().saturating_sub(self.0.unsigned_abs()));
            }
            for _ in 0..self.0.max(0) {
                let last = jobs[jobs.len() - 1];
                r.push(Lumped::default().simulate(last.0, last.1));
            }
            r
        }
    }

    /// One result per job, or an error for every job: a short or long answer books nothing.
    #[test]
    fn simulate_each_books_nothing_from_a_miscounting_simulator() {
        let params: Vec<ImpactParams> = [0.1, 0.2, 0.3]
            .iter()
            .map(|&v| {
                let mut p = ImpactParams::paper();
                p.simulation.observation = crate::Observation::Window;
                p.simulation.window_s = 0.01;
                p.simulation.speed_m_per_s = v;
                p
            })
            .collect();
        let jobs: Vec<(&ImpactParams, Actuator)> =
            params.iter().map(|p| (p, Actuator::Electric)).collect();
        let good = simulate_each(&Miscounts(0), &jobs);
        assert_eq!(
            format!("{good:?}"),
            format!("{:?}", Lumped::default().simulate_many(&jobs))
        );
        for miscount in [-1, -3, 1] {
            let r = simulate_each(&Miscounts(miscount), &jobs);
            assert_eq!(r.len(), jobs.len(), "{miscount}");
            let returned = (3 + miscount) as usize;
            for e in &r {
                let e = e
                    .as_ref()
                    .expect_err("no job is booked a result")
                    .to_string();
                assert_eq!(
                    e,
                    format!("the simulator returned {returned} results for 3 impacts, so none of them can be booked to its impact")
                );
            }
        }
    }
}

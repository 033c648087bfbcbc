//! Observers: everything around the time step that is not physics. Each
//! watches the run through a read-only view of the simulation: at the start,
//! every `interval` of simulated time, after each step, and once at the end.
//! The run loop ([`crate::run`]) is a plain loop over a list of them; a
//! study adds an observer instead of editing the loop.

mod checkpoint;
mod probes;
mod progress;
pub mod step_log;
mod vtu;

pub use checkpoint::CheckpointObserver;
pub use probes::ProbeObserver;
pub use progress::{Progress, SweepPlace};
pub use step_log::{Fastest, Percentiles, SolverSummary, StepLog};
pub use vtu::VtuObserver;

use crate::sim::{Diverged, Simulation, StepReport};
use std::path::Path;
use thiserror::Error;

/// An observer could not write what it observed.
#[derive(Debug, Error)]
#[error("{path}: {message}")]
pub struct ObserveError {
    pub path: String,
    pub message: String,
}

impl ObserveError {
    pub fn io(path: &Path, e: impl std::fmt::Display) -> Self {
        Self {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    }
}

/// How a run ended, as observers see it.
#[derive(Clone, Copy, Debug)]
pub enum End<'a> {
    Completed,
    Diverged(&'a Diverged),
}

/// Something watching a run. Observers run outside the step and never
/// change the physics.
pub trait Observer: Send {
    /// Simulated-time interval of [`Self::observe`] (None: never). Observed at
    /// the start, then whenever the time reaches the next multiple.
    fn interval(&self) -> Option<f64>;
    /// Whether `observe` reads [`Simulation::fluid_neighbour_counts`] (the
    /// loop makes the candidate lists valid first).
    fn needs_neighbours(&self) -> bool {
        false
    }
    fn observe(&mut self, sim: &Simulation) -> Result<(), ObserveError>;
    /// After every step.
    fn after_step(&mut self, _sim: &Simulation, _step: &StepReport) -> Result<(), ObserveError> {
        Ok(())
    }
    /// Once, when the run ends.
    fn finish(&mut self, _sim: &Simulation, _end: End) -> Result<(), ObserveError> {
        Ok(())
    }
}

/// Index of the first multiple of `iv` after `t` (0 at the start).
pub(crate) fn next_index(t: f64, iv: f64) -> u64 {
    if t <= 0.0 {
        0
    } else {
        (t / iv + 1e-9).floor() as u64 + 1
    }
}

//! The per-step log of a run (time steps, Courant numbers, solver work),
//! summarised into the run record.

use super::{ObserveError, Observer};
use crate::sim::{Simulation, StepReport};
use serde::{Deserialize, Serialize};

/// Summary of a per-step series.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct Percentiles {
    pub mean: f64,
    pub p50: f64,
    pub p90: f64,
    pub p99: f64,
    pub max: f64,
}

impl Percentiles {
    pub fn of(values: &[f64]) -> Self {
        if values.is_empty() {
            return Self::default();
        }
        let mut v: Vec<f64> = values.to_vec();
        v.sort_by(|a, b| a.total_cmp(b));
        let q = |f: f64| v[((v.len() - 1) as f64 * f).round() as usize];
        Self {
            mean: v.iter().sum::<f64>() / v.len() as f64,
            p50: q(0.5),
            p90: q(0.9),
            p99: q(0.99),
            max: v[v.len() - 1],
        }
    }
}

/// The fastest fluid particle of a run, as the end-of-step checks saw it:
/// its speed and the time and step at whose end it moved so. A burst (a
/// pressure spike that throws particles) shows here at the step it
/// happened, though the run may end later, when a thrown particle leaves
/// the domain.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct Fastest {
    /// m/s.
    pub speed: f64,
    /// s, at the end of the step.
    pub time: f64,
    pub step: u64,
}

impl Fastest {
    /// The fastest particle, if the run saw one move (records written
    /// before the field read as zero).
    pub fn seen(&self) -> Option<&Self> {
        (self.speed > 0.0).then_some(self)
    }
}

/// Statistics of one linear system over the run.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct SolverSummary {
    pub solver: String,
    pub solves: u64,
    pub iterations_total: u64,
    pub iterations: Percentiles,
    pub rel_residual: Percentiles,
    pub setup_seconds: f64,
    pub solve_seconds: f64,
    pub seconds_per_solve: Percentiles,
    pub unknowns: Percentiles,
    /// Free-surface (Dirichlet) rows per step (pressure system only).
    pub dirichlet_rows: Percentiles,
    /// Unknowns not connected to the free surface per step (pressure only).
    pub isolated_rows: Percentiles,
    /// Steps whose symbolic analysis was reused (direct solver).
    pub symbolic_reused: u64,
}

/// Per-step series kept during a run and summarised into the record.
#[derive(Default, Debug, Clone)]
pub struct StepLog {
    pub dt: Vec<f64>,
    pub courant: Vec<f64>,
    pub p_iterations: Vec<f64>,
    pub p_residual: Vec<f64>,
    pub p_seconds: Vec<f64>,
    pub p_unknowns: Vec<f64>,
    pub p_dirichlet: Vec<f64>,
    pub p_isolated: Vec<f64>,
    pub p_setup: f64,
    pub p_solve: f64,
    pub p_reused: u64,
    pub v_iterations: Vec<f64>,
    pub v_residual: Vec<f64>,
    pub v_seconds: Vec<f64>,
    pub v_unknowns: Vec<f64>,
    pub v_setup: f64,
    pub v_solve: f64,
    pub v_stability_max: f64,
    pub v_substeps_max: u32,
    pub fastest: Fastest,
}

impl Observer for StepLog {
    fn interval(&self) -> Option<f64> {
        None
    }
    fn observe(&mut self, _: &Simulation) -> Result<(), ObserveError> {
        Ok(())
    }
    fn after_step(&mut self, sim: &Simulation, r: &StepReport) -> Result<(), ObserveError> {
        self.push(r);
        self.see_fastest(r, sim.constants.l0, sim.time, sim.step);
        Ok(())
    }
}

impl StepLog {
    pub fn push(&mut self, r: &StepReport) {
        self.dt.push(r.dt);
        self.courant.push(r.courant);
        let s = &r.pressure.solve;
        self.p_iterations.push(s.iterations as f64);
        self.p_residual.push(s.rel_residual);
        self.p_seconds.push(s.setup_seconds + s.solve_seconds);
        self.p_unknowns.push(r.pressure.system.unknowns as f64);
        self.p_dirichlet.push(r.pressure.system.dirichlet as f64);
        self.p_isolated.push(r.pressure.system.isolated as f64);
        self.p_setup += s.setup_seconds;
        self.p_solve += s.solve_seconds;
        self.p_reused += s.symbolic_reused as u64;
        if let Some(v) = &r.viscosity {
            self.v_stability_max = self.v_stability_max.max(v.stability_number);
            self.v_substeps_max = self.v_substeps_max.max(v.substeps);
            for st in v.solves.iter().flatten() {
                self.v_iterations.push(st.iterations as f64);
                self.v_residual.push(st.rel_residual);
                self.v_seconds.push(st.setup_seconds + st.solve_seconds);
                self.v_unknowns.push(st.n as f64);
                self.v_setup += st.setup_seconds;
                self.v_solve += st.solve_seconds;
            }
        }
    }

    /// Keep the step's fastest fluid speed, u_max = C l0 / Δt, if it is the
    /// run's fastest so far (`time`, `step`: at the end of the step).
    pub fn see_fastest(&mut self, r: &StepReport, l0: f64, time: f64, step: u64) {
        if r.dt > 0.0 {
            let speed = r.courant * l0 / r.dt;
            if speed > self.fastest.speed {
                self.fastest = Fastest { speed, time, step };
            }
        }
    }

    pub fn pressure_summary(&self, solver: &str) -> SolverSummary {
        SolverSummary {
            solver: solver.into(),
            solves: self.p_iterations.len() as u64,
            iterations_total: self.p_iterations.iter().sum::<f64>() as u64,
            iterations: Percentiles::of(&self.p_iterations),
            rel_residual: Percentiles::of(&self.p_residual),
            setup_seconds: self.p_setup,
            solve_seconds: self.p_solve,
            seconds_per_solve: Percentiles::of(&self.p_seconds),
            unknowns: Percentiles::of(&self.p_unknowns),
            dirichlet_rows: Percentiles::of(&self.p_dirichlet),
            isolated_rows: Percentiles::of(&self.p_isolated),
            symbolic_reused: self.p_reused,
        }
    }

    pub fn viscosity_summary(&self, solver: &str) -> Option<SolverSummary> {
        if self.v_iterations.is_empty() {
            return None;
        }
        Some(SolverSummary {
            solver: solver.into(),
            solves: self.v_iterations.len() as u64,
            iterations_total: self.v_iterations.iter().sum::<f64>() as u64,
            iterations: Percentiles::of(&self.v_iterations),
            rel_residual: Percentiles::of(&self.v_residual),
            setup_seconds: self.v_setup,
            solve_seconds: self.v_solve,
            seconds_per_solve: Percentiles::of(&self.v_seconds),
            unknowns: Percentiles::of(&self.v_unknowns),
            ..Default::default()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fastest speed is read back from each step's Courant number and
    /// Δt (u = C l0 / Δt), and the run keeps the largest with its time and
    /// step, not the last one.
    #[test]
    fn the_fastest_step_is_kept_with_its_time() {
        let mut log = StepLog::default();
        let l0 = 0.1;
        // (dt, courant) → speeds 2, 8, 4 m/s; a zero step is ignored.
        for (k, (dt, courant)) in [(0.01, 0.2), (0.005, 0.4), (0.01, 0.4), (0.0, 1.0)]
            .into_iter()
            .enumerate()
        {
            let r = StepReport {
                dt,
                courant,
                ..StepReport::default()
            };
            log.see_fastest(&r, l0, 0.1 * (k + 1) as f64, k as u64 + 1);
        }
        assert_eq!(log.fastest.step, 2);
        assert!((log.fastest.speed - 8.0).abs() < 1e-12, "{:?}", log.fastest);
        assert!((log.fastest.time - 0.2).abs() < 1e-12);
    }
}

//! The implicit pressure stage: the pressure Poisson equation from the
//! Laplacian model (eq. 7), solved for the particle number density to return
//! to n⁰, then the gradient (eq. 5) and the correction of velocity and
//! position (eqs. 11–12).

mod assembly;
mod gradient;

pub use assembly::PressureSystemInfo;
pub use gradient::{correct, minimum_pressure};

use crate::config::variant::PressureConfig;
use crate::constants::Constants;
use crate::linsolve::{CsrMatrix, LinearSolver, SolveError, SolveStats};
use crate::math::Real;
use crate::neighbours::Pairs;
use crate::particles::Kind;
use crate::system::Unknowns;
use std::time::Instant;

/// The pressure system and its solver, with buffers kept between steps.
pub struct PressureSolve {
    pub cfg: PressureConfig,
    solver: Box<dyn LinearSolver>,
    pub unknowns: Unknowns,
    pub a: CsrMatrix,
    pub b: Vec<f64>,
    x: Vec<f64>,
    connected: Vec<bool>,
    queue: Vec<u32>,
    rows: Vec<crate::system::RowInfo>,
}

/// Result of one pressure solve.
#[derive(Clone, Copy, Debug, Default)]
pub struct PressureStats {
    pub system: PressureSystemInfo,
    pub solve: SolveStats,
    pub assembly_seconds: f64,
    pub solve_seconds: f64,
}

impl PressureSolve {
    pub fn new(cfg: PressureConfig) -> Self {
        Self {
            cfg,
            solver: cfg.solver.build(),
            unknowns: Unknowns::default(),
            a: CsrMatrix::default(),
            b: Vec::new(),
            x: Vec::new(),
            connected: Vec::new(),
            queue: Vec::new(),
            rows: Vec::new(),
        }
    }

    pub fn solver_name(&self) -> &'static str {
        self.solver.name()
    }

    /// Assemble the system only (benchmarks).
    #[allow(clippy::too_many_arguments)]
    pub fn assemble_only(
        &mut self,
        c: &Constants,
        pairs: &Pairs,
        kind: &[Kind],
        n: &[Real],
        surface: &[bool],
        vel: &[crate::math::Vector],
        dt: Real,
    ) -> PressureSystemInfo {
        assembly::assemble(self, c, pairs, kind, n, surface, vel, dt)
    }

    /// Assemble and solve; writes the pressure of every particle (0 on the
    /// free surface and for dummies; clamped at 0 if configured).
    #[allow(clippy::too_many_arguments)]
    pub fn solve(
        &mut self,
        c: &Constants,
        pairs: &Pairs,
        kind: &[Kind],
        n: &[Real],
        surface: &[bool],
        vel: &[crate::math::Vector],
        dt: Real,
        pressure: &mut [Real],
    ) -> Result<PressureStats, SolveError> {
        let t0 = Instant::now();
        let system = assembly::assemble(self, c, pairs, kind, n, surface, vel, dt);
        // Warm start from the previous pressures of the unknowns.
        let unk = &self.unknowns;
        self.x.resize(unk.len(), 0.0);
        let warm = self.cfg.warm_start;
        for (u, &i) in unk.particle.iter().enumerate() {
            self.x[u] = if warm { pressure[i as usize] } else { 0.0 };
        }
        let assembly_seconds = t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        let solve = if unk.is_empty() {
            SolveStats::default()
        } else {
            self.solver.solve(&self.a, &self.b, &mut self.x)?
        };
        let solve_seconds = t1.elapsed().as_secs_f64();
        pressure.iter_mut().for_each(|p| *p = 0.0);
        let clamp = self.cfg.clamp_negative;
        for (u, &i) in self.unknowns.particle.iter().enumerate() {
            let p = self.x[u];
            pressure[i as usize] = if clamp { p.max(0.0) } else { p };
        }
        Ok(PressureStats {
            system,
            solve,
            assembly_seconds,
            solve_seconds,
        })
    }
}

#[cfg(test)]
mod tests;

//! The implicit pressure stage: the pressure Poisson equation from the
//! Laplacian model (eq. 7), solved for the particle number density to return
//! to n⁰, then the gradient (eq. 5) and the correction of velocity and
//! position (eqs. 11–12).

mod assembly;
pub mod gradient;
pub mod laplacian;
pub mod source;

pub use assembly::PressureSystemInfo;
pub use gradient::{correct, minimum_pressure, Gradient, GradientCorrection, GradientForm};
pub use laplacian::LaplacianModel;
pub use source::{SourceTerm, StartOfStep};

use crate::choice::{Choice, ChoiceInfo, Param, Range};
use crate::constants::Constants;
use crate::linsolve::{CsrMatrix, IccgParams, LinearSolver, SolveError, SolveStats, SolverConfig};
use crate::math::Real;
use crate::neighbours::Pairs;
use crate::particles::Kind;
use crate::system::Unknowns;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// The pressure Poisson equation and its solver (`[pressure]` of a variant).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PressureConfig {
    /// Source term, a table with its own parameters (default
    /// `{ kind = "number_density", gamma = 0.2 }`).
    #[serde(default)]
    pub source: SourceTerm,
    /// Pair term of the gradient: `minimum` (default), `symmetric`,
    /// `difference` or `cmps`.
    #[serde(default)]
    pub gradient: GradientForm,
    /// The gradient correction matrix (Khayyer & Gotoh 2011) on whichever
    /// pair term; off by default.
    #[serde(default)]
    pub gradient_correction: GradientCorrection,
    /// Laplacian model of the pressure equation: `standard` (default) or
    /// `higher_order` (Khayyer & Gotoh 2010).
    #[serde(default)]
    pub laplacian: LaplacianModel,
    /// Artificial compressibility α, 1/Pa: adds α p/Δt² to the diagonal.
    /// Default 0.45e-9 (textbook code, about water's). Larger values make the
    /// system easier to solve and the fluid softer.
    #[serde(default = "compressibility_default")]
    pub compressibility: f64,
    /// Set negative pressures to zero after the solve (textbook code). Default true.
    #[serde(default = "yes")]
    pub clamp_negative: bool,
    /// Start iterative solvers from the previous step's pressures (default
    /// true); false starts from zero. Cost only: results agree within the
    /// solver tolerance.
    #[serde(default = "yes")]
    pub warm_start: bool,
    /// Solver of the pressure system.
    pub solver: SolverConfig,
}

fn compressibility_default() -> f64 {
    0.45e-9
}
fn yes() -> bool {
    true
}

impl Default for PressureConfig {
    fn default() -> Self {
        Self {
            source: SourceTerm::default(),
            gradient: GradientForm::default(),
            gradient_correction: GradientCorrection::default(),
            laplacian: LaplacianModel::default(),
            compressibility: compressibility_default(),
            clamp_negative: true,
            warm_start: true,
            solver: SolverConfig::Iccg(IccgParams::default()),
        }
    }
}

impl Choice for PressureConfig {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "pressure",
        summary: "the pressure Poisson equation −(1/ρ)⟨∇²p⟩ + α p/Δt² = b and its solver",
        reference: "Koshizuka & Oka 1996; textbook code of Koshizuka et al. 2018",
        params: &[
            Param::nested("source", &SourceTerm::NODE, "right-hand side b"),
            Param::nested("gradient", &GradientForm::NODE, "pair term of the pressure gradient"),
            Param::nested(
                "gradient_correction",
                &GradientCorrection::NODE,
                "the gradient correction matrix on the pair term, with its fallback",
            ),
            Param::nested("laplacian", &LaplacianModel::NODE, "Laplacian model of the pressure equation"),
            Param::number(
                "compressibility",
                "1/Pa",
                Range::NonNegative,
                "α on the diagonal (α p/Δt²); larger is cheaper to solve and softer: sound speed c = √(γ/(ρα)) with the source's density weight γ (1 for a rate source)",
            ),
            Param::value("clamp_negative", "set negative pressures to zero after the solve (textbook code)"),
            Param::value("warm_start", "start iterative solvers from the last pressures (cost only)"),
            Param::nested("solver", &SolverConfig::NODE, "solver of the pressure system").required(),
        ],
    };
}

impl PressureConfig {
    /// Effective sound speed of the pressure equation, c = √(γ/(ρα)), m/s: in
    /// a static state a source with a number-density term of weight γ gives
    /// (n − n⁰)/n⁰ = αp/γ. A pure rate source (divergence, HS) has no such
    /// term; its α acts as a compressibility 1/α, c = √(1/(ρα)). Infinite
    /// when α = 0. Compare variants at equal c, or say that they are not.
    pub fn sound_speed(&self, density: f64) -> f64 {
        let gamma = self.source.view().density_weight().unwrap_or(1.0);
        (gamma / (density * self.compressibility)).sqrt()
    }
}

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
        start: StartOfStep,
        dt: Real,
        previous: &[Real],
    ) -> PressureSystemInfo {
        assembly::assemble(self, c, pairs, kind, n, surface, vel, start, dt, previous)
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
        start: StartOfStep,
        dt: Real,
        pressure: &mut [Real],
    ) -> Result<PressureStats, SolveError> {
        let t0 = Instant::now();
        let system = assembly::assemble(self, c, pairs, kind, n, surface, vel, start, dt, pressure);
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

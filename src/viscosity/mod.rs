//! The explicit predictor: u* from uⁿ, the body force and, when the scene
//! names the `viscosity` effect, the viscous term ν∇²u by the configured
//! scheme (Laplacian model, Yulianto 2023 eq. 7). A scheme is one file plus
//! one line in [`ViscosityConfig`].

mod crank_nicolson;
mod explicit;
mod none;
pub mod wall;

pub use crank_nicolson::{CrankNicolson, CrankNicolsonParams};
pub use explicit::{Explicit, ExplicitParams, OnUnstable};
pub use none::NoViscosity;
pub use wall::WallModel;

use crate::linsolve::{SolveError, SolveStats};
use crate::math::{Real, Vector};
use crate::neighbours::Pairs;
use crate::particles::{Face, Kind};
use serde::Serialize;
use thiserror::Error;

/// What the predictor reads. Pairs must be fresh for the positions at tⁿ
/// when the scheme uses them.
pub struct PredictorInput<'a> {
    pub pairs: &'a Pairs,
    pub kind: &'a [Kind],
    pub vel: &'a [Vector],
    /// Body-force acceleration of each particle (gravity), m/s².
    pub force: &'a [Vector],
    pub dt: Real,
    pub nu: Real,
    /// 2d / (λ n⁰) of the Laplacian model.
    pub laplacian_coef: Real,
    /// Wall faces of the solid particles (for the mirror wall model).
    pub face: &'a [Face],
    pub l0: Real,
}

/// Factor on pair k's weight in fluid particle i's viscous term: 1 for a
/// fluid neighbour or a prescribed wall, β for a solid neighbour under the
/// mirror model (see [`WallModel::Mirror`]). With it the term reads
/// Σ_j f_ij w_ij (u_j − u_i) for fluid j and Σ_j f_ij w_ij (U_j − u_i) for
/// solid j.
#[inline(always)]
pub fn wall_factor(model: WallModel, input: &PredictorInput, k: usize, j: usize) -> Real {
    match model {
        WallModel::Prescribed(_) => 1.0,
        WallModel::Mirror(wall::Mirror { beta_max }) => {
            if input.kind[j] == Kind::Fluid {
                return 1.0;
            }
            let f = input.face[j];
            let d = input.pairs.d[k];
            // Distance of particle i in front of j's face: n · (r_i − r_j) − depth_j.
            let di = -(f.normal[0] * d[0] + f.normal[1] * d[1]) - f.depth;
            (1.0 + f.depth / di.max(0.5 * input.l0)).min(beta_max)
        }
    }
}

/// What one prediction did.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct ViscosityStats {
    /// ν Δt 2d/(λ n⁰) max_i Σ_j w_ij, the explicit scheme's stability number.
    pub stability_number: Real,
    /// Sub-steps taken (1 unless an explicit scheme had to split the step).
    pub substeps: u32,
    /// Solver statistics of the x and y systems (Crank–Nicolson).
    pub solves: [Option<SolveStats>; 2],
}

#[derive(Clone, Debug, Error, PartialEq)]
pub enum ViscosityError {
    #[error(
        "explicit viscosity is unstable: ν Δt 2d/(λ n⁰) Σw = {number:.3} > 1 at Δt = {dt:.3e} s; use `crank_nicolson`, `on_unstable = \"substep\"`, or a smaller Δt"
    )]
    Unstable { number: Real, dt: Real },
    #[error("viscosity system ({component}): {source}")]
    Solver {
        component: &'static str,
        #[source]
        source: SolveError,
    },
}

/// A scheme that turns uⁿ into u* for the fluid particles.
pub trait Viscosity: Send {
    fn name(&self) -> &'static str;
    /// Whether the scheme reads pairs at tⁿ (the caller refreshes them only then).
    fn needs_pairs(&self) -> bool;
    /// Write u* of every fluid particle into `out` (others: their velocity).
    fn predict(
        &mut self,
        input: &PredictorInput,
        out: &mut [Vector],
    ) -> Result<ViscosityStats, ViscosityError>;
}

crate::axis! {
    /// Viscosity scheme (used only when the scene names the `viscosity` effect).
    #[derive(Clone, Copy, Debug, PartialEq)]
    pub enum ViscosityConfig: tagged "viscosity scheme (only when the scene names the viscosity effect)" {
        None(NoViscosity),
        Explicit(ExplicitParams),
        CrankNicolson(CrankNicolsonParams),
    }
    build Viscosity
}

impl ViscosityConfig {
    /// The wall model of the schemes that have one.
    pub fn wall(&self) -> Option<WallModel> {
        match self {
            ViscosityConfig::None(_) => None,
            ViscosityConfig::Explicit(p) => Some(p.wall),
            ViscosityConfig::CrankNicolson(p) => Some(p.wall),
        }
    }
}

/// Build the configured scheme.
pub fn build(cfg: &ViscosityConfig) -> Box<dyn Viscosity> {
    cfg.build()
}

/// ν Δt 2d/(λn⁰) Σ_j f_ij w_ij, largest over fluid particles.
pub fn stability_number(input: &PredictorInput, model: WallModel) -> Real {
    let c = input.nu * input.dt * input.laplacian_coef;
    crate::par::max(input.vel.len(), |i| {
        if input.kind[i] != Kind::Fluid {
            return 0.0;
        }
        let mut s = 0.0;
        for k in input.pairs.range(i) {
            s += wall_factor(model, input, k, input.pairs.j[k] as usize) * input.pairs.w_lap()[k];
        }
        c * s
    })
    .max(0.0)
}

#[cfg(test)]
mod tests;

//! A variant: one combination of the four numerical axes, chosen by name.

use crate::kernel::KernelChoice;
use crate::linsolve::{IterativeParams, SolverConfig};
use serde::{Deserialize, Serialize};

/// One solver combination (a file in `variants/`).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct VariantConfig {
    /// Short name used in reports.
    pub name: String,
    /// One line on what this combination is for.
    #[serde(default)]
    pub description: String,
    /// Weight function: `standard`, `quadratic` or `wendland`.
    pub kernel: KernelChoice,
    #[serde(default)]
    pub radii: RadiiConfig,
    pub free_surface: FreeSurfaceConfig,
    pub viscosity: ViscosityConfig,
    pub pressure: PressureConfig,
    #[serde(default)]
    pub neighbours: NeighbourConfig,
}

fn r21() -> f64 {
    2.1
}
fn r31() -> f64 {
    3.1
}

/// Effective radii in units of l0 (Koshizuka & Oka 1996 defaults).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RadiiConfig {
    /// Radius of the particle number density, in l0. Default 2.1.
    #[serde(default = "r21")]
    pub number_density: f64,
    /// Radius of the pressure gradient, in l0. Default 2.1.
    #[serde(default = "r21")]
    pub gradient: f64,
    /// Radius of the Laplacian (pressure and viscosity), in l0. Default 3.1.
    /// Larger radii smooth the pressure but widen the matrix.
    #[serde(default = "r31")]
    pub laplacian: f64,
}

impl Default for RadiiConfig {
    fn default() -> Self {
        Self {
            number_density: 2.1,
            gradient: 2.1,
            laplacian: 3.1,
        }
    }
}

fn beta_default() -> f64 {
    0.97
}
fn count_ratio_default() -> f64 {
    0.8
}
fn asym_alpha_default() -> f64 {
    0.5
}

/// Free-surface detector (the Dirichlet condition p = 0 goes on the particles it flags).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum FreeSurfaceConfig {
    /// n_i < β n⁰ (Koshizuka & Oka 1996).
    NumberDensity {
        /// Threshold ratio β in (0, 1). Default 0.97; lower flags fewer particles.
        #[serde(default = "beta_default")]
        beta: f64,
    },
    /// N_i < ratio · N⁰, N the number of neighbours inside the number-density
    /// radius (Tanaka & Masunaga 2010).
    NeighbourCount {
        /// Threshold ratio in (0, 1). Default 0.8: it must separate a flat
        /// surface (8 of 12 lattice neighbours at 2.1 l0) from the particle
        /// diagonally inside a convex corner (10 of 12).
        #[serde(default = "count_ratio_default")]
        ratio: f64,
    },
    /// n_i < β n⁰ and an asymmetric neighbourhood, |Σ w_ij r_ij| / (n⁰ l0) >
    /// α · the value on a flat lattice surface (Khayyer, Gotoh & Shao 2009).
    Asymmetry {
        /// Number-density screening ratio in (0, 1). Default 0.97.
        #[serde(default = "beta_default")]
        beta: f64,
        /// Asymmetry threshold in (0, 1], relative to the flat-surface value. Default 0.5.
        #[serde(default = "asym_alpha_default")]
        alpha: f64,
    },
}

impl FreeSurfaceConfig {
    pub const NAMES: [&'static str; 3] = ["number_density", "neighbour_count", "asymmetry"];
    pub fn name(&self) -> &'static str {
        match self {
            FreeSurfaceConfig::NumberDensity { .. } => "number_density",
            FreeSurfaceConfig::NeighbourCount { .. } => "neighbour_count",
            FreeSurfaceConfig::Asymmetry { .. } => "asymmetry",
        }
    }
}

/// What an explicit viscosity step does beyond its stability limit.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum OnUnstable {
    /// Stop before the step with an error naming the limit.
    #[default]
    Refuse,
    /// Split the viscous update into enough equal sub-steps.
    Substep,
}

fn beta_max_default() -> f64 {
    8.0
}

/// How wall particles enter the viscous term.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum WallModel {
    /// Wall and dummy particles carry the wall's velocity (textbook code).
    /// Simple; adds drag near walls, as the zero velocity is used up to the
    /// Laplacian radius behind the face.
    Prescribed {},
    /// Velocity mirrored across the wall face (Morris, Fox & Zhu 1997): a
    /// solid particle at depth d_j behind the face enters the viscous term of
    /// a fluid particle at distance d_i in front of it with relative velocity
    /// β (u_i − U_wall), β = min(beta_max, 1 + d_j / max(d_i, l0/2)): linear
    /// extrapolation of the velocity through the face.
    Mirror {
        /// Upper bound of β. Default 8 (no bound for the layers a 3.1 l0
        /// radius reaches); Morris et al. used 1.5 for particles that may
        /// approach the wall closely.
        #[serde(default = "beta_max_default")]
        beta_max: f64,
    },
}

impl Default for WallModel {
    fn default() -> Self {
        WallModel::Prescribed {}
    }
}

fn cn_solver_default() -> SolverConfig {
    SolverConfig::Cg(IterativeParams {
        rel_tol: 1e-10,
        max_iter: 1000,
    })
}

/// Viscosity scheme (used only when the scene names the `viscosity` effect).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ViscosityConfig {
    /// No viscous term even if the scene asks for one (recorded as such).
    None {},
    /// Forward Euler with the Laplacian model (Koshizuka & Oka 1996).
    Explicit {
        #[serde(default)]
        on_unstable: OnUnstable,
        /// How walls enter the viscous term. Default `prescribed`.
        #[serde(default)]
        wall: WallModel,
    },
    /// Crank–Nicolson, one SPD system per velocity component (Yulianto 2023 eq. 10, corrected).
    CrankNicolson {
        /// Solver of the viscous systems. Default CG, rel_tol 1e-10.
        #[serde(default = "cn_solver_default")]
        solver: SolverConfig,
        /// How walls enter the viscous term. Default `prescribed`.
        #[serde(default)]
        wall: WallModel,
    },
}

impl ViscosityConfig {
    pub const NAMES: [&'static str; 3] = ["none", "explicit", "crank_nicolson"];
    pub fn name(&self) -> &'static str {
        match self {
            ViscosityConfig::None {} => "none",
            ViscosityConfig::Explicit { .. } => "explicit",
            ViscosityConfig::CrankNicolson { .. } => "crank_nicolson",
        }
    }
}

fn relaxation_default() -> f64 {
    0.2
}
fn compressibility_default() -> f64 {
    0.45e-9
}
fn yes() -> bool {
    true
}

/// The source term of the pressure Poisson equation.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum SourceTerm {
    /// γ (ρ/Δt²)(n* − n⁰)/n⁰ (Koshizuka & Oka 1996; textbook code). Known to
    /// produce large spurious pressure oscillations in still water.
    #[default]
    NumberDensity,
    /// γ (ρ/Δt²)(n* − n⁰)/n⁰ − (1 − γ)(ρ/Δt) ⟨∇·u*⟩: the velocity divergence
    /// (eq. 6) with a small number-density correction (Tanaka & Masunaga
    /// 2010; Lee et al. 2011; PolyMPS's `IMPLICIT_PND_DIVU`). Use a small γ
    /// (`relaxation`, 0.01–0.05).
    Mixed,
}

/// The pair term of the pressure gradient,
/// ⟨∇p⟩_i = d/n⁰ Σ_j (p_j − b_ij) r_ij/|r_ij|² w_ij.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum GradientForm {
    /// b_ij = p̂_i, the minimum over i's neighbourhood (Koshizuka et al.
    /// 1998): every pair repels; not momentum-conserving.
    #[default]
    Minimum,
    /// b_ij = −p_i, the pair term p_i + p_j (the symmetric SPH-like form, as
    /// in Suzuki et al. 2007's Hamiltonian MPS): pair forces are equal and
    /// opposite, so momentum is conserved; repulsive while p ≥ 0.
    Symmetric,
    /// b_ij = p_i, the plain difference p_j − p_i: exact for linear fields
    /// on any symmetric stencil, no repulsion (prone to clustering).
    Difference,
}

impl GradientForm {
    /// Name as written in variant files.
    pub fn name(self) -> &'static str {
        match self {
            GradientForm::Minimum => "minimum",
            GradientForm::Symmetric => "symmetric",
            GradientForm::Difference => "difference",
        }
    }
}

/// The pressure Poisson equation and its solver.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PressureConfig {
    /// Source term: `number_density` (default) or `mixed`.
    #[serde(default)]
    pub source: SourceTerm,
    /// Pair term of the gradient: `minimum` (default), `symmetric` or `difference`.
    #[serde(default)]
    pub gradient: GradientForm,
    /// Relaxation coefficient γ of the source term, γ (ρ/Δt²)(n* − n⁰)/n⁰.
    /// Default 0.2 (textbook code); 1 is the undamped original. With the
    /// `mixed` source it weights the number-density part (use 0.01–0.05).
    #[serde(default = "relaxation_default")]
    pub relaxation: f64,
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

fn skin_default() -> f64 {
    0.6
}
fn sort_every_default() -> u32 {
    50
}

/// Neighbour search settings (cost only). Results do not depend on the
/// skin at all (the re-sort uses cells of a fixed size); `sort_every`
/// changes the order of particles in memory, so sums' round-off.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct NeighbourConfig {
    /// Verlet skin in units of l0: the candidate list is rebuilt once a
    /// particle has moved half of it. Default 0.6: on the hydraulic jump
    /// (h0 = 10 m, l0 = 0.1, `fast`) the first 10 s ran in 172 s against
    /// 189 s with 0.3, bit-identical (the jet moves the fastest particle
    /// 0.2 l0 a step, so 0.3 rebuilt the list every step).
    #[serde(default = "skin_default")]
    pub skin: f64,
    /// Re-sort particles by cell every this many steps (0 = never). Default 50.
    #[serde(default = "sort_every_default")]
    pub sort_every: u32,
}

impl Default for NeighbourConfig {
    fn default() -> Self {
        Self {
            skin: skin_default(),
            sort_every: sort_every_default(),
        }
    }
}

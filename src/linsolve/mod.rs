//! Sparse symmetric positive-definite solvers for the pressure Poisson
//! equation and the implicit viscosity systems.
//!
//! Every solver follows one life cycle (after diffsol and faer): it is given
//! a matrix and a right-hand side, notices by itself whether the sparsity
//! pattern changed since the last call (and keeps its symbolic work when it
//! did not), and returns typed statistics or a typed error carrying the
//! numbers. faer is used only in [`cholesky`]. A solver is one file (the
//! solver and its parameter type) plus one line in [`SolverConfig`].

mod cg;
mod cholesky;
mod csr;
mod deflation;
mod envelope;
mod iccg;
mod team;

pub use cg::{Cg, CgParams};
pub use cholesky::{Cholesky, CholeskyParams};
pub use csr::{gather_dot, row_pointers, CsrMatrix};
pub use iccg::{Factor, Ic0, Iccg, IccgParams, MDIC_OMEGA};

use crate::choice::{Param, Range};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// A linear solver for symmetric positive-definite systems A x = b.
pub trait LinearSolver: Send {
    /// Name as written in variant files.
    fn name(&self) -> &'static str;
    /// Solve `a x = b`. `x` holds the initial guess on entry (iterative
    /// solvers warm-start from it; direct solvers ignore it).
    fn solve(&mut self, a: &CsrMatrix, b: &[f64], x: &mut [f64]) -> Result<SolveStats, SolveError>;
}

/// What one solve did.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct SolveStats {
    /// Unknowns.
    pub n: usize,
    /// Stored non-zeros of the matrix.
    pub nnz: usize,
    /// Krylov iterations (0 for a direct solve).
    pub iterations: u32,
    /// ‖b − A x‖₂ / ‖b‖₂ of the returned x, recomputed from scratch.
    pub rel_residual: f64,
    /// Preconditioner build or factorisation, seconds.
    pub setup_seconds: f64,
    /// Iterations or triangular solves, seconds.
    pub solve_seconds: f64,
    /// The symbolic analysis of the previous call was reused.
    pub symbolic_reused: bool,
}

/// Why a solve failed.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum SolveError {
    #[error("{solver}: matrix is not positive definite (pivot {pivot:.3e} at row {row})")]
    NotPositiveDefinite {
        solver: &'static str,
        row: usize,
        pivot: f64,
    },
    #[error(
        "{solver}: no convergence after {iterations} iterations (relative residual {rel_residual:.3e} > {rel_tol:.1e})"
    )]
    NoConvergence {
        solver: &'static str,
        iterations: u32,
        rel_residual: f64,
        rel_tol: f64,
    },
    #[error("{solver}: non-finite value in the {what}")]
    NonFinite {
        solver: &'static str,
        what: &'static str,
    },
    #[error("{solver}: {message}")]
    Backend {
        solver: &'static str,
        message: String,
    },
}

/// Stopping rule of an iterative solve (what [`cg::pcg`] reads).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IterativeParams {
    /// Stop when ‖b − A x‖₂ ≤ rel_tol ‖b‖₂.
    pub rel_tol: f64,
    /// Give up (with an error) after this many iterations.
    pub max_iter: u32,
}

/// The parameters every iterative solver shares, as the listing shows them.
pub(crate) const REL_TOL: Param = Param::number(
    "rel_tol",
    "",
    Range::Open(0.0, 1.0),
    "stop when |b - Ax| <= rel_tol |b|; looser is faster and less accurate",
);
pub(crate) const MAX_ITER: Param = Param::number(
    "max_iter",
    "",
    Range::AtLeast(1.0),
    "give up with an error after this many iterations",
);

crate::axis! {
    /// A linear solver chosen by name in a variant file (`solver = { kind = ... }`).
    #[derive(Clone, Copy, Debug, PartialEq)]
    pub enum SolverConfig: tagged "linear solver of an SPD system" {
        Cg(CgParams),
        Iccg(IccgParams),
        Cholesky(CholeskyParams),
    }
    build LinearSolver
}

/// ‖b − A x‖₂ / ‖b‖₂, with `r` as scratch (length n). Returns 0 when b = 0 and x = 0.
pub fn relative_residual(a: &CsrMatrix, b: &[f64], x: &[f64], r: &mut [f64]) -> f64 {
    a.residual(b, x, r);
    let nb = crate::par::dot(b, b).sqrt();
    let nr = crate::par::dot(r, r).sqrt();
    if nb == 0.0 {
        nr
    } else {
        nr / nb
    }
}

#[cfg(test)]
mod tests;

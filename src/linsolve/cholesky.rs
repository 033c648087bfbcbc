//! Direct sparse Cholesky through faer (the only module that touches faer).

use super::{relative_residual, CsrMatrix, LinearSolver, SolveError, SolveStats};
use crate::choice::{Build, Choice, ChoiceInfo};
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky,
    SymmetricOrdering,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};
use std::time::Instant;

/// Direct sparse LLᵀ factorisation (faer 0.24: AMD fill-reducing ordering,
/// simplicial or supernodal by faer's own flop heuristic).
///
/// The symbolic analysis (ordering, elimination tree, fill pattern) is kept
/// and reused while the sparsity pattern is unchanged; in an MPS run the
/// pattern changes almost every step, so most steps pay for it. Exact to
/// rounding, no tolerance; serial (faer's parallel numeric factorisation was
/// slower on 2 cores, NUMERICS.md).
pub struct Cholesky {
    pattern_ptr: Vec<u32>,
    pattern_col: Vec<u32>,
    symbolic: Option<SymbolicCholesky<u32>>,
    l_values: Vec<f64>,
    mem: MemBuffer,
    scratch: Vec<f64>,
}

impl Default for Cholesky {
    fn default() -> Self {
        Self::new()
    }
}

impl Cholesky {
    pub fn new() -> Self {
        Self {
            pattern_ptr: Vec::new(),
            pattern_col: Vec::new(),
            symbolic: None,
            l_values: Vec::new(),
            mem: MemBuffer::new(StackReq::empty()),
            scratch: Vec::new(),
        }
    }

    fn same_pattern(&self, a: &CsrMatrix) -> bool {
        self.symbolic.is_some() && self.pattern_ptr == a.row_ptr && self.pattern_col == a.col
    }
}

fn backend(e: impl std::fmt::Debug) -> SolveError {
    SolveError::Backend {
        solver: "cholesky",
        message: format!("{e:?}"),
    }
}

impl Cholesky {
    /// Symbolic analysis alone (ordering, elimination tree, fill pattern), for benchmarks.
    pub fn analyse(&mut self, a: &CsrMatrix) -> Result<(), SolveError> {
        let sym = SymbolicSparseColMatRef::<u32>::new_checked(a.n, a.n, &a.row_ptr, None, &a.col);
        let symbolic = factorize_symbolic_cholesky(
            sym,
            Side::Lower,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams::default(),
        )
        .map_err(backend)?;
        self.pattern_ptr.clone_from(&a.row_ptr);
        self.pattern_col.clone_from(&a.col);
        self.symbolic = Some(symbolic);
        Ok(())
    }

    /// Factorise `a` (symbolic analysis reused while the pattern is
    /// unchanged); returns whether it was reused. [`Self::solve_in_place`]
    /// then solves with the factor as often as needed.
    pub fn factorise(&mut self, a: &CsrMatrix) -> Result<bool, SolveError> {
        let reused = self.same_pattern(a);
        if !reused {
            self.analyse(a)?;
        }
        let sym = SymbolicSparseColMatRef::<u32>::new_checked(a.n, a.n, &a.row_ptr, None, &a.col);
        let symbolic = self.symbolic.as_ref().expect("symbolic set above");
        let req = symbolic
            .factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default())
            .or(symbolic.solve_in_place_scratch::<f64>(1, Par::Seq));
        if self.mem.len() < req.unaligned_bytes_required() + 64 {
            self.mem = MemBuffer::new(req);
        }
        self.l_values.resize(symbolic.len_val(), 0.0);
        let mat = SparseColMatRef::new(sym, &a.val);
        let stack = MemStack::new(&mut self.mem);
        symbolic
            .factorize_numeric_llt(
                &mut self.l_values,
                mat,
                Side::Lower,
                LltRegularization::default(),
                Par::Seq,
                stack,
                Default::default(),
            )
            .map_err(|e| match e {
                faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot { index } => {
                    SolveError::NotPositiveDefinite {
                        solver: "cholesky",
                        row: index,
                        pivot: f64::NAN,
                    }
                }
            })?;
        Ok(reused)
    }

    /// x ← A⁻¹ x with the last factor.
    pub fn solve_in_place(&mut self, x: &mut [f64]) {
        let symbolic = self.symbolic.as_ref().expect("factorise first");
        let llt: LltRef<'_, u32, f64> = LltRef::new(symbolic, &self.l_values);
        let stack = MemStack::new(&mut self.mem);
        let n = x.len();
        llt.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(x, n, 1),
            Par::Seq,
            stack,
        );
    }
}

/// Parameters of the direct solver (`kind = "cholesky"`): none.
#[derive(Clone, Copy, Debug, Default, serde::Serialize, serde::Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CholeskyParams {}

impl Choice for CholeskyParams {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "cholesky",
        summary: "direct sparse LL^T (faer, AMD ordering; symbolic analysis reused while the pattern is unchanged)",
        reference: "faer 0.24; Amestoy, Davis & Duff 1996 (AMD)",
        params: &[],
    };
}

impl Build<dyn LinearSolver> for CholeskyParams {
    fn build(&self) -> Box<dyn LinearSolver> {
        Box::new(Cholesky::new())
    }
}

impl LinearSolver for Cholesky {
    fn name(&self) -> &'static str {
        CholeskyParams::INFO.name
    }

    fn solve(&mut self, a: &CsrMatrix, b: &[f64], x: &mut [f64]) -> Result<SolveStats, SolveError> {
        let n = a.n;
        if b.iter().any(|v| !v.is_finite()) {
            return Err(SolveError::NonFinite {
                solver: "cholesky",
                what: "right-hand side",
            });
        }
        let t0 = Instant::now();
        let reused = self.factorise(a)?;
        let setup_seconds = t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        x.copy_from_slice(b);
        self.solve_in_place(x);
        let solve_seconds = t1.elapsed().as_secs_f64();
        self.scratch.resize(n, 0.0);
        let rel_residual = relative_residual(a, b, x, &mut self.scratch);
        if !rel_residual.is_finite() {
            return Err(SolveError::NonFinite {
                solver: "cholesky",
                what: "solution",
            });
        }
        Ok(SolveStats {
            n,
            nnz: a.nnz(),
            iterations: 0,
            rel_residual,
            setup_seconds,
            solve_seconds,
            symbolic_reused: reused,
        })
    }
}

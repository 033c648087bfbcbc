use super::cg::{pcg, PcgWork};
use super::deflation::Deflation;
use super::{relative_residual, CsrMatrix, IterativeParams, LinearSolver, SolveError, SolveStats};
use crate::choice::{Build, Choice, ChoiceInfo, Param, Range};
use crate::par::DisjointWriter;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Strength threshold of the deflation's aggregates: a neighbour is strong
/// when |a_ij| ≥ this times the row's largest off-diagonal. With the
/// standard weight at re = 3.1 l0 that keeps the neighbours within about
/// 1.4 l0, about 9 rows per aggregate. Measured on the MPS-Basic dam break
/// (l0 = 5 mm, 7 354 unknowns, 100 steps, 1 thread): θ = 0.1 / 0.25 / 0.5 /
/// 0.8 gave 274 / 458 / 808 / 1216 aggregates and 18.8 / 15.6 / 12.1 / 11.6
/// iterations (49.3 without deflation); 0.5 was the cheapest per step.
const DEFLATION_STRENGTH: f64 = 0.5;

/// Parameters of IC(0)-preconditioned CG (`kind = "iccg"`).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct IccgParams {
    /// Stop when ‖b − A x‖₂ ≤ rel_tol ‖b‖₂. Default 1e-8.
    pub rel_tol: f64,
    /// Give up (with an error) after this many iterations. Default 5000.
    pub max_iter: u32,
    /// Ranges the rows are cut into: 1 is the classic IC(0) in the
    /// matrix's order; more ranges (a separator along each cut eliminated
    /// last, see [`Ic0`]) let the factorisation and the triangular solves
    /// run in parallel, with nothing dropped. A fixed number, so results do
    /// not depend on the thread count. Default 1. (Called `blocks` before
    /// the cut replaced block-Jacobi; old files and run records still read.)
    #[serde(alias = "blocks")]
    pub ranges: usize,
    /// Add subdomain deflation (deflated PCG, see [`super::deflation`]): a coarse
    /// space on aggregates of the matrix graph. Default false.
    pub deflation: bool,
    /// Factorise a sparsified copy of the matrix: off-diagonal entries with
    /// |a_ij| < drop · max_k |a_ik| are left out and added to the diagonal
    /// (row sums kept, so the copy stays an SPD M-matrix). CG still
    /// iterates on the full matrix; only the preconditioner is cheaper
    /// (fewer entries to factorise and sweep). 0 keeps every entry.
    /// Default 0.
    pub drop: f64,
}

impl Default for IccgParams {
    fn default() -> Self {
        Self {
            rel_tol: 1e-8,
            max_iter: 5000,
            ranges: 1,
            deflation: false,
            drop: 0.0,
        }
    }
}

impl IccgParams {
    pub fn iterative(&self) -> IterativeParams {
        IterativeParams {
            rel_tol: self.rel_tol,
            max_iter: self.max_iter,
        }
    }
}

impl Choice for IccgParams {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "iccg",
        summary: "CG preconditioned by incomplete Cholesky IC(0), cut into ranges by a separator",
        reference: "Meijerink & van der Vorst 1977, Math. Comp. 31:148; George 1973 (nested dissection)",
        params: &[
            super::REL_TOL,
            super::MAX_ITER,
            Param::number(
                "ranges",
                "",
                Range::Closed(1.0, 1024.0),
                "rows cut into this many ranges factorised in parallel (a separator goes last); results depend on it, not on threads",
            ),
            Param::number(
                "drop",
                "",
                Range::Closed(0.0, 0.99),
                "factorise only entries with |a_ij| >= drop x the row's largest (the rest lumped on the diagonal): a cheaper preconditioner",
            ),
            Param::value(
                "deflation",
                "add a coarse correction on aggregates of the matrix graph (deflated PCG; Nicolaides 1987, Saad et al. 2000): fewer iterations, each a little dearer",
            ),
        ],
    };
}

impl Build<dyn LinearSolver> for IccgParams {
    fn build(&self) -> Box<dyn LinearSolver> {
        Box::new(Iccg::new(*self))
    }
}

/// Incomplete Cholesky factor with zero fill, IC(0): A ≈ L Lᵀ with L on the
/// lower-triangular pattern of A (Meijerink & van der Vorst 1977). Exists
/// for every M-matrix, which the MPS Laplacian with Dirichlet rows removed
/// is.
///
/// Parallel by a one-level nested dissection (George 1973): the rows are
/// cut into `ranges` ranges of equal non-zeros, and every row with a
/// neighbour in an earlier range joins a separator that is eliminated last.
/// No two ranges are then coupled, so they factorise and solve in parallel,
/// and the separator (the rows along the cuts, a few per cent) runs alone.
/// Unlike block-Jacobi IC(0) nothing is dropped: it is the complete IC(0)
/// of the reordered matrix, so the cuts need not be where the interface is
/// short. Off-diagonal values are stored in f32 (halving the memory
/// traffic of the triangular solves); the pivots are computed and kept in
/// f64. Results depend on `ranges`, never on the thread count.
#[derive(Default, Clone, Debug)]
pub struct Ic0 {
    n: usize,
    /// Row ranges of the cut (original numbering): range b is
    /// `starts[b]..starts[b + 1]`.
    starts: Vec<usize>,
    /// Separator membership of each row, and whether a range row has
    /// separator rows among its earlier columns.
    shape: Vec<RowShape>,
    /// Elimination order: each range's other rows ascending, range by
    /// range, then the separator ascending.
    order: Vec<u32>,
    /// Position of each row in `order`.
    position: Vec<u32>,
    /// Range b eliminates positions `first[b]..first[b + 1]`; the separator
    /// holds `first[blocks]..n`.
    first: Vec<usize>,
    /// Strictly lower part of L by positions; columns are original row
    /// numbers, in elimination order.
    l_ptr: Vec<u32>,
    l_col: Vec<u32>,
    l_val: Vec<f32>,
    /// Strictly upper part of Lᵀ (= L by columns), by positions.
    u_ptr: Vec<u32>,
    u_col: Vec<u32>,
    u_val: Vec<f32>,
    /// 1 / L_pp by positions.
    inv_diag: Vec<f64>,
    u_fill: Vec<u32>,
    /// Dense work rows of the factorisation, one per range (over its rows)
    /// and one over all rows for the separator (reused).
    markers: Vec<Vec<f64>>,
}

/// Where a row stands in the cut.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
enum RowShape {
    /// In a range, with no separator row among its earlier columns.
    #[default]
    Clear,
    /// In a range, next to separator rows of its range.
    NearSeparator,
    /// In the separator.
    Separator,
}

/// Visit the lower part of row `i` (sorted columns `cols`) in the
/// elimination order, as indices into the row: rows outside the separator
/// keep their earlier non-separator columns (all in their own range);
/// separator rows take every non-separator column, then the earlier
/// separator columns.
#[inline(always)]
fn for_lower(cols: &[u32], i: usize, shape: &[RowShape], mut visit: impl FnMut(usize)) {
    let below = cols.partition_point(|&j| (j as usize) < i);
    let separator = |j: u32| shape[j as usize] == RowShape::Separator;
    if shape[i] == RowShape::Clear {
        // The common case: no separator row among the earlier columns.
        for k in 0..below {
            visit(k);
        }
    } else if separator(i as u32) {
        for (k, &j) in cols.iter().enumerate() {
            if !separator(j) {
                visit(k);
            }
        }
        for (k, &j) in cols[..below].iter().enumerate() {
            if separator(j) {
                visit(k);
            }
        }
    } else {
        for (k, &j) in cols[..below].iter().enumerate() {
            if !separator(j) {
                visit(k);
            }
        }
    }
}

impl Ic0 {
    /// Factorise `a` (sorted rows, symmetric) cut into `ranges` ranges. Reuses the buffers.
    pub fn factorise(&mut self, a: &CsrMatrix, ranges: usize) -> Result<(), SolveError> {
        let n = a.n;
        self.n = n;
        let nb = ranges.clamp(1, n.max(1));
        self.cut(a, nb);
        let separator = self.separator();
        let (order, position, shape) = (&self.order, &self.position, &self.shape);
        // Row lengths of L by positions.
        let nnz = super::row_pointers(&mut self.l_ptr, n, |p| {
            let i = order[p] as usize;
            let mut count = 0;
            for_lower(a.row(i).0, i, shape, |_| count += 1);
            count
        });
        self.l_col.resize(nnz, 0);
        self.l_val.resize(nnz, 0.0);
        self.inv_diag.resize(n, 0.0);
        self.markers.resize(nb + 1, Vec::new());
        let (starts, first, l_ptr) = (&self.starts, &self.first, &self.l_ptr);
        let (ranges, sep_marker) = self.markers.split_at_mut(nb);
        let (wc, wv, wd) = (
            DisjointWriter::new(&mut self.l_col),
            DisjointWriter::new(&mut self.l_val),
            DisjointWriter::new(&mut self.inv_diag),
        );
        // The ranges in parallel: a range's rows reach only its own rows.
        let failure = ranges
            .par_iter_mut()
            .enumerate()
            .map(|(b, marker)| -> Result<(), SolveError> {
                let (p0, p1) = (first[b], first[b + 1]);
                let (e0, e1) = (l_ptr[p0] as usize, l_ptr[p1] as usize);
                // SAFETY: ranges own disjoint position ranges and entry ranges.
                let (col, val, inv) =
                    unsafe { (wc.slice(e0..e1), wv.slice(e0..e1), wd.slice(p0..p1)) };
                let lo = starts[b];
                marker.clear();
                marker.resize(starts[b + 1] - lo, 0.0);
                factorise_rows(
                    a,
                    order,
                    position,
                    shape,
                    l_ptr,
                    p0..p1,
                    e0,
                    p0,
                    lo,
                    col,
                    val,
                    inv,
                    marker,
                )
            })
            .enumerate()
            .filter_map(|(b, r)| r.err().map(|e| (b, e)))
            // The first failing range (deterministic: by range index); a
            // reduction, so the happy path allocates nothing.
            .min_by_key(|(b, _)| *b)
            .map(|(_, e)| e);
        if let Some(e) = failure {
            return Err(e);
        }
        // The separator, alone: its rows reach every range.
        let marker = &mut sep_marker[0];
        marker.resize(n, 0.0);
        factorise_rows(
            a,
            order,
            position,
            shape,
            l_ptr,
            separator,
            0,
            0,
            0,
            &mut self.l_col,
            &mut self.l_val,
            &mut self.inv_diag,
            marker,
        )?;
        self.transpose();
        Ok(())
    }

    /// The elimination order of the last factorisation (original rows; the
    /// separator last).
    pub fn elimination_order(&self) -> &[u32] {
        &self.order
    }

    /// Rows in the separator (for profiling).
    pub fn separator_len(&self) -> usize {
        self.separator().len()
    }

    /// Positions of the separator: after every range's.
    fn separator(&self) -> std::ops::Range<usize> {
        self.first.last().copied().unwrap_or(0)..self.n
    }

    /// Ranges of equal non-zeros, the separator and the elimination order.
    fn cut(&mut self, a: &CsrMatrix, nb: usize) {
        let n = a.n;
        let nnz = a.nnz() as u64;
        self.starts.clear();
        self.starts.push(0);
        for k in 1..nb {
            let target = k as u64 * nnz / nb as u64;
            let s = a.row_ptr[..n].partition_point(|&e| (e as u64) < target);
            let last = *self.starts.last().unwrap();
            self.starts.push(s.max(last));
        }
        self.starts.push(n);
        self.shape.resize(n, RowShape::Clear);
        let starts = &self.starts;
        let ws = DisjointWriter::new(&mut self.shape);
        (0..nb).into_par_iter().for_each(|b| {
            let (lo, hi) = (starts[b], starts[b + 1]);
            // SAFETY: ranges are disjoint.
            let shape = unsafe { ws.slice(lo..hi) };
            // Sorted rows: a row's first column is its smallest.
            let first_col = |i: usize| a.row(i).0.first().map_or(i, |&j| j as usize);
            let mut last_sep = None;
            for i in lo..hi {
                let sep = b > 0 && first_col(i) < lo;
                shape[i - lo] = if sep {
                    last_sep = Some(i);
                    RowShape::Separator
                } else {
                    RowShape::Clear
                };
            }
            // A range row reaches separator rows of its range only if its
            // first column is at or before the last of them.
            if let Some(last) = last_sep {
                for i in lo..hi {
                    if shape[i - lo] == RowShape::Clear && first_col(i) <= last {
                        shape[i - lo] = RowShape::NearSeparator;
                    }
                }
            }
        });
        self.order.clear();
        self.first.clear();
        let sep = |i: &usize| self.shape[*i] == RowShape::Separator;
        for b in 0..nb {
            self.first.push(self.order.len());
            self.order.extend(
                (starts[b]..starts[b + 1])
                    .filter(|i| !sep(i))
                    .map(|i| i as u32),
            );
        }
        self.first.push(self.order.len());
        self.order.extend((0..n).filter(sep).map(|i| i as u32));
        self.position.resize(n, 0);
        for (p, &i) in self.order.iter().enumerate() {
            self.position[i as usize] = p as u32;
        }
    }

    /// Lᵀ by positions: each range's own entries in parallel, then the
    /// separator rows' entries (which reach every range) in order, so every
    /// row of Lᵀ lists its columns in elimination order.
    fn transpose(&mut self) {
        let n = self.n;
        let nb = self.starts.len() - 1;
        let nnz = self.l_col.len();
        let separator = self.separator();
        self.u_ptr.clear();
        self.u_ptr.resize(n + 1, 0);
        let (first, l_ptr, l_col, position) =
            (&self.first, &self.l_ptr, &self.l_col, &self.position);
        {
            let wu = DisjointWriter::new(&mut self.u_ptr);
            (0..nb).into_par_iter().for_each(|b| {
                let (p0, p1) = (first[b], first[b + 1]);
                // SAFETY: range b's columns are its own positions, so it
                // counts into u_ptr[p0 + 1..p1 + 1] only.
                let counts = unsafe { wu.slice(p0 + 1..p1 + 1) };
                for &j in &l_col[l_ptr[p0] as usize..l_ptr[p1] as usize] {
                    counts[position[j as usize] as usize - p0] += 1;
                }
            });
        }
        for &j in &l_col[l_ptr[separator.start] as usize..] {
            self.u_ptr[position[j as usize] as usize + 1] += 1;
        }
        for p in 0..n {
            self.u_ptr[p + 1] += self.u_ptr[p];
        }
        self.u_col.resize(nnz, 0);
        self.u_val.resize(nnz, 0.0);
        self.u_fill.clear();
        self.u_fill.extend_from_slice(&self.u_ptr[..n]);
        let (order, l_val, u_ptr) = (&self.order, &self.l_val, &self.u_ptr);
        let scatter = |q: usize, uc: &mut [u32], uv: &mut [f32], fill: &mut [u32], p0, e0| {
            for k in l_ptr[q] as usize..l_ptr[q + 1] as usize {
                let p = position[l_col[k] as usize] as usize - p0;
                let slot = fill[p] as usize - e0;
                uc[slot] = order[q];
                uv[slot] = l_val[k];
                fill[p] += 1;
            }
        };
        {
            let (wc, wv, wf) = (
                DisjointWriter::new(&mut self.u_col),
                DisjointWriter::new(&mut self.u_val),
                DisjointWriter::new(&mut self.u_fill),
            );
            (0..nb).into_par_iter().for_each(|b| {
                let (p0, p1) = (first[b], first[b + 1]);
                let (e0, e1) = (u_ptr[p0] as usize, u_ptr[p1] as usize);
                // SAFETY: range b's transposed entries live in u_ptr[p0]..u_ptr[p1]
                // and its fill cursors in u_fill[p0..p1]; ranges are disjoint.
                let (uc, uv, fill) =
                    unsafe { (wc.slice(e0..e1), wv.slice(e0..e1), wf.slice(p0..p1)) };
                for q in p0..p1 {
                    scatter(q, uc, uv, fill, p0, e0);
                }
            });
        }
        for q in separator {
            scatter(q, &mut self.u_col, &mut self.u_val, &mut self.u_fill, 0, 0);
        }
    }

    /// z = (L Lᵀ)⁻¹ r: the ranges in parallel and the separator alone,
    /// forward then backward.
    pub fn apply(&self, r: &[f64], z: &mut [f64]) {
        let n = self.n;
        assert!(r.len() >= n && z.len() >= n);
        let z = SharedSlice(z.as_mut_ptr());
        let nb = self.starts.len() - 1;
        // SAFETY (all four): z has n entries; see `sweep`.
        (0..nb)
            .into_par_iter()
            .for_each(|b| unsafe { self.forward(b, r, z) });
        unsafe { self.separator_sweeps(r, z) };
        (0..nb)
            .into_par_iter()
            .for_each(|b| unsafe { self.backward(b, z) });
    }

    /// Forward sweep over range b's own rows, reading r by original rows.
    /// # Safety
    /// As `sweep`.
    #[inline]
    unsafe fn forward(&self, b: usize, r: &[f64], z: SharedSlice) {
        for p in self.first[b]..self.first[b + 1] {
            self.sweep(p, *r.get_unchecked(self.order[p] as usize), z, self.lower());
        }
    }

    /// Backward sweep over range b's own rows.
    /// # Safety
    /// As `sweep`.
    #[inline]
    unsafe fn backward(&self, b: usize, z: SharedSlice) {
        for p in (self.first[b]..self.first[b + 1]).rev() {
            self.sweep(p, *z.0.add(self.order[p] as usize), z, self.upper());
        }
    }

    /// The separator's forward then backward sweep (alone, between the
    /// ranges' forward and backward sweeps).
    /// # Safety
    /// As `sweep`.
    unsafe fn separator_sweeps(&self, r: &[f64], z: SharedSlice) {
        let s = self.separator();
        for p in s.clone() {
            self.sweep(p, *r.get_unchecked(self.order[p] as usize), z, self.lower());
        }
        for p in s.rev() {
            self.sweep(p, *z.0.add(self.order[p] as usize), z, self.upper());
        }
    }

    /// L by rows: (row pointers, columns, values).
    #[inline(always)]
    fn lower(&self) -> Triangle<'_> {
        (&self.l_ptr, &self.l_col, &self.l_val)
    }

    /// Lᵀ by rows.
    #[inline(always)]
    fn upper(&self) -> Triangle<'_> {
        (&self.u_ptr, &self.u_col, &self.u_val)
    }

    /// z[order[p]] = (s − Σ_k L z) / L_pp over row p of `tri` (L or Lᵀ).
    ///
    /// # Safety
    /// `z` has at least n entries. While ranges run in parallel, position p
    /// belongs to one of them, and row p reaches (besides itself) only rows
    /// of its own range (already swept in this direction by the same
    /// thread) and separator rows (not written in this phase): nothing
    /// another thread writes.
    #[inline(always)]
    unsafe fn sweep(&self, p: usize, s: f64, z: SharedSlice, tri: Triangle) {
        let (ptr, col, val) = tri;
        let mut s = s;
        for k in *ptr.get_unchecked(p) as usize..*ptr.get_unchecked(p + 1) as usize {
            s -= *val.get_unchecked(k) as f64 * *z.0.add(*col.get_unchecked(k) as usize);
        }
        *z.0.add(*self.order.get_unchecked(p) as usize) = s * *self.inv_diag.get_unchecked(p);
    }
}

/// One triangle of the factor by rows: (row pointers, columns, values).
type Triangle<'a> = (&'a [u32], &'a [u32], &'a [f32]);

/// A raw view of the solution vector shared by the sweeps of several
/// threads (see `Ic0::sweep` for why their accesses never conflict).
#[derive(Clone, Copy)]
struct SharedSlice(*mut f64);
unsafe impl Send for SharedSlice {}
unsafe impl Sync for SharedSlice {}

/// IC(0) rows at positions `rows`, up-looking: L_ij = (a_ij − Σ_{m≺j} L_im
/// L_jm) / L_jj with j in elimination order, so every L_im with m ≺ j is
/// final when row j's entries are visited. `col`, `val` hold L's entries
/// from entry `e0` on and `inv` the pivots from position `q0` on; `marker`
/// is a zeroed dense row over original rows `lo..` (the reached ones).
#[allow(clippy::too_many_arguments)]
fn factorise_rows(
    a: &CsrMatrix,
    order: &[u32],
    position: &[u32],
    shape: &[RowShape],
    l_ptr: &[u32],
    rows: std::ops::Range<usize>,
    e0: usize,
    q0: usize,
    lo: usize,
    col: &mut [u32],
    val: &mut [f32],
    inv: &mut [f64],
    marker: &mut [f64],
) -> Result<(), SolveError> {
    for p in rows {
        let i = order[p] as usize;
        let (c, v) = a.row(i);
        let rs = l_ptr[p] as usize - e0;
        let mut len = 0;
        let aii = c.binary_search(&(i as u32)).map_or(0.0, |k| v[k]);
        for_lower(c, i, shape, |k| {
            let j = c[k];
            let pj = position[j as usize] as usize;
            let (ja, jb) = (l_ptr[pj] as usize - e0, l_ptr[pj + 1] as usize - e0);
            let mut s = 0.0f64;
            for e in ja..jb {
                // SAFETY: row pj precedes row p in the same part (range or
                // separator), so its entries lie in col/val, and its columns
                // are rows this part reaches, inside `marker`.
                unsafe {
                    s += *marker.get_unchecked(*col.get_unchecked(e) as usize - lo)
                        * *val.get_unchecked(e) as f64;
                }
            }
            let l = ((v[k] - s) * inv[pj - q0]) as f32;
            col[rs + len] = j;
            val[rs + len] = l;
            marker[j as usize - lo] = l as f64;
            len += 1;
        });
        debug_assert_eq!(rs + len, l_ptr[p + 1] as usize - e0);
        let mut sq = 0.0f64;
        for t in rs..rs + len {
            marker[col[t] as usize - lo] = 0.0;
            sq += val[t] as f64 * val[t] as f64;
        }
        let d = aii - sq;
        if !(d > 0.0) {
            return Err(SolveError::NotPositiveDefinite {
                solver: "iccg",
                row: i,
                pivot: d,
            });
        }
        inv[p - q0] = 1.0 / d.sqrt();
    }
    Ok(())
}

/// `out` = `a` without its weak off-diagonal entries (|a_ij| < drop ·
/// max_k≠i |a_ik|), each added to its row's diagonal. For a symmetric
/// matrix the kept pattern is not always symmetric (the row maxima differ),
/// so an entry is kept when it is strong in its row or in its column's row;
/// the copy stays symmetric, and lumping keeps an M-matrix an M-matrix.
pub(super) fn sparsify(a: &CsrMatrix, drop: f64, cut: &mut Vec<f64>, out: &mut CsrMatrix) {
    let n = a.n;
    cut.resize(n, 0.0);
    cut.par_iter_mut()
        .with_min_len(1024)
        .enumerate()
        .for_each(|(i, c)| *c = drop * a.max_off_diagonal(i));
    let cut: &[f64] = cut;
    let keep = |i: usize, j: u32, x: f64| j as usize == i || x.abs() >= cut[i].min(cut[j as usize]);
    out.n = n;
    let nnz = super::row_pointers(&mut out.row_ptr, n, |i| {
        let (c, v) = a.row(i);
        c.iter().zip(v).filter(|(&j, &x)| keep(i, j, x)).count() as u32
    });
    out.col.resize(nnz, 0);
    out.val.resize(nnz, 0.0);
    out.fill_rows(|i, oc, ov| {
        let (c, v) = a.row(i);
        let (mut k, mut lumped, mut diag_at) = (0, 0.0, 0);
        for (&j, &x) in c.iter().zip(v) {
            if keep(i, j, x) {
                if j as usize == i {
                    diag_at = k;
                }
                oc[k] = j;
                ov[k] = x;
                k += 1;
            } else {
                lumped += x;
            }
        }
        ov[diag_at] += lumped;
    });
}

/// CG preconditioned with IC(0) (Meijerink & van der Vorst 1977): the usual
/// MPS choice (the seed's "ICCG"). The factor is rebuilt every call, since
/// the matrix changes every step; with `ranges` = 1 the triangular solves
/// are serial.
pub struct Iccg {
    params: IccgParams,
    ic: Ic0,
    /// The sparsified copy factorised when `drop` > 0, and its row cuts.
    sparse: CsrMatrix,
    cut: Vec<f64>,
    work: PcgWork,
    deflation: Option<Deflation>,
}

impl Iccg {
    pub fn new(params: IccgParams) -> Self {
        Self {
            params,
            ic: Ic0::default(),
            sparse: CsrMatrix::default(),
            cut: Vec::new(),
            work: PcgWork::default(),
            deflation: params.deflation.then(Deflation::default),
        }
    }
}

impl LinearSolver for Iccg {
    fn name(&self) -> &'static str {
        IccgParams::INFO.name
    }
    fn solve(&mut self, a: &CsrMatrix, b: &[f64], x: &mut [f64]) -> Result<SolveStats, SolveError> {
        let t0 = Instant::now();
        if self.params.drop > 0.0 {
            sparsify(a, self.params.drop, &mut self.cut, &mut self.sparse);
            self.ic.factorise(&self.sparse, self.params.ranges)?;
        } else {
            self.ic.factorise(a, self.params.ranges)?;
        }
        if let Some(d) = self.deflation.as_mut() {
            d.build(a, DEFLATION_STRENGTH)?;
        }
        let setup_seconds = t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        let ic = &self.ic;
        let mut deflation = self.deflation.as_mut();
        if let Some(d) = deflation.as_deref_mut() {
            // The deflated start (Zᵀ r₀ = 0) from a finite guess.
            if x.iter().any(|v| !v.is_finite()) {
                x.iter_mut().for_each(|v| *v = 0.0);
            }
            d.correct_start(a, b, x);
        }
        let iterations = pcg(
            "iccg",
            a,
            b,
            x,
            &self.params.iterative(),
            &mut self.work,
            Some(|r: &[f64], z: &mut [f64]| {
                ic.apply(r, z);
                if let Some(d) = deflation.as_deref_mut() {
                    d.project(z);
                }
            }),
        )?;
        let solve_seconds = t1.elapsed().as_secs_f64();
        Ok(SolveStats {
            n: a.n,
            nnz: a.nnz(),
            iterations,
            rel_residual: relative_residual(a, b, x, &mut self.work.r),
            setup_seconds,
            solve_seconds,
            symbolic_reused: false,
        })
    }
}

use super::cg::{pcg, PcgWork, TeamPrecond};
use super::csr::gather_dot;
use super::deflation::{Deflation, DeflationView};
use super::team::{self, Team};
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
    /// Which incomplete factor: `ic0` (the full IC(0)), `dic` (diagonal
    /// incomplete Cholesky: only the pivots are modified, the off-diagonal
    /// entries are A's) or `mdic` (DIC with pivots that keep A's row sums).
    /// Default `ic0`.
    pub factor: Factor,
    /// Relaxation ω of `mdic` (0: DIC, 1: row sums kept exactly). Default
    /// [`MDIC_OMEGA`].
    pub omega: f64,
}

/// The incomplete factor of [`Ic0`].
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Factor {
    /// IC(0): L on A's lower pattern, L_ij = (a_ij − Σ_m L_im L_jm) / L_jj
    /// (Meijerink & van der Vorst 1977).
    #[default]
    Ic0,
    /// DIC, M = (D + L_A) D⁻¹ (D + L_A)ᵀ with d_i = a_ii − Σ_{j<i} a_ij² / d_j
    /// (the D-ILU of Pommerell 1992, ETH Zürich thesis; OpenFOAM's DIC): no
    /// inner products, so a cheaper build, and as many sweeps.
    Dic,
    /// Modified DIC: the pivots chosen so that M keeps A's row sums, M e =
    /// A e, relaxed by ω (`omega`, default [`MDIC_OMEGA`]): d_i = a_ii −
    /// Σ_{j≺i} a_ij (a_ij + ω (s_j − a_ij)) / d_j, with s_j the sum of row
    /// j's entries after j in the elimination order (Gustafsson 1978, BIT
    /// 18:142, for the modified IC; relaxed as in Axelsson & Lindskog
    /// 1986, Numer. Math. 48:479). A row whose pivot would fall below a
    /// quarter of DIC's keeps DIC's. As cheap to build as DIC. Measured
    /// against the shipped factors (interleaved whole runs, 2 threads): on
    /// `fast` (hydraulic jump h0 = 32 m, first 3 s, C = 0.4) 20.2 iterations
    /// against IC(0)'s 16.1, setup 36 % cheaper, the solve stage 5 %
    /// dearer; on `mps_basic` (Lobovsky, l0 = 5 mm, 0.3 s, with drop and
    /// deflation) 30.3 iterations against DIC's 13.4, whole runs 1.3× DIC's.
    /// So no variant ships it.
    Mdic,
}

/// Default relaxation ω of [`Factor::Mdic`] (1: row sums kept exactly;
/// 0: DIC).
pub const MDIC_OMEGA: f64 = 0.97;

impl Default for IccgParams {
    fn default() -> Self {
        Self {
            rel_tol: 1e-8,
            max_iter: 5000,
            ranges: 1,
            deflation: false,
            drop: 0.0,
            factor: Factor::Ic0,
            omega: MDIC_OMEGA,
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
                "factor",
                "ic0 (full IC(0)), dic (diagonal IC: only the pivots modified; cheaper to build) or mdic (DIC keeping the row sums, Gustafsson 1978)",
            ),
            Param::number(
                "omega",
                "",
                Range::Closed(0.0, 1.0),
                "relaxation of factor = mdic: 0 is DIC, 1 keeps the row sums exactly",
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
/// cut into `ranges` ranges of equal sweep cost ([`sweep_cost`]), and every row with a
/// neighbour in an earlier range joins a separator that is eliminated last.
/// No two ranges are then coupled, so they factorise and solve in parallel,
/// and the separator (the rows along the cuts, a few per cent) runs alone.
/// Unlike block-Jacobi IC(0) nothing is dropped: it is the complete IC(0)
/// of the reordered matrix, so the cuts need not be where the interface is
/// short. Off-diagonal values are stored in f32 (halving the memory
/// traffic of the triangular solves); the pivots are computed and kept in
/// f64. Results depend on `ranges`, never on the thread count.
#[derive(Clone, Debug)]
pub struct Ic0 {
    /// IC(0), DIC or MDIC.
    pub factor: Factor,
    /// MDIC's relaxation ω (unused by the other factors; [`MDIC_OMEGA`]
    /// unless set).
    pub omega: f64,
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
    /// 1 / L_pp by positions.
    inv_diag: Vec<f64>,
    /// Dense work rows of the factorisation, one per range (over its rows)
    /// and one over all rows for the separator (reused).
    markers: Vec<Vec<f64>>,
    /// With a drop cut: which entries of A are kept, and the diagonals
    /// with the dropped ones lumped on ([`mark_kept`]).
    kept: Vec<u8>,
    lumped: Vec<f64>,
    /// MDIC: by positions, the sum of each row's kept entries after it in
    /// the elimination order.
    upper_sum: Vec<f64>,
    /// Running total of [`sweep_cost`] over the rows (where the cut goes).
    sweep_cost: Vec<u32>,
}

/// IC(0), with MDIC's default ω should the factor be switched to MDIC.
impl Default for Ic0 {
    fn default() -> Self {
        Self {
            factor: Factor::Ic0,
            omega: MDIC_OMEGA,
            n: Default::default(),
            starts: Default::default(),
            shape: Default::default(),
            order: Default::default(),
            position: Default::default(),
            first: Default::default(),
            l_ptr: Default::default(),
            l_col: Default::default(),
            l_val: Default::default(),
            inv_diag: Default::default(),
            markers: Default::default(),
            kept: Default::default(),
            lumped: Default::default(),
            upper_sum: Default::default(),
            sweep_cost: Default::default(),
        }
    }
}

/// Entries of a row whose column lies more than this many rows away.
const FAR: u32 = 64;

/// What row i costs a triangular sweep, in units of one near entry: its
/// entries, each reaching further than [`FAR`] rows counted twice. Such
/// entries come from rows that are far apart in the cell order (the
/// neighbouring cell columns of a deep reservoir, hundreds of rows away)
/// and cost the sweeps about 1.7 times a near one (measured on the
/// h0 = 10 m state of the performance report: forward 0.57 ns per entry
/// plus 0.39 ns per far one, backward 0.72 plus 0.86), so ranges of equal
/// non-zeros left the reservoir's range up to 37 % slower than the other.
/// Counting them keeps the ranges' sweeps about equally long, which is
/// what the threads wait on.
#[inline]
fn sweep_cost(a: &CsrMatrix, i: usize) -> u32 {
    let cols = a.row(i).0;
    let i = i as u32;
    let lo = cols.partition_point(|&j| j + FAR < i);
    let hi = cols.partition_point(|&j| j <= i + FAR);
    (cols.len() + lo + (cols.len() - hi)) as u32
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
/// elimination order, as indices into the row, skipping entries `keep`
/// rejects: rows outside the separator keep their earlier non-separator
/// columns (all in their own range); separator rows take every
/// non-separator column, then the earlier separator columns.
#[inline(always)]
fn for_lower(
    cols: &[u32],
    i: usize,
    shape: &[RowShape],
    keep: impl Fn(usize) -> bool,
    mut visit: impl FnMut(usize),
) {
    let below = cols.partition_point(|&j| (j as usize) < i);
    let separator = |j: u32| shape[j as usize] == RowShape::Separator;
    if shape[i] == RowShape::Clear {
        // The common case: no separator row among the earlier columns.
        for k in 0..below {
            if keep(k) {
                visit(k);
            }
        }
    } else if separator(i as u32) {
        for (k, &j) in cols.iter().enumerate() {
            if !separator(j) && keep(k) {
                visit(k);
            }
        }
        for (k, &j) in cols[..below].iter().enumerate() {
            if separator(j) && keep(k) {
                visit(k);
            }
        }
    } else {
        for (k, &j) in cols[..below].iter().enumerate() {
            if !separator(j) && keep(k) {
                visit(k);
            }
        }
    }
}

/// Which entries of A the factorisation keeps: all, or (with a drop cut)
/// those marked in `kept` (one flag per entry of A), the rest lumped on the
/// diagonal, `diag`. See [`mark_kept`].
#[derive(Clone, Copy)]
struct Keep<'a>(Option<(&'a [u8], &'a [f64])>);

impl Keep<'_> {
    /// Whether entry `e` of A (an index into its `col`/`val`) is kept.
    #[inline(always)]
    fn at(self, e: usize) -> bool {
        self.flag(e) != 0
    }

    /// [`Keep::at`] as 0 or 1 (for branch-free counts).
    #[inline(always)]
    fn flag(self, e: usize) -> usize {
        match self.0 {
            None => 1,
            Some((kept, _)) => kept[e] as usize,
        }
    }

    /// The diagonal of row i after lumping its dropped entries.
    #[inline(always)]
    fn diagonal(self, i: usize, cols: &[u32], vals: &[f64]) -> f64 {
        match self.0 {
            None => cols.binary_search(&(i as u32)).map_or(0.0, |k| vals[k]),
            Some((_, diag)) => diag[i],
        }
    }
}

/// The drop decisions, once per factorisation: an off-diagonal a_ij is
/// kept when |a_ij| ≥ min(cut_i, cut_j) (symmetric), and a row's dropped
/// entries are added to its diagonal, in column order. Branch-free: about
/// half the entries go, so a branch on each would mispredict, and the
/// factorisation asks about each lower entry twice (count, then values).
fn mark_kept(a: &CsrMatrix, cut: &[f64], kept: &mut Vec<u8>, diag: &mut Vec<f64>) {
    kept.resize(a.nnz(), 0);
    diag.resize(a.n, 0.0);
    let wk = DisjointWriter::new(kept);
    diag.par_iter_mut()
        .with_min_len(512)
        .enumerate()
        .for_each(|(i, d)| {
            let (c, v) = a.row(i);
            let e = a.row_ptr[i] as usize;
            // SAFETY: row i owns entries e..e + c.len().
            let flags = unsafe { wk.slice(e..e + c.len()) };
            let ci = cut[i];
            // Adding +0.0 for a kept entry leaves the positive sum's bits
            // as they are: the same diagonal as adding the dropped ones alone.
            let mut sum = c.binary_search(&(i as u32)).map_or(0.0, |k| v[k]);
            for ((f, &j), &x) in flags.iter_mut().zip(c).zip(v) {
                let keep = (j as usize == i) | (x.abs() >= ci.min(cut[j as usize]));
                *f = keep as u8;
                // x × 1 or x × 0 (±0.0, which leaves the sum's bits as
                // they are): no select, which LLVM compiles as a branch
                // that mispredicts on about half the entries.
                sum += x * (!keep as u8 as f64);
            }
            *d = sum;
        });
}

impl Ic0 {
    /// An empty factor of the given kind.
    pub fn with_factor(factor: Factor) -> Self {
        Self {
            factor,
            ..Self::default()
        }
    }

    /// Factorise `a` (sorted rows, symmetric) cut into `ranges` ranges. Reuses the buffers.
    pub fn factorise(&mut self, a: &CsrMatrix, ranges: usize) -> Result<(), SolveError> {
        self.factorise_dropped(a, ranges, None)
    }

    /// Factorise `a` without its weak entries: with `cut` (one threshold
    /// per row, drop × the row's largest off-diagonal), an off-diagonal
    /// a_ij is kept when |a_ij| ≥ min(cut_i, cut_j) (symmetric) and
    /// otherwise added to row i's diagonal, which keeps row sums. The same
    /// factor as of a sparsified copy of `a`, without making the copy.
    pub fn factorise_dropped(
        &mut self,
        a: &CsrMatrix,
        ranges: usize,
        cut: Option<&[f64]>,
    ) -> Result<(), SolveError> {
        if let Some(cut) = cut {
            mark_kept(a, cut, &mut self.kept, &mut self.lumped);
        }
        let dic = self.factor != Factor::Ic0;
        let omega = if self.factor == Factor::Mdic {
            self.omega
        } else {
            0.0
        };
        let n = a.n;
        self.n = n;
        let nb = ranges.clamp(1, n.max(1));
        self.cut(a, nb);
        let keep = Keep(cut.map(|_| (&self.kept[..], &self.lumped[..])));
        let separator = self.separator();
        let (order, position, shape) = (&self.order, &self.position, &self.shape);
        // Row lengths of L by positions.
        let nnz = super::row_pointers(&mut self.l_ptr, n, |p| {
            let i = order[p] as usize;
            let c = a.row(i).0;
            let e = a.row_ptr[i] as usize;
            let mut count = 0;
            for_lower(c, i, shape, |_| true, |k| count += keep.flag(e + k));
            count as u32
        });
        self.l_col.resize(nnz, 0);
        self.l_val.resize(nnz, 0.0);
        self.inv_diag.resize(n, 0.0);
        let modified = omega > 0.0;
        self.upper_sum.resize(if modified { n } else { 0 }, 0.0);
        self.markers.resize(nb + 1, Vec::new());
        let (starts, first, l_ptr) = (&self.starts, &self.first, &self.l_ptr);
        let (ranges, sep_marker) = self.markers.split_at_mut(nb);
        let (wc, wv, wd, wu) = (
            DisjointWriter::new(&mut self.l_col),
            DisjointWriter::new(&mut self.l_val),
            DisjointWriter::new(&mut self.inv_diag),
            DisjointWriter::new(&mut self.upper_sum),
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
                // SAFETY: as above (MDIC's sums by positions, like the pivots).
                let upper = if modified {
                    unsafe { wu.slice(p0..p1) }
                } else {
                    &mut []
                };
                let lo = starts[b];
                marker.clear();
                marker.resize(starts[b + 1] - lo, 0.0);
                factorise_rows(
                    a,
                    keep,
                    dic,
                    omega,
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
                    upper,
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
            keep,
            dic,
            omega,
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
            &mut self.upper_sum,
            marker,
        )?;
        Ok(())
    }

    /// The elimination order of the last factorisation (original rows; the
    /// separator last).
    pub fn elimination_order(&self) -> &[u32] {
        &self.order
    }

    /// The cut's ranges, as their first rows (original numbering), with n
    /// last.
    #[cfg(test)]
    pub(super) fn range_starts(&self) -> &[usize] {
        &self.starts
    }

    /// The running [`sweep_cost`] over the rows of the last cut (n + 1
    /// entries), or None without a cut (one range).
    pub(super) fn sweep_costs(&self) -> Option<&[u32]> {
        (self.starts.len() > 2).then_some(&self.sweep_cost[..])
    }

    /// Rows in the separator (for profiling).
    pub fn separator_len(&self) -> usize {
        self.separator().len()
    }

    /// Positions of the separator: after every range's.
    fn separator(&self) -> std::ops::Range<usize> {
        self.first.last().copied().unwrap_or(0)..self.n
    }

    /// Ranges of equal sweep cost, the separator and the elimination order.
    fn cut(&mut self, a: &CsrMatrix, nb: usize) {
        let n = a.n;
        self.starts.clear();
        self.starts.push(0);
        if nb > 1 {
            let total = super::row_pointers(&mut self.sweep_cost, n, |i| sweep_cost(a, i)) as u64;
            for k in 1..nb {
                let target = k as u64 * total / nb as u64;
                let s = self.sweep_cost[..n].partition_point(|&e| (e as u64) < target);
                let last = *self.starts.last().unwrap();
                self.starts.push(s.max(last));
            }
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

    /// z = (L Lᵀ)⁻¹ r: the ranges in parallel and the separator alone,
    /// forward then backward (on a team, as inside CG).
    pub fn apply(&self, r: &[f64], z: &mut [f64]) {
        let n = self.n;
        assert!(r.len() >= n && z.len() >= n);
        let z = SharedSlice(z.as_mut_ptr());
        // SAFETY: z has n entries, and only this team touches it.
        team::run(|team| unsafe { self.apply_team(team, r, z) });
    }

    /// z = (L Lᵀ)⁻¹ r on a team: range b on thread b mod size, the
    /// separator on thread 0; ends with a wait.
    /// # Safety
    /// As `sweep`; every thread of the team calls it with the same r, z.
    pub(super) unsafe fn apply_team(&self, team: &Team, r: &[f64], z: SharedSlice) {
        let nb = self.starts.len() - 1;
        for b in (team.index..nb).step_by(team.size) {
            self.forward(b, r, z);
        }
        team.wait();
        if team.index == 0 {
            self.separator_sweeps(r, z);
        }
        team.wait();
        for b in (team.index..nb).step_by(team.size) {
            self.backward(b, z);
        }
        team.wait();
    }

    /// Forward sweep over range b's own rows, reading r by original rows.
    /// # Safety
    /// As `sweep`.
    #[inline]
    unsafe fn forward(&self, b: usize, r: &[f64], z: SharedSlice) {
        for p in self.first[b]..self.first[b + 1] {
            self.sweep(p, *r.get_unchecked(self.order[p] as usize), z);
        }
    }

    /// Backward sweep over range b's own rows.
    /// # Safety
    /// As `scatter`.
    #[inline]
    unsafe fn backward(&self, b: usize, z: SharedSlice) {
        for p in (self.first[b]..self.first[b + 1]).rev() {
            self.scatter(p, z);
        }
    }

    /// The separator's forward then backward sweep (alone, between the
    /// ranges' forward and backward sweeps).
    /// # Safety
    /// As `sweep`.
    unsafe fn separator_sweeps(&self, r: &[f64], z: SharedSlice) {
        let s = self.separator();
        for p in s.clone() {
            self.sweep(p, *r.get_unchecked(self.order[p] as usize), z);
        }
        for p in s.rev() {
            self.scatter(p, z);
        }
    }

    /// z[order[p]] = (s − Σ_k L_pk z_k) / L_pp over row p of L.
    ///
    /// # Safety
    /// `z` has at least n entries. While ranges run in parallel, position p
    /// belongs to one of them, and row p reaches (besides itself) only rows
    /// of its own range (already swept in this direction by the same
    /// thread) and separator rows (not written in this phase): nothing
    /// another thread writes.
    #[inline(always)]
    unsafe fn sweep(&self, p: usize, s: f64, z: SharedSlice) {
        let (ptr, col, val) = (&self.l_ptr, &self.l_col, &self.l_val);
        let (a, b) = (
            *ptr.get_unchecked(p) as usize,
            *ptr.get_unchecked(p + 1) as usize,
        );
        let sum = gather_dot(col.get_unchecked(a..b), val.get_unchecked(a..b), |j| {
            *z.0.add(j)
        });
        *z.0.add(*self.order.get_unchecked(p) as usize) =
            (s - sum) * *self.inv_diag.get_unchecked(p);
    }

    /// One step of the backward solve Lᵀ x = y by columns of Lᵀ (the rows
    /// of L, so no transposed copy is built): x_p = y_p / L_pp, then
    /// y_j −= L_pj x_p for the earlier rows j of row p. Positions are
    /// taken in descending order, so y_p holds every later contribution
    /// when p is reached.
    ///
    /// # Safety
    /// `z` has at least n entries. Row p of L reaches only earlier rows of
    /// its own range (when p is in a range, which only this thread sweeps)
    /// or, for a separator row, range rows and earlier separator rows
    /// while the separator runs alone.
    #[inline(always)]
    unsafe fn scatter(&self, p: usize, z: SharedSlice) {
        let zp = z.0.add(*self.order.get_unchecked(p) as usize);
        let x = *zp * *self.inv_diag.get_unchecked(p);
        *zp = x;
        for k in *self.l_ptr.get_unchecked(p) as usize..*self.l_ptr.get_unchecked(p + 1) as usize {
            *z.0.add(*self.l_col.get_unchecked(k) as usize) -=
                *self.l_val.get_unchecked(k) as f64 * x;
        }
    }
}

/// A raw view of the solution vector shared by the sweeps of several
/// threads (see `Ic0::sweep` for why their accesses never conflict).
#[derive(Clone, Copy)]
pub(super) struct SharedSlice(*mut f64);
unsafe impl Send for SharedSlice {}
unsafe impl Sync for SharedSlice {}

/// IC(0) rows at positions `rows`, up-looking: L_ij = (a_ij − Σ_{m≺j} L_im
/// L_jm) / L_jj (DIC: L_ij = a_ij / L_jj) with j in elimination order, so every L_im with m ≺ j is
/// final when row j's entries are visited. `col`, `val` hold L's entries
/// from entry `e0` on and `inv` the pivots from position `q0` on; `marker`
/// is a zeroed dense row over original rows `lo..` (the reached ones).
#[allow(clippy::too_many_arguments)]
fn factorise_rows(
    a: &CsrMatrix,
    keep: Keep,
    dic: bool,
    omega: f64,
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
    upper: &mut [f64],
    marker: &mut [f64],
) -> Result<(), SolveError> {
    let modified = omega > 0.0;
    for p in rows {
        let i = order[p] as usize;
        let (c, v) = a.row(i);
        let e_row = a.row_ptr[i] as usize;
        let rs = l_ptr[p] as usize - e0;
        let mut len = 0;
        let aii = keep.diagonal(i, c, v);
        // MDIC: Σ a_ij (s_j − a_ij) / d_j and Σ a_ij over the lower part.
        let (mut lumped, mut lower) = (0.0f64, 0.0f64);
        if dic && keep.0.is_some() {
            // DIC with drops: L_ij = a_ij / √d_j for every visited entry,
            // written at slot len, which advances only for kept ones (no
            // branch to mispredict); once the row is full the writes go to
            // a sink. DIC reads no marker.
            let cap = l_ptr[p + 1] as usize - e0 - rs;
            let (mut sink_col, mut sink_val) = (0u32, 0.0f32);
            for_lower(
                c,
                i,
                shape,
                |_| true,
                |k| {
                    let j = c[k];
                    let pj = position[j as usize] as usize;
                    let lf = v[k] * inv[pj - q0];
                    let l = lf as f32;
                    if modified {
                        let f = keep.flag(e_row + k) as f64;
                        lumped += f * lf * (upper[pj - q0] - v[k]) * inv[pj - q0];
                        lower += f * v[k];
                    }
                    let (dc, dv) = if len < cap {
                        (&mut col[rs + len], &mut val[rs + len])
                    } else {
                        (&mut sink_col, &mut sink_val)
                    };
                    *dc = j;
                    *dv = l;
                    len += keep.flag(e_row + k);
                },
            );
        } else if !dic && keep.0.is_none() && shape[i] == RowShape::Clear {
            // The common row of the full IC(0): its lower part is every
            // column before i. The loop is written out here rather than run
            // through `for_lower`'s closure, whose call per entry reloaded
            // every captured slice (perf annotate: a fifth of the pass).
            let below = c.partition_point(|&j| (j as usize) < i);
            for (&j, &a_ij) in c[..below].iter().zip(&v[..below]) {
                let pj = position[j as usize] as usize;
                let (ja, jb) = (l_ptr[pj] as usize - e0, l_ptr[pj + 1] as usize - e0);
                // SAFETY: as in the general branch below.
                let s = unsafe {
                    gather_dot(col.get_unchecked(ja..jb), val.get_unchecked(ja..jb), |j| {
                        *marker.get_unchecked(j - lo)
                    })
                };
                let l = ((a_ij - s) * inv[pj - q0]) as f32;
                col[rs + len] = j;
                val[rs + len] = l;
                marker[j as usize - lo] = l as f64;
                len += 1;
            }
        } else {
            for_lower(
                c,
                i,
                shape,
                |k| keep.at(e_row + k),
                |k| {
                    let j = c[k];
                    let pj = position[j as usize] as usize;
                    // DIC: L_ij = a_ij / √d_j, no inner product.
                    let ja = l_ptr[pj] as usize - e0;
                    let jb = if dic { ja } else { l_ptr[pj + 1] as usize - e0 };
                    // SAFETY: row pj precedes row p in the same part (range or
                    // separator), so its entries lie in col/val, and its columns
                    // are rows this part reaches, inside `marker`.
                    let s = unsafe {
                        gather_dot(col.get_unchecked(ja..jb), val.get_unchecked(ja..jb), |j| {
                            *marker.get_unchecked(j - lo)
                        })
                    };
                    let lf = (v[k] - s) * inv[pj - q0];
                    let l = lf as f32;
                    if modified {
                        lumped += lf * (upper[pj - q0] - v[k]) * inv[pj - q0];
                        lower += v[k];
                    }
                    col[rs + len] = j;
                    val[rs + len] = l;
                    marker[j as usize - lo] = l as f64;
                    len += 1;
                },
            );
        }
        debug_assert_eq!(rs + len, l_ptr[p + 1] as usize - e0);
        let mut sq = 0.0f64;
        for t in rs..rs + len {
            marker[col[t] as usize - lo] = 0.0;
            sq += val[t] as f64 * val[t] as f64;
        }
        let mut d = aii - sq;
        if modified {
            // The row's kept off-diagonal sum, less its lower part.
            let mut off = 0.0;
            for (k, (&j, &x)) in c.iter().zip(v).enumerate() {
                if j as usize != i && keep.at(e_row + k) {
                    off += x;
                }
            }
            upper[p - q0] = off - lower;
            let m = d - omega * lumped;
            if m >= 0.25 * d {
                d = m;
            }
        }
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

/// drop × the largest |a_ij|, j ≠ i, of every row i (in parallel), and
/// the largest themselves: the drop cut and the deflation's strength scale.
fn row_scales(a: &CsrMatrix, drop: f64, row_max: &mut Vec<f64>, cut: &mut Vec<f64>) {
    row_max.resize(a.n, 0.0);
    cut.resize(a.n, 0.0);
    row_max
        .par_iter_mut()
        .zip(cut.par_iter_mut())
        .with_min_len(1024)
        .enumerate()
        .for_each(|(i, (m, c))| {
            *m = a.max_off_diagonal(i);
            *c = drop * *m;
        });
}

/// IC(0), then the deflation's projection when there is one.
struct IcPrecond<'a> {
    ic: &'a Ic0,
    deflation: Option<DeflationView<'a>>,
}

impl TeamPrecond for IcPrecond<'_> {
    unsafe fn apply(&self, team: &Team, r: &[f64], z: &DisjointWriter<f64>) {
        self.ic.apply_team(team, r, SharedSlice(z.as_mut_ptr()));
        if let Some(d) = &self.deflation {
            d.project(team, z, None);
        }
    }

    /// With deflation, r·z is summed in the projection's last phase.
    unsafe fn apply_dot(
        &self,
        team: &Team,
        r: &[f64],
        z: &DisjointWriter<f64>,
        partials: &DisjointWriter<f64>,
        offset: usize,
    ) {
        self.ic.apply_team(team, r, SharedSlice(z.as_mut_ptr()));
        match &self.deflation {
            Some(d) => d.project(team, z, Some((r, partials, offset))),
            None => super::cg::chunk_dots(team, r, z, partials, offset),
        }
    }

    /// The deflated start (Zᵀ r₀ = 0).
    unsafe fn correct_start(
        &self,
        team: &Team,
        a: &CsrMatrix,
        b: &[f64],
        x: &DisjointWriter<f64>,
        r: &DisjointWriter<f64>,
        work: &[u32],
    ) {
        if let Some(d) = &self.deflation {
            d.correct_start(team, a, b, x, r, work);
        }
    }
}

/// CG preconditioned with IC(0) (Meijerink & van der Vorst 1977): the usual
/// MPS choice (the seed's "ICCG"). The factor is rebuilt every call, since
/// the matrix changes every step; with `ranges` = 1 the triangular solves
/// are serial.
pub struct Iccg {
    params: IccgParams,
    ic: Ic0,
    /// Each row's largest off-diagonal magnitude, and drop times it.
    row_max: Vec<f64>,
    cut: Vec<f64>,
    work: PcgWork,
    deflation: Option<Deflation>,
}

impl Iccg {
    pub fn new(params: IccgParams) -> Self {
        Self {
            params,
            ic: Ic0 {
                omega: params.omega,
                ..Ic0::with_factor(params.factor)
            },
            row_max: Vec::new(),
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
        let dropping = self.params.drop > 0.0;
        if dropping || self.deflation.is_some() {
            row_scales(a, self.params.drop, &mut self.row_max, &mut self.cut);
        }
        let cut = dropping.then_some(&self.cut[..]);
        // The factor and the coarse space are independent: built side by
        // side (the coarse space's aggregation and coarse Cholesky are
        // serial, so the factor's ranges take the other thread meanwhile).
        let (ic, ranges, row_max) = (&mut self.ic, self.params.ranges, &self.row_max);
        let (factored, coarse) = rayon::join(
            || ic.factorise_dropped(a, ranges, cut),
            || match self.deflation.as_mut() {
                Some(d) => d.build(a, row_max, DEFLATION_STRENGTH),
                None => Ok(()),
            },
        );
        factored?;
        coarse?;
        let setup_seconds = t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        let precond = IcPrecond {
            ic: &self.ic,
            deflation: self.deflation.as_mut().map(|d| d.view()),
        };
        let iterations = pcg(
            "iccg",
            a,
            b,
            x,
            &self.params.iterative(),
            &mut self.work,
            Some(&precond),
            self.ic.sweep_costs(),
        );
        if let Some(d) = self.deflation.as_mut() {
            d.learn();
        }
        let iterations = iterations?;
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

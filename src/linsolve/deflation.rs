//! Subdomain deflation for preconditioned CG: a coarse space of piecewise
//! constants on aggregates of the matrix graph (Nicolaides 1987, SIAM J.
//! Numer. Anal. 24:355), as deflated PCG (Saad, Yeung, Erhel & Guyomarc'h
//! 2000, SIAM J. Sci. Comput. 21:1909): start from
//! x₀ ← x₀ + Z E⁻¹ Zᵀ (b − A x₀), E = Zᵀ A Z, so that Zᵀ r₀ = 0, and
//! project every preconditioned residual,
//!
//!   z = y − Z E⁻¹ (Zᵀ A) y,   y = M⁻¹ r,
//!
//! which keeps the search directions A-orthogonal to the coarse space (the
//! DEF2 operator of Tang, Nabben, Vuik & Erlangga 2009, J. Sci. Comput.
//! 39:340). Zᵀ A is kept sparse (a few entries per fine row), so a
//! projection costs a fraction of a product with A. IC(0) leaves the
//! smooth, long-wave pressure modes of a deep tank for CG to resolve one
//! iteration at a time; the coarse space takes them out. E is small (a tenth of the unknowns) and factorised by
//! the direct sparse Cholesky.
//!
//! Aggregates (greedy, in row order, so deterministic): a row whose strong
//! neighbours (|a_ij| ≥ θ max_k |a_ik|) are all free starts an aggregate
//! with them; every row left joins the aggregate of its strongest
//! aggregated neighbour (Vaněk, Mandel & Brezina 1996, Computing 56:179).

use super::envelope::Envelope;
use super::team::{Balance, Team};
use super::{Cholesky, CsrMatrix, SolveError};
use crate::par::DisjointWriter;
use std::sync::Mutex;

/// Largest mean envelope row (entries from a row's first column to its
/// diagonal) of E for the envelope factor. On the MPS-Basic dam break at
/// l0 = 5 mm, E (800-850 rows) has mean rows of 21-24 and at most 40-76.
const ENVELOPE_ROW: usize = 64;

const FREE: u32 = u32::MAX;

/// Coarse space and coarse factor, rebuilt per matrix; buffers kept.
#[derive(Default)]
pub struct Deflation {
    /// Aggregate of each row.
    agg: Vec<u32>,
    /// Rows by aggregate (counting sort of `agg`).
    agg_ptr: Vec<u32>,
    agg_rows: Vec<u32>,
    /// The two halves of Zᵀ A and E while they are built.
    parts: [CoarseRows; 2],
    /// Zᵀ A by coarse rows (sparse, columns are fine rows).
    zta_ptr: Vec<u32>,
    zta_col: Vec<u32>,
    zta_val: Vec<f64>,
    coarse: CsrMatrix,
    chol: Cholesky,
    /// The envelope factor of E, used when `by_envelope`.
    envelope: Envelope,
    by_envelope: bool,
    /// A coarse vector.
    rc: Vec<f64>,
    /// The projection's shares of the restriction (thread 0's includes
    /// the start of the coarse forward sweep).
    balance: Balance,
    fill: Vec<u32>,
}

impl Deflation {
    /// Aggregate the rows of `a` (strength threshold `theta` on
    /// `row_max`, each row's largest off-diagonal magnitude), assemble
    /// E = Zᵀ A Z and factorise it.
    pub fn build(&mut self, a: &CsrMatrix, row_max: &[f64], theta: f64) -> Result<(), SolveError> {
        let n = a.n;
        self.aggregate(a, row_max, theta);
        let nc = self.agg_ptr.len() - 1;
        // Zᵀ A by coarse rows (columns are fine rows), then E = (Zᵀ A) Z:
        // each coarse row on its own, so two halves (of about equal fine
        // rows) are built side by side and joined; the result does not
        // depend on the split.
        let split = self
            .agg_ptr
            .partition_point(|&e| (e as usize) < n / 2)
            .min(nc);
        let [first, second] = &mut self.parts;
        let (agg, agg_ptr, agg_rows) = (&self.agg, &self.agg_ptr, &self.agg_rows);
        rayon::join(
            || first.coarse_rows(a, agg, agg_ptr, agg_rows, 0..split),
            || second.coarse_rows(a, agg, agg_ptr, agg_rows, split..nc),
        );
        self.zta_ptr.clear();
        self.zta_col.clear();
        self.zta_val.clear();
        let c = &mut self.coarse;
        c.n = nc;
        c.row_ptr.clear();
        c.col.clear();
        c.val.clear();
        self.zta_ptr.push(0);
        c.row_ptr.push(0);
        for part in &self.parts {
            let (z0, e0) = (self.zta_col.len() as u32, c.col.len() as u32);
            self.zta_ptr
                .extend(part.zta_ptr[1..].iter().map(|&e| e + z0));
            self.zta_col.extend_from_slice(&part.zta_col);
            self.zta_val.extend_from_slice(&part.zta_val);
            c.row_ptr.extend(part.e_ptr[1..].iter().map(|&e| e + e0));
            c.col.extend_from_slice(&part.e_col);
            c.val.extend_from_slice(&part.e_val);
        }
        self.rc.resize(nc, 0.0);
        // The envelope factor where E's rows stay near the diagonal (mean
        // envelope row ≤ ENVELOPE_ROW); the general sparse one (AMD) else,
        // as at a million particles, where the envelope would be hundreds
        // wide. The choice depends on E alone, not on the threads.
        self.by_envelope = Envelope::size(&self.coarse) <= ENVELOPE_ROW * nc.max(1);
        if self.by_envelope {
            self.envelope.factorise(&self.coarse)?;
        } else {
            self.chol.factorise(&self.coarse)?;
        }
        Ok(())
    }

    fn aggregate(&mut self, a: &CsrMatrix, row_max: &[f64], theta: f64) {
        let n = a.n;
        self.agg.clear();
        self.agg.resize(n, FREE);
        let mut nc = 0u32;
        for i in 0..n {
            if self.agg[i] != FREE {
                continue;
            }
            let cut = theta * row_max[i];
            let (c, v) = a.row(i);
            let free = c
                .iter()
                .zip(v)
                .all(|(&j, &x)| j as usize == i || x.abs() < cut || self.agg[j as usize] == FREE);
            if !free {
                continue;
            }
            self.agg[i] = nc;
            for (&j, &x) in c.iter().zip(v) {
                if x.abs() >= cut {
                    self.agg[j as usize] = nc;
                }
            }
            nc += 1;
        }
        for i in 0..n {
            if self.agg[i] != FREE {
                continue;
            }
            let (c, v) = a.row(i);
            let best = c
                .iter()
                .zip(v)
                .filter(|(&j, _)| j as usize != i && self.agg[j as usize] != FREE)
                .max_by(|x, y| x.1.abs().total_cmp(&y.1.abs()).then(y.0.cmp(x.0)))
                .map(|(&j, _)| self.agg[j as usize]);
            self.agg[i] = match best {
                Some(g) => g,
                None => {
                    nc += 1;
                    nc - 1
                }
            };
        }
        let nc = nc as usize;
        self.agg_ptr.clear();
        self.agg_ptr.resize(nc + 1, 0);
        for &g in &self.agg {
            self.agg_ptr[g as usize + 1] += 1;
        }
        for g in 0..nc {
            self.agg_ptr[g + 1] += self.agg_ptr[g];
        }
        self.agg_rows.resize(n, 0);
        self.fill.clear();
        self.fill.extend_from_slice(&self.agg_ptr[..nc]);
        for (i, &g) in self.agg.iter().enumerate() {
            self.agg_rows[self.fill[g as usize] as usize] = i as u32;
            self.fill[g as usize] += 1;
        }
    }

    /// Whether the last build factorised E by its envelope (else by the
    /// general sparse Cholesky).
    #[cfg(test)]
    pub(super) fn uses_envelope(&self) -> bool {
        self.by_envelope
    }

    /// The deflated start, x ← x + Z E⁻¹ Zᵀ (b − A x), on a team of its
    /// own (a solve runs it in the CG team, [`DeflationView::correct_start`]).
    #[cfg(test)]
    pub(super) fn correct_start(&mut self, a: &CsrMatrix, b: &[f64], x: &mut [f64]) {
        let mut r = vec![0.0; a.n];
        let (wx, wr) = (DisjointWriter::new(x), DisjointWriter::new(&mut r));
        let view = self.view();
        // SAFETY: x and r are this call's alone.
        super::team::run(|team| unsafe { view.correct_start(team, a, b, &wx, &wr, &a.row_ptr) });
    }

    /// After a solve: the restriction's shares learn from its times.
    pub(super) fn learn(&mut self) {
        self.balance.update();
    }

    /// The parts the projection reads, and its coarse scratch, for a team.
    pub(super) fn view(&mut self) -> DeflationView<'_> {
        DeflationView {
            agg: &self.agg,
            agg_ptr: &self.agg_ptr,
            agg_rows: &self.agg_rows,
            zta_ptr: &self.zta_ptr,
            zta_col: &self.zta_col,
            zta_val: &self.zta_val,
            rc: DisjointWriter::new(&mut self.rc),
            balance: &self.balance,
            coarse: CoarseSolve::of(self.by_envelope, &self.envelope, &mut self.chol),
        }
    }
}

/// The deflation as a team uses it: the deflated start and the projection.
pub(super) struct DeflationView<'a> {
    agg: &'a [u32],
    agg_ptr: &'a [u32],
    agg_rows: &'a [u32],
    zta_ptr: &'a [u32],
    zta_col: &'a [u32],
    zta_val: &'a [f64],
    rc: DisjointWriter<'a, f64>,
    balance: &'a Balance,
    /// Used by thread 0 alone, for the coarse solve.
    coarse: CoarseSolve<'a>,
}

/// The coarse factor a view solves with.
enum CoarseSolve<'a> {
    Envelope(&'a Envelope),
    Sparse(Mutex<&'a mut Cholesky>),
}

impl<'a> CoarseSolve<'a> {
    /// The factor the last build made.
    fn of(by_envelope: bool, envelope: &'a Envelope, chol: &'a mut Cholesky) -> Self {
        if by_envelope {
            Self::Envelope(envelope)
        } else {
            Self::Sparse(Mutex::new(chol))
        }
    }

    /// The part of x ← E⁻¹ x that rows `..x.len()` alone allow: the
    /// envelope factor's forward sweep over them (returns how many rows it
    /// swept); nothing for the sparse factor, whose order is not the rows'.
    fn start(&self, x: &mut [f64]) -> usize {
        match self {
            Self::Envelope(e) => {
                e.forward(x, 0..x.len());
                x.len()
            }
            Self::Sparse(_) => 0,
        }
    }

    /// x ← E⁻¹ x, after [`CoarseSolve::start`] swept rows `..done`.
    fn finish(&self, x: &mut [f64], done: usize) {
        match self {
            Self::Envelope(e) => {
                e.forward(x, done..x.len());
                e.backward(x);
            }
            Self::Sparse(_) => self.solve(x),
        }
    }

    /// x ← E⁻¹ x.
    fn solve(&self, x: &mut [f64]) {
        match self {
            Self::Envelope(e) => e.solve_in_place(x),
            Self::Sparse(chol) => chol
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .solve_in_place(x),
        }
    }
}

impl DeflationView<'_> {
    /// The deflated start, x ← x + Z E⁻¹ Zᵀ (b − A x), so that Zᵀ r₀ = 0:
    /// the residual into `r` by chunks (shared by `work`, as the CG
    /// product), its restriction by shares of the aggregates, the coarse
    /// solve on thread 0, the prolongation by chunks; ends with a wait.
    /// # Safety
    /// Every thread of the team calls it with the same x and r (a.n
    /// entries), which nobody else touches during the call.
    pub(super) unsafe fn correct_start(
        &self,
        team: &Team,
        a: &CsrMatrix,
        b: &[f64],
        x: &DisjointWriter<f64>,
        r: &DisjointWriter<f64>,
        work: &[u32],
    ) {
        let n = a.n;
        {
            let xr = x.read();
            for (_, rows) in team.chunks_by_work(n, work) {
                let start = rows.start;
                for (k, ri) in r.slice(rows).iter_mut().enumerate() {
                    *ri = b[start + k] - a.row_dot(start + k, xr);
                }
            }
        }
        team.wait();
        let nc = self.rc.len();
        {
            let rr = r.read();
            let rows = team.share(nc);
            for (s, g) in self.rc.slice(rows.clone()).iter_mut().zip(rows) {
                *s = self.agg_rows[self.agg_ptr[g] as usize..self.agg_ptr[g + 1] as usize]
                    .iter()
                    .map(|&i| rr[i as usize])
                    .sum();
            }
        }
        team.wait();
        if team.index == 0 {
            self.coarse.solve(self.rc.slice(0..nc));
        }
        team.wait();
        let rc = self.rc.read();
        for (_, rows) in team.chunks(n) {
            let start = rows.start;
            for (k, xi) in x.slice(rows).iter_mut().enumerate() {
                *xi += rc[self.agg[start + k] as usize];
            }
        }
        team.wait();
    }

    /// z ← z − Z E⁻¹ (Zᵀ A) z: the coarse rows shared out, the coarse
    /// solve on thread 0, the prolongation by chunks; ends with a wait.
    /// With `dot` = (r, partials, offset), the prolongation also writes
    /// each chunk's in-order sum of r_i z_i (the new z) into
    /// `partials[offset + c]`, as [`super::cg::TeamPrecond::apply_dot`].
    /// # Safety
    /// Every thread of the team calls it with the same z (and dot), which
    /// nobody else touches during the call.
    pub(super) unsafe fn project(
        &self,
        team: &Team,
        z: &DisjointWriter<f64>,
        dot: Option<(&[f64], &DisjointWriter<f64>, usize)>,
    ) {
        // The restriction rc = (Zᵀ A) z by shares of the coarse rows that
        // follow the threads' times; thread 0 then sweeps its own rows
        // forward (row g of the sweep reads rows ..= g only) while the
        // others finish theirs, and its time counts that too.
        let nc = self.rc.len();
        let t = std::time::Instant::now();
        let rows = self.balance.rows(team, nc, self.zta_ptr);
        {
            let zr = z.read();
            let rc = self.rc.slice(rows.clone());
            for (s, g) in rc.iter_mut().zip(rows.clone()) {
                let (a, b) = (self.zta_ptr[g] as usize, self.zta_ptr[g + 1] as usize);
                *s = self.zta_col[a..b]
                    .iter()
                    .zip(&self.zta_val[a..b])
                    .map(|(&i, &v)| v * zr[i as usize])
                    .sum();
            }
        }
        let swept = if team.index == 0 && team.size > 1 {
            self.coarse.start(self.rc.slice(0..rows.end))
        } else {
            0
        };
        self.balance.add(team, t.elapsed().as_nanos() as u64);
        team.wait();
        if team.index == 0 {
            self.coarse.finish(self.rc.slice(0..nc), swept);
        }
        team.wait();
        let rc = self.rc.read();
        for (c, rows) in team.chunks(z.len()) {
            let start = rows.start;
            let zs = z.slice(rows);
            match dot {
                None => {
                    for (k, zi) in zs.iter_mut().enumerate() {
                        *zi -= rc[self.agg[start + k] as usize];
                    }
                }
                Some((r, partials, offset)) => {
                    let mut s = 0.0;
                    for (k, zi) in zs.iter_mut().enumerate() {
                        *zi -= rc[self.agg[start + k] as usize];
                        s += r[start + k] * *zi;
                    }
                    partials.slice(offset + c..offset + c + 1)[0] = s;
                }
            }
        }
        team.wait();
    }
}

/// Coarse rows `rows` of Zᵀ A and of E, with their scratch (buffers kept).
#[derive(Default)]
struct CoarseRows {
    /// Dense accumulator over fine rows (and over aggregates), and the
    /// list of the entries it holds.
    acc: Vec<f64>,
    touched: Vec<u32>,
    zta_ptr: Vec<u32>,
    zta_col: Vec<u32>,
    zta_val: Vec<f64>,
    e_ptr: Vec<u32>,
    e_col: Vec<u32>,
    e_val: Vec<f64>,
}

impl CoarseRows {
    fn coarse_rows(
        &mut self,
        a: &CsrMatrix,
        agg: &[u32],
        agg_ptr: &[u32],
        agg_rows: &[u32],
        rows: std::ops::Range<usize>,
    ) {
        let nc = agg_ptr.len() - 1;
        self.acc.clear();
        self.acc.resize(a.n.max(nc), 0.0);
        for v in [&mut self.zta_ptr, &mut self.e_ptr] {
            v.clear();
            v.push(0);
        }
        self.zta_col.clear();
        self.zta_val.clear();
        self.e_col.clear();
        self.e_val.clear();
        for ci in rows {
            // Row ci of Zᵀ A = Σ_{j ∈ aggregate ci} row j of A (A symmetric).
            // The first touch of a column (its sum still 0) is recorded
            // without a branch: every column is written at slot `t`, which
            // advances only on a first touch.
            let members = &agg_rows[agg_ptr[ci] as usize..agg_ptr[ci + 1] as usize];
            let visits: usize = members
                .iter()
                .map(|&j| (a.row_ptr[j as usize + 1] - a.row_ptr[j as usize]) as usize)
                .sum();
            self.touched.resize(visits.max(self.touched.len()), 0);
            let mut t = 0;
            for &j in members {
                let (cols, vals) = a.row(j as usize);
                for (&i, &v) in cols.iter().zip(vals) {
                    self.touched[t] = i;
                    t += (self.acc[i as usize] == 0.0) as usize;
                    self.acc[i as usize] += v;
                }
            }
            // Columns in first-touch order (deterministic; the product
            // does not need them sorted). A sum that returns to exactly 0
            // lists its column twice; the second copy then carries 0.
            let row_start = self.zta_col.len();
            for &i in &self.touched[..t] {
                let v = std::mem::replace(&mut self.acc[i as usize], 0.0);
                self.zta_col.push(i);
                self.zta_val.push(v);
            }
            self.zta_ptr.push(self.zta_col.len() as u32);
            // Row ci of E: the row of Zᵀ A summed by aggregate.
            let mut t = 0;
            self.touched
                .resize((self.zta_col.len() - row_start).max(self.touched.len()), 0);
            for k in row_start..self.zta_col.len() {
                let g = agg[self.zta_col[k] as usize];
                self.touched[t] = g;
                t += (self.acc[g as usize] == 0.0) as usize;
                self.acc[g as usize] += self.zta_val[k];
            }
            let touched = &mut self.touched[..t];
            touched.sort_unstable();
            let mut last = None;
            for &g in touched.iter() {
                if last == Some(g) {
                    continue;
                }
                last = Some(g);
                let v = std::mem::replace(&mut self.acc[g as usize], 0.0);
                if v != 0.0 || g as usize == ci {
                    self.e_col.push(g);
                    self.e_val.push(v);
                }
            }
            self.e_ptr.push(self.e_col.len() as u32);
        }
    }
}

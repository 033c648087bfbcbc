use super::team::{self, Team};
use super::{relative_residual, CsrMatrix, IterativeParams, LinearSolver, SolveError, SolveStats};
use crate::choice::{Build, Choice, ChoiceInfo};
use crate::par::DisjointWriter;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Parameters of plain CG (`kind = "cg"`).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct CgParams {
    /// Stop when ‖b − A x‖₂ ≤ rel_tol ‖b‖₂. Default 1e-8.
    pub rel_tol: f64,
    /// Give up (with an error) after this many iterations. Default 5000.
    pub max_iter: u32,
}

impl Default for CgParams {
    fn default() -> Self {
        Self {
            rel_tol: 1e-8,
            max_iter: 5000,
        }
    }
}

impl CgParams {
    pub fn iterative(&self) -> IterativeParams {
        IterativeParams {
            rel_tol: self.rel_tol,
            max_iter: self.max_iter,
        }
    }
}

impl Choice for CgParams {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "cg",
        summary: "conjugate gradients, unpreconditioned; warm-started",
        reference: "Hestenes & Stiefel 1952, J. Res. NBS 49:409",
        params: &[super::REL_TOL, super::MAX_ITER],
    };
}

impl Build<dyn LinearSolver> for CgParams {
    fn build(&self) -> Box<dyn LinearSolver> {
        Box::new(Cg::new(self.iterative()))
    }
}

/// Conjugate gradients without preconditioning (Hestenes & Stiefel 1952).
///
/// Cheapest per iteration and fully parallel, but needs about four times the
/// iterations of IC(0)-PCG on MPS pressure matrices (NUMERICS.md). Warm-starts
/// from the `x` it is given.
pub struct Cg {
    params: IterativeParams,
    work: PcgWork,
}

impl Cg {
    pub fn new(params: IterativeParams) -> Self {
        Self {
            params,
            work: PcgWork::default(),
        }
    }
}

impl LinearSolver for Cg {
    fn name(&self) -> &'static str {
        CgParams::INFO.name
    }
    fn solve(&mut self, a: &CsrMatrix, b: &[f64], x: &mut [f64]) -> Result<SolveStats, SolveError> {
        let t = Instant::now();
        let iterations = pcg::<Identity>("cg", a, b, x, &self.params, &mut self.work, None, None)?;
        let solve_seconds = t.elapsed().as_secs_f64();
        Ok(SolveStats {
            n: a.n,
            nnz: a.nnz(),
            iterations,
            rel_residual: relative_residual(a, b, x, &mut self.work.r),
            setup_seconds: 0.0,
            solve_seconds,
            symbolic_reused: false,
        })
    }
}

/// Work vectors of the preconditioned CG loop, kept between calls.
#[derive(Default)]
pub(super) struct PcgWork {
    pub r: Vec<f64>,
    z: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
    /// Per-chunk partial sums, two sets used in turn (a fast thread may
    /// write the next reduction while a slow one still reads this one).
    partials: Vec<f64>,
    /// The product's shares, learnt from the threads' times.
    balance: team::Balance,
}

/// A preconditioner applied by a team (see [`team`]): z = M⁻¹ r.
pub(super) trait TeamPrecond: Sync {
    /// Every thread of the team calls this with the same `r` (complete,
    /// written by nobody during the call) and the same `z`; on return `z`
    /// is complete for every thread (the call ends with a wait).
    ///
    /// # Safety
    /// `z` has at least as many entries as `r`, and nobody else reads or
    /// writes it during the call.
    unsafe fn apply(&self, team: &Team, r: &[f64], z: &DisjointWriter<f64>);

    /// z = M⁻¹ r as [`TeamPrecond::apply`], and r·z by chunks: chunk c's
    /// in-order sum of r_i z_i into `partials[offset + c]` (chunks of
    /// [`team::CHUNK`] rows); on return both are complete (the call ends
    /// with a wait). A preconditioner whose last phase runs by those
    /// chunks folds the sums into it, one phase fewer per iteration, with
    /// the same bits. Default: `apply`, then the sums.
    ///
    /// # Safety
    /// As `apply`; `partials` has a slot per chunk from `offset`, written
    /// by nobody else during the call.
    unsafe fn apply_dot(
        &self,
        team: &Team,
        r: &[f64],
        z: &DisjointWriter<f64>,
        partials: &DisjointWriter<f64>,
        offset: usize,
    ) {
        self.apply(team, r, z);
        chunk_dots(team, r, z, partials, offset);
    }

    /// Moves the start `x` before the first residual is taken (the
    /// deflated start), with `r` as scratch and `work` the product's
    /// shares (as in [`pcg`]). Every thread of the team calls it; it ends
    /// with a wait. Default: `x` stays.
    ///
    /// # Safety
    /// `x` and `r` have `a.n` entries, and nobody else reads or writes
    /// them during the call.
    unsafe fn correct_start(
        &self,
        _team: &Team,
        _a: &CsrMatrix,
        _b: &[f64],
        _x: &DisjointWriter<f64>,
        _r: &DisjointWriter<f64>,
        _work: &[u32],
    ) {
    }
}

/// r·z by chunks into `partials[offset + c]`, then a wait (the second
/// half of the default [`TeamPrecond::apply_dot`]).
/// # Safety
/// As [`TeamPrecond::apply_dot`], with z complete.
pub(super) unsafe fn chunk_dots(
    team: &Team,
    r: &[f64],
    z: &DisjointWriter<f64>,
    partials: &DisjointWriter<f64>,
    offset: usize,
) {
    let zr = z.read();
    for (c, rows) in team.chunks(r.len()) {
        partials.slice(offset + c..offset + c + 1)[0] = rows.map(|i| r[i] * zr[i]).sum::<f64>();
    }
    team.wait();
}

/// No preconditioner (M = I): plain CG.
pub(super) enum Identity {}

impl TeamPrecond for Identity {
    unsafe fn apply(&self, _: &Team, _: &[f64], _: &DisjointWriter<f64>) {
        match *self {}
    }
}

/// Preconditioned conjugate gradients; `precond` applies z = M⁻¹ r (None:
/// M = I). Returns the iteration count. Convergence: ‖r‖₂ ≤ rel_tol ‖b‖₂
/// on the recursive residual (the caller recomputes the true one for the
/// record).
///
/// The iterations run on a [`team`]: in each phase the threads share out
/// the fixed chunks of rows (the product by `product_work`, the rows'
/// running work, n + 1 entries, None: their non-zeros, with the shares
/// that [`team::Balance`] learns from the threads' times; the vector
/// updates by rows), and every reduction is summed chunk by chunk in chunk
/// order, so the iterates do not depend on the thread count or the shares.
pub(super) fn pcg<P: TeamPrecond>(
    solver: &'static str,
    a: &CsrMatrix,
    b: &[f64],
    x: &mut [f64],
    params: &IterativeParams,
    w: &mut PcgWork,
    precond: Option<&P>,
    product_work: Option<&[u32]>,
) -> Result<u32, SolveError> {
    let n = a.n;
    let product_work = product_work.unwrap_or(&a.row_ptr);
    for v in [&mut w.r, &mut w.z, &mut w.p, &mut w.q] {
        v.resize(n, 0.0);
    }
    if x.iter().any(|v| !v.is_finite()) {
        x.iter_mut().for_each(|v| *v = 0.0);
    }
    let nc = n.div_ceil(team::CHUNK);
    w.partials.resize(2 * nc, 0.0);
    let (wx, wr, wz, wp, wq) = (
        DisjointWriter::new(x),
        DisjointWriter::new(&mut w.r),
        DisjointWriter::new(&mut w.z),
        DisjointWriter::new(&mut w.p),
        DisjointWriter::new(&mut w.q),
    );
    let parts = DisjointWriter::new(&mut w.partials);
    let balance = &w.balance;
    // SAFETY, for the whole team body: in every phase each thread writes
    // only its own chunks of x, r, p, q (and its own partial slots) and
    // reads whole vectors only where no thread writes them in that phase;
    // phases are separated by waits. The preconditioner writes z (and, in
    // its start, x and r) under its own contract, between waits.
    //
    // The start runs in the team too: the norm of b, the preconditioner's
    // start and the first residual were three to five rayon loops, each
    // waking the pool's other thread, so that on the MPS-Basic dam break the
    // deflated start took as long on 2 threads as on 1.
    let result = team::run(|team| unsafe {
        // Partial sums of `f` over this thread's chunks into one set of
        // slots, then the total over all chunks in chunk order; `product`:
        // the chunks shared out by `product_work`.
        let set = std::cell::Cell::new(0usize);
        let next_slots = || {
            let s = set.get();
            set.set(s + 1);
            (s & 1) * nc
        };
        let reduce = |product: bool, f: &dyn Fn(std::ops::Range<usize>) -> f64| -> f64 {
            let off = next_slots();
            let mut put = |(c, rows): (usize, std::ops::Range<usize>)| {
                parts.slice(off + c..off + c + 1)[0] = f(rows);
            };
            if product {
                let t = Instant::now();
                team.chunks_balanced(n, product_work, balance)
                    .for_each(&mut put);
                balance.add(team, t.elapsed().as_nanos() as u64);
            } else {
                team.chunks(n).for_each(&mut put);
            }
            team.wait();
            team::total(&parts.read()[off..off + nc])
        };
        let bnorm = reduce(false, &|rows| b[rows].iter().map(|v| v * v).sum::<f64>()).sqrt();
        if !bnorm.is_finite() {
            return Err(SolveError::NonFinite {
                solver,
                what: "right-hand side",
            });
        }
        if bnorm == 0.0 {
            for (_, rows) in team.chunks(n) {
                wx.slice(rows).fill(0.0);
            }
            return Ok(0);
        }
        let tol = params.rel_tol * bnorm;
        if let Some(m) = precond {
            m.correct_start(team, a, b, &wx, &wr, product_work);
        }
        // r = b − A x and r·r.
        let rr0 = reduce(true, &|rows| {
            let x = wx.read();
            let r = wr.slice(rows.clone());
            let mut s = 0.0;
            for (k, i) in rows.enumerate() {
                let v = b[i] - a.row_dot(i, x);
                r[k] = v;
                s += v * v;
            }
            s
        });
        if rr0.sqrt() <= tol {
            return Ok(0);
        }
        let mut rz = match precond {
            Some(m) => {
                m.apply(team, wr.read(), &wz);
                reduce(false, &|rows| {
                    let (r, z) = (wr.read(), wz.read());
                    let p = wp.slice(rows.clone());
                    let mut s = 0.0;
                    for (k, i) in rows.enumerate() {
                        p[k] = z[i];
                        s += r[i] * z[i];
                    }
                    s
                })
            }
            None => reduce(false, &|rows| {
                let r = wr.read();
                wp.slice(rows.clone()).copy_from_slice(&r[rows.clone()]);
                rows.map(|i| r[i] * r[i]).sum::<f64>()
            }),
        };
        let mut rr = rr0;
        for it in 1..=params.max_iter {
            // q = A p and p·q.
            let pq = reduce(true, &|rows| {
                let p = wp.read();
                let q = wq.slice(rows.clone());
                let mut s = 0.0;
                for (k, i) in rows.enumerate() {
                    let acc = a.row_dot(i, p);
                    q[k] = acc;
                    s += p[i] * acc;
                }
                s
            });
            if !(pq > 0.0) {
                if pq.is_nan() {
                    return Err(SolveError::NonFinite {
                        solver,
                        what: "iteration",
                    });
                }
                return Err(SolveError::NotPositiveDefinite {
                    solver,
                    row: 0,
                    pivot: pq,
                });
            }
            let alpha = rz / pq;
            // x += α p, r −= α q, and r·r.
            rr = reduce(false, &|rows| {
                let (x, r) = (wx.slice(rows.clone()), wr.slice(rows.clone()));
                let (p, q) = (&wp.read()[rows.clone()], &wq.read()[rows.clone()]);
                let mut s = 0.0;
                for k in 0..rows.len() {
                    x[k] += alpha * p[k];
                    r[k] -= alpha * q[k];
                    s += r[k] * r[k];
                }
                s
            });
            if !rr.is_finite() {
                return Err(SolveError::NonFinite {
                    solver,
                    what: "residual",
                });
            }
            if rr.sqrt() <= tol {
                return Ok(it);
            }
            let rz_new = match precond {
                Some(m) => {
                    let off = next_slots();
                    m.apply_dot(team, wr.read(), &wz, &parts, off);
                    team::total(&parts.read()[off..off + nc])
                }
                None => rr,
            };
            let beta = rz_new / rz;
            rz = rz_new;
            // p = z + β p (z = r without a preconditioner).
            let z = if precond.is_some() { &wz } else { &wr };
            for (_, rows) in team.chunks(n) {
                let zs = &z.read()[rows.clone()];
                for (pk, &zk) in wp.slice(rows).iter_mut().zip(zs) {
                    *pk = zk + beta * *pk;
                }
            }
            team.wait();
        }
        Err(SolveError::NoConvergence {
            solver,
            iterations: params.max_iter,
            rel_residual: rr.sqrt() / bnorm,
            rel_tol: params.rel_tol,
        })
    });
    w.balance.update();
    result
}

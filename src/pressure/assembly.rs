use super::source::{SourceInput, StartOfStep};
use super::LaplacianModel;
use super::PressureSolve;
use crate::constants::Constants;
use crate::math::Real;
use crate::neighbours::Pairs;
use crate::particles::Kind;
use crate::system::{assemble_fused, RowInfo};
use rayon::prelude::*;

/// Shape of one pressure system (recorded beside every timing: the number
/// of Dirichlet rows changes what a solve costs, see NUMERICS.md).
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct PressureSystemInfo {
    pub unknowns: usize,
    pub nnz: usize,
    /// Fluid and wall particles on the free surface (p = 0).
    pub dirichlet: usize,
    /// Unknowns in groups with no path to a Dirichlet particle (diagonal doubled).
    pub isolated: usize,
}

/// Build A p = b over the fluid and wall particles off the free surface:
///
///   −(1/ρ) ⟨∇²p⟩_i + α p_i / Δt² = b_i,
///
/// the textbook code's form of eq. 7 (Koshizuka et al. 2018): α the
/// artificial compressibility, b the configured source (the textbook's is
/// γ (n*_i − n⁰) / (n⁰ Δt²)), ⟨∇²⟩ the configured Laplacian model. Free-surface
/// neighbours enter the diagonal only (p = 0 there); dummy particles not at
/// all. A group of unknowns with no path to the free surface would leave A
/// singular but for α; as in the textbook code its diagonal is doubled.
/// A is symmetric, and positive definite by diagonal dominance. With a rate
/// source ([`super::source::Source::pressure_memory`]) the compressibility
/// term is α (p^{k+1} − p^k)/Δt², so α p^k/Δt² joins b.
pub(super) fn assemble(
    ps: &mut PressureSolve,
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
    let np = kind.len();
    ps.unknowns
        .number(np, |i| kind[i] != Kind::Dummy && !surface[i]);
    let dirichlet = (0..np)
        .into_par_iter()
        .with_min_len(crate::par::GRAIN)
        .filter(|&i| kind[i] != Kind::Dummy && surface[i])
        .count();
    // The Laplacian's pair weights and coefficient: 2d/(λn⁰) w (eq. 7) or
    // (1/n⁰)(w'' + (d − 3) w'/r) (higher order, Khayyer & Gotoh 2010).
    let (wl, coef) = match ps.cfg.laplacian {
        LaplacianModel::Standard => (pairs.w_lap(), c.laplacian_coef / c.rho),
        LaplacianModel::HigherOrder => (&pairs.w_hl[..], 1.0 / (c.lattice_laplacian.n0 * c.rho)),
    };
    let alpha = ps.cfg.compressibility / (dt * dt);
    // One pass per row: coupled unknowns, diagonal, and whether the row
    // touches a free-surface particle (the seeds of the connectivity search).
    let unk = &ps.unknowns;
    assemble_fused(
        &mut ps.a,
        pairs,
        unk,
        &mut ps.rows,
        |i| {
            let (mut off, mut s, mut flag) = (0u32, 0.0, false);
            for k in pairs.range(i) {
                let w = wl[k];
                let j = pairs.j[k] as usize;
                if w <= 0.0 || kind[j] == Kind::Dummy {
                    continue;
                }
                s += w;
                if surface[j] {
                    flag = true;
                } else {
                    off += 1;
                }
            }
            RowInfo {
                off,
                diag: coef * s + alpha,
                flag,
            }
        },
        |k| wl[k] > 0.0,
        |k| -coef * wl[k],
    );
    let isolated = double_isolated(ps);
    let unk = &ps.unknowns;
    ps.b.resize(unk.len(), 0.0);
    let input = SourceInput {
        pairs,
        unknowns: unk,
        n,
        vel,
        start,
        n0: c.n0(),
        dt,
    };
    ps.cfg.source.fill(&input, &mut ps.b);
    if ps.cfg.source.view().pressure_memory() && alpha > 0.0 {
        // α (p^{k+1} − p^k)/Δt²: the compression the pressure already holds.
        let particle = &unk.particle;
        ps.b.par_iter_mut()
            .with_min_len(crate::par::GRAIN)
            .enumerate()
            .for_each(|(u, b)| *b += alpha * previous[particle[u] as usize]);
    }
    PressureSystemInfo {
        unknowns: unk.len(),
        nnz: ps.a.nnz(),
        dirichlet,
        isolated,
    }
}

/// Double the diagonal of every unknown with no path to a Dirichlet
/// particle (the textbook code's exceptional processing). Breadth-first
/// search over the assembled matrix's own graph, seeded by the rows that
/// touch a free-surface particle: first inside each of a few chunks of
/// consecutive unknowns in parallel (particles are cell-sorted, so a chunk
/// is a compact region with its own free surface), then, sequentially,
/// from what that reached into what it did not. The connected set is the
/// graph's, whatever the chunks. Returns the number of isolated unknowns.
fn double_isolated(ps: &mut PressureSolve) -> usize {
    let n = ps.unknowns.len();
    ps.connected.clear();
    ps.connected.extend(ps.rows.iter().map(|r| r.flag));
    ps.queue.clear();
    ps.queue.resize(n, 0);
    let a = &ps.a;
    let chunk = n.div_ceil(rayon::current_num_threads()).max(1);
    ps.connected
        .par_chunks_mut(chunk)
        .zip(ps.queue.par_chunks_mut(chunk))
        .enumerate()
        .for_each(|(c, (conn, q))| {
            let lo = c * chunk;
            let mut tail = 0;
            for (k, _) in conn.iter().enumerate().filter(|(_, c)| **c) {
                q[tail] = k as u32;
                tail += 1;
            }
            let mut head = 0;
            while head < tail {
                let u = lo + q[head] as usize;
                head += 1;
                for &v in a.row(u).0 {
                    let k = (v as usize).wrapping_sub(lo);
                    if k < conn.len() && !conn[k] {
                        conn[k] = true;
                        q[tail] = k as u32;
                        tail += 1;
                    }
                }
            }
        });
    if ps
        .connected
        .par_iter()
        .with_min_len(crate::par::GRAIN)
        .all(|c| *c)
    {
        return 0;
    }
    // Across chunk borders: every unreached unknown next to a reached one
    // seeds a search through the unreached.
    let (connected, queue) = (&mut ps.connected, &mut ps.queue);
    let mut tail = 0;
    for u in 0..n {
        if !connected[u] && a.row(u).0.iter().any(|&v| connected[v as usize]) {
            connected[u] = true;
            queue[tail] = u as u32;
            tail += 1;
        }
    }
    let mut head = 0;
    while head < tail {
        let u = queue[head] as usize;
        head += 1;
        for &v in a.row(u).0 {
            let v = v as usize;
            if !connected[v] {
                connected[v] = true;
                queue[tail] = v as u32;
                tail += 1;
            }
        }
    }
    let connected = &ps.connected;
    let isolated = connected.iter().filter(|c| !**c).count();
    let (row_ptr, col) = (&ps.a.row_ptr, &ps.a.col);
    let wv = crate::par::DisjointWriter::new(&mut ps.a.val);
    (0..n)
        .into_par_iter()
        .with_min_len(crate::par::GRAIN)
        .filter(|&u| !connected[u])
        .for_each(|u| {
            let (lo, hi) = (row_ptr[u] as usize, row_ptr[u + 1] as usize);
            if let Ok(k) = col[lo..hi].binary_search(&(u as u32)) {
                // SAFETY: row u owns lo..hi.
                let v = unsafe { wv.slice(lo + k..lo + k + 1) };
                v[0] *= 2.0;
            }
        });
    isolated
}

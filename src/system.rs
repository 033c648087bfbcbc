//! Sparse systems over particles: which particles are unknowns, and CSR
//! assembly straight from the pair lists (no triplets, no sort: pair rows are
//! sorted by particle index and the unknown numbering is monotone, so the
//! columns come out sorted).

use crate::linsolve::CsrMatrix;
use crate::neighbours::Pairs;
use rayon::prelude::*;

/// Marker for "not an unknown".
pub const NONE: u32 = u32::MAX;

/// The unknowns of one system: `index[i]` is particle i's unknown or NONE,
/// `particle[u]` the particle of unknown u.
#[derive(Default, Debug, Clone)]
pub struct Unknowns {
    pub index: Vec<u32>,
    pub particle: Vec<u32>,
    counts: Vec<u32>,
}

impl Unknowns {
    /// Number particles for which `is_unknown(i)` holds, in particle order
    /// (chunk counts in parallel, a prefix over chunks, then parallel fill).
    pub fn number(&mut self, n: usize, is_unknown: impl Fn(usize) -> bool + Sync) {
        const ROWS: usize = 4096;
        let chunks = n.div_ceil(ROWS);
        self.index.resize(n, NONE);
        self.counts.resize(chunks + 1, 0);
        self.index
            .par_chunks_mut(ROWS)
            .zip(self.counts[1..].par_iter_mut())
            .enumerate()
            .for_each(|(c, (idx, count))| {
                let mut m = 0u32;
                for (k, slot) in idx.iter_mut().enumerate() {
                    if is_unknown(c * ROWS + k) {
                        *slot = m;
                        m += 1;
                    } else {
                        *slot = NONE;
                    }
                }
                *count = m;
            });
        self.counts[0] = 0;
        for c in 0..chunks {
            self.counts[c + 1] += self.counts[c];
        }
        let total = self.counts[chunks] as usize;
        self.particle.resize(total, 0);
        let counts = &self.counts;
        let wp = crate::par::DisjointWriter::new(&mut self.particle);
        self.index
            .par_chunks_mut(ROWS)
            .enumerate()
            .for_each(|(c, idx)| {
                let base = counts[c];
                // SAFETY: chunk c owns unknowns counts[c]..counts[c + 1].
                let part = unsafe { wp.slice(base as usize..counts[c + 1] as usize) };
                for (k, slot) in idx.iter_mut().enumerate() {
                    if *slot != NONE {
                        part[*slot as usize] = (c * ROWS + k) as u32;
                        *slot += base;
                    }
                }
            });
    }

    pub fn len(&self) -> usize {
        self.particle.len()
    }

    pub fn is_empty(&self) -> bool {
        self.particle.is_empty()
    }
}

/// Assemble A over `unk`: row of particle i holds `diag(i)` on the diagonal
/// and `off(k)` for each pair k = (i, j) with j an unknown and `couples(k)`.
/// Reuses the matrix buffers.
pub fn assemble(
    a: &mut CsrMatrix,
    pairs: &Pairs,
    unk: &Unknowns,
    couples: impl Fn(usize) -> bool + Sync,
    off: impl Fn(usize) -> f64 + Sync,
    diag: impl Fn(usize) -> f64 + Sync,
) {
    let n = unk.len();
    let nnz = crate::linsolve::row_pointers(&mut a.row_ptr, n, |u| {
        let i = unk.particle[u] as usize;
        let mut m = 1u32;
        for k in pairs.range(i) {
            if unk.index[pairs.j[k] as usize] != NONE && couples(k) {
                m += 1;
            }
        }
        m
    });
    a.reset(n, nnz);
    a.fill_rows(|u, cols, vals| {
        let i = unk.particle[u] as usize;
        let mut p = 0;
        let mut diag_done = false;
        for k in pairs.range(i) {
            let ju = unk.index[pairs.j[k] as usize];
            if ju == NONE || !couples(k) {
                continue;
            }
            if !diag_done && ju > u as u32 {
                cols[p] = u as u32;
                vals[p] = diag(i);
                p += 1;
                diag_done = true;
            }
            cols[p] = ju;
            vals[p] = off(k);
            p += 1;
        }
        if !diag_done {
            cols[p] = u as u32;
            vals[p] = diag(i);
        }
    });
}

/// What a fused row pass reports for one unknown row.
#[derive(Clone, Copy, Debug, Default)]
pub struct RowInfo {
    /// Off-diagonal entries (unknown neighbours that couple).
    pub off: u32,
    pub diag: f64,
    /// A caller-defined flag (the pressure system marks rows next to a Dirichlet particle).
    pub flag: bool,
}

/// Like [`assemble`], with one fused pass per row (`row(i)` counts the
/// coupled unknown neighbours, computes the diagonal and a flag in a single
/// loop over the row's pairs) and one fill pass. `info` keeps the per-row
/// results (reused between calls).
pub fn assemble_fused(
    a: &mut CsrMatrix,
    pairs: &Pairs,
    unk: &Unknowns,
    info: &mut Vec<RowInfo>,
    row: impl Fn(usize) -> RowInfo + Sync,
    couples: impl Fn(usize) -> bool + Sync,
    off: impl Fn(usize) -> f64 + Sync,
) {
    let n = unk.len();
    info.resize(n, RowInfo::default());
    info.par_iter_mut()
        .with_min_len(512)
        .enumerate()
        .for_each(|(u, r)| *r = row(unk.particle[u] as usize));
    a.row_ptr.resize(n + 1, 0);
    a.row_ptr[0] = 0;
    for u in 0..n {
        a.row_ptr[u + 1] = a.row_ptr[u] + info[u].off + 1;
    }
    let nnz = a.row_ptr[n] as usize;
    a.reset(n, nnz);
    let info = &*info;
    a.fill_rows(|u, cols, vals| {
        let i = unk.particle[u] as usize;
        let mut p = 0;
        let mut diag_done = false;
        for k in pairs.range(i) {
            let ju = unk.index[pairs.j[k] as usize];
            if ju == NONE || !couples(k) {
                continue;
            }
            if !diag_done && ju > u as u32 {
                cols[p] = u as u32;
                vals[p] = info[u].diag;
                p += 1;
                diag_done = true;
            }
            cols[p] = ju;
            vals[p] = off(k);
            p += 1;
        }
        if !diag_done {
            cols[p] = u as u32;
            vals[p] = info[u].diag;
        }
    });
}

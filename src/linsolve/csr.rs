use crate::par::DisjointWriter;
use rayon::prelude::*;

/// Row pointers from row lengths: `ptr` = [0, len(0), len(0) + len(1), …]
/// (n + 1 entries), the lengths counted in parallel; returns the total.
/// The one pass every CSR builder here starts with.
pub fn row_pointers(ptr: &mut Vec<u32>, n: usize, len: impl Fn(usize) -> u32 + Sync) -> usize {
    ptr.resize(n + 1, 0);
    ptr[0] = 0;
    ptr[1..]
        .par_iter_mut()
        .with_min_len(1024)
        .enumerate()
        .for_each(|(i, l)| *l = len(i));
    for i in 0..n {
        ptr[i + 1] += ptr[i];
    }
    ptr[n] as usize
}

/// Σ_k vals\[k\] · x(cols\[k\]) in four partial sums (entry k into sum
/// k mod 4), added as (s₀ + s₁) + (s₂ + s₃). One running sum is a chain
/// of dependent additions, a few cycles each, that leaves the gathers
/// waiting; four chains let them overlap. The SpMV, the IC(0) forward
/// sweep and the IC(0) factorisation's inner products go through here (the
/// backward sweep scatters, with no running sum). The order is fixed, so
/// results are deterministic; they differ from an in-order sum in round-off
/// only.
#[inline(always)]
pub fn gather_dot<V: Copy + Into<f64>>(cols: &[u32], vals: &[V], x: impl Fn(usize) -> f64) -> f64 {
    let vals = &vals[..cols.len()];
    let mut s = [0.0f64; 4];
    let (c4, v4) = (cols.chunks_exact(4), vals.chunks_exact(4));
    let (ct, vt) = (c4.remainder(), v4.remainder());
    for (c, v) in c4.zip(v4) {
        for l in 0..4 {
            s[l] += v[l].into() * x(c[l] as usize);
        }
    }
    for (l, (&c, &v)) in ct.iter().zip(vt).enumerate() {
        s[l] += v.into() * x(c as usize);
    }
    (s[0] + s[1]) + (s[2] + s[3])
}

/// a · b over contiguous slices of equal length, with [`gather_dot`]'s four
/// partial sums (the envelope factor's sweeps and inner products).
#[inline(always)]
pub fn contiguous_dot(a: &[f64], b: &[f64]) -> f64 {
    let b = &b[..a.len()];
    let mut s = [0.0f64; 4];
    let (a4, b4) = (a.chunks_exact(4), b.chunks_exact(4));
    let (at, bt) = (a4.remainder(), b4.remainder());
    for (x, y) in a4.zip(b4) {
        for l in 0..4 {
            s[l] += x[l] * y[l];
        }
    }
    for (l, (&x, &y)) in at.iter().zip(bt).enumerate() {
        s[l] += x * y;
    }
    (s[0] + s[1]) + (s[2] + s[3])
}

/// A square sparse matrix in compressed sparse row form with sorted column
/// indices. `u32` indices: they were the fastest in SpMV here (NUMERICS.md).
///
/// Symmetric matrices store both triangles, so the same arrays read as CSC
/// describe the same matrix (that is how they are handed to faer).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CsrMatrix {
    pub n: usize,
    pub row_ptr: Vec<u32>,
    pub col: Vec<u32>,
    pub val: Vec<f64>,
}

impl CsrMatrix {
    pub fn nnz(&self) -> usize {
        self.col.len()
    }

    /// Build from (row, col, value) triplets; duplicates are summed. For
    /// tests and small problems; the time loop assembles CSR directly.
    pub fn from_triplets(n: usize, triplets: &[(usize, usize, f64)]) -> Self {
        let mut rows: Vec<Vec<(u32, f64)>> = vec![Vec::new(); n];
        for &(i, j, v) in triplets {
            rows[i].push((j as u32, v));
        }
        let mut m = CsrMatrix {
            n,
            row_ptr: vec![0],
            ..Default::default()
        };
        for row in &mut rows {
            row.sort_by_key(|e| e.0);
            let mut last: Option<u32> = None;
            for &(j, v) in row.iter() {
                if last == Some(j) {
                    *m.val.last_mut().unwrap() += v;
                } else {
                    m.col.push(j);
                    m.val.push(v);
                    last = Some(j);
                }
            }
            m.row_ptr.push(m.col.len() as u32);
        }
        m
    }

    #[inline(always)]
    pub fn row(&self, i: usize) -> (&[u32], &[f64]) {
        let (a, b) = (self.row_ptr[i] as usize, self.row_ptr[i + 1] as usize);
        (&self.col[a..b], &self.val[a..b])
    }

    /// (A x)_i ([`gather_dot`]'s four partial sums).
    #[inline(always)]
    pub fn row_dot(&self, i: usize, x: &[f64]) -> f64 {
        let (c, v) = self.row(i);
        gather_dot(c, v, |j| x[j])
    }

    /// y = A x (rows in parallel, each row summed in a fixed order: deterministic).
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        y.par_iter_mut()
            .with_min_len(1024)
            .enumerate()
            .for_each(|(i, yi)| *yi = self.row_dot(i, x));
    }

    /// r = b − A x.
    pub fn residual(&self, b: &[f64], x: &[f64], r: &mut [f64]) {
        r.par_iter_mut()
            .with_min_len(1024)
            .enumerate()
            .for_each(|(i, ri)| *ri = b[i] - self.row_dot(i, x));
    }

    /// Largest |a_ij| over row i's off-diagonal entries (0 for a row
    /// without any): the scale of the strength and drop tests.
    pub fn max_off_diagonal(&self, i: usize) -> f64 {
        let (c, v) = self.row(i);
        c.iter()
            .zip(v)
            .filter(|(&j, _)| j as usize != i)
            .fold(0.0f64, |m, (_, &x)| m.max(x.abs()))
    }

    /// The diagonal entry of row `i` (0 when absent).
    pub fn diag(&self, i: usize) -> f64 {
        let (c, v) = self.row(i);
        match c.binary_search(&(i as u32)) {
            Ok(k) => v[k],
            Err(_) => 0.0,
        }
    }

    /// Largest |A_ij − A_ji| (0 for a symmetric matrix).
    pub fn asymmetry(&self) -> f64 {
        let mut worst: f64 = 0.0;
        for i in 0..self.n {
            let (c, v) = self.row(i);
            for k in 0..c.len() {
                let j = c[k] as usize;
                let (cj, vj) = self.row(j);
                let aji = match cj.binary_search(&(i as u32)) {
                    Ok(m) => vj[m],
                    Err(_) => 0.0,
                };
                worst = worst.max((v[k] - aji).abs());
            }
        }
        worst
    }

    /// Resize for `n` rows and `nnz` entries, keeping the capacity
    /// (no allocation once the buffers are large enough).
    pub fn reset(&mut self, n: usize, nnz: usize) {
        self.n = n;
        self.row_ptr.resize(n + 1, 0);
        self.col.resize(nnz, 0);
        self.val.resize(nnz, 0.0);
    }

    /// Fill rows in parallel once `row_ptr` is final: `f(i, cols, vals)` writes
    /// row i (the slices have the row's length).
    pub fn fill_rows(&mut self, f: impl Fn(usize, &mut [u32], &mut [f64]) + Sync) {
        let row_ptr = &self.row_ptr;
        let wc = DisjointWriter::new(&mut self.col);
        let wv = DisjointWriter::new(&mut self.val);
        (0..self.n).into_par_iter().with_min_len(256).for_each(|i| {
            let r = row_ptr[i] as usize..row_ptr[i + 1] as usize;
            // SAFETY: rows own disjoint ranges of col/val.
            let (c, v) = unsafe { (wc.slice(r.clone()), wv.slice(r)) };
            f(i, c, v);
        });
    }
}

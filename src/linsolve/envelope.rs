//! Envelope (skyline) Cholesky for small SPD matrices whose rows stay close
//! to the diagonal: L is stored row by row from each row's first non-zero
//! column to the diagonal, where all of its fill lies (Jennings 1966, Comput.
//! J. 9:281; George & Liu 1981, ch. 4). No ordering and no symbolic phase,
//! so for the deflation's coarse matrix (a few hundred rows numbered along
//! the cell-sorted fine rows, half-bandwidth a few tens) it is several times
//! cheaper to build than the general sparse factorisation, and its solves
//! are two passes over contiguous rows.

use super::csr::contiguous_dot;
use super::{CsrMatrix, SolveError};

/// L Lᵀ = A on A's row envelope; buffers kept between factorisations.
#[derive(Default, Clone, Debug)]
pub struct Envelope {
    n: usize,
    /// First column of row i's envelope.
    first: Vec<u32>,
    /// Row i of L occupies `ptr[i]..ptr[i + 1]` (columns first[i]..=i).
    ptr: Vec<usize>,
    l: Vec<f64>,
    /// 1 / L_ii: the sweeps multiply instead of dividing, since a division
    /// on the sweeps' dependency chain costs several multiplications.
    inv_pivot: Vec<f64>,
}

impl Envelope {
    /// Entries of the envelope of `a` (the lower triangle from each row's
    /// first column to its diagonal): the storage and, squared per row,
    /// the work a factorisation takes.
    pub fn size(a: &CsrMatrix) -> usize {
        (0..a.n).map(|i| i + 1 - first_column(a, i)).sum()
    }

    /// Factorise `a` (symmetric, sorted rows, both triangles stored).
    pub fn factorise(&mut self, a: &CsrMatrix) -> Result<(), SolveError> {
        let n = a.n;
        self.n = n;
        self.first.clear();
        self.ptr.clear();
        self.ptr.push(0);
        for i in 0..n {
            let f = first_column(a, i);
            self.first.push(f as u32);
            self.ptr.push(self.ptr[i] + i + 1 - f);
        }
        self.l.clear();
        self.l.resize(self.ptr[n], 0.0);
        self.inv_pivot.clear();
        self.inv_pivot.resize(n, 0.0);
        for i in 0..n {
            let (fi, pi) = (self.first[i] as usize, self.ptr[i]);
            // Row i of A's lower triangle into its envelope row.
            let (cols, vals) = a.row(i);
            for (&j, &v) in cols.iter().zip(vals) {
                if j as usize <= i {
                    self.l[pi + j as usize - fi] = v;
                }
            }
            // L_ij = (a_ij − Σ_k L_ik L_jk) / L_jj over the columns both
            // envelopes share, then the pivot.
            let (done, row) = self.l.split_at_mut(pi);
            let row = &mut row[..i + 1 - fi];
            for j in fi..i {
                let (fj, pj) = (self.first[j] as usize, self.ptr[j]);
                let k0 = fi.max(fj);
                let lj = &done[pj + k0 - fj..pj + j - fj];
                let li = &row[k0 - fi..j - fi];
                row[j - fi] = (row[j - fi] - contiguous_dot(li, lj)) * self.inv_pivot[j];
            }
            let d = row[i - fi] - contiguous_dot(&row[..i - fi], &row[..i - fi]);
            if !(d > 0.0) {
                return Err(SolveError::NotPositiveDefinite {
                    solver: "envelope cholesky",
                    row: i,
                    pivot: d,
                });
            }
            row[i - fi] = d.sqrt();
            self.inv_pivot[i] = 1.0 / row[i - fi];
        }
        Ok(())
    }

    /// x ← A⁻¹ x with the last factor.
    pub fn solve_in_place(&self, x: &mut [f64]) {
        self.forward(x, 0..self.n);
        self.backward(x);
    }

    /// Rows `rows` of the forward sweep x ← L⁻¹ x, the rows before them
    /// already swept. Row i reads only x[..=i], so `x` may be the prefix
    /// `..rows.end` (the deflation sweeps its first rows while other threads
    /// still write the later ones).
    pub fn forward(&self, x: &mut [f64], rows: std::ops::Range<usize>) {
        for i in rows {
            let (fi, pi) = (self.first[i] as usize, self.ptr[i]);
            let row = &self.l[pi..pi + i - fi];
            x[i] = (x[i] - contiguous_dot(row, &x[fi..i])) * self.inv_pivot[i];
        }
    }

    /// The backward sweep x ← L⁻ᵀ x.
    pub fn backward(&self, x: &mut [f64]) {
        let n = self.n;
        for i in (0..n).rev() {
            let (fi, pi) = (self.first[i] as usize, self.ptr[i]);
            let row = &self.l[pi..pi + i - fi];
            let xi = x[i] * self.inv_pivot[i];
            x[i] = xi;
            for (y, l) in x[fi..i].iter_mut().zip(row) {
                *y -= l * xi;
            }
        }
    }
}

/// The first stored column of row i, or i itself.
fn first_column(a: &CsrMatrix, i: usize) -> usize {
    a.row(i).0.first().map_or(i, |&j| (j as usize).min(i))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linsolve::tests::{laplacian_2d, max_abs_diff};

    /// Guards the envelope factor: A x = b solved to rounding on a banded
    /// SPD matrix (the five-point Laplacian, half-bandwidth m), against a
    /// product with A; and an indefinite matrix is refused with its row.
    #[test]
    fn solves_a_banded_spd_system_and_refuses_an_indefinite_one() {
        let a = laplacian_2d(12, 0.1);
        assert_eq!(
            Envelope::size(&a),
            (0..144)
                .map(|i: usize| if i == 0 {
                    1
                } else if i < 12 {
                    2
                } else {
                    13
                })
                .sum::<usize>()
        );
        let x0: Vec<f64> = (0..a.n).map(|i| (i as f64 * 0.7).sin()).collect();
        let mut b = vec![0.0; a.n];
        a.mul_vec(&x0, &mut b);
        let mut e = Envelope::default();
        e.factorise(&a).unwrap();
        e.solve_in_place(&mut b);
        let err = max_abs_diff(&b, &x0);
        assert!(err < 1e-12, "{err:e}");
        let bad = laplacian_2d(5, -5.0);
        assert!(matches!(
            e.factorise(&bad),
            Err(SolveError::NotPositiveDefinite { .. })
        ));
    }
}

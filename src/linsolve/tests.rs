use super::*;

/// The largest |v_i|.
pub(crate) fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// The largest |a_i − b_i|.
pub(crate) fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(u, v)| (u - v).abs())
        .fold(0.0, f64::max)
}

/// 2-D five-point Laplacian with Dirichlet boundary: SPD, an M-matrix.
pub(crate) fn laplacian_2d(m: usize, shift: f64) -> CsrMatrix {
    let n = m * m;
    let mut t = Vec::new();
    for iy in 0..m {
        for ix in 0..m {
            let i = iy * m + ix;
            t.push((i, i, 4.0 + shift));
            if ix > 0 {
                t.push((i, i - 1, -1.0));
            }
            if ix + 1 < m {
                t.push((i, i + 1, -1.0));
            }
            if iy > 0 {
                t.push((i, i - m, -1.0));
            }
            if iy + 1 < m {
                t.push((i, i + m, -1.0));
            }
        }
    }
    CsrMatrix::from_triplets(n, &t)
}

fn all_solvers() -> Vec<Box<dyn LinearSolver>> {
    let p = IterativeParams {
        rel_tol: 1e-10,
        max_iter: 2000,
    };
    let ic = |blocks| IccgParams {
        rel_tol: 1e-10,
        max_iter: 2000,
        ranges: blocks,
        deflation: false,
        drop: 0.0,
        factor: Factor::Ic0,
        omega: MDIC_OMEGA,
    };
    vec![
        Box::new(Cg::new(p)),
        Box::new(Iccg::new(ic(1))),
        Box::new(Iccg::new(ic(3))),
        Box::new(Iccg::new(IccgParams {
            deflation: true,
            drop: 0.0,
            ..ic(2)
        })),
        Box::new(Cholesky::new()),
    ]
}

/// Guards each solver on a small SPD system with a known solution.
#[test]
fn every_solver_solves_a_small_spd_system() {
    let a = laplacian_2d(12, 0.0);
    let x_true: Vec<f64> = (0..a.n).map(|i| (i as f64 * 0.1).sin()).collect();
    let mut b = vec![0.0; a.n];
    a.mul_vec(&x_true, &mut b);
    for mut s in all_solvers() {
        let mut x = vec![0.0; a.n];
        let st = s.solve(&a, &b, &mut x).unwrap();
        assert!(
            st.rel_residual < 1e-9,
            "{}: residual {}",
            s.name(),
            st.rel_residual
        );
        let err = max_abs_diff(&x, &x_true);
        assert!(err < 1e-7, "{}: max error {err}", s.name());
    }
}

/// Guards the typed failure: an indefinite matrix is an error, never a panic
/// or a silent wrong answer.
#[test]
fn indefinite_matrix_is_an_error_for_every_solver() {
    // Shift the Laplacian's spectrum (eigenvalues in (0, 8)) to straddle 0.
    let a = laplacian_2d(8, -4.0);
    let b: Vec<f64> = (0..a.n).map(|i| 1.0 + (i % 3) as f64).collect();
    for mut s in all_solvers() {
        let mut x = vec![0.0; a.n];
        match s.solve(&a, &b, &mut x) {
            Err(SolveError::NotPositiveDefinite { .. }) => {}
            other => panic!("{}: expected NotPositiveDefinite, got {other:?}", s.name()),
        }
    }
}

#[test]
fn iteration_cap_gives_no_convergence_with_numbers() {
    let a = laplacian_2d(30, 0.0);
    let b = vec![1.0; a.n];
    let mut s = Cg::new(IterativeParams {
        rel_tol: 1e-12,
        max_iter: 5,
    });
    let mut x = vec![0.0; a.n];
    match s.solve(&a, &b, &mut x) {
        Err(SolveError::NoConvergence {
            iterations: 5,
            rel_residual,
            ..
        }) => assert!(rel_residual > 1e-12),
        other => panic!("expected NoConvergence, got {other:?}"),
    }
}

/// Warm start: starting from the solution needs no iteration.
#[test]
fn warm_start_from_solution_needs_no_iterations() {
    let a = laplacian_2d(10, 0.0);
    let b = vec![1.0; a.n];
    let mut x = vec![0.0; a.n];
    let mut s = Iccg::new(IccgParams {
        ranges: 1,
        deflation: false,
        drop: 0.0,
        rel_tol: 1e-10,
        max_iter: 500,
        factor: Factor::Ic0,
        omega: MDIC_OMEGA,
    });
    let cold = s.solve(&a, &b, &mut x).unwrap();
    let warm = s.solve(&a, &b, &mut x).unwrap();
    assert!(cold.iterations > 3);
    assert_eq!(warm.iterations, 0);
}

/// The direct solver keeps its symbolic analysis when only values change.
#[test]
fn cholesky_reuses_symbolic_analysis_for_same_pattern() {
    let a = laplacian_2d(10, 0.0);
    let mut a2 = a.clone();
    a2.val.iter_mut().for_each(|v| *v *= 2.0);
    let b = vec![1.0; a.n];
    let mut s = Cholesky::new();
    let mut x = vec![0.0; a.n];
    assert!(!s.solve(&a, &b, &mut x).unwrap().symbolic_reused);
    let x1 = x.clone();
    assert!(s.solve(&a2, &b, &mut x).unwrap().symbolic_reused);
    for (p, q) in x.iter().zip(&x1) {
        approx::assert_relative_eq!(*p * 2.0, *q, max_relative = 1e-10);
    }
    let b3 = laplacian_2d(11, 0.0);
    let mut x3 = vec![0.0; b3.n];
    assert!(
        !s.solve(&b3, &vec![1.0; b3.n], &mut x3)
            .unwrap()
            .symbolic_reused
    );
}

/// Independent cross-check of faer's factorisation against nalgebra-sparse's
/// CscCholesky on the same matrix.
#[test]
fn cholesky_agrees_with_nalgebra_sparse() {
    let a = laplacian_2d(9, 0.5);
    let b: Vec<f64> = (0..a.n).map(|i| (i as f64).cos()).collect();
    let mut x = vec![0.0; a.n];
    Cholesky::new().solve(&a, &b, &mut x).unwrap();
    let mut coo = nalgebra_sparse::CooMatrix::new(a.n, a.n);
    for i in 0..a.n {
        let (c, v) = a.row(i);
        for k in 0..c.len() {
            coo.push(i, c[k] as usize, v[k]);
        }
    }
    let csc = nalgebra_sparse::CscMatrix::from(&coo);
    let chol = nalgebra_sparse::factorization::CscCholesky::factor(&csc).unwrap();
    let rhs = nalgebra_sparse::na::DMatrix::from_column_slice(a.n, 1, &b);
    let y = chol.solve(&rhs);
    for i in 0..a.n {
        approx::assert_relative_eq!(x[i], y[(i, 0)], max_relative = 1e-10, epsilon = 1e-12);
    }
}

/// IC(0) of a tridiagonal matrix has no dropped fill, so it is the exact
/// Cholesky factor up to the f32 rounding of its off-diagonal values: one
/// PCG iteration brings the residual to the f32 level (below 1e-6).
#[test]
fn ic0_is_exact_on_a_tridiagonal_matrix() {
    let n = 50;
    let mut t = Vec::new();
    for i in 0..n {
        t.push((i, i, 2.5));
        if i > 0 {
            t.push((i, i - 1, -1.0));
            t.push((i - 1, i, -1.0));
        }
    }
    let a = CsrMatrix::from_triplets(n, &t);
    let b = vec![1.0; n];
    let mut x = vec![0.0; n];
    let st = Iccg::new(IccgParams {
        ranges: 1,
        deflation: false,
        drop: 0.0,
        rel_tol: 1e-6,
        max_iter: 1,
        factor: Factor::Ic0,
        omega: MDIC_OMEGA,
    })
    .solve(&a, &b, &mut x)
    .unwrap();
    assert!(
        st.rel_residual < 1e-6,
        "residual {} after one iteration",
        st.rel_residual
    );
}

/// The four-lane gathered product reads every entry once, whatever the
/// row length (the tail after the last full group of four included):
/// small integers make every partial sum exact, so any order gives the
/// same bits, and a skipped or doubled entry would show.
#[test]
fn gather_dot_sums_every_entry_of_every_row_length() {
    let x: Vec<f64> = (0..40).map(|k| (k % 7) as f64 - 3.0).collect();
    for len in 0..=11usize {
        let cols: Vec<u32> = (0..len).map(|k| (3 * k as u32 + 1) % 40).collect();
        let vals: Vec<f32> = (0..len).map(|k| (k as f32) - 4.0).collect();
        let expected: f64 = cols
            .iter()
            .zip(&vals)
            .map(|(&c, &v)| v as f64 * x[c as usize])
            .sum();
        assert_eq!(
            gather_dot(&cols, &vals, |j| x[j]),
            expected,
            "row length {len}"
        );
    }
}

/// Guards SpMV against sprs's product on a random-valued sparse matrix.
#[test]
fn spmv_matches_sprs() {
    let a = laplacian_2d(7, 1.0);
    let x: Vec<f64> = (0..a.n).map(|i| (i as f64 * 0.7).sin()).collect();
    let mut y = vec![0.0; a.n];
    a.mul_vec(&x, &mut y);
    let indptr: Vec<usize> = a.row_ptr.iter().map(|&v| v as usize).collect();
    let indices: Vec<usize> = a.col.iter().map(|&v| v as usize).collect();
    let m = sprs::CsMat::new((a.n, a.n), indptr, indices, a.val.clone());
    let xv = ndarray_free_mul(&m, &x);
    for i in 0..a.n {
        approx::assert_relative_eq!(y[i], xv[i], max_relative = 1e-14, epsilon = 1e-14);
    }
}

fn ndarray_free_mul(m: &sprs::CsMat<f64>, x: &[f64]) -> Vec<f64> {
    let xs = sprs::CsVec::new(x.len(), (0..x.len()).collect(), x.to_vec());
    let y = m * &xs;
    let mut out = vec![0.0; x.len()];
    for (i, v) in y.iter() {
        out[i] = *v;
    }
    out
}

/// Guards the block preconditioner: iterations stay close to the one-block
/// IC(0) and far below plain CG, and the answer is the same.
#[test]
fn block_ic0_stays_close_to_ic0() {
    let a = laplacian_2d(60, 0.01);
    let b: Vec<f64> = (0..a.n).map(|i| ((i * 7919) % 13) as f64 - 6.0).collect();
    let run = |s: &mut dyn LinearSolver| {
        let mut x = vec![0.0; a.n];
        let st = s.solve(&a, &b, &mut x).unwrap();
        (st.iterations, x)
    };
    let p = |blocks| IccgParams {
        rel_tol: 1e-10,
        max_iter: 5000,
        ranges: blocks,
        deflation: false,
        drop: 0.0,
        factor: Factor::Ic0,
        omega: MDIC_OMEGA,
    };
    let (i1, x1) = run(&mut Iccg::new(p(1)));
    let (i4, x4) = run(&mut Iccg::new(p(4)));
    let (icg, _) = run(&mut Cg::new(p(1).iterative()));
    assert!(
        i4 as f64 <= 1.3 * i1 as f64,
        "4 blocks {i4} vs 1 block {i1}"
    );
    assert!(i4 < icg, "4 blocks {i4} vs CG {icg}");
    let scale = max_abs(&x1);
    assert!(x1
        .iter()
        .zip(&x4)
        .all(|(a, b)| (a - b).abs() < 1e-7 * scale));
}

/// Guards determinism: the block preconditioner gives bit-identical
/// iterates on 1 and 2 threads.
#[test]
fn iccg_is_bit_identical_across_thread_counts() {
    let a = laplacian_2d(70, 0.0);
    let b: Vec<f64> = (0..a.n).map(|i| (i as f64 * 0.13).sin()).collect();
    let solve = |threads, deflation| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut x = vec![0.0; a.n];
            Iccg::new(IccgParams {
                rel_tol: 1e-10,
                max_iter: 5000,
                ranges: 4,
                deflation,
                drop: 0.0,
                factor: Factor::Ic0,
                omega: MDIC_OMEGA,
            })
            .solve(&a, &b, &mut x)
            .unwrap();
            x
        })
    };
    for deflation in [false, true] {
        let (x1, x2) = (solve(1, deflation), solve(2, deflation));
        assert!(
            x1.iter().zip(&x2).all(|(a, b)| a.to_bits() == b.to_bits()),
            "deflation {deflation}"
        );
    }
}

/// An MPS-like Laplacian on an `mx` × `my` grid, ordered column by column
/// (as the cell-sorted particles are): neighbours within 2.1 spacings with
/// weight 2.1/r − 1, A = diag(Σw + shift) − W. An M-matrix whose stencil (12
/// neighbours) is wider than one grid column, so a cut needs a separator
/// several rows deep.
fn mps_like(mx: usize, my: usize, shift: f64) -> CsrMatrix {
    let re = 2.1f64;
    let mut t = Vec::new();
    for ix in 0..mx {
        for iy in 0..my {
            let i = ix * my + iy;
            let mut diag = shift;
            for dx in -2i64..=2 {
                for dy in -2i64..=2 {
                    let (jx, jy) = (ix as i64 + dx, iy as i64 + dy);
                    let r = ((dx * dx + dy * dy) as f64).sqrt();
                    if (dx, dy) == (0, 0) || r > re {
                        continue;
                    }
                    let w = re / r - 1.0;
                    diag += w;
                    if jx >= 0 && jy >= 0 && (jx as usize) < mx && (jy as usize) < my {
                        t.push((i, jx as usize * my + jy as usize, -w));
                    }
                }
            }
            t.push((i, i, diag));
        }
    }
    CsrMatrix::from_triplets(mx * my, &t)
}

/// Dense IC(0) of P A Pᵀ (P from `order`) on the pattern of its lower
/// triangle, solved for r: the textbook algorithm, to check the sparse
/// factor's reordering, separator and backward sweep against.
fn dense_ic0_apply(a: &CsrMatrix, order: &[u32], r: &[f64]) -> Vec<f64> {
    let n = a.n;
    let mut pos = vec![0; n];
    for (p, &i) in order.iter().enumerate() {
        pos[i as usize] = p;
    }
    let mut m = vec![vec![0.0f64; n]; n];
    for i in 0..n {
        let (c, v) = a.row(i);
        for k in 0..c.len() {
            m[pos[i]][pos[c[k] as usize]] = v[k];
        }
    }
    let pattern: Vec<Vec<bool>> = m
        .iter()
        .map(|row| row.iter().map(|&x| x != 0.0).collect())
        .collect();
    let mut l = vec![vec![0.0f64; n]; n];
    for i in 0..n {
        for j in 0..i {
            if pattern[i][j] {
                let s: f64 = (0..j).map(|k| l[i][k] * l[j][k]).sum();
                l[i][j] = (m[i][j] - s) / l[j][j];
            }
        }
        let s: f64 = (0..i).map(|k| l[i][k] * l[i][k]).sum();
        l[i][i] = (m[i][i] - s).sqrt();
    }
    let mut y = vec![0.0; n];
    for p in 0..n {
        let s: f64 = (0..p).map(|k| l[p][k] * y[k]).sum();
        y[p] = (r[order[p] as usize] - s) / l[p][p];
    }
    for p in (0..n).rev() {
        let s: f64 = (p + 1..n).map(|k| l[k][p] * y[k]).sum();
        y[p] = (y[p] - s) / l[p][p];
    }
    let mut z = vec![0.0; n];
    for p in 0..n {
        z[order[p] as usize] = y[p];
    }
    z
}

/// Guards the cut IC(0): with 1 to 4 ranges it is the complete IC(0) of the
/// reordered matrix (the dense textbook factor on the same order; f32
/// off-diagonals allow 1e-5), every range row is coupled only to its own
/// range and the separator, and the separator is eliminated last.
#[test]
fn cut_ic0_is_the_complete_ic0_of_its_order() {
    let a = mps_like(14, 9, 0.05);
    let r: Vec<f64> = (0..a.n).map(|i| ((i * 37) % 11) as f64 - 5.0).collect();
    for blocks in 1..=4 {
        let mut ic = Ic0::default();
        ic.factorise(&a, blocks).unwrap();
        let order = ic.elimination_order().to_vec();
        let sep = ic.separator_len();
        if blocks == 1 {
            assert_eq!(sep, 0);
            assert!(order.iter().enumerate().all(|(p, &i)| p == i as usize));
        } else {
            // A cut through a 9-row column with a 2-column-wide stencil.
            assert!(
                sep >= 9 * (blocks - 1) && sep < a.n / 2,
                "{blocks} ranges: separator {sep}"
            );
        }
        // Decoupling: two rows outside the separator are neighbours only
        // inside one range (ranges are runs of the elimination order).
        let mut range_of = vec![usize::MAX; a.n];
        let body = a.n - sep;
        let mut range = 0;
        for p in 0..body {
            let i = order[p] as usize;
            if p > 0 && i < order[p - 1] as usize {
                range += 1;
            }
            range_of[i] = range;
        }
        for i in 0..a.n {
            for &j in a.row(i).0 {
                let (ri, rj) = (range_of[i], range_of[j as usize]);
                assert!(ri == usize::MAX || rj == usize::MAX || ri == rj);
            }
        }
        let mut z = vec![0.0; a.n];
        ic.apply(&r, &mut z);
        let want = dense_ic0_apply(&a, &order, &r);
        let scale = max_abs(&want);
        for i in 0..a.n {
            assert!(
                (z[i] - want[i]).abs() <= 1e-5 * scale,
                "{blocks} ranges, row {i}: {} vs {}",
                z[i],
                want[i]
            );
        }
    }
}

/// Guards the balance of the cut: a deep block (columns of 100 rows, so
/// the neighbouring columns' entries lie 100 rows away) before a shallow
/// one (columns of 8) with about the same non-zeros. Ranges of equal
/// non-zeros would cut at the blocks' border, leaving the deep range's
/// sweeps about a third longer; the cut counts far entries twice, so it
/// goes into the deep block and the two ranges' costs, counted here
/// independently, agree to within one column.
#[test]
fn the_cut_balances_far_entries_against_near_ones() {
    let (deep, shallow) = (mps_like(8, 100, 0.05), mps_like(100, 8, 0.05));
    let n = deep.n + shallow.n;
    let mut t = Vec::new();
    for (m, off) in [(&deep, 0), (&shallow, deep.n)] {
        for i in 0..m.n {
            let (c, v) = m.row(i);
            t.extend(
                c.iter()
                    .zip(v)
                    .map(|(&j, &w)| (off + i, off + j as usize, w)),
            );
        }
    }
    let a = CsrMatrix::from_triplets(n, &t);
    let (nnz_deep, nnz_shallow) = (
        a.row_ptr[deep.n] as f64,
        (a.nnz() - a.row_ptr[deep.n] as usize) as f64,
    );
    assert!(
        (nnz_deep / nnz_shallow - 1.0).abs() < 0.05,
        "{nnz_deep} vs {nnz_shallow}"
    );
    let mut ic = Ic0::default();
    ic.factorise(&a, 2).unwrap();
    let s = ic.range_starts()[1];
    let cost = |rows: std::ops::Range<usize>| -> usize {
        rows.map(|i| {
            a.row(i)
                .0
                .iter()
                .map(|&j| {
                    if (j as i64 - i as i64).abs() > 64 {
                        2
                    } else {
                        1
                    }
                })
                .sum::<usize>()
        })
        .sum()
    };
    let far = (0..deep.n)
        .flat_map(|i| a.row(i).0.iter().map(move |&j| (j as i64 - i as i64).abs()))
        .filter(|&d| d > 64)
        .count();
    assert!(
        far as f64 > 0.3 * nnz_deep,
        "the deep block has far entries: {far}"
    );
    assert!(
        s < deep.n - 100,
        "the cut at row {s} lies inside the deep block ({} rows)",
        deep.n
    );
    let (c0, c1) = (cost(0..s) as f64, cost(s..n) as f64);
    let column = cost(0..100) as f64;
    assert!((c0 - c1).abs() <= column, "range costs {c0} and {c1}");
}

/// Guards the point of the separator: cutting into ranges drops nothing, so
/// the iterations stay within a few of the one-range IC(0) on the
/// MPS-like matrix (block-Jacobi IC(0) needed 17 % more on the hydraulic
/// jump).
#[test]
fn cut_ic0_needs_about_the_iterations_of_one_range() {
    let a = mps_like(120, 40, 1e-3);
    let b: Vec<f64> = (0..a.n).map(|i| ((i * 7919) % 13) as f64 - 6.0).collect();
    let iterations = |blocks| {
        let mut x = vec![0.0; a.n];
        Iccg::new(IccgParams {
            rel_tol: 1e-8,
            max_iter: 5000,
            ranges: blocks,
            deflation: false,
            drop: 0.0,
            factor: Factor::Ic0,
            omega: MDIC_OMEGA,
        })
        .solve(&a, &b, &mut x)
        .unwrap()
        .iterations
    };
    let one = iterations(1);
    for blocks in [2, 4] {
        let it = iterations(blocks);
        eprintln!("{blocks} ranges: {it} iterations, 1 range: {one}");
        assert!(
            it <= one + 2,
            "{blocks} ranges: {it} iterations, 1 range: {one}"
        );
    }
}

/// Guards the deflation (deflated PCG): on a 2-D Laplacian it reaches the same
/// solution, to the tolerance, in fewer iterations than IC(0) alone (the
/// coarse space takes out the smooth modes IC(0) leaves), with any range count.
#[test]
fn deflation_cuts_iterations_and_keeps_the_solution() {
    let a = laplacian_2d(80, 1e-4);
    let b: Vec<f64> = (0..a.n)
        .map(|i| ((i * 7919) % 113) as f64 / 113.0 - 0.3)
        .collect();
    let solve = |deflation: bool, ranges: usize| {
        let mut s = Iccg::new(IccgParams {
            rel_tol: 1e-10,
            max_iter: 5000,
            ranges,
            deflation,
            drop: 0.0,
            factor: Factor::Ic0,
            omega: MDIC_OMEGA,
        });
        let mut x = vec![0.0; a.n];
        let st = s.solve(&a, &b, &mut x).unwrap();
        (st, x)
    };
    let (plain, xp) = solve(false, 1);
    for ranges in [1, 2] {
        let (defl, xd) = solve(true, ranges);
        eprintln!(
            "IC(0): {} iterations; deflated, {ranges} ranges: {}",
            plain.iterations, defl.iterations
        );
        assert!(defl.rel_residual <= 1e-10, "{}", defl.rel_residual);
        assert!(
            (defl.iterations as f64) < 0.7 * plain.iterations as f64,
            "deflated {} vs plain {}",
            defl.iterations,
            plain.iterations
        );
        let err = max_abs_diff(&xd, &xp);
        let scale = max_abs(&xp);
        assert!(err <= 1e-7 * scale, "max difference {err:e} of {scale:e}");
    }
}

/// `a` without its weak off-diagonal entries (|a_ij| < drop ·
/// min(max_k≠i |a_ik|, max_k≠j |a_jk|)), each added to its row's diagonal:
/// the sparsified copy, made the obvious way, that `drop` factorises
/// without making it.
fn sparsified(a: &CsrMatrix, drop: f64) -> CsrMatrix {
    let cut: Vec<f64> = (0..a.n).map(|i| drop * a.max_off_diagonal(i)).collect();
    let mut t = Vec::new();
    for i in 0..a.n {
        let (c, v) = a.row(i);
        for (&j, &x) in c.iter().zip(v) {
            let j = j as usize;
            if j == i || x.abs() >= cut[i].min(cut[j]) {
                t.push((i, j, x));
            } else {
                t.push((i, i, x));
            }
        }
    }
    CsrMatrix::from_triplets(a.n, &t)
}

/// Guards `drop`: the factor is that of the sparsified copy (which keeps
/// row sums and symmetry), and ICCG with it (with and without deflation)
/// still reaches the tolerance on the full matrix, to the same solution.
#[test]
fn dropped_entries_are_lumped_and_the_solve_is_unchanged() {
    let a = mps_like(40, 30, 1e-3);
    let s = sparsified(&a, 0.25);
    // re = 2.1: the four neighbours at distance 2 (w = 0.05 against 1.1 at
    // distance 1) fall below the cut, so 9 of 13 entries per inner row stay.
    assert!(s.nnz() * 10 < a.nnz() * 8, "{} of {}", s.nnz(), a.nnz());
    assert_eq!(s.asymmetry(), 0.0);
    for i in 0..a.n {
        let (sa, ss) = (
            a.row(i).1.iter().sum::<f64>(),
            s.row(i).1.iter().sum::<f64>(),
        );
        assert!(
            (sa - ss).abs() <= 1e-12 * a.diag(i),
            "row {i}: {sa} vs {ss}"
        );
    }
    // One range (no separator, whose rows are chosen on the full pattern):
    // dropping during the factorisation gives the copy's factor exactly.
    let r: Vec<f64> = (0..a.n).map(|i| (i as f64 * 0.11).sin()).collect();
    let cut: Vec<f64> = (0..a.n).map(|i| 0.25 * a.max_off_diagonal(i)).collect();
    let (mut of_copy, mut dropped) = (Ic0::default(), Ic0::default());
    of_copy.factorise(&s, 1).unwrap();
    dropped.factorise_dropped(&a, 1, Some(&cut)).unwrap();
    let (mut z1, mut z2) = (vec![0.0; a.n], vec![0.0; a.n]);
    of_copy.apply(&r, &mut z1);
    dropped.apply(&r, &mut z2);
    assert_eq!(z1, z2);
    let b: Vec<f64> = (0..a.n).map(|i| (i as f64 * 0.37).cos()).collect();
    let solve = |drop: f64, deflation: bool| {
        let mut x = vec![0.0; a.n];
        let st = Iccg::new(IccgParams {
            rel_tol: 1e-10,
            max_iter: 5000,
            ranges: 2,
            deflation,
            drop,
            factor: Factor::Ic0,
            omega: MDIC_OMEGA,
        })
        .solve(&a, &b, &mut x)
        .unwrap();
        (st, x)
    };
    let (_, x0) = solve(0.0, false);
    let scale = max_abs(&x0);
    for deflation in [false, true] {
        let (st, x) = solve(0.25, deflation);
        assert!(st.rel_residual <= 1e-10, "{}", st.rel_residual);
        let err = max_abs_diff(&x, &x0);
        assert!(
            err <= 1e-7 * scale,
            "deflation {deflation}: {err:e} of {scale:e}"
        );
    }
}

/// DIC of `s` taken in the elimination order `order`, applied to `r`,
/// straight from its definition: d_p = s_pp − Σ_{q<p} s_pq² / d_q and
/// M = (D + L) D⁻¹ (D + L)ᵀ, L the strictly lower part in that order.
fn dic_reference_apply(s: &CsrMatrix, order: &[u32], r: &[f64]) -> Vec<f64> {
    let n = s.n;
    let mut pos = vec![0usize; n];
    for (p, &i) in order.iter().enumerate() {
        pos[i as usize] = p;
    }
    // Lower part of the permuted matrix, by positions.
    let lower: Vec<Vec<(usize, f64)>> = order
        .iter()
        .map(|&i| {
            let (c, v) = s.row(i as usize);
            c.iter()
                .zip(v)
                .map(|(&j, &x)| (pos[j as usize], x))
                .filter(|&(q, _)| q < pos[i as usize])
                .collect()
        })
        .collect();
    let mut d = vec![0.0; n];
    for p in 0..n {
        d[p] = s.diag(order[p] as usize) - lower[p].iter().map(|&(q, x)| x * x / d[q]).sum::<f64>();
    }
    let mut y = vec![0.0; n];
    for p in 0..n {
        let rp = r[order[p] as usize];
        y[p] = (rp - lower[p].iter().map(|&(q, x)| x * y[q]).sum::<f64>()) / d[p];
    }
    let mut w: Vec<f64> = (0..n).map(|p| d[p] * y[p]).collect();
    for p in (0..n).rev() {
        w[p] /= d[p];
        let zp = w[p];
        for &(q, x) in &lower[p] {
            w[q] -= x * zp;
        }
    }
    let mut z = vec![0.0; n];
    for p in 0..n {
        z[order[p] as usize] = w[p];
    }
    z
}

/// Guards the drop path of DIC (the kept entries compacted without a
/// branch, the separator's rows visited in their own order): with one
/// range and with two (a separator), the factor is DIC of the sparsified
/// copy in the factor's elimination order, to the f32 storage of L.
#[test]
fn dropped_dic_is_dic_of_the_sparsified_copy() {
    let a = mps_like(40, 30, 1e-3);
    let s = sparsified(&a, 0.25);
    let cut: Vec<f64> = (0..a.n).map(|i| 0.25 * a.max_off_diagonal(i)).collect();
    let r: Vec<f64> = (0..a.n).map(|i| (i as f64 * 0.11).sin()).collect();
    for ranges in [1, 2] {
        let mut ic = Ic0::with_factor(Factor::Dic);
        ic.factorise_dropped(&a, ranges, Some(&cut)).unwrap();
        assert_eq!(ic.separator_len() > 0, ranges > 1);
        let mut z = vec![0.0; a.n];
        ic.apply(&r, &mut z);
        let want = dic_reference_apply(&s, ic.elimination_order(), &r);
        let scale = max_abs(&want);
        let err = max_abs_diff(&z, &want);
        assert!(err <= 1e-5 * scale, "ranges {ranges}: {err:e} of {scale:e}");
    }
}

/// Guards `factor = "dic"`: on the five-point Laplacian IC(0) creates no
/// inner products on its pattern (the rows it couples share no earlier
/// column), so DIC is IC(0) there, bit for bit; on the wider MPS stencil the
/// two differ, and DIC-PCG still reaches the tolerance to the same solution.
#[test]
fn dic_is_ic0_on_the_five_point_stencil_and_solves_the_wider_one() {
    let factor = |a: &CsrMatrix, factor: Factor, r: &[f64]| {
        let mut ic = Ic0::with_factor(factor);
        ic.factorise(a, 2).unwrap();
        let mut z = vec![0.0; a.n];
        ic.apply(r, &mut z);
        z
    };
    let five = laplacian_2d(30, 0.0);
    let r: Vec<f64> = (0..five.n).map(|i| (i as f64 * 0.23).sin()).collect();
    assert_eq!(
        factor(&five, Factor::Ic0, &r),
        factor(&five, Factor::Dic, &r)
    );
    let wide = mps_like(40, 30, 1e-3);
    let r: Vec<f64> = (0..wide.n).map(|i| (i as f64 * 0.23).sin()).collect();
    assert_ne!(
        factor(&wide, Factor::Ic0, &r),
        factor(&wide, Factor::Dic, &r)
    );
    let solve = |factor: Factor| {
        let mut x = vec![0.0; wide.n];
        let st = Iccg::new(IccgParams {
            rel_tol: 1e-10,
            ranges: 2,
            deflation: true,
            factor,
            ..IccgParams::default()
        })
        .solve(&wide, &r, &mut x)
        .unwrap();
        assert!(st.rel_residual <= 1e-10, "{factor:?}: {}", st.rel_residual);
        x
    };
    let (x_ic, x_dic) = (solve(Factor::Ic0), solve(Factor::Dic));
    let scale = max_abs(&x_ic);
    let err = max_abs_diff(&x_ic, &x_dic);
    assert!(err <= 1e-7 * scale, "{err:e} of {scale:e}");
}

/// Guards both coarse factors of the deflation: on the Laplacian in its
/// own order E is banded (the envelope factor), on a scrambled numbering it
/// is not (the sparse Cholesky). Either way the deflated start solves the
/// coarse problem: Zᵀ (b − A x) = 0 after it, so a second correction moves
/// x by rounding only.
#[test]
fn deflated_start_solves_the_coarse_problem_with_either_factor() {
    let a = laplacian_2d(100, 1e-3);
    let n = a.n;
    // A symmetric permutation: i ↦ 7919 i mod n (7919 is prime to 10⁴).
    let perm: Vec<usize> = (0..n).map(|i| i * 7919 % n).collect();
    let mut t = Vec::new();
    for i in 0..n {
        let (c, v) = a.row(i);
        for (&j, &x) in c.iter().zip(v) {
            t.push((perm[i], perm[j as usize], x));
        }
    }
    let scrambled = CsrMatrix::from_triplets(n, &t);
    for (m, envelope) in [(&a, true), (&scrambled, false)] {
        let row_max: Vec<f64> = (0..n).map(|i| m.max_off_diagonal(i)).collect();
        let mut d = super::deflation::Deflation::default();
        d.build(m, &row_max, 0.5).unwrap();
        assert_eq!(d.uses_envelope(), envelope);
        let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.3).cos()).collect();
        let mut x = vec![0.0; n];
        d.correct_start(m, &b, &mut x);
        let first = x.clone();
        d.correct_start(m, &b, &mut x);
        let scale = max_abs(&first);
        assert!(scale > 0.0);
        let moved = max_abs_diff(&x, &first);
        assert!(
            moved <= 1e-10 * scale,
            "envelope {envelope}: moved {moved:e} of {scale:e}"
        );
    }
}

/// Guards `factor = "mdic"` (Gustafsson's row-sum condition on DIC): at
/// ω = 1, M e = A e, so applying M⁻¹ to A's row sums gives back the ones
/// vector (to the f32 storage of L), with one range and with a separator,
/// on the full pattern and with a drop cut (whose lumping keeps the row
/// sums too); DIC misses it, so the check can fail. At the default ω,
/// MDIC-PCG reaches the tolerance to IC(0)-PCG's solution.
#[test]
fn mdic_keeps_row_sums_and_solves_to_the_same_solution() {
    let a = mps_like(40, 30, 1e-3);
    let ones = vec![1.0; a.n];
    let mut row_sums = vec![0.0; a.n];
    a.mul_vec(&ones, &mut row_sums);
    let cut: Vec<f64> = (0..a.n).map(|i| 0.25 * a.max_off_diagonal(i)).collect();
    let back = |factor: Factor, omega: f64, ranges: usize, cut: Option<&[f64]>| {
        let mut ic = Ic0::with_factor(factor);
        ic.omega = omega;
        ic.factorise_dropped(&a, ranges, cut).unwrap();
        let mut z = vec![0.0; a.n];
        ic.apply(&row_sums, &mut z);
        max_abs_diff(&z, &ones)
    };
    for ranges in [1, 2] {
        for drop in [None, Some(&cut[..])] {
            let dropped = drop.is_some();
            let err = back(Factor::Mdic, 1.0, ranges, drop);
            assert!(
                err <= 1e-4,
                "mdic, ranges {ranges}, dropped {dropped}: M⁻¹ A e off e by {err:e}"
            );
            let dic = back(Factor::Dic, 1.0, ranges, drop);
            assert!(
                dic > 1e-2,
                "dic, ranges {ranges}, dropped {dropped}: {dic:e} (the check cannot fail)"
            );
        }
    }
    let r: Vec<f64> = (0..a.n).map(|i| (i as f64 * 0.23).sin()).collect();
    let solve = |factor: Factor| {
        let mut x = vec![0.0; a.n];
        let st = Iccg::new(IccgParams {
            rel_tol: 1e-10,
            ranges: 2,
            factor,
            ..IccgParams::default()
        })
        .solve(&a, &r, &mut x)
        .unwrap();
        assert!(st.rel_residual <= 1e-10, "{factor:?}: {}", st.rel_residual);
        (x, st.iterations)
    };
    let ((x_ic, it_ic), (x_m, it_m), (_, it_dic)) =
        (solve(Factor::Ic0), solve(Factor::Mdic), solve(Factor::Dic));
    eprintln!("iterations: ic0 {it_ic}, dic {it_dic}, mdic {it_m}");
    let scale = max_abs(&x_ic);
    let err = max_abs_diff(&x_ic, &x_m);
    assert!(err <= 1e-7 * scale, "{err:e} of {scale:e}");
}

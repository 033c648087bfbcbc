use super::*;
use crate::config::scene::SceneConfig;
use crate::config::{parse_scene, parse_variant};
use crate::kernel::Standard;
use crate::linsolve::SolverConfig;
use crate::math::Vector;
use crate::neighbours::{CandidateList, Radii, Rows, Space};

fn constants() -> (Constants, SceneConfig) {
    let scene = parse_scene(
        r#"
name = "t"
l0 = 0.1
end_time = 1.0
[time_step]
kind = "fixed"
dt = 1e-3
[geometry]
kind = "blocks"
domain = { min = [0.0, 0.0], max = [1.0, 1.0] }
fluid = [ { min = [0.0, 0.0], max = [1.0, 1.0] } ]
"#,
        "t.toml",
        &[],
    )
    .unwrap();
    let variant = parse_variant(
        r#"
name = "v"
kernel = "standard"
[free_surface]
kind = "number_density"
[viscosity]
kind = "none"
[pressure]
solver = { kind = "cholesky" }
"#,
        "v.toml",
        &[],
    )
    .unwrap();
    (
        Constants::new(
            variant.kernel,
            variant.radii,
            scene.lattice(),
            scene.l0,
            scene.fluid,
        ),
        scene,
    )
}

fn lattice(m: usize, l0: f64) -> (Vec<Vector>, Vec<Kind>, Pairs, Radii) {
    let mut pos = Vec::new();
    for iy in 0..m {
        for ix in 0..m {
            pos.push([ix as f64 * l0, iy as f64 * l0]);
        }
    }
    let kind = vec![Kind::Fluid; pos.len()];
    let radii = Radii {
        number_density: 2.1 * l0,
        gradient: 2.1 * l0,
        laplacian: 3.1 * l0,
    };
    let pairs = pairs_for(&pos, &kind, radii);
    (pos, kind, pairs, radii)
}

/// Pairs of `pos` inside `radii` (standard kernel), in a box with 1 m of margin.
fn pairs_for(pos: &[Vector], kind: &[Kind], radii: Radii) -> Pairs {
    let hi = pos.iter().fold(0.0f64, |a, r| a.max(r[0]).max(r[1]));
    let space = Space {
        min: [-1.0, -1.0],
        max: [hi + 1.0; 2],
        period_x: None,
    };
    let mut cand = CandidateList::new(radii.max(), 0.0);
    cand.build(&space, pos, kind);
    let mut pairs = Pairs::with_extras(true, true);
    pairs.refresh::<Standard>(&cand, &space, &radii, pos, kind, Rows::FluidAndWall);
    pairs
}

/// Guards the gradient model: exact for a linear pressure field at interior
/// particles in each pair form (the minimum-pressure shift, the symmetric
/// p_i term and the difference all cancel on a symmetric neighbourhood).
#[test]
fn gradient_is_exact_for_linear_pressure_in_the_interior() {
    use crate::config::variant::GradientForm;
    let (c, _) = constants();
    let m = 14;
    let (pos, kind, pairs, _) = lattice(m, 0.1);
    let (gx, gy) = (300.0, -9810.0);
    let p: Vec<f64> = pos.iter().map(|r| 5e4 + gx * r[0] + gy * r[1]).collect();
    let dt = 1e-3;
    for form in [
        GradientForm::Minimum,
        GradientForm::Symmetric,
        GradientForm::Difference,
    ] {
        let (mut q, mut v) = (pos.clone(), vec![[0.0; 2]; pos.len()]);
        correct(form, &c, &pairs, &kind, &p, dt, &mut q, &mut v);
        for i in 0..pos.len() {
            let (ix, iy) = (i % m, i / m);
            if ix.min(iy).min(m - 1 - ix).min(m - 1 - iy) >= 3 {
                // v = −Δt ∇p/ρ
                approx::assert_relative_eq!(v[i][0], -dt * gx / c.rho, max_relative = 1e-9);
                approx::assert_relative_eq!(v[i][1], -dt * gy / c.rho, max_relative = 1e-9);
                approx::assert_relative_eq!(q[i][1] - pos[i][1], dt * v[i][1], max_relative = 1e-9);
            }
        }
    }
}

/// Guards the assembled system: symmetric, diagonally dominant, one row per
/// non-surface particle, and the three solvers agree on it.
#[test]
fn pressure_matrix_is_symmetric_and_solvers_agree() {
    let (c, _) = constants();
    let (pos, kind, pairs, _) = lattice(24, 0.1);
    let mut n = vec![0.0; pos.len()];
    crate::free_surface::number_density(&pairs, &kind, &mut n);
    // Compress the interior a little so the source term is non-trivial.
    for (i, ni) in n.iter_mut().enumerate() {
        *ni *= 1.0 + 0.01 * ((i as f64) * 0.37).sin();
    }
    let surface: Vec<bool> = n.iter().map(|&v| v < 0.97 * c.n0()).collect();
    let cfg = |solver| crate::config::variant::PressureConfig {
        source: Default::default(),
        gradient: Default::default(),
        gradient_correction: Default::default(),
        laplacian: Default::default(),
        compressibility: 0.45e-9,
        clamp_negative: false,
        warm_start: true,
        solver,
    };
    let mut results = Vec::new();
    // Every registered solver, iterative ones tightened to 1e-12.
    for solver in SolverConfig::every_default().into_iter().map(tightened) {
        let mut ps = PressureSolve::new(cfg(solver));
        let mut p = vec![0.0; pos.len()];
        let st = ps
            .solve(
                &c,
                &pairs,
                &kind,
                &n,
                &surface,
                &vec![[0.0; 2]; pos.len()],
                StartOfStep::default(),
                1e-3,
                &mut p,
            )
            .unwrap();
        assert_eq!(st.system.unknowns, surface.iter().filter(|s| !**s).count());
        assert_eq!(ps.a.asymmetry(), 0.0);
        for u in 0..ps.a.n {
            let (cols, vals) = ps.a.row(u);
            let off: f64 = cols
                .iter()
                .zip(vals)
                .filter(|(j, _)| **j as usize != u)
                .map(|(_, v)| v.abs())
                .sum();
            assert!(ps.a.diag(u) >= off, "row {u} not diagonally dominant");
        }
        results.push(p);
    }
    let scale = results[0].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for r in &results[1..] {
        let diff = r
            .iter()
            .zip(&results[0])
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(
            diff < 1e-8 * scale,
            "solvers differ by {diff} (scale {scale})"
        );
    }
}

/// Guards the textbook's exceptional processing: a group of unknowns with
/// no path to a free-surface particle gets its diagonal doubled; one
/// surface particle connects the whole block and nothing is doubled.
#[test]
fn isolated_groups_get_doubled_diagonals() {
    let (c, _) = constants();
    let (pos, kind, pairs, _) = lattice(12, 0.1);
    let mut n = vec![0.0; pos.len()];
    crate::free_surface::number_density(&pairs, &kind, &mut n);
    let cfg = crate::config::variant::PressureConfig {
        source: Default::default(),
        gradient: Default::default(),
        gradient_correction: Default::default(),
        laplacian: Default::default(),
        compressibility: 0.45e-9,
        clamp_negative: true,
        warm_start: true,
        solver: SolverConfig::Cholesky(Default::default()),
    };
    let vel = vec![[0.0; 2]; pos.len()];
    let mut closed = PressureSolve::new(cfg);
    let mut p = vec![0.0; pos.len()];
    let none = vec![false; pos.len()];
    let st = closed
        .solve(
            &c,
            &pairs,
            &kind,
            &n,
            &none,
            &vel,
            StartOfStep::default(),
            1e-3,
            &mut p,
        )
        .unwrap();
    assert_eq!(st.system.isolated, pos.len());
    let mut open = PressureSolve::new(cfg);
    let mut one = none.clone();
    one[0] = true;
    let st = open
        .solve(
            &c,
            &pairs,
            &kind,
            &n,
            &one,
            &vel,
            StartOfStep::default(),
            1e-3,
            &mut p,
        )
        .unwrap();
    assert_eq!(st.system.isolated, 0);
    // The search runs per chunk of unknowns (one per thread) and then across
    // chunk borders: with the only seed in the first chunk, every thread
    // count must still connect the whole block, with the same matrix.
    for threads in [1, 2, 3, 5] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut again = PressureSolve::new(cfg);
        let st = pool.install(|| {
            again
                .solve(
                    &c,
                    &pairs,
                    &kind,
                    &n,
                    &one,
                    &vel,
                    StartOfStep::default(),
                    1e-3,
                    &mut p,
                )
                .unwrap()
        });
        assert_eq!(st.system.isolated, 0, "{threads} threads");
        assert_eq!(again.a.val, open.a.val, "{threads} threads");
    }
    // Same row (particle 50 is unknown 50 in `closed`, 49 in `open`): doubled diagonal.
    approx::assert_relative_eq!(
        closed.a.diag(50),
        2.0 * open.a.diag(49),
        max_relative = 1e-12
    );
}

/// Guards the point of the symmetric form: its pair forces are equal and
/// opposite, so the gradient changes no total momentum, for any pressures on
/// any (here jittered) particle set; the minimum form does not have this.
#[test]
fn symmetric_gradient_conserves_momentum() {
    use crate::config::variant::GradientForm;
    let (c, _) = constants();
    let m = 10;
    let (pos0, kind, _, radii) = lattice(m, 0.1);
    // Jitter the lattice (deterministic), then rebuild the pairs.
    let pos: Vec<Vector> = pos0
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let a = (i as f64 * 12.9898).sin() * 43758.5453;
            let b = (i as f64 * 78.233).sin() * 12345.678;
            [
                r[0] + 0.02 * (a - a.floor() - 0.5),
                r[1] + 0.02 * (b - b.floor() - 0.5),
            ]
        })
        .collect();
    let pairs = pairs_for(&pos, &kind, radii);
    let p: Vec<f64> = (0..pos.len())
        .map(|i| 1e3 * (1.0 + ((i * 7919) % 101) as f64 / 101.0))
        .collect();
    let total = |form| {
        let (mut q, mut v) = (pos.clone(), vec![[0.0; 2]; pos.len()]);
        correct(form, &c, &pairs, &kind, &p, 1e-3, &mut q, &mut v);
        v.iter().fold([0.0, 0.0], |s, u| [s[0] + u[0], s[1] + u[1]])
    };
    let scale = 1e-3 * 2e3 / c.rho * c.gradient_coef / (0.1 * 0.1) * 0.1;
    for form in [GradientForm::Symmetric, GradientForm::Cmps] {
        let sym = total(form);
        assert!(
            sym[0].abs() < 1e-12 * scale && sym[1].abs() < 1e-12 * scale,
            "{}: {sym:?}",
            form.name()
        );
    }
    let min = total(GradientForm::Minimum);
    assert!(min[0].abs().max(min[1].abs()) > 1e-6 * scale, "{min:?}");
}

/// `s` with its relative tolerance (if it has one) set to 1e-12.
fn tightened(s: SolverConfig) -> SolverConfig {
    crate::choice::adjusted(&s, &[("rel_tol", toml::Value::Float(1e-12))]).unwrap()
}

/// CMPS as published: its p̂_j term cancels a uniform gradient. On the ideal
/// lattice with a linear pressure, p − p̂ is the same at every interior
/// particle, so Σ_j [(p_i − p̂_i) + (p_j − p̂_j)] r_ij w_ij/r² = 0: the
/// interior feels no pressure force at all (the minimum form gives the exact
/// gradient on the same field, see above).
#[test]
fn cmps_as_published_cancels_a_uniform_gradient() {
    use crate::config::variant::GradientForm;
    let (c, _) = constants();
    let m = 14;
    let (pos, kind, pairs, _) = lattice(m, 0.1);
    let p: Vec<f64> = pos
        .iter()
        .map(|r| 5e4 + 300.0 * r[0] - 9810.0 * r[1])
        .collect();
    let dt = 1e-3;
    let (mut q, mut v) = (pos.clone(), vec![[0.0; 2]; pos.len()]);
    correct(
        GradientForm::Cmps,
        &c,
        &pairs,
        &kind,
        &p,
        dt,
        &mut q,
        &mut v,
    );
    let exact = dt * 9810.0 / c.rho;
    for i in 0..pos.len() {
        let (ix, iy) = (i % m, i / m);
        // p̂_j is uniform once j's own neighbourhood is full: 2 radii in.
        if ix.min(iy).min(m - 1 - ix).min(m - 1 - iy) >= 5 {
            assert!(
                v[i][0].abs().max(v[i][1].abs()) < 1e-9 * exact,
                "{i}: {:?}",
                v[i]
            );
        }
    }
}

/// GC makes the difference form exact for a linear field on a perturbed
/// arrangement (the uncorrected form is off by percents there), and falls
/// back to d/n⁰ at the free surface and where the neighbourhood is one-sided.
#[test]
fn gradient_correction_is_exact_for_linear_fields_on_a_perturbed_lattice() {
    use crate::config::variant::GradientForm;
    use crate::pressure::{Gradient, GradientCorrection};
    let (c, _) = constants();
    let m = 14;
    let (pos0, kind, _, radii) = lattice(m, 0.1);
    let pos: Vec<Vector> = pos0
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let a = (i as f64 * 12.9898).sin() * 43758.5453;
            let b = (i as f64 * 78.233).sin() * 12345.678;
            [
                r[0] + 0.03 * (a - a.floor() - 0.5),
                r[1] + 0.03 * (b - b.floor() - 0.5),
            ]
        })
        .collect();
    let pairs = pairs_for(&pos, &kind, radii);
    let (gx, gy) = (300.0, -9810.0);
    let p: Vec<f64> = pos.iter().map(|r| 5e4 + gx * r[0] + gy * r[1]).collect();
    let dt = 1e-3;
    let interior = |i: usize| {
        let (ix, iy) = (i % m, i / m);
        ix.min(iy).min(m - 1 - ix).min(m - 1 - iy) >= 3
    };
    let mut surface = vec![false; pos.len()];
    surface[m * 7 + 7] = true;
    let run = |enabled: bool, surface: &[bool]| {
        let mut g = Gradient::new(
            GradientForm::Difference,
            GradientCorrection {
                enabled,
                surface: false,
                ..Default::default()
            },
        );
        let (mut q, mut v) = (pos.clone(), vec![[0.0; 2]; pos.len()]);
        g.correct(&c, &pairs, &kind, surface, &p, dt, &mut q, &mut v);
        (v, g.fallbacks)
    };
    let want = [-dt * gx / c.rho, -dt * gy / c.rho];
    let (v, fallbacks) = run(true, &surface);
    let mut worst_plain = 0.0f64;
    let (plain, _) = run(false, &surface);
    for i in (0..pos.len()).filter(|&i| interior(i) && !surface[i]) {
        approx::assert_relative_eq!(v[i][1], want[1], max_relative = 1e-9);
        approx::assert_relative_eq!(v[i][0], want[0], epsilon = 1e-9 * want[1].abs());
        worst_plain = worst_plain.max((plain[i][1] / want[1] - 1.0).abs());
    }
    assert!(
        worst_plain > 0.01,
        "the perturbation should spoil the plain form: {worst_plain}"
    );
    // The flagged particle (`surface = false`) and the one-sided corners
    // keep the plain gradient.
    let i = m * 7 + 7;
    assert_eq!(v[i], plain[i]);
    assert_eq!(v[0], plain[0]);
    assert!(fallbacks > 1 && fallbacks < pos.len() / 2, "{fallbacks}");
}

/// The higher-order Laplacian HL (Khayyer & Gotoh 2010): its assembled row
/// is (1/n⁰) Σ_j (p_j − p_i)·3re/r³ for w = re/r − 1 in 2-D, checked against
/// that sum over the lattice offsets; the system stays symmetric and
/// diagonally dominant. On the ideal lattice its value for p = x² + y²
/// (exact Laplacian 4) is printed: HL is not scaled by λ and is not exact.
#[test]
fn higher_order_laplacian_has_the_published_weights() {
    use crate::pressure::LaplacianModel;
    let (c, _) = constants();
    let m = 20;
    let (pos, kind, pairs, radii) = lattice(m, 0.1);
    let np = pos.len();
    let mut n = vec![0.0; np];
    crate::free_surface::number_density(&pairs, &kind, &mut n);
    let surface = vec![false; np];
    let cfg = crate::config::variant::PressureConfig {
        laplacian: LaplacianModel::HigherOrder,
        compressibility: 0.0,
        solver: SolverConfig::Cholesky(Default::default()),
        ..Default::default()
    };
    let mut ps = PressureSolve::new(cfg);
    let vel = vec![[0.0; 2]; np];
    ps.assemble_only(
        &c,
        &pairs,
        &kind,
        &n,
        &surface,
        &vel,
        StartOfStep::default(),
        1e-3,
        &[],
    );
    assert_eq!(ps.a.asymmetry(), 0.0);
    let centre = m * (m / 2) + m / 2;
    let u = ps.unknowns.index[centre] as usize;
    let (cols, vals) = ps.a.row(u);
    // A = −(1/ρ)⟨∇²⟩: (A φ)_i = −(1/ρ)(1/n⁰) Σ φ_ij 3re/r³.
    let phi: Vec<f64> = pos
        .iter()
        .map(|r| {
            let (x, y) = (r[0] - pos[centre][0], r[1] - pos[centre][1]);
            x * x + y * y
        })
        .collect();
    let a_phi: f64 = cols
        .iter()
        .zip(vals)
        .map(|(&j, &a)| a * phi[ps.unknowns.particle[j as usize] as usize])
        .sum();
    let re = radii.laplacian;
    let l0 = 0.1;
    let mut s = 0.0;
    for dy in -4i32..=4 {
        for dx in -4i32..=4 {
            let r = l0 * ((dx * dx + dy * dy) as f64).sqrt();
            if r > 0.0 && r < re {
                s += r * r * 3.0 * re / (r * r * r);
            }
        }
    }
    let n0 = c.lattice_laplacian.n0;
    approx::assert_relative_eq!(-c.rho * a_phi, s / n0, max_relative = 1e-9);
    println!(
        "HL of x² + y² on the ideal lattice (re = 3.1 l0): {:.3} (exact 4)",
        s / n0
    );
    for u in 0..ps.a.n {
        let (cols, vals) = ps.a.row(u);
        let off: f64 = cols
            .iter()
            .zip(vals)
            .filter(|(j, _)| **j as usize != u)
            .map(|(_, v)| v.abs())
            .sum();
        assert!(ps.a.diag(u) >= off * (1.0 - 1e-12), "row {u}");
    }
}

/// A rate source keeps the last pressure in its compressibility term,
/// α (p^{k+1} − p^k)/Δt²: at rest b is α p^k/Δt²; a number-density source
/// does not read p^k.
#[test]
fn rate_sources_remember_the_last_pressure() {
    use crate::pressure::source::{Divergence, HigherOrder};
    let (c, _) = constants();
    let (pos, kind, pairs, _) = lattice(10, 0.1);
    let np = pos.len();
    let mut n = vec![0.0; np];
    crate::free_surface::number_density(&pairs, &kind, &mut n);
    let n0 = c.n0();
    let surface: Vec<bool> = n.iter().map(|&v| v < 0.97 * n0).collect();
    let vel = vec![[0.0; 2]; np];
    let previous: Vec<f64> = (0..np).map(|i| 1e3 + i as f64).collect();
    let (alpha, dt) = (1e-8, 1e-3);
    for (source, memory) in [
        (SourceTerm::Divergence(Divergence {}), true),
        (SourceTerm::Hs(HigherOrder::default()), true),
        (SourceTerm::default(), false),
    ] {
        let cfg = crate::config::variant::PressureConfig {
            source,
            compressibility: alpha,
            solver: SolverConfig::Cholesky(Default::default()),
            ..Default::default()
        };
        let mut ps = PressureSolve::new(cfg);
        let at_n0 = vec![n0; np];
        let start = StartOfStep {
            n: &at_n0,
            rate: &vec![0.0; np],
        };
        ps.assemble_only(
            &c, &pairs, &kind, &at_n0, &surface, &vel, start, dt, &previous,
        );
        for (u, &i) in ps.unknowns.particle.iter().enumerate() {
            let want = if memory {
                alpha / (dt * dt) * previous[i as usize]
            } else {
                0.0
            };
            approx::assert_relative_eq!(ps.b[u], want, max_relative = 1e-12);
        }
    }
}

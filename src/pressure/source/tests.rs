//! Each source against an exact result on a lattice (perturbed where the
//! operator is meant to hold on any arrangement).

use super::*;
use crate::kernel::{Kernel, Quadratic, Standard};
use crate::neighbours::{CandidateList, Radii, Rows, Space};
use crate::particles::Kind;

const L0: f64 = 0.1;
const M: usize = 16;

fn radii() -> Radii {
    Radii {
        number_density: 2.1 * L0,
        gradient: 2.1 * L0,
        laplacian: 3.1 * L0,
    }
}

/// An M×M lattice, each particle moved by up to `jitter`·l0 (seeded).
fn lattice(jitter: f64) -> Vec<Vector> {
    let mut s = 12345u64;
    let mut rnd = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64) / (1u64 << 53) as f64 - 0.5
    };
    let mut pos = Vec::new();
    for iy in 0..M {
        for ix in 0..M {
            pos.push([
                (ix as f64 + jitter * rnd()) * L0,
                (iy as f64 + jitter * rnd()) * L0,
            ]);
        }
    }
    pos
}

fn pairs<K: Kernel>(pos: &[Vector]) -> Pairs {
    let kind = vec![Kind::Fluid; pos.len()];
    let space = Space {
        min: [-1.0, -1.0],
        max: [3.0, 3.0],
        period_x: None,
    };
    let r = radii();
    let mut cand = CandidateList::new(r.max(), 0.0);
    cand.build(&space, pos, &kind);
    let mut p = Pairs::with_extras(true, true);
    p.refresh::<K>(&cand, &space, &r, pos, &kind, Rows::FluidAndWall);
    p
}

fn interior(i: usize, margin: usize) -> bool {
    let (ix, iy) = (i % M, i / M);
    ix.min(iy).min(M - 1 - ix).min(M - 1 - iy) >= margin
}

fn all_unknowns(n: usize) -> Unknowns {
    let mut u = Unknowns::default();
    u.number(n, |_| true);
    u
}

/// A smooth, non-linear velocity field.
fn velocity(r: Vector) -> Vector {
    let (x, y) = (r[0], r[1]);
    [
        0.3 + 0.5 * x - 0.2 * y + 0.4 * x * y,
        -0.1 + 0.2 * x + 0.3 * y * y,
    ]
}

/// The number-density rate HS uses is the exact time derivative of n under
/// the particles' velocities: it matches a central difference of n at
/// r ± εu, on a perturbed lattice, for two kernels.
#[test]
fn number_density_rate_is_the_derivative_of_the_number_density() {
    fn check<K: Kernel>() {
        let pos = lattice(0.3);
        let vel: Vec<Vector> = pos.iter().map(|&r| velocity(r)).collect();
        let p = pairs::<K>(&pos);
        let eps = 1e-6;
        let moved = |s: f64| -> Vec<f64> {
            let q: Vec<Vector> = pos
                .iter()
                .zip(&vel)
                .map(|(r, u)| [r[0] + s * eps * u[0], r[1] + s * eps * u[1]])
                .collect();
            let pq = pairs::<K>(&q);
            let mut n = vec![0.0; q.len()];
            crate::free_surface::number_density(&pq, &vec![Kind::Fluid; q.len()], &mut n);
            n
        };
        let (np, nm) = (moved(1.0), moved(-1.0));
        for i in (0..pos.len()).filter(|&i| interior(i, 3)) {
            let fd = (np[i] - nm[i]) / (2.0 * eps);
            let rate = number_density_rate(&p, &vel, i);
            assert!(
                (rate - fd).abs() < 1e-5 * (1.0 + fd.abs()),
                "{}: particle {i}: rate {rate} vs central difference {fd}",
                K::INFO.name
            );
        }
    }
    check::<Standard>();
    check::<Quadratic>();
}

/// The divergence source is −(∇·u)/Δt, exact for a linear velocity field on
/// the ideal lattice; the mixed source adds γ(nᵏ − n⁰)/(n⁰Δt²) from the
/// start of the step and ignores n*.
#[test]
fn divergence_and_mixed_sources_on_a_linear_field() {
    let pos = lattice(0.0);
    let p = pairs::<Standard>(&pos);
    let np = pos.len();
    let (a, d) = (0.7, -0.25);
    let vel: Vec<Vector> = pos
        .iter()
        .map(|r| [a * r[0] + 0.1 * r[1], 0.3 * r[0] + d * r[1]])
        .collect();
    let mut n = vec![0.0; np];
    crate::free_surface::number_density(&p, &vec![Kind::Fluid; np], &mut n);
    let n0 = n[M * (M / 2) + M / 2];
    let unk = all_unknowns(np);
    let nk: Vec<f64> = (0..np)
        .map(|i| n0 * (1.0 + 0.01 * (i as f64 * 0.3).sin()))
        .collect();
    let n_star: Vec<f64> = (0..np)
        .map(|i| n0 * (1.0 - 0.02 * (i as f64 * 0.7).cos()))
        .collect();
    let zeros = vec![0.0; np];
    let dt = 1e-3;
    let input = SourceInput {
        pairs: &p,
        unknowns: &unk,
        n: &n_star,
        vel: &vel,
        start: StartOfStep {
            n: &nk,
            rate: &zeros,
        },
        n0,
        dt,
    };
    let mut b = vec![0.0; np];
    SourceTerm::Divergence(Divergence {}).fill(&input, &mut b);
    for i in (0..np).filter(|&i| interior(i, 3)) {
        approx::assert_relative_eq!(b[i], -(a + d) / dt, max_relative = 1e-9);
    }
    let gamma = 0.03;
    SourceTerm::Mixed(Mixed { gamma }).fill(&input, &mut b);
    for i in (0..np).filter(|&i| interior(i, 3)) {
        let want = gamma * (nk[i] - n0) / (n0 * dt * dt) - (a + d) / dt;
        approx::assert_relative_eq!(b[i], want, max_relative = 1e-9);
    }
}

/// ECS: zero at rest whatever the density error (its coefficients are
/// dynamic), and with a rate it adds |e|·rate + |rate|·e (Khayyer & Gotoh
/// 2011), both terms pushing the density back to n⁰; HS's number-density
/// term γ does so at rest too.
#[test]
fn error_compensating_source_is_dynamic_and_restoring() {
    let pos = lattice(0.0);
    let p = pairs::<Standard>(&pos);
    let np = pos.len();
    let still = vec![[0.0; 2]; np];
    let unk = all_unknowns(np);
    let n0 = 10.0;
    let dt = 1e-3;
    let compressed = vec![n0 * 1.02; np];
    let (zero, rising) = (vec![0.0; np], vec![50.0; np]);
    let mut b = vec![0.0; np];
    let fill = |rate: &[f64], ecs: bool, gamma: f64, b: &mut [f64]| {
        let input = SourceInput {
            pairs: &p,
            unknowns: &unk,
            n: &compressed,
            vel: &still,
            start: StartOfStep {
                n: &compressed,
                rate,
            },
            n0,
            dt,
        };
        SourceTerm::Hs(HigherOrder { ecs, gamma }).fill(&input, b);
    };
    fill(&zero, true, 0.0, &mut b);
    assert!(b.iter().all(|&v| v == 0.0), "ECS at rest must vanish");
    fill(&rising, true, 0.0, &mut b);
    let e: f64 = 0.02;
    let want = (e.abs() * 50.0 + 50.0 * e) / (n0 * dt);
    for &v in &b {
        approx::assert_relative_eq!(v, want, max_relative = 1e-12);
        assert!(v > 0.0);
    }
    fill(&rising, false, 0.0, &mut b);
    assert!(
        b.iter().all(|&v| v == 0.0),
        "HS alone reads only u*, here zero"
    );
    // The number-density term restores the density at rest too, where ECS
    // vanishes: γ (nᵏ − n⁰)/(n⁰ Δt²), with or without ECS.
    let gamma = 0.02;
    for ecs in [false, true] {
        fill(&zero, ecs, gamma, &mut b);
        for &v in &b {
            approx::assert_relative_eq!(v, gamma * e / (dt * dt), max_relative = 1e-12);
        }
    }
}

/// The effective sound speed uses the source's own density weight.
#[test]
fn sound_speed_follows_the_source() {
    let mut cfg = crate::pressure::PressureConfig {
        compressibility: 1e-8,
        ..Default::default()
    };
    approx::assert_relative_eq!(cfg.sound_speed(1000.0), (0.2f64 / 1e-5).sqrt());
    cfg.source = SourceTerm::Hs(HigherOrder {
        ecs: true,
        gamma: 0.02,
    });
    approx::assert_relative_eq!(cfg.sound_speed(1000.0), (1.0f64 / 1e-5).sqrt());
    cfg.source = SourceTerm::Mixed(Mixed { gamma: 0.01 });
    approx::assert_relative_eq!(cfg.sound_speed(1000.0), (0.01f64 / 1e-5).sqrt());
}

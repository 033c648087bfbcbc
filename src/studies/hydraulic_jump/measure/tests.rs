use super::*;

const L0: Real = 0.1;

/// Water on the l0 lattice with depth h(x) (rounded to whole layers) from
/// x = 0 to 55 m, moving at u(x).
fn channel(
    h: impl Fn(Real) -> Real,
    u: impl Fn(Real) -> Real,
) -> (Vec<Vector>, Vec<Vector>, Vec<Kind>) {
    let (mut pos, mut vel) = (Vec::new(), Vec::new());
    for ix in 0..550 {
        let x = (ix as Real + 0.5) * L0;
        let layers = (h(x) / L0).round() as usize;
        for iy in 0..layers {
            pos.push([x, (iy as Real + 0.5) * L0]);
            vel.push([u(x), 0.0]);
        }
    }
    let kind = vec![Kind::Fluid; pos.len()];
    (pos, vel, kind)
}

fn measure(pos: &[Vector], vel: &[Vector], kind: &[Kind]) -> (Profile, Jump) {
    let p = JumpParams::for_l0(L0, 1.0, 1.0);
    let prof = depth_profile(pos, vel, kind, 0.0, 55.0, 0.0, L0, &p.depth);
    let j = detect(&prof, &p, 55.0);
    (prof, j)
}

/// The observer's measurement of the default hydraulic-jump layout (weir at 55 m).
fn observe(pos: &[Vector], vel: &[Vector], kind: &[Kind]) -> JumpSample {
    let layout = crate::geometry::HydraulicJumpGeometry::default().layout();
    let o = JumpObserver::new(layout, L0, None).unwrap();
    o.measure(pos, vel, kind, 1.0).0
}

/// Guards the detector on a step from 0.6 m to 4 m at x = 20 m.
#[test]
fn step_profile_gives_toe_at_the_step_and_both_depths() {
    let (pos, vel, kind) = channel(
        |x| if x < 20.0 { 0.6 } else { 4.0 },
        |x| if x < 20.0 { 12.0 } else { 1.8 },
    );
    let (prof, j) = measure(&pos, &vel, &kind);
    approx::assert_relative_eq!(prof.h[10], 0.6, epsilon = 1e-9);
    approx::assert_relative_eq!(j.y1, 0.6, epsilon = 1e-9);
    approx::assert_relative_eq!(j.y2, 4.0, epsilon = 1e-9);
    // The crossing lies between the last jet bin and the first deep bin.
    assert!((j.x1 - 20.0).abs() <= 0.2, "x1 = {}", j.x1);
    // The jet: q = 12 m/s × 0.6 m measured at the gate, V1 = q / y1.
    let s = observe(&pos, &vel, &kind);
    approx::assert_relative_eq!(s.discharge, 7.2, max_relative = 1e-12);
    approx::assert_relative_eq!(s.v1, 12.0, max_relative = 1e-12);
    approx::assert_relative_eq!(s.fr1, 12.0 / (9.81f64 * 0.6).sqrt(), max_relative = 1e-12);
    approx::assert_relative_eq!(s.y2_belanger, belanger(0.6, s.fr1), max_relative = 1e-12);
}

/// Guards the point of the plateau reading: a pile-up against the weir
/// (6 m over the last 4 m) is not the depth after the jump; the plateau
/// behind the roller (4 m) is, and the toe is found from it.
#[test]
fn y2_is_the_plateau_behind_the_roller_not_the_pile_up_at_the_weir() {
    let h = |x: Real| {
        if x < 15.0 {
            0.6
        } else if x < 51.0 {
            4.0
        } else {
            6.0
        }
    };
    let (pos, vel, kind) = channel(h, |x| if x < 15.0 { 12.0 } else { 1.8 });
    let (_, j) = measure(&pos, &vel, &kind);
    approx::assert_relative_eq!(j.y2, 4.0, epsilon = 1e-9);
    assert!((j.x1 - 15.0).abs() <= 0.2, "x1 = {}", j.x1);
    // The plateau lies behind the toe and ends 3 weir heights before the weir.
    assert!(
        j.plateau.0 > j.x1 && (j.plateau.1 - 52.0).abs() <= 0.2,
        "{:?}",
        j.plateau
    );
}

/// Guards the parked flag: a toe 5 m from the weir has no room for its
/// roller (about 16 m at Fr1 = 4.9, y1 = 0.6 m) and is parked; one 40 m
/// from it is not.
#[test]
fn a_toe_closer_to_the_weir_than_its_roller_is_parked() {
    for (toe, parked) in [(50.0, true), (15.0, false)] {
        let (pos, vel, kind) = channel(
            move |x| if x < toe { 0.6 } else { 3.0 },
            move |x| if x < toe { 12.0 } else { 2.4 },
        );
        let s = observe(&pos, &vel, &kind);
        assert!((s.x1_to_weir - (55.0 - toe)).abs() <= 0.2, "{s:?}");
        assert_eq!(s.parked, parked, "toe at {toe} m: {s:?}");
    }
}

/// Guards the detector on a smooth tanh ramp: the toe is where the depth
/// has risen half-way, x = 25 m.
#[test]
fn smooth_ramp_gives_toe_at_half_rise() {
    let h = |x: Real| 0.6 + 3.4 * 0.5 * (1.0 + ((x - 25.0) / 2.0).tanh());
    let (pos, vel, kind) = channel(h, |_| 5.0);
    let (_, j) = measure(&pos, &vel, &kind);
    approx::assert_relative_eq!(j.y2, 4.0, epsilon = 0.06);
    assert!((j.y1 - 0.6).abs() < 0.06, "y1 = {}", j.y1);
    assert!((j.x1 - 25.0).abs() < 0.35, "x1 = {}", j.x1);
}

/// Guards robustness to splash: isolated particles and a small droplet
/// above the water change neither the profile nor the jump.
#[test]
fn splash_particles_do_not_count() {
    let (mut pos, mut vel, mut kind) = channel(|x| if x < 20.0 { 0.6 } else { 4.0 }, |_| 3.0);
    let (_, clean) = measure(&pos, &vel, &kind);
    for p in [
        [10.05, 8.0],
        [30.05, 9.0],
        [30.15, 9.05],
        [30.1, 9.12],
        [3.05, 0.95],
    ] {
        pos.push(p);
        vel.push([20.0, 5.0]);
        kind.push(Kind::Fluid);
    }
    let (prof, j) = measure(&pos, &vel, &kind);
    approx::assert_relative_eq!(prof.h[50], 0.6, epsilon = 1e-9);
    assert_eq!(j.x1, clean.x1);
    assert_eq!(j.y2, clean.y2);
    assert_eq!(j.y1, clean.y1);
}

#[test]
fn uniform_channel_has_no_jump() {
    let (pos, vel, kind) = channel(|_| 1.0, |_| 1.0);
    let (_, j) = measure(&pos, &vel, &kind);
    assert!(j.x1.is_nan());
    approx::assert_relative_eq!(j.y2, 1.0, epsilon = 1e-9);
}

/// Bélanger's conjugate depth against the reference README's theory: jet
/// depth y1 = 0.61 m, V1 = √(2g(H − y1)); for H = 10, 18, 32 m it quotes
/// y2 ≈ 4.5, 6.2, 8.5 m (one decimal).
#[test]
fn belanger_depths_match_the_reference_readme() {
    for (h, y2) in [(10.0, 4.5), (18.0, 6.2), (32.0, 8.5)] {
        let y1 = 0.61;
        let fr = (2.0 * 9.81 * (h - y1) as Real).sqrt() / (9.81 * y1 as Real).sqrt();
        let v = belanger(y1, fr);
        assert!((v - y2).abs() <= 0.05 + 1e-9, "H {h}: Fr1 {fr}, y2* {v}");
    }
}

#[test]
fn running_median_removes_a_single_spike() {
    let v = [1.0, 1.0, 9.0, 1.0, 1.0];
    assert_eq!(running_median(&v, 3), vec![1.0, 1.0, 1.0, 1.0, 1.0]);
}

//! Analytic references of the validation cases.

use crate::math::Real;
use std::f64::consts::PI;

/// Plane Poiseuille flow started from rest by a body force F between
/// no-slip plates at y = 0 and y = L (Morris, Fox & Zhu 1997, J. Comput.
/// Phys. 136:214). Separation of variables gives the steady parabola minus a
/// decaying sine series (only odd modes: the sine coefficients of y(L − y)
/// are 8L²/(n³π³) for odd n, 0 for even n):
///
///   u(y, t) = F y (L − y) / (2ν) − Σ_{n odd} 4 F L² / (ν π³ n³) · sin(nπy/L) · exp(−n²π²νt/L²).
pub fn poiseuille(y: Real, t: Real, force: Real, gap: Real, nu: Real) -> Real {
    let steady = force * y * (gap - y) / (2.0 * nu);
    if t.is_infinite() {
        return steady;
    }
    let mut s = 0.0;
    let mut n = 1.0;
    loop {
        let decay = (-n * n * PI * PI * nu * t / (gap * gap)).exp();
        let term = 4.0 * force * gap * gap / (nu * PI.powi(3) * n * n * n)
            * (n * PI * y / gap).sin()
            * decay;
        s += term;
        if (decay < 1e-16 && n > 3.0) || n > 20001.0 {
            break;
        }
        n += 2.0;
    }
    steady - s
}

/// Plane Couette flow started from rest by the top plate (y = L) moving at
/// U0, bottom plate fixed (Morris, Fox & Zhu 1997). The sine coefficients
/// of −U0 y/L are 2U0(−1)ⁿ/(nπ):
///
///   u(y, t) = U0 y / L + Σ_{n≥1} 2 U0 (−1)ⁿ / (nπ) · sin(nπy/L) · exp(−n²π²νt/L²).
pub fn couette(y: Real, t: Real, u0: Real, gap: Real, nu: Real) -> Real {
    let steady = u0 * y / gap;
    if t.is_infinite() {
        return steady;
    }
    let mut s = 0.0;
    let mut n = 1.0;
    loop {
        let decay = (-n * n * PI * PI * nu * t / (gap * gap)).exp();
        let sign = if (n as i64) % 2 == 0 { 1.0 } else { -1.0 };
        s += 2.0 * u0 * sign / (n * PI) * (n * PI * y / gap).sin() * decay;
        if (decay < 1e-16 && n > 3.0) || n > 20000.0 {
            break;
        }
        n += 1.0;
    }
    steady + s
}

/// Hydrostatic pressure ρ g (H_eff − y), H_eff the height of the top
/// particle row, which carries p = 0 (H − l0/2 on the square lattice).
pub fn hydrostatic(y: Real, top_row: Real, rho: Real, g: Real) -> Real {
    rho * g * (top_row - y)
}

/// The inviscid shallow-water (Ritter) surge front, Z = x/a = 1 + 2T with
/// T = t √(2g/a): an upper bound for a collapsing column.
pub fn ritter_front(t_star: Real) -> Real {
    1.0 + 2.0 * t_star
}

/// Stoker's (1957) dam break onto a wet bed, exact in shallow water: a
/// column h0 deep released onto still water h1 = ratio·h0. Returns the
/// depth hm of the intermediate state behind the bore, the bore speed S
/// and the flow speed um there, over h0 and √(g h0).
///
/// The rarefaction carries the Riemann invariant u + 2c from the column, so
/// um = 2(c0 − cm) with c = √(g h); the bore moving into still water obeys
/// mass, S (hm − h1) = hm um, and momentum, S² = g hm (hm + h1) / (2 h1).
/// Eliminating S and um leaves one equation in hm ∈ (h1, h0), solved by
/// bisection.
pub fn stoker(ratio: Real) -> (Real, Real, Real) {
    // In units of h0 and √(g h0): c0 = 1, cm = √hm.
    let h1 = ratio;
    let speed = |hm: Real| (hm * (hm + h1) / (2.0 * h1)).sqrt();
    let f = |hm: Real| speed(hm) * (1.0 - h1 / hm) - 2.0 * (1.0 - hm.sqrt());
    let (mut lo, mut hi) = (h1 * (1.0 + 1e-12), 1.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let hm = 0.5 * (lo + hi);
    (hm, speed(hm), 2.0 * (1.0 - hm.sqrt()))
}

/// Stoker's depth profile h/h0 at ξ = x / (t √(g h0)) (gate at x = 0):
/// the undisturbed column for ξ ≤ −1, the centred rarefaction
/// h/h0 = (2 − ξ)²/9 up to ξ = um − cm, the state hm behind the bore, and
/// the still water h1 ahead of the bore at ξ = S.
pub fn stoker_depth(ratio: Real, xi: Real) -> Real {
    let (hm, s, um) = stoker(ratio);
    if xi <= -1.0 {
        1.0
    } else if xi <= um - hm.sqrt() {
        (2.0 - xi).powi(2) / 9.0
    } else if xi <= s {
        hm
    } else {
        ratio
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Guards Stoker's solution against the values tabulated in the reference
    /// README (three decimals): h1/h0 = 0.1, 0.2, 0.3, 0.5.
    #[test]
    fn stoker_matches_the_tabulated_bores() {
        for (ratio, hm, s, um) in [
            (0.1, 0.396, 0.991, 0.741),
            (0.2, 0.508, 0.948, 0.575),
            (0.3, 0.591, 0.937, 0.462),
            (0.5, 0.727, 0.944, 0.295),
        ] {
            let (h, v, u) = stoker(ratio);
            assert!((h - hm).abs() < 6e-4, "{ratio}: hm {h} vs {hm}");
            assert!((v - s).abs() < 6e-4, "{ratio}: S {v} vs {s}");
            assert!((u - um).abs() < 6e-4, "{ratio}: um {u} vs {um}");
        }
    }

    /// The profile joins its pieces continuously where it should: the
    /// rarefaction meets the column at ξ = −1 and the state hm at its tail.
    #[test]
    fn stoker_profile_is_continuous_across_the_rarefaction() {
        for ratio in [0.1, 0.3] {
            let (hm, s, um) = stoker(ratio);
            let tail = um - hm.sqrt();
            assert!((stoker_depth(ratio, -1.0 + 1e-9) - 1.0).abs() < 1e-6);
            assert!((stoker_depth(ratio, tail - 1e-9) - hm).abs() < 1e-6);
            assert!((stoker_depth(ratio, s + 1e-9) - ratio).abs() < 1e-12);
        }
    }

    /// Guards the series: at t = 0 both vanish in the interior (the fluid
    /// starts at rest), for t → ∞ they reach the steady profiles, and the
    /// Poiseuille centreline follows its one-mode asymptote at late times.
    #[test]
    fn series_start_at_rest_and_reach_the_steady_state() {
        let (f, l, nu, u0) = (2e-4, 1e-3, 1e-6, 2.5e-5);
        let umax = f * l * l / (8.0 * nu);
        for k in 1..20 {
            let y = l * k as Real / 20.0;
            assert!(
                poiseuille(y, 0.0, f, l, nu).abs() < 1e-3 * umax,
                "y {y}: {}",
                poiseuille(y, 0.0, f, l, nu)
            );
            assert!(
                couette(y, 0.0, u0, l, nu).abs() < 5e-3 * u0,
                "y {y}: {}",
                couette(y, 0.0, u0, l, nu)
            );
            approx::assert_relative_eq!(
                poiseuille(y, 50.0, f, l, nu),
                poiseuille(y, Real::INFINITY, f, l, nu),
                max_relative = 1e-12
            );
        }
        approx::assert_relative_eq!(poiseuille(0.5 * l, Real::INFINITY, f, l, nu), umax);
        // Late time: one mode left, u_c = umax − 4FL²/(νπ³) e^{−π²νt/L²}.
        let t = 0.2;
        let one = umax - 4.0 * f * l * l / (nu * PI.powi(3)) * (-PI * PI * nu * t / (l * l)).exp();
        approx::assert_relative_eq!(poiseuille(0.5 * l, t, f, l, nu), one, max_relative = 1e-6);
    }
}

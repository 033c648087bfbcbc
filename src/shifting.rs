//! Particle shifting (`shifting` of a variant): after the correction, each
//! fluid particle moves a little down the gradient of the particle
//! concentration, so that the arrangement stays regular in strained flow.
//! Off by default.

use crate::choice::{Choice, ChoiceInfo, Param, Range};
use crate::math::{Real, Vector};
use crate::neighbours::Pairs;
use crate::particles::Kind;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// No shifting.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoShifting {}

impl Choice for NoShifting {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "none",
        summary: "particles move with the flow only",
        reference: "Koshizuka & Oka 1996",
        params: &[],
    };
}

/// Fickian shifting, δr_i = −D ∇C_i with D = A l0 |u_i| Δt and the MPS
/// concentration gradient ∇C_i = d/n⁰ Σ_j r_ij/|r_ij|² w_ij (towards the
/// denser side), capped at `max`·l0 (Lind et al. 2012, in the form of
/// Skillen et al. 2013 that scales with the distance travelled). On the
/// free surface only the tangential part is kept, (I − n⊗n) δr with
/// n = −∇C/|∇C|, so that the surface does not diffuse (Lind et al. 2012).
/// Velocities are not re-interpolated to the shifted positions.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Fickian {
    /// The dimensionless diffusion coefficient A.
    pub coefficient: Real,
    /// Largest shift per step, in l0.
    pub max: Real,
}

impl Default for Fickian {
    fn default() -> Self {
        Self {
            coefficient: 2.0,
            max: 0.2,
        }
    }
}

impl Choice for Fickian {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "fickian",
        summary: "δr = −A l0 |u| Δt ∇C, tangential only on the free surface, capped at max·l0",
        reference: "Lind, Xu, Stansby & Rogers 2012, J. Comput. Phys. 231:1499; Skillen et al. 2013, Comput. Methods Appl. Mech. Eng. 265:163",
        params: &[
            Param::number("coefficient", "", Range::Positive, "diffusion coefficient A of D = A l0 |u| Δt"),
            Param::number("max", "l0", Range::Open(0.0, 1.0), "largest shift per step"),
        ],
    };
}

crate::axis! {
    /// Particle shifting after the correction.
    #[derive(Clone, Copy, Debug, PartialEq)]
    pub enum ShiftingChoice: tagged "particle shifting after the pressure correction" {
        None(NoShifting),
        Fickian(Fickian),
    }
}

impl Default for ShiftingChoice {
    fn default() -> Self {
        Self::None(NoShifting {})
    }
}

/// What shifting reads.
pub struct ShiftInput<'a> {
    pub pairs: &'a Pairs,
    pub kind: &'a [Kind],
    pub surface: &'a [bool],
    pub vel: &'a [Vector],
    /// d/n⁰ of the gradient radius.
    pub gradient_coef: Real,
    pub l0: Real,
    pub dt: Real,
}

impl Fickian {
    /// The shift of particle i (zero for non-fluid particles).
    pub fn shift(&self, s: &ShiftInput, i: usize) -> Vector {
        if s.kind[i] != Kind::Fluid {
            return [0.0; 2];
        }
        let u = s.vel[i];
        let speed = (u[0] * u[0] + u[1] * u[1]).sqrt();
        if speed == 0.0 {
            return [0.0; 2];
        }
        let pairs = s.pairs;
        let (mut cx, mut cy) = (0.0, 0.0);
        for k in pairs.range(i) {
            let w = pairs.w_grad(k);
            if w == 0.0 {
                continue;
            }
            let f = w / pairs.r2(k);
            cx += f * pairs.d[k][0];
            cy += f * pairs.d[k][1];
        }
        let (cx, cy) = (s.gradient_coef * cx, s.gradient_coef * cy);
        let dcoef = self.coefficient * s.l0 * speed * s.dt;
        let (mut dx, mut dy) = (-dcoef * cx, -dcoef * cy);
        if s.surface[i] {
            let g = (cx * cx + cy * cy).sqrt();
            if g > 0.0 {
                let (nx, ny) = (-cx / g, -cy / g);
                let dn = dx * nx + dy * ny;
                dx -= dn * nx;
                dy -= dn * ny;
            }
        }
        let len = (dx * dx + dy * dy).sqrt();
        let cap = self.max * s.l0;
        if len > cap {
            dx *= cap / len;
            dy *= cap / len;
        }
        [dx, dy]
    }
}

/// Apply the configured shifting to `pos` (Jacobi: every shift is computed
/// from the same pairs before any particle moves). Returns the largest
/// shift in l0.
pub fn apply(
    choice: &ShiftingChoice,
    input: &ShiftInput,
    out: &mut Vec<Vector>,
    pos: &mut [Vector],
) -> Real {
    let ShiftingChoice::Fickian(f) = choice else {
        return 0.0;
    };
    out.resize(pos.len(), [0.0; 2]);
    out.par_iter_mut()
        .with_min_len(crate::par::GRAIN)
        .enumerate()
        .for_each(|(i, d)| *d = f.shift(input, i));
    let shifts: &[Vector] = out;
    pos.par_iter_mut()
        .with_min_len(crate::par::GRAIN)
        .zip(shifts.par_iter())
        .for_each(|(r, d)| {
            r[0] += d[0];
            r[1] += d[1];
        });
    crate::par::max(shifts.len(), |i| crate::math::norm(shifts[i])).max(0.0) / input.l0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::Standard;
    use crate::neighbours::{CandidateList, Radii, Rows, Space};

    fn setup(m: usize, jitter: bool) -> (Vec<Vector>, Pairs) {
        let l0 = 0.1;
        let mut pos = Vec::new();
        for iy in 0..m {
            for ix in 0..m {
                let j = if jitter && ix == m / 2 && iy == m / 2 {
                    0.3 * l0
                } else {
                    0.0
                };
                pos.push([ix as f64 * l0 + j, iy as f64 * l0]);
            }
        }
        let kind = vec![Kind::Fluid; pos.len()];
        let space = Space {
            min: [-1.0, -1.0],
            max: [3.0, 3.0],
            period_x: None,
        };
        let radii = Radii {
            number_density: 0.21,
            gradient: 0.21,
            laplacian: 0.31,
        };
        let mut cand = CandidateList::new(0.31, 0.0);
        cand.build(&space, &pos, &kind);
        let mut pairs = Pairs::default();
        pairs.refresh::<Standard>(&cand, &space, &radii, &pos, &kind, Rows::FluidAndWall);
        (pos, pairs)
    }

    fn input<'a>(
        pairs: &'a Pairs,
        surface: &'a [bool],
        kind: &'a [Kind],
        vel: &'a [Vector],
    ) -> ShiftInput<'a> {
        ShiftInput {
            pairs,
            kind,
            surface,
            vel,
            gradient_coef: 2.0 / 6.54,
            l0: 0.1,
            dt: 1e-3,
        }
    }

    /// On the ideal lattice the interior does not shift; a particle pushed
    /// towards its right neighbour shifts back left; a surface particle
    /// shifts only along the surface; the cap holds.
    #[test]
    fn shifting_restores_the_arrangement_and_spares_the_surface() {
        let m = 11;
        let f = Fickian::default();
        let (_, pairs) = setup(m, false);
        let kind = vec![Kind::Fluid; m * m];
        let vel = vec![[1.0, 0.5]; m * m];
        let mut surface = vec![false; m * m];
        let centre = m * (m / 2) + m / 2;
        let d = f.shift(&input(&pairs, &surface, &kind, &vel), centre);
        assert!(d[0].abs() < 1e-15 && d[1].abs() < 1e-15, "{d:?}");
        // Unflagged, a top-row particle would move outwards (up): the
        // surface would diffuse.
        let top = m * (m - 1) + m / 2;
        assert!(f.shift(&input(&pairs, &surface, &kind, &vel), top)[1] > 0.0);
        // Flagged as the free surface, its shift is along x only.
        surface[top] = true;
        let d = f.shift(&input(&pairs, &surface, &kind, &vel), top);
        assert!(d[1].abs() < 1e-15, "normal shift at the surface: {d:?}");
        surface[top] = false;
        // A particle displaced to the right shifts back to the left.
        let (_, pairs2) = setup(m, true);
        let d = f.shift(&input(&pairs2, &surface, &kind, &vel), centre);
        assert!(d[0] < 0.0, "{d:?}");
        let big = Fickian {
            coefficient: 1e6,
            max: 0.2,
        };
        let d = big.shift(&input(&pairs2, &surface, &kind, &vel), centre);
        approx::assert_relative_eq!(crate::math::norm(d), 0.2 * 0.1, max_relative = 1e-12);
    }
}

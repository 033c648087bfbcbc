use crate::choice::{Choice, ChoiceInfo, Param, Range};
use crate::math::Real;
use crate::neighbours::Pairs;
use crate::particles::Kind;
use serde::{Deserialize, Serialize};

/// The gradient correction matrix GC (Khayyer & Gotoh 2011, after Randles &
/// Libersky 1996): ⟨∇p⟩_i = C_i Σ_j f_ij r_ij/|r_ij|² w_ij with
/// C_i = (Σ_j w_ij r_ij ⊗ r_ij/|r_ij|²)⁻¹, which makes the difference form
/// exact for linear fields on any particle arrangement.
///
/// Where the neighbourhood is thin the matrix is near singular and its
/// inverse amplifies noise: a particle whose normalised moment matrix
/// (d/n⁰) Σ w r⊗r/r² has its smaller eigenvalue below `floor` (1 on the full
/// ideal lattice; about ½ at a plane free surface, less at a corner or in a
/// thin jet), or a free-surface particle when `surface` is false, keeps the
/// uncorrected d/n⁰.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GradientCorrection {
    /// Apply the correction (default false).
    pub enabled: bool,
    /// Smallest eigenvalue of the normalised moment matrix below which the
    /// uncorrected gradient is kept.
    pub floor: Real,
    /// Correct free-surface particles too (their one-sided neighbourhood
    /// halves the uncorrected gradient; the floor still guards them).
    pub surface: bool,
}

impl Default for GradientCorrection {
    fn default() -> Self {
        Self {
            enabled: false,
            floor: 0.6,
            surface: false,
        }
    }
}

impl Choice for GradientCorrection {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "gradient_correction",
        summary: "C_i = (Σ w r⊗r/r²)⁻¹ on the gradient's pair sum; the uncorrected d/n⁰ at the free surface and where C is near singular",
        reference: "Khayyer & Gotoh 2011, J. Comput. Phys. 230:3093 (GC); Randles & Libersky 1996",
        params: &[
            Param::value("enabled", "apply the correction matrix"),
            Param::number(
                "floor",
                "",
                Range::Open(0.0, 1.0),
                "smallest eigenvalue of (d/n⁰) Σ w r⊗r/r² (1 on the ideal lattice, about ½ at a plane surface) below which the uncorrected gradient is kept",
            ),
            Param::value("surface", "correct free-surface particles too (the floor still guards them)"),
        ],
    };
}

impl GradientCorrection {
    /// C_i as [c00, c01, c10, c11], or None where the fallback applies
    /// (`coef` = d/n⁰ of the gradient radius).
    #[inline]
    pub fn inverse(
        &self,
        pairs: &Pairs,
        kind: &[Kind],
        on_surface: bool,
        coef: Real,
        i: usize,
    ) -> Option<[Real; 4]> {
        if on_surface && !self.surface {
            return None;
        }
        let (mut a, mut b, mut d) = (0.0, 0.0, 0.0);
        for k in pairs.range(i) {
            let w = pairs.w_grad(k);
            if w == 0.0 || kind[pairs.j[k] as usize] == Kind::Dummy {
                continue;
            }
            let r = pairs.d[k];
            let s = w / pairs.r2(k);
            a += s * r[0] * r[0];
            b += s * r[0] * r[1];
            d += s * r[1] * r[1];
        }
        // Smaller eigenvalue of the normalised symmetric matrix.
        let (na, nb, nd) = (coef * a, coef * b, coef * d);
        let mean = 0.5 * (na + nd);
        let rad = (0.25 * (na - nd) * (na - nd) + nb * nb).sqrt();
        if !(mean - rad >= self.floor) {
            return None;
        }
        let det = a * d - b * b;
        Some([d / det, -b / det, -b / det, a / det])
    }
}

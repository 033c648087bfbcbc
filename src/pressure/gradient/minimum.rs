use super::GradientTerm;
use crate::choice::{Choice, ChoiceInfo};
use crate::math::Real;
use crate::neighbours::Pairs;
use crate::particles::Kind;
use serde::{Deserialize, Serialize};

/// b_i = p̂_i, the minimum over i's neighbourhood (Koshizuka et al. 1998):
/// every pair repels, which keeps particles from clustering; pair forces are
/// not equal and opposite, so momentum is not conserved (still water gains
/// energy, see the validation report).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Minimum;

impl Choice for Minimum {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "minimum",
        summary:
            "b_i = min_j p_j over the gradient radius: every pair repels; not momentum-conserving",
        reference: "Koshizuka, Nobe & Oka 1998, Int. J. Numer. Meth. Fluids 26:751",
        params: &[],
    };
}

impl GradientTerm for Minimum {
    #[inline]
    fn base(pairs: &Pairs, kind: &[Kind], p: &[Real], i: usize) -> Real {
        minimum_pressure(pairs, kind, p, i)
    }
}

/// p̂_i = min(p_i, p_j) over fluid and wall neighbours inside the gradient
/// radius (Koshizuka et al. 1998): subtracting it makes every pair term of
/// the gradient repulsive, which keeps particles from clustering.
#[inline]
pub fn minimum_pressure(pairs: &Pairs, kind: &[Kind], p: &[Real], i: usize) -> Real {
    let mut v = p[i];
    for k in pairs.range(i) {
        let j = pairs.j[k] as usize;
        // A select, not a branch: which pairs count is unpredictable.
        let counts = (pairs.w_grad(k) > 0.0) & (kind[j] != Kind::Dummy);
        v = if counts { v.min(p[j]) } else { v };
    }
    v
}

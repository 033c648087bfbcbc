use super::{minimum_pressure, GradientTerm};
use crate::choice::{Choice, ChoiceInfo};
use crate::math::Real;
use crate::neighbours::Pairs;
use crate::particles::Kind;
use serde::{Deserialize, Serialize};

/// f_ij = (p_i + p_j) − (p̂_i + p̂_j), p̂ the neighbourhood minimum: the
/// corrected MPS gradient CMPS of Khayyer & Gotoh (2008), the antisymmetric
/// average of the minimum form's forces of i on j and j on i, so that pair
/// forces are equal and opposite and momentum is conserved.
///
/// As written it is not consistent: wherever p − p̂ is uniform (a linear
/// field on a regular arrangement, the interior of still water) the sum
/// Σ_j (p_j − p̂_j) r_ij w_ij/r² cancels and the gradient is zero (the unit
/// test shows it). It is offered so that the published form can be compared;
/// `symmetric` is the momentum-conserving form that keeps the gradient.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Cmps;

impl Choice for Cmps {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "cmps",
        summary: "f_ij = (p_i + p_j) − (p̂_i + p̂_j): equal and opposite pair forces; as published it cancels a uniform gradient (see the unit test)",
        reference: "Khayyer & Gotoh 2008, Coastal Eng. J. 50:179",
        params: &[],
    };
}

impl GradientTerm for Cmps {
    const READS_NEIGHBOUR_BASE: bool = true;
    #[inline]
    fn base(pairs: &Pairs, kind: &[Kind], p: &[Real], i: usize) -> Real {
        minimum_pressure(pairs, kind, p, i)
    }
    #[inline(always)]
    fn pair(p_i: Real, p_j: Real, b_i: Real, b_j: Real) -> Real {
        (p_i + p_j) - (b_i + b_j)
    }
}

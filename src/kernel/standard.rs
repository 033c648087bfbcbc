use super::Kernel;
use crate::math::Real;

/// The original MPS weight, w = re/r − 1 (Koshizuka & Oka 1996, Nucl. Sci.
/// Eng. 123:421).
///
/// Singular at r = 0, which repels particles that come too close; its slope
/// at re is −1/re, so pairs enter and leave the support abruptly. Distances
/// below 1 % of re are clamped so that coincident particles give a large,
/// finite weight instead of infinity.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Standard;

impl crate::choice::Choice for Standard {
    const INFO: crate::choice::ChoiceInfo = crate::choice::ChoiceInfo {
        name: "standard",
        summary: "w = re/r − 1",
        reference: "Koshizuka & Oka 1996, Nucl. Sci. Eng. 123:421",
        params: &[],
    };
}

impl Kernel for Standard {
    #[inline(always)]
    fn w(r: Real, re: Real) -> Real {
        re / r.max(0.01 * re) - 1.0
    }
    #[inline(always)]
    fn dw(r: Real, re: Real) -> Real {
        let r = r.max(0.01 * re);
        -re / (r * r)
    }
    #[inline(always)]
    fn d2w(r: Real, re: Real) -> Real {
        let r = r.max(0.01 * re);
        2.0 * re / (r * r * r)
    }
}

use super::Kernel;
use crate::math::Real;

/// w = (1 − r/re)², the weight written in the seed paper (Yulianto 2023,
/// Indonesian J. Phys. 34(1), eq. 3).
///
/// Finite at r = 0, so it does not repel close pairs by itself; keep the
/// collision effect on. Its zero slope at re makes pair entry smooth.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Quadratic;

impl crate::choice::Choice for Quadratic {
    const INFO: crate::choice::ChoiceInfo = crate::choice::ChoiceInfo {
        name: "quadratic",
        summary: "w = (1 − r/re)²",
        reference: "Yulianto 2023, Indonesian J. Phys. 34(1), eq. 3",
        params: &[],
    };
}

impl Kernel for Quadratic {
    #[inline(always)]
    fn w(r: Real, re: Real) -> Real {
        let q = 1.0 - r * (1.0 / re);
        q * q
    }
    #[inline(always)]
    fn dw(r: Real, re: Real) -> Real {
        -2.0 * (1.0 - r / re) / re
    }
    #[inline(always)]
    fn d2w(_r: Real, re: Real) -> Real {
        2.0 / (re * re)
    }
}

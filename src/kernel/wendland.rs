use super::Kernel;
use crate::math::Real;

/// Wendland's C² function, w = (1 − r/re)⁴ (1 + 4r/re) (Wendland 1995,
/// Adv. Comput. Math. 4:389), used here as an MPS weight.
///
/// A smooth higher-order alternative to the singular standard weight: w, w′
/// and w″ vanish at re and it is finite at 0, so number densities vary
/// smoothly as particles move. Like [`super::Quadratic`] it gives no
/// repulsion at short range; use it with the collision effect.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Wendland;

impl crate::choice::Choice for Wendland {
    const INFO: crate::choice::ChoiceInfo = crate::choice::ChoiceInfo {
        name: "wendland",
        summary: "w = (1 − r/re)⁴ (1 + 4r/re), smooth and finite at r = 0",
        reference: "Wendland 1995, Adv. Comput. Math. 4:389",
        params: &[],
    };
}

impl Kernel for Wendland {
    #[inline(always)]
    fn w(r: Real, re: Real) -> Real {
        let q = r * (1.0 / re);
        let a = 1.0 - q;
        let a2 = a * a;
        a2 * a2 * (1.0 + 4.0 * q)
    }
    #[inline(always)]
    fn dw(r: Real, re: Real) -> Real {
        // d/dq [(1 − q)⁴ (1 + 4q)] = −20 q (1 − q)³
        let q = r / re;
        let a = 1.0 - q;
        -20.0 * q * a * a * a / re
    }
    #[inline(always)]
    fn d2w(r: Real, re: Real) -> Real {
        // d²/dq² = −20 (1 − q)³ + 60 q (1 − q)² = 20 (1 − q)² (4q − 1)
        let q = r / re;
        let a = 1.0 - q;
        20.0 * a * a * (4.0 * q - 1.0) / (re * re)
    }
}

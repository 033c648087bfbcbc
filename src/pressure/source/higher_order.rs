use super::{fill_each, number_density_rate, Source, SourceInput};
use crate::choice::{Choice, ChoiceInfo, Param};
use crate::math::Real;
use serde::{Deserialize, Serialize};

/// The higher-order source HS (Khayyer & Gotoh 2009): the exact time
/// derivative of the number density under the predicted velocities,
/// (1/(n⁰ Δt)) (Dn/Dt)*_i with (Dn/Dt)_i = Σ_j ∂w/∂r (r_ij·u_ij)/|r_ij|.
///
/// With `ecs`, the error-compensating source of Khayyer & Gotoh (2011) is
/// added, with its two dynamic coefficients read at the start of the step:
/// (1/(n⁰ Δt)) [ |eᵏ| (Dn/Dt)ᵏ + |(Dn/Dt)ᵏ| eᵏ ], eᵏ = (nᵏ − n⁰)/n⁰: the
/// first term compensates the rate where the density is off, the second
/// returns the density to n⁰ with a coefficient that vanishes at rest.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HigherOrder {
    /// Add the error-compensating terms ECS.
    pub ecs: bool,
}

impl Choice for HigherOrder {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "hs",
        summary: "(1/(n⁰Δt)) Σ_j ∂w/∂r (r_ij·u*_ij)/|r_ij|: the exact rate of the number density; with `ecs` the error-compensating terms",
        reference: "Khayyer & Gotoh 2009, Coastal Eng. 56:419 (HS); 2011, J. Comput. Phys. 230:3093 (ECS)",
        params: &[Param::value(
            "ecs",
            "add the error-compensating source |eᵏ|(Dn/Dt)ᵏ + |(Dn/Dt)ᵏ| eᵏ, eᵏ = (nᵏ − n⁰)/n⁰ (Khayyer & Gotoh 2011)",
        )],
    };
}

impl Source for HigherOrder {
    fn fill(&self, input: &SourceInput, b: &mut [f64]) {
        let (pairs, vel, n0, dt) = (input.pairs, input.vel, input.n0, input.dt);
        let scale = 1.0 / (n0 * dt);
        if self.ecs {
            let (nk, rk) = (input.start.n, input.start.rate);
            fill_each(input, b, |i| {
                let e = (nk[i] - n0) / n0;
                let ecs = e.abs() * rk[i] + rk[i].abs() * e;
                scale * (number_density_rate(pairs, vel, i) + ecs)
            });
        } else {
            fill_each(input, b, |i| scale * number_density_rate(pairs, vel, i));
        }
    }
    fn needs_start_of_step(&self) -> bool {
        self.ecs
    }
    fn needs_slopes(&self) -> bool {
        true
    }
    fn pressure_memory(&self) -> bool {
        true
    }
    fn density_weight(&self) -> Option<Real> {
        None
    }
}

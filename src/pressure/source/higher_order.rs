use super::{fill_each, number_density_rate, Source, SourceInput};
use crate::choice::{Choice, ChoiceInfo, Param, Range};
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
///
/// With `gamma` > 0, the number-density term of Tanaka & Masunaga's (2010)
/// mixed source is added, γ (nᵏ − n⁰)/(n⁰ Δt²): it returns the density to
/// n⁰ also at rest, where both ECS coefficients vanish. Without it a still
/// column drifts: with `hs_symmetric_gc` in the hexagonal tank (l0 = 0.05,
/// H = 1 m) the interior number density rose 0.5 % from t = 2 to 4 s and the
/// bottom pressure fell about 1 % per second; with γ = 0.05 the fastest
/// particle stayed at 0.003 √(gH) (0.067 without). On the square lattice
/// (40 layers, 10 s) it made the pressure noisier instead, σp 13–18 % of
/// ρgH against 0.7 %: the lattice's own rearrangement moves n, and the term
/// turns that into pressure. The pressure keeps its memory
/// (α (p^{k+1} − p^k)/Δt²), so the sound speed stays √(1/(ρα)).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HigherOrder {
    /// Add the error-compensating terms ECS.
    pub ecs: bool,
    /// Weight γ of the number-density term (0: none).
    pub gamma: Real,
}

impl Choice for HigherOrder {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "hs",
        summary: "(1/(n⁰Δt)) Σ_j ∂w/∂r (r_ij·u*_ij)/|r_ij|: the exact rate of the number density; with `ecs` the error-compensating terms",
        reference: "Khayyer & Gotoh 2009, Coastal Eng. 56:419 (HS); 2011, J. Comput. Phys. 230:3093 (ECS)",
        params: &[
            Param::value(
                "ecs",
                "add the error-compensating source |eᵏ|(Dn/Dt)ᵏ + |(Dn/Dt)ᵏ| eᵏ, eᵏ = (nᵏ − n⁰)/n⁰ (Khayyer & Gotoh 2011)",
            ),
            Param::number(
                "gamma",
                "",
                Range::Closed(0.0, 1.0),
                "weight γ of a number-density term γ (nᵏ − n⁰)/(n⁰ Δt²) that returns a column at rest to n⁰ (Tanaka & Masunaga 2010's, 0.01–0.05; 0: none)",
            ),
        ],
    };
}

impl Source for HigherOrder {
    fn fill(&self, input: &SourceInput, b: &mut [f64]) {
        let (pairs, vel, n0, dt) = (input.pairs, input.vel, input.n0, input.dt);
        let scale = 1.0 / (n0 * dt);
        let relax = self.gamma / (n0 * dt * dt);
        if self.needs_start_of_step() {
            let (nk, rk) = (input.start.n, input.start.rate);
            fill_each(input, b, |i| {
                let e = (nk[i] - n0) / n0;
                let ecs = if self.ecs {
                    e.abs() * rk[i] + rk[i].abs() * e
                } else {
                    0.0
                };
                scale * (number_density_rate(pairs, vel, i) + ecs) + relax * (nk[i] - n0)
            });
        } else {
            fill_each(input, b, |i| scale * number_density_rate(pairs, vel, i));
        }
    }
    fn needs_start_of_step(&self) -> bool {
        self.ecs || self.gamma > 0.0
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

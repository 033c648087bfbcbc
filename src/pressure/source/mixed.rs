use super::{fill_each, velocity_divergence, Source, SourceInput};
use crate::choice::{Choice, ChoiceInfo, Param, Range};
use crate::math::Real;
use serde::{Deserialize, Serialize};

/// −⟨∇·u*⟩_i / Δt + γ (nᵏ_i − n⁰)/(n⁰ Δt²): the velocity divergence at the
/// predicted state with a small number-density correction at the start of
/// the step, as Tanaka & Masunaga (2010) define it (their eq. 15, over the
/// −(1/ρ)∇² scaling). The divergence keeps its full weight; γ is small
/// (0.01–0.05).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Mixed {
    /// Weight γ of the number-density term.
    pub gamma: Real,
}

impl Default for Mixed {
    fn default() -> Self {
        Self { gamma: 0.01 }
    }
}

impl Choice for Mixed {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "mixed",
        summary: "−⟨∇·u*⟩_i / Δt + γ (nᵏ_i − n⁰)/(n⁰ Δt²): velocity divergence plus a number-density correction at the start of the step",
        reference: "Tanaka & Masunaga 2010, J. Comput. Phys. 229:4279",
        params: &[Param::number(
            "gamma",
            "",
            Range::OpenClosed(0.0, 1.0),
            "weight γ of the number-density term (their 0.01–0.05); static sound speed c = √(γ/(ρα))",
        )],
    };
}

impl Source for Mixed {
    fn fill(&self, input: &SourceInput, b: &mut [f64]) {
        let (pairs, vel, n0, dt) = (input.pairs, input.vel, input.n0, input.dt);
        let nk = input.start.n;
        let src = self.gamma / (dt * dt * n0);
        fill_each(input, b, |i| {
            src * (nk[i] - n0) - velocity_divergence(pairs, vel, n0, i) / dt
        });
    }
    fn needs_start_of_step(&self) -> bool {
        true
    }
    fn density_weight(&self) -> Option<Real> {
        Some(self.gamma)
    }
}

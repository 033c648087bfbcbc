use super::{fill_each, Source, SourceInput};
use crate::choice::{Choice, ChoiceInfo, Param, Range};
use crate::math::Real;
use serde::{Deserialize, Serialize};

/// γ (ρ/Δt²)(n* − n⁰)/n⁰ (Koshizuka & Oka 1996; the textbook code), over the
/// system's −(1/ρ)∇² scaling γ (n*_i − n⁰)/(n⁰ Δt²). Known to produce large
/// spurious pressure oscillations in still water.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NumberDensity {
    /// Relaxation coefficient γ: 1 is the undamped original, 0.2 the textbook code's.
    pub gamma: Real,
}

impl Default for NumberDensity {
    fn default() -> Self {
        Self { gamma: 0.2 }
    }
}

impl Choice for NumberDensity {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "number_density",
        summary: "γ (n*_i − n⁰)/(n⁰ Δt²): the particle number density returns to n⁰",
        reference: "Koshizuka & Oka 1996, Nucl. Sci. Eng. 123:421",
        params: &[Param::number(
            "gamma",
            "",
            Range::OpenClosed(0.0, 1.0),
            "relaxation coefficient γ; 1 undamped, 0.2 textbook code; sound speed c = √(γ/(ρα))",
        )],
    };
}

impl Source for NumberDensity {
    fn fill(&self, input: &SourceInput, b: &mut [f64]) {
        let (n, n0) = (input.n, input.n0);
        let src = self.gamma / (input.dt * input.dt * n0);
        fill_each(input, b, |i| src * (n[i] - n0));
    }
    fn density_weight(&self) -> Option<Real> {
        Some(self.gamma)
    }
}

use super::{fill_each, velocity_divergence, Source, SourceInput};
use crate::choice::{Choice, ChoiceInfo};
use crate::math::Real;
use serde::{Deserialize, Serialize};

/// −⟨∇·u*⟩_i / Δt: the projection of the predicted velocity onto a
/// divergence-free field (Chorin's projection in MPS form; the ISPH source of
/// Cummins & Rudman 1999). Smooth pressures, but nothing returns the number
/// density to n⁰: the volume drifts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Divergence {}

impl Choice for Divergence {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "divergence",
        summary: "−⟨∇·u*⟩_i / Δt: the velocity divergence vanishes (no density correction)",
        reference: "Cummins & Rudman 1999, J. Comput. Phys. 152:584",
        params: &[],
    };
}

impl Source for Divergence {
    fn fill(&self, input: &SourceInput, b: &mut [f64]) {
        let (pairs, vel, n0, dt) = (input.pairs, input.vel, input.n0, input.dt);
        fill_each(input, b, |i| -velocity_divergence(pairs, vel, n0, i) / dt);
    }
    fn pressure_memory(&self) -> bool {
        true
    }
    fn density_weight(&self) -> Option<Real> {
        None
    }
}

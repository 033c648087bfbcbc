use super::{BuildContext, Effect, EffectChoice, EffectContext, EffectOutcome, Stage};
use crate::choice::{Choice, ChoiceInfo, Param, Range};
use crate::math::Vector;
use crate::particles::Kind;
use serde::{Deserialize, Serialize};

/// Uniform body force (`gravity = { g = [0, -9.81] }`).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct GravityConfig {
    /// Acceleration, m/s². Default [0, −9.81].
    pub g: Vector,
}

impl Default for GravityConfig {
    fn default() -> Self {
        Self {
            g: [0.0, -crate::math::STANDARD_GRAVITY],
        }
    }
}

impl Choice for GravityConfig {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "gravity",
        summary: "uniform body force g on the fluid",
        reference: "mpslab",
        params: &[Param::number("g", "m/s²", Range::Finite, "acceleration")],
    };
}

impl EffectChoice for GravityConfig {
    fn build(&self, _: &BuildContext) -> Option<Box<dyn Effect>> {
        Some(Box::new(Gravity { g: self.g }))
    }
}

/// Uniform body force g on fluid particles.
pub struct Gravity {
    pub g: Vector,
}

impl Effect for Gravity {
    fn name(&self) -> &'static str {
        "gravity"
    }
    fn stage(&self) -> Stage {
        Stage::BodyForce
    }
    fn reads_candidates(&self) -> bool {
        false
    }
    fn apply(&mut self, ctx: &mut EffectContext) -> EffectOutcome {
        for (f, k) in ctx.force.iter_mut().zip(&ctx.particles.kind) {
            if *k == Kind::Fluid {
                f[0] += self.g[0];
                f[1] += self.g[1];
            }
        }
        EffectOutcome::default()
    }
}

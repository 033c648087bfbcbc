use super::{BuildContext, Effect, EffectChoice, EffectContext, EffectOutcome, Stage};
use crate::choice::{Choice, ChoiceInfo, Invalid, Param};
use crate::particles::Kind;
use serde::{Deserialize, Serialize};

/// An edge of the domain box.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Edge {
    Left,
    Right,
    Bottom,
    Top,
}

/// Open edges of the domain box (`open_edges = { edges = ["top"] }`): a
/// fluid particle that crosses one is removed and counted, not a
/// divergence. Crossing a closed edge still stops the run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OpenEdgesConfig {
    /// The open edges. Default: all four.
    pub edges: Vec<Edge>,
}

impl Default for OpenEdgesConfig {
    fn default() -> Self {
        Self {
            edges: vec![Edge::Left, Edge::Right, Edge::Bottom, Edge::Top],
        }
    }
}

impl Choice for OpenEdgesConfig {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "open_edges",
        summary: "fluid particles crossing an open edge of the domain box are removed and counted (a closed edge stops the run)",
        reference: "mpslab",
        params: &[Param::value(
            "edges",
            "the open edges, any of \"left\", \"right\", \"bottom\", \"top\"; default all four",
        )],
    };
    fn check_more(&self) -> Result<(), Invalid> {
        if self.edges.is_empty() {
            return Err(Invalid::new(
                "edges",
                "is empty: name at least one of \"left\", \"right\", \"bottom\", \"top\" (or leave the effect out)",
            ));
        }
        Ok(())
    }
}

impl EffectChoice for OpenEdgesConfig {
    fn build(&self, _: &BuildContext) -> Option<Box<dyn Effect>> {
        Some(Box::new(OpenEdges {
            edges: self.edges.clone(),
        }))
    }
}

/// Removes the fluid particles beyond the open edges at the end of a step.
pub struct OpenEdges {
    edges: Vec<Edge>,
}

impl Effect for OpenEdges {
    fn name(&self) -> &'static str {
        OpenEdgesConfig::INFO.name
    }
    fn stage(&self) -> Stage {
        Stage::AfterStep
    }
    fn apply(&mut self, ctx: &mut EffectContext) -> EffectOutcome {
        let (p, s) = (&*ctx.particles, ctx.space);
        let beyond = |r: crate::math::Vector| {
            self.edges.iter().any(|e| match e {
                Edge::Left => s.period_x.is_none() && r[0] < s.min[0],
                Edge::Right => s.period_x.is_none() && r[0] > s.max[0],
                Edge::Bottom => r[1] < s.min[1],
                Edge::Top => r[1] > s.max[1],
            })
        };
        let mut gone = 0;
        for i in 0..p.len() {
            if p.kind[i] == Kind::Fluid && !ctx.remove[i] && beyond(p.pos[i]) {
                ctx.remove[i] = true;
                gone += 1;
            }
        }
        EffectOutcome {
            removed: gone,
            added: 0,
            changed: false,
        }
    }
}

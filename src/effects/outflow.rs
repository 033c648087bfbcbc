use super::{BuildContext, Effect, EffectChoice, EffectContext, EffectOutcome, Stage};
use crate::choice::{Choice, ChoiceInfo, Invalid, Param};
use crate::geometry::Rect;
use crate::particles::Kind;
use serde::{Deserialize, Serialize};

/// Fluid particles entering any of the regions are removed and counted.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct OutflowConfig {
    /// Regions; empty means the geometry's own outflow regions (built-in geometries define them).
    pub regions: Vec<Rect>,
}

impl Choice for OutflowConfig {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "outflow",
        summary: "fluid particles entering a region are removed and counted",
        reference: "mpslab",
        params: &[Param::value(
            "regions",
            "rectangles { min = [x, y], max = [x, y] }; empty: the geometry's own",
        )],
    };
    fn check_more(&self) -> Result<(), Invalid> {
        for (k, r) in self.regions.iter().enumerate() {
            if !(r.max[0] > r.min[0] && r.max[1] > r.min[1]) {
                return Err(Invalid::new(
                    format!("regions[{k}]"),
                    "max must exceed min in x and y",
                ));
            }
        }
        Ok(())
    }
}

impl EffectChoice for OutflowConfig {
    fn build(&self, ctx: &BuildContext) -> Option<Box<dyn Effect>> {
        let regions = if self.regions.is_empty() {
            ctx.regions.outflow.clone()
        } else {
            self.regions.clone()
        };
        Some(Box::new(Outflow::new(regions)))
    }
}

/// Removes fluid particles that enter any of its regions, and counts them.
pub struct Outflow {
    pub regions: Vec<Rect>,
}

impl Outflow {
    pub fn new(regions: Vec<Rect>) -> Self {
        Self { regions }
    }
}

impl Effect for Outflow {
    fn name(&self) -> &'static str {
        "outflow"
    }
    fn stage(&self) -> Stage {
        Stage::AfterStep
    }
    fn apply(&mut self, ctx: &mut EffectContext) -> EffectOutcome {
        let p = &*ctx.particles;
        let mut gone = 0usize;
        for i in 0..p.len() {
            if p.kind[i] == Kind::Fluid
                && !ctx.remove[i]
                && self.regions.iter().any(|r| r.contains(p.pos[i]))
            {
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

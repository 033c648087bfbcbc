use super::{BuildContext, Effect, EffectChoice, EffectContext, EffectOutcome, Stage};
use crate::choice::{Choice, ChoiceInfo};
use crate::math::Real;
use crate::particles::Kind;
use serde::{Deserialize, Serialize};

/// Keeps a reservoir's level at its initial value by adding rows of
/// particles at the surface as it drops (`constant_head = {}`; the reservoir
/// is the geometry's own, so only geometries that have one may name it).
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ConstantHeadConfig {}

impl Choice for ConstantHeadConfig {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "constant_head",
        summary: "keep the geometry's reservoir at its initial level: new particles on the top row as it drops",
        reference: "mpslab (López et al. 2010's reservoir probably behaved as constant head)",
        params: &[],
    };
}

impl EffectChoice for ConstantHeadConfig {
    fn build(&self, ctx: &BuildContext) -> Option<Box<dyn Effect>> {
        let r = ctx.regions.reservoir?;
        let next_id = ctx.particles.id.iter().max().map(|m| m + 1).unwrap_or(0);
        Some(Box::new(ConstantHead::new(
            r.x0, r.x1, r.level, ctx.l0, next_id,
        )))
    }
}

/// Keeps a reservoir's level at h0 (López et al.'s reservoir probably
/// behaved as constant-head, see the reference README): at the end of each
/// step, every lattice column of the reservoir whose top fluid particle has
/// dropped more than 1.5 l0 below h0 gets a new particle on the original top
/// row, at h0 − l0/2 (at least l0 from every neighbour), moving with the
/// mean velocity of the reservoir's surface particles. The level then stays
/// within l0 of h0 while the mass outflow is replaced at the surface, far
/// from the opening.
pub struct ConstantHead {
    /// Inner faces of the reservoir (back wall, gate), m.
    pub x0: Real,
    pub x1: Real,
    pub h0: Real,
    pub l0: Real,
    next_id: u32,
    top: Vec<(Real, usize)>,
    near: Vec<crate::math::Vector>,
}

impl ConstantHead {
    pub fn new(x0: Real, x1: Real, h0: Real, l0: Real, next_id: u32) -> Self {
        Self {
            x0,
            x1,
            h0,
            l0,
            next_id,
            top: Vec::new(),
            near: Vec::new(),
        }
    }
}

impl Effect for ConstantHead {
    fn name(&self) -> &'static str {
        "constant_head"
    }
    fn stage(&self) -> Stage {
        Stage::AfterStep
    }
    fn apply(&mut self, ctx: &mut EffectContext) -> EffectOutcome {
        let l0 = self.l0;
        let ncol = ((self.x1 - self.x0) / l0).round() as usize;
        self.top.clear();
        self.top.resize(ncol, (Real::NEG_INFINITY, usize::MAX));
        let p = &mut *ctx.particles;
        for i in 0..p.len() {
            let r = p.pos[i];
            if p.kind[i] != Kind::Fluid || r[0] < self.x0 || r[0] >= self.x1 || r[1] < 0.5 * self.h0
            {
                continue;
            }
            let c = (((r[0] - self.x0) / l0) as usize).min(ncol - 1);
            if r[1] > self.top[c].0 {
                self.top[c] = (r[1], i);
            }
        }
        // Mean velocity of the surface particles (the top of every column).
        let (mut v, mut m) = ([0.0, 0.0], 0);
        for &(_, i) in &self.top {
            if i != usize::MAX {
                v[0] += p.vel[i][0];
                v[1] += p.vel[i][1];
                m += 1;
            }
        }
        if m == 0 {
            return EffectOutcome::default();
        }
        let v = [v[0] / m as Real, v[1] / m as Real];
        // Particles near the top row, to keep every new particle at least
        // 0.9 l0 from them (a column is a bin, so a neighbour's particle may
        // sit next to the column centre).
        let y_new = self.h0 - 0.5 * l0;
        self.near.clear();
        for i in 0..p.len() {
            let r = p.pos[i];
            if p.kind[i] == Kind::Fluid
                && r[0] >= self.x0 - l0
                && r[0] < self.x1 + l0
                && r[1] > y_new - 1.5 * l0
            {
                self.near.push(r);
            }
        }
        let clear2 = (0.9 * l0) * (0.9 * l0);
        let mut added = 0;
        for c in 0..ncol {
            let (y, i) = self.top[c];
            if i == usize::MAX || y > self.h0 - 1.5 * l0 {
                continue;
            }
            let q = [self.x0 + (c as Real + 0.5) * l0, y_new];
            if self
                .near
                .iter()
                .any(|r| (r[0] - q[0]).powi(2) + (r[1] - q[1]).powi(2) < clear2)
            {
                continue;
            }
            p.push_with_id(q, v, Kind::Fluid, self.next_id);
            self.near.push(q);
            self.next_id += 1;
            added += 1;
        }
        EffectOutcome {
            removed: 0,
            added,
            changed: false,
        }
    }
}

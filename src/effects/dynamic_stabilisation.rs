//! Dynamic stabilisation DS (Tsuruta, Khayyer & Gotoh 2013), the variant's
//! alternative to the textbook collision model where a scene names
//! `collision`.

use super::{Effect, EffectContext, EffectOutcome, Stage};
use crate::choice::{Choice, ChoiceInfo, Param, Range};
use crate::math::{Real, Vector};
use crate::particles::Kind;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// DS's parameter: the distance below which a pair is pushed apart.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct DynamicConfig {
    /// Minimum pair distance d, in units of l0.
    pub distance: Real,
}

impl Default for DynamicConfig {
    fn default() -> Self {
        Self { distance: 0.8 }
    }
}

impl Choice for DynamicConfig {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "dynamic",
        summary: "pairs closer than d·l0 get the equal and opposite normal velocity change that separates them to d within the step",
        reference: "Tsuruta, Khayyer & Gotoh 2013, Comput. Fluids 82:158 (DS)",
        params: &[Param::number("distance", "l0", Range::Open(0.0, 1.0), "minimum pair distance d")],
    };
}

/// For each pair closer than d, the separating normal speed the pair needs to
/// reach d within Δt, (d − r)/Δt, less the one it has, is shared as equal
/// and opposite velocity changes along the pair (a wall takes none of it:
/// the fluid particle takes all), and positions move by Δu Δt. Its strength
/// is set by the overlap and the step, not by a tuned coefficient, and it
/// conserves the momentum of fluid pairs exactly. Neighbours' velocities are
/// those before the pass (Jacobi): independent of particle order.
pub struct DynamicStabilisation {
    pub distance: Real,
    dv: Vec<Vector>,
    /// Pairs corrected in the last call.
    pub contacts: usize,
}

impl DynamicStabilisation {
    pub fn new(distance: Real) -> Self {
        Self {
            distance,
            dv: Vec::new(),
            contacts: 0,
        }
    }
}

impl Effect for DynamicStabilisation {
    fn name(&self) -> &'static str {
        "dynamic_stabilisation"
    }
    fn stage(&self) -> Stage {
        Stage::AfterPredictor
    }
    fn apply(&mut self, ctx: &mut EffectContext) -> EffectOutcome {
        let p = &mut *ctx.particles;
        let d = self.distance * ctx.l0;
        let d2 = d * d;
        let dt = ctx.dt;
        let (pos, vel, kind) = (&p.pos, &p.vel, &p.kind);
        let (cand, space) = (ctx.candidates, ctx.space);
        self.dv.resize(pos.len(), [0.0; 2]);
        let contacts: usize = self
            .dv
            .par_iter_mut()
            .with_min_len(512)
            .enumerate()
            .map(|(i, dv)| {
                *dv = [0.0; 2];
                if kind[i] != Kind::Fluid {
                    return 0;
                }
                let mut hits = 0;
                for &j in cand.row(i) {
                    let j = j as usize;
                    let r = space.delta(pos[i], pos[j]);
                    let r2 = r[0] * r[0] + r[1] * r[1];
                    if r2 >= d2 || r2 == 0.0 {
                        continue;
                    }
                    let rr = r2.sqrt();
                    let e = [r[0] / rr, r[1] / rr];
                    // Separating speed (positive when the pair moves apart).
                    let sep = (vel[j][0] - vel[i][0]) * e[0] + (vel[j][1] - vel[i][1]) * e[1];
                    let lack = (d - rr) / dt - sep;
                    if lack <= 0.0 {
                        continue;
                    }
                    // Equal masses share it; a wall or dummy does not move.
                    let share = if kind[j] == Kind::Fluid { 0.5 } else { 1.0 };
                    dv[0] -= share * lack * e[0];
                    dv[1] -= share * lack * e[1];
                    hits += 1;
                }
                hits
            })
            .sum();
        self.contacts = contacts;
        let dvs = &self.dv;
        p.pos
            .par_iter_mut()
            .with_min_len(crate::par::GRAIN)
            .zip(p.vel.par_iter_mut())
            .enumerate()
            .for_each(|(i, (r, v))| {
                let dv = dvs[i];
                v[0] += dv[0];
                v[1] += dv[1];
                r[0] += dv[0] * dt;
                r[1] += dv[1] * dt;
            });
        EffectOutcome::default()
    }
}

crate::axis! {
    /// How a scene's `collision` effect is carried out (`stabilisation` of a variant).
    #[derive(Clone, Copy, Debug, PartialEq)]
    pub enum Stabilisation: tagged "model behind a scene's `collision` effect" {
        Collision(TextbookCollision),
        Dynamic(DynamicConfig),
    }
}

impl Default for Stabilisation {
    fn default() -> Self {
        Self::Collision(TextbookCollision {})
    }
}

/// The textbook collision model with the scene's distance and restitution.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TextbookCollision {}

impl Choice for TextbookCollision {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "collision",
        summary: "the textbook collision model, with the distance and restitution the scene's `collision` sets",
        reference: "Koshizuka et al. 2018, Moving Particle Semi-implicit Method (textbook code)",
        params: &[],
    };
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::neighbours::{CandidateList, Space};
    use crate::particles::Particles;

    /// A pair closing in at 0.6 l0 leaves DS separating at (d − r)/Δt with
    /// its momentum unchanged; a fluid particle next to a wall takes the
    /// whole correction; pairs farther than d are untouched.
    #[test]
    fn ds_separates_close_pairs_and_conserves_momentum() {
        let l0 = 0.1;
        let mut p = Particles::with_capacity(5);
        p.push([0.0, 0.0], [1.0, 0.2], Kind::Fluid);
        p.push([0.06, 0.0], [-0.5, 0.0], Kind::Fluid);
        p.push([1.0, 0.0], [0.0, 0.0], Kind::Fluid);
        p.push([1.05, 0.0], [0.0, 0.0], Kind::Wall);
        p.push([0.5, 0.5], [0.0, 0.0], Kind::Fluid);
        let space = Space {
            min: [-1.0, -1.0],
            max: [2.0, 2.0],
            period_x: None,
        };
        let mut cand = CandidateList::new(0.21, 0.0);
        cand.build(&space, &p.pos, &p.kind);
        let (mut force, mut remove) = (vec![[0.0; 2]; 5], vec![false; 5]);
        let before = p.clone();
        let dt = 1e-3;
        let mut ds = DynamicStabilisation::new(0.8);
        let mut ctx = EffectContext {
            particles: &mut p,
            force: &mut force,
            candidates: &cand,
            space: &space,
            dt,
            time: 0.0,
            l0,
            remove: &mut remove,
        };
        ds.apply(&mut ctx);
        let d = 0.8 * l0;
        // Pair 0–1: separating speed now (d − r)/Δt; momentum kept.
        let sep = p.vel[1][0] - p.vel[0][0];
        approx::assert_relative_eq!(sep, (d - 0.06) / dt, max_relative = 1e-12);
        for c in 0..2 {
            approx::assert_relative_eq!(
                p.vel[0][c] + p.vel[1][c],
                before.vel[0][c] + before.vel[1][c],
                epsilon = 1e-12
            );
        }
        assert_eq!(p.vel[0][1], 0.2, "no change across the pair");
        // Fluid 2 against the wall 3: the fluid takes all of it.
        approx::assert_relative_eq!(p.vel[2][0], -(d - 0.05) / dt, max_relative = 1e-12);
        assert_eq!(p.vel[3], [0.0, 0.0]);
        assert_eq!(p.vel[4], before.vel[4]);
        approx::assert_relative_eq!(p.pos[2][0], 1.0 - (d - 0.05), max_relative = 1e-12);
        assert_eq!(ds.contacts, 3);
    }
}

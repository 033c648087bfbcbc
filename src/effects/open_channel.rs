use super::{BuildContext, Effect, EffectChoice, EffectContext, EffectOutcome, Stage};
use crate::choice::{Choice, ChoiceInfo, Param};
use crate::geometry::OpenChannel;
use crate::math::Real;
use crate::particles::{Kind, Particles};
use serde::{Deserialize, Serialize};

/// Feeds and drains the geometry's open channel (`open_channel = {}`; only
/// geometries with a channel, e.g. `classical_jump`, may name it).
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct OpenChannelConfig {
    /// Remove fluid that flows back upstream past the inflow face (counted
    /// with the outflow). A backflow into an inflow boundary is ill-posed:
    /// kept, such particles sit beside the buffer's upstream face, where
    /// the buffer's pressure has blown up (hs_symmetric_gc, Fr1 = 4).
    /// Default false (kept); `scenes/classical_jump.toml` sets it.
    pub remove_backflow: bool,
}

impl Choice for OpenChannelConfig {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "open_channel",
        summary: "inflow and outflow buffers of the geometry's channel: a conveyor at the inflow depth and speed, and one at discharge / tailwater that holds the tailwater level",
        reference: "after Shakibaeinia & Jin 2010, IJNMF 63:1208 (MPS inflow and outflow by moving buffer particles)",
        params: &[Param::value(
            "remove_backflow",
            "remove fluid that flows back upstream past the inflow face, counted with the outflow (default false: kept)",
        )],
    };
}

impl EffectChoice for OpenChannelConfig {
    fn build(&self, ctx: &BuildContext) -> Option<Box<dyn Effect>> {
        let ch = ctx.channel?;
        let next_id = ctx.particles.id.iter().max().map(|m| m + 1).unwrap_or(0);
        Some(Box::new(OpenChannelEffect::new(
            ch,
            ctx.l0,
            next_id,
            self.remove_backflow,
        )))
    }
}

/// The open channel's buffers. Buffer particles are of kind `Wall`: their
/// pressure is solved with the fluid's (so the fluid at each face feels the
/// water beyond it), their motion is prescribed.
///
/// - **Inflow**: a lattice of `inflow_depth / l0` rows moving at the inflow
///   speed. A buffer particle that crosses the inflow face becomes fluid;
///   whenever the lattice has moved a spacing, a new column enters at the
///   buffer's upstream end. The inflow's discharge is exactly
///   inflow_depth × inflow_speed.
/// - **Outflow**: a fluid particle that crosses the outflow face becomes a
///   buffer particle moving at the outflow speed U (vertical motion
///   frozen), and is dropped at the buffer's end. The buffer drains
///   U × (the depth that arrives): more than the inflow when the water at
///   the face stands above discharge / U, less when below, so the level at
///   the face is held at the tailwater level discharge / U.
///
/// Counts: a buffer particle that becomes fluid is `added`, a fluid
/// particle that joins the outflow buffer, or (with `remove_backflow`)
/// flows back past the inflow face, is `removed` (the run record's
/// `removed_by_effect`), so the mass fluxes in and out are those counters
/// times ρ l0².
pub struct OpenChannelEffect {
    pub channel: OpenChannel,
    pub l0: Real,
    /// See [`OpenChannelConfig::remove_backflow`].
    pub remove_backflow: bool,
    next_id: u32,
}

impl OpenChannelEffect {
    pub fn new(channel: OpenChannel, l0: Real, next_id: u32, remove_backflow: bool) -> Self {
        Self {
            channel,
            l0,
            remove_backflow,
            next_id,
        }
    }

    /// Make the particles of both buffers buffer particles (the geometry
    /// lays them out as fluid; the scene builder calls this).
    pub fn mark_buffers(ch: &OpenChannel, p: &mut Particles) {
        for i in 0..p.len() {
            if p.kind[i] != Kind::Fluid {
                continue;
            }
            let x = p.pos[i][0];
            if x < ch.inflow_face {
                p.kind[i] = Kind::Wall;
                p.vel[i] = [ch.inflow_speed, 0.0];
            } else if x >= ch.outflow_face {
                p.kind[i] = Kind::Wall;
                p.vel[i] = [ch.outflow_speed, 0.0];
            }
        }
    }
}

impl Effect for OpenChannelEffect {
    fn name(&self) -> &'static str {
        "open_channel"
    }
    fn stage(&self) -> Stage {
        Stage::AfterStep
    }
    fn apply(&mut self, ctx: &mut EffectContext) -> EffectOutcome {
        let ch = self.channel;
        let l0 = self.l0;
        let p = &mut *ctx.particles;
        let (mut added, mut removed, mut dropped) = (0, 0, 0);
        let mut upstream_end = Real::INFINITY;
        for i in 0..p.len() {
            let r = p.pos[i];
            // Buffer particles stand on the floor (y > 0); floor walls lie below it.
            match p.kind[i] {
                Kind::Wall if r[1] > 0.0 && r[0] < ch.outflow_face => {
                    if r[0] >= ch.inflow_face {
                        p.kind[i] = Kind::Fluid;
                        added += 1;
                    } else {
                        upstream_end = upstream_end.min(r[0]);
                    }
                }
                Kind::Wall if r[1] > 0.0 => {
                    if r[0] >= ch.outflow_face + ch.buffer {
                        ctx.remove[i] = true;
                        dropped += 1;
                    } else {
                        p.vel[i] = [ch.outflow_speed, 0.0];
                    }
                }
                Kind::Fluid if r[0] >= ch.outflow_face => {
                    p.kind[i] = Kind::Wall;
                    p.vel[i] = [ch.outflow_speed, 0.0];
                    removed += 1;
                }
                Kind::Fluid if self.remove_backflow && r[0] < ch.inflow_face => {
                    ctx.remove[i] = true;
                    removed += 1;
                }
                _ => {}
            }
        }
        // A new column wherever the inflow lattice has moved a spacing.
        let rows = (ch.inflow_depth / l0).round() as usize;
        let first = ch.inflow_face - ch.buffer + 0.5 * l0;
        let mut spawned = 0;
        if upstream_end.is_finite() {
            let mut x = upstream_end - l0;
            while x >= first - 1e-6 * l0 {
                for j in 0..rows {
                    let y = (j as Real + 0.5) * l0;
                    p.push_with_id([x, y], [ch.inflow_speed, 0.0], Kind::Wall, self.next_id);
                    self.next_id += 1;
                    spawned += 1;
                }
                x -= l0;
            }
        }
        EffectOutcome {
            removed,
            added,
            changed: added + removed + dropped + spawned > 0,
        }
    }
}

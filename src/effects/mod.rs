//! The effects a scene may name. A step runs exactly the list the scene
//! declares (salva's design): an effect that is not named is never built,
//! never called and costs nothing.

mod collision;
mod constant_head;
mod dynamic_stabilisation;
mod gravity;
mod open_channel;
mod open_edges;
mod outflow;
mod viscous;

pub use collision::{Collision, CollisionConfig};
pub use constant_head::{ConstantHead, ConstantHeadConfig};
pub use dynamic_stabilisation::{
    DynamicConfig, DynamicStabilisation, Stabilisation, TextbookCollision,
};
pub use gravity::{Gravity, GravityConfig};
pub use open_channel::{OpenChannelConfig, OpenChannelEffect};
pub use open_edges::{Edge, OpenEdges, OpenEdgesConfig};
pub use outflow::{Outflow, OutflowConfig};
pub use viscous::ViscosityEffectConfig;

use crate::choice::{Choice, ChoiceInfo, Param};
use crate::geometry::Regions;
use crate::math::{Real, Vector};
use crate::neighbours::{CandidateList, Space};
use crate::particles::Particles;
use serde::{Deserialize, Serialize};

/// When in the step an effect acts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Adds a body-force acceleration before the predictor.
    BodyForce,
    /// Acts on the predicted positions and velocities, before the pressure.
    AfterPredictor,
    /// Acts at the end of the step (adds or removes particles).
    AfterStep,
}

/// What an effect may touch.
pub struct EffectContext<'a> {
    pub particles: &'a mut Particles,
    /// Body-force acceleration per particle (zeroed before the BodyForce stage).
    pub force: &'a mut [Vector],
    /// Candidate neighbours, valid for the current positions in the stages
    /// that check them first (after the predictor, and at the step start
    /// when an effect there [`Effect::reads_candidates`]).
    pub candidates: &'a CandidateList,
    pub space: &'a Space,
    pub dt: Real,
    pub time: Real,
    pub l0: Real,
    /// AfterStep effects mark particles to remove here (all false on entry);
    /// the simulation removes them from every per-particle array at once.
    pub remove: &'a mut [bool],
}

/// What an effect did that the step must know about.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EffectOutcome {
    /// Fluid particles removed (marked in `remove`, or made buffer particles).
    pub removed: usize,
    /// Fluid particles added (appended, or made fluid).
    pub added: usize,
    /// The arrays or the kinds changed in any other way (buffer particles
    /// appended, dropped through `remove`, or turned into fluid and back).
    pub changed: bool,
}

pub trait Effect: Send {
    fn name(&self) -> &'static str;
    fn stage(&self) -> Stage;
    fn apply(&mut self, ctx: &mut EffectContext) -> EffectOutcome;
    /// Whether `apply` reads `ctx.candidates`. A body-force effect that does
    /// not lets the step skip the candidate check at its start (the check
    /// after the predictor then covers both moves).
    fn reads_candidates(&self) -> bool {
        true
    }
}

/// What building an effect may read: the scene's regions and particles.
pub struct BuildContext<'a> {
    pub regions: &'a Regions,
    /// The geometry's open channel, if it has one.
    pub channel: Option<crate::geometry::OpenChannel>,
    pub particles: &'a Particles,
    pub l0: Real,
    /// The variant's model behind a scene's `collision`.
    pub stabilisation: Stabilisation,
}

/// An effect's parameters, which build the effect (none for `viscosity`,
/// which is the predictor's scheme, see [`crate::viscosity`]).
pub trait EffectChoice: Choice {
    fn build(&self, ctx: &BuildContext) -> Option<Box<dyn Effect>>;
}

/// The effects a scene may name, in step order: one line each.
macro_rules! effects {
    ($( $name:ident : $T:ty ),+ $(,)?) => {
        /// The effects a scene may name, each with its parameters; only the
        /// named ones are built and run.
        #[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
        #[serde(deny_unknown_fields)]
        pub struct EffectsConfig {
            $( pub $name: Option<$T>, )+
        }

        impl EffectsConfig {
            /// Names of the effects present, in the order they act in a step.
            pub fn names(&self) -> Vec<&'static str> {
                let mut v = Vec::new();
                $( if self.$name.is_some() { v.push(stringify!($name)); } )+
                v
            }

            /// Build the effects this scene names, in step order.
            pub fn build(&self, ctx: &BuildContext) -> Vec<Box<dyn Effect>> {
                let mut v = Vec::new();
                $( if let Some(e) = self.$name.as_ref().and_then(|c| c.build(ctx)) { v.push(e); } )+
                v
            }
        }

        impl Choice for EffectsConfig {
            const INFO: ChoiceInfo = ChoiceInfo {
                name: "effects",
                summary: "the physics a scene names; nothing else runs",
                reference: "mpslab (after salva's per-fluid force list)",
                params: &[$(
                    Param::nested(stringify!($name), &<$T as Choice>::NODE, <$T as Choice>::INFO.summary).optional()
                ),+],
            };
        }
    };
}

effects! {
    gravity: GravityConfig,
    viscosity: ViscosityEffectConfig,
    collision: CollisionConfig,
    outflow: OutflowConfig,
    open_edges: OpenEdgesConfig,
    constant_head: ConstantHeadConfig,
    open_channel: OpenChannelConfig,
}

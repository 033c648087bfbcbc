//! Geometry: how a scene lays out its particles. A geometry kind turns its
//! parameters into fluid and wall rectangles ([`BlocksGeometry`]), which
//! [`rasterise`] puts on the lattice, and names the regions its effects act
//! on. A kind is one file plus one line in [`GeometryConfig`].

mod blocks;
pub mod classical_jump;
pub mod hydraulic_jump;
mod perturb;
mod rasterise;
pub mod wet_dam_break;

pub use blocks::{BlocksGeometry, FluidBlock, Rect, WallBlock};
pub use classical_jump::ClassicalJumpGeometry;
pub use hydraulic_jump::{HydraulicJumpGeometry, JumpLayout};
pub use perturb::PerturbationConfig;
pub use rasterise::rasterise;
pub use wet_dam_break::WetDamBreakGeometry;

use crate::choice::Invalid;
use crate::kernel::Lattice;
use crate::math::Real;

/// A geometry error, naming the offending block as a config field.
pub type GeometryError = Invalid;

/// A reservoir a geometry holds: its inner faces and initial level, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reservoir {
    pub x0: Real,
    pub x1: Real,
    pub level: Real,
}

/// Regions a geometry defines for the effects that act on one.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Regions {
    /// Where `outflow = {}` removes particles.
    pub outflow: Vec<Rect>,
    /// What `constant_head = {}` keeps full.
    pub reservoir: Option<Reservoir>,
}

/// A way of laying out a scene.
pub trait GeometryKind {
    /// The rectangles of the scene at spacing `l0`.
    fn blocks(&self, l0: Real) -> BlocksGeometry;
    /// The regions the geometry's effects act on.
    fn regions(&self) -> Regions;
    /// The open channel whose ends the `open_channel` effect feeds and
    /// drains, at spacing `l0` (only geometries that have one).
    fn channel(&self, _l0: Real) -> Option<OpenChannel> {
        None
    }
}

/// An open channel's inflow and outflow buffers (the `open_channel`
/// effect): particles in [inflow_face − buffer, inflow_face) move at the
/// inflow speed with the inflow depth, particles in [outflow_face,
/// outflow_face + buffer) at the outflow speed.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct OpenChannel {
    /// x where buffer particles become fluid, m.
    pub inflow_face: Real,
    /// x where fluid particles join the outflow buffer, m.
    pub outflow_face: Real,
    /// Length of each buffer, m.
    pub buffer: Real,
    /// Depth of the inflow, m.
    pub inflow_depth: Real,
    /// Speed of the inflow, m/s.
    pub inflow_speed: Real,
    /// Speed of the outflow buffer, m/s: discharge / tailwater level.
    pub outflow_speed: Real,
}

crate::axis! {
    /// How the particles are laid out (`[geometry] kind = ...`).
    #[derive(Clone, Debug, PartialEq)]
    pub enum GeometryConfig: tagged "how the particles are laid out" {
        Blocks(BlocksGeometry),
        HydraulicJump(HydraulicJumpGeometry),
        WetDamBreak(WetDamBreakGeometry),
        ClassicalJump(ClassicalJumpGeometry),
    }
    view GeometryKind
}

impl Default for GeometryConfig {
    fn default() -> Self {
        GeometryConfig::Blocks(BlocksGeometry::default())
    }
}

impl GeometryConfig {
    /// The rectangles of the scene at spacing `l0`.
    pub fn blocks(&self, l0: Real) -> BlocksGeometry {
        self.view().blocks(l0)
    }
    /// The regions the scene's effects act on.
    pub fn regions(&self) -> Regions {
        self.view().regions()
    }
    /// The lattice the particles start on.
    pub fn lattice(&self, l0: Real) -> Lattice {
        self.blocks(l0).lattice
    }
}

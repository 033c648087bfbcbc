//! Geometry: how a scene lays out its particles. A geometry kind turns its
//! parameters into fluid and wall rectangles ([`BlocksGeometry`]), which
//! [`rasterise`] puts on the lattice, and names the regions its effects act
//! on. A kind is one file plus one line in [`GeometryConfig`].

mod blocks;
pub mod hydraulic_jump;
mod perturb;
mod rasterise;
pub mod wet_dam_break;

pub use blocks::{BlocksGeometry, FluidBlock, Rect, WallBlock};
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
}

crate::axis! {
    /// How the particles are laid out (`[geometry] kind = ...`).
    #[derive(Clone, Debug, PartialEq)]
    pub enum GeometryConfig: tagged "how the particles are laid out" {
        Blocks(BlocksGeometry),
        HydraulicJump(HydraulicJumpGeometry),
        WetDamBreak(WetDamBreakGeometry),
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

//! A dam break onto a wet bed (`kind = "wet_dam_break"`): a column of water
//! h0 deep behind a removed gate at x = 0, still water h1 = ratio·h0 ahead of
//! it, in a flat channel closed at both ends; the moving hydraulic jump (the
//! bore) of Stoker's (1957) exact shallow-water solution.

use super::{BlocksGeometry, FluidBlock, GeometryKind, Rect, Regions, WallBlock};
use crate::choice::{Choice, ChoiceInfo, Param, Range};
use crate::kernel::Lattice;
use crate::math::Real;
use serde::{Deserialize, Serialize};

/// Every dimension of the wet-bed dam break, in metres.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct WetDamBreakGeometry {
    /// Depth of the column behind the gate. Default 1.
    pub h0: Real,
    /// Still water ahead of the gate, h1 / h0. Default 0.1.
    pub ratio: Real,
    /// Length of the column (from the back wall to the gate). Default 12.
    pub column_length: Real,
    /// Length of the channel ahead of the gate, to the far wall. Default 12.
    pub channel_length: Real,
    /// Arrangement of the initial particles. Default `square`.
    pub lattice: Lattice,
    /// Wall-particle layers. Default 2.
    pub wall_layers: u32,
    /// Dummy-particle layers. Default 2.
    pub dummy_layers: u32,
}

impl Default for WetDamBreakGeometry {
    fn default() -> Self {
        Self {
            h0: 1.0,
            ratio: 0.1,
            column_length: 12.0,
            channel_length: 12.0,
            lattice: Lattice::Square,
            wall_layers: 2,
            dummy_layers: 2,
        }
    }
}

impl Choice for WetDamBreakGeometry {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "wet_dam_break",
        summary: "a column h0 deep released onto still water ratio·h0 deep in a flat channel closed at both ends (a bore)",
        reference: "Stoker 1957, Water Waves (the exact shallow-water solution); Jánosi et al. 2004, Exp. Fluids 37:219",
        params: &[
            Param::number("h0", "m", Range::Positive, "depth of the column behind the gate"),
            Param::number("ratio", "", Range::Open(0.0, 1.0), "still water ahead of the gate, h1 / h0"),
            Param::number("column_length", "m", Range::Positive, "from the back wall to the gate; long enough that the reflected rarefaction stays out of the measurement"),
            Param::number("channel_length", "m", Range::Positive, "from the gate to the far wall"),
            Param::nested("lattice", &Lattice::NODE, "arrangement of the initial particles"),
            Param::number("wall_layers", "", Range::AtLeast(1.0), "wall-particle layers"),
            Param::number("dummy_layers", "", Range::NonNegative, "dummy-particle layers"),
        ],
    };
}

impl GeometryKind for WetDamBreakGeometry {
    fn blocks(&self, l0: Real) -> BlocksGeometry {
        let t = (self.wall_layers + self.dummy_layers) as Real * l0;
        let (x0, x1) = (-self.column_length, self.channel_length);
        let top = 2.0 * self.h0;
        let wall = |min: [Real; 2], max: [Real; 2]| WallBlock {
            min,
            max,
            velocity: [0.0; 2],
        };
        let fluid = |min: [Real; 2], max: [Real; 2]| FluidBlock {
            min,
            max,
            velocity: [0.0; 2],
        };
        BlocksGeometry {
            domain: Rect {
                min: [x0 - t, -t],
                max: [x1 + t, top],
            },
            periodic_x: false,
            lattice: self.lattice,
            fluid: vec![
                fluid([x0, 0.0], [0.0, self.h0]),
                fluid([0.0, 0.0], [x1, self.ratio * self.h0]),
            ],
            wall: vec![
                wall([x0 - t, -t], [x1 + t, 0.0]),
                wall([x0 - t, 0.0], [x0, top]),
                wall([x1, 0.0], [x1 + t, top]),
            ],
            wall_layers: self.wall_layers,
            dummy_layers: self.dummy_layers,
        }
    }
    fn regions(&self) -> Regions {
        Regions::default()
    }
}

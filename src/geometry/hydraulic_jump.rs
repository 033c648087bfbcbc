//! The seed study's geometry (Yulianto 2023, Fig. 4, after López et al.
//! 2010): a reservoir emptying through a gate opening into a horizontal
//! channel closed by a crested weir, with an apron and an outflow behind it.
//!
//! Frame: x = 0 is the downstream face of the gate (the opening), the
//! channel floor is y = 0. The reservoir lies at x < −gate_thickness.

use super::{BlocksGeometry, FluidBlock, GeometryKind, Rect, Regions, Reservoir, WallBlock};
use crate::choice::{Choice, ChoiceInfo, Invalid, Param, Range};
use crate::kernel::Lattice;
use crate::math::Real;
use serde::{Deserialize, Serialize};

/// Every dimension of the hydraulic-jump scene, in metres.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct HydraulicJumpGeometry {
    /// Initial reservoir level H0 above the channel floor. Seed cases: 10, 18, 32. Default 10.
    pub h0: Real,
    /// Reservoir length L_r (inner). Default 7 (fits the seed's particle counts, see the report).
    pub reservoir_length: Real,
    /// Height of the opening under the gate, a. Default 1.
    pub opening: Real,
    /// Gate thickness. Default 0.4 (four layers at l0 = 0.1).
    pub gate_thickness: Real,
    /// Distance from the opening to the weir's upstream face. Default 55.
    pub weir_distance: Real,
    /// Weir height. Default 1.
    pub weir_height: Real,
    /// Weir crest length (streamwise). Default 1.
    pub weir_crest_length: Real,
    /// Apron length behind the weir; its last metre is the outflow region. Default 4.
    pub apron_length: Real,
    /// Initial still-water depth between the gate and the weir (0 allowed). Default 1 (the crest).
    pub tailwater_depth: Real,
    /// Height of the reservoir walls and gate above H0. Default 1.
    pub freeboard: Real,
    /// x of the opening in López's tables' frame (an inference, see the reference README). Default 60.
    pub opening_x_in_lopez_frame: Real,
    /// Arrangement of the initial particles. Default `square`.
    pub lattice: Lattice,
    /// Wall-particle layers. Default 2.
    pub wall_layers: u32,
    /// Dummy-particle layers. Default 2.
    pub dummy_layers: u32,
}

impl Default for HydraulicJumpGeometry {
    fn default() -> Self {
        Self {
            h0: 10.0,
            reservoir_length: 7.0,
            opening: 1.0,
            gate_thickness: 0.4,
            weir_distance: 55.0,
            weir_height: 1.0,
            weir_crest_length: 1.0,
            apron_length: 4.0,
            tailwater_depth: 1.0,
            freeboard: 1.0,
            opening_x_in_lopez_frame: 60.0,
            lattice: Lattice::Square,
            wall_layers: 2,
            dummy_layers: 2,
        }
    }
}

const fn length(name: &'static str, doc: &'static str) -> Param {
    Param::number(name, "m", Range::Positive, doc)
}

impl Choice for HydraulicJumpGeometry {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "hydraulic_jump",
        summary: "the seed's reservoir, gate opening, channel and crested weir, with an apron and an outflow behind it",
        reference: "Yulianto 2023, Fig. 4, after López, Marivela & Garrote 2010, J. Hydraul. Res. 48:142",
        params: &[
            length("h0", "initial reservoir level above the channel floor (seed cases 10, 18, 32)"),
            length("reservoir_length", "inner length of the reservoir (7 fits the seed's particle counts)"),
            length("opening", "height of the opening under the gate"),
            length("gate_thickness", "gate thickness"),
            length("weir_distance", "from the opening to the weir's upstream face"),
            length("weir_height", "weir height"),
            length("weir_crest_length", "weir crest length (streamwise)"),
            Param::number("apron_length", "m", Range::AtLeast(1.0), "apron behind the weir; its last metre is the outflow region"),
            Param::number("tailwater_depth", "m", Range::NonNegative, "initial still water between the gate and the weir, at most weir_height"),
            length("freeboard", "height of the reservoir walls and gate above h0"),
            Param::number("opening_x_in_lopez_frame", "m", Range::Finite, "x of the opening in López's tables' frame (an inference)"),
            Param::nested("lattice", &Lattice::NODE, "arrangement of the initial particles"),
            Param::number("wall_layers", "", Range::AtLeast(1.0), "wall-particle layers"),
            Param::number("dummy_layers", "", Range::NonNegative, "dummy-particle layers"),
        ],
    };
    fn check_more(&self) -> Result<(), Invalid> {
        if !(self.tailwater_depth >= 0.0 && self.tailwater_depth <= self.weir_height) {
            return Err(Invalid::new(
                "tailwater_depth",
                format!(
                    "must be in [0, weir_height = {}], got {}",
                    self.weir_height, self.tailwater_depth
                ),
            ));
        }
        if self.opening >= self.h0 {
            return Err(Invalid::new(
                "opening",
                format!("must be below h0 = {}, got {}", self.h0, self.opening),
            ));
        }
        Ok(())
    }
}

impl GeometryKind for HydraulicJumpGeometry {
    fn blocks(&self, l0: Real) -> BlocksGeometry {
        HydraulicJumpGeometry::blocks(self, l0)
    }
    fn regions(&self) -> Regions {
        let lay = self.layout();
        Regions {
            outflow: vec![lay.outflow],
            reservoir: Some(Reservoir {
                x0: lay.reservoir_x0,
                x1: lay.reservoir_x1,
                level: lay.h0,
            }),
        }
    }
}

/// Positions derived from the parameters, used by the builder and by the
/// jump measurement.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct JumpLayout {
    pub h0: Real,
    pub opening: Real,
    /// Inner face of the reservoir's back wall.
    pub reservoir_x0: Real,
    /// Upstream face of the gate.
    pub reservoir_x1: Real,
    /// Upstream face of the weir.
    pub weir_x: Real,
    pub weir_height: Real,
    /// End of the apron.
    pub apron_end: Real,
    pub outflow: Rect,
    pub lopez_offset: Real,
}

impl HydraulicJumpGeometry {
    pub fn layout(&self) -> JumpLayout {
        let reservoir_x1 = -self.gate_thickness;
        let reservoir_x0 = reservoir_x1 - self.reservoir_length;
        let weir_x = self.weir_distance;
        let apron_end = weir_x + self.weir_crest_length + self.apron_length;
        let top = self.h0 + self.freeboard;
        JumpLayout {
            h0: self.h0,
            opening: self.opening,
            reservoir_x0,
            reservoir_x1,
            weir_x,
            weir_height: self.weir_height,
            apron_end,
            outflow: Rect {
                min: [apron_end - 1.0, -1.0],
                max: [apron_end + 1.0, top + 1.0],
            },
            lopez_offset: self.opening_x_in_lopez_frame,
        }
    }

    /// The blocks of the scene at spacing `l0` (wall thickness follows the layer counts).
    pub fn blocks(&self, l0: Real) -> BlocksGeometry {
        let lay = self.layout();
        let t = (self.wall_layers + self.dummy_layers) as Real * l0;
        let top = self.h0 + self.freeboard;
        let x_back = lay.reservoir_x0 - t;
        let mut fluid = vec![FluidBlock {
            min: [lay.reservoir_x0, 0.0],
            max: [lay.reservoir_x1, self.h0],
            velocity: [0.0; 2],
        }];
        if self.tailwater_depth > 0.0 {
            // Under the gate and along the channel, to the weir.
            fluid.push(FluidBlock {
                min: [lay.reservoir_x1, 0.0],
                max: [lay.weir_x, self.tailwater_depth.min(self.opening)],
                velocity: [0.0; 2],
            });
            if self.tailwater_depth > self.opening {
                fluid.push(FluidBlock {
                    min: [0.0, self.opening],
                    max: [lay.weir_x, self.tailwater_depth],
                    velocity: [0.0; 2],
                });
            }
        } else {
            // Only the water under the gate, which belongs to the reservoir.
            fluid.push(FluidBlock {
                min: [lay.reservoir_x1, 0.0],
                max: [0.0, self.opening],
                velocity: [0.0; 2],
            });
        }
        let wall = vec![
            // Floor under everything, from the back wall to the apron's end.
            WallBlock {
                min: [x_back, -t],
                max: [lay.apron_end, 0.0],
                velocity: [0.0; 2],
            },
            // Back wall of the reservoir.
            WallBlock {
                min: [x_back, 0.0],
                max: [lay.reservoir_x0, top],
                velocity: [0.0; 2],
            },
            // Gate, leaving the opening below it.
            WallBlock {
                min: [lay.reservoir_x1, self.opening],
                max: [0.0, top],
                velocity: [0.0; 2],
            },
            // Weir.
            WallBlock {
                min: [lay.weir_x, 0.0],
                max: [lay.weir_x + self.weir_crest_length, self.weir_height],
                velocity: [0.0; 2],
            },
        ];
        BlocksGeometry {
            domain: Rect {
                min: [x_back, -t],
                max: [lay.apron_end + 1.0, top + 2.0 * self.h0.max(5.0)],
            },
            periodic_x: false,
            lattice: self.lattice,
            fluid,
            wall,
            wall_layers: self.wall_layers,
            dummy_layers: self.dummy_layers,
        }
    }
}

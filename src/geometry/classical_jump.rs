//! A classical hydraulic jump in an open channel (`kind = "classical_jump"`):
//! a supercritical stream y1 deep at speed V1 = Fr1 √(g y1) enters at x = 0
//! and leaves at x = L into a tailwater y_t; between them the fluid starts
//! as the conjugate step profile (y1, V1 up to the toe, Bélanger's y2 at
//! q / y2 behind it). The channel's ends are the buffers of the
//! `open_channel` effect, which a scene of this kind must name.
//!
//! Frame: x = 0 is the inflow face, the floor is y = 0, the initial toe is at
//! `upstream`·y1 and the outflow face `downstream`·y2 behind it.

use super::{BlocksGeometry, FluidBlock, GeometryKind, OpenChannel, Rect, Regions, WallBlock};
use crate::choice::{Choice, ChoiceInfo, Invalid, Param, Range};
use crate::kernel::Lattice;
use crate::math::{Real, STANDARD_GRAVITY};
use serde::{Deserialize, Serialize};

/// The classical jump's dimensions: y1 in metres, the rest as ratios.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct ClassicalJumpGeometry {
    /// Inflow depth y1, m. Default 0.1.
    pub y1: Real,
    /// Inflow Froude number Fr1 = V1 / √(g y1). Default 4.
    pub froude: Real,
    /// Tailwater level y_t held at the outflow, as a multiple of Bélanger's y2. Default 1.
    pub tailwater: Real,
    /// From the inflow face to the initial toe, in y1. Default 10.
    pub upstream: Real,
    /// From the initial toe to the outflow face, in Bélanger's y2. Default 7.
    pub downstream: Real,
    /// Columns of particles in each buffer (at least the largest radius). Default 8.
    pub buffer_columns: u32,
    /// Height of the domain above the floor, in Bélanger's y2. Default 2.
    pub headroom: Real,
    /// Floor wall-particle layers. Default 2.
    pub wall_layers: u32,
    /// Floor dummy-particle layers. Default 2.
    pub dummy_layers: u32,
}

impl Default for ClassicalJumpGeometry {
    fn default() -> Self {
        Self {
            y1: 0.1,
            froude: 4.0,
            tailwater: 1.0,
            upstream: 10.0,
            downstream: 7.0,
            buffer_columns: 8,
            headroom: 2.0,
            wall_layers: 2,
            dummy_layers: 2,
        }
    }
}

impl Choice for ClassicalJumpGeometry {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "classical_jump",
        summary: "an open channel: supercritical inflow y1, Fr1 at x = 0, tailwater held at the outflow, the conjugate step profile between (needs the open_channel effect)",
        reference: "Bélanger 1828 (conjugate depths); Shakibaeinia & Jin 2010, IJNMF 63:1208 (MPS inflow and outflow)",
        params: &[
            Param::number("y1", "m", Range::Positive, "inflow depth"),
            Param::number("froude", "", Range::Open(1.0, 20.0), "inflow Froude number V1 / sqrt(g y1)"),
            Param::number("tailwater", "", Range::Open(0.0, 5.0), "tailwater level held at the outflow, in Bélanger's y2"),
            Param::number("upstream", "", Range::Positive, "inflow face to the initial toe, in y1"),
            Param::number("downstream", "", Range::Positive, "initial toe to the outflow face, in Bélanger's y2"),
            Param::number("buffer_columns", "", Range::AtLeast(4.0), "columns of particles in each buffer (at least the largest radius over l0)"),
            Param::number("headroom", "", Range::AtLeast(1.2), "height of the domain above the floor, in Bélanger's y2"),
            Param::number("wall_layers", "", Range::AtLeast(1.0), "floor wall-particle layers"),
            Param::number("dummy_layers", "", Range::NonNegative, "floor dummy-particle layers"),
        ],
    };
    fn check_more(&self) -> Result<(), Invalid> {
        if self.tailwater * self.y2() <= self.y1 {
            return Err(Invalid::new(
                "tailwater",
                format!(
                    "the tailwater level {} m must lie above y1 = {} m",
                    self.tailwater * self.y2(),
                    self.y1
                ),
            ));
        }
        Ok(())
    }
}

impl ClassicalJumpGeometry {
    /// Inflow speed V1, m/s.
    pub fn v1(&self) -> Real {
        self.froude * (STANDARD_GRAVITY * self.y1).sqrt()
    }
    /// Bélanger's conjugate depth y2, m.
    pub fn y2(&self) -> Real {
        0.5 * self.y1 * ((1.0 + 8.0 * self.froude * self.froude).sqrt() - 1.0)
    }
    /// Discharge per unit width q = V1 y1, m²/s.
    pub fn discharge(&self) -> Real {
        self.v1() * self.y1
    }
    /// x of the initial toe, m.
    pub fn toe(&self) -> Real {
        self.upstream * self.y1
    }
    /// x of the outflow face, m.
    pub fn outflow_face(&self) -> Real {
        self.toe() + self.downstream * self.y2()
    }
    /// The tailwater level held at the outflow, m.
    pub fn tailwater_level(&self) -> Real {
        self.tailwater * self.y2()
    }
    /// The channel's buffers at spacing `l0`.
    pub fn channel(&self, l0: Real) -> OpenChannel {
        let buffer = self.buffer_columns as Real * l0;
        let yt = self.tailwater_level();
        OpenChannel {
            inflow_face: 0.0,
            outflow_face: self.outflow_face(),
            buffer,
            inflow_depth: self.y1,
            inflow_speed: self.v1(),
            outflow_speed: self.discharge() / yt,
        }
    }
}

impl GeometryKind for ClassicalJumpGeometry {
    fn blocks(&self, l0: Real) -> BlocksGeometry {
        let t = (self.wall_layers + self.dummy_layers) as Real * l0;
        let ch = self.channel(l0);
        let (x0, x1) = (-ch.buffer, ch.outflow_face + ch.buffer);
        let y2 = self.y2();
        let yt = self.tailwater_level();
        let top = self.headroom * y2.max(yt);
        let (v1, v2, vt) = (self.v1(), self.discharge() / y2, ch.outflow_speed);
        let fluid = |min: [Real; 2], max: [Real; 2], u: Real| FluidBlock {
            min,
            max,
            velocity: [u, 0.0],
        };
        // The floor runs a further radius beyond each buffer, so that no
        // buffer particle ever sees its end.
        let margin = ch.buffer;
        BlocksGeometry {
            domain: Rect {
                min: [x0 - margin - t, -t],
                max: [x1 + margin + t, top],
            },
            periodic_x: false,
            lattice: Lattice::Square,
            fluid: vec![
                fluid([x0, 0.0], [0.0, self.y1], v1),
                fluid([0.0, 0.0], [self.toe(), self.y1], v1),
                fluid([self.toe(), 0.0], [ch.outflow_face, y2], v2),
                fluid([ch.outflow_face, 0.0], [x1, yt], vt),
            ],
            wall: vec![WallBlock {
                min: [x0 - margin - t, -t],
                max: [x1 + margin + t, 0.0],
                velocity: [0.0; 2],
            }],
            wall_layers: self.wall_layers,
            dummy_layers: self.dummy_layers,
        }
    }
    fn regions(&self) -> Regions {
        Regions::default()
    }
    fn channel(&self, l0: Real) -> Option<OpenChannel> {
        Some(ClassicalJumpGeometry::channel(self, l0))
    }
}

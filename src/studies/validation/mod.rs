//! Validation against analytic solutions and published data: one file per
//! case (its scene, its measurement, its reference and its report section),
//! the shared run plumbing in [`case`], and the report that strings the
//! sections together.

pub mod analytic;
pub mod bore;
pub mod case;
mod convergence;
pub mod dam_break;
pub mod hard_cases;
pub mod hydrostatic;
pub mod reference;
pub mod report;
mod section;
pub mod viscous;
pub mod wall_pressure;

pub use bore::{bore, Bore, BoreMeasure};
pub use case::{build, fluid_inside_walls, stability_run, RunInfo};
pub use dam_break::{curve_error, dam_break, CurveError, DamBreak};
pub use hydrostatic::{hydrostatic, Hydrostatic};
pub use section::Members;
pub use viscous::{viscous, Flow, Viscous};

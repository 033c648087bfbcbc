//! A variant: one combination of the numerical axes, chosen by name. Each
//! axis is described where it lives; this is the assembly.

use crate::choice::{Choice, ChoiceInfo, Param};
pub use crate::constants::RadiiConfig;
pub use crate::effects::Stabilisation;
pub use crate::free_surface::FreeSurfaceConfig;
pub use crate::kernel::KernelChoice;
pub use crate::neighbours::NeighbourConfig;
pub use crate::pressure::{GradientForm, PressureConfig, SourceTerm};
pub use crate::shifting::ShiftingChoice;
pub use crate::viscosity::{OnUnstable, ViscosityConfig, WallModel};
use serde::{Deserialize, Serialize};

/// One solver combination (a file in `variants/`).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct VariantConfig {
    /// Short name used in reports.
    pub name: String,
    /// One line on what this combination is for.
    #[serde(default)]
    pub description: String,
    /// Weight function: `standard`, `quadratic` or `wendland`.
    pub kernel: KernelChoice,
    #[serde(default)]
    pub radii: RadiiConfig,
    pub free_surface: FreeSurfaceConfig,
    pub viscosity: ViscosityConfig,
    pub pressure: PressureConfig,
    #[serde(default)]
    pub neighbours: NeighbourConfig,
    /// The model behind a scene's `collision` (default the textbook's).
    #[serde(default)]
    pub stabilisation: Stabilisation,
    /// Particle shifting after the correction (default none).
    #[serde(default)]
    pub shifting: ShiftingChoice,
}

impl Default for VariantConfig {
    fn default() -> Self {
        Self {
            name: String::new(),
            description: String::new(),
            kernel: KernelChoice::Standard,
            radii: RadiiConfig::default(),
            free_surface: FreeSurfaceConfig::NumberDensity(Default::default()),
            viscosity: ViscosityConfig::None(Default::default()),
            pressure: PressureConfig::default(),
            neighbours: NeighbourConfig::default(),
            stabilisation: Stabilisation::default(),
            shifting: ShiftingChoice::default(),
        }
    }
}

impl Choice for VariantConfig {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "variant",
        summary: "one combination of the numerical axes",
        reference: "mpslab",
        params: &[
            Param::value("name", "short name used in reports").required(),
            Param::value("description", "one line on what this combination is for"),
            Param::nested("kernel", &KernelChoice::NODE, "weight function").required(),
            Param::nested("radii", &RadiiConfig::NODE, "effective radii"),
            Param::nested(
                "free_surface",
                &FreeSurfaceConfig::NODE,
                "free-surface detection",
            )
            .required(),
            Param::nested("viscosity", &ViscosityConfig::NODE, "viscosity scheme").required(),
            Param::nested(
                "pressure",
                &PressureConfig::NODE,
                "the pressure Poisson equation",
            )
            .required(),
            Param::nested(
                "neighbours",
                &NeighbourConfig::NODE,
                "neighbour search (cost only)",
            ),
            Param::nested(
                "stabilisation",
                &Stabilisation::NODE,
                "the model behind a scene's `collision` effect",
            ),
            Param::nested(
                "shifting",
                &ShiftingChoice::NODE,
                "particle shifting after the correction",
            ),
        ],
    };
}

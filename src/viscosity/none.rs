use super::{PredictorInput, Viscosity, ViscosityError, ViscosityStats};
use crate::choice::{Build, Choice, ChoiceInfo};
use crate::math::Vector;
use crate::particles::Kind;
use rayon::prelude::*;

/// No viscous term: u* = uⁿ + Δt f. Used when the scene does not name the
/// `viscosity` effect, whatever the variant says, and when the variant
/// chooses `none`.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoViscosity {}

impl Choice for NoViscosity {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "none",
        summary:
            "u* = uⁿ + Δt f: no viscous term even if the scene asks for one (recorded as such)",
        reference: "mpslab",
        params: &[],
    };
}

impl Build<dyn Viscosity> for NoViscosity {
    fn build(&self) -> Box<dyn Viscosity> {
        Box::new(*self)
    }
}

impl Viscosity for NoViscosity {
    fn name(&self) -> &'static str {
        Self::INFO.name
    }
    fn needs_pairs(&self) -> bool {
        false
    }
    fn predict(
        &mut self,
        input: &PredictorInput,
        out: &mut [Vector],
    ) -> Result<ViscosityStats, ViscosityError> {
        let dt = input.dt;
        out.par_iter_mut()
            .with_min_len(crate::par::GRAIN)
            .enumerate()
            .for_each(|(i, o)| {
                let v = input.vel[i];
                *o = if input.kind[i] == Kind::Fluid {
                    [v[0] + dt * input.force[i][0], v[1] + dt * input.force[i][1]]
                } else {
                    v
                };
            });
        Ok(ViscosityStats {
            substeps: 1,
            ..Default::default()
        })
    }
}

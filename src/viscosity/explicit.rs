use super::wall::WallModel;
use super::{
    stability_number, wall_factor, PredictorInput, Viscosity, ViscosityError, ViscosityStats,
};
use crate::choice::{Build, Choice, ChoiceInfo, Param};
use crate::math::Vector;
use crate::particles::Kind;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// What an explicit viscosity step does beyond its stability limit.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum OnUnstable {
    /// Stop before the step with an error naming the limit.
    #[default]
    Refuse,
    /// Split the viscous update into enough equal sub-steps.
    Substep,
}

/// Parameters of the explicit scheme (`kind = "explicit"`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExplicitParams {
    /// Beyond the stability limit: `refuse` (default) or `substep`.
    pub on_unstable: OnUnstable,
    /// How walls enter the viscous term. Default `prescribed`.
    pub wall: WallModel,
}

impl Choice for ExplicitParams {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "explicit",
        summary: "forward Euler, u* = uⁿ + Δt (ν 2d/(λn⁰) Σ (u_j − u_i) w_ij + f); stable while ν Δt 2d/(λn⁰) Σw ≤ 1",
        reference: "Koshizuka & Oka 1996, Nucl. Sci. Eng. 123:421",
        params: &[
            Param::value(
                "on_unstable",
                "\"refuse\" stops before an unstable step, \"substep\" splits it into equal sub-steps",
            ),
            Param::nested("wall", &WallModel::NODE, "how walls enter the viscous term"),
        ],
    };
}

impl Build<dyn Viscosity> for ExplicitParams {
    fn build(&self) -> Box<dyn Viscosity> {
        Box::new(Explicit::new(self.on_unstable, self.wall))
    }
}

/// Forward Euler with the Laplacian model (Koshizuka & Oka 1996):
///
///   u* = uⁿ + Δt (ν 2d/(λ n⁰) Σ_j (u_j − u_i) w_ij + f).
///
/// Each update is a convex combination of neighbour velocities, hence
/// bounded, while s = ν Δt 2d/(λ n⁰) Σ_j w_ij ≤ 1; beyond that the step is
/// refused or split into ⌈s⌉ sub-steps (`on_unstable`). Cheapest per step,
/// but limited to Δt ≲ λ/(2dν): use Crank–Nicolson for very viscous flow.
pub struct Explicit {
    on_unstable: OnUnstable,
    wall: WallModel,
    scratch: Vec<Vector>,
}

impl Explicit {
    pub fn new(on_unstable: OnUnstable, wall: WallModel) -> Self {
        Self {
            on_unstable,
            wall,
            scratch: Vec::new(),
        }
    }
}

impl Viscosity for Explicit {
    fn name(&self) -> &'static str {
        ExplicitParams::INFO.name
    }
    fn needs_pairs(&self) -> bool {
        true
    }
    fn predict(
        &mut self,
        input: &PredictorInput,
        out: &mut [Vector],
    ) -> Result<ViscosityStats, ViscosityError> {
        let s = stability_number(input, self.wall);
        let substeps = if s <= 1.0 {
            1
        } else {
            match self.on_unstable {
                OnUnstable::Refuse => {
                    return Err(ViscosityError::Unstable {
                        number: s,
                        dt: input.dt,
                    })
                }
                OnUnstable::Substep => s.ceil() as u32,
            }
        };
        let h = input.dt / substeps as f64;
        let c = input.nu * h * input.laplacian_coef;
        out.copy_from_slice(input.vel);
        self.scratch.resize(out.len(), [0.0; 2]);
        let pairs = input.pairs;
        for _ in 0..substeps {
            self.scratch.copy_from_slice(out);
            let cur = &self.scratch;
            out.par_iter_mut()
                .with_min_len(512)
                .enumerate()
                .for_each(|(i, o)| {
                    if input.kind[i] != Kind::Fluid {
                        return;
                    }
                    let ui = cur[i];
                    let (mut lx, mut ly) = (0.0, 0.0);
                    for k in pairs.range(i) {
                        let j = pairs.j[k] as usize;
                        let uj = cur[j];
                        let w = wall_factor(self.wall, input, k, j) * pairs.w_lap()[k];
                        lx += (uj[0] - ui[0]) * w;
                        ly += (uj[1] - ui[1]) * w;
                    }
                    let f = input.force[i];
                    *o = [ui[0] + c * lx + h * f[0], ui[1] + c * ly + h * f[1]];
                });
        }
        Ok(ViscosityStats {
            stability_number: s,
            substeps,
            solves: [None, None],
        })
    }
}

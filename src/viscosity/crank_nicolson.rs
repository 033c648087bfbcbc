use super::wall::WallModel;
use super::{wall_factor, PredictorInput, Viscosity, ViscosityError, ViscosityStats};
use crate::choice::{Build, Choice, ChoiceInfo, Param};
use crate::linsolve::{CgParams, CsrMatrix, LinearSolver, SolverConfig};
use crate::math::Vector;
use crate::particles::Kind;
use crate::system::{assemble, Unknowns, NONE};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Crank–Nicolson viscosity (Yulianto 2023 eq. 10, with the weight at
/// |r_j − r_i|, see the errata):
///
///   (I − ½ νΔt L) u* = (I + ½ νΔt L) uⁿ + Δt f,
///
/// L the Laplacian model over all neighbours (walls enter with their
/// prescribed velocity). One SPD system per velocity component over the
/// fluid particles, solved by the configured solver warm-started from
/// uⁿ + Δt f. Unconditionally stable and second order in time; costs two
/// solves a step, which at ν = 1e-6 m²/s are nearly the identity.
/// Parameters of the Crank–Nicolson scheme (`kind = "crank_nicolson"`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CrankNicolsonParams {
    /// Solver of the viscous systems. Default CG, rel_tol 1e-10, max_iter 1000.
    pub solver: SolverConfig,
    /// How walls enter the viscous term. Default `prescribed`.
    pub wall: WallModel,
}

impl Default for CrankNicolsonParams {
    fn default() -> Self {
        Self {
            solver: SolverConfig::Cg(CgParams {
                rel_tol: 1e-10,
                max_iter: 1000,
            }),
            wall: WallModel::default(),
        }
    }
}

impl Choice for CrankNicolsonParams {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "crank_nicolson",
        summary: "(I − ½νΔt L) u* = (I + ½νΔt L) uⁿ + Δt f, one SPD system per component; unconditionally stable",
        reference: "Yulianto 2023, Indonesian J. Phys. 34(1), eq. 10 (weight at |r_j − r_i|, see the errata)",
        params: &[
            Param::nested("solver", &SolverConfig::NODE, "solver of the two viscous systems"),
            Param::nested("wall", &WallModel::NODE, "how walls enter the viscous term"),
        ],
    };
}

impl Build<dyn Viscosity> for CrankNicolsonParams {
    fn build(&self) -> Box<dyn Viscosity> {
        Box::new(CrankNicolson::new(self.solver, self.wall))
    }
}

pub struct CrankNicolson {
    solver: Box<dyn LinearSolver>,
    wall: WallModel,
    unknowns: Unknowns,
    a: CsrMatrix,
    /// Σ_j w_ij of every particle's row (fluid rows only).
    sum_w: Vec<f64>,
    b: [Vec<f64>; 2],
    x: [Vec<f64>; 2],
}

impl CrankNicolson {
    pub fn new(solver: SolverConfig, wall: WallModel) -> Self {
        Self {
            solver: solver.build(),
            wall,
            unknowns: Unknowns::default(),
            a: CsrMatrix::default(),
            sum_w: Vec::new(),
            b: [Vec::new(), Vec::new()],
            x: [Vec::new(), Vec::new()],
        }
    }
}

impl Viscosity for CrankNicolson {
    fn name(&self) -> &'static str {
        CrankNicolsonParams::INFO.name
    }
    fn needs_pairs(&self) -> bool {
        true
    }
    fn predict(
        &mut self,
        input: &PredictorInput,
        out: &mut [Vector],
    ) -> Result<ViscosityStats, ViscosityError> {
        let kind = input.kind;
        let pairs = input.pairs;
        let np = kind.len();
        self.sum_w.resize(np, 0.0);
        let wall = self.wall;
        self.sum_w
            .par_iter_mut()
            .with_min_len(crate::par::GRAIN)
            .enumerate()
            .for_each(|(i, s)| {
                *s = if kind[i] == Kind::Fluid {
                    pairs
                        .range(i)
                        .map(|k| {
                            wall_factor(wall, input, k, pairs.j[k] as usize) * pairs.w_lap()[k]
                        })
                        .sum()
                } else {
                    0.0
                };
            });
        let c = input.nu * input.dt * input.laplacian_coef;
        let stability_number = c * crate::par::max(np, |i| self.sum_w[i]).max(0.0);
        let half = 0.5 * c;
        self.unknowns.number(np, |i| kind[i] == Kind::Fluid);
        let unk = &self.unknowns;
        let sum_w = &self.sum_w;
        assemble(
            &mut self.a,
            pairs,
            unk,
            |_| true,
            |k| -half * pairs.w_lap()[k],
            |i| 1.0 + half * sum_w[i],
        );
        let n = unk.len();
        for v in self.b.iter_mut().chain(self.x.iter_mut()) {
            v.resize(n, 0.0);
        }
        {
            let vel = input.vel;
            let [bx, by] = &mut self.b;
            let [xx, xy] = &mut self.x;
            bx.par_iter_mut()
                .with_min_len(crate::par::GRAIN)
                .zip(by.par_iter_mut())
                .zip(xx.par_iter_mut().zip(xy.par_iter_mut()))
                .enumerate()
                .for_each(|(u, ((bx, by), (xx, xy)))| {
                    let i = unk.particle[u] as usize;
                    let ui = vel[i];
                    let (mut lx, mut ly, mut wx, mut wy) = (0.0, 0.0, 0.0, 0.0);
                    for k in pairs.range(i) {
                        let j = pairs.j[k] as usize;
                        let w = wall_factor(wall, input, k, j) * pairs.w_lap()[k];
                        let uj = vel[j];
                        lx += (uj[0] - ui[0]) * w;
                        ly += (uj[1] - ui[1]) * w;
                        if unk.index[j] == NONE {
                            wx += w * uj[0];
                            wy += w * uj[1];
                        }
                    }
                    let f = input.force[i];
                    let (fx, fy) = (input.dt * f[0], input.dt * f[1]);
                    *bx = ui[0] + half * lx + fx + half * wx;
                    *by = ui[1] + half * ly + fy + half * wy;
                    *xx = ui[0] + fx;
                    *xy = ui[1] + fy;
                });
        }
        out.copy_from_slice(input.vel);
        let mut solves = [None, None];
        for (c, name) in [(0usize, "x"), (1, "y")] {
            let st = self
                .solver
                .solve(&self.a, &self.b[c], &mut self.x[c])
                .map_err(|source| ViscosityError::Solver {
                    component: name,
                    source,
                })?;
            solves[c] = Some(st);
        }
        for u in 0..n {
            out[unk.particle[u] as usize] = [self.x[0][u], self.x[1][u]];
        }
        Ok(ViscosityStats {
            stability_number,
            substeps: 1,
            solves,
        })
    }
}

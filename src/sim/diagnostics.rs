//! Checks at the end of every step: non-finite values, Courant number above
//! the hard limit, fluid leaving the domain. Each names the particles.

use super::{Culprit, Simulation, StepError};
use crate::math::{is_finite, norm, Real};
use crate::particles::Kind;
use rayon::prelude::*;

const MAX_CULPRITS: usize = 5;

impl Simulation {
    fn culprits(&self, bad: impl Fn(usize) -> bool + Sync) -> (usize, Vec<Culprit>) {
        let p = &self.particles;
        let count = (0..p.len())
            .into_par_iter()
            .with_min_len(crate::par::GRAIN)
            .filter(|&i| bad(i))
            .count();
        let list = (0..p.len())
            .filter(|&i| bad(i))
            .take(MAX_CULPRITS)
            .map(|i| Culprit {
                id: p.id[i],
                pos: p.pos[i],
                vel: p.vel[i],
            })
            .collect();
        (count, list)
    }

    /// Returns the Courant number u_max Δt / l0 of the finished step;
    /// `umax` if the fastest speed is known already, `halvings` the times
    /// this step's Δt was halved (for the diagnosis).
    pub(super) fn check(
        &self,
        dt: Real,
        umax: Option<Real>,
        halvings: u32,
    ) -> Result<Real, StepError> {
        let p = &self.particles;
        let fluid = |i: usize| p.kind[i] == Kind::Fluid;
        let nonfinite_state = |i: usize| fluid(i) && !(is_finite(p.pos[i]) && is_finite(p.vel[i]));
        let any_bad = (0..p.len())
            .into_par_iter()
            .with_min_len(crate::par::GRAIN)
            .any(|i| nonfinite_state(i) || !p.pressure[i].is_finite());
        if any_bad {
            let (count, culprits) = self.culprits(nonfinite_state);
            if count > 0 {
                return Err(StepError::NonFinite {
                    quantity: "position or velocity",
                    count,
                    culprits,
                });
            }
            let (count, culprits) = self.culprits(|i| !p.pressure[i].is_finite());
            return Err(StepError::NonFinite {
                quantity: "pressure",
                count,
                culprits,
            });
        }
        let s = &self.space;
        let periodic = s.period_x.is_some();
        let outside = |i: usize| {
            let r = p.pos[i];
            fluid(i)
                && (r[1] < s.min[1]
                    || r[1] > s.max[1]
                    || (!periodic && (r[0] < s.min[0] || r[0] > s.max[0])))
        };
        if (0..p.len())
            .into_par_iter()
            .with_min_len(crate::par::GRAIN)
            .any(outside)
        {
            let (count, culprits) = self.culprits(outside);
            return Err(StepError::Escaped { count, culprits });
        }
        let umax = umax.unwrap_or_else(|| self.max_fluid_speed());
        let courant = umax * dt / self.constants.l0;
        let limit = self.scene.time_step.courant_limit();
        if courant > limit {
            let vlim = limit * self.constants.l0 / dt;
            let (_, culprits) = self.culprits(|i| fluid(i) && norm(p.vel[i]) > vlim);
            return Err(StepError::Courant {
                number: courant,
                limit,
                dt,
                halvings,
                culprits,
            });
        }
        Ok(courant)
    }
}

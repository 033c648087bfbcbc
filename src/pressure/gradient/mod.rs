//! Pressure gradient (eq. 5) and the correction of velocity and position
//! (eqs. 11–12). The pair term is an axis, [`GradientForm`]: a form is one
//! file plus one line there. The gradient correction matrix
//! ([`GradientCorrection`]) is a switch on any form.

mod cmps;
mod correction;
mod difference;
mod minimum;
mod symmetric;

pub use cmps::Cmps;
pub use correction::GradientCorrection;
pub use difference::Difference;
pub use minimum::{minimum_pressure, Minimum};
pub use symmetric::Symmetric;

use crate::constants::Constants;
use crate::math::{Real, Vector};
use crate::neighbours::Pairs;
use crate::particles::Kind;
use rayon::prelude::*;

/// The pair term of the gradient,
/// ⟨∇p⟩_i = d/n⁰ Σ_j f(p_i, p_j, b_i, b_j) r_ij/|r_ij|² w_ij: a form chooses
/// the base b_i of each particle and the pair term f (by default p_j − b_i).
pub trait GradientTerm: crate::choice::Choice + Copy + Send + Sync {
    /// Whether the pair term reads the neighbour's base b_j: then the bases
    /// of all particles are computed first.
    const READS_NEIGHBOUR_BASE: bool = false;
    fn base(pairs: &Pairs, kind: &[Kind], p: &[Real], i: usize) -> Real;
    /// The pair's pressure term f.
    #[inline(always)]
    fn pair(_p_i: Real, p_j: Real, b_i: Real, _b_j: Real) -> Real {
        p_j - b_i
    }
}

/// A computation generic over the form, for [`GradientForm::dispatch`].
pub trait GradientFn<R> {
    fn call<G: GradientTerm>(self) -> R;
}

crate::axis! {
    /// The pair term of the pressure gradient (`pressure.gradient`).
    #[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
    pub enum GradientForm: bare "pair term of the pressure gradient, d/n⁰ Σ f_ij r_ij/|r_ij|² w_ij" {
        #[default]
        Minimum(Minimum),
        Symmetric(Symmetric),
        Difference(Difference),
        Cmps(Cmps),
    }
    dispatch GradientFn::call
}

/// The gradient stage with its buffers (kept between steps: no allocation
/// in the time loop once the particle count has settled).
#[derive(Default)]
pub struct Gradient {
    pub form: GradientForm,
    pub correction: GradientCorrection,
    /// b_j of every particle (forms that read the neighbour's base).
    base: Vec<Real>,
    /// Particles that kept the uncorrected gradient at the last correction
    /// (GC's fallback), for the record.
    pub fallbacks: usize,
}

impl Gradient {
    pub fn new(form: GradientForm, correction: GradientCorrection) -> Self {
        Self {
            form,
            correction,
            ..Default::default()
        }
    }

    /// Pressure gradient (eq. 5) and correction (eqs. 11–12) of fluid particles:
    ///
    ///   ⟨∇p⟩_i = C_i Σ_j f_ij / |r_ij|² · r_ij w_ij,
    ///   u ← u − Δt ∇p/ρ,   r ← r − Δt² ∇p/ρ,
    ///
    /// with f_ij as the form says and C_i = d/n⁰ I, or with the correction
    /// the inverse moment matrix (see [`GradientCorrection`]). `surface`
    /// flags the free surface (GC falls back there).
    #[allow(clippy::too_many_arguments)]
    pub fn correct(
        &mut self,
        c: &Constants,
        pairs: &Pairs,
        kind: &[Kind],
        surface: &[bool],
        p: &[Real],
        dt: Real,
        pos: &mut [Vector],
        vel: &mut [Vector],
    ) {
        let form = self.form;
        form.dispatch(Correct {
            c,
            pairs,
            kind,
            surface,
            p,
            dt,
            pos,
            vel,
            gc: self.correction,
            base: &mut self.base,
            fallbacks: &mut self.fallbacks,
        })
    }
}

/// The uncorrected gradient with `form` (tests and callers without a stage).
#[allow(clippy::too_many_arguments)]
pub fn correct(
    form: GradientForm,
    c: &Constants,
    pairs: &Pairs,
    kind: &[Kind],
    p: &[Real],
    dt: Real,
    pos: &mut [Vector],
    vel: &mut [Vector],
) {
    let surface = vec![false; kind.len()];
    Gradient::new(form, GradientCorrection::default())
        .correct(c, pairs, kind, &surface, p, dt, pos, vel)
}

struct Correct<'a> {
    c: &'a Constants,
    pairs: &'a Pairs,
    kind: &'a [Kind],
    surface: &'a [bool],
    p: &'a [Real],
    dt: Real,
    pos: &'a mut [Vector],
    vel: &'a mut [Vector],
    gc: GradientCorrection,
    base: &'a mut Vec<Real>,
    fallbacks: &'a mut usize,
}

impl GradientFn<()> for Correct<'_> {
    fn call<G: GradientTerm>(self) {
        let Correct {
            c,
            pairs,
            kind,
            surface,
            p,
            dt,
            pos,
            vel,
            gc,
            base,
            fallbacks,
        } = self;
        if G::READS_NEIGHBOUR_BASE {
            base.resize(kind.len(), 0.0);
            base.par_iter_mut()
                .with_min_len(crate::par::GRAIN)
                .enumerate()
                .for_each(|(i, b)| {
                    *b = if kind[i] == Kind::Dummy {
                        0.0
                    } else {
                        G::base(pairs, kind, p, i)
                    }
                });
        }
        let bases: &[Real] = base;
        let coef = c.gradient_coef;
        let a = coef / c.rho;
        let fell_back = pos
            .par_iter_mut()
            .with_min_len(crate::par::GRAIN)
            .zip(vel.par_iter_mut())
            .enumerate()
            .map(|(i, (r, u))| {
                if kind[i] != Kind::Fluid {
                    return 0usize;
                }
                let b_i = if G::READS_NEIGHBOUR_BASE {
                    bases[i]
                } else {
                    G::base(pairs, kind, p, i)
                };
                let (mut gx, mut gy) = (0.0, 0.0);
                for k in pairs.range(i) {
                    // Pairs outside the gradient radius (w = 0) and dummy
                    // neighbours add exactly zero: selected, not branched
                    // over (which pairs count is unpredictable). r² > 0 for
                    // w = 0, so they add 0, not NaN.
                    let j = pairs.j[k] as usize;
                    let w = if kind[j] == Kind::Dummy {
                        0.0
                    } else {
                        pairs.w_grad(k)
                    };
                    let b_j = if G::READS_NEIGHBOUR_BASE {
                        bases[j]
                    } else {
                        0.0
                    };
                    let f = G::pair(p[i], p[j], b_i, b_j) * w / pairs.r2(k);
                    gx += f * pairs.d[k][0];
                    gy += f * pairs.d[k][1];
                }
                let (mut ax, mut ay) = (-a * gx, -a * gy);
                let mut fell = 0;
                if gc.enabled {
                    match gc.inverse(pairs, kind, surface[i], coef, i) {
                        Some(m) => {
                            ax = -(m[0] * gx + m[1] * gy) / c.rho;
                            ay = -(m[2] * gx + m[3] * gy) / c.rho;
                        }
                        None => fell = 1,
                    }
                }
                u[0] += dt * ax;
                u[1] += dt * ay;
                r[0] += dt * dt * ax;
                r[1] += dt * dt * ay;
                fell
            })
            .sum();
        *fallbacks = fell_back;
    }
}

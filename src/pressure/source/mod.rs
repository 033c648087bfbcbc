//! The source term of the pressure Poisson equation: the right-hand side b
//! of A p = b, over the system's −(1/ρ)∇² scaling. A source is one file
//! (its parameters are its fields) plus one line in [`SourceTerm`].

mod divergence;
mod higher_order;
mod mixed;
mod number_density;

pub use divergence::Divergence;
pub use higher_order::HigherOrder;
pub use mixed::Mixed;
pub use number_density::NumberDensity;

use crate::math::{Real, Vector};
use crate::neighbours::Pairs;
use crate::system::Unknowns;
use rayon::prelude::*;

/// What a source term reads.
pub struct SourceInput<'a> {
    /// Pairs at the predicted positions r* (with `dw_nd` when the source
    /// asks for slopes).
    pub pairs: &'a Pairs,
    pub unknowns: &'a Unknowns,
    /// Number density n* of every particle.
    pub n: &'a [Real],
    /// Velocity u* of every particle.
    pub vel: &'a [Vector],
    /// The state at the start of the step (r^k, u^k), for the sources that
    /// [`Source::needs_start_of_step`]; empty otherwise.
    pub start: StartOfStep<'a>,
    /// n⁰ of the number density.
    pub n0: Real,
    pub dt: Real,
}

/// Number density nᵏ and its rate (Dn/Dt)ᵏ at the start of the step.
#[derive(Clone, Copy, Default)]
pub struct StartOfStep<'a> {
    pub n: &'a [Real],
    pub rate: &'a [Real],
}

/// A right-hand side of the pressure system, one entry per unknown.
pub trait Source: Send + Sync {
    fn fill(&self, input: &SourceInput, b: &mut [f64]);
    /// Whether it reads nᵏ and (Dn/Dt)ᵏ (the step then refreshes the pairs
    /// at r^k, which costs one more neighbour pass).
    fn needs_start_of_step(&self) -> bool {
        false
    }
    /// Whether the compressibility term keeps the last pressure,
    /// α (p^{k+1} − p^k)/Δt², the discrete dp/dt = −(1/α) ∇·u. A rate source
    /// (velocity divergence, HS) has nothing that restores the density, so
    /// without it α p/Δt² drains the pressure every step and still water
    /// sinks; a number-density source restores the density itself.
    fn pressure_memory(&self) -> bool {
        false
    }
    /// Whether it reads ∂w/∂r on the pairs.
    fn needs_slopes(&self) -> bool {
        false
    }
    /// The weight γ of its number-density term, when it has one: in a static
    /// state the equation gives (n − n⁰)/n⁰ = αp/γ.
    fn density_weight(&self) -> Option<Real>;
}

crate::axis! {
    /// The source term of the pressure Poisson equation (`pressure.source`).
    #[derive(Clone, Copy, Debug, PartialEq)]
    pub enum SourceTerm: tagged "source term b of the pressure Poisson equation" {
        NumberDensity(NumberDensity),
        Divergence(Divergence),
        Mixed(Mixed),
        Hs(HigherOrder),
    }
    view Source
}

impl Default for SourceTerm {
    fn default() -> Self {
        Self::NumberDensity(NumberDensity::default())
    }
}

impl SourceTerm {
    /// Fill b with the chosen source.
    pub fn fill(&self, input: &SourceInput, b: &mut [f64]) {
        self.view().fill(input, b)
    }
}

/// (Dn/Dt)_i = Σ_j ∂w/∂r (r_ij · u_ij)/|r_ij|, r_ij = r_j − r_i, u_ij = u_j − u_i:
/// the exact time derivative of the number density under the particles'
/// velocities (Khayyer & Gotoh 2009, eq. 11). Needs `pairs.dw_nd`.
#[inline]
pub fn number_density_rate(pairs: &Pairs, vel: &[Vector], i: usize) -> Real {
    let ui = vel[i];
    let mut s = 0.0;
    for k in pairs.range(i) {
        let dw = pairs.dw_nd[k];
        if dw == 0.0 {
            continue;
        }
        let uj = vel[pairs.j[k] as usize];
        let d = pairs.d[k];
        let rdotu = (uj[0] - ui[0]) * d[0] + (uj[1] - ui[1]) * d[1];
        s += dw * rdotu / pairs.r2(k).sqrt();
    }
    s
}

/// ⟨∇·u⟩_i = d/n⁰ Σ_j (u_j − u_i)·r_ij / |r_ij|² w_ij (eq. 6, at the
/// number-density radius).
#[inline]
pub fn velocity_divergence(pairs: &Pairs, vel: &[Vector], n0: Real, i: usize) -> Real {
    let ui = vel[i];
    let mut div = 0.0;
    for k in pairs.range(i) {
        let w = pairs.w_nd[k];
        if w == 0.0 {
            continue;
        }
        let uj = vel[pairs.j[k] as usize];
        let d = pairs.d[k];
        div += ((uj[0] - ui[0]) * d[0] + (uj[1] - ui[1]) * d[1]) * w / pairs.r2(k);
    }
    crate::math::DIM as Real / n0 * div
}

/// Fill b per unknown from a rule on its particle.
pub(super) fn fill_each(input: &SourceInput, b: &mut [f64], rule: impl Fn(usize) -> f64 + Sync) {
    let unk = input.unknowns;
    b.par_iter_mut()
        .with_min_len(crate::par::GRAIN)
        .enumerate()
        .for_each(|(u, b)| *b = rule(unk.particle[u] as usize));
}

#[cfg(test)]
mod tests;

//! The Laplacian model of the pressure equation (`pressure.laplacian`).

use crate::choice::{Choice, ChoiceInfo};
use serde::{Deserialize, Serialize};

/// ⟨∇²p⟩_i = 2d/(λn⁰) Σ_j (p_j − p_i) w_ij (Koshizuka & Oka 1996, eq. 7).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Standard;

impl Choice for Standard {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "standard",
        summary: "2d/(λn⁰) Σ_j (p_j − p_i) w_ij: exact for quadratic fields on the ideal lattice",
        reference: "Koshizuka & Oka 1996, Nucl. Sci. Eng. 123:421",
        params: &[],
    };
}

/// ⟨∇²p⟩_i = (1/n⁰) Σ_j (p_j − p_i) (∂²w/∂r² + (d − 3)/r ∂w/∂r), the
/// higher-order Laplacian HL of Khayyer & Gotoh (2010), derived as the
/// divergence of the MPS gradient of the kernel; for w = re/r − 1 in 2-D the
/// pair weight is 3 re/r³. Not scaled by λ: on the ideal lattice its value
/// for a quadratic field is not the exact one (the unit test gives the
/// ratio), which acts on the pressure equation like a relaxation factor.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct HigherOrder;

impl Choice for HigherOrder {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "higher_order",
        summary: "(1/n⁰) Σ_j (p_j − p_i)(w'' + (d − 3) w'/r): the higher-order Laplacian HL",
        reference: "Khayyer & Gotoh 2010, Appl. Ocean Res. 32:124",
        params: &[],
    };
}

crate::axis! {
    /// The Laplacian model of the pressure equation.
    #[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
    pub enum LaplacianModel: bare "Laplacian model of the pressure Poisson equation" {
        #[default]
        Standard(Standard),
        HigherOrder(HigherOrder),
    }
}

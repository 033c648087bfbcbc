//! Section 7 of the report: the jet under the gate, a sluice gate under the
//! reservoir's head, against the contraction coefficient Cc ≈ 0.61 and the
//! discharge q = Cc a √(2g(H − Cc a)) (reference README, sluice gates).

use super::{f, Ctx, Doc};
use crate::math::{Real, STANDARD_GRAVITY};
use crate::studies::hydraulic_jump::measure::JumpSample;
use crate::studies::spread::Spread;
use std::fmt::Write as _;

/// The textbook contraction coefficient of a sharp-edged sluice gate.
pub const CC: Real = 0.61;

/// A run's jet under an opening `a` high, over the samples from 2 s on while
/// the reservoir stands above the opening: the median of y1 / a, the median
/// of q over the discharge of a gate with Cc = 0.61 under the measured head
/// H, and the samples counted.
pub fn jet(jump: &[JumpSample], a: Real) -> (Real, Real, usize) {
    let g = STANDARD_GRAVITY;
    let mut cc = Vec::new();
    let mut q = Vec::new();
    for s in jump.iter().filter(|s| s.t >= 2.0 && s.reservoir_level > a) {
        if s.y1.is_finite() {
            cc.push(s.y1 / a);
        }
        let theory = CC * a * (2.0 * g * (s.reservoir_level - CC * a)).sqrt();
        if s.discharge.is_finite() && theory > 0.0 {
            q.push(s.discharge / theory);
        }
    }
    let n = q.len();
    (median(cc), median(q), n)
}

fn median(mut v: Vec<Real>) -> Real {
    if v.is_empty() {
        return Real::NAN;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

/// Section 7: Cc and q per combination and case.
pub(super) fn sluice(ctx: &Ctx, doc: &mut Doc) {
    for r in &ctx.runs {
        let (cc, q, _) = jet(&r.jump, r.opening);
        doc.csv
            .row("jet", Some(r), "sluice_gate", Real::NAN, "cc", cc);
        doc.csv.row(
            "jet",
            Some(r),
            "sluice_gate",
            Real::NAN,
            "q_over_q_cc061",
            q,
        );
    }
    let md = &mut doc.md;
    let _ = writeln!(md, "## 7. The sluice-gate jet\n");
    let _ = writeln!(
        md,
        "The jet under the gate against a sluice gate under the reservoir's head H (measured every sample, so the \
         draining reading is quasi-steady): contraction coefficient Cc = y1/a against the textbook 0.61, and the \
         discharge measured at the gate over q = Cc a √(2g(H − Cc a)) with Cc = 0.61. Medians over the samples from \
         t = 2 s while the reservoir stands above the opening, then the spread over the members. y1 is resolved to \
         about one particle spacing (the depth of a water column is counted in layers), so Cc is only known to \
         ± l0/a at each spacing; q is an integral and is not quantised.\n"
    );
    let _ = writeln!(
        md,
        "| variant | l0 (m) | reading | h0 (m) | Cc = y1/a | q / q(Cc = 0.61) | samples |\n|---|---|---|---|---|---|---|"
    );
    for g in &ctx.groups {
        let jets: Vec<(Real, Real, usize)> = g
            .runs
            .iter()
            .map(|&k| jet(&ctx.runs[k].jump, ctx.runs[k].opening))
            .collect();
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} |",
            g.key.0,
            g.key.1 as Real / 1e6,
            if g.key.2 { "constant head" } else { "draining" },
            g.h0,
            Spread::of(jets.iter().map(|j| j.0)).cell(|v| f(v, 2)),
            Spread::of(jets.iter().map(|j| j.1)).cell(|v| f(v, 3)),
            jets.iter().map(|j| j.2).sum::<usize>()
        );
    }
    let _ = writeln!(md);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Guards the jet's arithmetic: a jet at exactly 0.61 a carrying the
    /// textbook discharge of its head scores Cc = 0.61 and q / q(0.61) = 1;
    /// samples before 2 s or with the reservoir below the opening do not count.
    #[test]
    fn a_textbook_jet_scores_cc_061_and_unit_discharge() {
        let a = 1.0;
        let sample = |t: Real, h: Real, y1: Real, q: Real| JumpSample {
            t,
            x1: 20.0,
            x1_lopez: 80.0,
            y1,
            v1: q / y1,
            fr1: 5.0,
            y2: 4.0,
            plateau_from: 30.0,
            plateau_to: 52.0,
            y2_belanger: 4.0,
            x1_to_weir: 35.0,
            parked: false,
            reservoir_level: h,
            discharge: q,
        };
        let textbook = |h: Real| CC * a * (2.0 * STANDARD_GRAVITY * (h - CC * a)).sqrt();
        let mut jump: Vec<JumpSample> = (4..40)
            .map(|k| {
                let h = 10.0 - 0.2 * k as Real;
                sample(0.5 * k as Real, h, CC * a, textbook(h))
            })
            .collect();
        jump.push(sample(1.0, 10.0, 0.3, 1.0));
        jump.push(sample(25.0, 0.5, 0.1, 0.1));
        let (cc, q, n) = jet(&jump, a);
        approx::assert_relative_eq!(cc, CC, max_relative = 1e-12);
        approx::assert_relative_eq!(q, 1.0, max_relative = 1e-12);
        assert_eq!(n, 36);
    }
}

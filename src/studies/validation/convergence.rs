//! Error against particle spacing, the observed order, and the dam-break
//! front's self-convergence.

use super::dam_break::DamBreak;
use super::hydrostatic::{Hydrostatic, LATTICES};
use super::section::{pct, Ctx, Depth};
use crate::math::Real;
use crate::studies::spread::Spread;
use crate::studies::StudyError;
use std::fmt::Write as _;

/// RMS of a(T) − b(T) over T ≤ t_max, at the samples of `a` (b interpolated).
fn curve_distance(a: &[(Real, Real)], b: &[(Real, Real)], t_max: Real) -> Real {
    let d: Vec<Real> = a
        .iter()
        .filter(|p| p.0 <= t_max)
        .filter_map(|p| {
            let k = b.iter().position(|q| q.0 >= p.0)?;
            let z = if k == 0 {
                b[0].1
            } else {
                let (q0, q1) = (b[k - 1], b[k]);
                q0.1 + (q1.1 - q0.1) * (p.0 - q0.0) / (q1.0 - q0.0)
            };
            Some(p.1 - z)
        })
        .collect();
    (d.iter().map(|v| v * v).sum::<Real>() / d.len().max(1) as Real).sqrt()
}

/// The order p with d1/d2 = (h1^p − h^p)/(h2^p − h^p) for two coarser
/// spacings' distances to the finest spacing h (bisection on p in (0.05, 6)).
fn self_order(d: &[(Real, Real)], h: Real) -> Real {
    let ((h1, d1), (h2, d2)) = (d[0], d[1]);
    if !(d1 > 0.0 && d2 > 0.0) {
        return Real::NAN;
    }
    let target = d1 / d2;
    let ratio = |p: Real| (h1.powf(p) - h.powf(p)) / (h2.powf(p) - h.powf(p));
    let (mut lo, mut hi) = (0.05, 6.0);
    if target < ratio(lo) || target > ratio(hi) {
        return Real::NAN;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if ratio(mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

fn fmt_order(p: Real) -> String {
    if p.is_finite() {
        format!("{p:.2}")
    } else {
        "–".into()
    }
}

fn order(h: &[(Real, Real)]) -> Real {
    // Least-squares slope of log(error) against log(l0).
    let pts: Vec<(Real, Real)> = h
        .iter()
        .filter(|(l, e)| *l > 0.0 && *e > 0.0 && e.is_finite())
        .map(|(l, e)| (l.ln(), e.ln()))
        .collect();
    if pts.len() < 2 {
        return Real::NAN;
    }
    let n = pts.len() as Real;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<Real>() / n,
        pts.iter().map(|p| p.1).sum::<Real>() / n,
    );
    let sxy: Real = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: Real = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}

/// One spacing of a convergence row: the mean error of the members that
/// completed, and how many did.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Point {
    l0: Real,
    error: Real,
    completed: usize,
    members: usize,
}

impl Point {
    /// Group (l0, error, diverged) runs by spacing, in the order the
    /// spacings first appear.
    fn by_spacing(runs: &[(Real, Real, bool)]) -> Vec<Point> {
        let mut l0s: Vec<Real> = Vec::new();
        for r in runs {
            if !l0s.contains(&r.0) {
                l0s.push(r.0);
            }
        }
        l0s.into_iter()
            .map(|l0| {
                let at: Vec<&(Real, Real, bool)> = runs.iter().filter(|r| r.0 == l0).collect();
                let ok: Vec<Real> = at.iter().filter(|r| !r.2).map(|r| r.1).collect();
                Point {
                    l0,
                    error: Spread::of(ok.iter().copied()).mean,
                    completed: ok.len(),
                    members: at.len(),
                }
            })
            .collect()
    }
}

/// Section 4 of the report: the convergence table over the resolutions run.
pub(super) fn section(
    ctx: &Ctx,
    md: &mut String,
    _log: &mut dyn FnMut(&str),
    hydro: &[(String, Hydrostatic)],
    dams: &[(String, DamBreak)],
) -> Result<(), StudyError> {
    let (depth, vs) = (ctx.depth, ctx.vs);
    if depth == Depth::Quick {
        let _ = writeln!(
            md,
            "Run `mpslab validate` (without `--quick`) for the three-resolution study.\n"
        );
    } else {
        let _ = writeln!(
            md,
            "Error against particle spacing, and the observed order p of error ∝ l0^p (least-squares fit over the \
             resolutions where any member completed; each error is the mean over the members that completed, a \
             diverged member has no error and is counted). Against the experiment the \
             dam-break error levels off near 3 %: that is the experiment's own scatter and the front definition, not \
             discretisation error, so the table also gives the self-convergence of the front curve: the RMS of \
             Z(T) − Z_finest(T) for T ≤ 3 at the two coarser spacings, and the order p that fits \
             d(l0) = C (l0^p − l0_finest^p) (each member against the same member at the finest spacing, \
             averaged over the members complete at both).\n"
        );
        let _ = writeln!(
            md,
            "| case | variant | l0 → error | observed order |\n|---|---|---|---|"
        );
        // One row: each spacing's error (the mean over the members that
        // completed, with how many diverged) and the order fitted over the
        // spacings where any completed.
        let row = |md: &mut String, case: &str, variant: &str, pts: &[Point], digits: usize| {
            let fit: Vec<(Real, Real)> = pts
                .iter()
                .filter(|p| p.completed > 0)
                .map(|p| (p.l0, p.error))
                .collect();
            let cells: Vec<String> = pts
                .iter()
                .map(|p| {
                    let l = p.l0;
                    if p.completed == 0 {
                        format!("{l:.digits$}: diverged")
                    } else if p.completed < p.members {
                        format!(
                            "{l:.digits$}: {} ({} of {} diverged)",
                            pct(p.error),
                            p.members - p.completed,
                            p.members
                        )
                    } else {
                        format!("{l:.digits$}: {}", pct(p.error))
                    }
                })
                .collect();
            let _ = writeln!(
                md,
                "| {case} | {variant} | {} | {} |",
                cells.join(", "),
                fmt_order(order(&fit))
            );
        };
        for (_, name) in vs.iter() {
            for lattice in LATTICES {
                let runs: Vec<(Real, Real, bool)> = hydro
                    .iter()
                    .filter(|(n, h)| n == &name.name && h.lattice == lattice)
                    .map(|(_, h)| (h.run.l0, h.profile_l2, h.run.diverged.is_some()))
                    .collect();
                let case = format!("hydrostatic, {} (L2 of p)", lattice.name());
                row(md, &case, &name.name, &Point::by_spacing(&runs), 4);
            }
        }
        for scene in ["dam_break", "dam_break_martin_moyce"] {
            for (_, name) in vs.iter() {
                let ds: Vec<&DamBreak> = dams
                    .iter()
                    .filter(|(n, d)| n == &name.name && d.scene == scene)
                    .map(|(_, d)| d)
                    .collect();
                let runs: Vec<(Real, Real, bool)> = ds
                    .iter()
                    .map(|d| {
                        (
                            d.run.l0,
                            d.vs_martin_moyce.rms_shifted,
                            d.run.diverged.is_some(),
                        )
                    })
                    .collect();
                let pts = Point::by_spacing(&runs);
                let case = format!("{scene} (front vs M&M, shifted RMS)");
                row(md, &case, &name.name, &pts, 5);
                // Self-convergence: each member's front against the same
                // member's at the finest spacing, averaged over the members
                // complete at both.
                if let Some((finest, coarser)) = pts.split_last() {
                    let at = |l0: Real| -> Vec<&DamBreak> {
                        ds.iter().copied().filter(|d| d.run.l0 == l0).collect()
                    };
                    let fine = at(finest.l0);
                    let d: Vec<(Real, Real)> = coarser
                        .iter()
                        .map(|c| {
                            let dist =
                                Spread::of(at(c.l0).iter().zip(&fine).filter_map(|(a, b)| {
                                    (a.run.diverged.is_none() && b.run.diverged.is_none())
                                        .then(|| curve_distance(&a.front, &b.front, 3.0))
                                }));
                            (c.l0, dist.mean)
                        })
                        .collect();
                    if d.len() >= 2 && d.iter().all(|p| p.1.is_finite()) {
                        let p = self_order(&d, finest.l0);
                        let cells: Vec<String> =
                            d.iter().map(|(l, e)| format!("{l:.5}: {e:.3}")).collect();
                        let _ = writeln!(
                            md,
                            "| {scene} (front, RMS of Z − Z at l0 = {:.5}) | {} | {} | {} |",
                            finest.l0,
                            name.name,
                            cells.join(", "),
                            if p.is_finite() {
                                format!("{p:.2}")
                            } else {
                                "not asymptotic¹".into()
                            }
                        );
                    }
                }
            }
        }
        let _ = writeln!(
            md,
            "\n¹ The distance to the finest front shrinks more slowly from the coarsest to the middle spacing than \
             any order p > 0 allows: the three spacings are not yet in the asymptotic range for the front. A dash: \
             fewer than two completed resolutions.\n"
        );
    }

    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_average_the_completed_members_of_each_spacing() {
        let runs = [
            (0.02, 0.10, false),
            (0.02, 0.30, false),
            (0.01, 0.05, false),
            (0.01, Real::NAN, true),
            (0.005, Real::NAN, true),
        ];
        let p = Point::by_spacing(&runs);
        assert_eq!(p.len(), 3);
        assert_eq!((p[0].l0, p[0].completed, p[0].members), (0.02, 2, 2));
        approx::assert_relative_eq!(p[0].error, 0.2, epsilon = 1e-12);
        assert_eq!((p[1].error, p[1].completed, p[1].members), (0.05, 1, 2));
        assert_eq!((p[2].completed, p[2].members), (0, 1));
        assert!(p[2].error.is_nan());
    }
}

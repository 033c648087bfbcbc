//! Section 3 of the report: accuracy per combination and case, and pooled
//! per combination, each as the spread over the ensemble's members.

use super::{f, Combination, Ctx, Doc, Group};
use crate::math::Real;
use crate::studies::hydraulic_jump::accuracy::{self, Comparison, RunData};
use crate::studies::hydraulic_jump::reference::{Source, PUBLISHED_RMS};
use crate::studies::spread::Spread;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// The reading of a combination (draining or constant head), in a cell.
fn reading(constant_head: bool) -> &'static str {
    if constant_head {
        "constant head"
    } else {
        "draining"
    }
}

/// Section 3: every combination and case against each source.
pub(super) fn accuracy(ctx: &Ctx, doc: &mut Doc) {
    let (md, csv) = (&mut doc.md, &mut doc.csv);
    let _ = writeln!(md, "## 3. Accuracy\n");
    let _ = writeln!(
        md,
        "RMS over the tabulated times, each read as the mean over ±{} s around it (points used / tabulated, over \
         all members, in brackets; a missing value means no jump was measured then). Δx1 in m, Δy2 relative to the \
         reference's y2. y2/y2*: median ratio of the depth after the jump to the Bélanger depth of the measured jet \
         (y2* from the discharge at the gate), over the samples from t = 2 s with a jump not parked at the weir, the \
         jet resolved by at least 1.5 l0 and the reservoir above the opening (count in brackets). Closest to the \
         weir: the smallest toe-to-weir distance at the tabulated times, *parked* when the toe is closer to the \
         weir than its roller length. {} A run that diverged is compared only up to its end; its row says so.\n",
        accuracy::WINDOW,
        if ctx.members > 1 {
            "Every figure is the ensemble's mean ± standard deviation [min–max] over its members."
        } else {
            ""
        }
    );
    let _ = writeln!(
        md,
        "| variant | l0 | reading | h0 | members | Δx1 vs exp | Δy2 vs exp | Δx1 vs SPH | Δy2 vs SPH | Δx1 vs seed | Δy2 vs seed | y2/y2* | closest to the weir (m) | status |"
    );
    let _ = writeln!(
        md,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for g in &ctx.groups {
        let members: Vec<&RunData> = g.runs.iter().map(|&k| &ctx.runs[k]).collect();
        let cmps: Vec<&[Comparison; 3]> = g.runs.iter().map(|&k| &ctx.comparisons[k]).collect();
        let mut cells = Vec::new();
        for (s, src) in Source::ALL.iter().enumerate() {
            let x = Spread::of(cmps.iter().map(|c| c[s].rms_dx1().0));
            let y = Spread::of(cmps.iter().map(|c| c[s].rms_rel_dy2().0));
            let used_x: usize = cmps.iter().map(|c| c[s].rms_dx1().1).sum();
            let used_y: usize = cmps.iter().map(|c| c[s].rms_rel_dy2().1).sum();
            let n: usize = cmps.iter().map(|c| c[s].points.len()).sum();
            cells.push(format!("{} ({used_x}/{n})", x.cell(|v| f(v, 1))));
            cells.push(format!("{} ({used_y}/{n})", y.cell_percent()));
            for (r, c) in members.iter().zip(&cmps) {
                point_rows(csv, r, src.short(), &c[s]);
            }
        }
        let ratios: Vec<(Real, usize)> = members
            .iter()
            .map(|r| accuracy::belanger_ratio(r))
            .collect();
        for (r, (eb, _)) in members.iter().zip(&ratios) {
            csv.row(
                "median",
                Some(r),
                "belanger",
                Real::NAN,
                "y2_over_y2star",
                *eb,
            );
        }
        let b = Spread::of(ratios.iter().map(|r| r.0));
        let nb: usize = ratios.iter().map(|r| r.1).sum();
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} ({nb}) | {} | {} |",
            g.key.0,
            g.key.1 as Real / 1e6,
            reading(g.key.2),
            g.h0,
            g.runs.len(),
            cells.join(" | "),
            b.cell(|v| f(v, 2)),
            closest_to_weir(&members),
            g.status(&ctx.runs)
        );
    }
}

/// The tidy rows of one run against one source: its RMS errors and every point.
fn point_rows(csv: &mut super::Csv, r: &RunData, source: &str, c: &Comparison) {
    csv.row("rms", Some(r), source, Real::NAN, "dx1_m", c.rms_dx1().0);
    csv.row(
        "rms",
        Some(r),
        source,
        Real::NAN,
        "rel_dy2",
        c.rms_rel_dy2().0,
    );
    for p in &c.points {
        let t = p.reference.t;
        csv.row("point", Some(r), source, t, "x1_sim_lopez_frame_m", p.x1);
        csv.row("point", Some(r), source, t, "x1_ref_m", p.reference.x1);
        csv.row("point", Some(r), source, t, "y2_sim_m", p.y2);
        csv.row("point", Some(r), source, t, "y2_ref_m", p.reference.y2);
    }
}

/// The smallest toe-to-weir distance at the experiment's tabulated times
/// over the members, and whether the toe was parked there.
fn closest_to_weir(members: &[&RunData]) -> String {
    let mut best: Option<(Real, bool)> = None;
    for r in members {
        for p in
            crate::studies::hydraulic_jump::reference::points(Source::LopezExperiment, Some(r.h0))
        {
            let d = accuracy::window_mean(&r.jump, p.t, |s| s.x1_to_weir);
            let parked = accuracy::window_mean(&r.jump, p.t, |s| {
                if s.x1.is_finite() {
                    s.parked as u8 as Real
                } else {
                    Real::NAN
                }
            }) > 0.5;
            if d.is_finite() && best.is_none_or(|b| d < b.0) {
                best = Some((d, parked));
            }
        }
    }
    match best {
        None => "–".into(),
        Some((d, true)) => format!("{d:.1}, *parked*"),
        Some((d, false)) => format!("{d:.1}"),
    }
}

/// The combinations, each with the spread of its members' pooled errors
/// against the experiment and total wall times.
pub(super) fn combinations(ctx: &Ctx) -> Vec<Combination> {
    let mut by_key: BTreeMap<(String, u64, bool), Vec<&Group>> = BTreeMap::new();
    for g in &ctx.groups {
        by_key.entry(g.key.clone()).or_default().push(g);
    }
    by_key
        .into_iter()
        .map(|((v, l0u, ch), gs)| {
            let members = gs.iter().map(|g| g.runs.len()).max().unwrap_or(0);
            // Member m over every case: its pooled errors and its total time.
            let per_member: Vec<((Real, Real), Real)> = (0..members)
                .map(|m| {
                    let idx: Vec<usize> =
                        gs.iter().filter_map(|g| g.runs.get(m).copied()).collect();
                    let cmps: Vec<&Comparison> =
                        idx.iter().map(|&k| &ctx.comparisons[k][0]).collect();
                    let (rx, ry) = accuracy::pooled(&cmps);
                    let wall = idx.iter().map(|&k| ctx.runs[k].record.wall_seconds).sum();
                    ((rx.0, ry.0), wall)
                })
                .collect();
            let mut made = gs.iter().flat_map(|g| &g.runs).map(|&k| {
                let r = &ctx.runs[k].record;
                (r.threads, r.side_by_side)
            });
            let first = made.next();
            let made = first.filter(|f| made.all(|m| m == *f));
            Combination {
                made,
                variant: v,
                l0: l0u as Real / 1e6,
                constant_head: ch,
                cases: gs.iter().map(|g| g.h0).collect(),
                diverged: gs
                    .iter()
                    .filter(|g| {
                        g.runs
                            .iter()
                            .any(|&k| ctx.runs[k].record.diverged.is_some())
                    })
                    .map(|g| g.h0)
                    .collect(),
                members,
                wall_seconds: Spread::of(per_member.iter().map(|p| p.1)),
                rms_x1: Spread::of(per_member.iter().map(|p| p.0 .0)),
                rms_y2: Spread::of(per_member.iter().map(|p| p.0 .1)),
                dominated_by: Vec::new(),
            }
        })
        .collect()
}

/// Section 3, pooled: every combination over its cases, with the published codes.
pub(super) fn overall(ctx: &Ctx, doc: &mut Doc) -> Vec<Combination> {
    let combos = combinations(ctx);
    let (md, csv) = (&mut doc.md, &mut doc.csv);
    let _ = writeln!(md, "\nOverall (all cases pooled) against López's experiment, with the published codes as reference rows:\n");
    let _ = writeln!(md, "| combination | cases | members | RMS Δx1 (m) | RMS Δy2 | total wall time (s) |\n|---|---|---|---|---|---|");
    for c in combos.iter() {
        let partial = if c.diverged.is_empty() {
            ""
        } else {
            " (partial)"
        };
        let _ = writeln!(
            md,
            "| {} | {:?}{} | {} | {}{partial} | {}{partial} | {} |",
            c.label(),
            c.cases,
            if c.diverged.is_empty() {
                String::new()
            } else {
                format!(", **diverged** at h0 = {:?}", c.diverged)
            },
            c.members,
            c.rms_x1.cell(|v| f(v, 1)),
            c.rms_y2.cell_percent(),
            c.wall_seconds.cell(|v| f(v, 0)),
        );
        let rd = RunData {
            variant: c.variant.clone(),
            l0: c.l0,
            constant_head: c.constant_head,
            h0: Real::NAN,
            member: None,
            ..ctx.runs[0].clone()
        };
        for (q, s) in [
            ("rms_dx1_m", c.rms_x1),
            ("rms_rel_dy2", c.rms_y2),
            ("wall_seconds_total", c.wall_seconds),
        ] {
            for (stat, v) in [
                ("mean", s.mean),
                ("sd", s.sd),
                ("min", s.min),
                ("max", s.max),
            ] {
                csv.row(
                    "overall",
                    Some(&rd),
                    "exp",
                    Real::NAN,
                    &format!("{q}_{stat}"),
                    v,
                );
            }
        }
    }
    for (name, x, y) in PUBLISHED_RMS {
        let _ = writeln!(
            md,
            "| *{name} (published)* | 10, 18, 32 | – | {x:.1} | {:.1} % | – |",
            100.0 * y
        );
    }
    combos
}

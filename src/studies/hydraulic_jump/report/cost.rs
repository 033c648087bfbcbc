//! Section 4 of the report: what accuracy costs in time, and the Pareto
//! front, which counts a difference only where it exceeds the ensemble's spread.

use super::{f, Combination, Ctx, Doc};
use crate::math::Real;
use crate::report::plot::{self, Line, Markers, Shape};
use crate::report::ReportError;
use crate::studies::spread::Spread;
use plotters::style::RGBColor;
use std::fmt::Write as _;

/// Section 4: wall time and stage times, per combination and case (the
/// members' mean), every run's in results.csv.
pub(super) fn cost(ctx: &Ctx, doc: &mut Doc) {
    let runs = &ctx.runs;
    let (md, csv) = (&mut doc.md, &mut doc.csv);
    let _ = writeln!(md, "\n## 4. What accuracy costs in time\n");
    let _ = writeln!(
        md,
        "Per combination and case, the mean over its members (wall time: mean ± standard deviation when there are \
         several). Stage columns are wall seconds over the whole run. Peak RSS is the largest member's resident \
         high-water mark, reset at the start of each run; runs recorded before that reset existed (mpslab revisions \
         before this report's newest) carry the peak of their whole sweep process so far, so theirs is an upper bound.\n"
    );
    let _ = writeln!(
        md,
        "| run | wall (s) | s per simulated s | steps | particles | pressure it. mean / max | Dirichlet rows mean | \
         neighbours | free surface | viscosity | assembly | linear solve | correction | peak RSS (MiB) |"
    );
    let _ = writeln!(
        md,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for g in &ctx.groups {
        let recs: Vec<&crate::run::record::RunRecord> =
            g.runs.iter().map(|&k| &runs[k].record).collect();
        let mean = |f: &dyn Fn(&crate::run::record::RunRecord) -> Real| {
            recs.iter().map(|r| f(r)).sum::<Real>() / recs.len() as Real
        };
        let st = |n: &'static str| {
            move |r: &crate::run::record::RunRecord| {
                r.stages.get(n).map(|t| t.seconds).unwrap_or(0.0)
            }
        };
        let p = recs[0].initial_particles;
        let name = runs[g.runs[0]]
            .dir
            .file_name()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_default();
        let name = match runs[g.runs[0]].member {
            Some(m) => name.trim_end_matches(&format!("__e{m}")).to_string(),
            None => name,
        };
        let _ = writeln!(
            md,
            "| {} | {} | {:.2} | {:.0} | {} | {:.1} / {:.0} | {:.0} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.0} |",
            name,
            Spread::of(recs.iter().map(|r| r.wall_seconds)).cell(|v| f(v, 1)),
            mean(&|r| r.seconds_per_simulated_second),
            mean(&|r| r.steps as Real),
            p.fluid + p.wall + p.dummy,
            mean(&|r| r.pressure_solver.iterations.mean),
            recs.iter().map(|r| r.pressure_solver.iterations.max).fold(0.0, Real::max),
            mean(&|r| r.pressure_solver.dirichlet_rows.mean),
            mean(&st("neighbour_search")) + mean(&st("weights")),
            mean(&st("free_surface")),
            mean(&st("viscosity")),
            mean(&st("pressure_assembly")),
            mean(&st("linear_solve")),
            mean(&st("correction")),
            recs.iter().map(|r| r.peak_rss_mib).fold(0.0, Real::max)
        );
        for &k in &g.runs {
            let (r, rec) = (&runs[k], &runs[k].record);
            let ps = &rec.pressure_solver;
            let p = rec.initial_particles;
            for (q, v) in [
                ("wall_seconds", rec.wall_seconds),
                (
                    "seconds_per_simulated_second",
                    rec.seconds_per_simulated_second,
                ),
                ("steps", rec.steps as Real),
                ("particles", (p.fluid + p.wall + p.dummy) as Real),
                ("pressure_iterations_mean", ps.iterations.mean),
                ("pressure_iterations_max", ps.iterations.max),
                ("peak_rss_mib", rec.peak_rss_mib),
            ] {
                csv.row("cost", Some(r), "", Real::NAN, q, v);
            }
            for (name, t) in &rec.stages.stages {
                csv.row(
                    "cost",
                    Some(r),
                    "",
                    Real::NAN,
                    &format!("stage_seconds_{name}"),
                    t.seconds,
                );
            }
        }
    }
}

/// `a` is clearly better than `b` in at least one of time, x1 error and y2
/// error, and clearly worse in none: every difference counted exceeds the
/// members' spread. Wall times count only between combinations whose runs
/// were all made the same way (threads, runs side by side): a run on one
/// thread beside another is slower than the same run alone on two.
fn dominates(a: &Combination, b: &Combination) -> bool {
    let alike = a.made.is_some() && a.made == b.made;
    let mut pairs = vec![(&a.rms_x1, &b.rms_x1), (&a.rms_y2, &b.rms_y2)];
    if alike {
        pairs.push((&a.wall_seconds, &b.wall_seconds));
    }
    pairs.iter().any(|(x, y)| x.clearly_below(y)) && !pairs.iter().any(|(x, y)| y.clearly_below(x))
}

/// Section 4, the front: which combinations no other beats, beyond the spread,
/// in time and both errors.
pub(super) fn pareto(
    ctx: &Ctx,
    doc: &mut Doc,
    combos: &mut [Combination],
) -> Result<(), ReportError> {
    // Ranked: every case ran to the end and every tabulated point was measured.
    let full: Vec<usize> = (0..combos.len())
        .filter(|&i| {
            combos[i].cases.len() == ctx.cases.len()
                && combos[i].diverged.is_empty()
                && combos[i].rms_x1.mean.is_finite()
        })
        .collect();
    for &i in full.iter() {
        for &j in full.iter() {
            if i != j && dominates(&combos[j], &combos[i]) {
                let l = combos[j].label();
                combos[i].dominated_by.push(l);
            }
        }
    }
    front_figures(ctx, doc, combos, &full)?;
    let md = &mut doc.md;
    // Say so wherever some pair's times are not compared: the runs were
    // made in several ways, or one combination's runs in more than one.
    let mut ways: Vec<Option<(usize, usize)>> = full.iter().map(|&i| combos[i].made).collect();
    ways.sort();
    ways.dedup();
    let alike = if full.len() > 1 && (ways.len() > 1 || ways.contains(&None)) {
        " Wall times are compared only between combinations whose runs were all made the same way (threads, \
         runs side by side), since a run on one thread beside another is slower than the same run alone; \
         between the others only the errors count."
    } else {
        ""
    };
    let _ = writeln!(
        md,
        "\n\nA combination is dominated when another is clearly better in at least one of wall time, x1 error and y2 \
         error and clearly worse in none, *clearly* meaning that the means differ by more than the two standard \
         deviations together ({}).{alike}\n",
        if ctx.members > 1 {
            "over the ensembles' members; a combination of one run has no known spread, so it is never called \
             clearly better or worse than another"
        } else {
            "with one run per combination no spread is known, so no combination is called clearly better than another"
        }
    );
    for &i in full.iter() {
        let c = &combos[i];
        let better: Vec<String> = full
            .iter()
            .filter(|&&j| j != i)
            .filter_map(|&j| {
                let o = &combos[j];
                let x = c.rms_x1.clearly_below(&o.rms_x1);
                let y = c.rms_y2.clearly_below(&o.rms_y2);
                match (x, y) {
                    (true, true) => Some(format!("{} (x1, y2)", o.label())),
                    (true, false) => Some(format!("{} (x1)", o.label())),
                    (false, true) => Some(format!("{} (y2)", o.label())),
                    _ => None,
                }
            })
            .collect();
        let better = if better.is_empty() {
            String::new()
        } else {
            format!(
                " More accurate, beyond the spread, than {}.",
                better.join(", ")
            )
        };
        if c.dominated_by.is_empty() {
            let _ = writeln!(
                md,
                "- **{}**: on the front ({} s, Δx1 {} m, Δy2 {}).{better}",
                c.label(),
                c.wall_seconds.cell(|v| f(v, 0)),
                c.rms_x1.cell(|v| f(v, 1)),
                c.rms_y2.cell_percent()
            );
        } else {
            let _ = writeln!(
                md,
                "- {}: dominated by {}.{better}",
                c.label(),
                c.dominated_by.join(", ")
            );
        }
    }
    for i in (0..combos.len()).filter(|i| !full.contains(i)) {
        let c = &combos[i];
        let why = if !c.diverged.is_empty() {
            format!("diverged at h0 = {:?}", c.diverged)
        } else {
            "missing cases or no measured jump".to_string()
        };
        let _ = writeln!(md, "- {}: not ranked ({why}).", c.label());
    }
    Ok(())
}

/// Error against wall time, one figure per error, the front drawn through.
fn front_figures(
    ctx: &Ctx,
    doc: &mut Doc,
    combos: &[Combination],
    full: &[usize],
) -> Result<(), ReportError> {
    let (md, files) = (&mut doc.md, &mut doc.files);
    let _ = writeln!(md);
    for (q, name) in [
        ("x1", "RMS Δx1 vs experiment (m)"),
        ("y2", "RMS relative Δy2 vs experiment"),
    ] {
        let error = |c: &Combination| {
            if q == "x1" {
                c.rms_x1.mean
            } else {
                c.rms_y2.mean
            }
        };
        let mut lines = Vec::new();
        let markers: Vec<Markers> = full
            .iter()
            .map(|&i| {
                let c = &combos[i];
                let front = c.dominated_by.is_empty();
                Markers {
                    label: format!("{}{}", c.label(), if front { " (front)" } else { "" }),
                    points: vec![(c.wall_seconds.mean, error(c))],
                    colour: ctx.colour(&c.variant),
                    shape: if front { Shape::Square } else { Shape::Circle },
                }
            })
            .collect();
        // The members' range of each ranked combination, as a vertical bar.
        for &i in full {
            let c = &combos[i];
            let s = if q == "x1" { c.rms_x1 } else { c.rms_y2 };
            if s.n > 1 {
                lines.push(Line {
                    label: String::new(),
                    points: vec![(c.wall_seconds.mean, s.min), (c.wall_seconds.mean, s.max)],
                    colour: ctx.colour(&c.variant),
                    markers: false,
                });
            }
        }
        let mut front: Vec<(f64, f64)> = full
            .iter()
            .filter(|&&i| combos[i].dominated_by.is_empty())
            .map(|&i| (combos[i].wall_seconds.mean, error(&combos[i])))
            .collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        if front.len() > 1 {
            lines.push(Line {
                label: "non-dominated (time, x1 error, y2 error)".into(),
                points: front,
                colour: RGBColor(0, 0, 0),
                markers: false,
            });
        }
        let file = format!("cost_accuracy_{q}.svg");
        plot::chart(
            &ctx.out.join(&file),
            &format!("{name} against total wall time of the cases"),
            "wall time, all cases (s)",
            name,
            &lines,
            &markers,
        )?;
        files.push(file.clone());
        let _ = write!(md, "![cost against {q} error]({file}) ");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn combination(wall: [Real; 3], x1: [Real; 3], made: Option<(usize, usize)>) -> Combination {
        Combination {
            variant: "v".into(),
            l0: 0.2,
            constant_head: false,
            cases: vec![10.0],
            diverged: Vec::new(),
            members: 3,
            wall_seconds: Spread::of(wall),
            made,
            rms_x1: Spread::of(x1),
            rms_y2: Spread::of([0.5, 0.51, 0.49]),
            dominated_by: Vec::new(),
        }
    }

    /// Faster beyond the spread at equal errors dominates only when both
    /// combinations' runs were made the same way; a clearly smaller error
    /// counts whatever the runs' threads.
    #[test]
    fn wall_times_compare_only_between_runs_made_alike() {
        let x1 = [18.0, 18.5, 17.5];
        let alone = Some((2, 1));
        let fast = combination([100.0, 102.0, 98.0], x1, alone);
        let slow = combination([200.0, 204.0, 196.0], x1, alone);
        assert!(dominates(&fast, &slow) && !dominates(&slow, &fast));
        let beside = combination([200.0, 204.0, 196.0], x1, Some((1, 2)));
        assert!(!dominates(&fast, &beside) && !dominates(&beside, &fast));
        let mixed = combination([200.0, 204.0, 196.0], x1, None);
        assert!(!dominates(&fast, &mixed));
        let accurate = combination([200.0, 204.0, 196.0], [10.0, 10.5, 9.5], Some((1, 2)));
        assert!(dominates(&accurate, &fast) && !dominates(&fast, &accurate));
    }
}

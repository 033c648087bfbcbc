//! The hard cases that must stay stable: the 32 m jet, the long dam break,
//! the long still-water run and the drop.

use super::case::{build, stability_run, RunInfo};
use super::section::{ensemble_status, progress, run_ensembles, status, Ctx};
use crate::config::VariantConfig;
use crate::scene::Scene;
use crate::studies::spread::{member_overrides, members, PERTURBATION};
use crate::studies::StudyError;
use std::fmt::Write as _;

/// Section 5 of the report: every variant on every hard case.
pub(super) fn section(
    ctx: &Ctx,
    md: &mut String,
    log: &mut dyn FnMut(&str),
) -> Result<(), StudyError> {
    let (out, vs) = (ctx.out, ctx.vs);
    let built = built_cases()?;
    // The redo rule as the cases' scenes set it (their defaults, today).
    let rule = crate::time_step::Courant::default();
    let at_default = built.iter().all(|(_, _, _, s)| match &s.config.time_step {
        crate::time_step::TimeStepConfig::Courant(c) => {
            (c.retry_above, c.retries) == (rule.retry_above, rule.retries)
        }
        crate::time_step::TimeStepConfig::Fixed(_) => true,
    });
    let _ = writeln!(
        md,
        "Each variant on the cases that must stay stable. Stable means: the run completes (no NaN, Courant number \
         below its hard limit, no particle leaving the domain, solver converged at every step), no fluid particle inside \
         a wall at the end (count of centres behind a wall face, and the deepest, in l0: the first wall layer's centres \
         sit 0.5 l0 behind the face, so a depth below 0.5 is a particle pressed into the wall's surface layer rather \
         than through it), the fluid count conserved apart from what `outflow` and open edges remove, and few pairs closer than 0.5 l0 (largest count seen at any \
         sample shown). A step that ends with its fastest particle above {} times the Courant number its Δt was chosen for \
         (an impact's velocity jump comes within one step) is redone from its start at half the Δt, at most {} times \
         (`time_step.retry_above`, `time_step.retries`{}); the redone steps are counted. The long dam break's tank is open \
         above its 0.6 m walls, as the experiment's is (`open_edges` on the box's left, right and top edges, 0.04 m \
         outside the side walls and 1.2 m above the floor): spray thrown over a wall or above the box is removed and \
         counted (column \"removed\"), where until 97ca3b8 one such particle ended the run, which is how most of this case's failures in earlier \
         revisions ended. A count of a few particles is spray; many would be an ejection the \
         scheme caused.\n",
        rule.retry_above,
        rule.retries,
        if at_default {
            ", at their defaults in every case here"
        } else {
            "; the defaults, which some case's scene changes"
        }
    );
    let seeds = members(ctx.ensemble);
    let _ = writeln!(
        md,
        "Every case is an ensemble of {} member(s), their fluid positions moved by up to {PERTURBATION:e} l0 by a \
         generator seeded with the member number: a case is stable for a variant when every member is. Counts are the \
         worst member's (fewest fluid particles at the end, most removed, most close pairs, most behind a wall face), \
         steps the members' mean.\n",
        seeds.len()
    );
    let _ = writeln!(md, "{HEADER}");
    let all: Vec<(usize, usize)> = (0..built.len())
        .flat_map(|c| (0..vs.len()).map(move |v| (c, v)))
        .collect();
    let (ensembles, _) = run_ensembles(
        ctx,
        "hard case",
        all,
        log,
        // In table order.
        |_| 0.0,
        |&(c, v), member| {
            let (_, scene, sets, _) = &built[c];
            let mut all = sets.clone();
            all.extend(member_overrides(member));
            stability_run(&build(scene, &all)?, &vs[v].1)
        },
        |&(c, v), member, r| format!("{} {} {}", built[c].1, vs[v].1.name, progress(member, r)),
    )?;
    let mut scsv = String::from(CSV_HEADER);
    for e in &ensembles {
        let (label, scene, _, _) = &built[e.case.0];
        let _ = writeln!(md, "{}", row(label, &e.results()));
        for (member, r) in &e.runs {
            let _ = writeln!(scsv, "{}", csv_row(scene, *member, r));
        }
    }
    std::fs::write(out.join("stability.csv"), scsv).map_err(|e| StudyError::io(out, e))?;
    let _ = writeln!(md, "\nNumbers: [hydrostatic.csv](hydrostatic.csv), [dam_break.csv](dam_break.csv), [viscous.csv](viscous.csv), [stability.csv](stability.csv) (one row per member).");
    Ok(())
}

const HEADER: &str = "| case | variant | particles | members completed | steps (mean) | redone steps (all members) | fluid start → end (+ removed) | max close pairs | behind a wall face (deepest, l0) | status |\n|---|---|---|---|---|---|---|---|---|---|";
const CSV_HEADER: &str = "case,variant,member,particles,steps,rejected_steps,fluid_start,fluid_end,removed,max_close_pairs,inside_walls,max_penetration_l0,wall_seconds,diverged\n";

/// The hard cases: label, scene file, overrides.
pub fn cases() -> Vec<(&'static str, &'static str, Vec<String>)> {
    vec![
        (
            "jet: h0 = 32 m through a 1 m opening, 3 s",
            "hydraulic_jump",
            vec![
                "geometry.h0=32".into(),
                "l0=0.25".into(),
                "end_time=3".into(),
            ],
        ),
        (
            // The tank is open above its walls, as in the experiment: spray
            // that crosses the box's left, right or top edge (over a side
            // wall or above the box) is removed and counted, not fatal.
            "dam break to T ≈ 8 (far-wall impact, plunging jet; open tank)",
            "dam_break",
            vec![
                "end_time=0.69".into(),
                r#"effects.open_edges.edges=["left","right","top"]"#.into(),
            ],
        ),
        (
            "long hydrostatic run (4000 steps)",
            "hydrostatic",
            vec!["l0=0.05".into(), "end_time=4".into()],
        ),
        ("drop: free fall and impact on a floor", "drop", vec![]),
    ]
}

/// One table row for the members of a case and variant: the worst
/// member's counts, the mean step count, how many completed.
fn row(label: &str, runs: &[&RunInfo]) -> String {
    let Some(first) = runs.first() else {
        return format!("| {label} | – | – | 0 of 0 | – | – | – | – | – | – |");
    };
    let n = runs.len();
    let completed = runs.iter().filter(|r| r.diverged.is_none()).count();
    let steps = runs.iter().map(|r| r.steps as f64).sum::<f64>() / n as f64;
    let redone: u64 = runs.iter().map(|r| r.rejected_steps).sum();
    let end = runs.iter().map(|r| r.fluid_end).min().unwrap_or(0);
    let removed = runs.iter().map(|r| r.removed).max().unwrap_or(0);
    let close = runs.iter().map(|r| r.max_close_pairs).max().unwrap_or(0);
    let inside = runs.iter().map(|r| r.inside_walls).max().unwrap_or(0);
    let deepest = runs.iter().map(|r| r.max_penetration).fold(0.0, f64::max);
    let status = match runs.iter().find(|r| r.diverged.is_some()) {
        Some(r) if n == 1 => status(r),
        first => ensemble_status(n, completed, first.and_then(|r| r.diverged.as_deref())),
    };
    format!(
        "| {label} | {} | {} | {completed} of {n} | {steps:.0} | {redone} | {} → {end} (+ {removed}) | {close} | {inside} ({deepest:.2}) | {status} |",
        first.variant, first.particles, first.fluid_start,
    )
}

fn csv_row(scene: &str, member: Option<u32>, r: &RunInfo) -> String {
    format!(
        "{scene},{},{},{},{},{},{},{},{},{},{},{},{},{}",
        r.variant,
        member.map_or(0, |m| m),
        r.particles,
        r.steps,
        r.rejected_steps,
        r.fluid_start,
        r.fluid_end,
        r.removed,
        r.max_close_pairs,
        r.inside_walls,
        r.max_penetration,
        r.wall_seconds,
        r.diverged.is_some()
    )
}

/// The hard cases with their scenes built (a bad override fails before any
/// run): label, scene file, overrides, scene.
fn built_cases() -> Result<Vec<(&'static str, &'static str, Vec<String>, Scene)>, StudyError> {
    cases()
        .into_iter()
        .map(|(label, scene, sets)| {
            let s = build(scene, &sets)?;
            Ok((label, scene, sets, s))
        })
        .collect()
}

/// Every hard case for the given variants, printed as the report's table
/// (`mpslab hard-cases`: a quick look before a full `validate`).
pub fn print(variants: &[VariantConfig]) -> Result<(), StudyError> {
    println!("{HEADER}");
    for (label, _, _, s) in built_cases()? {
        for v in variants {
            println!("{}", row(label, &[&stability_run(&s, v)?]));
        }
    }
    Ok(())
}

//! Section 1 of the report: what ran, and how x1 and y2 are measured.

use super::{Ctx, Doc};
use crate::math::Real;
use std::fmt::Write as _;

/// Section 1: what ran (revisions, cases, the scene, particle counts, the variants).
pub(super) fn what_ran(ctx: &Ctx, doc: &mut Doc) {
    let rec0 = &ctx.runs[0].record;
    let (runs, variants, cases, main_l0) = (&ctx.runs, &ctx.variants, &ctx.cases, ctx.main_l0);
    let md = &mut doc.md;
    let _ = writeln!(md, "## 1. What ran\n");
    let mut revs: Vec<String> = runs.iter().map(|r| r.record.git_revision.clone()).collect();
    revs.sort();
    revs.dedup();
    let mut threads: Vec<usize> = runs.iter().map(|r| r.record.threads).collect();
    threads.sort();
    threads.dedup();
    let mut beside: Vec<usize> = runs.iter().map(|r| r.record.side_by_side).collect();
    beside.sort();
    beside.dedup();
    let beside = match beside.as_slice() {
        [1] => String::new(),
        b => format!(
            "; runs side by side in one process (`compare --jobs`): {b:?}, so a run's runtime \
             includes sharing the machine with the others"
        ),
    };
    let _ = writeln!(
        md,
        "- mpslab {} at revision {}; machine: {} ({} logical CPUs), threads: {:?}{beside}.",
        rec0.mpslab_version,
        revs.join(", "),
        rec0.machine.cpu,
        rec0.machine.logical_cpus,
        threads
    );
    let mut l0s: Vec<Real> = runs.iter().map(|r| r.l0).collect();
    l0s.sort_by(|a, b| a.total_cmp(b));
    l0s.dedup();
    let _ = writeln!(
        md,
        "- Cases h0 = {:?} m; particle spacings l0 = {:?} m (figures and the main table at l0 = {main_l0} m); simulated time {} s.",
        cases, l0s, rec0.scene.end_time
    );
    match ctx.runs.iter().find_map(|r| r.record.scene.perturbation) {
        Some(p) => {
            let _ = writeln!(
                md,
                "- Ensembles: each combination and case ran as {} members, their fluid positions moved by up to {:e} l0 \
                 in x and y by a generator seeded with the member number (`[perturbation]`, in each run's record). Every \
                 accuracy figure is the members' mean ± standard deviation [min–max], and a difference counts only where \
                 it exceeds that spread.",
                ctx.members, p.amplitude
            );
        }
        None => {
            let _ = writeln!(
                md,
                "- One unperturbed run per combination and case: no spread is known, so no difference between \
                 combinations can be called significant (run `compare` with `ensemble = 5` for error bars)."
            );
        }
    }
    if let crate::config::scene::GeometryConfig::HydraulicJump(g) = &rec0.scene.geometry {
        let _ = writeln!(
            md,
            "- Scene (every dimension in m, see `scenes/hydraulic_jump.toml`): reservoir length {}, opening {}, gate thickness {}, \
             weir {} downstream of the opening, weir height {}, crest length {}, apron {}, initial tailwater depth {}, walls {} + {} \
             (wall + dummy) layers; ρ = {} kg/m³, ν = {} m²/s; effects {:?}; time step {:?}{}.",
            g.reservoir_length,
            g.opening,
            g.gate_thickness,
            g.weir_distance,
            g.weir_height,
            g.weir_crest_length,
            g.apron_length,
            g.tailwater_depth,
            g.wall_layers,
            g.dummy_layers,
            rec0.scene.fluid.density,
            rec0.scene.fluid.viscosity,
            rec0.effects,
            rec0.scene.time_step,
            if ctx.courant_axis {
                ", with the Courant number of each combination in its name (`C=`)"
            } else {
                ""
            }
        );
        let _ = writeln!(
            md,
            "- x1 is reported in López's frame with the opening at x = {} m there, an inference from the tables (every toe lies \
             within 55 m of the gate yet x1 reaches 100.7 m, and at t = 0.5 s all cases show x1 ≈ 62 m); the distance from the \
             gate is x1 − {}.",
            g.opening_x_in_lopez_frame, g.opening_x_in_lopez_frame
        );
    }
    let _ = writeln!(
        md,
        "\nParticles at the start (fluid / wall / dummy) per case and spacing:\n"
    );
    let _ = writeln!(
        md,
        "| h0 (m) | l0 (m) | fluid | wall | dummy | total |\n|---|---|---|---|---|---|"
    );
    let mut seen = std::collections::HashSet::new();
    for r in runs.iter() {
        let k = ((r.h0 * 1e3) as u64, (r.l0 * 1e6) as u64);
        if seen.insert(k) {
            let p = r.record.initial_particles;
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} |",
                r.h0,
                r.l0,
                p.fluid,
                p.wall,
                p.dummy,
                p.fluid + p.wall + p.dummy
            );
        }
    }
    let _ = writeln!(
        md,
        "\nVariants (every resolved setting is in each run's `run.json`):\n"
    );
    let mut vs: Vec<&crate::config::VariantConfig> = Vec::new();
    for r in variants
        .iter()
        .filter_map(|v| runs.iter().find(|r| &r.variant == v))
    {
        // Combinations that differ only in the Courant number share a variant.
        if !vs.contains(&&r.record.variant) {
            vs.push(&r.record.variant);
        }
    }
    let _ = write!(
        md,
        "{}",
        crate::studies::variant_table::variant_table(&vs, rec0.scene.fluid.density)
    );
}

/// How x1 and y2 are measured.
pub(super) fn definitions(doc: &mut Doc) {
    let md = &mut doc.md;
    let _ = writeln!(md, "\n## How x1 and y2 are measured\n");
    let _ = writeln!(
        md,
        "Every 0.25 s of simulated time the channel between the gate and the weir is cut into bins of width 2 l0 and each \
         bin into cells of height l0. A bin's water column is the run of occupied cells that starts at the floor, bridging at \
         most one empty cell; its depth h is the top of the highest particle in it plus l0/2, so isolated splash does not \
         count. The profile is smoothed by a running median over 5 bins. The search runs from one opening height past the \
         gate to 3 weir heights before the weir, where the flow accelerates towards the crest. **y2** (depth after the jump) \
         is the plateau behind the roller: the median smoothed depth over the downstream half of the stretch from the toe to \
         the end of the search. **x1** (the toe) is the first position where the smoothed depth exceeds y1 + ½(y2 − y1), y1 \
         being the smallest depth upstream of it (the jet); the two are found together, in turn, until the toe stops moving. \
         No jump is reported when y2 < 1.25 y1. The jet: V1 = q/y1 with the discharge q measured at the gate, Fr1 = \
         V1/√(g y1), and the Bélanger depth y2* = ½ y1 (√(1 + 8 Fr1²) − 1). A toe closer to the weir than its roller \
         length (Hager, Bremen & Kawagoshi 1990) is *parked*: held by the weir, not by the tailwater. Simulated values are \
         compared at the tabulated times as the mean over the samples within ±0.5 s.\n"
    );
}

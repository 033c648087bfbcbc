//! Dam break onto a wet bed: the bore's depth, its speed and the flow
//! behind it against Stoker's (1957) exact shallow-water solution.
//!
//! **Measurement.** Every `interval` the depth profile h(x) and the column
//! velocity u(x) are read over the whole channel ([`crate::studies::depth`]).
//! The front x_b(t) is the most downstream bin whose smoothed depth is at
//! least h1 + ½(hm − h1), with hm Stoker's; the bore speed S is the
//! least-squares slope of x_b over the measurement window. The state behind
//! the bore lies between the rarefaction's tail, x = (um − cm) t, and the
//! front; its depth and speed are the medians of h and u over the middle half
//! of that interval, averaged over the window's samples.

use super::analytic;
use super::case::{build, run_case, scene_error, RunInfo};
pub use super::section::Verdict;
use super::section::{colour, progress, run_ensembles, Ctx, Depth, Members};
use crate::config::scene::GeometryConfig;
use crate::config::VariantConfig;
use crate::math::{Real, STANDARD_GRAVITY};
use crate::observe::{ObserveError, Observer};
use crate::report::plot::{self, Line, Markers};
use crate::sim::Simulation;
use crate::studies::depth::{depth_profile, DepthParams};
use crate::studies::series::{median, slope};
use crate::studies::spread::{member_overrides, Spread};
use crate::studies::StudyError;
use plotters::style::RGBColor;
use serde::Serialize;
use std::fmt::Write as _;

/// One reading of the channel: smoothed depth and column velocity per bin.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BoreSample {
    pub t: Real,
    pub x: Vec<Real>,
    pub h: Vec<Real>,
    pub u: Vec<Real>,
}

/// The bore measured over a window of samples.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct BoreMeasure {
    /// Bore speed S, m/s.
    pub speed: Real,
    /// Depth hm behind the bore, m.
    pub depth: Real,
    /// Flow speed um behind the bore, m/s.
    pub velocity: Real,
    /// Samples in the window.
    pub samples: usize,
    /// (t, x_b) of every sample.
    pub front: Vec<(Real, Real)>,
    /// (t, depth, flow speed) behind the bore at every sample with a front.
    pub state: Vec<(Real, Real, Real)>,
}

/// Measure the bore of `samples` (depths in m, gate at x = 0) against the
/// column depth `h0` and the still-water ratio, over t ∈ `window`.
pub fn measure(samples: &[BoreSample], h0: Real, ratio: Real, window: (Real, Real)) -> BoreMeasure {
    let (hm, _, um) = analytic::stoker(ratio);
    let c0 = (STANDARD_GRAVITY * h0).sqrt();
    let h1 = ratio * h0;
    let threshold = h1 + 0.5 * (hm * h0 - h1);
    let tail_speed = (um - hm.sqrt()) * c0;
    let front: Vec<(Real, Real)> = samples
        .iter()
        .filter_map(|s| {
            let k = (0..s.x.len()).rev().find(|&k| s.h[k] >= threshold)?;
            Some((s.t, s.x[k]))
        })
        .collect();
    let in_window = |t: Real| t >= window.0 - 1e-9 && t <= window.1 + 1e-9;
    let fit: Vec<(Real, Real)> = front.iter().copied().filter(|p| in_window(p.0)).collect();
    let speed = slope(&fit);
    let mut state = Vec::new();
    for s in samples {
        let Some(&(_, xb)) = front.iter().find(|p| p.0 == s.t) else {
            continue;
        };
        let tail = tail_speed * s.t;
        let (a, b) = (tail + 0.25 * (xb - tail), xb - 0.25 * (xb - tail));
        let inside = |k: &usize| s.x[*k] >= a && s.x[*k] <= b;
        let h: Vec<Real> = (0..s.x.len()).filter(inside).map(|k| s.h[k]).collect();
        let u: Vec<Real> = (0..s.x.len())
            .filter(inside)
            .map(|k| s.u[k])
            .filter(|u| u.is_finite())
            .collect();
        if !h.is_empty() && !u.is_empty() {
            state.push((s.t, median(h), median(u)));
        }
    }
    let used: Vec<&(Real, Real, Real)> = state.iter().filter(|p| in_window(p.0)).collect();
    let depths: Vec<Real> = used.iter().map(|p| p.1).collect();
    let speeds: Vec<Real> = used.iter().map(|p| p.2).collect();
    let mean = |v: &[Real]| {
        if v.is_empty() {
            Real::NAN
        } else {
            v.iter().sum::<Real>() / v.len() as Real
        }
    };
    BoreMeasure {
        speed,
        depth: mean(&depths),
        velocity: mean(&speeds),
        samples: depths.len(),
        front,
        state,
    }
}

/// A bore run: its measurement and Stoker's values.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Bore {
    pub run: RunInfo,
    pub h0: Real,
    pub ratio: Real,
    /// Stoker's hm (m), S and um (m/s).
    pub exact: (Real, Real, Real),
    pub measured: BoreMeasure,
    /// Relative errors of hm, S, um.
    pub errors: (Real, Real, Real),
    /// The profile at the last sample: (x, h, u) in m and m/s.
    pub final_profile: Vec<(Real, Real, Real)>,
    /// Time of the last sample, s.
    pub end: Real,
}

struct BoreWatch {
    x0: Real,
    x1: Real,
    l0: Real,
    params: DepthParams,
    samples: Vec<BoreSample>,
}

impl Observer for BoreWatch {
    fn interval(&self) -> Option<f64> {
        Some(0.05)
    }
    fn observe(&mut self, sim: &Simulation) -> Result<(), ObserveError> {
        let p = &sim.particles;
        let prof = depth_profile(
            &p.pos,
            &p.vel,
            &p.kind,
            self.x0,
            self.x1,
            0.0,
            self.l0,
            &self.params,
        );
        self.samples.push(BoreSample {
            t: sim.time,
            x: prof.x,
            h: prof.h_smooth,
            u: prof.u,
        });
        Ok(())
    }
}

/// Run the `bore` scene with still water `ratio`·h0 deep at spacing `l0`,
/// measuring over the second half of the run.
pub fn bore(
    variant: &VariantConfig,
    ratio: Real,
    l0: Real,
    sets: &[String],
) -> Result<Bore, StudyError> {
    let mut all = vec![format!("l0={l0}"), format!("geometry.ratio={ratio}")];
    all.extend(sets.iter().cloned());
    let scene = build("bore", &all)?;
    let GeometryConfig::WetDamBreak(g) = &scene.config.geometry else {
        return Err(scene_error(
            "bore",
            "the bore needs kind = \"wet_dam_break\"",
        ));
    };
    let (h0, end) = (g.h0, scene.config.end_time);
    let mut w = BoreWatch {
        x0: -g.column_length,
        x1: g.channel_length,
        l0,
        params: DepthParams::for_l0(l0),
        samples: Vec::new(),
    };
    let (_, run) = run_case(&scene, variant, &mut [&mut w], 0.05)?;
    let measured = measure(&w.samples, h0, ratio, (0.5 * end, end));
    let (hm, s, um) = analytic::stoker(ratio);
    let c0 = (STANDARD_GRAVITY * h0).sqrt();
    let exact = (hm * h0, s * c0, um * c0);
    let rel = |a: Real, b: Real| (a - b) / b;
    let (final_profile, last) = w
        .samples
        .last()
        .map(|s| {
            let p = (0..s.x.len()).map(|k| (s.x[k], s.h[k], s.u[k])).collect();
            (p, s.t)
        })
        .unwrap_or_default();
    Ok(Bore {
        run,
        h0,
        ratio,
        errors: (
            rel(measured.depth, exact.0),
            rel(measured.speed, exact.1),
            rel(measured.velocity, exact.2),
        ),
        exact,
        measured,
        final_profile,
        end: last,
    })
}

impl Bore {
    /// Relative error of the speed that mass conservation across the bore
    /// gives from the measured state behind it, S_q = hm·um / (hm − h1),
    /// against Stoker's S: a check of the front's measured speed.
    pub fn mass_flux_speed_error(&self) -> Real {
        let (h1, m) = (self.ratio * self.h0, &self.measured);
        let s_q = m.depth * m.velocity / (m.depth - h1);
        (s_q - self.exact.1) / self.exact.1
    }
}

/// An ensemble of bore runs summed up: how its members ended, and every
/// error's spread over the members that completed.
pub struct BoreSummary<'a> {
    pub members: Members<'a, Bore>,
    /// Relative errors of hm, S and um, and of the mass-flux speed S_q.
    pub hm: Spread,
    pub speed: Spread,
    pub velocity: Spread,
    pub mass_flux_speed: Spread,
}

impl<'a> BoreSummary<'a> {
    pub fn of(runs: &[&'a Bore]) -> Self {
        let members = Members::of(runs, |b| &b.run);
        let of = |f: &dyn Fn(&Bore) -> Real| Spread::of(members.completed.iter().map(|b| f(b)));
        Self {
            hm: of(&|b| b.errors.0),
            speed: of(&|b| b.errors.1),
            velocity: of(&|b| b.errors.2),
            mass_flux_speed: of(&|b| b.mass_flux_speed_error()),
            members,
        }
    }

    /// Whether hm, S and um all lie within `target` of Stoker's under the
    /// spread: met when every member completed and each mean is inside by
    /// more than its standard deviation, missed when a member diverged or a
    /// mean is outside by more than its standard deviation, otherwise
    /// undecided (the members straddle the target).
    pub fn verdict(&self, target: Real) -> Verdict {
        if self.members.count == 0 {
            return Verdict::Missed;
        }
        self.members.judge(Verdict::all(
            [self.hm, self.speed, self.velocity].map(|e| Verdict::within(&e, target)),
        ))
    }

    /// The error cells of hm, S, S_q and um, in that order.
    pub fn error_cells(&self) -> [String; 4] {
        [self.hm, self.speed, self.mass_flux_speed, self.velocity].map(|e| e.cell_percent())
    }
}

/// Variants run at every spacing of the full report.
const RESOLUTION_STUDY: [&str; 2] = ["fast", "fast_symmetric"];

/// Target of the section (issue 13): every quantity within this of Stoker
/// at the finest spacing.
const TARGET: Real = 0.03;

/// One case of the section: still-water ratio, variant (index into the
/// context's) and spacing.
#[derive(Clone, Copy, Debug)]
struct Case {
    ratio: Real,
    variant: usize,
    l0: Real,
}

/// Section of the report: the bore, every variant, two still-water depths,
/// every case an ensemble of `ctx.ensemble` members.
pub(super) fn section(
    ctx: &Ctx,
    md: &mut String,
    log: &mut dyn FnMut(&str),
) -> Result<(), StudyError> {
    let coarse = vec![1.0 / 20.0];
    let l0s: Vec<Real> = match ctx.depth {
        Depth::Quick => coarse.clone(),
        Depth::Full => vec![1.0 / 20.0, 1.0 / 30.0, 1.0 / 40.0],
    };
    let ratios = [0.1, 0.3];
    // The resolution study is for the variants the jump report compares;
    // the rest run at the coarsest spacing (the finest costs minutes per
    // variant with the stiff ones).
    let own = |v: usize| -> &[Real] {
        if RESOLUTION_STUDY.contains(&ctx.vs[v].1.name.as_str()) {
            &l0s
        } else {
            &coarse
        }
    };
    let mut cases: Vec<Case> = Vec::new();
    for &ratio in &ratios {
        for variant in 0..ctx.vs.len() {
            for &l0 in own(variant) {
                cases.push(Case { ratio, variant, l0 });
            }
        }
    }
    let (ensembles, sharing) = run_ensembles(
        ctx,
        "bore",
        cases,
        log,
        // Finest first: workers take the next run as they finish.
        |c| 1.0 / c.l0,
        |c, member| {
            bore(
                &ctx.vs[c.variant].1,
                c.ratio,
                c.l0,
                &member_overrides(member),
            )
        },
        |c, member, b| {
            format!(
                "h1/h0 = {} {} l0 = {:.4} {}",
                c.ratio,
                ctx.vs[c.variant].1.name,
                c.l0,
                progress(member, &b.run)
            )
        },
    )?;

    let _ = writeln!(
        md,
        "A column h0 = 1 m deep and 10 m long is released onto still water h1 = 0.1 h0 and 0.3 h0 deep in an 11 m channel, for 2.5 s (`scenes/bore.toml`; the rarefaction reflected at the back wall would arrive only at 3.2 s). \
         Stoker's (1957) exact shallow-water solution: a rarefaction runs into the column and a bore of depth hm \
         and speed S into the still water, with flow speed um behind it. The front is the most downstream point \
         where the smoothed depth passes h1 + ½(hm − h1); S is the least-squares slope of its position over the \
         second half of the run; hm and um are medians over the middle half of the state between the rarefaction's \
         tail and the front, averaged over the same samples. S_q = hm·um/(hm − h1) is the speed that mass \
         conservation across the bore gives from the measured state: where it and the front's S differ, the front \
         (its jet, its breaking) moves differently from the bore behind it. Shallow-water theory neglects the vertical \
         acceleration at the front (the experiments of Jánosi et al. 2004 show a jet there), so a few per cent is \
         the physics, not only the scheme. Target at the finest spacing: each of hm, S and um within {:.0} % of Stoker's, \
         every member completed; ✓ when every mean is inside by more than its standard deviation, ✗ when a member \
         diverged or a mean is outside by more than its standard deviation, *within the spread* otherwise. The full report refines {} to l0 = h0/40; the other variants run at h0/20 only.\n",
        100.0 * TARGET,
        RESOLUTION_STUDY.map(|n| format!("`{n}`")).join(" and ")
    );
    let _ = writeln!(
        md,
        "{}",
        sharing.paragraph(
            "each error is the completed members' mean ± standard deviation [min–max], so a difference between rows counts only where it exceeds that spread."
        )
    );
    let mut csv = String::from(
        "ratio,variant,l0,member,hm,hm_exact,S,S_exact,um,um_exact,err_hm,err_S,err_um,err_S_mass,samples,steps,wall_seconds,diverged\n",
    );
    let finest = *l0s.last().expect("resolutions");
    for &ratio in &ratios {
        let of_ratio = || ensembles.iter().filter(move |e| e.case.ratio == ratio);
        if let Some((_, b)) = of_ratio().find_map(|e| e.runs.first()) {
            let _ = writeln!(
                md,
                "\nh1/h0 = {ratio}, Stoker's exact values at h0 = {} m: hm = {:.3} m, S = {:.3} m/s, um = {:.3} m/s.\n",
                b.h0, b.exact.0, b.exact.1, b.exact.2
            );
        }
        let _ = writeln!(
            md,
            "| h1/h0 | variant | l0 (m) | completed | hm error | S error | S_q error | um error | target | runtime (s) | status |\n|---|---|---|---|---|---|---|---|---|---|---|"
        );
        for e in of_ratio() {
            let Case { variant: v, l0, .. } = e.case;
            let own_finest = *own(v).last().expect("resolutions");
            let sum = BoreSummary::of(&e.results());
            let _ = writeln!(
                md,
                "| {ratio} | {} | {l0:.4} | {} | {} | {} | {:.1} | {} |",
                ctx.vs[v].1.name,
                sum.members.completed_cell(),
                sum.error_cells().join(" | "),
                if (l0 - own_finest).abs() < 1e-12 {
                    sum.verdict(TARGET).cell()
                } else {
                    ""
                },
                sum.members.wall_seconds,
                sum.members.status()
            );
        }
        for (c, member, b) in
            of_ratio().flat_map(|e| e.runs.iter().map(move |(m, b)| (e.case, m, b)))
        {
            let (m, e, x) = (&b.measured, b.errors, b.exact);
            let _ = writeln!(
                csv,
                "{ratio},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                ctx.vs[c.variant].1.name,
                c.l0,
                member.map_or(0, |m| m),
                m.depth,
                x.0,
                m.speed,
                x.1,
                m.velocity,
                x.2,
                e.0,
                e.1,
                e.2,
                b.mass_flux_speed_error(),
                m.samples,
                b.run.steps,
                b.run.wall_seconds,
                b.run.diverged.is_some()
            );
        }
        // The first member's profile stands for its ensemble in the figure.
        let first: Vec<(String, &Bore)> = of_ratio()
            .filter_map(|e| Some((ctx.vs[e.case.variant].1.name.clone(), &e.runs.first()?.1)))
            .collect();
        figure(ctx, md, &first, ratio, finest)?;
    }
    std::fs::write(ctx.out.join("bore.csv"), csv).map_err(|e| StudyError::io(ctx.out, e))?;
    Ok(())
}

/// Depth profiles at the end of the run at the finest spacing, against Stoker's.
fn figure(
    ctx: &Ctx,
    md: &mut String,
    bores: &[(String, &Bore)],
    ratio: Real,
    finest: Real,
) -> Result<(), StudyError> {
    let runs: Vec<&(String, &Bore)> = bores
        .iter()
        .filter(|(_, b)| b.ratio == ratio && (b.run.l0 - finest).abs() < 1e-12)
        .filter(|(n, _)| RESOLUTION_STUDY.contains(&n.as_str()) || finest == 1.0 / 20.0)
        .collect();
    let Some((_, first)) = runs.first() else {
        return Ok(());
    };
    let (Some(x0), Some(x1)) = (
        first.final_profile.first().map(|p| p.0),
        first.final_profile.last().map(|p| p.0),
    ) else {
        return Ok(());
    };
    let end = first.end;
    let c0 = (STANDARD_GRAVITY * first.h0).sqrt();
    let exact: Vec<(Real, Real)> = (0..=600)
        .map(|k| x0 + (x1 - x0) * k as Real / 600.0)
        .map(|x| {
            (
                x,
                first.h0 * analytic::stoker_depth(ratio, x / (c0 * end.max(1e-9))),
            )
        })
        .collect();
    let mut lines = vec![Line {
        label: "Stoker (1957), exact shallow water".into(),
        points: exact,
        colour: RGBColor(0, 0, 0),
        markers: false,
    }];
    lines.extend(runs.iter().enumerate().map(|(k, (n, b))| Line {
        label: n.clone(),
        points: b.final_profile.iter().map(|p| (p.0, p.1)).collect(),
        colour: colour(k),
        markers: false,
    }));
    let file = format!("bore_{}.svg", (ratio * 10.0).round() as i64);
    plot::chart(
        &ctx.out.join(&file),
        &format!("bore, h1/h0 = {ratio}: depth at t = {end:.2} s, l0 = {finest:.4} m"),
        "x (m), gate at 0",
        "h (m)",
        &lines,
        &Vec::<Markers>::new(),
    )?;
    let _ = writeln!(md, "\n![bore h1/h0 = {ratio}]({file})\n");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A summary whose hm errors are `hm`, the other errors small, and
    /// `diverged` members more that did not complete (the verdict reads the
    /// members' count and divergence, not their records).
    fn summary(hm: &[Real], diverged: usize) -> BoreSummary<'static> {
        let e = Spread::of(hm.iter().copied());
        let small = Spread::of([0.0, 0.001]);
        BoreSummary {
            members: Members {
                completed: Vec::new(),
                count: hm.len() + diverged,
                first_divergence: (diverged > 0).then(|| "escaped".to_string()),
                wall_seconds: 0.0,
            },
            hm: e,
            speed: small,
            velocity: small,
            mass_flux_speed: small,
        }
    }

    /// The target is met or missed only beyond the members' spread.
    #[test]
    fn bore_verdict_counts_the_spread() {
        assert_eq!(
            summary(&[0.010, 0.012, 0.008], 0).verdict(0.03),
            Verdict::Met
        );
        assert_eq!(
            summary(&[0.05, 0.06, 0.055], 0).verdict(0.03),
            Verdict::Missed
        );
        // Mean 2.5 %, sd 1.5 %: inside, but not by its spread.
        assert_eq!(
            summary(&[0.01, 0.025, 0.04], 0).verdict(0.03),
            Verdict::Undecided
        );
        // A diverged member misses, whatever the others did.
        assert_eq!(summary(&[0.010, 0.012], 1).verdict(0.03), Verdict::Missed);
        // Negative errors count by size.
        assert_eq!(
            summary(&[-0.05, -0.06, -0.055], 0).verdict(0.03),
            Verdict::Missed
        );
    }

    /// The exact solution, sampled like a run, must measure as itself:
    /// S to the bin width over the window, hm and um exactly.
    #[test]
    fn measure_recovers_the_exact_bore() {
        let (h0, ratio, bin) = (1.0, 0.3, 0.05);
        let c0 = (STANDARD_GRAVITY * h0).sqrt();
        let (hm, s, um) = analytic::stoker(ratio);
        let samples: Vec<BoreSample> = (1..=40)
            .map(|k| k as Real * 0.05)
            .map(|t| {
                let x: Vec<Real> = (0..240).map(|b| -5.0 + (b as Real + 0.5) * bin).collect();
                let h = x
                    .iter()
                    .map(|&x| h0 * analytic::stoker_depth(ratio, x / (c0 * t)))
                    .collect();
                let u = x
                    .iter()
                    .map(|&x| {
                        let xi = x / (c0 * t);
                        if xi <= -1.0 || xi > s {
                            0.0
                        } else if xi <= um - hm.sqrt() {
                            c0 * 2.0 * (1.0 + xi) / 3.0
                        } else {
                            um * c0
                        }
                    })
                    .collect();
                BoreSample { t, x, h, u }
            })
            .collect();
        let m = measure(&samples, h0, ratio, (1.0, 2.0));
        assert_eq!(m.samples, 21);
        assert!((m.speed - s * c0).abs() / (s * c0) < 0.01, "{m:?}");
        assert!((m.depth - hm).abs() < 1e-12, "{m:?}");
        assert!((m.velocity - um * c0).abs() < 1e-12, "{m:?}");
    }
}

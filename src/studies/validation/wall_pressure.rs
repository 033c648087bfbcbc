//! Dam-break pressure on the far wall against Lobovsky et al. (2014):
//! sensors 1 (3 mm) and 3 (30 mm above the floor), H = 0.3 m, in
//! T = t √(g/H) and p/(ρgH).
//!
//! **Measurement.** The pressure at a sensor is the scene's `pressure`
//! probe: the kernel-weighted mean of the fluid particles within the
//! number-density radius of the sensor (no water there reads 0), sampled
//! every 2 ms. Compared, per sensor (the reference README's advice, since
//! the sensors are 8 mm across and the impact lasts a few ms):
//!
//! - the first-peak time: the time of the largest pressure before T = 3.5
//!   (the impact), against the experiment's;
//! - the plateau: the mean over 4 ≤ T ≤ 5.5, against the experiment's;
//! - the RMS over the experiment's points of the difference between a
//!   running mean of the simulation over ΔT = 0.2 and the experiment.

use super::case::{build, run_case, RunInfo};
use super::reference::lobovsky_pressure;
use super::section::{colour, progress, run_ensembles, Ctx, Depth, Members, Verdict};
use crate::config::VariantConfig;
use crate::math::{Real, STANDARD_GRAVITY};
use crate::observe::{ObserveError, Observer};
use crate::probes::ProbeConfig;
use crate::report::plot::{self, Line, Markers, Shape};
use crate::sim::Simulation;
use crate::studies::spread::{member_overrides, Spread};
use crate::studies::StudyError;
use plotters::style::RGBColor;
use serde::Serialize;
use std::fmt::Write as _;

/// The impact window for the first peak, the plateau window, the running-mean width (all in T).
pub const PEAK_BEFORE: Real = 3.5;
pub const PLATEAU: (Real, Real) = (4.0, 5.5);
pub const RUNNING_MEAN: Real = 0.2;
/// The water column's height H of `scenes/lobovsky.toml` (m): the scale of
/// time and pressure.
const COLUMN_HEIGHT: Real = 0.3;

/// The scene this case builds (`scenes/lobovsky.toml`).
const SCENE: &str = "lobovsky";

/// One sensor against the experiment.
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq)]
pub struct SensorError {
    /// First-peak time, simulated and measured (T).
    pub peak_time: Real,
    pub peak_time_ref: Real,
    /// First-peak value, simulated and measured (p/(ρgH)).
    pub peak: Real,
    pub peak_ref: Real,
    /// Plateau mean, simulated and measured.
    pub plateau: Real,
    pub plateau_ref: Real,
    /// RMS of (running mean of the simulation − experiment), p/(ρgH).
    pub rms: Real,
    pub points: usize,
}

impl SensorError {
    pub fn plateau_error(&self) -> Real {
        (self.plateau - self.plateau_ref) / self.plateau_ref
    }
    /// Targets of the issue: peak time within 0.1, plateau within 10 %, RMS ≤ 0.15.
    pub fn meets(&self) -> [bool; 3] {
        [
            (self.peak_time - self.peak_time_ref).abs() <= 0.1,
            self.plateau_error().abs() <= 0.10,
            self.rms <= 0.15,
        ]
    }
}

fn first_peak(s: &[(Real, Real)]) -> (Real, Real) {
    s.iter()
        .filter(|p| p.0 < PEAK_BEFORE)
        .fold((Real::NAN, Real::NEG_INFINITY), |m, p| {
            if p.1 > m.1 {
                *p
            } else {
                m
            }
        })
}

fn window_mean(s: &[(Real, Real)], lo: Real, hi: Real) -> Real {
    let w: Vec<Real> = s
        .iter()
        .filter(|p| p.0 >= lo && p.0 <= hi)
        .map(|p| p.1)
        .collect();
    w.iter().sum::<Real>() / w.len().max(1) as Real
}

/// Compare a simulated series (T, p/(ρgH)) with a measured one.
pub fn compare(sim: &[(Real, Real)], reference: &[(Real, Real)]) -> SensorError {
    let (peak_time, peak) = first_peak(sim);
    let (peak_time_ref, peak_ref) = first_peak(reference);
    let t_end = sim.last().map_or(0.0, |s| s.0);
    let diffs: Vec<Real> = reference
        .iter()
        .filter(|r| r.0 + 0.5 * RUNNING_MEAN <= t_end)
        .map(|r| window_mean(sim, r.0 - 0.5 * RUNNING_MEAN, r.0 + 0.5 * RUNNING_MEAN) - r.1)
        .collect();
    SensorError {
        peak_time,
        peak_time_ref,
        peak,
        peak_ref,
        plateau: window_mean(sim, PLATEAU.0, PLATEAU.1),
        plateau_ref: window_mean(reference, PLATEAU.0, PLATEAU.1),
        rms: (diffs.iter().map(|d| d * d).sum::<Real>() / diffs.len().max(1) as Real).sqrt(),
        points: diffs.len(),
    }
}

/// A run of the Lobovsky scene: both sensors' series and their errors.
#[derive(Clone, Debug, Default, Serialize)]
pub struct WallPressure {
    pub run: RunInfo,
    pub sensor1: Vec<(Real, Real)>,
    pub sensor3: Vec<(Real, Real)>,
    pub error1: SensorError,
    pub error3: SensorError,
    /// Heights of sensors 1 and 3 above the floor over H, as the scene's
    /// pressure probes place them.
    pub heights: [Real; 2],
}

struct SensorWatch {
    probes: Vec<ProbeConfig>,
    t_scale: Real,
    p_scale: Real,
    series: [Vec<(Real, Real)>; 2],
}

impl Observer for SensorWatch {
    fn interval(&self) -> Option<f64> {
        Some(0.002)
    }
    fn observe(&mut self, sim: &Simulation) -> Result<(), ObserveError> {
        let samples = crate::probes::sample(&sim.probe_input(&[]), &self.probes);
        for (k, s) in samples.iter().take(2).enumerate() {
            let p = if s.value.is_finite() { s.value } else { 0.0 };
            self.series[k].push((sim.time * self.t_scale, p * self.p_scale));
        }
        Ok(())
    }
}

/// Run `scenes/lobovsky.toml` with `variant` at spacing `l0`, with more
/// scene overrides `sets` (an ensemble member's perturbation, say).
pub fn wall_pressure(
    variant: &VariantConfig,
    l0: Real,
    end_time: Option<Real>,
    sets: &[String],
) -> Result<WallPressure, StudyError> {
    let mut all = vec![format!("l0={l0}")];
    if let Some(t) = end_time {
        all.push(format!("end_time={t}"));
    }
    all.extend(sets.iter().cloned());
    let scene = build(SCENE, &all)?;
    let h = COLUMN_HEIGHT;
    let rho = scene.config.fluid.density;
    let probes: Vec<ProbeConfig> = scene
        .config
        .probes
        .iter()
        .filter(|p| matches!(p, ProbeConfig::Pressure(_)))
        .cloned()
        .collect();
    let height = |k: usize| match probes.get(k) {
        Some(ProbeConfig::Pressure(p)) => Ok(p.at[1] / h),
        _ => Err(super::case::scene_error(
            SCENE,
            "needs two pressure probes, sensors 1 and 3, in that order",
        )),
    };
    let heights = [height(0)?, height(1)?];
    let mut w = SensorWatch {
        probes,
        t_scale: (STANDARD_GRAVITY / h).sqrt(),
        p_scale: 1.0 / (rho * STANDARD_GRAVITY * h),
        series: [Vec::new(), Vec::new()],
    };
    let (_, run) = run_case(&scene, variant, &mut [&mut w], 0.01)?;
    let [s1, s3] = w.series;
    Ok(WallPressure {
        run,
        error1: compare(&s1, &lobovsky_pressure(1)),
        error3: compare(&s3, &lobovsky_pressure(3)),
        sensor1: s1,
        sensor3: s3,
        heights,
    })
}

/// The targets of one sensor over an ensemble: the spread of each figure
/// over the completed members.
#[derive(Clone, Copy, Debug)]
struct SensorSummary {
    /// Peak time minus the experiment's (T).
    peak_shift: Spread,
    peak: Spread,
    plateau_error: Spread,
    rms: Spread,
    reference: SensorError,
}

impl SensorSummary {
    fn of(errors: &[SensorError]) -> Option<Self> {
        let reference = *errors.first()?;
        let of = |f: &dyn Fn(&SensorError) -> Real| Spread::of(errors.iter().map(f));
        Some(Self {
            peak_shift: of(&|e| e.peak_time - e.peak_time_ref),
            peak: of(&|e| e.peak),
            plateau_error: of(&|e| e.plateau_error()),
            rms: of(&|e| e.rms),
            reference,
        })
    }

    /// Peak time within 0.1, plateau within 10 %, RMS ≤ 0.15, each judged
    /// on the spread.
    fn verdicts(&self) -> [Verdict; 3] {
        [
            Verdict::within(&self.peak_shift, 0.1),
            Verdict::within(&self.plateau_error, 0.10),
            Verdict::within(&self.rms, 0.15),
        ]
    }
}

/// What hydrostatics says about the two plateaus together: sensor 1 sits
/// below sensor 3, so a pressure hydrostatic in the vertical puts its
/// plateau higher by their height difference (in p/(ρgH)); the experiment's
/// and the runs' differences (`runs`: the completed members at the finest
/// spacing, every variant) against it.
fn hydrostatic_paragraph<'a>(md: &mut String, runs: impl Iterator<Item = &'a WallPressure>) {
    let runs: Vec<&WallPressure> = runs.collect();
    let Some(first) = runs.first() else {
        return;
    };
    let gap = first.heights[1] - first.heights[0];
    let (p1, p3) = (first.error1.plateau_ref, first.error3.plateau_ref);
    let diff = Spread::of(runs.iter().map(|r| r.error1.plateau - r.error3.plateau));
    let _ = writeln!(
        md,
        "**The two plateaus together.** Sensor 1 sits {:.0} mm below sensor 3, so a pressure that is hydrostatic in \
         the vertical over the plateau puts sensor 1 {gap:.3} ρgH above sensor 3. The experiment's plateaus are \
         {p1:.3} (sensor 1) and {p3:.3} (sensor 3): sensor 1 reads {:+.3} against sensor 3. In the runs (every \
         completed member of every variant at the finest spacing, {} runs) sensor 1 reads {} against sensor 3. \
         With sensor 3 exactly on the experiment, a plateau hydrostatic in the vertical would put sensor 1 at \
         {:.3}, {:+.0} % off the experiment's: the two 10 % targets are met together only where the pressure grows \
         towards the floor by less than hydrostatics (the experiment's falls), so part of every variant's sensor-1 miss is that \
         difference, whatever the scheme (the experiment is 3-D and its sensors 8 mm across; neither is modelled \
         here).\n",
        1000.0 * COLUMN_HEIGHT * gap,
        p1 - p3,
        runs.len(),
        diff.cell(|x| format!("{x:.3}")),
        p3 + gap,
        100.0 * ((p3 + gap) / p1 - 1.0),
    );
}

/// One case of the section: variant (index into the context's) and spacing.
#[derive(Clone, Copy, Debug)]
struct Case {
    variant: usize,
    l0: Real,
}

/// Section 7 of the report: every variant at three spacings, each an
/// ensemble of `ctx.ensemble` members.
pub(super) fn section(
    ctx: &Ctx,
    md: &mut String,
    log: &mut dyn FnMut(&str),
) -> Result<(), StudyError> {
    let (out, depth, vs) = (ctx.out, ctx.depth, ctx.vs);
    let (l0s, end): (Vec<Real>, Option<Real>) = match depth {
        Depth::Quick => (vec![COLUMN_HEIGHT / 20.0], Some(0.8)),
        Depth::Full => (
            vec![
                COLUMN_HEIGHT / 20.0,
                COLUMN_HEIGHT / 30.0,
                COLUMN_HEIGHT / 40.0,
            ],
            None,
        ),
    };
    let cases: Vec<Case> = (0..vs.len())
        .flat_map(|variant| l0s.iter().map(move |&l0| Case { variant, l0 }))
        .collect();
    let (ensembles, sharing) = run_ensembles(
        ctx,
        "wall pressure",
        cases,
        log,
        // Finest first: workers take the next run as they finish.
        |c| 1.0 / c.l0,
        |c, member| wall_pressure(&vs[c.variant].1, c.l0, end, &member_overrides(member)),
        |c, member, r| {
            format!(
                "lobovsky {} l0 = {:.5} {}",
                vs[c.variant].1.name,
                c.l0,
                progress(member, &r.run)
            )
        },
    )?;

    let _ = writeln!(
        md,
        "`scenes/lobovsky.toml`: H = 0.3 m, a column 2H long in a tank 1.61 m long, in 2-D (the experiment is a \
         3-D tank 0.15 m wide), the box open at the top. Sensors 1 (3 mm) and 3 (30 mm above the floor) on the far \
         wall, read as the kernel-weighted mean pressure of the fluid within the number-density radius, every 2 ms. \
         Against the experiment as digitised in PySPH (`../shared/reference/`): the first-peak time (largest \
         pressure before T = {PEAK_BEFORE}, T = t √(g/H)), the plateau (mean over {} ≤ T ≤ {}) and the RMS of a \
         running mean of ΔT = {RUNNING_MEAN} against the experiment's points, p/(ρgH). Targets for the best \
         variant at the finest spacing: peak time within 0.1, plateau within 10 % at both sensors, RMS ≤ 0.15 \
         (marks in that order: ✓ met beyond the members' spread, ✗ missed beyond it or a member diverged, \
         ~ the members straddle the target).\n",
        PLATEAU.0, PLATEAU.1
    );
    let _ = writeln!(
        md,
        "{}",
        sharing.paragraph(
            "each figure is the completed members' mean ± standard deviation [min–max]."
        )
    );
    let _ = writeln!(
        md,
        "| variant | l0 (m) | H/l0 | sensor | completed | peak T − exp. (exp.) | peak p (exp.) | plateau error (exp.) | RMS | targets | removed (most) | wall s | status |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    let mut csv = String::from("variant,l0,member,sensor,peak_time,peak_time_ref,peak,peak_ref,plateau,plateau_ref,plateau_error,rms,removed,wall_seconds,diverged\n");
    for e in &ensembles {
        let Case { variant: v, l0 } = e.case;
        let m = Members::of(&e.results(), |r| &r.run);
        let removed = e.runs.iter().map(|(_, r)| r.run.removed).max().unwrap_or(0);
        for sensor in [1, 3] {
            let errors: Vec<SensorError> = m
                .completed
                .iter()
                .map(|r| if sensor == 1 { r.error1 } else { r.error3 })
                .collect();
            let (cells, marks) = match SensorSummary::of(&errors) {
                Some(s) => {
                    let marks = m.marks(&s.verdicts());
                    (
                        format!(
                            "{} ({:.2}) | {} ({:.2}) | {} ({:.3}) | {}",
                            s.peak_shift.cell(|x| format!("{x:.2}")),
                            s.reference.peak_time_ref,
                            s.peak.cell(|x| format!("{x:.2}")),
                            s.reference.peak_ref,
                            s.plateau_error.cell_percent(),
                            s.reference.plateau_ref,
                            s.rms.cell(|x| format!("{x:.3}")),
                        ),
                        marks,
                    )
                }
                None => ("– | – | – | –".into(), "✗✗✗".into()),
            };
            let _ = writeln!(
                    md,
                    "| {} | {:.4} | {:.0} | {sensor} | {} | {cells} | {marks} | {removed} | {:.0} | {} |",
                    vs[v].1.name,
                    l0,
                    COLUMN_HEIGHT / l0,
                    m.completed_cell(),
                    m.wall_seconds,
                    m.status(),
                );
        }
        for (member, r) in &e.runs {
            for (sensor, e) in [(1, &r.error1), (3, &r.error3)] {
                let _ = writeln!(
                    csv,
                    "{},{},{},{sensor},{},{},{},{},{},{},{},{},{},{:.1},{}",
                    vs[v].1.name,
                    l0,
                    member.map_or(0, |m| m),
                    e.peak_time,
                    e.peak_time_ref,
                    e.peak,
                    e.peak_ref,
                    e.plateau,
                    e.plateau_ref,
                    e.plateau_error(),
                    e.rms,
                    r.run.removed,
                    r.run.wall_seconds,
                    r.run.diverged.is_some()
                );
            }
        }
    }
    let _ = writeln!(md);
    let finest_l0 = *l0s.last().expect("resolutions");
    hydrostatic_paragraph(
        md,
        ensembles
            .iter()
            .filter(|e| e.case.l0 == finest_l0)
            .map(|e| Members::of(&e.results(), |r| &r.run))
            .flat_map(|m| m.completed),
    );
    std::fs::write(out.join("wall_pressure.csv"), csv).map_err(|e| StudyError::io(out, e))?;
    // The first member's series stands for its ensemble in the figures.
    let first_member = ensembles
        .first()
        .and_then(|e| e.runs.first())
        .and_then(|(m, _)| *m);
    let finest: Vec<(String, &WallPressure)> = ensembles
        .iter()
        .filter(|e| e.case.l0 == finest_l0)
        .filter_map(|e| Some((vs[e.case.variant].1.name.clone(), &e.runs.first()?.1)))
        .collect();
    for (sensor, file) in [
        (1u32, "wall_pressure_sensor1.svg"),
        (3, "wall_pressure_sensor3.svg"),
    ] {
        let reference = lobovsky_pressure(sensor);
        let mut lines: Vec<Line> = Vec::new();
        for (k, (name, r)) in finest.iter().enumerate() {
            let s = if sensor == 1 { &r.sensor1 } else { &r.sensor3 };
            // The running mean the RMS uses, at the samples.
            let smooth: Vec<(Real, Real)> = s
                .iter()
                .map(|p| {
                    (
                        p.0,
                        window_mean(s, p.0 - 0.5 * RUNNING_MEAN, p.0 + 0.5 * RUNNING_MEAN),
                    )
                })
                .collect();
            lines.push(Line {
                label: name.clone(),
                points: smooth,
                colour: colour(k),
                markers: false,
            });
        }
        let path = out.join(file);
        plot::chart(
            &path,
            &format!(
                "Far-wall pressure, sensor {sensor} (running mean ΔT = {RUNNING_MEAN}), finest l0, member {}",
                first_member.map_or("–".into(), |m| m.to_string())
            ),
            "T = t √(g/H)",
            "p / (ρ g H)",
            &lines,
            &[Markers {
                label: "Lobovsky et al. 2014".into(),
                points: reference,
                colour: RGBColor(0, 0, 0),
                shape: Shape::Circle,
            }],
        )?;
        let _ = writeln!(md, "![sensor {sensor}]({file})\n");
    }
    let _ = writeln!(md, "Per-member figures: `wall_pressure.csv`.\n");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The measurement reads the experiment as itself (zero error) and a
    /// copy delayed by 0.05 in T and raised by 10 % as that.
    #[test]
    fn sensor_measure_reads_shifts_and_offsets() {
        let reference = lobovsky_pressure(1);
        // A densely sampled copy of the experiment (piecewise linear).
        let dense: Vec<(Real, Real)> = (0..3500)
            .map(|k| {
                let t = k as Real * 0.002;
                (t, interp(&reference, t))
            })
            .collect();
        let e = compare(&dense, &reference);
        assert!((e.peak_time - e.peak_time_ref).abs() < 0.01, "{e:?}");
        assert!(e.plateau_error().abs() < 0.01, "{e:?}");
        let moved: Vec<(Real, Real)> = dense.iter().map(|p| (p.0 + 0.05, 1.1 * p.1)).collect();
        let e = compare(&moved, &reference);
        assert!((e.peak_time - e.peak_time_ref - 0.05).abs() < 0.01, "{e:?}");
        assert!((e.plateau_error() - 0.10).abs() < 0.02, "{e:?}");
        assert!(e.meets()[0]);
    }

    fn interp(s: &[(Real, Real)], t: Real) -> Real {
        match s.iter().position(|p| p.0 >= t) {
            None => s.last().map_or(0.0, |p| p.1),
            Some(0) => s[0].1,
            Some(k) => {
                let (a, b) = (s[k - 1], s[k]);
                if b.0 == a.0 {
                    b.1
                } else {
                    a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0)
                }
            }
        }
    }
}

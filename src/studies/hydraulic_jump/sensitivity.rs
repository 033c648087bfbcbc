//! The López study, honestly: the set-up of López et al. (2010) is
//! underdetermined (tailwater control, initial tailwater, reservoir length,
//! frame offset; see the reference README), so the comparison is run over
//! the unknowns and reported as a sensitivity: for each setting, the
//! ensemble's RMS toe and depth errors against the experiment per case,
//! and how far the toe ends from the weir (a jump parked at the weir is
//! held by the set-up, not the scheme).
//!
//! `mpslab sensitivity` runs `fast` at the default comparison's spacing and
//! time on every setting ([`settings`]: weir heights 1, 2 and 3 m with the
//! channel filled to the crest at the start, a longer reservoir, a constant
//! head), resumably in `runs/lopez-sensitivity/`, and writes
//! `reports/lopez-sensitivity/`. The calibration case is h0 = 18 m;
//! 10 and 32 m check whether a setting chosen on it carries over.

use super::accuracy::{self, load_all, RunData};
use super::reference::Source;
use super::sweep::{self, SweepConfig};
use crate::math::Real;
use crate::studies::spread::Spread;
use crate::studies::StudyError;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One setting of the unknowns: `--set` overrides of the scene and a label.
#[derive(Clone, Debug)]
pub struct Setting {
    pub label: String,
    pub sets: Vec<String>,
}

/// The settings of the study: the seed's reading first (1 m weir, filled
/// to the crest, 7 m reservoir, draining), then weir heights 2 and 3 m, a
/// reservoir twice as long and a constant head (`quick`: the seed's and the
/// 3 m weir, ensembles of 2).
pub fn settings(quick: bool) -> Vec<Setting> {
    let weir = |p: Real| Setting {
        label: format!("weir {p} m, tailwater {p} m"),
        sets: vec![
            format!("scene.geometry.weir_height={p}"),
            format!("scene.geometry.tailwater_depth={p}"),
        ],
    };
    let seed = Setting {
        label: "seed: weir 1 m, tailwater 1 m".into(),
        sets: vec![],
    };
    if quick {
        return vec![seed, weir(3.0)];
    }
    vec![
        seed,
        weir(2.0),
        weir(3.0),
        Setting {
            label: "weir 1 m, reservoir 14 m".into(),
            sets: vec!["scene.geometry.reservoir_length=14".into()],
        },
        Setting {
            label: "weir 1 m, constant head".into(),
            sets: vec!["scene.effects.constant_head={}".into()],
        },
    ]
}

/// A setting's result for one case: spreads over the ensemble.
#[derive(Clone, Debug)]
pub struct Row {
    pub setting: String,
    pub h0: Real,
    pub dx1: Spread,
    pub dy2: Spread,
    /// Distance from the toe to the weir at the last sample with a toe, m.
    pub to_weir: Spread,
    /// Members whose jump ends parked at the weir.
    pub parked: usize,
    pub members: usize,
    pub wall_seconds: Spread,
}

fn row(setting: &str, h0: Real, runs: &[&RunData]) -> Row {
    let cmp: Vec<accuracy::Comparison> = runs
        .iter()
        .map(|r| accuracy::compare(r, Source::LopezExperiment))
        .collect();
    let last = |r: &RunData| r.jump.iter().rev().find(|s| s.x1.is_finite()).cloned();
    Row {
        setting: setting.into(),
        h0,
        dx1: Spread::of(cmp.iter().map(|c| c.rms_dx1().0)),
        dy2: Spread::of(cmp.iter().map(|c| c.rms_rel_dy2().0)),
        to_weir: Spread::of(runs.iter().filter_map(|r| last(r)).map(|s| s.x1_to_weir)),
        parked: runs
            .iter()
            .filter(|r| last(r).is_some_and(|s| s.parked))
            .count(),
        members: runs.len(),
        wall_seconds: Spread::of(runs.iter().map(|r| r.record.wall_seconds)),
    }
}

/// Run every setting (skipping finished runs) and write the report.
pub fn run(
    quick: bool,
    runs_root: &Path,
    report: &Path,
    progress: bool,
) -> Result<Vec<Row>, StudyError> {
    let base = SweepConfig {
        name: "lopez-sensitivity".into(),
        variants: vec![PathBuf::from("variants/fast.toml")],
        ensemble: if quick { 2 } else { 5 },
        ..SweepConfig::default()
    };
    let mut rows = Vec::new();
    for (k, s) in settings(quick).iter().enumerate() {
        let dir = runs_root.join(format!("setting{}", k + 1));
        let sw = SweepConfig {
            set: s.sets.clone(),
            out: dir.clone(),
            ..base.clone()
        };
        eprintln!("setting {}: {}", k + 1, s.label);
        sweep::compare(&sw, (1, 1), 1, false, progress)?;
        let all = load_all(&dir);
        for &h0 in &base.cases {
            let runs: Vec<&RunData> = all.iter().filter(|r| r.h0 == h0).collect();
            rows.push(row(&s.label, h0, &runs));
        }
    }
    write(report, &base, quick, &rows)?;
    Ok(rows)
}

/// The case the settings are judged on; the other cases are predictions.
const CALIBRATION: Real = 18.0;

fn write(report: &Path, base: &SweepConfig, quick: bool, rows: &[Row]) -> Result<(), StudyError> {
    std::fs::create_dir_all(report).map_err(|e| StudyError::io(report, e))?;
    let mut md = String::from("# The López set-up: a sensitivity study\n\n");
    let _ = writeln!(
        md,
        "Generated by `mpslab sensitivity{}`; do not edit by hand. mpslab {} at revision {}, {} threads. \
         Variant `fast`, l0 = {} m, {} s, ensembles of {} seeded members (positions moved by up to {:e} l0), \
         the default comparison's scene (`scenes/hydraulic_jump.toml`) with the overrides of each setting.\n",
        if quick { " --quick" } else { "" },
        crate::run::record::VERSION,
        crate::run::record::GIT_REVISION,
        rayon::current_num_threads(),
        base.resolutions[0],
        base.end_time,
        base.ensemble,
        base.perturbation
    );
    let _ = writeln!(
        md,
        "López et al. (2010) do not state the tailwater control, the initial tailwater, the reservoir's length \
         or the frame of their x; the seed study's 1 m weir cannot hold the Bélanger depth (see the hydraulic-jump \
         report), so its jumps are repelled towards the weir (in 30 s runs they park there at h0 = 18 and 32 m). Here the weir (and the still water it holds at the start) \
         is the unknown that is varied. h0 = 18 m is the calibration case: a setting chosen on it is a fit, and only \
         the other two cases test it. RMS errors are against López's experiment at its tabulated times within the run \
         (each read as the mean over ±0.5 s); each cell is the ensemble's mean ± standard deviation [min–max]. \
         \"Parked\" counts members whose toe ends closer to the weir than its roller length.\n"
    );
    let _ = writeln!(
        md,
        "| setting | h0 (m) | role | RMS Δx1 (m) | RMS Δy2/y2 | toe to weir at the end (m) | parked | runtime per run (s) |\n|---|---|---|---|---|---|---|---|"
    );
    let mut csv = String::from("setting,h0,quantity,mean,sd,min,max,n\n");
    let f1 = |v: Real| format!("{v:.1}");
    for r in rows {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {}/{} | {} |",
            r.setting,
            r.h0,
            if r.h0 == CALIBRATION {
                "calibration"
            } else {
                "prediction"
            },
            r.dx1.cell(f1),
            r.dy2.cell_percent(),
            r.to_weir.cell(f1),
            r.parked,
            r.members,
            r.wall_seconds.cell(f1)
        );
        for (q, s) in [
            ("rms_dx1", r.dx1),
            ("rms_rel_dy2", r.dy2),
            ("toe_to_weir", r.to_weir),
            ("wall_seconds", r.wall_seconds),
        ] {
            let _ = writeln!(
                csv,
                "{},{},{q},{},{},{},{},{}",
                r.setting, r.h0, s.mean, s.sd, s.min, s.max, s.n
            );
        }
    }
    // The setting chosen on the calibration case, and what it predicts.
    let calib: Vec<&Row> = rows.iter().filter(|r| r.h0 == CALIBRATION).collect();
    if let Some(best) = calib
        .iter()
        .filter(|r| r.dx1.n > 0)
        .min_by(|a, b| a.dx1.mean.total_cmp(&b.dx1.mean))
    {
        let clearly = calib
            .iter()
            .filter(|r| r.setting != best.setting)
            .all(|r| best.dx1.clearly_below(&r.dx1));
        let _ = writeln!(
            md,
            "\n**Calibrated** on h0 = {CALIBRATION} m, the smallest toe error is with **{}** ({} m), {} than every \
             other setting (means apart by more than the two standard deviations together). **Predicted** by it, \
             beside the seed's reading (1 m weir):\n",
            best.setting,
            best.dx1.cell(f1),
            if clearly { "clearly smaller" } else { "not clearly smaller" }
        );
        let _ = writeln!(
            md,
            "| h0 (m) | RMS Δx1, {} (m) | RMS Δx1, seed's reading (m) | RMS Δy2/y2, {} | RMS Δy2/y2, seed's reading |\n|---|---|---|---|---|",
            best.setting, best.setting
        );
        let seed = rows.first().map(|r| r.setting.clone()).unwrap_or_default();
        let mut cases: Vec<Real> = rows
            .iter()
            .map(|r| r.h0)
            .filter(|&h| h != CALIBRATION)
            .collect();
        cases.sort_by(|a, b| a.total_cmp(b));
        cases.dedup();
        for h0 in cases {
            let find = |s: &str| rows.iter().find(|r| r.setting == s && r.h0 == h0);
            if let (Some(b), Some(z)) = (find(&best.setting), find(&seed)) {
                let _ = writeln!(
                    md,
                    "| {h0} | {} | {} | {} | {} |",
                    b.dx1.cell(f1),
                    z.dx1.cell(f1),
                    b.dy2.cell_percent(),
                    z.dy2.cell_percent()
                );
            }
        }
    }
    std::fs::write(report.join("results.csv"), csv).map_err(|e| StudyError::io(report, e))?;
    std::fs::write(report.join("README.md"), md).map_err(|e| StudyError::io(report, e))?;
    Ok(())
}

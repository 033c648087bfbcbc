//! The sweep: variants × cases × resolutions, run resumably and shardably,
//! each run measured by the jump observer.

use super::measure::JumpObserver;
use super::snapshots::SnapshotObserver;
use crate::config::{self, ConfigError, Override};
use crate::observe::Observer;
use crate::particles::Kind;
use crate::run::record::{RunRecord, Status};
use crate::run::{self, RunOptions};
use crate::scene::Scene;
use crate::studies::spread::members;
use crate::studies::StudyError;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Particle spacing of the built-in default sweep, m.
pub const DEFAULT_L0: f64 = 0.35;

fn d_name() -> String {
    "hydraulic-jump".into()
}
fn d_scene() -> PathBuf {
    "scenes/hydraulic_jump.toml".into()
}
fn d_cases() -> Vec<f64> {
    vec![10.0, 18.0, 32.0]
}
fn d_res() -> Vec<f64> {
    vec![DEFAULT_L0]
}
fn d_ch() -> Vec<bool> {
    vec![false]
}
fn d_ensemble() -> u32 {
    5
}
fn d_amplitude() -> f64 {
    1e-6
}
fn d_end() -> f64 {
    15.0
}
fn d_variants() -> Vec<PathBuf> {
    vec![
        "variants/fast.toml".into(),
        "variants/fast_symmetric.toml".into(),
    ]
}
fn d_out() -> PathBuf {
    "runs/hydraulic-jump".into()
}
fn d_report() -> PathBuf {
    "reports/hydraulic-jump".into()
}

/// Which runs get pressure snapshots, and when.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SnapshotConfig {
    /// Variant (by name) whose runs are pictured.
    #[serde(default = "d_snap_variant")]
    pub variant: String,
    /// Simulated times, s.
    #[serde(default = "d_snap_times")]
    pub times: Vec<f64>,
}

fn d_snap_variant() -> String {
    "fast".into()
}
fn d_snap_times() -> Vec<f64> {
    vec![1.0, 2.0, 5.0, 10.0, 20.0]
}

impl Default for SnapshotConfig {
    fn default() -> Self {
        Self {
            variant: d_snap_variant(),
            times: d_snap_times(),
        }
    }
}

/// A sweep file (`mpslab compare SWEEP.toml`); every field has a default,
/// and the empty sweep is the built-in default comparison.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SweepConfig {
    #[serde(default = "d_name")]
    pub name: String,
    /// The hydraulic-jump scene file.
    #[serde(default = "d_scene")]
    pub scene: PathBuf,
    /// Variant files; empty means every file in `variants/`. Default `fast`
    /// and `fast_symmetric` (the built-in sweep is the quick comparison; the
    /// full one is `scenes/sweeps/full.toml`).
    #[serde(default = "d_variants")]
    pub variants: Vec<PathBuf>,
    /// Initial reservoir levels h0, m.
    #[serde(default = "d_cases")]
    pub cases: Vec<f64>,
    /// Particle spacings l0, m.
    #[serde(default = "d_res")]
    pub resolutions: Vec<f64>,
    /// Reservoir readings: false = draining (the seed's), true = constant head.
    #[serde(default = "d_ch")]
    pub constant_head: Vec<bool>,
    /// Courant numbers C of the time step (Δt = min(dt_max, C l0 / u_max)),
    /// an axis like the others: each run sets `scene.time_step.courant` and
    /// its identifier ends in `__c{C}`. Empty (the default): the scene's own.
    #[serde(default)]
    pub courant: Vec<f64>,
    /// Runs per combination and case, each with its fluid positions moved by
    /// up to `perturbation` l0 from a generator seeded by its member number
    /// (1, 2, ...): the reports give every accuracy figure as the ensemble's
    /// mean with its spread. 1: one unperturbed run. Default 5.
    #[serde(default = "d_ensemble")]
    pub ensemble: u32,
    /// Largest perturbation of the ensemble's members, in l0. Default 1e-6.
    #[serde(default = "d_amplitude")]
    pub perturbation: f64,
    /// Simulated time of every run, s.
    #[serde(default = "d_end")]
    pub end_time: f64,
    /// Extra `--set` overrides for every run.
    #[serde(default)]
    pub set: Vec<String>,
    /// Where run directories go.
    #[serde(default = "d_out")]
    pub out: PathBuf,
    /// Where the report goes.
    #[serde(default = "d_report")]
    pub report: PathBuf,
    #[serde(default)]
    pub snapshots: SnapshotConfig,
}

impl Default for SweepConfig {
    fn default() -> Self {
        toml::from_str("").expect("every field has a default")
    }
}

impl SweepConfig {
    pub fn load(path: &Path) -> Result<Self, StudyError> {
        let text = std::fs::read_to_string(path).map_err(|e| config::ConfigError::Io {
            file: path.display().to_string(),
            message: e.to_string(),
        })?;
        let s: SweepConfig = toml::from_str(&text).map_err(|e| {
            let (line, column) = e
                .span()
                .map(|sp| line_col(&text, sp.start))
                .unwrap_or((0, 0));
            config::ConfigError::Syntax {
                file: path.display().to_string(),
                line,
                column,
                message: e.message().to_string(),
            }
        })?;
        let bad = |field: &str, message: String| {
            StudyError::Config(ConfigError::Invalid {
                file: path.display().to_string(),
                at: String::new(),
                field: field.into(),
                message,
            })
        };
        if s.cases.is_empty() || s.cases.iter().any(|h| !(*h > 1.0)) {
            return Err(bad(
                "cases",
                format!(
                    "must be reservoir levels > 1 m (above the opening), got {:?}",
                    s.cases
                ),
            ));
        }
        if s.resolutions.is_empty() || s.resolutions.iter().any(|l| !(*l > 0.0 && *l <= 0.5)) {
            return Err(bad(
                "resolutions",
                format!(
                    "must be particle spacings in (0, 0.5] m, got {:?}",
                    s.resolutions
                ),
            ));
        }
        if !(s.end_time > 0.0) {
            return Err(bad("end_time", format!("must be > 0, got {}", s.end_time)));
        }
        if !(1..=100).contains(&s.ensemble) {
            return Err(bad(
                "ensemble",
                format!("must be in [1, 100] runs, got {}", s.ensemble),
            ));
        }
        if !(s.perturbation > 0.0 && s.perturbation <= 0.1) {
            return Err(bad(
                "perturbation",
                format!("must be in (0, 0.1] (units of l0), got {}", s.perturbation),
            ));
        }
        if s.courant.iter().any(|c| !(*c > 0.0 && *c <= 1.0)) {
            return Err(bad(
                "courant",
                format!(
                    "must be Courant numbers in (0, 1] (each at most the scene's courant_limit), got {:?}",
                    s.courant
                ),
            ));
        }
        if s.constant_head.is_empty() {
            return Err(bad(
                "constant_head",
                "must list at least one of false, true".into(),
            ));
        }
        Ok(s)
    }

    /// The variant files of the sweep, sorted.
    pub fn variant_files(&self) -> Result<Vec<PathBuf>, StudyError> {
        if !self.variants.is_empty() {
            return Ok(self.variants.clone());
        }
        let mut v: Vec<PathBuf> = std::fs::read_dir("variants")
            .map_err(|e| config::ConfigError::Io {
                file: "variants/".into(),
                message: e.to_string(),
            })?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .collect();
        v.sort();
        Ok(v)
    }
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    (
        before.matches('\n').count() + 1,
        before.len() - before.rfind('\n').map(|p| p + 1).unwrap_or(0) + 1,
    )
}

/// One run of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSpec {
    pub index: usize,
    pub variant_file: PathBuf,
    pub variant: String,
    pub h0: f64,
    pub l0: f64,
    pub constant_head: bool,
    /// The ensemble member (its perturbation seed); none for a lone unperturbed run.
    pub member: Option<u32>,
    /// The Courant number this run sets; none: the scene's.
    pub courant: Option<f64>,
    pub id: String,
    pub dir: PathBuf,
}

impl RunSpec {
    /// The `--set` overrides that turn the scene file into this run.
    pub fn overrides(&self, sweep: &SweepConfig) -> Vec<String> {
        let mut v = vec![
            format!("scene.geometry.h0={}", self.h0),
            format!("scene.l0={}", self.l0),
            format!("scene.end_time={}", sweep.end_time),
        ];
        if self.constant_head {
            v.push("scene.effects.constant_head={}".into());
        }
        if let Some(c) = self.courant {
            v.push(format!("scene.time_step.courant={c}"));
        }
        if let Some(m) = self.member {
            v.push(format!("scene.perturbation.seed={m}"));
            v.push(format!(
                "scene.perturbation.amplitude={}",
                sweep.perturbation
            ));
        }
        v.extend(sweep.set.iter().cloned());
        v
    }
}

/// Run identifier: `VARIANT__h10__l0.25[__ch][__c0.4][__e3]`.
pub fn run_id(
    variant: &str,
    h0: f64,
    l0: f64,
    constant_head: bool,
    courant: Option<f64>,
    member: Option<u32>,
) -> String {
    format!(
        "{variant}__h{h0}__l{l0}{}{}{}",
        if constant_head { "__ch" } else { "" },
        courant.map(|c| format!("__c{c}")).unwrap_or_default(),
        member.map(|m| format!("__e{m}")).unwrap_or_default()
    )
}

/// The Courant axis: each listed number, or the scene's own (none).
fn courants(list: &[f64]) -> Vec<Option<f64>> {
    if list.is_empty() {
        vec![None]
    } else {
        list.iter().copied().map(Some).collect()
    }
}

/// Expand a sweep into its runs, in a fixed order (variant, case, resolution, reading, Courant number, member).
pub fn expand(sweep: &SweepConfig) -> Result<Vec<RunSpec>, StudyError> {
    let mut specs = Vec::new();
    for vf in sweep.variant_files()? {
        let v = config::load_variant(&vf, &[])?;
        for &h0 in &sweep.cases {
            for &l0 in &sweep.resolutions {
                for &ch in &sweep.constant_head {
                    for courant in courants(&sweep.courant) {
                        for member in members(sweep.ensemble) {
                            let id = run_id(&v.name, h0, l0, ch, courant, member);
                            specs.push(RunSpec {
                                index: specs.len(),
                                variant_file: vf.clone(),
                                variant: v.name.clone(),
                                h0,
                                l0,
                                constant_head: ch,
                                member,
                                courant,
                                dir: sweep.out.join(&id),
                                id,
                            });
                        }
                    }
                }
            }
        }
    }
    Ok(specs)
}

/// Parse `i/n` (1-based i).
pub fn parse_shard(s: &str) -> Result<(usize, usize), StudyError> {
    let bad = || StudyError::Shard(s.to_string());
    let (a, b) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    );
    if n == 0 || i == 0 || i > n {
        return Err(bad());
    }
    Ok((i, n))
}

/// Whether the run with this index belongs to shard (i, n).
pub fn in_shard(index: usize, shard: (usize, usize)) -> bool {
    index % shard.1 == shard.0 - 1
}

/// A finished run: its record says completed or diverged, for the same
/// configuration, and its measurements are on disk.
pub fn is_finished(
    dir: &Path,
    scene: &crate::config::SceneConfig,
    variant: &crate::config::VariantConfig,
) -> bool {
    let Ok(text) = std::fs::read_to_string(dir.join("run.json")) else {
        return false;
    };
    let Ok(rec) = serde_json::from_str::<RunRecord>(&text) else {
        return false;
    };
    rec.status != Status::Running
        && dir.join("jump.csv").exists()
        && &rec.scene == scene
        && &rec.variant == variant
}

/// Outcome of running one spec.
#[derive(Clone, Debug, PartialEq)]
pub enum SpecOutcome {
    Skipped,
    Completed { wall_seconds: f64 },
    Diverged { message: String },
}

/// Run one spec into its directory (replacing an interrupted attempt).
pub fn run_spec(
    sweep: &SweepConfig,
    spec: &RunSpec,
    progress: bool,
) -> Result<SpecOutcome, StudyError> {
    run_spec_in(sweep, spec, progress, None, 1)
}

/// [`run_spec`], its progress line placed in the sweep, with
/// `side_by_side` runs of the process beside each other.
fn run_spec_in(
    sweep: &SweepConfig,
    spec: &RunSpec,
    progress: bool,
    place: Option<crate::observe::SweepPlace>,
    side_by_side: usize,
) -> Result<SpecOutcome, StudyError> {
    let sets = spec.overrides(sweep);
    let overrides: Vec<Override> = sets
        .iter()
        .map(|s| Override::parse(s))
        .collect::<Result<_, _>>()?;
    let scene_cfg = config::load_scene(&sweep.scene, &overrides)?;
    let variant = config::load_variant(&spec.variant_file, &overrides)?;
    if is_finished(&spec.dir, &scene_cfg, &variant) {
        return Ok(SpecOutcome::Skipped);
    }
    let scene_file = sweep.scene.display().to_string();
    let scene = Scene::from_file(&scene_cfg, &scene_file)?;
    let layout = scene.jump_layout().ok_or_else(|| StudyError::Scene {
        file: scene_file.clone(),
        message: "the sweep needs the hydraulic_jump geometry".into(),
    })?;
    let io = |e: std::io::Error| StudyError::io(&spec.dir, e);
    if spec.dir.exists() {
        std::fs::remove_dir_all(&spec.dir).map_err(io)?;
    }
    std::fs::create_dir_all(&spec.dir).map_err(io)?;
    let mut jump = JumpObserver::new(layout, scene_cfg.l0, Some(&spec.dir)).map_err(io)?;
    let top = scene
        .particles
        .pos
        .iter()
        .zip(&scene.particles.kind)
        .filter(|(_, k)| **k != Kind::Dummy)
        .map(|(p, _)| p[1])
        .fold(0.0, f64::max);
    let mut snaps = SnapshotObserver::new(
        sweep.snapshots.times.clone(),
        spec.dir.join("snapshots"),
        [layout.reservoir_x0 - 1.0, -1.0],
        [layout.apron_end + 0.5, top + 1.0],
        scene_cfg.fluid.density * crate::math::STANDARD_GRAVITY * spec.h0,
        scene_cfg.l0,
    );
    let opts = RunOptions {
        out_dir: Some(spec.dir.clone()),
        progress,
        sweep: place,
        side_by_side,
        ..Default::default()
    };
    let result = {
        let mut observers: Vec<&mut dyn Observer> = vec![&mut jump];
        if spec.variant == sweep.snapshots.variant {
            observers.push(&mut snaps);
        }
        run::run(
            &scene,
            &scene_file,
            &variant,
            &spec.variant_file.display().to_string(),
            &opts,
            &mut observers,
        )?
    };
    jump.flush().map_err(io)?;
    Ok(match &result.record.diverged {
        None => SpecOutcome::Completed {
            wall_seconds: result.record.wall_seconds,
        },
        Some(d) => SpecOutcome::Diverged {
            message: d.message.clone(),
        },
    })
}

/// Run a sweep's shard, then render the report from everything on disk.
/// `jobs` > 1 runs that many combinations side by side, each on its own
/// pool of threads / jobs threads, the costliest first (see
/// [`crate::studies::jobs`]); each run's record says how many ran beside
/// it, since its runtime depends on it. Results do not.
pub fn compare(
    sweep: &SweepConfig,
    shard: (usize, usize),
    jobs: usize,
    report: bool,
    progress: bool,
) -> Result<(), StudyError> {
    let specs = expand(sweep)?;
    let mut mine: Vec<&RunSpec> = specs.iter().filter(|s| in_shard(s.index, shard)).collect();
    let jobs = jobs.clamp(1, mine.len().max(1));
    eprintln!(
        "sweep `{}`: {} runs ({} in shard {}/{}{}), output in {}",
        sweep.name,
        specs.len(),
        mine.len(),
        shard.0,
        shard.1,
        if jobs > 1 {
            format!(", {jobs} side by side")
        } else {
            String::new()
        },
        sweep.out.display()
    );
    let started = std::time::Instant::now();
    if jobs > 1 {
        run_side_by_side(sweep, &mut mine, jobs)?;
    } else {
        run_one_after_another(sweep, &mine, progress)?;
    }
    eprintln!("shard done in {:.1} s", started.elapsed().as_secs_f64());
    if report {
        let s = super::report::render(&sweep.out, &sweep.report)?;
        eprintln!(
            "report of {} runs written to {}",
            s.runs,
            sweep.report.join("README.md").display()
        );
    }
    Ok(())
}

/// Run `mine` in order, each on the whole pool, with per-run progress and
/// the sweep's ETA from the runs done so far.
fn run_one_after_another(
    sweep: &SweepConfig,
    mine: &[&RunSpec],
    progress: bool,
) -> Result<(), StudyError> {
    // Wall seconds of the runs this call ran (not the skipped ones), for the ETA.
    let mut ran: Vec<f64> = Vec::new();
    let mean = |ran: &[f64]| (!ran.is_empty()).then(|| ran.iter().sum::<f64>() / ran.len() as f64);
    for (k, spec) in mine.iter().enumerate() {
        let t = std::time::Instant::now();
        let after = mine.len() - k - 1;
        let place = crate::observe::SweepPlace {
            index: k + 1,
            total: mine.len(),
            after_seconds: mean(&ran).map(|m| m * after as f64),
        };
        let outcome = run_spec_in(sweep, spec, progress, Some(place), 1)?;
        if !matches!(outcome, SpecOutcome::Skipped) {
            ran.push(t.elapsed().as_secs_f64());
        }
        let eta = match mean(&ran) {
            Some(m) if after > 0 => format!(", sweep ETA {:.0} s", m * after as f64),
            _ => String::new(),
        };
        eprintln!(
            "[{}/{}] {}: {} ({:.1} s){eta}",
            k + 1,
            mine.len(),
            spec.id,
            outcome.describe(),
            t.elapsed().as_secs_f64()
        );
    }
    Ok(())
}

/// Run `mine` `jobs` at a time, each on its own pool, the costliest first;
/// a line per finished run with the sweep's ETA at the rate runs have
/// finished so far (no per-run progress bars, which would interleave).
fn run_side_by_side(
    sweep: &SweepConfig,
    mine: &mut [&RunSpec],
    jobs: usize,
) -> Result<(), StudyError> {
    // Workers take the next run as they finish: the costliest first, so
    // that the last to finish is a short one.
    mine.sort_by(|a, b| cost(b).total_cmp(&cost(a)).then(a.index.cmp(&b.index)));
    let mine: &[&RunSpec] = mine;
    let threads_each = crate::studies::jobs::threads_each(rayon::current_num_threads(), jobs);
    let started = std::time::Instant::now();
    let done = std::sync::atomic::AtomicUsize::new(0);
    crate::studies::jobs::side_by_side(mine.len(), jobs, threads_each, |k| {
        let t = std::time::Instant::now();
        let outcome = run_spec_in(sweep, mine[k], false, None, jobs)?;
        let n = done.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1;
        let left = mine.len() - n;
        let eta = match left {
            0 => String::new(),
            _ => format!(
                ", sweep ETA {:.0} s",
                started.elapsed().as_secs_f64() / n as f64 * left as f64
            ),
        };
        eprintln!(
            "[{n}/{}] {}: {} ({:.1} s, {threads_each} thread(s), {jobs} side by side){eta}",
            mine.len(),
            mine[k].id,
            outcome.describe(),
            t.elapsed().as_secs_f64()
        );
        Ok(())
    })?;
    Ok(())
}

/// A run's cost relative to the others of its sweep, for the order of
/// runs side by side: particles grow about as h0 / l0² (the reservoir's
/// depth), steps as √h0 / l0 (the jet's speed √(2 g h0) over the
/// spacing). Only the order matters.
fn cost(spec: &RunSpec) -> f64 {
    spec.h0.powf(1.5) / spec.l0.powi(3)
}

impl SpecOutcome {
    /// One phrase for a progress line.
    fn describe(&self) -> String {
        match self {
            SpecOutcome::Skipped => "already finished, skipped".to_string(),
            SpecOutcome::Completed { wall_seconds } => format!("completed in {wall_seconds:.1} s"),
            SpecOutcome::Diverged { message } => format!("DIVERGED: {message}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_runs() {
        for n in 1..5 {
            for index in 0..17 {
                let owners = (1..=n).filter(|&i| in_shard(index, (i, n))).count();
                assert_eq!(owners, 1, "run {index} with {n} shards");
            }
        }
        assert!(
            parse_shard("0/2").is_err() && parse_shard("3/2").is_err() && parse_shard("x").is_err()
        );
        assert_eq!(parse_shard("2/3").unwrap(), (2, 3));
    }

    #[test]
    fn empty_sweep_is_the_default_comparison() {
        let s = SweepConfig::default();
        assert_eq!(s.cases, vec![10.0, 18.0, 32.0]);
        assert_eq!(s.resolutions, vec![DEFAULT_L0]);
        assert_eq!(s.end_time, 15.0);
        assert_eq!(s.ensemble, 5);
        assert_eq!(s.variants.len(), 2);
        assert!(s.courant.is_empty());
        assert_eq!(
            run_id("seed", 18.0, 0.1, true, None, None),
            "seed__h18__l0.1__ch"
        );
        assert_eq!(
            run_id("seed", 18.0, 0.1, false, None, Some(3)),
            "seed__h18__l0.1__e3"
        );
    }

    /// The Courant axis multiplies the runs, names them apart and sets the
    /// scene's Courant number; a number outside (0, 1] is refused by field.
    #[test]
    fn courant_axis_names_and_sets_each_run() {
        let s: SweepConfig = toml::from_str(
            "variants = [\"variants/fast.toml\"]\ncases = [10.0]\ncourant = [0.2, 0.4]\nensemble = 2",
        )
        .unwrap();
        // Variant paths are relative to the package root, cargo test's directory.
        let specs = expand(&s).unwrap();
        let ids: Vec<&str> = specs.iter().map(|r| r.id.as_str()).collect();
        assert_eq!(
            ids,
            [
                "fast__h10__l0.35__c0.2__e1",
                "fast__h10__l0.35__c0.2__e2",
                "fast__h10__l0.35__c0.4__e1",
                "fast__h10__l0.35__c0.4__e2"
            ]
        );
        assert!(specs[2]
            .overrides(&s)
            .contains(&"scene.time_step.courant=0.4".to_string()));
        let dir = std::env::temp_dir().join("mpslab_sweep_courant_test");
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("bad.toml");
        std::fs::write(&file, "courant = [0.2, 1.5]\n").unwrap();
        let msg = SweepConfig::load(&file).unwrap_err().to_string();
        assert!(msg.contains("courant") && msg.contains("(0, 1]"), "{msg}");
    }
}

//! Running one simulation: a plain time loop over observers (probes, the
//! VTU series, checkpoints, progress, the step log and whatever the caller
//! adds), and the run record. A run that diverges stops cleanly: the record
//! says where and why, a diagnostic snapshot is written, and everything
//! written before is kept.

pub mod record;

use crate::config::{SceneConfig, VariantConfig};
use crate::io::checkpoint::Checkpoint;
use crate::observe::{
    next_index, CheckpointObserver, End, ObserveError, Observer, ProbeObserver, Progress, StepLog,
    VtuObserver,
};
use crate::probes::Sample;
use crate::scene::Scene;
use crate::sim::{Diverged, Simulation};
use record::RunRecord;
use std::path::{Path, PathBuf};
use std::time::Instant;
use thiserror::Error;

/// How to run.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Where to write run.json, probes.csv, snapshots and checkpoints (none: in memory only).
    pub out_dir: Option<PathBuf>,
    /// Report progress on stderr (a bar on a terminal, plain lines otherwise).
    pub progress: bool,
    /// Write a checkpoint every this much simulated time.
    pub checkpoint_every: Option<f64>,
    /// Continue from `out_dir`'s checkpoint.
    pub resume: bool,
    /// Stop after this many steps (tests).
    pub max_steps: Option<u64>,
    /// Where this run stands in a sweep, for the progress line's sweep ETA.
    pub sweep: Option<crate::observe::SweepPlace>,
    /// Runs side by side with this one in the process, itself included
    /// (0 or 1: alone); written to the record.
    pub side_by_side: usize,
}

/// Errors that prevent a run from starting or writing (divergence is not
/// one: it ends the run with a record marked `diverged`).
#[derive(Debug, Error)]
pub enum RunError {
    #[error("{path}: {message}")]
    Io { path: String, message: String },
    #[error("cannot resume from {path}: {message}")]
    Resume { path: String, message: String },
}

impl From<ObserveError> for RunError {
    fn from(e: ObserveError) -> Self {
        RunError::Io {
            path: e.path,
            message: e.message,
        }
    }
}

fn io_err(path: &Path, e: impl std::fmt::Display) -> RunError {
    RunError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// What a run produced.
pub struct RunResult {
    pub record: RunRecord,
    pub sim: Simulation,
    /// Every probe sample, in memory (also in probes.csv when there is an out_dir).
    pub samples: Vec<(f64, Vec<Sample>)>,
}

/// Simulated times closer than this count as equal when an output is due.
const EPS: f64 = 1e-9;

/// The time loop: the observers due at the current time, then a step, until
/// `end` (or `max_steps`) or a divergence, which is returned.
pub fn time_loop(
    sim: &mut Simulation,
    end: f64,
    max_steps: Option<u64>,
    observers: &mut [&mut dyn Observer],
) -> Result<Option<Diverged>, ObserveError> {
    let mut next: Vec<u64> = observers
        .iter()
        .map(|o| o.interval().map_or(u64::MAX, |iv| next_index(sim.time, iv)))
        .collect();
    loop {
        observe_due(sim, observers, &mut next)?;
        if sim.time + EPS >= end || max_steps.is_some_and(|m| sim.step >= m) {
            return Ok(None);
        }
        match sim.step() {
            Ok(r) => {
                for o in observers.iter_mut() {
                    o.after_step(sim, &r)?;
                }
            }
            Err(d) => return Ok(Some(d)),
        }
    }
}

/// Call every observer whose next time has come, in list order.
fn observe_due(
    sim: &mut Simulation,
    observers: &mut [&mut dyn Observer],
    next: &mut [u64],
) -> Result<(), ObserveError> {
    let t = sim.time;
    let due = |o: &dyn Observer, n: u64| o.interval().is_some_and(|iv| t + EPS >= n as f64 * iv);
    let mut prepared = false;
    for (k, o) in observers.iter_mut().enumerate() {
        if !due(&**o, next[k]) {
            continue;
        }
        if o.needs_neighbours() && !prepared {
            sim.prepare_candidates();
            prepared = true;
        }
        o.observe(sim)?;
        next[k] = o.interval().map_or(u64::MAX, |iv| next_index(sim.time, iv));
    }
    Ok(())
}

/// Run `scene` with `variant` to the scene's end time, on a thread pool of
/// the current rayon thread count (the time loop itself runs on a pool
/// thread, so parallel loops start without a cross-thread hand-off).
/// `observers` watch the run beside the standard ones.
pub fn run(
    scene: &Scene,
    scene_file: &str,
    variant: &VariantConfig,
    variant_file: &str,
    opts: &RunOptions,
    observers: &mut [&mut dyn Observer],
) -> Result<RunResult, RunError> {
    record::reset_peak_rss();
    if rayon::current_thread_index().is_some() {
        return run_in_pool(scene, scene_file, variant, variant_file, opts, observers);
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(rayon::current_num_threads())
        .build()
        .map_err(|e| RunError::Io {
            path: "thread pool".into(),
            message: e.to_string(),
        })?;
    pool.install(|| run_in_pool(scene, scene_file, variant, variant_file, opts, observers))
}

/// The configuration identity a checkpoint must match (end_time, the
/// output settings and the Verlet skin may change: they do not affect the
/// physics, so a resume with another skin is bit-identical).
fn config_identity(scene: &SceneConfig, variant: &VariantConfig) -> String {
    let mut s = scene.clone();
    s.end_time = 0.0;
    s.output = Default::default();
    s.probes.clear();
    let mut v = variant.clone();
    v.neighbours.skin = 0.0;
    serde_json::to_string(&(s, v)).unwrap_or_default()
}

/// Continue `sim` from `dir`'s checkpoint; returns its (step, time).
fn resume(
    sim: &mut Simulation,
    dir: Option<&Path>,
    identity: &str,
) -> Result<(u64, f64), RunError> {
    let dir = dir.ok_or_else(|| RunError::Resume {
        path: "-".into(),
        message: "no output directory".into(),
    })?;
    let path = dir.join("checkpoint.bin");
    let ck = Checkpoint::read(&path).map_err(|e| RunError::Resume {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    if ck.config != identity {
        return Err(RunError::Resume {
            path: path.display().to_string(),
            message: "the scene or variant differs from the checkpointed run (only end_time, probes, output and neighbours.skin may change)".into(),
        });
    }
    sim.restore(&ck);
    Ok((ck.step, ck.time))
}

/// The observers every run has: probes, VTU series, checkpoints, the step
/// log and progress (the ones whose output is on).
struct Standard {
    probes: ProbeObserver,
    vtu: Option<VtuObserver>,
    checkpoints: Option<CheckpointObserver>,
    log: StepLog,
    progress: Option<Progress>,
}

impl Standard {
    fn new(
        cfg: &SceneConfig,
        label: String,
        out: Option<&Path>,
        opts: &RunOptions,
        identity: String,
        resumed_at: Option<f64>,
    ) -> Result<Self, RunError> {
        Ok(Self {
            probes: ProbeObserver::new(&cfg.probes, cfg.output.probe_interval, out, resumed_at)?,
            vtu: out.map(|d| VtuObserver::new(d, cfg.output.vtu_interval, resumed_at)),
            checkpoints: match (out, opts.checkpoint_every) {
                (Some(d), Some(iv)) => Some(CheckpointObserver::new(
                    d.join("checkpoint.bin"),
                    iv,
                    identity,
                )),
                _ => None,
            },
            log: StepLog::default(),
            progress: opts
                .progress
                .then(|| Progress::new(cfg.end_time, label, opts.sweep)),
        })
    }

    /// The list the loop calls, in the order outputs are written at a time:
    /// probes, the caller's observers, the VTU series, checkpoints; then the
    /// per-step log and progress.
    fn list<'a>(&'a mut self, extra: &'a mut [&mut dyn Observer]) -> Vec<&'a mut dyn Observer> {
        let mut v: Vec<&mut dyn Observer> = vec![&mut self.probes];
        v.extend(extra.iter_mut().map(|o| &mut **o as &mut dyn Observer));
        if let Some(o) = self.vtu.as_mut() {
            v.push(o);
        }
        if let Some(o) = self.checkpoints.as_mut() {
            v.push(o);
        }
        v.push(&mut self.log);
        if let Some(o) = self.progress.as_mut() {
            v.push(o);
        }
        v
    }
}

fn run_in_pool(
    scene: &Scene,
    scene_file: &str,
    variant: &VariantConfig,
    variant_file: &str,
    opts: &RunOptions,
    observers: &mut [&mut dyn Observer],
) -> Result<RunResult, RunError> {
    let started = Instant::now();
    let mut sim = Simulation::new(scene, variant);
    let cfg = &scene.config;
    let out = opts.out_dir.as_deref();
    if let Some(d) = out {
        std::fs::create_dir_all(d).map_err(|e| io_err(d, e))?;
    }
    let identity = config_identity(cfg, variant);
    let resumed_from = match opts.resume {
        true => Some(resume(&mut sim, out, &identity)?),
        false => None,
    };
    let mut record = RunRecord::start(&sim, scene, scene_file, variant_file, resumed_from);
    record.side_by_side = opts.side_by_side.max(1);
    record.write(out)?;
    let label = format!("{} / {}", cfg.name, variant.name);
    let resumed_at = resumed_from.map(|r| r.1);
    let mut std = Standard::new(cfg, label, out, opts, identity, resumed_at)?;
    let diverged = {
        let mut list = std.list(observers);
        let d = time_loop(&mut sim, cfg.end_time, opts.max_steps, &mut list)?;
        let end = d.as_ref().map_or(End::Completed, End::Diverged);
        for o in list.iter_mut() {
            o.finish(&sim, end)?;
        }
        d
    };
    let snapshot = std.vtu.as_mut().and_then(|v| v.diverged_snapshot.take());
    record.finish(&sim, diverged.as_ref(), snapshot, &std.log, started);
    record.write(out)?;
    Ok(RunResult {
        record,
        sim,
        samples: std::mem::take(&mut std.probes.samples),
    })
}

//! Running one simulation: the time loop with probes, snapshots,
//! checkpoints, progress and the run record. A run that diverges stops
//! cleanly: the record says where and why, a diagnostic snapshot is written,
//! and everything written before is kept.

use crate::config::{SceneConfig, VariantConfig};
use crate::io::checkpoint::Checkpoint;
use crate::io::vtu::{Series, Snapshot};
use crate::measure::probes::{self, Sample};
use crate::measure::record::{
    self, Counts, DivergedRecord, Machine, Percentiles, RunRecord, Status, StepLog,
};
use crate::particles::{Kind, Particles};
use crate::scene::Scene;
use crate::sim::{Diverged, Simulation};
use std::io::{BufWriter, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;
use thiserror::Error;

/// Something watching the run at a fixed simulated-time interval (the
/// hydraulic-jump measurement, say). Observers run outside the step.
pub trait Observer: Send {
    /// Sampling interval, s.
    fn interval(&self) -> f64;
    fn observe(&mut self, sim: &mut Simulation);
}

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

fn counts(p: &Particles) -> Counts {
    Counts {
        fluid: p.count(Kind::Fluid),
        wall: p.count(Kind::Wall),
        dummy: p.count(Kind::Dummy),
    }
}

/// The configuration identity a checkpoint must match (end_time and the
/// output settings may change: they do not affect the physics).
fn config_identity(scene: &SceneConfig, variant: &VariantConfig) -> String {
    let mut s = scene.clone();
    s.end_time = 0.0;
    s.output = Default::default();
    s.probes.clear();
    serde_json::to_string(&(s, variant)).unwrap_or_default()
}

fn snapshot(sim: &Simulation) -> Snapshot<'_> {
    let n = sim.particles.len();
    Snapshot {
        pos: &sim.particles.pos,
        vel: &sim.particles.vel,
        pressure: &sim.particles.pressure,
        number_density: &sim.n[..n.min(sim.n.len())],
        kind: &sim.particles.kind,
        surface: &sim.surface[..n.min(sim.surface.len())],
        id: &sim.particles.id,
    }
}

struct Progress {
    bar: Option<indicatif::ProgressBar>,
    last_line: Instant,
    end: f64,
    label: String,
}

impl Progress {
    fn new(enabled: bool, end: f64, label: String) -> Option<Self> {
        if !enabled {
            return None;
        }
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = indicatif::ProgressBar::new(10_000);
            b.set_style(
                indicatif::ProgressStyle::with_template("{prefix} [{bar:30}] {msg} ETA {eta}")
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            b.set_prefix(label.clone());
            b
        });
        Some(Self {
            bar,
            last_line: Instant::now(),
            end,
            label,
        })
    }

    fn update(&mut self, sim: &Simulation, dt: f64, iterations: u32, started: Instant) {
        let frac = (sim.time / self.end).clamp(0.0, 1.0);
        let msg = format!(
            "t = {:.3}/{} s, dt = {:.2e} s, solver it = {iterations}",
            sim.time, self.end, dt
        );
        match &self.bar {
            Some(b) => {
                b.set_position((frac * 10_000.0) as u64);
                b.set_message(msg);
            }
            None => {
                if self.last_line.elapsed().as_secs_f64() >= 10.0 {
                    let el = started.elapsed().as_secs_f64();
                    let eta = if frac > 0.0 {
                        el * (1.0 - frac) / frac
                    } else {
                        0.0
                    };
                    eprintln!(
                        "{}: {:5.1} % {msg}, step {}, {:.0} s elapsed, ETA {:.0} s",
                        self.label,
                        100.0 * frac,
                        sim.step,
                        el,
                        eta
                    );
                    self.last_line = Instant::now();
                }
            }
        }
    }

    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// Run `scene` with `variant` to the scene's end time, on a thread pool of
/// the current rayon thread count (the time loop itself runs on a pool
/// thread, so parallel loops start without a cross-thread hand-off).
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
    let end = cfg.end_time;
    let out = opts.out_dir.clone();
    if let Some(d) = &out {
        std::fs::create_dir_all(d).map_err(|e| io_err(d, e))?;
    }
    let identity = config_identity(cfg, variant);
    let mut resumed_from = None;
    if opts.resume {
        let dir = out.as_ref().ok_or_else(|| RunError::Resume {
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
                message: "the scene or variant differs from the checkpointed run (only end_time, probes and output may change)".into(),
            });
        }
        sim.restore(&ck);
        resumed_from = Some((ck.step, ck.time));
    }
    let initial = counts(&scene.particles);
    let mut record = RunRecord {
        mpslab_version: record::VERSION.into(),
        git_revision: record::GIT_REVISION.into(),
        status: Status::Running,
        diverged: None,
        scene_file: scene_file.into(),
        variant_file: variant_file.into(),
        scene: cfg.clone(),
        variant: variant.clone(),
        constants: record::constants_json(&sim.constants),
        effects: sim.effect_names().iter().map(|s| s.to_string()).collect(),
        viscosity_scheme: sim.viscosity_in_use(),
        threads: rayon::current_num_threads(),
        machine: Machine::current(),
        initial_particles: initial,
        final_particles: initial,
        steps: 0,
        simulated_time: 0.0,
        wall_seconds: 0.0,
        seconds_per_simulated_second: 0.0,
        dt: Percentiles::default(),
        courant: Percentiles::default(),
        stages: Default::default(),
        counters: Default::default(),
        pressure_solver: Default::default(),
        viscosity_solver: None,
        viscosity_stability_number_max: 0.0,
        viscosity_substeps_max: 0,
        peak_rss_mib: 0.0,
        resumed_from,
        started_unix: record::unix_now(),
    };
    let write_record = |r: &RunRecord| -> Result<(), RunError> {
        if let Some(d) = &out {
            let p = d.join("run.json");
            let text = serde_json::to_string_pretty(r).map_err(|e| io_err(&p, e))?;
            std::fs::write(&p, text).map_err(|e| io_err(&p, e))?;
        }
        Ok(())
    };
    write_record(&record)?;

    // Probe output: a fresh file, or the rows up to the checkpoint on resume.
    let mut csv: Option<BufWriter<std::fs::File>> = None;
    if let Some(d) = &out {
        let p = d.join("probes.csv");
        let kept = if resumed_from.is_some() {
            probes::read_csv(&p)
                .unwrap_or_default()
                .into_iter()
                .filter(|r| r.0 <= sim.time + 1e-12)
                .collect()
        } else {
            Vec::new()
        };
        let mut w = BufWriter::new(std::fs::File::create(&p).map_err(|e| io_err(&p, e))?);
        writeln!(w, "t,probe,quantity,value").map_err(|e| io_err(&p, e))?;
        for (t, probe, q, v) in kept {
            writeln!(w, "{t},{probe},{q},{v}").map_err(|e| io_err(&p, e))?;
        }
        csv = Some(w);
    }
    let mut series = match (&out, cfg.output.vtu_interval) {
        (Some(d), Some(_)) if resumed_from.is_some() => {
            Some(Series::resume(d, "particles", sim.time))
        }
        (Some(d), Some(_)) => Some(Series::new(d, "particles")),
        _ => None,
    };
    let next_index = |t: f64, iv: f64| -> u64 {
        if t <= 0.0 {
            0
        } else {
            (t / iv + 1e-9).floor() as u64 + 1
        }
    };
    let probe_iv = cfg.output.probe_interval;
    let mut next_probe = next_index(sim.time, probe_iv);
    let vtu_iv = cfg.output.vtu_interval;
    let mut next_vtu = vtu_iv
        .map(|iv| next_index(sim.time, iv))
        .unwrap_or(u64::MAX);
    let ck_iv = opts.checkpoint_every;
    let mut next_ck = ck_iv.map(|iv| next_index(sim.time, iv)).unwrap_or(u64::MAX);
    let mut next_obs: Vec<u64> = observers
        .iter()
        .map(|o| next_index(sim.time, o.interval()))
        .collect();
    let mut samples = Vec::new();
    let mut counts_buf = Vec::new();
    let mut log = StepLog::default();
    let label = format!("{} / {}", cfg.name, variant.name);
    let mut progress = Progress::new(opts.progress, end, label);
    let eps = 1e-9;

    let sample_now = |sim: &mut Simulation,
                      samples: &mut Vec<(f64, Vec<Sample>)>,
                      csv: &mut Option<BufWriter<std::fs::File>>,
                      counts_buf: &mut Vec<u32>|
     -> Result<(), RunError> {
        let s = probes::sample(sim, &cfg.probes, counts_buf);
        if let Some(w) = csv.as_mut() {
            probes::write_rows(w, sim.time, &s).map_err(|e| RunError::Io {
                path: "probes.csv".into(),
                message: e.to_string(),
            })?;
        }
        samples.push((sim.time, s));
        Ok(())
    };
    let mut outcome: Option<Diverged> = None;
    loop {
        // Outputs due at the current time.
        if sim.time + eps >= next_probe as f64 * probe_iv {
            sample_now(&mut sim, &mut samples, &mut csv, &mut counts_buf)?;
            next_probe = next_index(sim.time, probe_iv);
        }
        for (k, o) in observers.iter_mut().enumerate() {
            if sim.time + eps >= next_obs[k] as f64 * o.interval() {
                o.observe(&mut sim);
                next_obs[k] = next_index(sim.time, o.interval());
            }
        }
        if let (Some(iv), Some(s)) = (vtu_iv, series.as_mut()) {
            if sim.time + eps >= next_vtu as f64 * iv {
                s.add(sim.time, &snapshot(&sim))
                    .map_err(|e| io_err(Path::new("particles.vtu"), e))?;
                next_vtu = next_index(sim.time, iv);
            }
        }
        if let (Some(iv), Some(d)) = (ck_iv, &out) {
            if sim.time > 0.0 && sim.time + eps >= next_ck as f64 * iv {
                let ck = Checkpoint {
                    step: sim.step,
                    time: sim.time,
                    removed: sim.counters.removed,
                    added: sim.counters.added,
                    config: identity.clone(),
                    particles: sim.particles.clone(),
                };
                let p = d.join("checkpoint.bin");
                ck.write(&p).map_err(|e| io_err(&p, e))?;
                if let Some(w) = csv.as_mut() {
                    w.flush().map_err(|e| io_err(&p, e))?;
                }
                next_ck = next_index(sim.time, iv);
            }
        }
        if sim.time + eps >= end || opts.max_steps.is_some_and(|m| sim.step >= m) {
            break;
        }
        match sim.step() {
            Ok(r) => {
                log.push(&r);
                if let Some(p) = progress.as_mut() {
                    p.update(&sim, r.dt, r.pressure.solve.iterations, started);
                }
            }
            Err(d) => {
                outcome = Some(d);
                break;
            }
        }
    }
    if let Some(p) = &progress {
        p.finish();
    }
    if let Some(d) = outcome {
        // Diagnostic snapshot of the state at the failure, and the record.
        let mut snap_name = None;
        if let Some(dir) = &out {
            let mut s = series
                .take()
                .unwrap_or_else(|| Series::new(dir, "diverged"));
            let name = "diverged.vtu";
            if s.add_named(sim.time, &snapshot(&sim), name).is_ok() {
                snap_name = Some(name.to_string());
            }
        }
        record.status = Status::Diverged;
        record.diverged = Some(DivergedRecord {
            step: d.step,
            time: d.time,
            kind: d.error.kind().into(),
            message: d.to_string(),
            snapshot: snap_name,
        });
    } else {
        record.status = Status::Completed;
    }
    if let Some(mut w) = csv {
        w.flush().map_err(|e| RunError::Io {
            path: "probes.csv".into(),
            message: e.to_string(),
        })?;
    }
    record.final_particles = counts(&sim.particles);
    record.steps = sim.step;
    record.simulated_time = sim.time;
    record.wall_seconds = started.elapsed().as_secs_f64();
    let simulated = sim.time - resumed_from.map(|r| r.1).unwrap_or(0.0);
    record.seconds_per_simulated_second = if simulated > 0.0 {
        record.wall_seconds / simulated
    } else {
        0.0
    };
    record.dt = Percentiles::of(&log.dt);
    record.courant = Percentiles::of(&log.courant);
    record.stages = sim.timers.clone();
    record.counters = sim.counters;
    record.pressure_solver = log.pressure_summary(variant.pressure.solver.name());
    record.viscosity_solver = match &variant.viscosity {
        crate::config::variant::ViscosityConfig::CrankNicolson { solver, .. } => {
            log.viscosity_summary(solver.name())
        }
        _ => None,
    };
    record.viscosity_stability_number_max = log.v_stability_max;
    record.viscosity_substeps_max = log.v_substeps_max;
    record.peak_rss_mib = record::peak_rss_mib();
    write_record(&record)?;
    Ok(RunResult {
        record,
        sim,
        samples,
    })
}

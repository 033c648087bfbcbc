//! The run record (`run.json`): what ran, with every resolved default, how
//! it ended, and what it cost.

use super::RunError;
use crate::config::variant::ViscosityConfig;
use crate::config::{SceneConfig, VariantConfig};
use crate::constants::Constants;
pub use crate::observe::step_log::{Percentiles, SolverSummary};
use crate::observe::StepLog;
use crate::particles::{Kind, Particles};
use crate::scene::Scene;
use crate::sim::{Counters, Diverged, Simulation, Timers};
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::time::Instant;

pub const VERSION: &str = env!("CARGO_PKG_VERSION");
pub const GIT_REVISION: &str = env!("MPSLAB_GIT_REVISION");

/// How a run ended.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Still running, or killed before it could say otherwise.
    Running,
    Completed,
    Diverged,
}

/// Where and why a run diverged.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct DivergedRecord {
    pub step: u64,
    pub time: f64,
    pub kind: String,
    pub message: String,
    /// The diagnostic snapshot written at the failure, if any.
    pub snapshot: Option<String>,
}

/// Machine the run used.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Machine {
    pub cpu: String,
    pub logical_cpus: usize,
    pub os: String,
    pub arch: String,
}

impl Machine {
    pub fn current() -> Self {
        let cpu = std::fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(|t| {
                t.lines()
                    .find(|l| l.starts_with("model name"))
                    .and_then(|l| l.split(':').nth(1))
                    .map(|s| s.trim().to_string())
            })
            .unwrap_or_else(|| "unknown".into());
        Self {
            cpu,
            logical_cpus: std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1),
            os: std::env::consts::OS.into(),
            arch: std::env::consts::ARCH.into(),
        }
    }
}

/// Particle counts by kind.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct Counts {
    pub fluid: usize,
    pub wall: usize,
    pub dummy: usize,
}

/// The run record, written as `run.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunRecord {
    pub mpslab_version: String,
    pub git_revision: String,
    pub status: Status,
    pub diverged: Option<DivergedRecord>,
    pub scene_file: String,
    pub variant_file: String,
    /// The scene with every default filled in.
    pub scene: SceneConfig,
    /// The variant with every default filled in.
    pub variant: VariantConfig,
    /// Derived constants: radii, n⁰, λ, operator coefficients.
    pub constants: serde_json::Value,
    /// Effects that ran, in step order.
    pub effects: Vec<String>,
    /// The viscosity scheme that actually ran.
    pub viscosity_scheme: String,
    pub threads: usize,
    /// Runs of the same process side by side with this one, itself
    /// included (1: it ran alone; its runtime depends on it, since runs
    /// beside each other share the memory bandwidth). Records written
    /// before the field read as 1.
    #[serde(default = "one")]
    pub side_by_side: usize,
    pub machine: Machine,
    pub initial_particles: Counts,
    pub final_particles: Counts,
    pub steps: u64,
    pub simulated_time: f64,
    pub wall_seconds: f64,
    pub seconds_per_simulated_second: f64,
    pub dt: Percentiles,
    pub courant: Percentiles,
    /// The run's fastest fluid particle and when, over the steps this
    /// process ran (a resumed run: since the resume); zero in records
    /// written before the field.
    #[serde(default)]
    pub fastest: crate::observe::Fastest,
    /// Wall time per stage, summed over the run.
    pub stages: Timers,
    pub counters: Counters,
    pub pressure_solver: SolverSummary,
    pub viscosity_solver: Option<SolverSummary>,
    /// Largest explicit-viscosity stability number and sub-steps.
    pub viscosity_stability_number_max: f64,
    pub viscosity_substeps_max: u32,
    /// Peak resident memory of the process during the run, MiB (VmHWM,
    /// reset at the start of the run where the kernel allows; otherwise
    /// the process's peak so far, which in a sweep includes earlier runs).
    pub peak_rss_mib: f64,
    /// Fluid particles each effect removed (outflow regions, open edges), since
    /// the start or the resume.
    #[serde(default)]
    pub removed_by_effect: Vec<(String, u64)>,
    /// Set when the run continued from a checkpoint (its step and time).
    pub resumed_from: Option<(u64, f64)>,
    pub started_unix: u64,
}

fn one() -> usize {
    1
}

fn counts(p: &Particles) -> Counts {
    Counts {
        fluid: p.count(Kind::Fluid),
        wall: p.count(Kind::Wall),
        dummy: p.count(Kind::Dummy),
    }
}

impl RunRecord {
    /// The record of a run about to start (status `running`).
    pub fn start(
        sim: &Simulation,
        scene: &Scene,
        scene_file: &str,
        variant_file: &str,
        resumed_from: Option<(u64, f64)>,
    ) -> Self {
        let initial = counts(&scene.particles);
        Self {
            mpslab_version: VERSION.into(),
            git_revision: GIT_REVISION.into(),
            status: Status::Running,
            diverged: None,
            scene_file: scene_file.into(),
            variant_file: variant_file.into(),
            scene: scene.config.clone(),
            variant: sim.variant.clone(),
            constants: constants_json(&sim.constants),
            effects: sim.effect_names().iter().map(|s| s.to_string()).collect(),
            viscosity_scheme: sim.viscosity_in_use(),
            threads: rayon::current_num_threads(),
            side_by_side: 1,
            machine: Machine::current(),
            initial_particles: initial,
            final_particles: initial,
            steps: 0,
            simulated_time: 0.0,
            wall_seconds: 0.0,
            seconds_per_simulated_second: 0.0,
            dt: Percentiles::default(),
            courant: Percentiles::default(),
            fastest: Default::default(),
            stages: Default::default(),
            counters: Default::default(),
            pressure_solver: Default::default(),
            viscosity_solver: None,
            viscosity_stability_number_max: 0.0,
            viscosity_substeps_max: 0,
            peak_rss_mib: 0.0,
            removed_by_effect: Vec::new(),
            resumed_from,
            started_unix: unix_now(),
        }
    }

    /// Fill in how the run ended and what it cost.
    pub fn finish(
        &mut self,
        sim: &Simulation,
        diverged: Option<&Diverged>,
        snapshot: Option<String>,
        log: &StepLog,
        started: Instant,
    ) {
        match diverged {
            Some(d) => {
                self.status = Status::Diverged;
                self.diverged = Some(DivergedRecord {
                    step: d.step,
                    time: d.time,
                    kind: d.error.kind().into(),
                    message: d.to_string(),
                    snapshot,
                });
            }
            None => self.status = Status::Completed,
        }
        self.final_particles = counts(&sim.particles);
        self.steps = sim.step;
        self.simulated_time = sim.time;
        self.wall_seconds = started.elapsed().as_secs_f64();
        let simulated = sim.time - self.resumed_from.map(|r| r.1).unwrap_or(0.0);
        self.seconds_per_simulated_second = if simulated > 0.0 {
            self.wall_seconds / simulated
        } else {
            0.0
        };
        self.dt = Percentiles::of(&log.dt);
        self.courant = Percentiles::of(&log.courant);
        self.fastest = log.fastest;
        self.stages = sim.timers.clone();
        self.counters = sim.counters;
        self.pressure_solver = log.pressure_summary(sim.variant.pressure.solver.name());
        self.viscosity_solver = match &sim.variant.viscosity {
            ViscosityConfig::CrankNicolson(p) => log.viscosity_summary(p.solver.name()),
            _ => None,
        };
        self.viscosity_stability_number_max = log.v_stability_max;
        self.viscosity_substeps_max = log.v_substeps_max;
        self.peak_rss_mib = peak_rss_mib();
        self.removed_by_effect = sim
            .removed_by
            .iter()
            .map(|(n, c)| (n.to_string(), *c))
            .collect();
    }

    /// Write `run.json` into `dir` (nothing without a directory).
    pub fn write(&self, dir: Option<&Path>) -> Result<(), RunError> {
        if let Some(d) = dir {
            let p = d.join("run.json");
            let io = |e: &dyn std::fmt::Display| RunError::Io {
                path: p.display().to_string(),
                message: e.to_string(),
            };
            let text = serde_json::to_string_pretty(self).map_err(|e| io(&e))?;
            std::fs::write(&p, text).map_err(|e| io(&e))?;
        }
        Ok(())
    }
}

/// Reset the process's peak resident memory (Linux ≥ 4.0: writing 5 to
/// /proc/self/clear_refs), so that the next reading belongs to one run.
pub fn reset_peak_rss() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

pub fn peak_rss_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|v| v.parse::<f64>().ok())
        })
        .map(|kb| kb / 1024.0)
        .unwrap_or(0.0)
}

pub fn constants_json(c: &Constants) -> serde_json::Value {
    let mut v = serde_json::to_value(c).unwrap_or(serde_json::Value::Null);
    if let serde_json::Value::Object(m) = &mut v {
        m.insert(
            "radii_m".into(),
            serde_json::json!({
                "number_density": c.radii.number_density,
                "gradient": c.radii.gradient,
                "laplacian": c.radii.laplacian,
            }),
        );
    }
    v
}

pub fn unix_now() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0)
}

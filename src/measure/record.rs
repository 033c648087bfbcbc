//! The run record (`run.json`): what ran, with every resolved default, how
//! it ended, and what it cost.

use crate::config::{SceneConfig, VariantConfig};
use crate::constants::Constants;
use crate::measure::Timers;
use crate::sim::Counters;
use serde::{Deserialize, Serialize};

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

/// Summary of a per-step series.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct Percentiles {
    pub mean: f64,
    pub p50: f64,
    pub p90: f64,
    pub p99: f64,
    pub max: f64,
}

impl Percentiles {
    pub fn of(values: &[f64]) -> Self {
        if values.is_empty() {
            return Self::default();
        }
        let mut v: Vec<f64> = values.to_vec();
        v.sort_by(|a, b| a.total_cmp(b));
        let q = |f: f64| v[((v.len() - 1) as f64 * f).round() as usize];
        Self {
            mean: v.iter().sum::<f64>() / v.len() as f64,
            p50: q(0.5),
            p90: q(0.9),
            p99: q(0.99),
            max: v[v.len() - 1],
        }
    }
}

/// Statistics of one linear system over the run.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct SolverSummary {
    pub solver: String,
    pub solves: u64,
    pub iterations_total: u64,
    pub iterations: Percentiles,
    pub rel_residual: Percentiles,
    pub setup_seconds: f64,
    pub solve_seconds: f64,
    pub seconds_per_solve: Percentiles,
    pub unknowns: Percentiles,
    /// Free-surface (Dirichlet) rows per step (pressure system only).
    pub dirichlet_rows: Percentiles,
    /// Unknowns not connected to the free surface per step (pressure only).
    pub isolated_rows: Percentiles,
    /// Steps whose symbolic analysis was reused (direct solver).
    pub symbolic_reused: u64,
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
    pub machine: Machine,
    pub initial_particles: Counts,
    pub final_particles: Counts,
    pub steps: u64,
    pub simulated_time: f64,
    pub wall_seconds: f64,
    pub seconds_per_simulated_second: f64,
    pub dt: Percentiles,
    pub courant: Percentiles,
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
    /// Set when the run continued from a checkpoint (its step and time).
    pub resumed_from: Option<(u64, f64)>,
    pub started_unix: u64,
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

/// Per-step series kept during a run and summarised into the record.
#[derive(Default, Debug, Clone)]
pub struct StepLog {
    pub dt: Vec<f64>,
    pub courant: Vec<f64>,
    pub p_iterations: Vec<f64>,
    pub p_residual: Vec<f64>,
    pub p_seconds: Vec<f64>,
    pub p_unknowns: Vec<f64>,
    pub p_dirichlet: Vec<f64>,
    pub p_isolated: Vec<f64>,
    pub p_setup: f64,
    pub p_solve: f64,
    pub p_reused: u64,
    pub v_iterations: Vec<f64>,
    pub v_residual: Vec<f64>,
    pub v_seconds: Vec<f64>,
    pub v_unknowns: Vec<f64>,
    pub v_setup: f64,
    pub v_solve: f64,
    pub v_stability_max: f64,
    pub v_substeps_max: u32,
}

impl StepLog {
    pub fn push(&mut self, r: &crate::sim::StepReport) {
        self.dt.push(r.dt);
        self.courant.push(r.courant);
        let s = &r.pressure.solve;
        self.p_iterations.push(s.iterations as f64);
        self.p_residual.push(s.rel_residual);
        self.p_seconds.push(s.setup_seconds + s.solve_seconds);
        self.p_unknowns.push(r.pressure.system.unknowns as f64);
        self.p_dirichlet.push(r.pressure.system.dirichlet as f64);
        self.p_isolated.push(r.pressure.system.isolated as f64);
        self.p_setup += s.setup_seconds;
        self.p_solve += s.solve_seconds;
        self.p_reused += s.symbolic_reused as u64;
        if let Some(v) = &r.viscosity {
            self.v_stability_max = self.v_stability_max.max(v.stability_number);
            self.v_substeps_max = self.v_substeps_max.max(v.substeps);
            for st in v.solves.iter().flatten() {
                self.v_iterations.push(st.iterations as f64);
                self.v_residual.push(st.rel_residual);
                self.v_seconds.push(st.setup_seconds + st.solve_seconds);
                self.v_unknowns.push(st.n as f64);
                self.v_setup += st.setup_seconds;
                self.v_solve += st.solve_seconds;
            }
        }
    }

    pub fn pressure_summary(&self, solver: &str) -> SolverSummary {
        SolverSummary {
            solver: solver.into(),
            solves: self.p_iterations.len() as u64,
            iterations_total: self.p_iterations.iter().sum::<f64>() as u64,
            iterations: Percentiles::of(&self.p_iterations),
            rel_residual: Percentiles::of(&self.p_residual),
            setup_seconds: self.p_setup,
            solve_seconds: self.p_solve,
            seconds_per_solve: Percentiles::of(&self.p_seconds),
            unknowns: Percentiles::of(&self.p_unknowns),
            dirichlet_rows: Percentiles::of(&self.p_dirichlet),
            isolated_rows: Percentiles::of(&self.p_isolated),
            symbolic_reused: self.p_reused,
        }
    }

    pub fn viscosity_summary(&self, solver: &str) -> Option<SolverSummary> {
        if self.v_iterations.is_empty() {
            return None;
        }
        Some(SolverSummary {
            solver: solver.into(),
            solves: self.v_iterations.len() as u64,
            iterations_total: self.v_iterations.iter().sum::<f64>() as u64,
            iterations: Percentiles::of(&self.v_iterations),
            rel_residual: Percentiles::of(&self.v_residual),
            setup_seconds: self.v_setup,
            solve_seconds: self.v_solve,
            seconds_per_solve: Percentiles::of(&self.v_seconds),
            unknowns: Percentiles::of(&self.v_unknowns),
            ..Default::default()
        })
    }
}

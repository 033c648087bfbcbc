//! What every validation case shares: its scene file, the run with the
//! stability measures, and what it reports about the run itself.

use crate::config::{self, Override, VariantConfig};
use crate::math::Real;
use crate::observe::{ObserveError, Observer};
use crate::particles::Kind;
use crate::run::{self, RunOptions};
use crate::scene::Scene;
use crate::sim::Simulation;
use crate::studies::StudyError;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Where the scene files are (the crate root's `scenes/`).
pub fn scene_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(format!("{name}.toml"))
}

/// Load a validation scene with overrides and build it.
pub fn build(name: &str, sets: &[String]) -> Result<Scene, StudyError> {
    let o: Vec<Override> = sets
        .iter()
        .map(|s| Override::parse(s))
        .collect::<Result<_, _>>()?;
    let path = scene_path(name);
    let cfg = config::load_scene(&path, &o)?;
    Ok(Scene::from_file(&cfg, &path.display().to_string())?)
}

pub fn scene_error(name: &str, message: &str) -> StudyError {
    StudyError::Scene {
        file: scene_path(name).display().to_string(),
        message: message.into(),
    }
}

/// What every case reports about the run itself.
#[derive(Clone, Debug, Default, Serialize, serde::Deserialize)]
pub struct RunInfo {
    pub variant: String,
    pub l0: Real,
    pub particles: usize,
    pub steps: u64,
    pub wall_seconds: Real,
    /// Why the run stopped early, if it did.
    pub diverged: Option<String>,
    /// Largest number of pairs closer than 0.5 l0 seen at any sample.
    pub max_close_pairs: usize,
    /// Fluid particles whose centre is inside a wall rectangle (behind its face) at the end.
    pub inside_walls: usize,
    /// How far the deepest of them is behind the nearest face of its rectangle, in l0
    /// (the first wall layer's centres sit at 0.5).
    pub max_penetration: Real,
    /// Fluid particles removed by `outflow` regions.
    pub removed: u64,
    pub fluid_start: usize,
    pub fluid_end: usize,
    pub max_pressure_iterations: Real,
    /// Steps redone at half the Δt because they ended above the retry
    /// threshold (`time_step.retry_above`).
    pub rejected_steps: u64,
}

fn info(
    r: &run::RunResult,
    variant: &VariantConfig,
    close: usize,
    inside: (usize, Real),
) -> RunInfo {
    let rec = &r.record;
    RunInfo {
        variant: variant.name.clone(),
        l0: rec.scene.l0,
        particles: rec.initial_particles.fluid
            + rec.initial_particles.wall
            + rec.initial_particles.dummy,
        steps: rec.steps,
        wall_seconds: rec.wall_seconds,
        diverged: rec.diverged.as_ref().map(|d| d.message.clone()),
        max_close_pairs: close,
        inside_walls: inside.0,
        max_penetration: inside.1,
        removed: r.sim.counters.removed,
        fluid_start: rec.initial_particles.fluid,
        fluid_end: rec.final_particles.fluid,
        max_pressure_iterations: rec.pressure_solver.iterations.max,
        rejected_steps: r.sim.counters.rejected_steps,
    }
}

/// Fluid particles inside any wall rectangle of the scene, and the deepest
/// one's distance behind the nearest face of its rectangle, in l0.
pub fn fluid_inside_walls(sim: &Simulation) -> (usize, Real) {
    let walls: Vec<crate::geometry::Rect> = sim
        .scene
        .geometry
        .blocks(sim.constants.l0)
        .wall
        .iter()
        .map(|w| crate::geometry::Rect {
            min: w.min,
            max: w.max,
        })
        .collect();
    let p = &sim.particles;
    let (mut count, mut deepest) = (0, 0.0 as Real);
    for i in (0..p.len()).filter(|&i| p.kind[i] == Kind::Fluid) {
        let x = p.pos[i];
        let depth = walls
            .iter()
            .filter(|w| w.contains(x))
            .map(|w| {
                (x[0] - w.min[0])
                    .min(w.max[0] - x[0])
                    .min(x[1] - w.min[1])
                    .min(w.max[1] - x[1])
            })
            .fold(Real::NEG_INFINITY, Real::max);
        if depth >= 0.0 {
            count += 1;
            deepest = deepest.max(depth / sim.constants.l0);
        }
    }
    (count, deepest)
}

/// Samples the stability measures of every case.
struct StabilityWatch {
    interval: Real,
    max_close: usize,
}

impl Observer for StabilityWatch {
    fn interval(&self) -> Option<f64> {
        Some(self.interval)
    }
    fn observe(&mut self, sim: &Simulation) -> Result<(), ObserveError> {
        self.max_close = self.max_close.max(sim.close_pairs(0.5));
        Ok(())
    }
}

pub fn run_case(
    scene: &Scene,
    variant: &VariantConfig,
    observers: &mut [&mut dyn Observer],
    interval: Real,
) -> Result<(run::RunResult, RunInfo), StudyError> {
    let mut watch = StabilityWatch {
        interval,
        max_close: 0,
    };
    let r = {
        let mut obs: Vec<&mut dyn Observer> = observers
            .iter_mut()
            .map(|o| &mut **o as &mut dyn Observer)
            .collect();
        obs.push(&mut watch);
        run::run(
            scene,
            &scene.config.name,
            variant,
            &variant.name,
            &RunOptions::default(),
            &mut obs,
        )?
    };
    let inside = fluid_inside_walls(&r.sim);
    let i = info(&r, variant, watch.max_close, inside);
    Ok((r, i))
}

/// Run a scene for its stability measures only.
pub fn stability_run(scene: &Scene, variant: &VariantConfig) -> Result<RunInfo, StudyError> {
    let (_, info) = run_case(scene, variant, &mut [], 0.01)?;
    Ok(info)
}

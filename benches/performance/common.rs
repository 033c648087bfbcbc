//! What every section shares: the scene, the state it starts from, timing.

use mpslab::config::{load_scene, load_variant, Override, SceneConfig, VariantConfig};
use mpslab::io::checkpoint::Checkpoint;
use mpslab::scene::Scene;
use mpslab::sim::Simulation;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Instant;

pub const ROOT: &str = env!("CARGO_MANIFEST_DIR");
pub const SIZES: [f64; 3] = [0.2, 0.1, 0.05];

pub fn out_dir() -> PathBuf {
    Path::new(ROOT).join("reports/performance")
}

pub fn variant(name: &str, sets: &[&str]) -> VariantConfig {
    let o: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    load_variant(&Path::new(ROOT).join(format!("variants/{name}.toml")), &o).unwrap()
}

pub fn variant_names() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(Path::new(ROOT).join("variants"))
        .unwrap()
        .filter_map(|e| {
            let p = e.ok()?.path();
            (p.extension()? == "toml").then(|| p.file_stem().unwrap().to_string_lossy().to_string())
        })
        .collect();
    v.sort();
    v
}

pub fn scene(h0: f64, l0: f64) -> SceneConfig {
    let sets: Vec<Override> = [
        format!("l0={l0}"),
        format!("geometry.h0={h0}"),
        "end_time=100".into(),
    ]
    .iter()
    .map(|s| Override::parse(s).unwrap())
    .collect();
    load_scene(&Path::new(ROOT).join("scenes/hydraulic_jump.toml"), &sets).unwrap()
}

pub fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

/// The `fast` variant run to `t_end` from rest: the state every measurement starts from.
pub fn state(built: &Scene, t_end: f64) -> Checkpoint {
    let mut sim = Simulation::new(built, &variant("fast", &[]));
    while sim.time < t_end {
        sim.step().expect("warm-up run");
    }
    Checkpoint {
        step: sim.step,
        time: sim.time,
        removed: sim.counters.removed,
        added: sim.counters.added,
        config: String::new(),
        particles: sim.particles.clone(),
    }
}

pub fn from(built: &Scene, ck: &Checkpoint, v: &VariantConfig) -> Simulation {
    let mut sim = Simulation::new(built, v);
    sim.restore(ck);
    sim
}

/// Rounds and steps per round of the 1-vs-2-thread measurement.
pub const SCALING_ROUNDS: usize = 9;
pub const SCALING_STEPS: usize = 40;

pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Median milliseconds of `f` over `reps` calls (after one warm-up call).
pub fn time_ms<R>(reps: usize, mut f: impl FnMut() -> R) -> f64 {
    black_box(f());
    median(
        (0..reps)
            .map(|_| {
                let t = Instant::now();
                black_box(f());
                1e3 * t.elapsed().as_secs_f64()
            })
            .collect(),
    )
}

/// What `steps` steps cost: median ms per step, stage means, mean pressure iterations.
pub struct StepCost {
    pub median_ms: f64,
    pub stages: Vec<(String, f64)>,
    pub iterations: f64,
    /// Pressure unknowns of the last timed step.
    pub unknowns: usize,
    /// Dirichlet (free-surface) rows per timed step, mean: a detector that
    /// marks more of them leaves fewer unknowns and a cheaper solve.
    pub dirichlet: f64,
}

/// Time `steps` steps of `v` from the state `ck`, on `pool`. Err when the
/// variant diverges from the shared state (a state evolved by `fast` is not
/// always one another kernel or detector can continue from).
pub fn time_steps(
    pool: &rayon::ThreadPool,
    built: &Scene,
    ck: &Checkpoint,
    v: &VariantConfig,
    steps: usize,
) -> Result<StepCost, String> {
    pool.install(|| time_sim(&mut from(built, ck, v), 3, steps))
}

/// `warmup` untimed steps, then `steps` timed ones.
pub fn time_sim(sim: &mut Simulation, warmup: usize, steps: usize) -> Result<StepCost, String> {
    for _ in 0..warmup {
        sim.step().map_err(|e| e.to_string())?;
    }
    sim.timers = Default::default();
    let mut ms = Vec::with_capacity(steps);
    let (mut it, mut unknowns, mut dirichlet) = (0.0, 0, 0.0);
    for _ in 0..steps {
        let t = Instant::now();
        let r = sim.step().map_err(|e| e.to_string())?;
        ms.push(1e3 * t.elapsed().as_secs_f64());
        it += r.pressure.solve.iterations as f64;
        unknowns = r.pressure.solve.n;
        dirichlet += r.pressure.system.dirichlet as f64;
    }
    Ok(StepCost {
        median_ms: median(ms),
        stages: sim
            .timers
            .stages
            .iter()
            .map(|(n, t)| (n.clone(), 1e3 * t.seconds / steps as f64))
            .collect(),
        iterations: it / steps as f64,
        unknowns,
        dirichlet: dirichlet / steps as f64,
    })
}

pub fn write(name: &str, text: &str) {
    std::fs::write(out_dir().join(name), text).unwrap();
}

pub fn read_csv(name: &str) -> Vec<Vec<String>> {
    read_optional_csv(name)
        .unwrap_or_else(|| panic!("{name}: not readable; run without MPSLAB_PERF=render first"))
}

/// A configuration's overrides as one CSV cell: space-separated, commas as
/// ';' (an override's value may hold commas, none holds a space).
pub fn overrides_cell(sets: &[&str]) -> String {
    sets.join(" ").replace(',', ";")
}

/// The overrides written by [`overrides_cell`], back as `key=value` strings.
pub fn overrides_of_cell(cell: &str) -> Vec<String> {
    cell.replace(';', ",")
        .split(' ')
        .filter(|s| !s.is_empty())
        .map(str::to_string)
        .collect()
}

/// A CSV the report reads only when its section was measured (None when absent).
pub fn read_optional_csv(name: &str) -> Option<Vec<Vec<String>>> {
    // A CSV reader, not a split on commas: peers.csv quotes settings that
    // hold commas.
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .from_path(out_dir().join(name))
        .ok()?;
    Some(
        reader
            .records()
            .filter_map(Result::ok)
            .map(|r| r.iter().map(str::to_string).collect())
            .collect(),
    )
}

pub fn f(s: &str) -> f64 {
    s.parse().unwrap_or(f64::NAN)
}

/// The distinct items in first-seen order.
pub fn unique<T: PartialEq>(items: impl Iterator<Item = T>) -> Vec<T> {
    let mut v = Vec::new();
    for x in items {
        if !v.contains(&x) {
            v.push(x);
        }
    }
    v
}

/// Least-squares slope of log(ms) against log(particles).
pub fn exponent(pts: &[(f64, f64)]) -> f64 {
    let l: Vec<(f64, f64)> = pts
        .iter()
        .filter(|p| p.1 > 0.0)
        .map(|p| (p.0.ln(), p.1.ln()))
        .collect();
    let n = l.len() as f64;
    let (mx, my) = (
        l.iter().map(|p| p.0).sum::<f64>() / n,
        l.iter().map(|p| p.1).sum::<f64>() / n,
    );
    l.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
        / l.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>()
}

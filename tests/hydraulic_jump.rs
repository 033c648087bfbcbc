//! The hydraulic-jump harness: scene construction, a short coarse run whose
//! jet and jump are physically sane, the constant-head option, resumable and
//! shardable sweeps, and report rendering from stored results.
mod common;
use common::*;
use mpslab::particles::Kind;
use mpslab::run::{self, RunOptions};
use mpslab::scene::Scene;
use mpslab::studies::hydraulic_jump::measure::JumpObserver;
use mpslab::studies::hydraulic_jump::sweep::{self as harness, SpecOutcome, SweepConfig};
use std::path::{Path, PathBuf};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn jump_scene(sets: &[&str]) -> mpslab::config::SceneConfig {
    let text = std::fs::read_to_string(format!("{ROOT}/scenes/hydraulic_jump.toml")).unwrap();
    scene(&text, sets)
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mpslab-hj-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// No fluid particle closer than l0 to a wall or dummy particle.
fn assert_fluid_clear_of_walls(p: &mpslab::particles::Particles, l0: f64) {
    let solid: Vec<[f64; 2]> = (0..p.len())
        .filter(|&i| p.kind[i] != Kind::Fluid)
        .map(|i| p.pos[i])
        .collect();
    for i in (0..p.len()).filter(|&i| p.kind[i] == Kind::Fluid) {
        let r = p.pos[i];
        let near = solid
            .iter()
            .map(|q| ((q[0] - r[0]).powi(2) + (q[1] - r[1]).powi(2)).sqrt())
            .fold(f64::MAX, f64::min);
        assert!(near > 0.999 * l0, "fluid at {r:?} is {near} from a wall");
    }
}

/// Guards the scene builder: the fluid count follows from the geometry
/// (reservoir L_r × H0 plus the tailwater from the gate's upstream face to
/// the weir, 1 m deep, at l0²per particle), no fluid sits inside a wall, and
/// the opening is open below 1 m and closed above.
#[test]
fn scene_counts_walls_and_opening() {
    for h0 in [10.0f64, 18.0, 32.0] {
        let l0: f64 = 0.1;
        let s = Scene::build(&jump_scene(&[&format!("geometry.h0={h0}")])).unwrap();
        let p = &s.particles;
        let expect = ((7.0 / l0) * (h0 / l0) + (55.4 / l0) * (1.0 / l0)).round() as usize;
        assert_eq!(p.count(Kind::Fluid), expect, "h0 = {h0}");
        assert_fluid_clear_of_walls(p, l0);
        // The opening: fluid under the gate (−0.4 < x < 0, y < 1); gate walls only above y = 1.
        let under = (0..p.len())
            .filter(|&i| {
                p.kind[i] == Kind::Fluid
                    && p.pos[i][0] > -0.4
                    && p.pos[i][0] < 0.0
                    && p.pos[i][1] < 1.0
            })
            .count();
        assert_eq!(under, 40);
        let gate_low = (0..p.len())
            .filter(|&i| {
                p.kind[i] != Kind::Fluid
                    && p.pos[i][0] > -0.4
                    && p.pos[i][0] < 0.0
                    && p.pos[i][1] > 0.0
            })
            .map(|i| p.pos[i][1])
            .fold(f64::MAX, f64::min);
        approx::assert_relative_eq!(gate_low, 1.0 + 0.5 * l0, epsilon = 1e-9);
    }
}

/// The jump geometry on the hexagonal lattice: the fluid fills the same
/// areas at 2/√3 the square lattice's density (rows (√3/2) l0 apart), within
/// the boundary rows' rounding; no fluid nearer than l0 to a wall; a short
/// coarse run completes.
#[test]
fn jump_geometry_starts_on_the_hexagonal_lattice() {
    let l0: f64 = 0.2;
    let sq = Scene::build(&jump_scene(&[&format!("l0={l0}")])).unwrap();
    let hex = Scene::build(&jump_scene(&[
        &format!("l0={l0}"),
        "geometry.lattice=hexagonal",
        "end_time=0.5",
    ]))
    .unwrap();
    let (ns, nh) = (
        sq.particles.count(Kind::Fluid) as f64,
        hex.particles.count(Kind::Fluid) as f64,
    );
    let density = 2.0 / 3f64.sqrt();
    assert!((nh / ns / density - 1.0).abs() < 0.03, "{nh} vs {ns}");
    assert_fluid_clear_of_walls(&hex.particles, l0);
    let v = variant_file(&format!("{ROOT}/variants/fast.toml"), &[]);
    let r = run::run(
        &hex,
        "hydraulic_jump.toml",
        &v,
        "fast.toml",
        &RunOptions::default(),
        &mut [],
    )
    .unwrap();
    assert!(r.record.diverged.is_none(), "{:?}", r.record.diverged);
}

/// Guards the physics of a short coarse run (h0 = 10 m, l0 = 0.2 m, 2.5 s):
/// the jet under the gate contracts to about Cc·a = 0.61 m (tolerance one
/// particle spacing either way: depths are resolved to about l0), the depth
/// after the jump lies between the jet depth and the reservoir level, the
/// toe lies in the channel, and the discharge is within 25 % of
/// Cc·a·√(2g(H − Cc a)) for the measured reservoir level H.
#[test]
fn short_coarse_jump_run_is_physically_sane() {
    let cfg = jump_scene(&["l0=0.2", "end_time=2.5"]);
    let scene = Scene::build(&cfg).unwrap();
    let v = variant_file(&format!("{ROOT}/variants/seed.toml"), &[]);
    let mut obs = JumpObserver::new(scene.jump_layout().unwrap(), 0.2, None).unwrap();
    let r = run::run(
        &scene,
        "hydraulic_jump.toml",
        &v,
        "seed.toml",
        &RunOptions::default(),
        &mut [&mut obs],
    )
    .unwrap();
    assert!(r.record.diverged.is_none(), "{:?}", r.record.diverged);
    let late: Vec<_> = obs.samples.iter().filter(|s| s.t >= 1.5).collect();
    assert!(late.len() >= 2);
    for s in late {
        assert!(
            s.y1 > 0.61 - 0.2 && s.y1 < 0.61 + 0.2 + 0.2,
            "t {}: jet depth {}",
            s.t,
            s.y1
        );
        assert!(
            s.y2 > s.y1 && s.y2 < s.reservoir_level,
            "t {}: y2 {} vs y1 {} and H {}",
            s.t,
            s.y2,
            s.y1,
            s.reservoir_level
        );
        assert!(s.x1 > 0.0 && s.x1 < 55.0, "t {}: toe at {}", s.t, s.x1);
        let g = 9.81;
        let q_theory = 0.61 * (2.0 * g * (s.reservoir_level - 0.61)).sqrt();
        assert!(
            (s.discharge - q_theory).abs() < 0.25 * q_theory,
            "t {}: q {} vs {}",
            s.t,
            s.discharge,
            q_theory
        );
    }
}

/// Guards the constant-head option: with it the reservoir level stays within
/// 1.5 l0 of h0; without it the level falls.
#[test]
fn constant_head_keeps_the_reservoir_level() {
    let l0 = 0.25;
    let level = |extra: &[&str]| {
        let mut sets = vec!["l0=0.25", "end_time=2.0"];
        sets.extend_from_slice(extra);
        let cfg = jump_scene(&sets);
        let scene = Scene::build(&cfg).unwrap();
        let v = variant_file(&format!("{ROOT}/variants/fast.toml"), &[]);
        let mut obs = JumpObserver::new(scene.jump_layout().unwrap(), l0, None).unwrap();
        let r = run::run(
            &scene,
            "s",
            &v,
            "v",
            &RunOptions::default(),
            &mut [&mut obs],
        )
        .unwrap();
        assert!(r.record.diverged.is_none());
        (
            obs.samples.last().unwrap().reservoir_level,
            r.record.counters.added,
        )
    };
    let (h_const, added) = level(&["effects.constant_head={}"]);
    let (h_drain, none) = level(&[]);
    assert!(
        (h_const - 10.0).abs() <= 1.5 * l0,
        "constant head level {h_const}"
    );
    assert!(added > 0 && none == 0);
    assert!(h_drain < 10.0 - 1.0, "draining level {h_drain}");
}

fn tiny_sweep(dir: &Path) -> SweepConfig {
    SweepConfig {
        variants: vec![
            format!("{ROOT}/variants/fast.toml").into(),
            format!("{ROOT}/variants/seed.toml").into(),
        ],
        scene: format!("{ROOT}/scenes/hydraulic_jump.toml").into(),
        cases: vec![10.0, 18.0],
        resolutions: vec![0.5],
        end_time: 0.6,
        ensemble: 1,
        out: dir.join("runs"),
        report: dir.join("report"),
        ..Default::default()
    }
}

/// Guards resumability and sharding: shards partition the runs; a finished
/// run is not run again; an interrupted one (record still `running`) is redone.
#[test]
fn sweeps_resume_and_shard() {
    let dir = tmp("sweep");
    let sweep = tiny_sweep(&dir);
    let specs = harness::expand(&sweep).unwrap();
    assert_eq!(specs.len(), 4);
    // Two shards together cover every run once.
    let first: Vec<usize> = specs
        .iter()
        .filter(|s| harness::in_shard(s.index, (1, 2)))
        .map(|s| s.index)
        .collect();
    let second: Vec<usize> = specs
        .iter()
        .filter(|s| harness::in_shard(s.index, (2, 2)))
        .map(|s| s.index)
        .collect();
    assert_eq!(first.len() + second.len(), 4);
    assert!(first.iter().all(|i| !second.contains(i)));
    for s in &specs {
        assert!(matches!(
            harness::run_spec(&sweep, s, false).unwrap(),
            SpecOutcome::Completed { .. }
        ));
    }
    for s in &specs {
        assert_eq!(
            harness::run_spec(&sweep, s, false).unwrap(),
            SpecOutcome::Skipped
        );
    }
    // Interrupt one: its record says `running` again.
    let rec_path = specs[1].dir.join("run.json");
    let text = std::fs::read_to_string(&rec_path)
        .unwrap()
        .replace("\"status\": \"completed\"", "\"status\": \"running\"");
    std::fs::write(&rec_path, text).unwrap();
    assert!(matches!(
        harness::run_spec(&sweep, &specs[1], false).unwrap(),
        SpecOutcome::Completed { .. }
    ));
    assert_eq!(
        harness::run_spec(&sweep, &specs[0], false).unwrap(),
        SpecOutcome::Skipped
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// Guards `compare --jobs`: runs side by side, each on its own pool, write
/// the same measurements as runs one after the other, and each record says
/// how many ran beside it and on how many threads.
#[test]
fn runs_side_by_side_give_the_same_results() {
    let dir = tmp("side_by_side");
    let mut alone = tiny_sweep(&dir.join("alone"));
    alone.variants.truncate(1);
    let mut beside = alone.clone();
    beside.out = dir.join("beside/runs");
    beside.report = dir.join("beside/report");
    harness::compare(&alone, (1, 1), 1, false, false).unwrap();
    harness::compare(&beside, (1, 1), 2, false, false).unwrap();
    let specs = harness::expand(&alone).unwrap();
    assert_eq!(specs.len(), 2);
    for s in &specs {
        let read = |root: &Path, f: &str| {
            let d = root.join(s.dir.strip_prefix(&alone.out).unwrap());
            std::fs::read_to_string(d.join(f)).unwrap()
        };
        assert_eq!(
            read(&alone.out, "jump.csv"),
            read(&beside.out, "jump.csv"),
            "{}",
            s.id
        );
        let rec = |root: &Path| -> mpslab::run::record::RunRecord {
            serde_json::from_str(&read(root, "run.json")).unwrap()
        };
        let (a, b) = (rec(&alone.out), rec(&beside.out));
        assert_eq!((a.side_by_side, b.side_by_side), (1, 2), "{}", s.id);
        assert_eq!(
            b.threads,
            (rayon::current_num_threads() / 2).max(1),
            "{}",
            s.id
        );
        assert_eq!(a.steps, b.steps, "{}", s.id);
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Guards the report: rendered from stored runs; a stored run whose jump
/// series reproduces López's experiment exactly scores zero error in the
/// table, and every figure and the CSV are written.
#[test]
fn report_renders_from_stored_results() {
    let dir = tmp("report");
    let mut sweep = tiny_sweep(&dir);
    sweep.variants.truncate(1);
    sweep.cases = vec![32.0];
    let spec = &harness::expand(&sweep).unwrap()[0];
    harness::run_spec(&sweep, spec, false).unwrap();
    // Replace the measured series by the experiment itself (x1 in López's frame).
    let exp = mpslab::studies::hydraulic_jump::reference::points(
        mpslab::studies::hydraulic_jump::reference::Source::LopezExperiment,
        Some(32.0),
    );
    let mut csv = mpslab::studies::hydraulic_jump::measure::JUMP_COLUMNS.join(",");
    csv.push('\n');
    for k in 0..=120 {
        let t = k as f64 * 0.25;
        // The experiment's value over the window each tabulated time is read over.
        let (x1, y2) = exp
            .iter()
            .find(|p| (p.t - t).abs() <= 0.5 + 1e-9)
            .map(|p| (p.x1, p.y2))
            .unwrap_or((70.0, 5.0));
        // t, x1, x1_lopez, y1, v1, fr1, y2, plateau, y2*, to weir, parked, level, q
        csv.push_str(&format!(
            "{t},{},{x1},0.6,20,8,{y2},{},52,{y2},{},0,30,10\n",
            x1 - 60.0,
            x1 - 60.0 + 5.0,
            115.0 - x1
        ));
    }
    std::fs::write(spec.dir.join("jump.csv"), csv).unwrap();
    let s = mpslab::studies::hydraulic_jump::report::render(&sweep.out, &sweep.report).unwrap();
    assert_eq!(s.runs, 1);
    let c = &s.combinations[0];
    assert_eq!(c.rms_x1.n, 1);
    assert!(c.rms_x1.mean < 1e-12 && c.rms_y2.mean < 1e-12, "{c:?}");
    let md = std::fs::read_to_string(sweep.report.join("README.md")).unwrap();
    for section in [
        "## 1. What ran",
        "## 2. Toe position",
        "## 3. Accuracy",
        "## 4. What accuracy costs in time",
        "## 5. Pressure snapshots",
        "## 6. Resolution study",
        "## 7. The sluice-gate jet",
    ] {
        assert!(md.contains(section), "missing {section}");
    }
    assert!(md.contains("| *López et al. (2010) SPH (published)* | 10, 18, 32 | – | 7.4 | 7.8 %"));
    for f in [
        "x1_h32.svg",
        "y2_h32.svg",
        "cost_accuracy_x1.svg",
        "results.csv",
    ] {
        assert!(sweep.report.join(f).exists(), "missing {f}");
    }
    let results = std::fs::read_to_string(sweep.report.join("results.csv")).unwrap();
    assert!(
        results
            .lines()
            .any(|l| l.starts_with("rms,fast,32,0.5,0.2,false,,exp,NaN,dx1_m,0")),
        "{}",
        &results[..400.min(results.len())]
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// Guards the ensembles: members differ only by their perturbation seed,
/// which is recorded; they give different (but close) results, and the
/// report gives the spread over them.
#[test]
fn an_ensemble_runs_seeded_members_and_reports_their_spread() {
    let dir = tmp("ensemble");
    let mut sweep = tiny_sweep(&dir);
    sweep.variants.truncate(1);
    sweep.cases = vec![10.0];
    sweep.ensemble = 3;
    sweep.end_time = 1.0;
    let specs = harness::expand(&sweep).unwrap();
    assert_eq!(specs.len(), 3);
    let mut finals = Vec::new();
    for (k, s) in specs.iter().enumerate() {
        assert_eq!(s.member, Some(k as u32 + 1));
        assert!(s.id.ends_with(&format!("__e{}", k + 1)), "{}", s.id);
        harness::run_spec(&sweep, s, false).unwrap();
        let rec: mpslab::run::record::RunRecord =
            serde_json::from_str(&std::fs::read_to_string(s.dir.join("run.json")).unwrap())
                .unwrap();
        let p = rec
            .scene
            .perturbation
            .expect("the member's perturbation is recorded");
        assert_eq!(p.seed, k as u64 + 1);
        assert_eq!(p.amplitude, 1e-6);
        finals.push(std::fs::read_to_string(s.dir.join("probes.csv")).unwrap());
    }
    assert!(
        finals[0] != finals[1] && finals[1] != finals[2],
        "members ran identically"
    );
    let s = mpslab::studies::hydraulic_jump::report::render(&sweep.out, &sweep.report).unwrap();
    assert_eq!(s.runs, 3);
    assert_eq!(s.combinations[0].members, 3);
    assert_eq!(s.combinations[0].wall_seconds.n, 3);
    let md = std::fs::read_to_string(sweep.report.join("README.md")).unwrap();
    assert!(
        md.contains("Ensembles: each combination and case ran as 3 members"),
        "{md}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// Guards the Courant axis: each number is its own run and its own
/// combination in the report (named with its C, and in its own column of
/// results.csv), a larger C takes fewer steps over the same simulated time,
/// and the variant table lists the shared variant once.
#[test]
fn a_courant_axis_gives_one_combination_per_number() {
    let dir = tmp("courant");
    let mut sweep = tiny_sweep(&dir);
    sweep.variants.truncate(1);
    sweep.cases = vec![10.0];
    sweep.courant = vec![0.1, 0.3];
    let specs = harness::expand(&sweep).unwrap();
    assert_eq!(specs.len(), 2);
    let mut steps = Vec::new();
    for s in &specs {
        harness::run_spec(&sweep, s, false).unwrap();
        let rec: mpslab::run::record::RunRecord =
            serde_json::from_str(&std::fs::read_to_string(s.dir.join("run.json")).unwrap())
                .unwrap();
        assert_eq!(rec.scene.time_step.courant(), s.courant);
        steps.push(rec.steps);
    }
    assert!(
        steps[1] < steps[0],
        "C = 0.3 took {} steps, C = 0.1 {}",
        steps[1],
        steps[0]
    );
    let s = mpslab::studies::hydraulic_jump::report::render(&sweep.out, &sweep.report).unwrap();
    let labels: Vec<String> = s.combinations.iter().map(|c| c.label()).collect();
    assert_eq!(labels, ["fast C=0.1 l0=0.5", "fast C=0.3 l0=0.5"]);
    // The tidy CSV keeps the two axes apart: the variant's name, and the
    // Courant number in its own column.
    let csv = std::fs::read_to_string(sweep.report.join("results.csv")).unwrap();
    for c in ["0.1", "0.3"] {
        assert!(
            csv.lines()
                .any(|l| l.starts_with(&format!("rms,fast,10,0.5,{c},false,"))),
            "no rms row of fast at C = {c}"
        );
    }
    assert!(
        !csv.contains("C="),
        "a Courant number in the variant column"
    );
    let md = std::fs::read_to_string(sweep.report.join("README.md")).unwrap();
    assert!(
        md.contains("| setting | fast |\n"),
        "the variant table lists fast once"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// Regression: outflow removing particles and constant head adding them in
/// the same end-of-step stage once indexed past the removal mask (a panic).
/// A coarse run long enough for water to leave over the weir while the
/// reservoir is refilled.
#[test]
fn outflow_and_constant_head_in_the_same_step() {
    let cfg = jump_scene(&["l0=0.5", "end_time=9.0", "effects.constant_head={}"]);
    let scene = Scene::build(&cfg).unwrap();
    let v = variant_file(&format!("{ROOT}/variants/fast.toml"), &[]);
    let r = run::run(&scene, "s", &v, "v", &RunOptions::default(), &mut []).unwrap();
    let c = r.record.counters;
    assert!(
        c.added > 0 && c.removed > 0,
        "added {} removed {}",
        c.added,
        c.removed
    );
    let p = &r.sim.particles;
    assert_eq!(
        p.count(Kind::Fluid),
        r.record.initial_particles.fluid + c.added as usize - c.removed as usize
    );
}

/// Every sweep file in `scenes/sweeps/` loads, and the variant files it
/// names exist.
#[test]
fn every_sweep_file_loads() {
    let dir = Path::new(ROOT).join("scenes/sweeps");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            let s = SweepConfig::load(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            for v in &s.variants {
                assert!(
                    Path::new(ROOT).join(v).exists(),
                    "{}: {}",
                    p.display(),
                    v.display()
                );
            }
            n += 1;
        }
    }
    assert!(n >= 4, "{n} sweep files");
}

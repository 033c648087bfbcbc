//! Only the effects a scene names run: an effect that is not named is never
//! called (no timer entry, not built), and naming it changes the result.
mod common;
use common::*;
use mpslab::particles::Kind;

fn run(text: &str, sets: &[&str], steps: usize) -> mpslab::sim::Simulation {
    let s = scene(text, sets);
    let mut sim = sim(&s, &variant(VARIANT_STD));
    for _ in 0..steps {
        sim.step().unwrap();
    }
    sim
}

fn stage_calls(sim: &mpslab::sim::Simulation, name: &str) -> u64 {
    sim.timers.get(name).map(|t| t.calls).unwrap_or(0)
}

/// Guards the gravity effect.
#[test]
fn gravity_runs_only_when_named_and_moves_the_fluid() {
    let with = run(TANK, &[], 20);
    let without = run(&TANK.replace("gravity = {}", ""), &[], 20);
    assert_eq!(stage_calls(&with, "gravity"), 20);
    assert_eq!(stage_calls(&without, "gravity"), 0);
    assert!(without.effects().iter().all(|e| e.name() != "gravity"));
    // Without gravity nothing drives the still tank: it stays exactly at rest.
    let speed = without.max_fluid_speed();
    assert_eq!(speed, 0.0);
    assert!(with.max_fluid_speed() > 0.0);
}

const SHEAR: &str = r#"
name = "shear"
l0 = 0.02
end_time = 1.0
[time_step]
kind = "fixed"
dt = 1e-3
[fluid]
viscosity = 1e-2
[effects]
viscosity = {}
[geometry]
kind = "blocks"
domain = { min = [-0.08, -0.08], max = [0.48, 0.6] }
fluid = [ { min = [0.0, 0.0], max = [0.4, 0.2], velocity = [0.1, 0.0] } ]
wall = [ { min = [-0.08, -0.08], max = [0.48, 0.0] } ]
"#;

/// Guards the viscosity effect: a layer sliding over a no-slip floor slows
/// down only when viscosity is named.
#[test]
fn viscosity_runs_only_when_named_and_slows_a_sliding_layer() {
    let with = run(SHEAR, &[], 30);
    let without = run(&SHEAR.replace("viscosity = {}", ""), &[], 30);
    assert_eq!(stage_calls(&with, "viscosity"), 30);
    assert_eq!(stage_calls(&without, "viscosity"), 0);
    let mean_u = |s: &mpslab::sim::Simulation| {
        let v: Vec<f64> = (0..s.particles.len())
            .filter(|&i| s.particles.kind[i] == Kind::Fluid)
            .map(|i| s.particles.vel[i][0])
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    assert!(
        mean_u(&with) < mean_u(&without) - 1e-4,
        "{} vs {}",
        mean_u(&with),
        mean_u(&without)
    );
}

const DROP: &str = r#"
name = "drop"
l0 = 0.02
end_time = 1.0
[time_step]
kind = "fixed"
dt = 1e-3
[effects]
gravity = {}
collision = {}
[geometry]
kind = "blocks"
domain = { min = [-0.2, -0.1], max = [0.2, 0.4] }
fluid = [ { min = [-0.02, 0.06], max = [0.02, 0.1], velocity = [0.0, -2.0] } ]
wall = [ { min = [-0.2, -0.08], max = [0.2, 0.0] } ]
"#;

/// Guards the collision effect: a four-particle drop thrown at a floor has
/// no pressure to hold it off (all its particles are free-surface, p = 0),
/// so pairs come closer than 0.5 l0 unless the collision model acts.
/// 80 steps of `scene_text` with `variant_text`, and the most particle
/// pairs closer than 0.5 l0 seen after any step.
fn run_close(scene_text: &str, variant_text: &str) -> (mpslab::sim::Simulation, usize) {
    let mut sim = sim(&scene(scene_text, &[]), &variant(variant_text));
    let mut worst = 0;
    for _ in 0..80 {
        sim.step().unwrap();
        worst = worst.max(sim.close_pairs(0.5));
    }
    (sim, worst)
}

#[test]
fn collision_runs_only_when_named_and_keeps_pairs_apart() {
    let (with, close_with) = run_close(DROP, VARIANT_STD);
    let (without, close_without) = run_close(&DROP.replace("collision = {}", ""), VARIANT_STD);
    assert_eq!(stage_calls(&with, "collision"), 80);
    assert_eq!(stage_calls(&without, "collision"), 0);
    assert_eq!(close_with, 0);
    assert!(close_without > 0);
    assert!(max_abs_diff(&with.particles.pos, &without.particles.pos) > 0.0);
}

/// A variant's `stabilisation = dynamic` carries out a scene's `collision`
/// with DS (Tsuruta et al. 2013) instead of the textbook model; a scene that
/// does not name collision runs neither, whatever the variant says.
#[test]
fn dynamic_stabilisation_replaces_collision_only_where_the_scene_names_it() {
    let ds = format!("{VARIANT_STD}\n[stabilisation]\nkind = \"dynamic\"\n");
    let (with, close_with) = run_close(DROP, &ds);
    assert_eq!(stage_calls(&with, "dynamic_stabilisation"), 80);
    assert_eq!(stage_calls(&with, "collision"), 0);
    assert_eq!(
        close_with, 0,
        "DS keeps pairs beyond 0.8 l0, so beyond 0.5 l0"
    );
    let (without, _) = run_close(&DROP.replace("collision = {}", ""), &ds);
    assert_eq!(stage_calls(&without, "dynamic_stabilisation"), 0);
    assert_eq!(stage_calls(&without, "collision"), 0);
}

const DRAIN: &str = r#"
name = "drain"
l0 = 0.02
end_time = 1.0
[time_step]
kind = "fixed"
dt = 1e-3
[effects]
gravity = {}
outflow = { regions = [ { min = [-1.0, -1.0], max = [1.0, 0.05] } ] }
[geometry]
kind = "blocks"
domain = { min = [-0.4, -0.4], max = [0.6, 0.6] }
fluid = [ { min = [0.0, 0.1], max = [0.2, 0.3] } ]
"#;

/// Guards the outflow effect: a falling block reaching the region loses
/// particles, counted; without the effect the count is conserved.
#[test]
fn outflow_runs_only_when_named_and_removes_particles() {
    let with = run(DRAIN, &[], 150);
    let without = run(
        &DRAIN.replace(
            "outflow = { regions = [ { min = [-1.0, -1.0], max = [1.0, 0.05] } ] }",
            "",
        ),
        &[],
        150,
    );
    assert_eq!(stage_calls(&with, "outflow"), 150);
    assert_eq!(stage_calls(&without, "outflow"), 0);
    let n0 = 100;
    assert!(
        with.counters.removed > 0 && with.counters.removed < n0,
        "removed {}",
        with.counters.removed
    );
    assert_eq!(
        with.particles.count(Kind::Fluid) as u64 + with.counters.removed,
        n0
    );
    assert_eq!(without.particles.count(Kind::Fluid), n0 as usize);
}

/// A fluid block thrown upwards out of a short box.
const THROW: &str = r#"
name = "throw"
l0 = 0.02
end_time = 0.2
[time_step]
kind = "fixed"
dt = 1e-3
[effects]
gravity = {}
[geometry]
kind = "blocks"
domain = { min = [-0.08, -0.08], max = [0.48, 0.3] }
fluid = [ { min = [0.0, 0.0], max = [0.4, 0.1], velocity = [0.0, 3.0] } ]
wall = [ { min = [-0.08, -0.08], max = [0.48, 0.0] } ]
"#;

/// Guards open domain edges: the fluid that leaves through an open edge is
/// removed and counted, and the run goes on; through a closed one the run
/// stops, naming the particles.
#[test]
fn open_edges_remove_and_count_what_crosses_them_closed_edges_stop_the_run() {
    let v = variant(VARIANT_STD);
    let closed = scene(THROW, &[]);
    let mut sim_closed = sim(&closed, &v);
    let err = (0..200)
        .find_map(|_| sim_closed.step().err())
        .expect("crossing a closed edge stops the run");
    assert_eq!(err.error.kind(), "escaped", "{err}");
    assert!(err.to_string().contains("left the domain"), "{err}");

    let open = scene(
        &THROW.replace(
            "gravity = {}",
            "gravity = {}\nopen_edges = { edges = [\"top\"] }",
        ),
        &[],
    );
    let mut sim_open = sim(&open, &v);
    let fluid0 = sim_open.particles.count(Kind::Fluid);
    for _ in 0..200 {
        sim_open.step().unwrap();
    }
    let removed = sim_open.counters.removed;
    assert!(removed > 0, "nothing crossed the top");
    assert_eq!(
        sim_open.particles.count(Kind::Fluid) as u64 + removed,
        fluid0 as u64,
        "every fluid particle is either in the box or counted as removed"
    );
    assert_eq!(sim_open.removed_by, vec![("open_edges", removed)]);
    // Nothing is left above the open edge at the end of a step.
    assert!(sim_open
        .particles
        .pos
        .iter()
        .zip(&sim_open.particles.kind)
        .all(|(p, k)| *k != Kind::Fluid || p[1] <= 0.3));
}

const CHANNEL: &str = r#"
name = "channel"
l0 = 0.02
end_time = 1.0
[time_step]
kind = "courant"
courant = 0.2
dt_max = 2e-3
[effects]
gravity = {}
open_channel = {}
open_edges = { edges = ["left", "top"] }
[geometry]
kind = "classical_jump"
y1 = 0.1
froude = 2.0
upstream = 10.0
downstream = 4.0
"#;

/// Guards the open channel's buffers: the inflow is a conveyor whose
/// discharge is exact (every column that crosses the face becomes fluid, so
/// after time t exactly the columns within V1 t of the face have entered,
/// give or take the one crossing at that moment); the outflow buffer moves
/// at q / y_t; every fluid particle entering or leaving is counted; and a
/// channel geometry without the effect, or the effect without a channel, is
/// refused before any work starts.
#[test]
fn open_channel_feeds_exactly_its_discharge_and_counts_what_it_drains() {
    use mpslab::geometry::ClassicalJumpGeometry;
    let cfg = scene(CHANNEL, &[]);
    let g = ClassicalJumpGeometry {
        y1: 0.1,
        froude: 2.0,
        upstream: 10.0,
        downstream: 4.0,
        ..Default::default()
    };
    let (l0, v1) = (0.02, g.v1());
    let u_out = g.discharge() / g.tailwater_level();
    let mut s = sim(&cfg, &variant(VARIANT_STD));
    let fluid0 = s.particles.count(Kind::Fluid) as u64;
    for _ in 0..300 {
        s.step().unwrap();
    }
    let rows = (g.y1 / l0).round() as u64;
    // Columns of the initial buffer start at -buffer + l0/2, so the k-th
    // crosses x = 0 after (k + ½) l0 / V1.
    let columns = (v1 * s.time / l0 - 0.5).floor() as u64 + 1;
    let added = s.counters.added;
    assert!(
        added == columns * rows || added == (columns - 1) * rows,
        "{added} particles entered, expected {} columns of {rows}",
        columns
    );
    let removed = s.counters.removed;
    assert!(removed > 0, "nothing left through the outflow");
    assert_eq!(
        s.particles.count(Kind::Fluid) as u64 + removed,
        fluid0 + added,
        "every fluid particle is in the channel or counted in or out"
    );
    let x_out = g.outflow_face();
    let p = &s.particles;
    for i in 0..p.len() {
        let (r, v) = (p.pos[i], p.vel[i]);
        match p.kind[i] {
            Kind::Fluid => assert!(r[0] < x_out, "fluid beyond the outflow face at {r:?}"),
            Kind::Wall if r[1] > 0.0 && r[0] < 0.0 => {
                assert_eq!(v, [v1, 0.0], "inflow buffer particle at {r:?}")
            }
            Kind::Wall if r[1] > 0.0 => {
                assert!(r[0] >= x_out, "buffer particle inside the channel at {r:?}");
                assert_eq!(v, [u_out, 0.0], "outflow buffer particle at {r:?}")
            }
            _ => {}
        }
    }

    let without = scene(&CHANNEL.replace("open_channel = {}", ""), &[]);
    let e = mpslab::scene::Scene::build(&without).unwrap_err();
    assert_eq!(e.field, "effects.open_channel", "{e:?}");
    let misplaced = scene(
        &TANK.replace("gravity = {}", "gravity = {}\nopen_channel = {}"),
        &[],
    );
    let e = mpslab::scene::Scene::build(&misplaced).unwrap_err();
    assert_eq!(e.field, "effects.open_channel", "{e:?}");
}

/// Guards `open_channel.remove_backflow`: a fluid particle upstream of the
/// inflow face is removed and counted with the outflow when it is set, and
/// kept (the default) when it is not.
#[test]
fn backflow_past_the_inflow_face_is_removed_only_when_asked() {
    for remove in [false, true] {
        let text = CHANNEL.replace(
            "open_channel = {}",
            &format!("open_channel = {{ remove_backflow = {remove} }}"),
        );
        let mut s = sim(&scene(&text, &[]), &variant(VARIANT_STD));
        let id = s.particles.id.iter().max().unwrap() + 1;
        // Above the inflow buffer (rows up to y1 = 0.1), moving upstream.
        s.particles
            .push_with_id([-0.05, 0.15], [-0.5, 0.0], Kind::Fluid, id);
        s.step().unwrap();
        let kept = s.particles.id.contains(&id);
        assert_eq!(kept, !remove, "remove_backflow = {remove}");
        let counted = s
            .removed_by
            .iter()
            .find(|(n, _)| *n == "open_channel")
            .map_or(0, |(_, c)| *c);
        assert_eq!(counted > 0, remove, "removals counted: {:?}", s.removed_by);
    }
}

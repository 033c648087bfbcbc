//! Time the pieces of the pressure solve on a real matrix from a checkpoint.
//! Usage: solver_profile CHECKPOINT SCENE VARIANT [KEY=VALUE ...] (also times the
//! candidate build and the pair refresh on that state). ONLY_FACTORISE=RANGES
//! times the IC(0) factorisation alone; ONLY_DIC=1 the DIC one with drop 0.25
//! (the peer variant's preconditioner)
use mpslab::config::{load_scene, load_variant, Override};
use mpslab::io::checkpoint::Checkpoint;
use mpslab::linsolve::{CsrMatrix, Ic0};
use mpslab::scene::Scene;
use mpslab::sim::Simulation;
use std::path::Path;
use std::time::Instant;

fn time<R>(reps: usize, mut f: impl FnMut() -> R) -> f64 {
    let t = Instant::now();
    for _ in 0..reps {
        std::hint::black_box(f());
    }
    1e3 * t.elapsed().as_secs_f64() / reps as f64
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    // Arguments after the third are overrides (`scene.geometry.h0=32`).
    let sets: Vec<Override> = a[4..].iter().map(|s| Override::parse(s).unwrap()).collect();
    let scene = load_scene(Path::new(&a[2]), &sets).unwrap();
    let variant = load_variant(Path::new(&a[3]), &sets).unwrap();
    let ck = Checkpoint::read(Path::new(&a[1])).unwrap();
    let built = Scene::build(&scene).unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(rayon::current_num_threads())
        .build()
        .unwrap();
    pool.install(|| {
        let mut sim = Simulation::new(&built, &variant);
        sim.restore(&ck);
        sim.step().unwrap();
        let (m, b) = sim.pressure_system();
        let (m, b): (CsrMatrix, Vec<f64>) = (m.clone(), b.to_vec());
        let x = vec![1.0; m.n];
        let mut y = vec![0.0; m.n];
        println!(
            "n {} nnz {} threads {}",
            m.n,
            m.nnz(),
            rayon::current_num_threads()
        );
        println!(
            "candidates    {:.3} ms",
            time(50, || sim.bench_neighbour_search())
        );
        println!("pair refresh  {:.3} ms", time(50, || sim.bench_weights()));
        if std::env::var("ONLY_DIC").is_ok() {
            let cut: Vec<f64> = (0..m.n).map(|i| 0.25 * m.max_off_diagonal(i)).collect();
            let mut ic = Ic0::with_factor(mpslab::linsolve::Factor::Dic);
            for _ in 0..3 {
                println!(
                    "dic factorise {:.3} ms",
                    time(200, || ic.factorise_dropped(&m, 2, Some(&cut)).unwrap())
                );
            }
            return;
        }
        if std::env::var("ONLY_FACTORISE").is_ok() {
            let mut ic = Ic0::default();
            println!(
                "ic0 factorise {:.3} ms",
                time(100, || ic
                    .factorise(
                        &m,
                        std::env::var("ONLY_FACTORISE").unwrap().parse().unwrap()
                    )
                    .unwrap())
            );
            return;
        }
        println!(
            "spmv          {:.3} ms",
            time(200, || m.mul_vec(&x, &mut y))
        );
        println!(
            "dot           {:.4} ms",
            time(2000, || mpslab::par::dot(&x, &y))
        );
        for blocks in [1, 2, 4] {
            let mut ic = Ic0::default();
            println!(
                "ic0 factorise {:.3} ms (blocks {blocks}, separator {} rows)",
                time(10, || ic.factorise(&m, blocks).unwrap()),
                ic.separator_len()
            );
            println!(
                "ic0 apply     {:.3} ms (blocks {blocks})",
                time(200, || ic.apply(&b, &mut y))
            );
        }
        // Medians over repeated cold solves (warm buffers), robust to the
        // machine's noise bursts.
        let reps = 40;
        let (mut setup, mut solve) = (Vec::new(), Vec::new());
        let mut s = variant.pressure.solver.build();
        let mut iterations = 0;
        for _ in 0..reps {
            let mut xx = vec![0.0; m.n];
            let st = s.solve(&m, &b, &mut xx).unwrap();
            iterations = st.iterations;
            setup.push(1e3 * st.setup_seconds);
            solve.push(1e3 * st.solve_seconds);
        }
        let med = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        println!(
            "{} cold: {iterations} it, setup {:.3} ms, solve {:.3} ms (medians of {reps})",
            s.name(),
            med(&mut setup),
            med(&mut solve)
        );
    });
}

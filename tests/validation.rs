//! Fast versions of the validation cases and hard cases of
//! `mpslab validate` (which runs them in full and writes
//! `reports/validation/`). Each test compares against an analytic solution
//! or published data (the references are in `src/validation/reference.rs`
//! and `analytic.rs`, with their sources) and says why its tolerance is
//! what it is.
use mpslab::config::scene::Lattice;
use mpslab::config::{load_variant, Override, VariantConfig};
use mpslab::math::{Real, STANDARD_GRAVITY};
use mpslab::particles::Kind;
use mpslab::studies::spread::Spread;
use mpslab::studies::validation::{self as cases, Flow, RunInfo};

fn variant(name: &str, sets: &[&str]) -> VariantConfig {
    let o: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    let path = format!("{}/variants/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    load_variant(std::path::Path::new(&path), &o).unwrap()
}

/// `textbook` with the viscosity scheme replaced (mirror walls).
fn viscosity_variant(scheme: &str, wall: &str) -> VariantConfig {
    let mut v = variant("textbook", &[]);
    v.viscosity = toml::from_str(&format!(
        "kind = \"{scheme}\"\nwall = {{ kind = \"{wall}\" }}\n"
    ))
    .unwrap();
    v.name = format!("{scheme}/{wall}");
    v
}

/// The run completed, and every fluid particle is either still there or
/// was removed by an effect that counts it.
fn assert_completed_without_loss(what: &str, r: &RunInfo) {
    assert!(r.diverged.is_none(), "{what}: diverged: {:?}", r.diverged);
    assert_eq!(
        r.fluid_end as u64 + r.removed,
        r.fluid_start as u64,
        "{what}: fluid particles lost"
    );
}

/// The stability criteria of the validation issue, for one finished run.
/// The cap on pairs closer than 0.5 l0 is per run, a few times what the run
/// measured (impacts make a few transiently; a collapsing lattice, hundreds).
fn assert_stable(what: &str, r: &RunInfo, close_cap: usize) {
    assert_completed_without_loss(what, r);
    // A centre up to half a spacing behind the face sits in the wall's
    // surface layer (whose centres are at 0.5 l0); beyond that it went through.
    assert!(
        r.max_penetration < 0.5,
        "{what}: {} fluid particles behind a wall face, deepest {:.2} l0",
        r.inside_walls,
        r.max_penetration
    );
    assert!(
        r.max_close_pairs <= close_cap,
        "{what}: {} pairs closer than 0.5 l0 (cap {close_cap})",
        r.max_close_pairs
    );
    println!(
        "{what}: {} steps, {} close pairs, {} behind a face (deepest {:.2} l0), {:.1} s",
        r.steps, r.max_close_pairs, r.inside_walls, r.max_penetration, r.wall_seconds
    );
}

// ------------------------------------------------------------------ viscous

/// Guards both viscosity schemes against the analytic transient series of
/// plane Poiseuille and Couette flow (Morris, Fox & Zhu 1997 setup, 20
/// particles across a 1 mm gap). Tolerances are the targets (steady
/// ≤ 2 %, transient ≤ 5 %); measured ≤ 0.8 % with mirror walls, while the
/// textbook's prescribed wall velocity gives 9–15 %, so they catch a wall
/// model or scheme regression. Crank–Nicolson runs at ≈ 5× the explicit
/// stability limit to show it stays stable and accurate there.
#[test]
fn plane_flows_match_the_series_solution() {
    let times = [0.05, 0.1, 0.2, 0.4, 1.0];
    for flow in [Flow::Poiseuille, Flow::Couette] {
        for (scheme, dt) in [("explicit", 1e-3), ("crank_nicolson", 7.5e-3)] {
            let v = viscosity_variant(scheme, "mirror");
            let r = cases::viscous(flow, &v, dt, &times, &[]).unwrap();
            let what = format!("{flow:?} {scheme} dt = {dt}");
            assert!(r.run.diverged.is_none(), "{what}: {:?}", r.run.diverged);
            println!(
                "{what}: stability number {:.2}, transient {:.3} %, steady {:.3} %, {} steps",
                r.stability_number,
                100.0 * r.transient_error,
                100.0 * r.steady_error,
                r.run.steps
            );
            assert!(r.particles_across >= 20, "{what}");
            assert!(r.steady_error <= 0.02, "{what}: steady {}", r.steady_error);
            assert!(
                r.transient_error <= 0.05,
                "{what}: transient {}",
                r.transient_error
            );
            if scheme == "crank_nicolson" {
                assert!(
                    r.stability_number > 3.0,
                    "{what}: not beyond the explicit limit"
                );
            }
        }
    }
}

/// Guards the explicit scheme's stability limit: at 5× the limit the
/// `refuse` policy stops the run at its first step, before moving any
/// particle, and the record says why.
#[test]
fn explicit_viscosity_beyond_its_limit_is_refused() {
    let v = viscosity_variant("explicit", "mirror");
    let r = cases::viscous(Flow::Couette, &v, 7.5e-3, &[0.05], &[]).unwrap();
    let why = r.run.diverged.expect("the run should have been refused");
    assert_eq!(r.run.steps, 0);
    assert!(why.contains("explicit viscosity is unstable"), "{why}");
}

// -------------------------------------------------------------- hydrostatic

/// Guards the hydrostatic pressure against p = ρ g (H − l0/2 − y) in a 1 m
/// tank at 20 layers (the issue asks for 40 where affordable; 20 keeps CI
/// short, and the full report runs 20–40). `wendland_wide` (all radii
/// 3.1 l0) meets the pressure targets (mean ≤ 2 %, σp/(ρgH) ≤ 10 %, the
/// issue's; measured 1.4 % and 4.3 %), as does `fast_symmetric` (tested
/// below). The issue sets no target for the profile's L2 error; 15 % guards
/// the measured 10.3 % (dominated by the surface layer, where p = 0 is
/// imposed). On this square lattice the speed target of 1e-2 √(gH) is
/// missed by every variant (measured 0.42 here: the minimum-pressure
/// gradient lets the whole tank gain kinetic energy, fastest at the free
/// surface; see the report; the hexagonal lattice with the symmetric
/// gradient meets it, last test below); the bound of
/// 1 √(gH), below the free-fall speed from the full depth √2 √(gH), only
/// separates that from an ejected particle.
#[test]
fn hydrostatic_tank_keeps_the_hydrostatic_pressure() {
    let v = variant("wendland_wide", &[]);
    let h = cases::hydrostatic(&v, Lattice::Square, 0.05, 2.0, &[]).unwrap();
    println!(
        "mean {:.2} %, sigma {:.2} %, L2 {:.2} %, max speed {:.3}, flatness {:.2} l0",
        100.0 * h.bottom_mean_error,
        100.0 * h.bottom_sigma,
        100.0 * h.profile_l2,
        h.max_speed,
        h.flatness
    );
    assert_stable("hydrostatic wendland_wide", &h.run, h.run.fluid_start / 20);
    assert!(
        h.bottom_mean_error <= 0.02,
        "mean error {}",
        h.bottom_mean_error
    );
    assert!(h.bottom_sigma <= 0.10, "sigma {}", h.bottom_sigma);
    assert!(h.profile_l2 <= 0.15, "L2 {}", h.profile_l2);
    assert!(h.max_speed <= 1.0, "max speed {}", h.max_speed);
}

// ---------------------------------------------------------------- dam break

/// Guards the surge front of the Koshizuka & Oka (1996) dam break (l0 =
/// L/20) against Martin & Moyce (1952) and the original MPS curve, for
/// T ≤ 3. Bounds: the Ritter front 1 + 2T (exact for an ideal dam break, so
/// any excess is a bug); the 5 % with a time shift |ΔT| ≤ 0.2
/// against the experiment (measured 3.0–4.4 % across variants); 5 % against
/// Koshizuka & Oka's MPS (measured 0.8–4.5 %). Total energy may not rise
/// between samples by more than 0.5 % of the initial energy (closed box,
/// viscous fluid: it can only fall, apart from pressure-work noise).
#[test]
fn dam_break_front_matches_martin_moyce_and_stays_behind_ritter() {
    for name in ["textbook", "fast"] {
        let v = variant(name, &[]);
        let d = cases::dam_break("dam_break", &v, Some(0.146 / 20.0), Some(0.27), &[]).unwrap();
        let mm = d.vs_martin_moyce;
        let ko = d.vs_ko_mps.unwrap();
        println!(
            "{name}: vs M&M raw {:.2} %, shifted {:.2} % (ΔT {:+.3}), vs K&O MPS {:.2} %, Ritter excess {:.3}, energy rise {:.2e}",
            100.0 * mm.rms_raw,
            100.0 * mm.rms_shifted,
            mm.shift,
            100.0 * ko.rms_raw,
            d.ritter_excess,
            d.energy_rise
        );
        assert_stable(&format!("dam break {name}"), &d.run, 10);
        assert!(
            d.ritter_excess <= 0.0,
            "{name}: front beyond Ritter by {}",
            d.ritter_excess
        );
        assert!(mm.points >= 5, "{name}: too few reference points compared");
        assert!(mm.rms_shifted <= 0.05, "{name}: {mm:?}");
        assert!(ko.rms_raw <= 0.05, "{name}: {ko:?}");
        assert!(
            d.energy_rise <= 5e-3,
            "{name}: energy rose by {}",
            d.energy_rise
        );
    }
}

// --------------------------------------------------------------------- bore

/// A dam break onto a wet bed (h1/h0 = 0.3, l0 = h0/15, 2.5 s) against
/// Stoker's (1957) exact shallow-water solution: the bore's depth hm and
/// speed S within 5 % (the and the report's 3 % is for the finest
/// spacing, h0/40; at h0/15 the bore is only 9 particles deep and the depth
/// is read to ±l0/2 = ±5.6 % of hm). A bore driven by the wrong gravity, a
/// lost column or a solver that does not converge misses by far more:
/// S ∝ √g, and hm is set by the column's head.
///
/// The figures are ensemble means (the unperturbed run and four with
/// positions moved by 1e-6 l0, seeds 1–4): at this spacing one run's S
/// moved from −2.5 % to −6.1 % of Stoker's under a change of round-off
/// alone, so a single run would test the round-off, not the scheme.
#[test]
fn bore_on_a_wet_bed_matches_stoker() {
    let v = variant("fast", &[]);
    let mut errors = Vec::new();
    for seed in [None, Some(1), Some(2), Some(3), Some(4)] {
        let sets: Vec<String> = seed
            .map(|s| vec![format!("perturbation={{seed={s}}}")])
            .unwrap_or_default();
        let b = cases::bore(&v, 0.3, 1.0 / 15.0, &sets).unwrap();
        let (m, e, x) = (&b.measured, b.errors, b.exact);
        println!(
            "bore (seed {seed:?}): hm {:.4} (exact {:.4}, {:+.1} %), S {:.4} ({:.4}, {:+.1} %), um {:.4} ({:.4}, {:+.1} %), {} samples",
            m.depth,
            x.0,
            100.0 * e.0,
            m.speed,
            x.1,
            100.0 * e.1,
            m.velocity,
            x.2,
            100.0 * e.2,
            m.samples
        );
        // The front breaks onto the still water, so a few pairs meet closely
        // at the impact: at most 1 % of the fluid.
        assert_stable("bore", &b.run, b.run.fluid_start / 100);
        assert!(
            m.samples >= 20,
            "too few samples in the window: {}",
            m.samples
        );
        errors.push(e);
    }
    let depth = Spread::of(errors.iter().map(|e| e.0));
    let speed = Spread::of(errors.iter().map(|e| e.1));
    println!(
        "bore ensemble of {}: depth {:+.1} ± {:.1} %, speed {:+.1} ± {:.1} %",
        errors.len(),
        100.0 * depth.mean,
        100.0 * depth.sd,
        100.0 * speed.mean,
        100.0 * speed.sd
    );
    // Spread counts finite values only: a member that read NaN fails here.
    assert!(
        depth.n == errors.len() && speed.n == errors.len(),
        "a member's bore reading is not finite: {errors:?}"
    );
    let (depth, speed) = (depth.mean, speed.mean);
    assert!(depth.abs() <= 0.05, "bore depth off Stoker by {depth:+.3}");
    assert!(speed.abs() <= 0.05, "bore speed off Stoker by {speed:+.3}");
}

// --------------------------------------------------------------------- drop

/// Guards against gravity-free drifts: a square drop in free fall keeps its
/// centre of mass on the discrete ballistic path (the same symplectic Euler
/// update u += g Δt, y += u Δt with the run's own Δt sequence) until
/// impact, and does not move sideways. The falling lattice keeps its number
/// density, so pressures stay zero and nothing but gravity may act: the
/// bound is 1e-6 l0 over 0.2 s (measured 3e-13 l0, round-off); any spurious
/// force, or gravity applied twice, shows up orders of magnitude above it.
/// The discrete path itself must lie within ½ g t Δt_max of y0 − ½ g t²
/// (the first-order lag of the update).
#[test]
fn free_falling_drop_follows_the_ballistic_path() {
    let v = variant("fast", &[]);
    let s = cases::build("drop", &[]).unwrap();
    let mut sim = mpslab::sim::Simulation::new(&s, &v);
    let l0 = sim.constants.l0;
    let centre = |sim: &mpslab::sim::Simulation| {
        let p = &sim.particles;
        let (mut c, mut n) = ([0.0, 0.0], 0.0);
        for i in (0..p.len()).filter(|&i| p.kind[i] == Kind::Fluid) {
            c[0] += p.pos[i][0];
            c[1] += p.pos[i][1];
            n += 1.0;
        }
        [c[0] / n, c[1] / n]
    };
    let c0 = centre(&sim);
    let (mut y, mut u): (Real, Real) = (c0[1], 0.0);
    let (mut worst, mut dt_max): (Real, Real) = (0.0, 0.0);
    while sim.time < 0.2 {
        let r = sim.step().unwrap();
        dt_max = dt_max.max(r.dt);
        u -= STANDARD_GRAVITY * r.dt;
        y += u * r.dt;
        let c = centre(&sim);
        worst = worst.max((c[1] - y).abs()).max((c[0] - c0[0]).abs());
    }
    let exact = c0[1] - 0.5 * STANDARD_GRAVITY * sim.time * sim.time;
    println!(
        "worst drift {:.2e} l0; discrete vs exact ballistic at t = {:.3}: {:.2e} l0",
        worst / l0,
        sim.time,
        (y - exact) / l0
    );
    assert!(
        worst <= 1e-6 * l0,
        "centre of mass drifted {:.3e} l0",
        worst / l0
    );
    let lag = 0.5 * STANDARD_GRAVITY * sim.time * dt_max;
    assert!(
        (y - exact).abs() <= lag * (1.0 + 1e-9),
        "discrete path off by {} m (bound {lag})",
        y - exact
    );
}

// -------------------------------------------------------------- hard cases

/// Guards the drop's impact on a floor and the splash: the run completes,
/// no fluid goes through the floor, and every particle is accounted for
/// (the splash sheets running off the floor's ends are removed by outflow).
/// `fast_symmetric` and `hs_symmetric_gc` get through the impact only by
/// redoing its steps at a smaller Δt (without the retries the first stops
/// at the impact on the Courant limit and the second ejects particles
/// through the top of the domain): the test also asks that they did.
#[test]
fn drop_hitting_a_floor_stays_stable() {
    let s = cases::build("drop", &[]).unwrap();
    for name in ["fast", "textbook", "fast_symmetric", "hs_symmetric_gc"] {
        let r = cases::stability_run(&s, &variant(name, &[])).unwrap();
        assert_stable(&format!("drop {name}"), &r, 20);
        if name.contains("symmetric") {
            assert!(r.rejected_steps > 0, "drop {name}: no step was redone");
        }
    }
}

/// Guards the fastest jet of the mission: a 32 m column through the 1 m
/// opening (l0 = 0.25, ≈ 25 m/s) to 3 s, with each linear solver and each
/// free-surface detector (the `fast` variant with one axis swapped).
///
/// The neighbour-count detector is held to less than the rest: no
/// divergence and no particle lost, but not the wall-penetration bound.
/// Its deepest particle behind a wall face depends on round-off. Over six
/// runs differing by 1e-6 l0 in the initial positions (the unperturbed one
/// and seeds 1–5, December 2026, at 7d672c0) it measured 0.51, 0.22, 0.23,
/// 0.60, 0.33 and 0.18 l0, so 2 of 6 go beyond the 0.5 l0 that the other
/// configurations keep with a wide margin (0.08–0.11 l0). Before the
/// solver's sums were reordered (77f4084) the same six gave 0.09, 0.31,
/// 0.21, 0.56, 0.18 and 0.32 l0: the unperturbed run passed by luck. The
/// validation report's hard cases show the same for `neighbour_count_cg`
/// (0.27–0.61 l0 over its five members).
/// A single run's pass or fail against 0.5 l0 would say nothing about the
/// detector; the miss is the finding.
#[test]
fn jet_from_a_32_m_column_stays_stable_with_each_solver_and_detector() {
    let s = cases::build(
        "hydraulic_jump",
        &[
            "geometry.h0=32".into(),
            "l0=0.25".into(),
            "end_time=3".into(),
        ],
    )
    .unwrap();
    let mut runs = vec![("fast".to_string(), variant("fast", &[]))];
    for solver in ["kind = \"cholesky\"", "kind = \"cg\"\nrel_tol = 1e-8"] {
        let mut v = variant("fast", &[]);
        v.pressure.solver = toml::from_str(solver).unwrap();
        runs.push((format!("fast, pressure solver {solver}"), v));
    }
    // `fast` with the free-surface detector `kind`.
    let with_detector = |kind: &str| {
        let mut v = variant("fast", &[]);
        v.free_surface = toml::from_str(&format!("kind = \"{kind}\"")).unwrap();
        v
    };
    runs.push((
        "fast, free surface asymmetry".to_string(),
        with_detector("asymmetry"),
    ));
    for (what, v) in &runs {
        let r = cases::stability_run(&s, v).unwrap();
        assert_stable(&format!("jet {what}"), &r, 20);
    }
    let r = cases::stability_run(&s, &with_detector("neighbour_count")).unwrap();
    let what = "jet fast, free surface neighbour_count";
    assert_completed_without_loss(what, &r);
    println!(
        "{what}: {} steps, {} behind a face (deepest {:.2} l0, not bounded here)",
        r.steps, r.inside_walls, r.max_penetration
    );
}

/// Guards the long still-water run (4000 steps at l0 = 0.05): no particle
/// through a wall, none lost, no collapse of the lattice, with the 3.1 l0
/// radii that keep still water still. Close pairs: measured 16 of 400
/// particles; a collapsing lattice gives hundreds,
/// so the cap is 5 % of the fluid particles.
#[test]
fn long_hydrostatic_run_stays_bounded() {
    let s = cases::build("hydrostatic", &["l0=0.05".into(), "end_time=4".into()]).unwrap();
    let r = cases::stability_run(&s, &variant("wendland_wide", &[])).unwrap();
    assert!(r.steps >= 4000, "only {} steps", r.steps);
    assert_stable("long hydrostatic wendland_wide", &r, r.fluid_start / 20);
}

/// Guards the dam break's impact on the far wall and the plunging jet that
/// follows, to T = t √(2g/L) ≈ 8 (t = 0.69 s), with the variants that pass
/// it (`seed`: ICCG and Crank–Nicolson; `inviscid_asymmetry`: Cholesky and
/// the asymmetry detector). `fast`, `textbook` and `wendland_wide` eject a
/// single particle to the domain's top at t = 0.57–0.67 s; the validation
/// report lists them as diverged.
#[test]
fn dam_break_impact_and_plunging_jet_stay_stable() {
    let s = cases::build("dam_break", &["end_time=0.69".into()]).unwrap();
    for name in ["seed", "inviscid_asymmetry"] {
        let r = cases::stability_run(&s, &variant(name, &[])).unwrap();
        assert_stable(&format!("dam break to T = 8, {name}"), &r, 20);
    }
}

/// Guards the energy balance of still water under the symmetric pressure
/// gradient (`fast_symmetric`, pair term p_i + p_j): after the settling
/// transient its RMS speed stays flat, where `fast` (the same variant with
/// the minimum-pressure pair term p_j − p̂_i) gains speed through the run.
/// Growth = mean RMS speed over 1.5–2 s / over 0.3–0.7 s, at 20 layers.
#[test]
fn symmetric_gradient_keeps_still_water_from_gaining_speed() {
    let growth = |name: &str| {
        let h = cases::hydrostatic(&variant(name, &[]), Lattice::Square, 0.05, 2.0, &[]).unwrap();
        assert!(h.run.diverged.is_none(), "{name}: {:?}", h.run.diverged);
        let mean = |a: f64, b: f64| {
            let v: Vec<f64> = h
                .speed_series
                .iter()
                .filter(|(t, _)| *t >= a && *t <= b)
                .map(|(_, u)| *u)
                .collect();
            v.iter().sum::<f64>() / v.len() as f64
        };
        let g = mean(1.5, 2.0) / mean(0.3, 0.7);
        println!(
            "{name}: RMS speed {:.4} → {:.4} √(gH), growth {g:.2}; σp/(ρgH) {:.2} %",
            mean(0.3, 0.7),
            mean(1.5, 2.0),
            100.0 * h.bottom_sigma
        );
        (g, h.bottom_sigma)
    };
    let (sym, sym_sigma) = growth("fast_symmetric");
    let (min, _) = growth("fast");
    // Measured: 1.18 (symmetric) and 9.4 (minimum). A flat RMS speed with
    // settling noise stays below 2; the minimum form's growth, which is what
    // makes this comparison worth a test, is kept above 4.
    assert!(sym <= 2.0, "fast_symmetric growth {sym}");
    assert!(min >= 4.0, "fast growth {min}");
    // The σ target (10 %), met by the symmetric form at 20 layers.
    assert!(sym_sigma <= 0.10, "fast_symmetric σ {sym_sigma}");
}

/// Guards still water at rest: started on the hexagonal lattice, the
/// symmetric gradient (`fast_symmetric`) keeps the tank within the issue's
/// speed target, max |u| ≤ 1e-2 √(gH) over 1–2 s at 23 rows (l0 = 0.05),
/// and each of the two choices alone does not: the same variant on the
/// square lattice, whose rows slide into each other's hollows under
/// pressure, and `fast` (minimum-pressure gradient, which feeds energy into
/// the tank) on the hexagonal lattice.
#[test]
fn hexagonal_lattice_with_symmetric_gradient_keeps_still_water_still() {
    let run = |name: &str, lattice: Lattice| {
        let h = cases::hydrostatic(&variant(name, &[]), lattice, 0.05, 2.0, &[]).unwrap();
        assert!(h.run.diverged.is_none(), "{name}: {:?}", h.run.diverged);
        println!(
            "{name} on {}: max {:.4}, RMS {:.4} √(gH); mean error {:.2} %, σ {:.3} %",
            lattice.name(),
            h.max_speed,
            h.rms_speed,
            100.0 * h.bottom_mean_error,
            100.0 * h.bottom_sigma
        );
        h
    };
    let still = run("fast_symmetric", Lattice::Hexagonal);
    // Measured 0.0077 and RMS 0.0011: the target itself, with the RMS kept
    // at a few times its measured value (a disturbance that moves the bulk).
    assert!(still.max_speed <= 1e-2, "max {}", still.max_speed);
    assert!(still.rms_speed <= 3e-3, "RMS {}", still.rms_speed);
    // σ measured 0.02 % (target 10 %; kept at 1 % so pressure noise of the
    // square lattice's size, 2.4 %, would fail). The time-mean error is a
    // first-order bias of the reference's H_eff (2.8 % here, 1.1 % at 40 rows
    // in the validation report): kept at 4 %.
    assert!(still.bottom_sigma <= 0.01, "σ {}", still.bottom_sigma);
    assert!(
        still.bottom_mean_error <= 0.04,
        "mean error {}",
        still.bottom_mean_error
    );
    // A number-density source holds the column at its static compression:
    // at rest the equation gives (n − n⁰)/n⁰ = αp/γ, so the band near the
    // floor (mean depth 0.95 H) and the middle band (0.5 H) should read
    // α ρ g (0.95 H)/γ and α ρ g (0.5 H)/γ, 4.7e-4 and 2.5e-4 here (measured
    // 7e-4 and 2e-4: the floor band's predicted positions crowd the wall).
    // 3e-4 guards the measurement: a band against the square lattice's n⁰
    // (20 % below the hexagonal one's for this kernel and radius) would
    // read −17 %, and the two bands would not differ as the pressure does.
    let v = variant("fast_symmetric", &[]);
    let gamma = v.pressure.source.view().density_weight().unwrap();
    let static_compression =
        |depth: Real| v.pressure.compressibility * 1000.0 * STANDARD_GRAVITY * depth / gamma;
    for (band, got, at) in [
        ("floor", still.density.floor, 0.95),
        ("middle", still.density.middle, 0.5),
    ] {
        let want = static_compression(at * still.depth);
        assert!(
            (got - want).abs() <= 3e-4,
            "{band} band n/n0 - 1 = {got:.2e}, static compression {want:.2e}"
        );
    }
    // Measured 0.26 (square lattice) and 0.36 (minimum gradient): each alone
    // moves at tens of times the target.
    let square = run("fast_symmetric", Lattice::Square);
    let minimum = run("fast", Lattice::Hexagonal);
    assert!(
        square.max_speed >= 0.05,
        "square lattice max {}",
        square.max_speed
    );
    assert!(
        minimum.max_speed >= 0.05,
        "minimum gradient max {}",
        minimum.max_speed
    );
}

// ------------------------------------------------------------ classical jump

/// A classical jump at Fr1 = 2 in the open channel (y1/l0 = 5, two
/// flushing times): the plateau behind the jump within 5 % of Bélanger's
/// y2 (the outflow holds the tailwater at y2*, so this guards the level
/// control and the inflow's discharge; the 3 % is for y1/l0 = 20),
/// the toe's drift within the 0.02 V1, and the buffers' mass
/// balance within 2 % over the settled half. A broken inflow (a wrong
/// discharge) or outflow (no level control) moves the plateau and the toe
/// far beyond these.
#[test]
fn classical_jump_at_froude_2_stands_at_belanger_depth() {
    use mpslab::studies::classical_jump::classical_jump;
    let v = variant("fast", &[]);
    let r = classical_jump(&v, 2.0, 5.0, 2.0, None, &[]).unwrap();
    let m = &r.measured;
    println!(
        "classical jump Fr1 = 2: y2/y2* {:.4} ± {:.4}, drift/V1 {:+.4}, mass {:+.4}, toe/y1 {:.2} ± {:.2}, {} samples, {:.1} s",
        r.y2_over_belanger(),
        m.y2.1 / r.y2_belanger,
        r.toe_drift_over_v1(),
        m.mass_imbalance,
        m.toe.0 / r.y1,
        m.toe.1 / r.y1,
        m.samples,
        r.run.wall_seconds
    );
    assert!(r.run.diverged.is_none(), "{:?}", r.run.diverged);
    assert!(m.samples >= 20, "too few settled samples: {}", m.samples);
    assert!(
        (r.y2_over_belanger() - 1.0).abs() <= 0.05,
        "y2/y2* = {}",
        r.y2_over_belanger()
    );
    assert!(
        r.toe_drift_over_v1().abs() <= 0.02,
        "drift/V1 = {}",
        r.toe_drift_over_v1()
    );
    assert!(
        m.mass_imbalance.abs() <= 0.02,
        "mass imbalance {}",
        m.mass_imbalance
    );
}

/// The classical-jump study's ensembles: the members of a row differ (the
/// perturbation acts), a finished run is kept and taken back unchanged by
/// the next call, and a run with another length or scene override is not
/// taken for it.
#[test]
fn classical_jump_members_differ_and_finished_runs_are_kept() {
    use mpslab::studies::classical_jump::report::{run, Execution, PlanRow};
    use std::sync::Mutex;
    let dir = std::env::temp_dir().join(format!("mpslab_cj_ensemble_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let plan = vec![PlanRow {
        variant: "fast".into(),
        froude: 2.0,
        y1_over_l0: 5.0,
        members: 2,
    }];
    let exec = Execution {
        jobs: 2,
        threads: 2,
        cache: Some(dir.join("runs")),
    };
    let report = dir.join("report");
    let log = Mutex::new(Vec::<String>::new());
    let study = |passes: Real, sets: &[String]| {
        log.lock().unwrap().clear();
        run(&report, &plan, passes, sets, &exec, &|m| {
            log.lock().unwrap().push(m.to_string())
        })
        .unwrap();
        let lines = log.lock().unwrap().clone();
        let count = |what: &str| lines.iter().filter(|l| l.contains(what)).count();
        (count(": running"), count(": kept from"))
    };
    assert_eq!(study(0.1, &[]), (2, 0));
    let samples = |m: u32| {
        std::fs::read_to_string(report.join(format!("runs/fast_fr2_y1l0_5_e{m}_samples.csv")))
            .unwrap()
    };
    let (first, second) = (samples(1), samples(2));
    assert_ne!(first, second, "the two members ran the same run");
    let results = std::fs::read_to_string(report.join("results.csv")).unwrap();
    // Taken back from the kept runs: nothing runs, the same report.
    assert_eq!(study(0.1, &[]), (0, 2));
    assert_eq!(samples(1), first);
    assert_eq!(
        std::fs::read_to_string(report.join("results.csv")).unwrap(),
        results
    );
    // Another length, or another scene override, is another run.
    assert_eq!(study(0.12, &[]), (2, 0));
    let sets = ["effects.open_channel.remove_backflow=false".to_string()];
    assert_eq!(study(0.12, &sets), (2, 0));
    assert_eq!(study(0.12, &sets), (0, 2));
    let _ = std::fs::remove_dir_all(&dir);
}

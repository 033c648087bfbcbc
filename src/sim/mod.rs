//! The semi-implicit MPS time step (Koshizuka & Oka 1996; the textbook code
//! of Koshizuka et al. 2018):
//!
//! 1. explicit predictor: body forces and viscosity give u*, r* = r + Δt u*;
//! 2. effects on the prediction (collision);
//! 3. number density n* and free-surface detection;
//! 4. pressure Poisson equation, solved implicitly;
//! 5. pressure gradient, correction of u and r; then end-of-step effects
//!    (outflow) and the divergence checks.

mod diagnostics;
mod error;
mod timers;

pub use error::{Culprit, Diverged, StepError};
pub use timers::{StageTimer, Timers};

use crate::config::variant::VariantConfig;
use crate::config::SceneConfig;
use crate::constants::Constants;
use crate::effects::{BuildContext, Effect, EffectContext, Stage};
use crate::free_surface::{self, FreeSurface, SurfaceInput};
use crate::kernel::{Kernel, KernelFn};
use crate::math::{Real, Vector};
use crate::neighbours::{CandidateList, Pairs, Rows, Space};
use crate::particles::{Kind, Particles, PermuteScratch};
use crate::pressure::{Gradient, PressureSolve, PressureStats, StartOfStep};
use crate::scene::Scene;
use crate::viscosity::{self, PredictorInput, Viscosity, ViscosityStats};
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

/// What one step did.
#[derive(Clone, Copy, Debug, Default)]
pub struct StepReport {
    pub dt: Real,
    /// u_max Δt / l0 at the end of the step.
    pub courant: Real,
    pub pressure: PressureStats,
    pub viscosity: Option<ViscosityStats>,
    pub removed: usize,
    pub rebuilt: bool,
    /// Times the step was redone at half the Δt (it ended above the retry
    /// threshold, `time_step.retry_above`).
    pub retries: u32,
}

/// Work counters of a run (for the record and for tests).
#[derive(Clone, Copy, Debug, Default, Serialize, serde::Deserialize, PartialEq)]
pub struct Counters {
    pub steps: u64,
    pub candidate_builds: u64,
    pub pair_refreshes: u64,
    pub sorts: u64,
    pub removed: u64,
    pub added: u64,
    /// Attempts redone at half the Δt because they ended above the retry
    /// threshold (`time_step.retry_above`, at most `time_step.retries` per step).
    #[serde(default)]
    pub rejected_steps: u64,
}

/// What the explicit predictor reads, from the simulation's fields (a free
/// function so that the caller can borrow the output buffer alongside).
fn predictor_input<'a>(
    pairs: &'a Pairs,
    particles: &'a Particles,
    force: &'a [Vector],
    constants: &Constants,
    dt: Real,
) -> PredictorInput<'a> {
    PredictorInput {
        pairs,
        kind: &particles.kind,
        vel: &particles.vel,
        force,
        dt,
        nu: constants.nu,
        laplacian_coef: constants.laplacian_coef,
        face: &particles.face,
        l0: constants.l0,
    }
}

/// Particles are re-sorted by cells of re_max + this many l0 on a side,
/// whatever the Verlet skin (0.3 was the skin's default when the order was
/// tied to it; keeping it keeps every earlier result bit for bit).
const SORT_CELL_SKIN: Real = 0.3;

/// The side of the sort cells, which the candidate list bins on too (its
/// rows then come out of the cell walk nearly sorted).
fn sort_cell(constants: &Constants) -> Real {
    constants.radii.max() + SORT_CELL_SKIN * constants.l0
}

/// A simulation in progress.
pub struct Simulation {
    pub constants: Constants,
    pub scene: SceneConfig,
    pub variant: VariantConfig,
    pub particles: Particles,
    pub space: Space,
    pub time: Real,
    pub step: u64,
    candidates: CandidateList,
    pub pairs: Pairs,
    /// Number density of the last pressure stage.
    pub n: Vec<Real>,
    /// Free-surface flags of the last pressure stage.
    pub surface: Vec<bool>,
    force: Vec<Vector>,
    vel_star: Vec<Vector>,
    free_surface: Box<dyn FreeSurface>,
    viscosity: Option<Box<dyn Viscosity>>,
    pressure: PressureSolve,
    gradient: Gradient,
    /// nᵏ and (Dn/Dt)ᵏ at the start of the step, for the sources that read
    /// them (empty otherwise).
    n_start: Vec<Real>,
    rate_start: Vec<Real>,
    shifts: Vec<Vector>,
    effects: Vec<Box<dyn Effect>>,
    candidates_valid: bool,
    /// The pair cache matches the current particle order (false after an outflow).
    pairs_current: bool,
    order: Vec<u32>,
    permute: PermuteScratch,
    remove: Vec<bool>,
    keep: Vec<bool>,
    /// The state at the start of the step, for a redone step.
    step_start: crate::particles::StepStart,
    pub timers: Timers,
    pub counters: Counters,
    /// Fluid particles each effect removed since the start (or the resume).
    pub removed_by: Vec<(&'static str, u64)>,
    /// Fluid particles at the start (for conservation checks).
    pub initial_fluid: usize,
}

/// The one place where the configured kernel becomes a type.
struct Refresh<'a> {
    pairs: &'a mut Pairs,
    cand: &'a CandidateList,
    space: &'a Space,
    c: &'a Constants,
    pos: &'a [Vector],
    kind: &'a [Kind],
    rows: Rows,
}

impl KernelFn<()> for Refresh<'_> {
    fn call<K: Kernel>(self) {
        self.pairs.refresh::<K>(
            self.cand,
            self.space,
            &self.c.radii,
            self.pos,
            self.kind,
            self.rows,
        );
    }
}

impl Simulation {
    pub fn new(scene: &Scene, variant: &VariantConfig) -> Self {
        let constants = Constants::new(
            variant.kernel,
            variant.radii,
            scene.config.lattice(),
            scene.config.l0,
            scene.config.fluid,
        );
        let skin = variant.neighbours.skin * scene.config.l0;
        let viscosity = scene
            .config
            .effects
            .viscosity
            .map(|_| viscosity::build(&variant.viscosity));
        let n = scene.particles.len();
        let initial_fluid = scene.particles.count(Kind::Fluid);
        Self {
            candidates: CandidateList::new(constants.radii.max(), skin)
                .on_cells(sort_cell(&constants)),
            constants,
            scene: scene.config.clone(),
            variant: variant.clone(),
            particles: scene.particles.clone(),
            space: scene.space,
            time: 0.0,
            step: 0,
            pairs: Pairs::with_extras(
                variant.pressure.source.view().needs_slopes(),
                variant.pressure.laplacian == crate::pressure::LaplacianModel::HigherOrder,
            ),
            n: vec![0.0; n],
            surface: vec![false; n],
            force: vec![[0.0; 2]; n],
            vel_star: vec![[0.0; 2]; n],
            free_surface: free_surface::build(&variant.free_surface),
            viscosity,
            pressure: PressureSolve::new(variant.pressure),
            gradient: Gradient::new(
                variant.pressure.gradient,
                variant.pressure.gradient_correction,
            ),
            n_start: Vec::new(),
            rate_start: Vec::new(),
            shifts: Vec::new(),
            effects: scene.config.effects.build(&BuildContext {
                regions: &scene.regions,
                channel: scene.channel,
                particles: &scene.particles,
                l0: scene.config.l0,
                stabilisation: variant.stabilisation,
            }),
            candidates_valid: false,
            pairs_current: false,
            order: Vec::new(),
            permute: PermuteScratch::default(),
            remove: vec![false; n],
            keep: Vec::new(),
            step_start: Default::default(),
            timers: Timers::default(),
            counters: Counters::default(),
            removed_by: Vec::new(),
            initial_fluid,
        }
    }

    /// Name of the viscosity scheme that actually runs ("none (not in the
    /// scene's effects)" when the scene does not name viscosity).
    pub fn viscosity_in_use(&self) -> String {
        match &self.viscosity {
            Some(v) => v.name().to_string(),
            None => "none (the scene does not name the viscosity effect)".into(),
        }
    }

    /// Names of the effects that are built, in step order.
    pub fn effect_names(&self) -> Vec<&'static str> {
        let mut v: Vec<&'static str> = self.effects.iter().map(|e| e.name()).collect();
        if self.viscosity.is_some() {
            v.insert(
                v.iter().position(|&n| n != "gravity").unwrap_or(v.len()),
                "viscosity",
            );
        }
        v
    }

    /// Δt of the next step.
    pub fn next_dt(&self) -> Real {
        let ts = &self.scene.time_step;
        let umax = match ts {
            crate::time_step::TimeStepConfig::Fixed(_) => 0.0,
            crate::time_step::TimeStepConfig::Courant(_) => self.max_fluid_speed(),
        };
        ts.next_dt(umax, self.constants.l0)
    }

    pub fn max_fluid_speed(&self) -> Real {
        let (vel, kind) = (&self.particles.vel, &self.particles.kind);
        crate::par::max(vel.len(), |i| {
            if kind[i] == Kind::Fluid {
                crate::math::norm(vel[i])
            } else {
                0.0
            }
        })
        .max(0.0)
    }

    fn resize_scratch(&mut self) {
        let n = self.particles.len();
        self.n.resize(n, 0.0);
        self.surface.resize(n, false);
        self.force.resize(n, [0.0; 2]);
        self.vel_star.resize(n, [0.0; 2]);
        self.remove.resize(n, false);
    }

    /// Whether this step starts with a re-sort of the particles by cell.
    fn sort_due(&self) -> bool {
        let sort_every = self.variant.neighbours.sort_every as u64;
        sort_every > 0 && self.step % sort_every == 0
    }

    /// Whether anything before the predictor's move reads the candidate
    /// list: the pair refresh of a source that needs the start of the step
    /// or of a viscosity scheme, or a body-force effect that reads it. When
    /// nothing does, the step skips the check at its start (a pass over
    /// every displacement, and the block test when that pass cannot
    /// decide): the checks before the list's next use see the same
    /// displacements from the same build. The pairs are the same either
    /// way, since a valid list holds every pair within the cut-off in index
    /// order.
    fn candidates_read_before_predictor(&self) -> bool {
        self.source_needs_start()
            || self.viscosity_needs_pairs()
            || self
                .effects
                .iter()
                .any(|e| e.stage() == Stage::BodyForce && e.reads_candidates())
    }

    /// Whether the PPE source reads the start of the step (nᵏ, its rate),
    /// so that the pairs are refreshed before the predictor.
    fn source_needs_start(&self) -> bool {
        self.pressure.cfg.source.view().needs_start_of_step()
    }

    /// Whether the viscosity scheme reads the pairs in the predictor.
    fn viscosity_needs_pairs(&self) -> bool {
        self.viscosity.as_ref().is_some_and(|v| v.needs_pairs())
    }

    /// Make the candidate list valid for the current positions (sorting the
    /// particles by cell first when the schedule says so).
    fn ensure_candidates(&mut self, allow_sort: bool) -> bool {
        let sort_now = allow_sort && self.sort_due();
        let t = Instant::now();
        let mut rebuilt = false;
        if sort_now {
            self.sort_by_cell();
            rebuilt = true;
        } else if !self.candidates_valid
            || self
                .candidates
                .needs_rebuild(&self.space, &self.particles.pos)
        {
            self.candidates
                .build(&self.space, &self.particles.pos, &self.particles.kind);
            self.counters.candidate_builds += 1;
            rebuilt = true;
        }
        self.candidates_valid = true;
        self.timers
            .add("neighbour_search", t.elapsed().as_secs_f64());
        rebuilt
    }

    fn sort_by_cell(&mut self) {
        // Cells of a fixed size, not the candidate cut-off: the particle
        // order (and so every sum's round-off) must not depend on the skin.
        self.candidates
            .grid
            .build(&self.space, sort_cell(&self.constants), &self.particles.pos);
        self.order.clear();
        self.order.extend_from_slice(&self.candidates.grid.sorted);
        self.particles.permute(&self.order, &mut self.permute);
        self.pairs_current = false;
        self.candidates
            .build(&self.space, &self.particles.pos, &self.particles.kind);
        self.counters.candidate_builds += 1;
        self.counters.sorts += 1;
    }

    fn refresh_pairs(&mut self, rows: Rows) {
        let t = Instant::now();
        self.constants.kernel.dispatch(Refresh {
            pairs: &mut self.pairs,
            cand: &self.candidates,
            space: &self.space,
            c: &self.constants,
            pos: &self.particles.pos,
            kind: &self.particles.kind,
            rows,
        });
        self.counters.pair_refreshes += 1;
        self.pairs_current = true;
        self.timers.add("weights", t.elapsed().as_secs_f64());
    }

    /// Run the effects of `stage`: (fluid removed, fluid added, arrays changed).
    fn run_effects(&mut self, stage: Stage, dt: Real) -> (usize, usize, bool) {
        let mut removed = 0;
        let mut added = 0;
        let mut changed = false;
        self.remove.iter_mut().for_each(|r| *r = false);
        for e in self.effects.iter_mut().filter(|e| e.stage() == stage) {
            let t = Instant::now();
            let mut ctx = EffectContext {
                particles: &mut self.particles,
                force: &mut self.force,
                candidates: &self.candidates,
                space: &self.space,
                dt,
                time: self.time,
                l0: self.constants.l0,
                remove: &mut self.remove,
            };
            let out = e.apply(&mut ctx);
            removed += out.removed;
            if out.removed > 0 {
                match self.removed_by.iter_mut().find(|(n, _)| *n == e.name()) {
                    Some((_, c)) => *c += out.removed as u64,
                    None => self.removed_by.push((e.name(), out.removed as u64)),
                }
            }
            added += out.added;
            changed |= out.changed;
            self.timers.add(e.name(), t.elapsed().as_secs_f64());
        }
        if removed > 0 || changed {
            self.apply_removal();
        }
        (removed, added, changed)
    }

    /// Drop the particles marked in `remove` from every per-particle array.
    fn apply_removal(&mut self) {
        // Particles appended by an effect in the same stage are kept; the
        // per-particle arrays grow to match before the mask is applied.
        let n = self.particles.len();
        self.remove.resize(n, false);
        self.n.resize(n, 0.0);
        self.surface.resize(n, false);
        self.keep.clear();
        self.keep.extend(self.remove.iter().map(|r| !r));
        // The candidate list drops the same particles and stays valid (no
        // rebuild for an outflow's few removals), unless particles were
        // appended after its build.
        if self.candidates_valid && self.candidates.rows() == n {
            self.candidates.retain(&self.keep);
        } else {
            self.candidates_valid = false;
        }
        self.particles.retain(&self.keep);
        crate::particles::retain_by(&mut self.n, &self.keep);
        crate::particles::retain_by(&mut self.surface, &self.keep);
        if !self.n_start.is_empty() {
            self.n_start.resize(n, 0.0);
            self.rate_start.resize(n, 0.0);
            crate::particles::retain_by(&mut self.n_start, &self.keep);
            crate::particles::retain_by(&mut self.rate_start, &self.keep);
        }
        self.remove.truncate(self.particles.len());
        self.remove.iter_mut().for_each(|r| *r = false);
    }

    /// Advance one time step.
    pub fn step(&mut self) -> Result<StepReport, Diverged> {
        self.step_inner().map_err(|error| Diverged {
            step: self.step + 1,
            time: self.time,
            error,
        })
    }

    fn step_inner(&mut self) -> Result<StepReport, StepError> {
        let mut dt = self.next_dt();
        let mut report = StepReport {
            dt,
            ..Default::default()
        };
        if self.sort_due() || self.candidates_read_before_predictor() {
            report.rebuilt |= self.ensure_candidates(true);
        }
        self.resize_scratch();

        // Steps 1-5, redone from the saved start at half the Δt while the
        // corrected velocities end the step above the retry threshold.
        let (retries, limit) = self.scene.time_step.retry_rule();
        if retries > 0 {
            self.step_start.save(&self.particles);
        }
        let mut attempt = 0;
        let umax = loop {
            if attempt > 0 {
                report.rebuilt |= self.ensure_candidates(false);
            }
            self.advance(dt, &mut report)?;
            let umax = self.max_fluid_speed();
            if attempt == retries || umax * dt / self.constants.l0 <= limit {
                break umax;
            }
            if !self.step_start.restore(&mut self.particles) {
                break umax;
            }
            attempt += 1;
            self.counters.rejected_steps += 1;
            dt *= 0.5;
            report.dt = dt;
        };
        report.retries = attempt;

        // End of step: effects that add or remove particles.
        let (removed, added, changed) = self.run_effects(Stage::AfterStep, dt);
        if removed + added > 0 || changed {
            // Removals alone kept the candidate list valid (apply_removal).
            if added > 0 || changed {
                self.candidates_valid = false;
            }
            self.pairs_current = false;
            self.counters.removed += removed as u64;
            self.counters.added += added as u64;
            self.resize_scratch();
        }
        report.removed = removed;
        self.time += dt;
        self.step += 1;
        self.counters.steps += 1;
        let t = Instant::now();
        let unchanged = removed + added == 0 && !changed;
        report.courant = self.check(dt, unchanged.then_some(umax), attempt)?;
        self.timers.add("diagnostics", t.elapsed().as_secs_f64());
        Ok(report)
    }

    /// Steps 1-5 of a time step of length `dt`: predictor, effects on the
    /// prediction, number density and free surface, pressure, correction.
    fn advance(&mut self, dt: Real, report: &mut StepReport) -> Result<(), StepError> {
        // 1. Predictor: body forces, viscosity, move.
        let t = Instant::now();
        self.force
            .par_iter_mut()
            .with_min_len(crate::par::GRAIN)
            .for_each(|f| *f = [0.0; 2]);
        self.timers.add("forces", t.elapsed().as_secs_f64());
        self.run_effects(Stage::BodyForce, dt);
        let needs_start = self.source_needs_start();
        let needs_pairs = self.viscosity_needs_pairs();
        if needs_start {
            self.refresh_pairs(Rows::FluidAndWall);
            self.start_of_step();
        } else if needs_pairs {
            self.refresh_pairs(Rows::Fluid);
        }
        let t = Instant::now();
        let input = predictor_input(
            &self.pairs,
            &self.particles,
            &self.force,
            &self.constants,
            dt,
        );
        match self.viscosity.as_mut() {
            Some(v) => {
                report.viscosity = Some(v.predict(&input, &mut self.vel_star)?);
                self.timers.add("viscosity", t.elapsed().as_secs_f64());
            }
            None => {
                viscosity::NoViscosity {}.predict(&input, &mut self.vel_star)?;
                self.timers.add("predictor", t.elapsed().as_secs_f64());
            }
        }
        let t = Instant::now();
        {
            let space = self.space;
            let vs = &self.vel_star;
            self.particles
                .pos
                .par_iter_mut()
                .with_min_len(crate::par::GRAIN)
                .zip(self.particles.vel.par_iter_mut())
                .enumerate()
                .for_each(|(i, (r, v))| {
                    *v = vs[i];
                    if v[0] != 0.0 || v[1] != 0.0 {
                        r[0] += dt * v[0];
                        r[1] += dt * v[1];
                        space.wrap(r);
                    }
                });
        }
        self.timers.add("predictor", t.elapsed().as_secs_f64());

        // 2. Effects on the prediction.
        if self
            .effects
            .iter()
            .any(|e| e.stage() == Stage::AfterPredictor)
        {
            report.rebuilt |= self.ensure_candidates(false);
            self.run_effects(Stage::AfterPredictor, dt);
        }

        // 3. Number density and free surface at r*.
        report.rebuilt |= self.ensure_candidates(false);
        self.refresh_pairs(Rows::FluidAndWall);
        let t = Instant::now();
        free_surface::number_density(&self.pairs, &self.particles.kind, &mut self.n);
        let input = SurfaceInput {
            pairs: &self.pairs,
            kind: &self.particles.kind,
            n: &self.n,
            lattice: &self.constants.lattice_number_density,
            l0: self.constants.l0,
        };
        self.free_surface.detect(&input, &mut self.surface);
        self.timers.add("free_surface", t.elapsed().as_secs_f64());

        // 4. Pressure Poisson equation.
        let ps = self.pressure.solve(
            &self.constants,
            &self.pairs,
            &self.particles.kind,
            &self.n,
            &self.surface,
            &self.particles.vel,
            StartOfStep {
                n: &self.n_start,
                rate: &self.rate_start,
            },
            dt,
            &mut self.particles.pressure,
        )?;
        self.timers.add("pressure_assembly", ps.assembly_seconds);
        self.timers.add("linear_solve", ps.solve_seconds);
        report.pressure = ps;

        // 5. Gradient and correction.
        let t = Instant::now();
        self.gradient.correct(
            &self.constants,
            &self.pairs,
            &self.particles.kind,
            &self.surface,
            &self.particles.pressure,
            dt,
            &mut self.particles.pos,
            &mut self.particles.vel,
        );
        if !matches!(
            self.variant.shifting,
            crate::shifting::ShiftingChoice::None(_)
        ) {
            let input = crate::shifting::ShiftInput {
                pairs: &self.pairs,
                kind: &self.particles.kind,
                surface: &self.surface,
                vel: &self.particles.vel,
                gradient_coef: self.constants.gradient_coef,
                l0: self.constants.l0,
                dt,
            };
            crate::shifting::apply(
                &self.variant.shifting,
                &input,
                &mut self.shifts,
                &mut self.particles.pos,
            );
        }
        if self.space.period_x.is_some() {
            let space = self.space;
            self.particles
                .pos
                .par_iter_mut()
                .with_min_len(crate::par::GRAIN)
                .for_each(|r| space.wrap(r));
        }
        self.timers.add("correction", t.elapsed().as_secs_f64());
        Ok(())
    }

    /// nᵏ and, when the pairs carry slopes, (Dn/Dt)ᵏ of every particle at
    /// the start of the step (pairs refreshed at r^k, velocities u^k).
    fn start_of_step(&mut self) {
        let t = Instant::now();
        let n = self.particles.len();
        self.n_start.resize(n, 0.0);
        self.rate_start.resize(n, 0.0);
        free_surface::number_density(&self.pairs, &self.particles.kind, &mut self.n_start);
        if self.pairs.slopes {
            let (pairs, kind, vel) = (&self.pairs, &self.particles.kind, &self.particles.vel);
            self.rate_start
                .par_iter_mut()
                .with_min_len(crate::par::GRAIN)
                .enumerate()
                .for_each(|(i, r)| {
                    *r = if kind[i] == Kind::Dummy {
                        0.0
                    } else {
                        crate::pressure::source::number_density_rate(pairs, vel, i)
                    }
                });
        }
        self.timers.add("start_of_step", t.elapsed().as_secs_f64());
    }

    /// Stage entry points for the benchmarks (`benches/mps.rs`): each runs
    /// one stage of a step on the current state, and is idempotent.
    #[doc(hidden)]
    pub fn bench_neighbour_search(&mut self) {
        self.candidates
            .build(&self.space, &self.particles.pos, &self.particles.kind);
        self.candidates_valid = true;
    }

    #[doc(hidden)]
    pub fn bench_weights(&mut self) {
        self.refresh_pairs(Rows::FluidAndWall);
    }

    #[doc(hidden)]
    pub fn bench_free_surface(&mut self) {
        self.resize_scratch();
        free_surface::number_density(&self.pairs, &self.particles.kind, &mut self.n);
        let input = SurfaceInput {
            pairs: &self.pairs,
            kind: &self.particles.kind,
            n: &self.n,
            lattice: &self.constants.lattice_number_density,
            l0: self.constants.l0,
        };
        self.free_surface.detect(&input, &mut self.surface);
    }

    /// Assemble the pressure system of the current state (after `bench_free_surface`).
    #[doc(hidden)]
    pub fn bench_pressure_assembly(&mut self, dt: Real) -> crate::pressure::PressureSystemInfo {
        if self.n_start.len() != self.particles.len() {
            // A benchmark on a state that never stepped: the start of the
            // step is the current state.
            self.n_start.clone_from(&self.n);
            self.rate_start = vec![0.0; self.n.len()];
        }
        self.pressure.assemble_only(
            &self.constants,
            &self.pairs,
            &self.particles.kind,
            &self.n,
            &self.surface,
            &self.particles.vel,
            StartOfStep {
                n: &self.n_start,
                rate: &self.rate_start,
            },
            dt,
            &self.particles.pressure,
        )
    }

    /// One viscosity prediction on the current state (pairs at the current positions).
    #[doc(hidden)]
    pub fn bench_viscosity(&mut self, scheme: &mut dyn Viscosity, dt: Real) -> ViscosityStats {
        self.resize_scratch();
        self.refresh_pairs(Rows::Fluid);
        let input = predictor_input(
            &self.pairs,
            &self.particles,
            &self.force,
            &self.constants,
            dt,
        );
        scheme
            .predict(&input, &mut self.vel_star)
            .expect("viscosity in a benchmark")
    }

    /// Entries of the candidate neighbour list (work measure).
    pub fn candidate_count(&self) -> usize {
        self.candidates.index.len()
    }

    /// The last pressure system A p = b (for tests and benchmarks).
    pub fn pressure_system(&self) -> (&crate::linsolve::CsrMatrix, &[f64]) {
        (&self.pressure.a, &self.pressure.b)
    }

    /// The effects that are built, for tests.
    pub fn effects(&self) -> &[Box<dyn Effect>] {
        &self.effects
    }

    /// Make the candidate lists valid for the current positions, so that
    /// [`Self::fluid_neighbour_counts`] can read them (the run loop calls it
    /// before observers that ask for it).
    pub fn prepare_candidates(&mut self) {
        self.ensure_candidates(false);
    }

    /// Fluid neighbours of each particle inside the number-density radius at
    /// the current positions (used by probes to tell the water body from
    /// splash). Reads the candidate lists: call [`Self::prepare_candidates`]
    /// first whenever particles moved since the last step.
    pub fn fluid_neighbour_counts(&self, out: &mut Vec<u32>) {
        let re2 = self.constants.radii.number_density.powi(2);
        let (pos, kind) = (&self.particles.pos, &self.particles.kind);
        let (cand, space) = (&self.candidates, &self.space);
        out.resize(pos.len(), 0);
        out.par_iter_mut()
            .with_min_len(crate::par::GRAIN)
            .enumerate()
            .for_each(|(i, c)| {
                *c = if kind[i] == Kind::Fluid {
                    cand.row(i)
                        .iter()
                        .filter(|&&j| {
                            kind[j as usize] == Kind::Fluid
                                && crate::math::norm2(space.delta(pos[i], pos[j as usize])) < re2
                        })
                        .count() as u32
                } else {
                    0
                };
            });
    }

    /// What the probes read of the current state (`counts`: the fluid
    /// neighbour counts, for the probes that need them).
    pub fn probe_input<'a>(&'a self, counts: &'a [u32]) -> crate::probes::ProbeInput<'a> {
        crate::probes::ProbeInput {
            particles: &self.particles,
            constants: &self.constants,
            counts,
            removed: self.counters.removed,
            added: self.counters.added,
            gravity: self.scene.gravity(),
        }
    }

    /// Sample `probes` on the current state now (outside a run's schedule).
    pub fn sample(&mut self, probes: &[crate::probes::ProbeConfig]) -> Vec<crate::probes::Sample> {
        let mut counts = Vec::new();
        if probes.iter().any(|p| p.needs_counts()) {
            self.prepare_candidates();
            self.fluid_neighbour_counts(&mut counts);
        }
        crate::probes::sample(&self.probe_input(&counts), probes)
    }

    /// Continue from a checkpoint (state written at the end of a step).
    pub fn restore(&mut self, ck: &crate::io::checkpoint::Checkpoint) {
        self.particles = ck.particles.clone();
        self.time = ck.time;
        self.step = ck.step;
        self.counters.removed = ck.removed;
        self.counters.added = ck.added;
        self.candidates_valid = false;
        self.pairs_current = false;
        self.resize_scratch();
    }

    /// Number of pairs closer than `fraction`·l0 with at least one fluid
    /// particle, each pair counted once, at the last pressure stage.
    pub fn close_pairs(&self, fraction: Real) -> usize {
        if !self.pairs_current {
            return 0;
        }
        let d2 = (fraction * self.constants.l0).powi(2);
        let kind = &self.particles.kind;
        let pairs = &self.pairs;
        (0..kind.len())
            .into_par_iter()
            .with_min_len(crate::par::GRAIN)
            .map(|i| {
                if kind[i] != Kind::Fluid {
                    return 0;
                }
                pairs
                    .range(i)
                    .filter(|&k| {
                        let j = pairs.j[k] as usize;
                        // fluid-fluid pairs once (from the lower index), fluid-wall from the fluid side
                        pairs.r2(k) < d2 && (kind[j] != Kind::Fluid || j > i)
                    })
                    .count()
            })
            .sum()
    }
}

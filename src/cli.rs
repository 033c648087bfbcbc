//! The commands behind the `mpslab` binary (kept in the library so tests
//! drive the same code).

use crate::config::{self, ConfigError, Override, SceneConfig, VariantConfig};
use crate::constants::Constants;
use crate::particles::Kind;
use crate::run::{self, RunOptions, RunResult};
use crate::scene::Scene;
use std::path::{Path, PathBuf};
use thiserror::Error;

#[derive(Debug, Error)]
pub enum CliError {
    #[error("{0}")]
    Config(#[from] ConfigError),
    #[error("{0}")]
    Run(#[from] run::RunError),
    #[error("{0}")]
    Usage(String),
}

/// Scene and variant, loaded, checked and built.
pub struct Inputs {
    pub scene: Scene,
    pub scene_file: String,
    pub variant: VariantConfig,
    pub variant_file: String,
}

/// Build a scene, turning geometry errors into config errors naming the file.
pub fn build_scene(cfg: &SceneConfig, file: &str) -> Result<Scene, ConfigError> {
    Scene::build(cfg).map_err(|e| ConfigError::Invalid {
        file: file.into(),
        at: String::new(),
        field: e.field,
        message: e.message,
    })
}

pub fn load_inputs(scene: &Path, variant: &Path, sets: &[String]) -> Result<Inputs, CliError> {
    let overrides: Vec<Override> = sets
        .iter()
        .map(|s| Override::parse(s))
        .collect::<Result<_, _>>()?;
    let scene_cfg = config::load_scene(scene, &overrides)?;
    let variant_cfg = config::load_variant(variant, &overrides)?;
    let scene_file = scene.display().to_string();
    config::check_pair(&scene_cfg, &variant_cfg, &scene_file)?;
    let built = build_scene(&scene_cfg, &scene_file)?;
    Ok(Inputs {
        scene: built,
        scene_file,
        variant: variant_cfg,
        variant_file: variant.display().to_string(),
    })
}

/// Inputs of a run to resume, from its run.json (with overrides, e.g. a later end_time).
pub fn load_resumed(dir: &Path, sets: &[String]) -> Result<Inputs, CliError> {
    let path = dir.join("run.json");
    let text = std::fs::read_to_string(&path).map_err(|e| ConfigError::Io {
        file: path.display().to_string(),
        message: e.to_string(),
    })?;
    let rec: crate::measure::record::RunRecord =
        serde_json::from_str(&text).map_err(|e| ConfigError::Syntax {
            file: path.display().to_string(),
            line: e.line(),
            column: e.column(),
            message: e.to_string(),
        })?;
    let overrides: Vec<Override> = sets
        .iter()
        .map(|s| Override::parse(s))
        .collect::<Result<_, _>>()?;
    let label = format!("{} (scene of {})", rec.scene_file, path.display());
    let scene_text = toml::to_string(&rec.scene).map_err(|e| CliError::Usage(e.to_string()))?;
    let variant_text = toml::to_string(&rec.variant).map_err(|e| CliError::Usage(e.to_string()))?;
    let scene_cfg = config::parse_scene(&scene_text, &label, &overrides)?;
    let variant_cfg = config::parse_variant(&variant_text, &rec.variant_file, &overrides)?;
    let built = build_scene(&scene_cfg, &label)?;
    Ok(Inputs {
        scene: built,
        scene_file: rec.scene_file,
        variant: variant_cfg,
        variant_file: rec.variant_file,
    })
}

/// The effective configuration and what it implies, as text.
pub fn describe(inputs: &Inputs) -> String {
    let s = &inputs.scene;
    let v = &inputs.variant;
    let c = Constants::new(&s.config, v);
    let mut out = String::new();
    out.push_str(&format!("# scene: {}\n", inputs.scene_file));
    out.push_str(&toml::to_string(&s.config).unwrap_or_default());
    out.push_str(&format!("\n# variant: {}\n", inputs.variant_file));
    out.push_str(&toml::to_string(v).unwrap_or_default());
    out.push_str("\n# derived\n");
    let p = &s.particles;
    out.push_str(&format!(
        "particles = {{ fluid = {}, wall = {}, dummy = {}, total = {} }}\n",
        p.count(Kind::Fluid),
        p.count(Kind::Wall),
        p.count(Kind::Dummy),
        p.len()
    ));
    out.push_str(&format!(
        "radii_m = {{ number_density = {:.6}, gradient = {:.6}, laplacian = {:.6} }}\n",
        c.radii.number_density, c.radii.gradient, c.radii.laplacian
    ));
    out.push_str(&format!(
        "lattice = {{ n0 = {:.6}, n0_gradient = {:.6}, n0_laplacian = {:.6}, lambda = {:.6e}, neighbours = {} }}\n",
        c.lattice_number_density.n0,
        c.lattice_gradient.n0,
        c.lattice_laplacian.n0,
        c.lattice_laplacian.lambda,
        c.lattice_number_density.neighbours
    ));
    let mut effects = s.config.effects.names();
    let scheme = if s.config.effects.viscosity.is_some() {
        v.viscosity.name().to_string()
    } else {
        "none (the scene does not name viscosity)".into()
    };
    effects.retain(|e| *e != "viscosity" || s.config.effects.viscosity.is_some());
    out.push_str(&format!(
        "effects = {effects:?}\nviscosity_scheme = \"{scheme}\"\n"
    ));
    if s.config.effects.viscosity.is_some() {
        // Stability number of explicit viscosity on the ideal lattice at dt_max.
        let sn = c.nu * s.config.time_step.dt_max() * c.laplacian_coef * c.lattice_laplacian.n0;
        out.push_str(&format!("explicit_viscosity_stability_number_at_dt_max = {sn:.3e}  # must be <= 1 for `explicit`\n"));
    }
    if !s.outflow_regions.is_empty() {
        out.push_str(&format!("outflow_regions = {:?}\n", s.outflow_regions));
    }
    out
}

/// Default output directory of a run.
pub fn default_out(inputs: &Inputs) -> PathBuf {
    PathBuf::from("runs").join(format!(
        "{}__{}",
        inputs.scene.config.name, inputs.variant.name
    ))
}

pub fn run(inputs: &Inputs, opts: &RunOptions) -> Result<RunResult, CliError> {
    Ok(run::run(
        &inputs.scene,
        &inputs.scene_file,
        &inputs.variant,
        &inputs.variant_file,
        opts,
        &mut [],
    )?)
}

/// Run a sweep's shard, then render the report from everything on disk.
pub fn compare(
    sweep: &crate::harness::SweepConfig,
    shard: (usize, usize),
    report: bool,
    progress: bool,
) -> Result<(), CliError> {
    use crate::harness::{self, SpecOutcome};
    let specs = harness::expand(sweep)?;
    let mine: Vec<&harness::RunSpec> = specs
        .iter()
        .filter(|s| harness::in_shard(s.index, shard))
        .collect();
    eprintln!(
        "sweep `{}`: {} runs ({} in shard {}/{}), output in {}",
        sweep.name,
        specs.len(),
        mine.len(),
        shard.0,
        shard.1,
        sweep.out.display()
    );
    let started = std::time::Instant::now();
    for (k, spec) in mine.iter().enumerate() {
        let t = std::time::Instant::now();
        let outcome = harness::run_spec(sweep, spec, progress)?;
        let what = match &outcome {
            SpecOutcome::Skipped => "already finished, skipped".to_string(),
            SpecOutcome::Completed { wall_seconds } => format!("completed in {wall_seconds:.1} s"),
            SpecOutcome::Diverged { message } => format!("DIVERGED: {message}"),
        };
        eprintln!(
            "[{}/{}] {}: {} ({:.1} s)",
            k + 1,
            mine.len(),
            spec.id,
            what,
            t.elapsed().as_secs_f64()
        );
    }
    eprintln!("shard done in {:.1} s", started.elapsed().as_secs_f64());
    if report {
        let s = crate::report::hydraulic_jump::render(&sweep.out, &sweep.report)
            .map_err(CliError::Usage)?;
        eprintln!(
            "report of {} runs written to {}",
            s.runs,
            sweep.report.join("README.md").display()
        );
    }
    Ok(())
}

/// Every component with its parameters and defaults.
pub fn list() -> String {
    use crate::kernel::KernelChoice;
    let mut o = String::new();
    o.push_str("kernel = \"...\"            (variant file, top level)\n");
    for k in KernelChoice::ALL {
        o.push_str(&format!("  {:<24} {}\n", k.name(), k.formula()));
    }
    o.push_str("\n[radii]                      (variant; units of l0)\n");
    o.push_str("  number_density = 2.1, gradient = 2.1, laplacian = 3.1   (each in [1, 8])\n");
    o.push_str("\n[free_surface] kind = ...    (variant)\n");
    o.push_str("  number_density             n_i < beta n0 (Koshizuka & Oka 1996); beta = 0.97, in (0, 1)\n");
    o.push_str("  neighbour_count            N_i < ratio N0 (Tanaka & Masunaga 2010); ratio = 0.8, in (0, 1)\n");
    o.push_str("  asymmetry                  n_i < beta n0 and |sum w r_ij|/(n0 l0) > alpha A0 (Khayyer et al. 2009);\n");
    o.push_str("                             beta = 0.97 in (0, 1), alpha = 0.5 in (0, 1]\n");
    o.push_str("\n[viscosity] kind = ...       (variant; used only when the scene names the viscosity effect)\n");
    o.push_str("  none                       no viscous term\n");
    o.push_str("  explicit                   forward Euler; on_unstable = \"refuse\" (default) | \"substep\"\n");
    o.push_str("  crank_nicolson             implicit, one SPD system per component; solver = { kind = \"cg\", rel_tol = 1e-10 }\n");
    o.push_str("\n[pressure]                   (variant)\n");
    o.push_str("  relaxation = 0.2 in (0, 1], compressibility = 0.45e-9 1/Pa (>= 0), clamp_negative = true, warm_start = true\n");
    o.push_str("  solver = { kind = ... }    linear solver, below\n");
    o.push_str("\nlinear solvers (solver = { kind = ... })\n");
    o.push_str("  cg                         conjugate gradients; rel_tol = 1e-8 in (0, 1), max_iter = 5000\n");
    o.push_str("  iccg                       CG + incomplete Cholesky IC(0); rel_tol = 1e-8, max_iter = 5000\n");
    o.push_str(
        "  cholesky                   direct sparse LL^T (faer, AMD ordering); no parameters\n",
    );
    o.push_str("\n[neighbours]                 (variant; cost only)\n");
    o.push_str("  skin = 0.3 (units of l0, in [0, 2]), sort_every = 50 steps (0 = never)\n");
    o.push_str("\n[effects]                    (scene; only the named ones run)\n");
    o.push_str("  gravity = { g = [0, -9.81] }\n");
    o.push_str("  viscosity = {}             nu from [fluid]; scheme from the variant\n");
    o.push_str("  collision = { distance = 0.5 (l0, in (0, 1)), restitution = 0.2 (in [0, 1]) }\n");
    o.push_str("  outflow = { regions = [ { min = [x, y], max = [x, y] } ] }   (empty: the geometry's own)\n");
    o.push_str(
        "  constant_head = {}         hydraulic_jump geometry only: keep the reservoir level\n",
    );
    o.push_str("\n[time_step] kind = ...       (scene)\n");
    o.push_str("  fixed                      dt; courant_limit = 1.0 (hard limit, the run stops above it)\n");
    o.push_str("  courant                    courant in (0, 1), dt_max; courant_limit = 1.0\n");
    o.push_str("\n[geometry] kind = ...        (scene)\n");
    o.push_str("  blocks                     domain, periodic_x = false, fluid = [...], wall = [...], wall_layers = 2, dummy_layers = 2\n");
    o.push_str("  hydraulic_jump             h0 = 10, reservoir_length = 7, opening = 1, gate_thickness = 0.4, weir_distance = 55,\n");
    o.push_str("                             weir_height = 1, weir_crest_length = 1, apron_length = 4, tailwater_depth = 1, freeboard = 1,\n");
    o.push_str("                             opening_x_in_lopez_frame = 60, wall_layers = 2, dummy_layers = 2\n");
    o.push_str("\n[[probes]] kind = ...        (scene)\n");
    o.push_str("  pressure { name, at }, surface_height { name, x }, surge_front { name }, counts { name }, energy { name }\n");
    o
}

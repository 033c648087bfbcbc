use clap::{Parser, Subcommand};
use mpslab::cli::{self, CliError};
use mpslab::run::RunOptions;
use std::path::PathBuf;
use std::process::ExitCode;

/// mpslab: Moving Particle Semi-implicit simulations and solver comparisons.
#[derive(Parser)]
#[command(version = concat!(env!("CARGO_PKG_VERSION"), " (", env!("MPSLAB_GIT_REVISION"), ")"))]
struct Args {
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long, global = true)]
    threads: Option<usize>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run one simulation.
    Run {
        /// Scene file (optional with --resume: taken from the run's record).
        scene: Option<PathBuf>,
        /// Variant file.
        #[arg(long)]
        variant: Option<PathBuf>,
        /// Override a setting: [scene.|variant.]key.path=value (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Output directory (default runs/SCENE__VARIANT).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write a checkpoint every T seconds of simulated time.
        #[arg(long, value_name = "T")]
        checkpoint_every: Option<f64>,
        /// Continue the run in DIR from its checkpoint.
        #[arg(long, value_name = "DIR")]
        resume: Option<PathBuf>,
        /// No progress output.
        #[arg(long)]
        quiet: bool,
    },
    /// Validate a scene and a variant and print the effective configuration.
    Check {
        scene: PathBuf,
        #[arg(long)]
        variant: PathBuf,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
    },
    /// List every kernel, detector, viscosity scheme and solver with its parameters.
    List,
    /// Run the hydraulic-jump comparison (variants × cases × resolutions) and render its report.
    Compare {
        /// Sweep file (default: the built-in sweep, every variant, h0 = 10, 18, 32 m).
        sweep: Option<PathBuf>,
        /// Run only shard i of n (1-based), e.g. 2/4, for several machines sharing the run folder.
        #[arg(long, value_name = "I/N")]
        shard: Option<String>,
        /// Do not render the report after the runs.
        #[arg(long)]
        no_report: bool,
        /// No per-run progress lines.
        #[arg(long)]
        quiet: bool,
    },
    /// Run the validation cases with every variant and write reports/validation/.
    Validate {
        /// Coarse resolutions and short runs (minutes) instead of the full study.
        #[arg(long)]
        quick: bool,
        /// Report folder (default reports/validation).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Render a particles .vtu file to a pressure-coloured PNG.
    Render {
        vtu: PathBuf,
        png: PathBuf,
        /// Pressure at the top of the colour scale, Pa (default: the file's maximum).
        #[arg(long)]
        p_max: Option<f64>,
        /// Image width, pixels.
        #[arg(long, default_value_t = 1400)]
        width: u32,
    },
    /// Render the hydraulic-jump report from whatever runs exist in DIR.
    Report {
        /// Folder of run directories (default runs/hydraulic-jump).
        dir: Option<PathBuf>,
        /// Report folder (default reports/hydraulic-jump).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    let args = Args::parse();
    if let Some(n) = args.threads {
        if let Err(e) = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
        {
            eprintln!("error: --threads {n}: {e}");
            return ExitCode::from(2);
        }
    }
    match dispatch(args.command) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn dispatch(cmd: Command) -> Result<ExitCode, CliError> {
    match cmd {
        Command::Run {
            scene,
            variant,
            sets,
            out,
            checkpoint_every,
            resume,
            quiet,
        } => {
            let (inputs, out, resume) = match (&resume, scene, variant) {
                (Some(dir), None, None) => (cli::load_resumed(dir, &sets)?, dir.clone(), true),
                (Some(dir), Some(s), Some(v)) => {
                    (cli::load_inputs(&s, &v, &sets)?, dir.clone(), true)
                }
                (None, Some(s), Some(v)) => {
                    let inputs = cli::load_inputs(&s, &v, &sets)?;
                    let out = out.unwrap_or_else(|| cli::default_out(&inputs));
                    (inputs, out, false)
                }
                (None, _, None) => {
                    return Err(CliError::Usage("`run` needs --variant VARIANT.toml".into()))
                }
                _ => {
                    return Err(CliError::Usage(
                        "`run` needs SCENE.toml and --variant, or --resume DIR".into(),
                    ))
                }
            };
            if let Some(t) = checkpoint_every {
                if !(t > 0.0) {
                    return Err(CliError::Usage(format!(
                        "--checkpoint-every must be > 0, got {t}"
                    )));
                }
            }
            let opts = RunOptions {
                out_dir: Some(out.clone()),
                progress: !quiet,
                checkpoint_every,
                resume,
                max_steps: None,
            };
            let r = cli::run(&inputs, &opts)?;
            let rec = &r.record;
            match &rec.diverged {
                None => {
                    eprintln!(
                        "completed: {} steps to t = {:.4} s in {:.2} s wall ({} threads); output in {}",
                        rec.steps,
                        rec.simulated_time,
                        rec.wall_seconds,
                        rec.threads,
                        out.display()
                    );
                    Ok(ExitCode::SUCCESS)
                }
                Some(d) => {
                    eprintln!("diverged: {}", d.message);
                    eprintln!(
                        "output so far, the run record and a diagnostic snapshot are in {}",
                        out.display()
                    );
                    Ok(ExitCode::from(3))
                }
            }
        }
        Command::Check {
            scene,
            variant,
            sets,
        } => {
            let inputs = cli::load_inputs(&scene, &variant, &sets)?;
            print!("{}", cli::describe(&inputs));
            Ok(ExitCode::SUCCESS)
        }
        Command::List => {
            print!("{}", cli::list());
            Ok(ExitCode::SUCCESS)
        }
        Command::Compare {
            sweep,
            shard,
            no_report,
            quiet,
        } => {
            let sweep = match sweep {
                Some(p) => mpslab::harness::SweepConfig::load(&p)?,
                None => mpslab::harness::SweepConfig::default(),
            };
            let shard = shard
                .map(|s| mpslab::harness::parse_shard(&s))
                .transpose()?
                .unwrap_or((1, 1));
            cli::compare(&sweep, shard, !no_report, !quiet)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Validate { quick, out } => {
            let out = out.unwrap_or_else(|| PathBuf::from("reports/validation"));
            let depth = if quick {
                mpslab::validation::report::Depth::Quick
            } else {
                mpslab::validation::report::Depth::Full
            };
            let started = std::time::Instant::now();
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(rayon::current_num_threads())
                .build()
                .map_err(|e| CliError::Usage(e.to_string()))?;
            pool.install(|| {
                mpslab::validation::report::run(&out, depth, &mut |m| {
                    eprintln!("[{:7.1} s] {m}", started.elapsed().as_secs_f64())
                })
            })
            .map_err(CliError::Usage)?;
            eprintln!(
                "validation report written to {} in {:.0} s",
                out.join("README.md").display(),
                started.elapsed().as_secs_f64()
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Render {
            vtu,
            png,
            p_max,
            width,
        } => {
            let b = mpslab::io::vtu::read(&vtu).map_err(|e| CliError::Usage(e.to_string()))?;
            let (mut min, mut max) = ([f64::MAX; 2], [f64::MIN; 2]);
            for q in &b.pos {
                for k in 0..2 {
                    min[k] = min[k].min(q[k]);
                    max[k] = max[k].max(q[k]);
                }
            }
            let p_max = p_max
                .unwrap_or_else(|| b.pressure.iter().cloned().fold(0.0, f64::max))
                .max(1e-30);
            let px = width as f64 / (max[0] - min[0]).max(1e-30);
            // Particle size from the closest pair along the first row (the spacing).
            let l0 = b
                .pos
                .windows(2)
                .map(|w| (w[1][0] - w[0][0]).abs())
                .filter(|d| *d > 0.0)
                .fold(f64::MAX, f64::min);
            mpslab::report::snapshot::render(
                &png,
                &b.pos,
                &b.kind,
                &b.pressure,
                min,
                max,
                px,
                p_max,
                l0.min(max[0] - min[0]),
            )
            .map_err(|e| CliError::Usage(format!("{}: {e}", png.display())))?;
            eprintln!("wrote {}", png.display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Report { dir, out } => {
            let dir = dir.unwrap_or_else(|| PathBuf::from("runs/hydraulic-jump"));
            let out = out.unwrap_or_else(|| PathBuf::from("reports/hydraulic-jump"));
            let s = mpslab::report::hydraulic_jump::render(&dir, &out).map_err(CliError::Usage)?;
            eprintln!(
                "report of {} runs written to {}",
                s.runs,
                out.join("README.md").display()
            );
            Ok(ExitCode::SUCCESS)
        }
    }
}

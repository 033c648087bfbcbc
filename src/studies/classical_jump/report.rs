//! `mpslab classical-jump`: the classical jump at several Froude numbers and
//! resolutions, written to `reports/classical-jump/` (README.md, a tidy
//! results.csv, figures).

use super::{classical_jump, ClassicalJump, PERTURBATION};
use crate::config::{self, VariantConfig};
use crate::math::Real;
use crate::report::plot::{self, Line, Markers, PALETTE};
use crate::studies::jobs::side_by_side;
use crate::studies::spread::{members, Spread};
use crate::studies::StudyError;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One row of a study: a variant at Fr1 and y1/l0, run as an ensemble.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanRow {
    /// Variant file stem in `variants/`.
    pub variant: String,
    pub froude: Real,
    pub y1_over_l0: Real,
    /// Ensemble size: seeds 1..=members, or one unperturbed run for 1.
    pub members: u32,
}

/// The runs of a study.
pub type Plan = Vec<PlanRow>;

/// Largest ensemble of the y1/l0 = 20 row: one member is about 17 minutes
/// on 2 threads (997 s at cb2b906), more than the rest of a member set.
pub const FINEST_MEMBERS: u32 = 3;

/// The committed report's runs, or a quick one; `ensemble` members per row
/// (at most [`FINEST_MEMBERS`] at y1/l0 = 20).
pub fn plan(quick: bool, ensemble: u32) -> Plan {
    let row = |v: &str, froude: Real, y1_over_l0: Real, members: u32| PlanRow {
        variant: v.into(),
        froude,
        y1_over_l0,
        members,
    };
    if quick {
        return [2.0, 4.0]
            .into_iter()
            .map(|fr| row("fast", fr, 5.0, ensemble))
            .collect();
    }
    // One run of every row takes about 30 minutes on 2 cores (1727 s at cb2b906); the
    // ensembles (5, and 3 at y1/l0 = 20) took 6448 s with --jobs 2 at cd2177e. Fr1 = 6
    // alone takes 10 minutes at y1/l0 = 5 and Fr1 = 8 about half an hour,
    // and halving l0 costs eight times as much, so the committed report has
    // Fr1 = 2 and 4 at y1/l0 = 5 for `fast`, `fast_symmetric` and the two
    // modern variants (issue 12: `hs_symmetric_gc`, the most accurate in
    // still water, and `khayyer_gotoh`; `tanaka_masunaga` diverges in still
    // water), Fr1 = 6 for `fast`, and the resolution study (to the issue's
    // y1/l0 = 20) at Fr1 = 2 for `fast`.
    let mut p = Plan::new();
    for v in MODERN_AND_FIRST_GENERATION {
        for fr in [2.0, 4.0] {
            p.push(row(v, fr, 5.0, ensemble));
        }
    }
    // Fr1 = 6 for `fast` alone (about 15 minutes a member on one thread
    // beside another).
    p.push(row("fast", 6.0, 5.0, ensemble));
    p.push(row("fast", 2.0, 10.0, ensemble));
    p.push(row("fast", 2.0, 20.0, ensemble.min(FINEST_MEMBERS)));
    p
}

/// The variants the full plan runs at y1/l0 = 5.
pub const MODERN_AND_FIRST_GENERATION: [&str; 4] =
    ["fast", "fast_symmetric", "hs_symmetric_gc", "khayyer_gotoh"];

/// Targets of the issue, for the best variant at the finest resolution.
const Y2_TARGET: Real = 0.03;
const DRIFT_TARGET: Real = 0.02;
const MASS_TARGET: Real = 0.01;

/// A member's error in one figure.
type ErrorOf = fn(&ClassicalJump) -> Real;

/// The figures the targets and the comparison between variants read:
/// label, a member's error, the target.
const ERRORS: [(&str, ErrorOf, Real); 3] = [
    (
        "|y2/y2* − 1|",
        |r| (r.y2_over_belanger() - 1.0).abs(),
        Y2_TARGET,
    ),
    ("|drift|/V1", |r| r.toe_drift_over_v1().abs(), DRIFT_TARGET),
    (
        "|mass imbalance|",
        |r| r.measured.mass_imbalance.abs(),
        MASS_TARGET,
    ),
];

/// The members of a row that completed (a diverged one enters no accuracy figure).
fn completed(runs: &[ClassicalJump]) -> impl Iterator<Item = &ClassicalJump> {
    runs.iter().filter(|r| r.run.diverged.is_none())
}

/// How the study runs: how many runs side by side, and where finished runs
/// are kept so that an interrupted study resumes.
#[derive(Clone, Debug)]
pub struct Execution {
    /// Runs side by side, each on its own pool of threads / jobs threads.
    pub jobs: usize,
    /// Total worker threads.
    pub threads: usize,
    /// One file per finished run; a run whose file holds the same
    /// settings is not run again. None: nothing kept.
    pub cache: Option<PathBuf>,
}

impl Execution {
    /// Threads of each side-by-side run's pool.
    pub fn threads_each(&self) -> usize {
        crate::studies::jobs::threads_each(self.threads, self.jobs)
    }
}

/// How a run was made: the revision, and how many runs stood side by side
/// on how many threads each (its runtime depends on both).
#[derive(Clone, Debug, PartialEq)]
struct Made {
    revision: String,
    jobs: usize,
    threads: usize,
}

/// A finished run as kept in the cache: the settings it ran with, the
/// revision that ran it and its measured result.
#[derive(Serialize, Deserialize)]
struct CachedRun {
    key: String,
    revision: String,
    threads: usize,
    jobs: usize,
    result: ClassicalJump,
}

/// One run of the plan: a row and a member, where it is kept and the
/// settings a kept run must have been made with. The kept file's key is
/// the resolved variant serialised, a blank line, then `rest` (scene text,
/// overrides, case, member).
struct Task {
    row: usize,
    member: Option<u32>,
    name: String,
    file: Option<PathBuf>,
    key: String,
    rest: String,
}

fn stem(row: &PlanRow) -> String {
    format!("{}_fr{}_y1l0_{}", row.variant, row.froude, row.y1_over_l0)
}

/// A row's ensemble, members ascending.
struct RowRuns {
    row: PlanRow,
    runs: Vec<ClassicalJump>,
}

/// Every run of the plan, longest first (finer, then faster inflow), so
/// that side-by-side runs end together. A kept run is reused only with the
/// same variant, scene file and overrides, case, length and member.
fn tasks(
    plan: &Plan,
    variants: &[VariantConfig],
    passes: Real,
    sets: &[String],
    cache: Option<&Path>,
) -> Result<Vec<Task>, StudyError> {
    let scene_path = crate::studies::validation::case::scene_path("classical_jump");
    let scene_text =
        std::fs::read_to_string(&scene_path).map_err(|e| StudyError::io(&scene_path, e))?;
    // Without overrides the key is what it was before `--set` existed, so
    // runs kept then are still taken back.
    let overrides = if sets.is_empty() {
        String::new()
    } else {
        format!("sets = {sets:?}\n")
    };
    let mut tasks = Vec::new();
    for (k, row) in plan.iter().enumerate() {
        let variant = toml::to_string(&variants[k]).map_err(|e| StudyError::Cache {
            path: row.variant.clone(),
            message: e.to_string(),
        })?;
        for member in members(row.members) {
            let name = match member {
                Some(m) => format!("{}_e{m}", stem(row)),
                None => stem(row),
            };
            let rest = format!(
                "{scene_text}\n{overrides}froude = {}\ny1_over_l0 = {}\npasses = {passes}\nmember = {member:?}\n",
                row.froude, row.y1_over_l0
            );
            tasks.push(Task {
                row: k,
                member,
                file: cache.map(|d| d.join(format!("{name}.toml"))),
                name,
                key: format!("{variant}\n{rest}"),
                rest,
            });
        }
    }
    let cost = |t: &Task| plan[t.row].y1_over_l0.powi(3) * plan[t.row].froude;
    tasks.sort_by(|a, b| cost(b).total_cmp(&cost(a)));
    Ok(tasks)
}

/// The kept run of a task, if its file holds one with the task's settings.
fn kept(task: &Task, variant: &VariantConfig) -> Option<CachedRun> {
    let text = std::fs::read_to_string(task.file.as_ref()?).ok()?;
    toml::from_str::<CachedRun>(&text)
        .ok()
        .filter(|c| same_settings(&c.key, task, variant))
}

/// Whether a kept run's key names the task's settings. The variant is
/// compared as resolved settings, not as text (as the hydraulic-jump sweep
/// compares its run records): a key written before a new defaulted
/// parameter existed reads back with that default, so adding a parameter
/// to an axis keeps the runs it does not change, while any setting that
/// differs still makes the run again.
fn same_settings(kept_key: &str, task: &Task, variant: &VariantConfig) -> bool {
    kept_key
        .strip_suffix(task.rest.as_str())
        .and_then(|v| v.strip_suffix('\n'))
        .and_then(|v| toml::from_str::<VariantConfig>(v).ok())
        .is_some_and(|v| &v == variant)
}

/// Keep a finished run in the task's file.
fn keep(task: &Task, run: CachedRun) -> Result<(), StudyError> {
    let Some(f) = &task.file else {
        return Ok(());
    };
    let text = toml::to_string(&run).map_err(|e| StudyError::Cache {
        path: f.display().to_string(),
        message: e.to_string(),
    })?;
    if let Some(d) = f.parent() {
        std::fs::create_dir_all(d).map_err(|e| StudyError::io(d, e))?;
    }
    std::fs::write(f, text).map_err(|e| StudyError::io(f, e))
}

/// Run (or take from the cache) every member of every row, `jobs` at a
/// time; returns the rows and the distinct ways their runs were made.
fn run_all(
    plan: &Plan,
    variants: &[VariantConfig],
    passes: Real,
    sets: &[String],
    exec: &Execution,
    log: &(dyn Fn(&str) + Sync),
) -> Result<(Vec<RowRuns>, Vec<Made>), StudyError> {
    let tasks = tasks(plan, variants, passes, sets, exec.cache.as_deref())?;
    let per_job = exec.threads_each();
    let total = tasks.len();
    let done = side_by_side(total, exec.jobs, per_job, |k| {
        let t = &tasks[k];
        let tag = format!("[{}/{total}] {}", k + 1, t.name);
        if let Some(c) = kept(t, &variants[t.row]) {
            log(&format!(
                "{tag}: kept from its file (revision {})",
                c.revision
            ));
            let made = Made {
                revision: c.revision,
                jobs: c.jobs,
                threads: c.threads,
            };
            return Ok((c.result, made));
        }
        log(&format!("{tag}: running ({per_job} thread(s))"));
        let row = &plan[t.row];
        let r = classical_jump(
            &variants[t.row],
            row.froude,
            row.y1_over_l0,
            passes,
            t.member,
            sets,
        )?;
        let made = Made {
            revision: crate::run::record::GIT_REVISION.to_string(),
            jobs: exec.jobs,
            threads: per_job,
        };
        keep(
            t,
            CachedRun {
                key: t.key.clone(),
                revision: made.revision.clone(),
                threads: made.threads,
                jobs: made.jobs,
                result: r.clone(),
            },
        )?;
        log(&format!(
            "{tag}: y2/y2* {:.3}, Lr/Lr_H {:.3}, drift/V1 {:+.4}, mass {:+.4}, {:.0} s{}",
            r.y2_over_belanger(),
            r.roller_over_hager(),
            r.toe_drift_over_v1(),
            r.measured.mass_imbalance,
            r.run.wall_seconds,
            r.run
                .diverged
                .as_ref()
                .map(|d| format!(", DIVERGED: {d}"))
                .unwrap_or_default()
        ));
        Ok((r, made))
    })?;
    let mut rows: Vec<RowRuns> = plan
        .iter()
        .map(|r| RowRuns {
            row: r.clone(),
            runs: Vec::new(),
        })
        .collect();
    let mut made: Vec<Made> = Vec::new();
    // Back in plan order, members ascending.
    let mut order: Vec<usize> = (0..total).collect();
    order.sort_by_key(|&k| (tasks[k].row, tasks[k].member));
    for k in order {
        let (r, m) = done[k].clone();
        if !made.contains(&m) {
            made.push(m);
        }
        rows[tasks[k].row].runs.push(r);
    }
    Ok((rows, made))
}

/// Spreads of a row's figures over its completed members.
struct RowFigures {
    y2: Spread,
    toe: Spread,
    drift: Spread,
    roller: Spread,
    head_loss: Spread,
    mass: Spread,
    wall: Spread,
}

fn figures_of(runs: &[ClassicalJump]) -> RowFigures {
    let of = |f: &dyn Fn(&ClassicalJump) -> Real| Spread::of(completed(runs).map(f));
    RowFigures {
        y2: of(&|r| r.y2_over_belanger()),
        toe: of(&|r| r.measured.toe.0 / r.y1),
        drift: of(&|r| r.toe_drift_over_v1()),
        roller: of(&|r| r.roller_over_hager()),
        head_loss: of(&|r| r.head_loss_over_theory()),
        mass: of(&|r| r.measured.mass_imbalance),
        wall: Spread::of(runs.iter().map(|r| r.run.wall_seconds)),
    }
}

/// The status cell of a row: how many members completed, and why the others stopped.
fn status_cell(runs: &[ClassicalJump]) -> String {
    let bad: Vec<String> = runs
        .iter()
        .filter_map(|r| {
            r.run.diverged.as_ref().map(|d| {
                let who = r
                    .member
                    .map(|m| format!("seed {m}"))
                    .unwrap_or_else(|| "unperturbed".into());
                format!("{who}: {}", d.chars().take(90).collect::<String>())
            })
        })
        .collect();
    if bad.is_empty() {
        format!("{} of {} completed", runs.len(), runs.len())
    } else {
        format!(
            "{} of {} completed; **diverged** {}",
            runs.len() - bad.len(),
            runs.len(),
            bad.join("; ")
        )
    }
}

/// The targets at the finest resolution of the study, row by row:
/// met by every completed member, by the ensemble's mean only, or missed.
fn targets(rows: &[RowRuns]) -> String {
    let finest = rows.iter().map(|r| r.row.y1_over_l0).fold(0.0, Real::max);
    let mut md = String::new();
    for rr in rows.iter().filter(|r| r.row.y1_over_l0 == finest) {
        let ok: Vec<&ClassicalJump> = completed(&rr.runs).collect();
        let verdicts: Vec<String> = ERRORS
            .iter()
            .map(|(label, f, target)| {
                let s = Spread::of(ok.iter().map(|r| f(r)));
                let verdict = if s.n == 0 {
                    "not measured"
                } else if s.max <= *target {
                    "met by every member"
                } else if s.mean <= *target {
                    "met on the mean, not by every member"
                } else {
                    "missed"
                };
                format!(
                    "{label} = {:.4} ± {:.4} (worst {:.4}; target {target}): {verdict}",
                    s.mean, s.sd, s.max
                )
            })
            .collect();
        let _ = writeln!(
            md,
            "- `{}` at Fr1 = {}, y1/l0 = {} ({} of {} members completed): {}.",
            rr.row.variant,
            rr.row.froude,
            rr.row.y1_over_l0,
            ok.len(),
            rr.runs.len(),
            verdicts.join("; ")
        );
    }
    md
}

/// Which resolutions each variant of the plan ran at (for the reading).
fn coverage(plan: &Plan) -> String {
    let mut by_variant: Vec<(&str, Vec<Real>)> = Vec::new();
    for r in plan {
        match by_variant.iter_mut().find(|(v, _)| *v == r.variant) {
            Some((_, res)) if !res.contains(&r.y1_over_l0) => res.push(r.y1_over_l0),
            Some(_) => {}
            None => by_variant.push((&r.variant, vec![r.y1_over_l0])),
        }
    }
    let parts: Vec<String> = by_variant
        .iter()
        .map(|(v, res)| {
            let res: Vec<String> = res.iter().map(|x| x.to_string()).collect();
            format!("`{v}` at y1/l0 = {}", res.join(", "))
        })
        .collect();
    format!("- **Resolutions run**: {}.\n", parts.join("; "))
}

/// The rows of a study at one Fr1 and y1/l0: (variant, its members).
struct Group<'a> {
    froude: Real,
    y1_over_l0: Real,
    rows: Vec<(&'a str, &'a [ClassicalJump])>,
}

/// A variant's spread of one figure.
type Named<'a> = (&'a str, Spread);

/// Which variants differ beyond the spread in a group of rows at the same
/// Fr1 and y1/l0: for each figure, the variant closest to the theory and
/// the ones it is clearly closer than (the mean error plus its standard
/// deviation below the other's mean error minus its standard deviation);
/// the rest are within the spread of it.
fn significance(groups: &[Group]) -> String {
    let mut md = String::new();
    for Group {
        froude: fr,
        y1_over_l0: res,
        rows,
    } in groups.iter().filter(|g| g.rows.len() > 1)
    {
        for (label, f, _) in ERRORS {
            let spreads: Vec<(&str, Spread)> = rows
                .iter()
                .map(|(v, runs)| (*v, Spread::of(completed(runs).map(f))))
                .filter(|(_, s)| s.n > 0)
                .collect();
            let Some((best, bs)) = spreads.iter().min_by(|a, b| a.1.mean.total_cmp(&b.1.mean))
            else {
                continue;
            };
            let (clear, within): (Vec<&Named>, Vec<&Named>) = spreads
                .iter()
                .filter(|(v, _)| v != best)
                .partition(|(_, s)| bs.clearly_below(s));
            let names = |v: &[&Named]| {
                if v.is_empty() {
                    "none".to_string()
                } else {
                    v.iter()
                        .map(|(n, _)| format!("`{n}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                }
            };
            let _ = writeln!(
                md,
                "- Fr1 = {fr}, y1/l0 = {res}, {label}: `{best}` is smallest ({:.4} ± {:.4}); clearly smaller than {}; within the spread: {}.",
                bs.mean,
                bs.sd,
                names(&clear),
                names(&within)
            );
        }
    }
    if md.is_empty() {
        md.push_str("- No Fr1 and y1/l0 here has more than one variant.\n");
    }
    md
}

/// Run the plan and write the report into `out`.
pub fn run(
    out: &Path,
    plan: &Plan,
    passes: Real,
    sets: &[String],
    exec: &Execution,
    log: &(dyn Fn(&str) + Sync),
) -> Result<(), StudyError> {
    std::fs::create_dir_all(out).map_err(|e| StudyError::io(out, e))?;
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("variants");
    let variants: Vec<VariantConfig> = plan
        .iter()
        .map(|r| config::load_variant(&dir.join(format!("{}.toml", r.variant)), &[]))
        .collect::<Result<_, _>>()?;
    let (rows, made) = run_all(plan, &variants, passes, sets, exec, log)?;
    let mut loaded: Vec<&VariantConfig> = Vec::new();
    for v in &variants {
        if !loaded.iter().any(|l| l.name == v.name) {
            loaded.push(v);
        }
    }
    let mut md = String::new();
    let _ = writeln!(md, "# Classical hydraulic jump in an open channel\n");
    // From the runs themselves: a kept run may have been made another way than this call's.
    let how: Vec<String> = made
        .iter()
        .map(|m| {
            format!(
                "runs at revision {}; {} run(s) side by side, {} thread(s) each",
                m.revision, m.jobs, m.threads
            )
        })
        .collect();
    let _ = writeln!(
        md,
        "Generated by `mpslab classical-jump`; do not edit by hand. mpslab {}, {}, so a runtime is the cost of a run beside another.\n",
        crate::run::record::VERSION,
        how.join("; and ")
    );
    if !sets.is_empty() {
        let _ = writeln!(
            md,
            "Scene overrides on every run: {}.\n",
            sets.iter()
                .map(|s| format!("`{s}`"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let _ = writeln!(
        md,
        "Variants (c = √(γ/(ρα)) is the effective sound speed of the pressure equation):\n\n{}",
        crate::studies::variant_table::variant_table(&loaded, 1000.0)
    );
    let _ = writeln!(md, "{}", SETUP);
    let _ = writeln!(
        md,
        "## Results\n\nEach row is an ensemble: runs that differ only by a perturbation of the initial fluid positions \
         by up to {PERTURBATION:e} l0 (seeds 1 to N). A cell is the mean over the members that completed, ± the \
         standard deviation between members, [min–max]; one figure for a single member. Each member's figure is a \
         mean over the settled half of its run; a member with no such figure (no roller found, say) is left out of that \
         cell only, and a diverged member out of every accuracy cell. Targets (issue 13, best variant at y1/l0 = 20): y2 within {:.0} % of \
         Bélanger, |drift| ≤ {} V1, |mass imbalance| ≤ {:.0} %.\n",
        100.0 * Y2_TARGET,
        DRIFT_TARGET,
        100.0 * MASS_TARGET
    );
    let _ = writeln!(
        md,
        "| variant | Fr1 | y1/l0 | runs | y2/y2* | toe x1/y1 | drift/V1 | Lr/Lr,Hager | ΔE/ΔE,theory | mass imbalance (%) | particles | steps | simulated (s) | runtime (s) | status |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    let mut csv = String::from("variant,froude,y1_over_l0,member,quantity,value\n");
    for rr in &rows {
        let f = figures_of(&rr.runs);
        let first = &rr.runs[0];
        let d = |n: usize| move |v: Real| format!("{v:.n$}");
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.1} | {} | {} |",
            first.run.variant,
            rr.row.froude,
            rr.row.y1_over_l0,
            rr.runs.len(),
            f.y2.cell(d(3)),
            f.toe.cell(d(1)),
            f.drift.cell(d(4)),
            f.roller.cell(d(2)),
            f.head_loss.cell(d(2)),
            f.mass.cell(|v| format!("{:.2}", 100.0 * v)),
            first.run.particles,
            Spread::of(rr.runs.iter().map(|r| r.run.steps as Real)).cell(d(0)),
            first.end_time,
            f.wall.cell(d(0)),
            status_cell(&rr.runs)
        );
        for r in &rr.runs {
            let m = &r.measured;
            let member = r.member.map(|m| m.to_string()).unwrap_or_default();
            for (q, v) in [
                ("y2_over_belanger", r.y2_over_belanger()),
                ("y2_std_over_belanger", m.y2.1 / r.y2_belanger),
                ("toe_over_y1", m.toe.0 / r.y1),
                ("toe_std_over_y1", m.toe.1 / r.y1),
                ("roller_over_hager", r.roller_over_hager()),
                ("toe_drift_over_v1", r.toe_drift_over_v1()),
                ("mass_imbalance", m.mass_imbalance),
                ("head_loss_over_theory", r.head_loss_over_theory()),
                ("wall_seconds", r.run.wall_seconds),
                ("diverged", if r.run.diverged.is_some() { 1.0 } else { 0.0 }),
            ] {
                let _ = writeln!(
                    csv,
                    "{},{},{},{member},{q},{v}",
                    r.run.variant, r.froude, r.y1_over_l0
                );
            }
        }
    }
    // Groups of rows at the same Fr1 and y1/l0, for the differences that count.
    let mut groups: Vec<Group> = Vec::new();
    for rr in &rows {
        let entry = (rr.row.variant.as_str(), rr.runs.as_slice());
        match groups
            .iter_mut()
            .find(|g| g.froude == rr.row.froude && g.y1_over_l0 == rr.row.y1_over_l0)
        {
            Some(g) => g.rows.push(entry),
            None => groups.push(Group {
                froude: rr.row.froude,
                y1_over_l0: rr.row.y1_over_l0,
                rows: vec![entry],
            }),
        }
    }
    let _ = writeln!(md, "\n### Targets\n\n{}", targets(&rows));
    let _ = writeln!(
        md,
        "\n### Which differences count\n\nA variant is closer to the theory than another only where its mean error plus its \
         standard deviation is below the other's mean error minus its standard deviation; otherwise the difference may be \
         run-to-run noise. Over the completed members of each ensemble:\n\n{}",
        significance(&groups)
    );
    std::fs::write(out.join("results.csv"), csv).map_err(|e| StudyError::io(out, e))?;
    let all: Vec<&ClassicalJump> = rows.iter().flat_map(|r| r.runs.iter()).collect();
    write_series(out, &all)?;
    // The figures show each row's first member.
    let firsts: Vec<&ClassicalJump> = rows.iter().map(|r| &r.runs[0]).collect();
    figures(out, &firsts, &mut md)?;
    let _ = writeln!(md, "{}{}", READING, coverage(plan));
    std::fs::write(out.join("README.md"), md).map_err(|e| StudyError::io(out, e))?;
    Ok(())
}

/// Every run's samples and time-averaged surface velocity, one CSV each in `runs/`.
fn write_series(out: &Path, runs: &[&ClassicalJump]) -> Result<(), StudyError> {
    let dir = out.join("runs");
    // The report's own folder: series of runs no longer in the plan go.
    if dir.exists() {
        std::fs::remove_dir_all(&dir).map_err(|e| StudyError::io(&dir, e))?;
    }
    std::fs::create_dir_all(&dir).map_err(|e| StudyError::io(&dir, e))?;
    for r in runs {
        let member = r.member.map(|m| format!("_e{m}")).unwrap_or_default();
        let stem = format!(
            "{}_fr{}_y1l0_{}{member}",
            r.run.variant, r.froude, r.y1_over_l0
        );
        let mut s = String::from("t,toe,y2,e1,e2,n_in,n_out\n");
        for q in &r.samples {
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{}",
                q.t, q.toe, q.y2, q.e1, q.e2, q.n_in, q.n_out
            );
        }
        let path = dir.join(format!("{stem}_samples.csv"));
        std::fs::write(&path, s).map_err(|e| StudyError::io(&path, e))?;
        let mut s = String::from("xi,surface_u\n");
        for (x, u) in &r.measured.surface {
            let _ = writeln!(s, "{x},{u}");
        }
        let path = dir.join(format!("{stem}_surface.csv"));
        std::fs::write(&path, s).map_err(|e| StudyError::io(&path, e))?;
    }
    Ok(())
}

fn figures(out: &Path, runs: &[&ClassicalJump], md: &mut String) -> Result<(), StudyError> {
    let colour = |k: usize| PALETTE[k % PALETTE.len()];
    let lines: Vec<Line> = runs
        .iter()
        .enumerate()
        .map(|(k, r)| Line {
            label: format!(
                "{} Fr1 = {} y1/l0 = {}",
                r.run.variant, r.froude, r.y1_over_l0
            ),
            points: r
                .samples
                .iter()
                .filter(|s| s.toe.is_finite())
                .map(|s| (s.t * r.v1 / r.y1, s.toe / r.y1))
                .collect(),
            colour: colour(k),
            markers: false,
        })
        .collect();
    plot::chart(
        &out.join("toe.svg"),
        "toe position against time",
        "t V1 / y1",
        "x1 / y1 (inflow face at 0)",
        &lines,
        &Vec::<Markers>::new(),
    )?;
    let _ = writeln!(md, "\n![toe position](toe.svg)\n");
    let lines: Vec<Line> = runs
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let s = r.samples.last();
            let toe = s.map(|s| s.toe).unwrap_or(Real::NAN);
            Line {
                label: format!(
                    "{} Fr1 = {} y1/l0 = {}",
                    r.run.variant, r.froude, r.y1_over_l0
                ),
                points: r
                    .final_profile
                    .iter()
                    .map(|(x, h)| ((x - toe) / r.y2_belanger, h / r.y2_belanger))
                    .collect(),
                colour: colour(k),
                markers: false,
            }
        })
        .collect();
    plot::chart(
        &out.join("profiles.svg"),
        "depth at the end of each run, in the toe's frame (Bélanger's y2 = 1)",
        "(x − x1) / y2*",
        "h / y2*",
        &lines,
        &Vec::<Markers>::new(),
    )?;
    let _ = writeln!(md, "![final depth profiles](profiles.svg)\n");
    Ok(())
}

const SETUP: &str = "## Set-up\n\n\
`scenes/classical_jump.toml`, kind `classical_jump`, effect `open_channel`. A stream y1 = 0.1 m deep at \
V1 = Fr1 √(g y1) enters at x = 0; the fluid starts as the conjugate step profile (y1 at V1 up to the toe at \
20 y1, Bélanger's y2* at q/y2* behind it, for 6 y2*), and the outflow buffer moves at q / y_t with the \
tailwater y_t = y2*, which holds the level at its face at y_t (it drains more than the inflow when the water \
there stands higher, less when lower). Both buffers are eight columns of particles whose pressure is \
solved with the fluid's and whose motion is prescribed (after Shakibaeinia & Jin 2010); the inflow's \
discharge is exact by construction. Fluid that flows back upstream past the inflow face is removed and counted \
with the outflow (`open_channel.remove_backflow`). The run lasts two flushing times of the channel behind the toe \
(2 · 6 y2* / V2) plus the inflow's time to the toe; the settled part is its second half.\n\n\
Measured every 0.05 s: the toe x1, the first point from the inflow where the smoothed depth reaches \
y1 + ¼(y2* − y1); y2, the median depth of the plateau [x1 + 4.5 y2*, outflow − y2*]; the roller length Lr, \
from the toe to where the surface velocity (mean u of the top two layers, time-averaged in the toe's frame) \
turns positive for good (three bins) behind its most negative point; the head loss, from the specific energy \
h + u²/2g over [x1 − 6 y1, x1 − 2 y1] and on the plateau; the mass imbalance, (particles out − particles in) \
/ particles in over the settled part, from the buffers' counters. Theory (`../shared/reference/README.md`): \
Bélanger y2*/y1 = ½(√(1 + 8 Fr1²) − 1); Hager, Bremen & Kawagoshi (1990) Lr/y1 = −12 + 160 tanh(Fr1/20) \
(fitted for 2.5 < Fr1 < 8, so no Fr1 = 2 figure is a test of it); ΔE = (y2 − y1)³ / (4 y1 y2).\n";

const READING: &str = "## Reading\n\n\
- **y2 is held by the outflow, not predicted by the scheme.** The outflow buffer drains q / y_t per unit \
depth, so in a settled run the plateau stands at y_t = y2* whatever the scheme does; y2/y2* therefore \
checks the boundary's level control, not the jump. What the scheme decides is where the jump stands: a \
jump whose own conjugate depth differs from the tailwater moves (upstream when the tailwater is higher). \
The toe's drift is the test of the jump's momentum balance, and its spread the test of its steadiness. \
A run whose toe still drifts by more than the target is not settled: its y2/y2* and mass imbalance \
describe a transient, not the boundary's level control.\n\
- **Read a figure against its spread.** The members of a row differ only by 1e-6 l0 in their start, yet their \
figures differ by the standard deviations in the table: the jump is chaotic at these resolutions, so one run \
(or one revision against another) says little, and a difference between two variants smaller than the spread is \
not a result. *Which differences count* lists those that exceed it.\n\
- **The start is violent.** The conjugate step has a vertical face y2* − y1 high; it collapses upstream \
over the incoming stream as a plunging tongue before the roller forms, so the toe first runs upstream \
(the figure of the toe), and the measurement uses only the second half of the run.\n\
- **Missing from this report**, with the reason: Fr1 = 6 for every variant but `fast`, and Fr1 = 8 \
(about 15 and 30 minutes a run at y1/l0 = 5; `mpslab classical-jump` runs any plan, see `report::plan`), and y1/l0 = 20, the issue's resolution for its \
targets, beyond Fr1 = 2 (Fr1 = 8 there is about 3·10⁵ particles for 1.4·10⁵ steps, days on 2 cores), \
more than three members at y1/l0 = 20 (one member takes about 17 minutes on 2 threads), every variant \
but `fast` beyond y1/l0 = 5 (see the resolutions run below), and `tanaka_masunaga`, \
which diverges in a tank at rest (the validation report). Only Fr1 = 2 reaches the issue's y1/l0 = 20, so only there can its \
targets be called met or missed; the other rows show where the coarse runs stand.\n";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_row_is_an_ensemble_but_the_finest_is_capped() {
        let p = plan(false, 5);
        assert!(p.iter().all(|r| r.members
            == if r.y1_over_l0 == 20.0 {
                FINEST_MEMBERS
            } else {
                5
            }));
        assert!(plan(false, 1).iter().all(|r| r.members == 1));
    }

    /// Members whose y2 stands `errors` off Bélanger's (drift and mass 0).
    fn ensemble(errors: &[Real]) -> Vec<ClassicalJump> {
        errors
            .iter()
            .map(|e| {
                let mut r = ClassicalJump {
                    y2_belanger: 1.0,
                    v1: 1.0,
                    ..Default::default()
                };
                r.measured.y2.0 = 1.0 + e;
                r
            })
            .collect()
    }

    /// A kept run made before a defaulted parameter existed (its key lacks
    /// the line) is taken back; one with any setting changed is not.
    #[test]
    fn kept_runs_match_on_resolved_settings_not_on_text() {
        let mut hs = config::load_variant(Path::new("variants/hs_symmetric_gc.toml"), &[]).unwrap();
        let text = toml::to_string(&hs).unwrap();
        let rest = "scene\nfroude = 2\nmember = Some(1)\n".to_string();
        let task = Task {
            row: 0,
            member: Some(1),
            name: "hs".into(),
            file: None,
            key: format!("{text}\n{rest}"),
            rest: rest.clone(),
        };
        assert!(same_settings(&task.key, &task, &hs));
        // The same settings written without the defaulted `gamma = 0.0`.
        let old: String = text
            .lines()
            .filter(|l| !l.starts_with("gamma"))
            .map(|l| format!("{l}\n"))
            .collect();
        assert_ne!(old, text, "the source table has a gamma line to drop");
        assert!(same_settings(&format!("{old}\n{rest}"), &task, &hs));
        // Another case, or another setting, is another run.
        assert!(!same_settings(
            &format!("{text}\nscene\nfroude = 4\nmember = Some(1)\n"),
            &task,
            &hs
        ));
        let key = task.key.clone();
        hs.pressure.compressibility *= 2.0;
        assert!(!same_settings(&key, &task, &hs));
    }

    #[test]
    fn a_difference_counts_only_beyond_the_spread() {
        let (a, b, c) = (
            ensemble(&[0.010, 0.012, 0.008]),
            ensemble(&[0.100, 0.110, 0.090]),
            ensemble(&[0.005, 0.030, 0.016]),
        );
        let group = Group {
            froude: 2.0,
            y1_over_l0: 5.0,
            rows: vec![("a", &a), ("b", &b), ("c", &c)],
        };
        let text = significance(&[group]);
        let line = text.lines().find(|l| l.contains("y2/y2*")).unwrap();
        assert!(
            line.contains("`a` is smallest")
                && line.contains("clearly smaller than `b`; within the spread: `c`"),
            "{line}"
        );
        // A diverged member leaves the figures.
        let mut d = ensemble(&[0.001, 0.001, 0.5]);
        d[2].run.diverged = Some("test".into());
        let group = Group {
            froude: 2.0,
            y1_over_l0: 5.0,
            rows: vec![("b", &b), ("d", &d)],
        };
        let text = significance(&[group]);
        assert!(text.contains("`d` is smallest (0.0010"), "{text}");
    }
}

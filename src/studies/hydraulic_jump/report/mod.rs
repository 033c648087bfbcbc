//! The hydraulic-jump comparison report, generated from stored runs:
//! `reports/hydraulic-jump/README.md`, its figures and `results.csv`. One
//! file per section; [`render`] strings them together.

mod accuracy;
mod cost;
mod figures;
mod resolution;
mod sluice;
mod snapshots;
mod what_ran;

use super::accuracy::{self as acc, Comparison, RunData};
use super::reference::Source;
use crate::math::Real;
use crate::report::plot::PALETTE;
use crate::report::ReportError;
use crate::studies::spread::Spread;
use plotters::style::RGBColor;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// A combination in the cost–accuracy comparison: one variant at one
/// resolution and reservoir reading, over the cases it ran. Each figure is
/// the spread over the ensemble's members (one member: the run itself).
#[derive(Clone, Debug)]
pub struct Combination {
    pub variant: String,
    pub l0: Real,
    pub constant_head: bool,
    pub cases: Vec<Real>,
    /// Cases where some member diverged.
    pub diverged: Vec<Real>,
    /// Members per case.
    pub members: usize,
    /// Total wall time of one member's cases.
    pub wall_seconds: Spread,
    /// How its runs were made, (threads, runs side by side), when every run
    /// was made the same way: wall times compare only between
    /// combinations made alike.
    pub made: Option<(usize, usize)>,
    /// RMS Δx1 (m) and relative Δy2 against the experiment, all cases pooled, per member.
    pub rms_x1: Spread,
    pub rms_y2: Spread,
    pub dominated_by: Vec<String>,
}

impl Combination {
    pub fn label(&self) -> String {
        format!(
            "{} l0={}{}",
            self.variant,
            self.l0,
            if self.constant_head {
                " const-head"
            } else {
                ""
            }
        )
    }
}

/// `v` with `digits` decimals, a dash when not finite.
pub(super) fn f(v: Real, digits: usize) -> String {
    crate::report::fixed(v, digits)
}

/// What the report contains, for the caller and for tests.
#[derive(Clone, Debug)]
pub struct Summary {
    pub runs: usize,
    pub combinations: Vec<Combination>,
    pub files: Vec<String>,
}

/// The tidy `results.csv`.
pub(super) struct Csv(String);

/// The header of `results.csv`.
const CSV_HEADER: &str =
    "section,variant,h0,l0,courant,constant_head,member,source,t,quantity,value\n";

impl Csv {
    pub(super) fn row(
        &mut self,
        section: &str,
        r: Option<&RunData>,
        source: &str,
        t: Real,
        quantity: &str,
        value: Real,
    ) {
        // The variant file's own name, and the Courant number in its own
        // column (empty for a fixed step), though labels and figures name
        // a combination "variant C=…" when the runs differ in it.
        let (v, h, l, c, ch, m) = match r {
            Some(r) => (
                r.record.variant.name.as_str(),
                r.h0.to_string(),
                r.l0.to_string(),
                r.record
                    .scene
                    .time_step
                    .courant()
                    .map(|c| c.to_string())
                    .unwrap_or_default(),
                r.constant_head.to_string(),
                r.member.map(|m| m.to_string()).unwrap_or_default(),
            ),
            None => Default::default(),
        };
        let _ = writeln!(
            self.0,
            "{section},{v},{h},{l},{c},{ch},{m},{source},{t},{quantity},{value}"
        );
    }
}

/// A combination's key: (variant, l0 in µm, constant head); the variant
/// name carries the Courant number where the runs differ in it.
pub(super) fn key(r: &RunData) -> (String, u64, bool) {
    (
        r.variant.clone(),
        (r.l0 * 1e6).round() as u64,
        r.constant_head,
    )
}

/// The members of one combination on one case.
pub(super) struct Group {
    pub key: (String, u64, bool),
    pub h0: Real,
    /// Indices into `Ctx::runs`, by member.
    pub runs: Vec<usize>,
}

impl Group {
    /// "3 of 5 diverged (first at t = 4.20 s, courant)" or "completed";
    /// with the first diverged member's fastest particle where its record
    /// has one ("…, escaped; fastest 31.0 m/s at t = 4.97 s"), since a
    /// burst may come long before the check that ends the run.
    pub fn status(&self, runs: &[RunData]) -> String {
        // Each diverged member's divergence, beside its record's fastest particle.
        let d: Vec<_> = self
            .runs
            .iter()
            .filter_map(|&k| {
                let r = &runs[k].record;
                r.diverged.as_ref().map(|d| (d, r.fastest))
            })
            .collect();
        let Some((first, fastest)) = d.iter().min_by(|a, b| a.0.time.total_cmp(&b.0.time)) else {
            return "completed".into();
        };
        let cause = match fastest.seen() {
            Some(f) => format!(
                "{}; fastest {:.1} m/s at t = {:.2} s",
                first.kind, f.speed, f.time
            ),
            None => first.kind.clone(),
        };
        if self.runs.len() == 1 {
            format!("diverged at t = {:.2} s ({cause})", first.time)
        } else {
            format!(
                "{} of {} diverged (first at t = {:.2} s, {cause})",
                d.len(),
                self.runs.len(),
                first.time
            )
        }
    }
}

/// What every section reads: the runs and what is derived from them once.
pub(super) struct Ctx<'a> {
    pub runs_dir: &'a Path,
    pub out: &'a Path,
    pub runs: Vec<RunData>,
    /// Variant names, sorted.
    pub variants: Vec<String>,
    /// Reservoir levels h0, sorted.
    pub cases: Vec<Real>,
    /// The main resolution: the one with the most runs (ties: the coarsest).
    pub main_l0: Real,
    /// Each run against each source.
    pub comparisons: Vec<[Comparison; 3]>,
    /// The runs of each combination and case, sorted by combination then h0.
    pub groups: Vec<Group>,
    /// The most members any group has.
    pub members: usize,
    /// The runs differ in their Courant number, which their variant names carry.
    pub courant_axis: bool,
}

impl<'a> Ctx<'a> {
    fn new(runs_dir: &'a Path, out: &'a Path, mut runs: Vec<RunData>) -> Self {
        // Runs at several Courant numbers (a sweep's `courant` axis) are
        // told apart as combinations by the number in their name.
        let courants: std::collections::BTreeSet<Option<u64>> = runs
            .iter()
            .map(|r| {
                r.record
                    .scene
                    .time_step
                    .courant()
                    .map(|c| (c * 1e6).round() as u64)
            })
            .collect();
        let courant_axis = courants.len() > 1;
        if courant_axis {
            for r in &mut runs {
                if let Some(c) = r.record.scene.time_step.courant() {
                    r.variant = format!("{} C={c}", r.variant);
                }
            }
        }
        let mut variants: Vec<String> = runs.iter().map(|r| r.variant.clone()).collect();
        variants.sort();
        variants.dedup();
        let mut cases: Vec<Real> = runs.iter().map(|r| r.h0).collect();
        cases.sort_by(|a, b| a.total_cmp(b));
        cases.dedup();
        let mut by_l0: BTreeMap<u64, usize> = BTreeMap::new();
        for r in &runs {
            *by_l0.entry((r.l0 * 1e6).round() as u64).or_default() += 1;
        }
        let main_l0 = by_l0
            .iter()
            .max_by(|a, b| a.1.cmp(b.1).then(a.0.cmp(b.0)))
            .map(|(k, _)| *k as Real / 1e6)
            .unwrap_or(0.0);
        let comparisons = runs
            .iter()
            .map(|r| Source::ALL.map(|s| acc::compare(r, s)))
            .collect();
        let mut by_group: BTreeMap<((String, u64, bool), u64), Vec<usize>> = BTreeMap::new();
        for (k, r) in runs.iter().enumerate() {
            by_group
                .entry((key(r), (r.h0 * 1e3).round() as u64))
                .or_default()
                .push(k);
        }
        let groups: Vec<Group> = by_group
            .into_iter()
            .map(|((key, _), idx)| Group {
                h0: runs[idx[0]].h0,
                key,
                runs: idx,
            })
            .collect();
        let members = groups.iter().map(|g| g.runs.len()).max().unwrap_or(1);
        Self {
            runs_dir,
            out,
            runs,
            variants,
            cases,
            main_l0,
            comparisons,
            groups,
            members,
            courant_axis,
        }
    }

    /// A variant's colour in every figure.
    pub fn colour(&self, v: &str) -> RGBColor {
        PALETTE[self.variants.iter().position(|x| x == v).unwrap_or(0) % PALETTE.len()]
    }
}

/// The report as it is written: the Markdown, the tidy CSV and the files made.
pub(super) struct Doc {
    pub md: String,
    pub csv: Csv,
    pub files: Vec<String>,
}

/// Render the report from the runs under `runs_dir` into `out`.
pub fn render(runs_dir: &Path, out: &Path) -> Result<Summary, ReportError> {
    let runs = acc::load_all(runs_dir);
    if runs.is_empty() {
        return Err(ReportError::NoData {
            path: runs_dir.to_path_buf(),
            message: "no hydraulic-jump run records found".into(),
        });
    }
    crate::report::create_dir(out)?;
    let ctx = Ctx::new(runs_dir, out, runs);
    let mut doc = Doc {
        md: String::new(),
        csv: Csv(String::from(CSV_HEADER)),
        files: Vec::new(),
    };
    header(&ctx, &mut doc);
    what_ran::what_ran(&ctx, &mut doc);
    what_ran::definitions(&mut doc);
    figures::figures(&ctx, &mut doc)?;
    accuracy::accuracy(&ctx, &mut doc);
    let mut combos = accuracy::overall(&ctx, &mut doc);
    cost::cost(&ctx, &mut doc);
    cost::pareto(&ctx, &mut doc, &mut combos)?;
    snapshots::snapshots(&ctx, &mut doc)?;
    resolution::resolution(&ctx, &mut doc, &combos)?;
    sluice::sluice(&ctx, &mut doc);
    let Doc {
        mut md,
        csv,
        mut files,
    } = doc;
    let _ = writeln!(md, "All numbers of this report are in [results.csv](results.csv) (tidy: section, variant, h0, l0, courant, constant_head, member, source, t, quantity, value; courant is empty for a fixed step).");
    crate::report::write(out, "README.md", &md)?;
    crate::report::write(out, "results.csv", &csv.0)?;
    files.push("README.md".into());
    files.push("results.csv".into());
    remove_stale(out, &files)?;
    Ok(Summary {
        runs: ctx.runs.len(),
        combinations: combos,
        files,
    })
}

/// Remove the figures and pictures of an earlier report that this one did
/// not write (a case or reading no longer in the runs), so that the folder
/// holds exactly what the README shows.
fn remove_stale(out: &Path, files: &[String]) -> Result<(), ReportError> {
    for sub in ["", "snapshots"] {
        let dir = out.join(sub);
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            let generated = p.extension().is_some_and(|x| x == "svg" || x == "png");
            let name = if sub.is_empty() {
                e.file_name().to_string_lossy().to_string()
            } else {
                format!("{sub}/{}", e.file_name().to_string_lossy())
            };
            if generated && !files.contains(&name) {
                std::fs::remove_file(&p).map_err(|err| ReportError::io(&p, err))?;
            }
        }
    }
    Ok(())
}

/// The title and where the report comes from.
fn header(ctx: &Ctx, doc: &mut Doc) {
    let md = &mut doc.md;
    let _ = writeln!(
        md,
        "# Hydraulic jump: accuracy against López et al. (2010) and what it costs\n"
    );
    let _ = writeln!(
        md,
        "Generated by `mpslab report {}` from {} stored runs; do not edit by hand. The seed study is Yulianto (2023), \
         Indonesian J. Phys. 34(1); the experiment and SPH are López, Marivela & Garrote (2010), J. Hydraul. Res. 48:142, \
         as tabulated by the seed.\n",
        ctx.runs_dir.display(),
        ctx.runs.len()
    );
}

//! What every section of the validation report shares: how much to run,
//! where to write, the variants, and the cell formats.

use super::case::RunInfo;
use crate::config::VariantConfig;
use crate::math::Real;
use crate::report::plot::PALETTE;
use crate::studies::jobs::{side_by_side, threads_each};
use crate::studies::spread::{members, Spread, PERTURBATION};
use crate::studies::StudyError;
use plotters::style::RGBColor;
use std::path::{Path, PathBuf};

/// How much to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Depth {
    /// Coarse resolutions, short runs (minutes).
    Quick,
    /// The resolutions of the committed report (tens of minutes on 2 cores).
    Full,
}

/// What every section reads.
pub(super) struct Ctx<'a> {
    /// The report folder.
    pub out: &'a Path,
    pub depth: Depth,
    /// Every variant file in `variants/`, loaded.
    pub vs: &'a [(PathBuf, VariantConfig)],
    /// Members of each ensemble, in the sections that run ensembles.
    pub ensemble: u32,
    /// Runs side by side, in the sections that share their runs out.
    pub jobs: usize,
}

/// The colour of the k-th line of a figure.
pub(super) fn colour(k: usize) -> RGBColor {
    PALETTE[k % PALETTE.len()]
}

/// `v` as a percentage with two decimals, a dash when not finite.
pub(super) fn pct(v: Real) -> String {
    if v.is_finite() {
        format!("{:.2} %", 100.0 * v)
    } else {
        "–".into()
    }
}

/// How a run ended, in a cell.
pub(super) fn status(r: &RunInfo) -> String {
    match &r.diverged {
        None => "completed".into(),
        Some(m) => format!("**diverged**: {}", m.chars().take(120).collect::<String>()),
    }
}

/// How the members of an ensemble ended, in a cell: `completed`, or how
/// many of them diverged and the first one's reason.
pub(super) fn ensemble_status(members: usize, completed: usize, first: Option<&str>) -> String {
    match first {
        None => "completed".into(),
        Some(m) => format!(
            "**{} of {members} diverged**, first: {}",
            members - completed,
            m.chars().take(120).collect::<String>()
        ),
    }
}

/// The members of one case of an ensemble, as they ended.
pub struct Members<'a, T> {
    /// The completed members' results.
    pub completed: Vec<&'a T>,
    /// Members run.
    pub count: usize,
    /// Why the first diverged member stopped.
    pub first_divergence: Option<String>,
    /// The members' mean runtime, s.
    pub wall_seconds: Real,
}

impl<'a, T> Members<'a, T> {
    /// The members `all`, each run's record read by `run`.
    pub fn of(all: &[&'a T], run: impl Fn(&T) -> &RunInfo) -> Self {
        Self {
            completed: all
                .iter()
                .copied()
                .filter(|r| run(r).diverged.is_none())
                .collect(),
            count: all.len(),
            first_divergence: all.iter().find_map(|r| run(r).diverged.clone()),
            wall_seconds: Spread::of(all.iter().map(|r| run(r).wall_seconds)).mean,
        }
    }

    /// `k of n` completed.
    pub fn completed_cell(&self) -> String {
        format!("{} of {}", self.completed.len(), self.count)
    }

    /// How the members ended, in a cell (see [`ensemble_status`]).
    pub fn status(&self) -> String {
        ensemble_status(
            self.count,
            self.completed.len(),
            self.first_divergence.as_deref(),
        )
    }

    /// A verdict on the completed members, missed when any member diverged.
    pub fn judge(&self, v: Verdict) -> Verdict {
        if self.first_divergence.is_some() {
            Verdict::Missed
        } else {
            v
        }
    }

    /// Verdicts as marks (✓ ✗ ~), each judged by [`Members::judge`].
    pub fn marks(&self, v: &[Verdict]) -> String {
        v.iter().map(|&v| self.judge(v).mark()).collect()
    }
}

/// How a section's runs were shared out: ensembles of `members`, `jobs`
/// runs side by side on `threads_each` threads each.
#[derive(Clone, Copy, Debug)]
pub(super) struct Sharing {
    pub members: usize,
    pub jobs: usize,
    pub threads_each: usize,
}

impl Sharing {
    /// The paragraph that says how a section's ensembles were made and run;
    /// `figures` (a sentence) says what each figure of its table is.
    pub fn paragraph(&self, figures: &str) -> String {
        format!(
            "Every case is an ensemble of {} member(s), their fluid positions moved by up to {PERTURBATION:e} l0 by a \
             generator seeded with the member number; {figures} Runtime: the members' mean, with {} run(s) side by \
             side on {} thread(s) each.\n",
            self.members, self.jobs, self.threads_each
        )
    }
}

/// One case of a section with its members' results, in member order.
pub(super) struct Ensemble<C, T> {
    pub case: C,
    pub runs: Vec<(Option<u32>, T)>,
}

impl<C, T> Ensemble<C, T> {
    /// The members' results, in member order.
    pub fn results(&self) -> Vec<&T> {
        self.runs.iter().map(|(_, r)| r).collect()
    }
}

/// Run every case of a section as an ensemble of `ctx.ensemble` members
/// ([`members`]), `ctx.jobs` runs side by side: the runs of the costliest
/// cases first (workers take the next as they finish), ties in case order.
/// Logs the plan, prints each run's `label` as it finishes, and returns the
/// cases in their order, each with its members' results.
pub(super) fn run_ensembles<C: Sync, T: Send>(
    ctx: &Ctx,
    what: &str,
    cases: Vec<C>,
    log: &mut dyn FnMut(&str),
    cost: impl Fn(&C) -> Real,
    run: impl Fn(&C, Option<u32>) -> Result<T, StudyError> + Sync,
    label: impl Fn(&C, Option<u32>, &T) -> String + Sync,
) -> Result<(Vec<Ensemble<C, T>>, Sharing), StudyError> {
    let seeds = members(ctx.ensemble);
    let all: Vec<(usize, Option<u32>)> = (0..cases.len())
        .flat_map(|c| seeds.iter().map(move |&m| (c, m)))
        .collect();
    let mut order: Vec<usize> = (0..all.len()).collect();
    order.sort_by(|&a, &b| cost(&cases[all[b].0]).total_cmp(&cost(&cases[all[a].0])));
    let count = all.len();
    let jobs = ctx.jobs.clamp(1, count.max(1));
    let threads_each = threads_each(rayon::current_num_threads(), jobs);
    log(&format!(
        "{what}: {count} runs ({} member(s) per case), {jobs} side by side on {threads_each} thread(s) each",
        seeds.len()
    ));
    let started = std::time::Instant::now();
    let done = side_by_side(count, jobs, threads_each, |k| {
        let (c, member) = all[order[k]];
        let r = run(&cases[c], member)?;
        eprintln!(
            "[{:7.1} s] {what} {}",
            started.elapsed().as_secs_f64(),
            label(&cases[c], member, &r)
        );
        Ok(r)
    })?;
    let mut slots: Vec<Option<T>> = (0..count).map(|_| None).collect();
    for (&k, r) in order.iter().zip(done) {
        slots[k] = Some(r);
    }
    let mut slots = slots
        .into_iter()
        .map(|r| r.expect("order is a permutation of the runs"));
    let ensembles = cases
        .into_iter()
        .map(|case| Ensemble {
            case,
            runs: seeds
                .iter()
                .map(|&m| (m, slots.next().expect("one run per case and member")))
                .collect(),
        })
        .collect();
    Ok((
        ensembles,
        Sharing {
            members: seeds.len(),
            jobs,
            threads_each,
        },
    ))
}

/// The end of a run's progress line: its member, wall time and whether it
/// diverged.
pub(super) fn progress(member: Option<u32>, r: &RunInfo) -> String {
    format!(
        "member {}: {:.0} s{}",
        member.map_or("–".into(), |m| m.to_string()),
        r.wall_seconds,
        if r.diverged.is_some() {
            ", diverged"
        } else {
            ""
        }
    )
}

/// A target against an ensemble: met or missed beyond the members' spread,
/// or not decided by it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    Met,
    Missed,
    Undecided,
}

impl Verdict {
    /// |x| ≤ `target` judged on the spread of x: met when the mean is
    /// inside by more than its standard deviation, missed when it is
    /// outside by more, undecided when the members straddle the target
    /// (and missed when no member gave a value).
    pub fn within(e: &Spread, target: Real) -> Self {
        if e.n == 0 || e.mean.abs() - e.sd > target {
            Verdict::Missed
        } else if e.mean.abs() + e.sd <= target {
            Verdict::Met
        } else {
            Verdict::Undecided
        }
    }

    /// All of them: missed when one is, met when all are.
    pub fn all(v: impl IntoIterator<Item = Verdict>) -> Self {
        v.into_iter().fold(Verdict::Met, |a, b| match (a, b) {
            (Verdict::Missed, _) | (_, Verdict::Missed) => Verdict::Missed,
            (Verdict::Met, Verdict::Met) => Verdict::Met,
            _ => Verdict::Undecided,
        })
    }

    /// As a cell: ✓, ✗ or the words.
    pub fn cell(self) -> &'static str {
        match self {
            Verdict::Met => "✓",
            Verdict::Missed => "✗",
            Verdict::Undecided => "within the spread",
        }
    }

    /// As one mark of several in a cell: ✓, ✗ or ~.
    pub fn mark(self) -> &'static str {
        match self {
            Verdict::Met => "✓",
            Verdict::Missed => "✗",
            Verdict::Undecided => "~",
        }
    }
}

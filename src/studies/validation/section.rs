//! What every section of the validation report shares: how much to run,
//! where to write, the variants, and the cell formats.

use super::case::RunInfo;
use crate::config::VariantConfig;
use crate::math::Real;
use crate::report::plot::PALETTE;
use crate::studies::spread::Spread;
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

/// A target met or missed.
pub(super) fn mark(ok: bool) -> &'static str {
    if ok {
        "✓"
    } else {
        "✗"
    }
}

/// How a run ended, in a cell.
pub(super) fn status(r: &RunInfo) -> String {
    match &r.diverged {
        None => "completed".into(),
        Some(m) => format!("**diverged**: {}", m.chars().take(120).collect::<String>()),
    }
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

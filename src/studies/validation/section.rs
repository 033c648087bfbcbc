//! What every section of the validation report shares: how much to run,
//! where to write, the variants, and the cell formats.

use super::case::RunInfo;
use crate::config::VariantConfig;
use crate::math::Real;
use crate::report::plot::PALETTE;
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

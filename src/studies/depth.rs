//! The depth of water along a channel, from particles (used by the
//! hydraulic-jump measurement and the validation's bore).
//!
//! The channel is cut into bins of width `bin` (default 2 l0) and each bin
//! into cells of height l0 above the floor. The
//! water column of a bin is the run of occupied cells that starts at the
//! floor and continues upward, bridging gaps of at most `gap_cells` empty
//! cells; h is the top of the highest fluid particle in that run plus l0/2.
//! A splash particle above an empty gap is not part of the column, so it
//! does not count.

use crate::math::{Real, Vector};
use crate::particles::Kind;

/// How a depth profile is binned and smoothed.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DepthParams {
    /// Bin width of the depth profile, m.
    pub bin: Real,
    /// Empty cells (of height l0) a water column may bridge.
    pub gap_cells: usize,
    /// Running-median window, bins (odd).
    pub smooth_bins: usize,
}

impl DepthParams {
    /// Bins of 2 l0, one-cell gaps bridged, a running median over 5 bins.
    pub fn for_l0(l0: Real) -> Self {
        Self {
            bin: 2.0 * l0,
            gap_cells: 1,
            smooth_bins: 5,
        }
    }
}

/// A depth profile along x.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Profile {
    /// Bin centres, m.
    pub x: Vec<Real>,
    /// Water-column depth, m (0 for a dry bin).
    pub h: Vec<Real>,
    /// Running median of h.
    pub h_smooth: Vec<Real>,
    /// Mean x-velocity of the column's particles, m/s (NaN for a dry bin).
    pub u: Vec<Real>,
}

/// Depth profile over [x0, x1) above the floor at `floor`.
#[allow(clippy::too_many_arguments)]
pub fn depth_profile(
    pos: &[Vector],
    vel: &[Vector],
    kind: &[Kind],
    x0: Real,
    x1: Real,
    floor: Real,
    l0: Real,
    p: &DepthParams,
) -> Profile {
    let nb = (((x1 - x0) / p.bin).ceil() as usize).max(1);
    // Cells per bin: enough for every particle in range.
    let mut top_y = floor;
    for i in 0..pos.len() {
        if kind[i] == Kind::Fluid && pos[i][0] >= x0 && pos[i][0] < x1 {
            top_y = top_y.max(pos[i][1]);
        }
    }
    let nc = (((top_y - floor) / l0).floor() as usize + 2).min(100_000);
    // Highest particle y per (bin, cell), NaN when empty.
    let mut cell_top = vec![Real::NAN; nb * nc];
    for i in 0..pos.len() {
        let r = pos[i];
        if kind[i] != Kind::Fluid || r[0] < x0 || r[0] >= x1 || r[1] < floor {
            continue;
        }
        let b = (((r[0] - x0) / p.bin) as usize).min(nb - 1);
        let c = (((r[1] - floor) / l0) as usize).min(nc - 1);
        let slot = &mut cell_top[b * nc + c];
        if slot.is_nan() || r[1] > *slot {
            *slot = r[1];
        }
    }
    let mut h = vec![0.0; nb];
    let mut column_top_cell = vec![usize::MAX; nb];
    for b in 0..nb {
        let cells = &cell_top[b * nc..(b + 1) * nc];
        let mut last: Option<usize> = None;
        let mut gap = 0;
        for (c, v) in cells.iter().enumerate() {
            if !v.is_nan() {
                if last.is_none() && c > p.gap_cells {
                    break; // nothing at the floor: a dry bin with splash above
                }
                last = Some(c);
                gap = 0;
            } else if last.is_some() || c > p.gap_cells {
                gap += 1;
                if gap > p.gap_cells {
                    break;
                }
            }
        }
        if let Some(c) = last {
            h[b] = cells[c] - floor + 0.5 * l0;
            column_top_cell[b] = c;
        }
    }
    // Mean velocity of particles inside each column.
    let (mut su, mut cnt) = (vec![0.0; nb], vec![0usize; nb]);
    for i in 0..pos.len() {
        let r = pos[i];
        if kind[i] != Kind::Fluid || r[0] < x0 || r[0] >= x1 || r[1] < floor {
            continue;
        }
        let b = (((r[0] - x0) / p.bin) as usize).min(nb - 1);
        if column_top_cell[b] != usize::MAX && r[1] - floor <= h[b] {
            su[b] += vel[i][0];
            cnt[b] += 1;
        }
    }
    let u = (0..nb)
        .map(|b| {
            if cnt[b] > 0 {
                su[b] / cnt[b] as Real
            } else {
                Real::NAN
            }
        })
        .collect();
    let x = (0..nb).map(|b| x0 + (b as Real + 0.5) * p.bin).collect();
    let h_smooth = running_median(&h, p.smooth_bins);
    Profile { x, h, h_smooth, u }
}

/// Running median with an odd window (shrinking at the ends).
pub fn running_median(v: &[Real], window: usize) -> Vec<Real> {
    let half = window / 2;
    let mut buf = Vec::with_capacity(window);
    (0..v.len())
        .map(|i| {
            let lo = i.saturating_sub(half);
            let hi = (i + half + 1).min(v.len());
            buf.clear();
            buf.extend_from_slice(&v[lo..hi]);
            buf.sort_by(|a, b| a.total_cmp(b));
            buf[buf.len() / 2]
        })
        .collect()
}

//! Measuring a hydraulic jump from particles.
//!
//! **Depth profile h(x)**: see [`crate::studies::depth`].
//!
//! **Depth after the jump y2 and toe x1.** The profile is smoothed by a
//! running median over `smooth_bins` bins. The search runs from `x_start`
//! (one opening height past the gate, where the jet has contracted) to the
//! weir less a margin of `weir_margin` weir heights, where the flow
//! accelerates towards the crest. y2 is the depth of the plateau behind the
//! roller: the median smoothed depth over the downstream half of [x1, end of
//! the search]; x1 is the first position where the smoothed depth exceeds
//! y1 + ½(y2 − y1), y1 being the smallest smoothed depth between x_start and
//! that position (the supercritical jet's depth). The two are found
//! together: starting from y2 = the largest depth, x1 and y2 are updated in
//! turn until the toe stops moving. No jump is reported (x1 = NaN) when
//! y2 < 1.25 y1.
//!
//! **Jet.** The discharge q is measured at the gate (the bin just downstream
//! of it, below the opening); V1 = q / y1, Fr1 = V1 / √(g y1), and the
//! Bélanger conjugate depth is y2* = ½ y1 (√(1 + 8 Fr1²) − 1).
//!
//! **Parked.** A jump whose toe is closer to the weir than its roller length
//! (Hager, Bremen & Kawagoshi 1990: L_r / y1 = −12 + 160 tanh(Fr1/20)) has no
//! room for a roller: it is held by the weir rather than by the tailwater,
//! and is reported as parked, with the toe-to-weir distance.

use crate::geometry::JumpLayout;
use crate::math::{Real, Vector, STANDARD_GRAVITY};
use crate::observe::{ObserveError, Observer};
use crate::particles::Kind;
use crate::sim::Simulation;
pub use crate::studies::depth::{depth_profile, running_median, DepthParams, Profile};
use serde::{Deserialize, Serialize};
use std::io::Write;

/// Parameters of the measurement.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
pub struct JumpParams {
    /// The depth profile's bins, gaps and smoothing (flattened: the
    /// serialized form keeps its `bin`, `gap_cells`, `smooth_bins`).
    #[serde(flatten)]
    pub depth: DepthParams,
    /// Distance past the gate where the search for the toe starts, m.
    pub x_start: Real,
    /// The toe is where the depth has risen by this fraction of y2 − y1.
    pub rise: Real,
    /// Where the search ends: this far upstream of the weir, m.
    pub weir_margin: Real,
}

impl JumpParams {
    /// The measurement at spacing `l0` for a gate `opening` and a weir
    /// `weir_height` high: the search ends 3 weir heights upstream of it.
    pub fn for_l0(l0: Real, opening: Real, weir_height: Real) -> Self {
        Self {
            depth: DepthParams::for_l0(l0),
            x_start: opening,
            rise: 0.5,
            weir_margin: 3.0 * weir_height,
        }
    }
}

/// The jump seen in one profile.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Jump {
    /// Toe position, m from the gate (NaN when there is no jump).
    pub x1: Real,
    /// Jet depth upstream of the toe, m.
    pub y1: Real,
    /// Depth after the jump: the plateau behind the roller, m.
    pub y2: Real,
    /// The plateau y2 was read over, m from the gate.
    pub plateau: (Real, Real),
}

pub fn belanger(y1: Real, fr1: Real) -> Real {
    0.5 * y1 * ((1.0 + 8.0 * fr1 * fr1).sqrt() - 1.0)
}

/// Roller length of a classical jump (Hager, Bremen & Kawagoshi 1990, J.
/// Hydraul. Res. 28:591): L_r = y1 (−12 + 160 tanh(Fr1/20)), fitted for about
/// 2.5 < Fr1 < 8.
pub fn hager_roller(y1: Real, fr1: Real) -> Real {
    y1 * (-12.0 + 160.0 * (fr1 / 20.0).tanh())
}

/// The first crossing of y1 + rise (y2 − y1) from `start`, with y1 the
/// smallest depth before it: (x1, y1), or None without a crossing.
fn toe(
    profile: &Profile,
    p: &JumpParams,
    start: usize,
    end: usize,
    y2: Real,
) -> Option<(Real, Real)> {
    let hs = &profile.h_smooth;
    let mut y1 = hs[start];
    for k in start..end {
        if hs[k] < y1 && hs[k] > 0.0 {
            y1 = hs[k];
        }
        let target = y1 + p.rise * (y2 - y1);
        if y1 > 0.0 && hs[k] >= target {
            if y2 < 1.25 * y1 {
                return None;
            }
            // Interpolate the crossing between bin k-1 and k.
            let x = if k > start && hs[k] > hs[k - 1] {
                let f = (target - hs[k - 1]) / (hs[k] - hs[k - 1]);
                profile.x[k - 1] + f * (profile.x[k] - profile.x[k - 1])
            } else {
                profile.x[k]
            };
            return Some((x, y1));
        }
    }
    None
}

/// The median smoothed depth over the downstream half of [x1, the end of
/// the search] (bins `from..end`), and that window in m.
fn plateau(profile: &Profile, from: usize, end: usize) -> (Real, (Real, Real)) {
    let lo = from + (end - from) / 2;
    let mut v: Vec<Real> = profile.h_smooth[lo..end].to_vec();
    v.sort_by(|a, b| a.total_cmp(b));
    let half = 0.5 * (profile.x.get(1).copied().unwrap_or(0.0) - profile.x[0]).abs();
    (
        v[v.len() / 2],
        (profile.x[lo] - half, profile.x[end - 1] + half),
    )
}

/// Find the jump in a profile measured from the gate (x = distance from it)
/// that ends at the weir `weir_x`.
pub fn detect(profile: &Profile, p: &JumpParams, weir_x: Real) -> Jump {
    let hs = &profile.h_smooth;
    let nan = Jump {
        x1: Real::NAN,
        y1: Real::NAN,
        y2: Real::NAN,
        plateau: (Real::NAN, Real::NAN),
    };
    let start = profile
        .x
        .iter()
        .position(|&x| x >= p.x_start)
        .unwrap_or(hs.len());
    let end = profile
        .x
        .iter()
        .position(|&x| x >= weir_x - p.weir_margin)
        .unwrap_or(hs.len());
    if start + 2 > end {
        return nan;
    }
    let bin_of = |x: Real| {
        profile
            .x
            .iter()
            .position(|&b| b >= x)
            .unwrap_or(end - 1)
            .clamp(start, end - 1)
    };
    // Start from the largest depth, then let the toe and the plateau settle.
    let mut y2 = hs[start..end]
        .iter()
        .cloned()
        .fold(Real::NEG_INFINITY, Real::max);
    let mut jump = Jump {
        y2,
        plateau: (profile.x[start], profile.x[end - 1]),
        ..nan
    };
    let mut last_x1 = Real::NAN;
    for _ in 0..8 {
        let Some((x1, y1)) = toe(profile, p, start, end, y2) else {
            return Jump { y2, ..jump };
        };
        let (y2_new, window) = plateau(profile, bin_of(x1), end);
        jump = Jump {
            x1,
            y1,
            y2: y2_new,
            plateau: window,
        };
        if (x1 - last_x1).abs() < 1e-12 {
            break;
        }
        last_x1 = x1;
        y2 = y2_new;
    }
    // The crossing level moved with the last y2: the toe of that level.
    match toe(profile, p, start, end, jump.y2) {
        Some((x1, y1)) => Jump { x1, y1, ..jump },
        None => Jump {
            x1: Real::NAN,
            y1: Real::NAN,
            ..jump
        },
    }
}

/// One row of `jump.csv`.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
pub struct JumpSample {
    pub t: Real,
    /// Toe, m from the gate.
    pub x1: Real,
    /// Toe in López's frame (x1 + opening_x_in_lopez_frame).
    pub x1_lopez: Real,
    /// Jet depth upstream of the toe, m.
    pub y1: Real,
    /// Jet speed q / y1, m/s.
    pub v1: Real,
    pub fr1: Real,
    /// Depth after the jump (the plateau behind the roller), m.
    pub y2: Real,
    /// The plateau y2 was read over, m from the gate.
    pub plateau_from: Real,
    pub plateau_to: Real,
    /// Bélanger conjugate depth of (y1, Fr1), m.
    pub y2_belanger: Real,
    /// From the toe to the weir's upstream face, m.
    pub x1_to_weir: Real,
    /// The toe is closer to the weir than its roller length.
    pub parked: bool,
    /// Reservoir level (median depth over the reservoir's middle half), m.
    pub reservoir_level: Real,
    /// Discharge per unit width through the opening, m²/s.
    pub discharge: Real,
}

/// The columns of `jump.csv`, in order.
pub const JUMP_COLUMNS: [&str; 14] = [
    "t",
    "x1",
    "x1_lopez",
    "y1",
    "v1",
    "fr1",
    "y2",
    "plateau_from",
    "plateau_to",
    "y2_belanger",
    "x1_to_weir",
    "parked",
    "reservoir_level",
    "discharge",
];

impl JumpSample {
    /// The row's values in [`JUMP_COLUMNS`] order (`parked` as 0 or 1).
    pub fn values(&self) -> [Real; 14] {
        [
            self.t,
            self.x1,
            self.x1_lopez,
            self.y1,
            self.v1,
            self.fr1,
            self.y2,
            self.plateau_from,
            self.plateau_to,
            self.y2_belanger,
            self.x1_to_weir,
            if self.parked { 1.0 } else { 0.0 },
            self.reservoir_level,
            self.discharge,
        ]
    }

    /// A row read under `header` (columns it lacks, as in files written
    /// before they existed, are NaN).
    pub fn from_row(header: &[&str], row: &[Real]) -> Self {
        let get = |name: &str| {
            header
                .iter()
                .position(|h| *h == name)
                .and_then(|k| row.get(k).copied())
                .unwrap_or(Real::NAN)
        };
        Self {
            t: get("t"),
            x1: get("x1"),
            x1_lopez: get("x1_lopez"),
            y1: get("y1"),
            v1: get("v1"),
            fr1: get("fr1"),
            y2: get("y2"),
            plateau_from: get("plateau_from"),
            plateau_to: get("plateau_to"),
            y2_belanger: get("y2_belanger"),
            x1_to_weir: get("x1_to_weir"),
            parked: get("parked") > 0.5,
            reservoir_level: get("reservoir_level"),
            discharge: get("discharge"),
        }
    }
}

/// Observer measuring the jump every `interval` s (0.25 s by default),
/// streaming `jump.csv` and `profiles.csv` into a directory.
pub struct JumpObserver {
    pub layout: JumpLayout,
    pub params: JumpParams,
    pub l0: Real,
    pub interval: Real,
    pub samples: Vec<JumpSample>,
    jump_csv: Option<std::io::BufWriter<std::fs::File>>,
    profile_csv: Option<std::io::BufWriter<std::fs::File>>,
}

impl JumpObserver {
    pub fn new(
        layout: JumpLayout,
        l0: Real,
        dir: Option<&std::path::Path>,
    ) -> std::io::Result<Self> {
        let open = |name: &str,
                    header: &str|
         -> std::io::Result<Option<std::io::BufWriter<std::fs::File>>> {
            match dir {
                Some(d) => {
                    let mut w = std::io::BufWriter::new(std::fs::File::create(d.join(name))?);
                    writeln!(w, "{header}")?;
                    Ok(Some(w))
                }
                None => Ok(None),
            }
        };
        Ok(Self {
            params: JumpParams::for_l0(l0, layout.opening, layout.weir_height),
            layout,
            l0,
            interval: 0.25,
            samples: Vec::new(),
            jump_csv: open("jump.csv", &JUMP_COLUMNS.join(","))?,
            profile_csv: open("profiles.csv", "t,x,h,h_smooth,u")?,
        })
    }

    /// Discharge per unit width through the bin just downstream of the
    /// gate, below the opening, m²/s.
    fn discharge(&self, pos: &[Vector], vel: &[Vector], kind: &[Kind]) -> Real {
        let bin = self.params.depth.bin;
        let mut q = 0.0;
        for i in 0..pos.len() {
            if kind[i] == Kind::Fluid
                && pos[i][0] >= 0.0
                && pos[i][0] < bin
                && pos[i][1] < self.layout.opening + self.l0
            {
                q += vel[i][0] * self.l0 * self.l0 / bin;
            }
        }
        q
    }

    /// Reservoir level: median depth over the middle half of the reservoir.
    fn reservoir_level(&self, pos: &[Vector], vel: &[Vector], kind: &[Kind]) -> Real {
        let lay = &self.layout;
        let len = lay.reservoir_x1 - lay.reservoir_x0;
        let res = depth_profile(
            pos,
            vel,
            kind,
            lay.reservoir_x0 + 0.25 * len,
            lay.reservoir_x1 - 0.25 * len,
            0.0,
            self.l0,
            &self.params.depth,
        );
        let mut hr = res.h;
        hr.sort_by(|a, b| a.total_cmp(b));
        if hr.is_empty() {
            0.0
        } else {
            hr[hr.len() / 2]
        }
    }

    /// Measure the state (positions, velocities, kinds) at time `t`.
    pub fn measure(
        &self,
        pos: &[Vector],
        vel: &[Vector],
        kind: &[Kind],
        t: Real,
    ) -> (JumpSample, Profile) {
        let lay = &self.layout;
        let prof = depth_profile(
            pos,
            vel,
            kind,
            0.0,
            lay.weir_x,
            0.0,
            self.l0,
            &self.params.depth,
        );
        let j = detect(&prof, &self.params, lay.weir_x);
        let q = self.discharge(pos, vel, kind);
        let (v1, fr1, y2_belanger) = if j.y1 > 0.0 && q > 0.0 {
            let v1 = q / j.y1;
            let fr1 = v1 / (STANDARD_GRAVITY * j.y1).sqrt();
            (v1, fr1, belanger(j.y1, fr1))
        } else {
            (Real::NAN, Real::NAN, Real::NAN)
        };
        let x1_to_weir = lay.weir_x - j.x1;
        let s = JumpSample {
            t,
            x1: j.x1,
            x1_lopez: j.x1 + lay.lopez_offset,
            y1: j.y1,
            v1,
            fr1,
            y2: j.y2,
            plateau_from: j.plateau.0,
            plateau_to: j.plateau.1,
            y2_belanger,
            x1_to_weir,
            parked: x1_to_weir < hager_roller(j.y1, fr1),
            reservoir_level: self.reservoir_level(pos, vel, kind),
            discharge: q,
        };
        (s, prof)
    }

    pub fn flush(&mut self) -> std::io::Result<()> {
        if let Some(w) = self.jump_csv.as_mut() {
            w.flush()?;
        }
        if let Some(w) = self.profile_csv.as_mut() {
            w.flush()?;
        }
        Ok(())
    }
}

impl Observer for JumpObserver {
    fn interval(&self) -> Option<f64> {
        Some(self.interval)
    }
    fn observe(&mut self, sim: &Simulation) -> Result<(), ObserveError> {
        let p = &sim.particles;
        let (s, prof) = self.measure(&p.pos, &p.vel, &p.kind, sim.time);
        let io = |e| ObserveError::io(std::path::Path::new("jump.csv"), e);
        if let Some(w) = self.jump_csv.as_mut() {
            let row: Vec<String> = s.values().iter().map(|v| v.to_string()).collect();
            writeln!(w, "{}", row.join(","))
                .and_then(|_| w.flush())
                .map_err(io)?;
        }
        if let Some(w) = self.profile_csv.as_mut() {
            for k in 0..prof.x.len() {
                writeln!(
                    w,
                    "{},{},{},{},{}",
                    s.t, prof.x[k], prof.h[k], prof.h_smooth[k], prof.u[k]
                )
                .map_err(io)?;
            }
            w.flush().map_err(io)?;
        }
        self.samples.push(s);
        Ok(())
    }
}

#[cfg(test)]
mod tests;

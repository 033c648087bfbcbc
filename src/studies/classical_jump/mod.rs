//! The classical hydraulic jump in an open channel (`scenes/classical_jump.toml`):
//! a supercritical inflow y1, Fr1 and a tailwater held at Bélanger's y2,
//! measured against Bélanger's conjugate depth, Hager's roller length and
//! the head loss, with the toe's drift and the mass balance of the buffers.
//!
//! **Measurement**, every `SAMPLE` s of simulated time, over the channel
//! between the buffers ([`crate::studies::depth`], bins of 2 l0):
//! - the toe x1 is the first bin from the inflow whose smoothed depth
//!   reaches y1 + ¼(y2* − y1) (y2* Bélanger's);
//! - y2 is the median depth of the plateau [x1 + 4.5 y2*, outflow − y2*]
//!   (behind the roller: Hager's Lr is at most 4.5 y2* for Fr1 ≤ 8);
//! - the surface velocity of a bin is the mean u of its column's top two
//!   layers; averaged in the toe's frame over the settled samples, the
//!   roller is where it is negative, and its end Lr the first point behind
//!   the most negative one from which it stays positive ([`roller_end`]);
//! - the specific energy h + u²/2g upstream (over [x1 − 6 y1, x1 − 2 y1])
//!   and on the plateau gives the head loss, against (y2 − y1)³ / (4 y1 y2);
//! - the buffers' counters give the mass fluxes in and out.
//!
//! The settled part is the second half of the run; a time average is over
//! its samples, and its spread is their standard deviation.

pub mod report;

use crate::config::scene::GeometryConfig;
use crate::config::VariantConfig;
use crate::geometry::ClassicalJumpGeometry;
use crate::math::{Real, STANDARD_GRAVITY};
use crate::observe::{ObserveError, Observer};
use crate::particles::Kind;
use crate::sim::Simulation;
use crate::studies::depth::{depth_profile, DepthParams};
use crate::studies::hydraulic_jump::measure::{belanger, hager_roller};
use crate::studies::series::{median, slope};
use crate::studies::validation::case::{build, run_case, scene_error, RunInfo};
use crate::studies::StudyError;
use serde::{Deserialize, Serialize};

/// Simulated time between samples, s.
pub const SAMPLE: Real = 0.05;

pub use crate::studies::spread::PERTURBATION;

/// One reading of the channel.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    pub t: Real,
    /// Toe, m from the inflow face (NaN without one).
    pub toe: Real,
    /// Plateau depth, m (NaN when the plateau is shorter than three bins).
    pub y2: Real,
    /// Specific energy upstream of the toe and on the plateau, m.
    pub e1: Real,
    pub e2: Real,
    /// Particles that entered and left the fluid through the buffers so far.
    pub n_in: u64,
    pub n_out: u64,
    /// Surface velocity per bin, m/s (NaN for a dry bin), at `x`.
    #[serde(skip)]
    pub surface_u: Vec<Real>,
    #[serde(skip)]
    pub x: Vec<Real>,
    #[serde(skip)]
    pub h: Vec<Real>,
}

/// The classical jump measured over the settled samples.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Measured {
    pub samples: usize,
    /// Mean and standard deviation of y2, m.
    pub y2: (Real, Real),
    /// Mean and standard deviation of the toe position, m.
    pub toe: (Real, Real),
    /// Least-squares toe speed, m/s (positive downstream).
    pub drift: Real,
    /// Roller length from the time-averaged surface velocity, m (NaN without a roller).
    pub roller: Real,
    /// Mean head loss E1 − E2, m.
    pub head_loss: Real,
    /// (particles out − particles in) / particles in over the settled part.
    pub mass_imbalance: Real,
    /// The time-averaged surface velocity against x − x1: (ξ, u_s).
    pub surface: Vec<(Real, Real)>,
}

/// A classical-jump run with its measurement against the theory.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct ClassicalJump {
    pub run: RunInfo,
    /// Seed of the run's perturbation (an ensemble member), none when unperturbed.
    #[serde(default)]
    pub member: Option<u32>,
    pub froude: Real,
    pub y1: Real,
    pub y1_over_l0: Real,
    /// Bélanger's y2, Hager's roller, the theoretical head loss, m.
    pub y2_belanger: Real,
    pub roller_hager: Real,
    pub head_loss_theory: Real,
    pub v1: Real,
    pub measured: Measured,
    pub samples: Vec<Sample>,
    pub end_time: Real,
    /// The depth profile (x, h) at the last sample.
    #[serde(default)]
    pub final_profile: Vec<(Real, Real)>,
}

impl ClassicalJump {
    pub fn y2_over_belanger(&self) -> Real {
        self.measured.y2.0 / self.y2_belanger
    }
    pub fn roller_over_hager(&self) -> Real {
        self.measured.roller / self.roller_hager
    }
    pub fn toe_drift_over_v1(&self) -> Real {
        self.measured.drift / self.v1
    }
    pub fn head_loss_over_theory(&self) -> Real {
        self.measured.head_loss / self.head_loss_theory
    }
}

fn mean_std(v: &[Real]) -> (Real, Real) {
    let v: Vec<Real> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return (Real::NAN, Real::NAN);
    }
    let n = v.len() as Real;
    let m = v.iter().sum::<Real>() / n;
    let s = (v.iter().map(|x| (x - m).powi(2)).sum::<Real>() / n).sqrt();
    (m, s)
}

/// Reads the channel of a classical-jump run.
pub struct ChannelWatch {
    pub g: ClassicalJumpGeometry,
    pub l0: Real,
    pub params: DepthParams,
    pub samples: Vec<Sample>,
    top_u: Vec<Real>,
    top_n: Vec<u32>,
}

impl ChannelWatch {
    pub fn new(g: ClassicalJumpGeometry, l0: Real) -> Self {
        Self {
            g,
            l0,
            params: DepthParams::for_l0(l0),
            samples: Vec::new(),
            top_u: Vec::new(),
            top_n: Vec::new(),
        }
    }
}

/// Read one sample from a channel profile (`x`, smoothed `h`, column `u`,
/// surface velocity `us`) of the geometry `g`.
#[allow(clippy::too_many_arguments)]
pub fn read_sample(
    g: &ClassicalJumpGeometry,
    t: Real,
    x: &[Real],
    h: &[Real],
    u: &[Real],
    us: Vec<Real>,
    n_in: u64,
    n_out: u64,
) -> Sample {
    let (y1, y2s) = (g.y1, g.y2());
    let x_out = g.outflow_face();
    let threshold = y1 + 0.25 * (y2s - y1);
    let toe = (0..x.len())
        .find(|&k| h[k] >= threshold)
        .map(|k| x[k])
        .unwrap_or(Real::NAN);
    let over = |a: Real, b: Real, v: &[Real]| -> Vec<Real> {
        (0..x.len())
            .filter(|&k| x[k] >= a && x[k] <= b)
            .map(|k| v[k])
            .collect()
    };
    let (pa, pb) = (toe + 4.5 * y2s, x_out - y2s);
    let plateau_h = over(pa, pb, h);
    let (y2, e2) = if toe.is_finite() && plateau_h.len() >= 3 {
        let hp = median(plateau_h);
        let up = median(over(pa, pb, u));
        (hp, hp + up * up / (2.0 * STANDARD_GRAVITY))
    } else {
        (Real::NAN, Real::NAN)
    };
    let (ua, ub) = ((toe - 6.0 * y1).max(0.0), toe - 2.0 * y1);
    let e1 = if toe.is_finite() && ub > ua {
        let h1 = median(over(ua, ub, h));
        let u1 = median(over(ua, ub, u));
        h1 + u1 * u1 / (2.0 * STANDARD_GRAVITY)
    } else {
        Real::NAN
    };
    Sample {
        t,
        toe,
        y2,
        e1,
        e2,
        n_in,
        n_out,
        surface_u: us,
        x: x.to_vec(),
        h: h.to_vec(),
    }
}

impl Observer for ChannelWatch {
    fn interval(&self) -> Option<f64> {
        Some(SAMPLE)
    }
    fn observe(&mut self, sim: &Simulation) -> Result<(), ObserveError> {
        let p = &sim.particles;
        let x_out = self.g.outflow_face();
        let prof = depth_profile(
            &p.pos,
            &p.vel,
            &p.kind,
            0.0,
            x_out,
            0.0,
            self.l0,
            &self.params,
        );
        // Surface velocity: the mean u of the top two layers of each column.
        let nb = prof.x.len();
        self.top_u.clear();
        self.top_u.resize(nb, 0.0);
        self.top_n.clear();
        self.top_n.resize(nb, 0);
        for i in 0..p.len() {
            let r = p.pos[i];
            if p.kind[i] != Kind::Fluid || r[0] < 0.0 || r[0] >= x_out {
                continue;
            }
            let b = ((r[0] / self.params.bin) as usize).min(nb - 1);
            let hb = prof.h[b];
            if hb > 0.0 && r[1] <= hb && r[1] >= hb - 2.0 * self.l0 {
                self.top_u[b] += p.vel[i][0];
                self.top_n[b] += 1;
            }
        }
        let us: Vec<Real> = (0..nb)
            .map(|b| {
                if self.top_n[b] > 0 {
                    self.top_u[b] / self.top_n[b] as Real
                } else {
                    Real::NAN
                }
            })
            .collect();
        let n_out = sim
            .removed_by
            .iter()
            .find(|(n, _)| *n == "open_channel")
            .map(|(_, c)| *c)
            .unwrap_or(0);
        self.samples.push(read_sample(
            &self.g,
            sim.time,
            &prof.x,
            &prof.h_smooth,
            &prof.u,
            us,
            sim.counters.added,
            n_out,
        ));
        Ok(())
    }
}

/// Measure the samples with t in `window`.
pub fn measure(
    g: &ClassicalJumpGeometry,
    l0: Real,
    samples: &[Sample],
    window: (Real, Real),
) -> Measured {
    let used: Vec<&Sample> = samples
        .iter()
        .filter(|s| s.t >= window.0 - 1e-9 && s.t <= window.1 + 1e-9)
        .collect();
    let toes: Vec<Real> = used.iter().map(|s| s.toe).collect();
    let y2s: Vec<Real> = used.iter().map(|s| s.y2).collect();
    let fit: Vec<(Real, Real)> = used
        .iter()
        .filter(|s| s.toe.is_finite())
        .map(|s| (s.t, s.toe))
        .collect();
    let drift = slope(&fit);
    // Surface velocity in the toe's frame, over [0, 2.5 Lr_Hager] (at least 6 y2*).
    let bin = 2.0 * l0;
    let span = (2.5 * hager_roller(g.y1, g.froude)).max(6.0 * g.y2());
    let nxi = (span / bin).ceil() as usize;
    let (mut su, mut cnt) = (vec![0.0; nxi], vec![0usize; nxi]);
    for s in used.iter().filter(|s| s.toe.is_finite()) {
        for (k, &x) in s.x.iter().enumerate() {
            let xi = x - s.toe;
            if xi < 0.0 || !s.surface_u[k].is_finite() {
                continue;
            }
            let b = (xi / bin) as usize;
            if b < nxi {
                su[b] += s.surface_u[k];
                cnt[b] += 1;
            }
        }
    }
    let surface: Vec<(Real, Real)> = (0..nxi)
        .filter(|&b| cnt[b] > 0)
        .map(|b| ((b as Real + 0.5) * bin, su[b] / cnt[b] as Real))
        .collect();
    let roller = roller_end(&surface, bin);
    let losses: Vec<Real> = used.iter().map(|s| s.e1 - s.e2).collect();
    let mass_imbalance = match (used.first(), used.last()) {
        (Some(a), Some(b)) if b.n_in > a.n_in => {
            let (din, dout) = ((b.n_in - a.n_in) as Real, (b.n_out - a.n_out) as Real);
            (dout - din) / din
        }
        _ => Real::NAN,
    };
    Measured {
        samples: used.len(),
        y2: mean_std(&y2s),
        toe: mean_std(&toes),
        drift,
        roller,
        head_loss: mean_std(&losses).0,
        mass_imbalance,
        surface,
    }
}

/// The roller's end in a time-averaged surface velocity (ξ, u_s) in the
/// toe's frame: behind the most negative u_s, the first point from which u_s
/// stays ≥ 0 for three bins (the surface stagnation point; a single
/// positive bin in the roller's noise does not end it). NaN when u_s is
/// never negative (no roller).
pub fn roller_end(surface: &[(Real, Real)], bin: Real) -> Real {
    let Some((k_min, _)) = surface
        .iter()
        .enumerate()
        .filter(|(_, p)| p.1 < 0.0)
        .min_by(|a, b| a.1 .1.total_cmp(&b.1 .1))
    else {
        return Real::NAN;
    };
    (k_min..surface.len().saturating_sub(2))
        .find(|&k| (k..k + 3).all(|j| surface[j].1 >= 0.0))
        .map(|k| surface[k].0 - 0.5 * bin)
        .unwrap_or(Real::NAN)
}

/// Simulated time of a run: `passes` times the time the subcritical flow
/// takes through the channel behind the toe, plus the inflow's time to the toe.
pub fn end_time(g: &ClassicalJumpGeometry, passes: Real) -> Real {
    let v2 = g.discharge() / g.y2();
    passes * g.downstream * g.y2() / v2 + g.upstream * g.y1 / g.v1()
}

/// Run the classical jump at Fr1 = `froude` with y1/l0 = `y1_over_l0` for
/// `passes` channel-flushing times, measuring over the second half; with a
/// `member`, the initial fluid positions are perturbed by 1e-6 l0 from a
/// generator seeded by it (an ensemble member).
pub fn classical_jump(
    variant: &VariantConfig,
    froude: Real,
    y1_over_l0: Real,
    passes: Real,
    member: Option<u32>,
    sets: &[String],
) -> Result<ClassicalJump, StudyError> {
    let probe = build("classical_jump", &[format!("geometry.froude={froude}")])?;
    let GeometryConfig::ClassicalJump(g0) = &probe.config.geometry else {
        return Err(scene_error(
            "classical_jump",
            "the study needs kind = \"classical_jump\"",
        ));
    };
    let l0 = g0.y1 / y1_over_l0;
    let mut g = g0.clone();
    g.froude = froude;
    let end = end_time(&g, passes);
    let mut all = vec![
        format!("geometry.froude={froude}"),
        format!("l0={l0}"),
        format!("end_time={end}"),
    ];
    all.extend(crate::studies::spread::member_overrides(member));
    all.extend(sets.iter().cloned());
    let scene = build("classical_jump", &all)?;
    let GeometryConfig::ClassicalJump(g) = &scene.config.geometry else {
        return Err(scene_error(
            "classical_jump",
            "the study needs kind = \"classical_jump\"",
        ));
    };
    let mut w = ChannelWatch::new(g.clone(), l0);
    let (_, run) = run_case(&scene, variant, &mut [&mut w], SAMPLE)?;
    let end = w.samples.last().map(|s| s.t).unwrap_or(0.0);
    let measured = measure(g, l0, &w.samples, (0.5 * end, end));
    let (y1, y2) = (g.y1, belanger(g.y1, g.froude));
    let final_profile = w
        .samples
        .last()
        .map(|s| s.x.iter().copied().zip(s.h.iter().copied()).collect())
        .unwrap_or_default();
    Ok(ClassicalJump {
        run,
        member,
        froude: g.froude,
        y1,
        y1_over_l0: y1 / l0,
        y2_belanger: y2,
        roller_hager: hager_roller(y1, g.froude),
        head_loss_theory: (y2 - y1).powi(3) / (4.0 * y1 * y2),
        v1: g.v1(),
        measured,
        samples: w.samples,
        end_time: end,
        final_profile,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A surface velocity that is negative over [1, 3) with one positive
    /// bin of noise inside, positive elsewhere: the roller ends at 3.
    #[test]
    fn roller_ends_where_the_surface_flow_turns_downstream_for_good() {
        let bin = 0.1;
        let s: Vec<(Real, Real)> = (0..60)
            .map(|k| {
                let xi = (k as Real + 0.5) * bin;
                let u = if (1.0..3.0).contains(&xi) && k != 20 {
                    -0.2 - 0.01 * k as Real
                } else {
                    0.1
                };
                (xi, u)
            })
            .collect();
        assert!(
            (roller_end(&s, bin) - 3.0).abs() < 1e-9,
            "{}",
            roller_end(&s, bin)
        );
        let none: Vec<(Real, Real)> = s.iter().map(|p| (p.0, 0.1)).collect();
        assert!(roller_end(&none, bin).is_nan());
    }
}

//! An ensemble's spread: every accuracy figure of the reports is the mean
//! over the members of an ensemble (runs that differ only by a perturbation
//! far below any physical scale) with its standard deviation and range, and
//! a difference counts only where it exceeds that spread.

use crate::math::Real;

/// Amplitude of an ensemble member's perturbation of the initial fluid
/// positions, in l0: far below any physical scale.
pub const PERTURBATION: Real = 1e-6;

/// The members of an ensemble of `n`: seeds 1..=n, or one unperturbed run
/// (None) for n ≤ 1.
pub fn members(n: u32) -> Vec<Option<u32>> {
    if n <= 1 {
        vec![None]
    } else {
        (1..=n).map(Some).collect()
    }
}

/// The scene overrides (without the `scene.` prefix) that make `member`
/// of an ensemble: its seed and [`PERTURBATION`]; none for the unperturbed run.
pub fn member_overrides(member: Option<u32>) -> Vec<String> {
    member
        .map(|m| {
            vec![
                format!("perturbation.seed={m}"),
                format!("perturbation.amplitude={PERTURBATION}"),
            ]
        })
        .unwrap_or_default()
}

/// Mean, sample standard deviation, range and count of the finite values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spread {
    pub mean: Real,
    /// Sample standard deviation (0 for one value).
    pub sd: Real,
    pub min: Real,
    pub max: Real,
    /// Finite values counted.
    pub n: usize,
}

impl Spread {
    /// The spread of the finite values of `v` (NaN figures when there is none).
    pub fn of(v: impl IntoIterator<Item = Real>) -> Self {
        let v: Vec<Real> = v.into_iter().filter(|x| x.is_finite()).collect();
        let n = v.len();
        if n == 0 {
            return Self {
                mean: Real::NAN,
                sd: Real::NAN,
                min: Real::NAN,
                max: Real::NAN,
                n,
            };
        }
        let mean = v.iter().sum::<Real>() / n as Real;
        let sd = if n > 1 {
            (v.iter().map(|x| (x - mean).powi(2)).sum::<Real>() / (n - 1) as Real).sqrt()
        } else {
            0.0
        };
        Self {
            mean,
            sd,
            min: v.iter().cloned().fold(Real::INFINITY, Real::min),
            max: v.iter().cloned().fold(Real::NEG_INFINITY, Real::max),
            n,
        }
    }

    /// Clearly below `other`: the means differ by more than the two
    /// standard deviations together. A single value has no known spread,
    /// so nothing is clearly below or above it (a lone run beside an
    /// ensemble, say): the difference may be run-to-run noise.
    pub fn clearly_below(&self, other: &Spread) -> bool {
        self.n > 1 && other.n > 1 && self.mean + self.sd < other.mean - other.sd
    }

    /// As a percentage cell: `53.9 %`, or `53.9 ± 0.9 % [52.4–54.6]`.
    pub fn cell_percent(&self) -> String {
        let p = |v: Real| format!("{:.1}", 100.0 * v);
        match self.n {
            0 => "–".into(),
            1 => format!("{} %", p(self.mean)),
            _ => format!(
                "{} ± {} % [{}–{}]",
                p(self.mean),
                p(self.sd),
                p(self.min),
                p(self.max)
            ),
        }
    }

    /// As a table cell: `mean` alone for one value, else
    /// `mean ± sd [min–max]`, each written by `fmt`; a dash for none.
    pub fn cell(&self, fmt: impl Fn(Real) -> String) -> String {
        match self.n {
            0 => "–".into(),
            1 => fmt(self.mean),
            _ => format!(
                "{} ± {} [{}–{}]",
                fmt(self.mean),
                fmt(self.sd),
                fmt(self.min),
                fmt(self.max)
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_ensemble_is_seeds_one_to_n_or_one_unperturbed_run() {
        assert_eq!(members(1), vec![None]);
        assert_eq!(members(3), vec![Some(1), Some(2), Some(3)]);
    }

    #[test]
    fn spread_of_values_and_clear_differences() {
        let s = Spread::of([1.0, 2.0, 3.0, Real::NAN]);
        assert_eq!((s.mean, s.sd, s.min, s.max, s.n), (2.0, 1.0, 1.0, 3.0, 3));
        assert_eq!(s.cell(|v| format!("{v:.1}")), "2.0 ± 1.0 [1.0–3.0]");
        assert_eq!(Spread::of([4.0]).cell(|v| format!("{v:.1}")), "4.0");
        assert_eq!(Spread::of([]).cell(|v| format!("{v:.1}")), "–");
        assert_eq!(
            Spread::of([0.1, 0.2, 0.3]).cell_percent(),
            "20.0 ± 10.0 % [10.0–30.0]"
        );
        // 2 ± 1 against 5 ± 1: clear; against 3.5 ± 1: within the spread.
        assert!(s.clearly_below(&Spread::of([4.0, 5.0, 6.0])));
        assert!(!s.clearly_below(&Spread::of([2.5, 3.5, 4.5])));
        assert!(!Spread::of([1.0]).clearly_below(&Spread::of([1.1])));
        assert!(!Spread::of([1.0]).clearly_below(&Spread::of([4.0, 5.0, 6.0])));
        assert!(!s.clearly_below(&Spread::of([9.0])));
    }
}

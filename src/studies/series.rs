//! Small statistics over measured series, shared by the studies.

use crate::math::Real;

/// Median of the finite values of `v` (NaN when there are none).
pub fn median(mut v: Vec<Real>) -> Real {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return Real::NAN;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

/// Least-squares slope of y against t over `points` (NaN for fewer than two).
pub fn slope(points: &[(Real, Real)]) -> Real {
    if points.len() < 2 {
        return Real::NAN;
    }
    let n = points.len() as Real;
    let mt = points.iter().map(|p| p.0).sum::<Real>() / n;
    let my = points.iter().map(|p| p.1).sum::<Real>() / n;
    let sxy: Real = points.iter().map(|p| (p.0 - mt) * (p.1 - my)).sum();
    let sxx: Real = points.iter().map(|p| (p.0 - mt).powi(2)).sum();
    sxy / sxx
}

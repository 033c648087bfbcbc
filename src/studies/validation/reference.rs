//! Published dam-break data, compiled in (the CSV files beside this module
//! carry their source lines):
//!
//! - Martin & Moyce (1952), Phil. Trans. R. Soc. A 244, Tables 2 and 6, n² = 2:
//!   surge front Z = x/a against T = t √(2g/a), residual column height
//!   η = h/(2a) against τ = t √(g/a);
//! - Koshizuka & Oka (1996), Nucl. Sci. Eng. 123:421: experiment and
//!   original MPS surge front, Z/L against T = t √(2g/L) (as digitised in
//!   PySPH's `db_exp_data.py`).

use crate::math::Real;

const MM: &str = include_str!("data/martin_moyce1952_dam_break.csv");
const KO_EXP: &str = include_str!("data/koshizuka_oka1996_dam_break_experiment.csv");
const KO_MPS: &str = include_str!("data/koshizuka_oka1996_dam_break_mps.csv");
const LOBOVSKY: &str = include_str!("data/lobovsky2014_dam_break_pressure.csv");

/// (T = t √(g/H), p/(ρgH)) of Lobovsky et al.'s (2014) far-wall sensor
/// `sensor` (1: 3 mm, 3: 30 mm above the floor), H = 0.3 m, in time order.
pub fn lobovsky_pressure(sensor: u32) -> Vec<(Real, Real)> {
    let mut v: Vec<(Real, Real)> = LOBOVSKY
        .lines()
        .filter(|l| !l.starts_with('#'))
        .filter_map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f.first()?.trim().parse::<u32>().ok()? == sensor).then(|| {
                Some((
                    f.get(1)?.trim().parse().ok()?,
                    f.get(2)?.trim().parse().ok()?,
                ))
            })?
        })
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v
}

/// (T, Z) of Martin & Moyce's surge front.
pub fn martin_moyce_front() -> Vec<(Real, Real)> {
    mm("front")
}

/// (τ, η) of Martin & Moyce's residual column height.
pub fn martin_moyce_height() -> Vec<(Real, Real)> {
    mm("height")
}

fn mm(kind: &str) -> Vec<(Real, Real)> {
    MM.lines()
        .filter(|l| l.starts_with(kind))
        .filter_map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            Some((f.get(1)?.parse().ok()?, f.get(2)?.parse().ok()?))
        })
        .collect()
}

fn xy(text: &str) -> Vec<(Real, Real)> {
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .filter_map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            Some((
                f.first()?.trim().parse().ok()?,
                f.get(1)?.trim().parse().ok()?,
            ))
        })
        .collect()
}

/// (T, Z) of Koshizuka & Oka's experiment.
pub fn koshizuka_oka_experiment() -> Vec<(Real, Real)> {
    xy(KO_EXP)
}

/// (T, Z) of Koshizuka & Oka's original MPS.
pub fn koshizuka_oka_mps() -> Vec<(Real, Real)> {
    xy(KO_MPS)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn tables_load() {
        assert_eq!(martin_moyce_front().len(), 15);
        assert_eq!(martin_moyce_height().len(), 17);
        assert_eq!(koshizuka_oka_experiment().len(), 9);
        assert_eq!(koshizuka_oka_mps().len(), 18);
        assert_eq!(martin_moyce_front()[0], (0.41, 1.11));
        let s1 = lobovsky_pressure(1);
        let s3 = lobovsky_pressure(3);
        assert!(s1.len() > 50 && s3.len() > 50, "{} {}", s1.len(), s3.len());
        assert_eq!(s1[0], (0.081, 0.023));
    }
}

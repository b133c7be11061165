//! The best accuracy any classifier of motor current can reach on a dataset, given how its
//! conditions were drawn.
//!
//! Motor current sees the efficiency only divided by the load factor (a gust and a worn screw
//! draw the same current, `tests/classification.rs`), and it cannot see contact angles once
//! units scatter (an angle offset moves friction by a few percent, the unit-to-unit spread by
//! up to 15 %). So grant a classifier more than current can give, each run's exact efficiency
//! / load factor and whether it jams, and no more: its best possible (Bayes) accuracy bounds
//! every real one from above. With each subtype's efficiency drawn uniformly over its Table 3
//! range, the class densities over x = efficiency / load factor are sums of uniform
//! densities, and the bound is the integral of the largest of them (jam onsets count as found).

use crate::health::classify::dataset::{Row, Subtype};

/// Unit-to-unit spread (largest relative scatter of a unit's friction coefficients) from which
/// contact angles stop showing in current: an offset of a few degrees moves friction by 2-5 %
/// (the conformity factor), so below 10 % of scatter a classifier can see it and the bound,
/// which grants angles nothing, does not hold (at a spread of 0 a forest reaches 90 %).
pub const ANGLES_HIDDEN_SPREAD: f64 = 0.10;

/// The largest relative scatter of any unit coefficient in `rows` (0: identical units).
pub fn unit_spread(rows: &[Row]) -> f64 {
    rows.iter()
        .flat_map(|r| {
            [
                r.unit_viscous_nut_factor,
                r.unit_viscous_screw_factor,
                r.unit_breakaway_nut_factor,
                r.unit_breakaway_screw_factor,
                r.unit_preload_factor,
                r.unit_stribeck_speed_factor,
            ]
        })
        .map(|f| (f - 1.0).abs())
        .fold(0.0, f64::max)
}

/// The bound of [`bayes_accuracy`] where it holds: `Err(spread)` when the rows' units scatter
/// by less than [`ANGLES_HIDDEN_SPREAD`], so that current shows the contact angles.
pub fn ceiling(rows: &[Row]) -> Result<Option<f64>, f64> {
    let spread = unit_spread(rows);
    if spread < ANGLES_HIDDEN_SPREAD { Err(spread) } else { Ok(bayes_accuracy(rows)) }
}

/// Points of the integration grid over efficiency / load factor.
const GRID: usize = 20_001;

/// The Bayes accuracy, 0-1, of a classifier that knows each row's efficiency / load factor
/// exactly and whether it has a jam, for rows drawn like `rows` (their subtypes and load
/// factors, with each subtype's efficiency uniform over its range); `None` for no rows.
pub fn bayes_accuracy(rows: &[Row]) -> Option<f64> {
    if rows.is_empty() {
        return None;
    }
    let (lo, hi) = (0.0, 100.0);
    let dx = (hi - lo) / (GRID - 1) as f64;
    let mut density = vec![[0.0f64; 3]; GRID];
    let mut found = 0usize;
    for r in rows {
        if r.subtype == Subtype::JamOnset {
            found += 1;
            continue;
        }
        let (e0, e1) = r.subtype.efficiency_range_pct();
        let lf = r.load_factor.max(1e-9);
        let (a, b) = (e0 / lf, e1 / lf);
        let c = r.class.index();
        let (i0, i1) = (((a - lo) / dx).ceil() as usize, (((b - lo) / dx).floor() as usize).min(GRID - 1));
        let w = 1.0 / (b - a);
        for d in &mut density[i0..=i1] {
            d[c] += w;
        }
    }
    let best: f64 = density.iter().map(|d| d.iter().copied().fold(0.0, f64::max)).sum::<f64>() * dx;
    Some((best + found as f64) / rows.len() as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::health::classify::dataset::{JamSite, Measurement};

    fn row(subtype: Subtype, load_factor: f64) -> Row {
        Row {
            run: 0,
            class: subtype.class(),
            subtype,
            demand_rpm: 1500.0,
            bn_deg: 39.0,
            bs_deg: 39.0,
            efficiency_pct: 75.0,
            load_factor,
            jam_site: JamSite::None,
            jam_severity: 0.0,
            unit_viscous_nut_factor: 1.0,
            unit_viscous_screw_factor: 1.0,
            unit_breakaway_nut_factor: 1.0,
            unit_breakaway_screw_factor: 1.0,
            unit_preload_factor: 1.0,
            unit_stribeck_speed_factor: 1.0,
            measurement: Measurement::Ideal,
            peak_iq_steady_a: None,
            peak_iq_start_a: None,
            coulomb_nm: None,
            viscous_nm_s_per_rad: None,
            stribeck_nm: None,
            stribeck_speed_rad_s: None,
            coulomb_se_nm: None,
            viscous_se_nm_s_per_rad: None,
            coulomb_fraction: None,
            friction_reason: None,
            efficiency_est_pct: None,
            efficiency_est_se_pct: None,
            efficiency_reason: None,
            alarm_count: 0,
        }
    }

    #[test]
    fn no_bound_is_stated_where_identical_units_let_current_show_the_angles() {
        let mut rows = vec![row(Subtype::Healthy, 1.0), row(Subtype::AngleOffset, 1.0)];
        assert_eq!(ceiling(&rows), Err(0.0));
        // One unit 15 % off nominal in one coefficient: the design's scatter, the bound holds.
        rows[1].unit_breakaway_nut_factor = 0.85;
        assert!((unit_spread(&rows) - 0.15).abs() < 1e-12);
        assert_eq!(ceiling(&rows), Ok(bayes_accuracy(&rows)));
    }

    #[test]
    fn by_hand() {
        // Healthy and angle-offset runs draw the same efficiencies: at best one of each pair
        // is found. Low-efficiency and faulty runs without load do not overlap: all found.
        let same = [row(Subtype::Healthy, 1.0), row(Subtype::AngleOffset, 1.0)];
        assert!((bayes_accuracy(&same).unwrap() - 0.5).abs() < 1e-3);
        let apart =
            [row(Subtype::Healthy, 1.0), row(Subtype::LowEfficiency, 1.0), row(Subtype::EfficiencyLoss, 1.0)];
        assert!((bayes_accuracy(&apart).unwrap() - 1.0).abs() < 1e-3);
        // A healthy run under the x1.2 load (58.3-66.7 %) against a low-efficiency one without
        // (35-65 %): they share 58.3-65 %, where the healthy density (1/8.33) wins; the
        // low-efficiency run is lost there with probability 6.67/30.
        let gust = [row(Subtype::Healthy, 1.2), row(Subtype::LowEfficiency, 1.0)];
        let expected = 1.0 - 0.5 * (65.0 - 70.0f64 / 1.2) / 30.0;
        assert!((bayes_accuracy(&gust).unwrap() - expected).abs() < 1e-3, "{expected}");
        assert_eq!(bayes_accuracy(&[]), None);
    }
}

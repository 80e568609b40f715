//! The BROAD benchmark (Laidig, Caruso, Cereatti, Seel, "BROAD — A Benchmark for Robust
//! Inertial Orientation Estimation", Data 6(7):72, 2021, doi:10.3390/data6070072): the trial
//! groups, one trial's score (RMSE of the total, heading and inclination error over the
//! `movement` samples, [`crate::metrics::broad_errors`]) and the per-group means; what
//! `drift-eval broad` prints and the bench's BROAD suites group by.
//!
//! An estimate made without a magnetometer (a 6D take, `--no-mag`) has an arbitrary
//! heading: it is scored after removing its mean heading offset (the bench's rule,
//! [`crate::bench::score::mean_heading_offset`]), so heading *drift* is what counts.

use crate::bench::score::mean_heading_offset;
use crate::error::EvalError;
use crate::metrics;
use crate::quat::{is_valid, mul};
use imu_io::run::Estimate;
use imu_io::Take;
use serde::Serialize;

/// BROAD's trial groups by trial number (Laidig et al. 2021, Table 2), in table order.
pub const GROUPS: [&str; 5] = ["rotation", "translation", "combined", "disturbed", "other"];

/// The groups of the twelve shared trials: rotation 02-09, translation 11-18, disturbed
/// 25-33.
pub const SHARED_GROUPS: [(&str, [&str; 4]); 3] = [
    ("rotation", ["02", "05", "07", "09"]),
    ("translation", ["11", "14", "16", "18"]),
    ("disturbed", ["25", "27", "29", "33"]),
];

/// The group of a trial by the number its name or id starts with (`"07"`,
/// `"07_undisturbed_fast_rotation"`): 1-9 rotation, 10-18 translation, 19-23 combined,
/// 24-39 disturbed, anything else other.
pub fn group_of(trial: &str) -> &'static str {
    let digits: String = trial.chars().take_while(|c| c.is_ascii_digit()).collect();
    match digits.parse::<u32>() {
        Ok(1..=9) => "rotation",
        Ok(10..=18) => "translation",
        Ok(19..=23) => "combined",
        Ok(24..=39) => "disturbed",
        _ => "other",
    }
}

/// One trial's result for one filter.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TrialResult {
    /// Trial name.
    pub trial: String,
    /// Its group.
    pub group: &'static str,
    /// Filter label.
    pub filter: String,
    /// RMSE of the total error, deg.
    pub total_deg: f64,
    /// RMSE of the heading error, deg.
    pub heading_deg: f64,
    /// RMSE of the inclination error, deg.
    pub inclination_deg: f64,
    /// Samples scored.
    pub n: usize,
    /// Scored samples without an estimate (left out).
    #[serde(skip)]
    pub est_missing: usize,
    /// The heading offset removed before scoring (estimates without a magnetometer), deg.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub heading_offset_deg: Option<f64>,
}

/// Mean of a group's trials, for one filter.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GroupMean {
    /// Filter label.
    pub filter: String,
    /// Group name, or `all`.
    pub group: String,
    /// Trials averaged.
    pub trials: usize,
    /// Mean of the trials' total RMSE, deg.
    pub total_deg: f64,
    /// Mean heading RMSE, deg.
    pub heading_deg: f64,
    /// Mean inclination RMSE, deg.
    pub inclination_deg: f64,
}

/// Scores `est` of the filter `label` on trial `trial` (`take` holds its truth and
/// `movement` mask; every sample is scored without a mask).
pub fn score_trial(trial: &str, label: &str, take: &Take, est: &Estimate) -> Result<TrialResult, EvalError> {
    let gt = take.gt.as_ref().ok_or(EvalError::NoTruth)?;
    let mask = take.movement.as_deref();
    let mut offset = None;
    let aligned;
    let q: &[[f64; 4]] = if est.mag_used {
        &est.q
    } else {
        let all = vec![true; gt.len()];
        let d = mean_heading_offset(&est.q, gt, mask.unwrap_or(&all)).unwrap_or(0.0);
        offset = Some(d.to_degrees());
        let r = [(0.5 * d).cos(), 0.0, 0.0, -(0.5 * d).sin()];
        aligned = est.q.iter().map(|q| if is_valid(q) { mul(&r, q) } else { *q }).collect::<Vec<_>>();
        &aligned
    };
    let e = metrics::broad_errors(q, gt, mask).ok_or(EvalError::NothingScored)?;
    Ok(TrialResult {
        trial: trial.to_string(),
        group: group_of(trial),
        filter: label.to_string(),
        total_deg: e.total_deg,
        heading_deg: e.heading_deg,
        inclination_deg: e.inclination_deg,
        n: e.n,
        est_missing: e.est_missing,
        heading_offset_deg: offset,
    })
}

/// Per-group and overall (`all`) means of `trials`, per filter label in `labels` order.
pub fn means(labels: &[String], trials: &[TrialResult]) -> Vec<GroupMean> {
    let mut out = Vec::new();
    for l in labels {
        let mine: Vec<&TrialResult> = trials.iter().filter(|t| &t.filter == l).collect();
        for g in GROUPS.iter().copied().chain(["all"]) {
            let sel: Vec<&&TrialResult> = mine.iter().filter(|t| g == "all" || t.group == g).collect();
            if sel.is_empty() {
                continue;
            }
            let n = sel.len() as f64;
            out.push(GroupMean {
                filter: l.clone(),
                group: g.to_string(),
                trials: sel.len(),
                total_deg: sel.iter().map(|t| t.total_deg).sum::<f64>() / n,
                heading_deg: sel.iter().map(|t| t.heading_deg).sum::<f64>() / n,
                inclination_deg: sel.iter().map(|t| t.inclination_deg).sum::<f64>() / n,
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_follow_the_trial_number() {
        assert_eq!(group_of("02_undisturbed_slow_rotation_B"), "rotation");
        assert_eq!(group_of("18_undisturbed_fast_translation_with_breaks_B"), "translation");
        assert_eq!(group_of("21_x"), "combined");
        assert_eq!(group_of("33_disturbed_attached_magnet_2cm"), "disturbed");
        assert_eq!(group_of("session:P"), "other");
        // Two-digit ids (the bench's) and names (the CLI's) agree.
        for (g, ids) in SHARED_GROUPS {
            for id in ids {
                assert_eq!(group_of(id), g);
                assert_eq!(group_of(&format!("{id}_trial")), g);
            }
        }
    }

    #[test]
    fn means_average_trials_per_group() {
        let t = |trial: &str, e: f64| TrialResult {
            trial: trial.into(),
            group: group_of(trial),
            filter: "GI".into(),
            total_deg: e,
            heading_deg: e / 2.0,
            inclination_deg: e / 4.0,
            n: 10,
            est_missing: 0,
            heading_offset_deg: None,
        };
        let m = means(&["GI".to_string()], &[t("02_a", 2.0), t("05_b", 4.0), t("25_c", 9.0)]);
        let get = |g: &str| m.iter().find(|x| x.group == g).unwrap();
        assert_eq!(get("rotation").total_deg, 3.0);
        assert_eq!(get("disturbed").trials, 1);
        assert_eq!(get("all").total_deg, 5.0);
        assert_eq!(get("all").heading_deg, 2.5);
    }

    #[test]
    fn an_estimate_without_magnetometer_is_scored_after_its_heading_offset() {
        // Truth: identity; estimate: a constant 30° heading offset.
        let n = 100;
        let take = Take { t_s: vec![0.0; n], gt: Some(vec![[1.0, 0.0, 0.0, 0.0]; n]), ..Take::default() };
        let h = 30f64.to_radians() / 2.0;
        let est = |mag_used| Estimate {
            q: vec![[h.cos(), 0.0, 0.0, h.sin()]; n],
            bias: None,
            start: Some(0),
            survey: None,
            diagnostics: drift_core::advanced::PipelineDiagnostics {
                filter: Default::default(),
                at_rest: false,
                category: None,
                b: Default::default(),
                bias: None,
                correction: Default::default(),
                leak_axes: [false; 3],
                rest_phases: 0,
                switches: 0,
                saturation: None,
                bridge_switches: 0,
            },
            mag_used,
        };
        let nine = score_trial("02", "x", &take, &est(true)).unwrap();
        assert!((nine.heading_deg - 30.0).abs() < 1e-9 && nine.heading_offset_deg.is_none());
        let six = score_trial("02", "x", &take, &est(false)).unwrap();
        assert!(six.total_deg < 1e-6, "{six:?}");
        assert!((six.heading_offset_deg.unwrap() - 30.0).abs() < 1e-9);
    }
}

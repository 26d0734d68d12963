//! `cinder::stats` against rliable itself (the pinned venv's `rliable`, through
//! `scripts/stats/rliable_reference.py`): point estimates to 1e-12, and intervals within the
//! Monte-Carlo error of two independent bootstraps.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

use cinder::stats::{self, Bootstrap};

use crate::venv_python;

/// rliable's repetitions: its bootstrap (arch) takes about a minute for 20,000 here.
const RLIABLE_REPS: usize = 5_000;
/// cinder's: rliable's default.
const CINDER_REPS: usize = stats::DEFAULT_REPS;

/// An aggregate of a `runs × tasks` matrix.
type Aggregate = fn(&[Vec<f64>]) -> f64;

fn matrix(value: &serde_json::Value) -> Vec<Vec<f64>> {
    serde_json::from_value(value.clone()).unwrap()
}

/// How far (in quantile rank) `endpoint`, rliable's empirical `q`-quantile, lies from `q` in
/// cinder's replicates `values`: 0 if `q` is within `[F(endpoint−), F(endpoint)]`.
fn rank_distance(values: &[f64], endpoint: f64, q: f64) -> f64 {
    let n = values.len() as f64;
    let below = values.iter().filter(|&&v| v < endpoint - 1e-12).count() as f64 / n;
    let at_or_below = values.iter().filter(|&&v| v <= endpoint + 1e-12).count() as f64 / n;
    (below - q).max(q - at_or_below).max(0.0)
}

/// The tolerance in quantile rank: 4 standard deviations of the difference of two empirical
/// `q`-quantiles' ranks, from independent bootstraps of `r1` and `r2` repetitions (each rank
/// has variance `q(1 − q) / r`).
fn tolerance(q: f64) -> f64 {
    4.0 * (q * (1.0 - q) * (1.0 / RLIABLE_REPS as f64 + 1.0 / CINDER_REPS as f64)).sqrt()
}

/// Checks each output's interval: cinder's replicates in `replicates` (rows of outputs) against
/// rliable's `[low, high]` per output in `expected`.
fn check_intervals(name: &str, replicates: &[Vec<f64>], expected: &[[f64; 2]]) -> f64 {
    let mut worst: f64 = 0.0;
    for (k, [lo, hi]) in expected.iter().enumerate() {
        let values: Vec<f64> = replicates.iter().map(|r| r[k]).collect();
        for (endpoint, q) in [(*lo, 0.025), (*hi, 0.975)] {
            let distance = rank_distance(&values, endpoint, q);
            assert!(distance <= tolerance(q), "{name}[{k}] at {q}: rank off by {distance}");
            worst = worst.max(distance / tolerance(q));
        }
    }
    worst
}

#[test]
fn statistics_match_rliable() {
    let x = [
        [0.094708, 2.250024, 2.068622],
        [0.992377, 0.740845, 2.738489],
        [1.899725, 1.157537, 2.957076],
        [0.729498, 2.126854, 2.969157],
        [0.587994, 0.026276, 2.63321],
    ];
    let y = [
        [-0.938125, -0.332283, 0.491486],
        [-2.126913, 0.761347, 1.827575],
        [-0.820338, 1.069128, 0.664414],
        [-0.579465, 1.238099, 2.751042],
    ];
    let taus = [-1.0, 0.0, 0.5, 1.0, 2.0, 3.0];
    let case = serde_json::json!({ "x": x, "y": y, "taus": taus, "reps": RLIABLE_REPS, "seed": 0 });
    let dir = std::env::temp_dir().join(format!("cinder-stats-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("case.json");
    std::fs::write(&path, case.to_string()).unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/stats/rliable_reference.py");
    let run = Command::new(venv_python()).arg(script).arg(&path).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let reference: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    let (x, y) = (matrix(&case["x"]), matrix(&case["y"]));
    let (points, intervals) = (&reference["points"], &reference["intervals"]);

    let gap = |s: &[Vec<f64>]| stats::aggregate_optimality_gap(s, 1.0);
    let aggregates: [(&str, Aggregate); 4] = [
        ("iqm", stats::aggregate_iqm),
        ("mean", stats::aggregate_mean),
        ("median", stats::aggregate_median),
        ("optimality_gap", gap),
    ];
    let boot = Bootstrap { reps: CINDER_REPS, seed: 0, ..Bootstrap::default() };
    let mut worst: f64 = 0.0;
    for (name, stat) in aggregates {
        let ours = stat(&x);
        assert!(
            (ours - points[name].as_f64().unwrap()).abs() < 1e-12,
            "{name}: {ours} vs {}",
            points[name]
        );
        let replicates = boot.replicates(&[&x], |s| vec![stat(&s[0])]);
        let expected: [f64; 2] = serde_json::from_value(intervals[name].clone()).unwrap();
        worst = worst.max(check_intervals(name, &replicates, &[expected]));
    }
    let poi = stats::probability_of_improvement(&x, &y);
    assert!((poi - points["probability_of_improvement"].as_f64().unwrap()).abs() < 1e-12);
    let replicates =
        boot.replicates(&[&x, &y], |s| vec![stats::probability_of_improvement(&s[0], &s[1])]);
    let expected: [f64; 2] =
        serde_json::from_value(intervals["probability_of_improvement"].clone()).unwrap();
    worst = worst.max(check_intervals("probability_of_improvement", &replicates, &[expected]));

    let profile: Vec<f64> = serde_json::from_value(points["profile"].clone()).unwrap();
    let ours = stats::score_distribution(&x, &taus);
    assert!(
        ours.iter().zip(&profile).all(|(a, b)| (a - b).abs() < 1e-12),
        "{ours:?} vs {profile:?}"
    );
    let replicates = boot.replicates(&[&x], |s| stats::score_distribution(&s[0], &taus));
    let expected: Vec<[f64; 2]> = serde_json::from_value(intervals["profile"].clone()).unwrap();
    worst = worst.max(check_intervals("profile", &replicates, &expected));
    eprintln!("worst interval endpoint: {worst:.2} of the tolerance");
}

/// Times 50,000 repetitions of a typical report: IQM and mean intervals of 5 seeds × 10 envs.
#[test]
fn fifty_thousand_reps_of_a_report_take_well_under_a_second() {
    let scores: Vec<Vec<f64>> =
        (0..5).map(|n| (0..10).map(|m| ((n * 10 + m) as f64 * 0.7).sin()).collect()).collect();
    let boot = Bootstrap::default();
    let start = Instant::now();
    let iqm = boot.interval(&scores, stats::aggregate_iqm);
    let mean = boot.interval(&scores, stats::aggregate_mean);
    let elapsed = start.elapsed().as_secs_f64();
    eprintln!(
        "{} reps, 5 x 10 scores, IQM and mean: {elapsed:.3} s ({iqm:?}, {mean:?})",
        boot.reps
    );
    assert!(elapsed < 5.0, "{elapsed} s");
}

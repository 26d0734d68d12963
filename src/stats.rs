//! Statistics of scores over seeds and tasks, as the `rliable` library defines them (Agarwal et
//! al., "Deep Reinforcement Learning at the Edge of the Statistical Precipice", NeurIPS 2021):
//! the aggregate point estimates of `rliable/metrics.py`, the probability of improvement, the
//! stratified bootstrap's percentile confidence intervals of `rliable/library.py`, performance
//! profiles, and the random/reference scores that normalise returns across envs.
//!
//! A score matrix is `runs × tasks`: `scores[n][m]` is run `n`'s score on task `m` (rliable's
//! layout); every row has one score per task. Everything random is seeded (ChaCha8), so a
//! report computed twice prints the same intervals.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// rliable's number of bootstrap repetitions for intervals (`get_interval_estimates`).
pub const DEFAULT_REPS: usize = 50_000;

/// rliable's number of bootstrap repetitions for performance profiles
/// (`create_performance_profile`).
pub const DEFAULT_PROFILE_REPS: usize = 2_000;

/// `scipy.stats.trim_mean(values, proportion)`: the mean after cutting `floor(proportion · n)`
/// values off each end of the sorted values (scipy rounds the cut count down).
pub fn trim_mean(values: &[f64], proportion: f64) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let cut = (proportion * sorted.len() as f64).floor() as usize;
    mean(&sorted[cut..sorted.len() - cut])
}

/// Interquartile mean over all runs and tasks: rliable's `aggregate_iqm`,
/// `scipy.stats.trim_mean(scores, proportiontocut=0.25, axis=None)`.
pub fn aggregate_iqm(scores: &[Vec<f64>]) -> f64 {
    trim_mean(&scores.concat(), 0.25)
}

/// Mean over tasks of each task's mean over runs: rliable's `aggregate_mean`.
pub fn aggregate_mean(scores: &[Vec<f64>]) -> f64 {
    mean(&task_means(scores))
}

/// Median over tasks of each task's mean over runs: rliable's `aggregate_median` (numpy's
/// median: the mean of the two middle values for an even count).
pub fn aggregate_median(scores: &[Vec<f64>]) -> f64 {
    let mut means = task_means(scores);
    means.sort_by(f64::total_cmp);
    let n = means.len();
    if n % 2 == 1 { means[n / 2] } else { (means[n / 2 - 1] + means[n / 2]) / 2.0 }
}

/// How far scores fall short of `gamma`, every score above it counted as `gamma`: rliable's
/// `aggregate_optimality_gap`, `gamma - mean(minimum(scores, gamma))` (rliable's default
/// `gamma` is 1, a normalised score of the reference).
pub fn aggregate_optimality_gap(scores: &[Vec<f64>], gamma: f64) -> f64 {
    let clipped: Vec<f64> = scores.iter().flatten().map(|&s| s.min(gamma)).collect();
    gamma - mean(&clipped)
}

/// P(X > Y): per task, the Mann–Whitney U statistic of `x` against `y` (a tie counts one half)
/// over `m · n`, averaged over tasks; a task whose two columns are equal counts 0.5, as in
/// rliable's `probability_of_improvement`. `x` and `y` may have different numbers of runs.
pub fn probability_of_improvement(x: &[Vec<f64>], y: &[Vec<f64>]) -> f64 {
    let tasks = x.first().map_or(0, Vec::len);
    let per_task: Vec<f64> = (0..tasks)
        .map(|m| {
            let (xs, ys) = (column(x, m), column(y, m));
            if xs == ys {
                return 0.5;
            }
            let u: f64 = xs.iter().flat_map(|a| ys.iter().map(move |b| pair_win(*a, *b))).sum();
            u / (xs.len() * ys.len()) as f64
        })
        .collect();
    mean(&per_task)
}

/// 1 if `a > b`, 0.5 on a tie, else 0: one pair's term of the U statistic.
fn pair_win(a: f64, b: f64) -> f64 {
    match a.partial_cmp(&b) {
        Some(std::cmp::Ordering::Greater) => 1.0,
        Some(std::cmp::Ordering::Equal) => 0.5,
        _ => 0.0,
    }
}

/// The fraction of all runs' scores above each `tau`: rliable's score distribution
/// (`run_score_deviation`), the curve of a performance profile.
pub fn score_distribution(scores: &[Vec<f64>], taus: &[f64]) -> Vec<f64> {
    let all = scores.concat();
    taus.iter()
        .map(|&tau| all.iter().filter(|&&s| s > tau).count() as f64 / all.len().max(1) as f64)
        .collect()
}

/// `count` evenly spaced thresholds from `lo` to `hi`, both included (numpy's `linspace`).
pub fn linspace(lo: f64, hi: f64, count: usize) -> Vec<f64> {
    let step = (hi - lo) / (count.max(2) - 1) as f64;
    (0..count).map(|k| lo + step * k as f64).collect()
}

/// A confidence interval `[lo, hi]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

/// rliable's `StratifiedBootstrap` (and, for statistics of two samples,
/// `StratifiedIndependentBootstrap`): each repetition resamples the runs with replacement
/// independently within each task (and independently for each sample), and an interval is the
/// percentiles of the statistic over the repetitions (arch's `percentile` method, numpy's
/// linear interpolation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bootstrap {
    /// Repetitions.
    pub reps: usize,
    /// Seed of the resampling.
    pub seed: u64,
    /// Coverage of the intervals (0.95: 2.5 % cut off each side).
    pub size: f64,
}

impl Default for Bootstrap {
    fn default() -> Self {
        Bootstrap { reps: DEFAULT_REPS, seed: 0, size: 0.95 }
    }
}

impl Bootstrap {
    /// The statistic `stat` (of one value per output) on each of `reps` stratified resamples
    /// of `samples` (each a `runs × tasks` matrix): `reps` rows of `stat`'s outputs.
    pub fn replicates<F>(&self, samples: &[&[Vec<f64>]], stat: F) -> Vec<Vec<f64>>
    where
        F: Fn(&[Vec<Vec<f64>>]) -> Vec<f64>,
    {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let mut resampled: Vec<Vec<Vec<f64>>> = samples.iter().map(|s| s.to_vec()).collect();
        (0..self.reps)
            .map(|_| {
                for (source, target) in samples.iter().zip(&mut resampled) {
                    resample(&mut rng, source, target);
                }
                stat(&resampled)
            })
            .collect()
    }

    /// Percentile intervals of each output of `stat` over the stratified resamples of
    /// `samples`.
    pub fn intervals<F>(&self, samples: &[&[Vec<f64>]], stat: F) -> Vec<Interval>
    where
        F: Fn(&[Vec<Vec<f64>>]) -> Vec<f64>,
    {
        let replicates = self.replicates(samples, stat);
        let outputs = replicates.first().map_or(0, Vec::len);
        let alpha = (1.0 - self.size) / 2.0;
        (0..outputs)
            .map(|k| {
                let mut values: Vec<f64> = replicates.iter().map(|r| r[k]).collect();
                values.sort_by(f64::total_cmp);
                Interval { lo: percentile(&values, alpha), hi: percentile(&values, 1.0 - alpha) }
            })
            .collect()
    }

    /// The percentile interval of a statistic of one score matrix (e.g. [`aggregate_iqm`]).
    pub fn interval(&self, scores: &[Vec<f64>], stat: fn(&[Vec<f64>]) -> f64) -> Interval {
        self.intervals(&[scores], |s| vec![stat(&s[0])])[0]
    }

    /// The interval of [`probability_of_improvement`] of `x` over `y`, the two resampled
    /// independently (rliable's `StratifiedIndependentBootstrap`).
    pub fn improvement_interval(&self, x: &[Vec<f64>], y: &[Vec<f64>]) -> Interval {
        self.intervals(&[x, y], |s| vec![probability_of_improvement(&s[0], &s[1])])[0]
    }

    /// A performance profile: the [`score_distribution`] at each `tau` with its band
    /// (rliable's `create_performance_profile` with `use_score_distribution=True`).
    pub fn profile(&self, scores: &[Vec<f64>], taus: &[f64]) -> (Vec<f64>, Vec<Interval>) {
        let bands = self.intervals(&[scores], |s| score_distribution(&s[0], taus));
        (score_distribution(scores, taus), bands)
    }
}

/// `target[n][m] = source[r][m]`, `r` drawn uniformly for each `(n, m)`: runs resampled within
/// each task (the stratum), as rliable's `StratifiedBootstrap.update_indices`.
fn resample(rng: &mut ChaCha8Rng, source: &[Vec<f64>], target: &mut [Vec<f64>]) {
    let runs = source.len();
    for row in target.iter_mut() {
        for (m, value) in row.iter_mut().enumerate() {
            *value = source[rng.random_range(0..runs)][m];
        }
    }
}

/// numpy's `percentile(sorted, 100 q)` with linear interpolation, of sorted values.
pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    let position = q * (sorted.len() - 1) as f64;
    let (below, frac) = (position.floor() as usize, position.fract());
    match sorted.get(below + 1) {
        Some(above) if frac > 0.0 => sorted[below] + frac * (above - sorted[below]),
        _ => sorted[below],
    }
}

fn mean(values: &[f64]) -> f64 {
    values.iter().sum::<f64>() / values.len() as f64
}

fn column(scores: &[Vec<f64>], m: usize) -> Vec<f64> {
    scores.iter().map(|row| row[m]).collect()
}

fn task_means(scores: &[Vec<f64>]) -> Vec<f64> {
    let tasks = scores.first().map_or(0, Vec::len);
    (0..tasks).map(|m| mean(&column(scores, m))).collect()
}

/// The two scores that put an env's returns on a common scale: `(return − random) /
/// (reference − random)`, 0 for a random policy and 1 for the reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Normalization {
    /// The random policy's return (normalised 0).
    pub random: f64,
    /// The reference return (normalised 1).
    pub reference: f64,
}

impl Normalization {
    /// `score` on the normalised scale.
    pub fn normalize(&self, score: f64) -> f64 {
        (score - self.random) / (self.reference - self.random)
    }
}

/// One env's built-in normalisation and where its reference comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    /// The env id.
    pub env: &'static str,
    /// Its scores. `random` is the mean return of uniform random actions, 100 episodes in
    /// Gymnasium 1.1.1 (`scripts/stats/random_scores.py`).
    pub scores: Normalization,
    /// Where `reference` comes from.
    pub source: &'static str,
}

/// Published PPO results (as quoted in docs/results.md) as the references.
pub const REFERENCES: [Reference; 10] = [
    reference("Pendulum-v1", -1207.6, -172.0, "published PPO after 100k steps (docs/results.md)"),
    reference("Walker2d-v4", 2.6, 3589.0, "Tianshou PPO, 1M steps"),
    reference("Hopper-v4", 17.7, 2609.0, "Tianshou PPO, 1M steps"),
    reference("HalfCheetah-v4", -274.9, 5819.0, "rl-zoo PPO (v3), 1M steps"),
    reference("Ant-v4", -66.4, 3258.0, "Tianshou PPO, 1M steps"),
    reference("Humanoid-v4", 120.9, 787.0, "Tianshou PPO, 1M steps"),
    reference("Swimmer-v4", 0.8, 282.0, "rl-zoo PPO (v3), 1M steps"),
    reference("InvertedPendulum-v4", 6.2, 1000.0, "Tianshou PPO, 1M steps"),
    reference("InvertedDoublePendulum-v4", 59.1, 9231.0, "Tianshou PPO, 1M steps"),
    reference("Reacher-v4", -43.4, -4.1, "Tianshou PPO, 1M steps"),
];

const fn reference(
    env: &'static str,
    random: f64,
    reference: f64,
    source: &'static str,
) -> Reference {
    Reference { env, scores: Normalization { random, reference }, source }
}

/// The built-in normalisation of `env`, if it has one.
pub fn normalization(env: &str) -> Option<Normalization> {
    REFERENCES.iter().find(|r| r.env == env).map(|r| r.scores)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn runs(values: &[f64]) -> Vec<Vec<f64>> {
        values.iter().map(|&v| vec![v]).collect()
    }

    #[test]
    fn iqm_cuts_a_quarter_off_each_end_rounding_down() {
        // [1..8]: 2 cut each side, mean of 3..6.
        assert_eq!(aggregate_iqm(&runs(&[8.0, 1.0, 2.0, 7.0, 3.0, 6.0, 4.0, 5.0])), 4.5);
        // 5 values: floor(1.25) = 1 cut each side.
        assert_eq!(aggregate_iqm(&runs(&[0.0, 1.0, 2.0, 3.0, 100.0])), 2.0);
        // 3 values: nothing cut.
        assert_eq!(aggregate_iqm(&runs(&[0.0, 1.0, 5.0])), 2.0);
        // Over all runs and tasks flattened.
        assert_eq!(
            aggregate_iqm(&[vec![1.0, 8.0], vec![2.0, 7.0], vec![3.0, 6.0], vec![4.0, 5.0]]),
            4.5
        );
    }

    #[test]
    fn mean_median_and_gap_are_over_task_means() {
        let scores = [vec![0.0, 1.0, 4.0], vec![2.0, 3.0, 4.0]];
        assert_eq!(aggregate_mean(&scores), (1.0 + 2.0 + 4.0) / 3.0);
        assert_eq!(aggregate_median(&scores), 2.0);
        assert_eq!(aggregate_median(&[vec![0.0, 1.0]]), 0.5);
        assert_eq!(
            aggregate_optimality_gap(&[vec![0.5, 2.0], vec![1.0, 0.0]], 1.0),
            1.0 - 2.5 / 4.0
        );
    }

    #[test]
    fn improvement_counts_wins_and_half_ties() {
        assert_eq!(probability_of_improvement(&runs(&[5.0, 6.0]), &runs(&[1.0, 2.0, 3.0])), 1.0);
        assert_eq!(probability_of_improvement(&runs(&[1.0, 2.0]), &runs(&[5.0, 6.0])), 0.0);
        assert_eq!(probability_of_improvement(&runs(&[1.0, 2.0]), &runs(&[1.0, 2.0])), 0.5);
        // Pairs (2,1) win, (2,2) tie, (1,1) tie, (1,2) loss: (1 + 0.5 + 0.5) / 4.
        assert_eq!(probability_of_improvement(&runs(&[1.0, 2.0]), &runs(&[1.0, 2.0 - 0.0])), 0.5);
        let (x, y) = ([vec![1.0, 0.0], vec![2.0, 0.0]], [vec![0.0, 9.0], vec![0.0, 9.0]]);
        assert_eq!(probability_of_improvement(&x, &y), 0.5);
    }

    #[test]
    fn percentiles_interpolate_as_numpy() {
        let v = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(percentile(&v, 0.5), 2.5);
        assert_eq!(percentile(&v, 0.0), 1.0);
        assert_eq!(percentile(&v, 1.0), 4.0);
        assert!((percentile(&v, 0.025) - 1.075).abs() < 1e-12);
    }

    #[test]
    fn bootstrap_is_seeded_and_brackets_the_estimate() {
        let scores = runs(&[1.0, 2.0, 3.0, 4.0, 10.0]);
        let boot = Bootstrap { reps: 2_000, ..Bootstrap::default() };
        let ci = boot.interval(&scores, aggregate_mean);
        assert_eq!(ci, boot.interval(&scores, aggregate_mean));
        assert!(ci.lo < aggregate_mean(&scores) && aggregate_mean(&scores) < ci.hi, "{ci:?}");
        assert!(ci.lo >= 1.0 && ci.hi <= 10.0);
        let other = Bootstrap { seed: 1, ..boot }.interval(&scores, aggregate_mean);
        assert_ne!(ci, other);
        // One run: every resample is that run, the interval a point.
        let one = boot.interval(&runs(&[3.0]), aggregate_iqm);
        assert_eq!(one, Interval { lo: 3.0, hi: 3.0 });
        // Disjoint samples: every resample improves.
        let poi = boot.improvement_interval(&runs(&[5.0, 6.0]), &runs(&[1.0, 2.0]));
        assert_eq!(poi, Interval { lo: 1.0, hi: 1.0 });
    }

    #[test]
    fn profiles_count_scores_above_each_threshold() {
        let scores = [vec![0.0, 1.0], vec![0.5, 2.0]];
        assert_eq!(score_distribution(&scores, &[-1.0, 0.0, 1.0, 2.0]), [1.0, 0.75, 0.25, 0.0]);
        assert_eq!(linspace(0.0, 1.0, 5), [0.0, 0.25, 0.5, 0.75, 1.0]);
        let (curve, bands) =
            Bootstrap { reps: 500, ..Bootstrap::default() }.profile(&scores, &[0.0]);
        assert_eq!(curve, [0.75]);
        assert!(bands[0].lo <= 0.75 && 0.75 <= bands[0].hi);
    }

    #[test]
    fn normalization_maps_random_to_0_and_reference_to_1() {
        let walker = normalization("Walker2d-v4").unwrap();
        assert_eq!(walker.normalize(walker.random), 0.0);
        assert_eq!(walker.normalize(walker.reference), 1.0);
        assert!(normalization("Nope-v0").is_none());
    }
}

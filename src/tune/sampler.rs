//! The sampler: the Tree-structured Parzen Estimator (TPE) of Bergstra, Bardenet, Bengio and
//! Kégl, "Algorithms for Hyper-Parameter Optimization" (NeurIPS 2011), with the definitions of
//! Optuna's `TPESampler` (independent per parameter): `n_startup_trials` random trials first,
//! then the finished trials are split into the best γ(n) = min(⌈0.1·n⌉, 25) ("good", l) and the
//! rest ("bad", g, pruned trials among them); each parameter's density is a Parzen mixture of
//! truncated Gaussians (one per trial, plus a prior over the whole range, bandwidths by
//! Optuna's "magic clip", older trials down-weighted past 25), or of smoothed categorical
//! kernels for a `choice`; 24 candidates are drawn from l and the one maximising l(x)/g(x) is
//! taken. Written here rather than taken from a crate: it is small, it must be seeded per trial
//! (so that a study with one worker is reproducible), and no Rust crate offers it without a
//! framework around it.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use super::space::{Dist, Param};

/// A finished trial as the sampler sees it: its parameters' internal values (in the space's
/// order) and its objective (higher is better), `None` for a pruned trial.
#[derive(Debug, Clone, PartialEq)]
pub struct Observation {
    /// Internal values, one per parameter.
    pub params: Vec<f64>,
    /// The objective; `None` if pruned.
    pub value: Option<f64>,
}

/// TPE's settings (Optuna's defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tpe {
    /// Random trials before TPE starts.
    pub n_startup_trials: usize,
    /// Candidates drawn from l(x) per parameter.
    pub n_ei_candidates: usize,
    /// Weight of the prior kernel.
    pub prior_weight: f64,
}

impl Default for Tpe {
    fn default() -> Self {
        Tpe { n_startup_trials: 10, n_ei_candidates: 24, prior_weight: 1.0 }
    }
}

/// The random generator of trial `trial` of a study seeded `seed`: each trial's draws depend
/// only on the two, so that trials sample the same whichever worker runs them.
pub fn trial_rng(seed: u64, trial: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(crate::seeding::derive_seed(seed, trial))
}

/// Internal values drawn uniformly from the space.
pub fn sample_random(space: &[Param], rng: &mut impl Rng) -> Vec<f64> {
    space
        .iter()
        .map(|p| {
            let (low, high) = p.dist.internal_bounds();
            p.dist.snap(low + rng.random::<f64>() * (high - low))
        })
        .collect()
}

/// γ(n): how many of `n` finished trials are "good".
fn n_good(n: usize) -> usize {
    (n as f64 * 0.1).ceil().min(25.0) as usize
}

/// The indices of the good trials (the best γ(n) complete ones) and of the rest, each in trial
/// order.
fn split(history: &[Observation]) -> (Vec<usize>, Vec<usize>) {
    let mut complete: Vec<usize> =
        (0..history.len()).filter(|&i| history[i].value.is_some()).collect();
    let value = |i: usize| history[i].value.unwrap_or(f64::NEG_INFINITY);
    complete.sort_by(|&a, &b| value(b).total_cmp(&value(a)));
    complete.truncate(n_good(history.len()));
    let (mut good, mut bad): (Vec<usize>, Vec<usize>) =
        (0..history.len()).partition(|i| complete.contains(i));
    good.sort_unstable();
    bad.sort_unstable();
    (good, bad)
}

/// Optuna's `default_weights`: equal up to 25 trials, then a ramp from 1/n for the oldest.
fn trial_weights(n: usize) -> Vec<f64> {
    if n < 25 {
        return vec![1.0; n];
    }
    let ramp = n - 25;
    let mut w: Vec<f64> = (0..ramp)
        .map(|i| {
            let t = if ramp == 1 { 0.0 } else { i as f64 / (ramp - 1) as f64 };
            1.0 / n as f64 + t * (1.0 - 1.0 / n as f64)
        })
        .collect();
    w.extend(std::iter::repeat_n(1.0, 25));
    w
}

impl Tpe {
    /// The internal values of the next trial, given the finished ones (in trial order).
    pub fn sample(&self, space: &[Param], history: &[Observation], rng: &mut impl Rng) -> Vec<f64> {
        if history.len() < self.n_startup_trials {
            return sample_random(space, rng);
        }
        let (good_idx, bad_idx) = split(history);
        space
            .iter()
            .enumerate()
            .map(|(k, param)| {
                let values = |idx: &[usize]| -> Vec<f64> {
                    idx.iter().map(|&i| history[i].params[k]).collect()
                };
                let l = Parzen::new(&param.dist, values(&good_idx), self.prior_weight);
                let g = Parzen::new(&param.dist, values(&bad_idx), self.prior_weight);
                // Snapped before they are scored: an integer's density is its bin's mass.
                let candidates: Vec<f64> =
                    (0..self.n_ei_candidates).map(|_| param.dist.snap(l.sample(rng))).collect();
                let score = |x: f64| l.log_pdf(x) - g.log_pdf(x);
                let best = candidates.iter().copied().max_by(|a, b| {
                    score(*a).partial_cmp(&score(*b)).unwrap_or(std::cmp::Ordering::Equal)
                });
                param.dist.snap(best.unwrap_or_else(|| l.sample(rng)))
            })
            .collect()
    }
}

/// A Parzen estimator of one parameter: a weighted mixture of kernels, the prior's last.
#[derive(Debug, Clone)]
struct Parzen {
    weights: Vec<f64>,
    kernels: Kernels,
}

#[derive(Debug, Clone)]
enum Kernels {
    /// Truncated Gaussians on `[low, high]`; for integers (`integer`), the density at `x` is
    /// the mass of `[x - ½, x + ½]` (Optuna's discretised kernels).
    Numeric { mus: Vec<f64>, sigmas: Vec<f64>, low: f64, high: f64, integer: bool },
    /// Each kernel's probabilities over the categories.
    Categorical { probs: Vec<Vec<f64>> },
}

impl Parzen {
    fn new(dist: &Dist, obs: Vec<f64>, prior_weight: f64) -> Parzen {
        let mut weights = trial_weights(obs.len());
        weights.push(prior_weight);
        let total: f64 = weights.iter().sum();
        weights.iter_mut().for_each(|w| *w /= total);
        let (low, high) = dist.internal_bounds();
        let kernels = if dist.is_categorical() {
            let k = high as usize;
            let mut probs: Vec<Vec<f64>> = obs
                .iter()
                .map(|&x| {
                    let mut p = vec![prior_weight / k as f64; k];
                    p[x as usize] += 1.0;
                    let s: f64 = p.iter().sum();
                    p.iter().map(|v| v / s).collect()
                })
                .collect();
            probs.push(vec![1.0 / k as f64; k]);
            Kernels::Categorical { probs }
        } else {
            let (mus, sigmas) = bandwidths(&obs, low, high);
            let integer = matches!(dist, Dist::Int { .. });
            Kernels::Numeric { mus, sigmas, low, high, integer }
        };
        Parzen { weights, kernels }
    }

    fn pick_kernel(&self, rng: &mut impl Rng) -> usize {
        let mut u = rng.random::<f64>();
        for (i, w) in self.weights.iter().enumerate() {
            if u < *w {
                return i;
            }
            u -= w;
        }
        self.weights.len() - 1
    }

    fn sample(&self, rng: &mut impl Rng) -> f64 {
        let i = self.pick_kernel(rng);
        match &self.kernels {
            Kernels::Numeric { mus, sigmas, low, high, .. } => {
                // Rejection: the kernel's centre lies in range and its width is at most the
                // range, so at least about a third of draws land inside.
                for _ in 0..1000 {
                    let z: f64 = rng.sample(StandardNormal);
                    let x = mus[i] + sigmas[i] * z;
                    if (*low..=*high).contains(&x) {
                        return x;
                    }
                }
                mus[i]
            }
            Kernels::Categorical { probs } => {
                let mut u = rng.random::<f64>();
                for (c, p) in probs[i].iter().enumerate() {
                    if u < *p {
                        return c as f64;
                    }
                    u -= p;
                }
                (probs[i].len() - 1) as f64
            }
        }
    }

    fn log_pdf(&self, x: f64) -> f64 {
        let density: f64 = match &self.kernels {
            Kernels::Numeric { mus, sigmas, low, high, integer } => mus
                .iter()
                .zip(sigmas)
                .zip(&self.weights)
                .map(|((&mu, &sigma), w)| {
                    let density = if *integer {
                        truncated_normal_mass(x - 0.5, x + 0.5, mu, sigma, *low, *high)
                    } else {
                        truncated_normal_pdf(x, mu, sigma, *low, *high)
                    };
                    w * density
                })
                .sum(),
            Kernels::Categorical { probs } => {
                probs.iter().zip(&self.weights).map(|(p, w)| w * p[x as usize]).sum()
            }
        };
        density.max(f64::MIN_POSITIVE).ln()
    }
}

/// The kernels' centres (the observations, then the prior's at the middle) and widths:
/// Optuna's magic clip, each observation's width the larger gap to its neighbours (the range's
/// ends standing beyond the outermost), clipped to `[range / min(100, n + 1), range]`; the
/// prior's width the range.
fn bandwidths(obs: &[f64], low: f64, high: f64) -> (Vec<f64>, Vec<f64>) {
    let range = high - low;
    let mut mus = obs.to_vec();
    mus.push(0.5 * (low + high));
    let mut order: Vec<usize> = (0..mus.len()).collect();
    order.sort_by(|&a, &b| mus[a].partial_cmp(&mus[b]).unwrap_or(std::cmp::Ordering::Equal));
    let sorted: Vec<f64> = order.iter().map(|&i| mus[i]).collect();
    let n = sorted.len();
    let mut sigmas = vec![0.0; n];
    for (rank, &i) in order.iter().enumerate() {
        let left = if rank == 0 { low } else { sorted[rank - 1] };
        let right = if rank + 1 == n { high } else { sorted[rank + 1] };
        let gap = match (rank == 0, rank + 1 == n) {
            // Optuna (consider_endpoints off): an outermost kernel looks only inwards.
            (true, false) => right - sorted[rank],
            (false, true) => sorted[rank] - left,
            _ => (sorted[rank] - left).max(right - sorted[rank]),
        };
        sigmas[i] = gap;
    }
    let min_sigma = range / (100.0f64).min(1.0 + n as f64);
    for s in sigmas.iter_mut() {
        *s = s.clamp(min_sigma, range);
    }
    sigmas[n - 1] = range;
    (mus, sigmas)
}

/// The density at `x` of a normal `(mu, sigma)` truncated to `[low, high]`.
fn truncated_normal_pdf(x: f64, mu: f64, sigma: f64, low: f64, high: f64) -> f64 {
    if !(low..=high).contains(&x) {
        return 0.0;
    }
    let z = (x - mu) / sigma;
    let mass = normal_cdf((high - mu) / sigma) - normal_cdf((low - mu) / sigma);
    (-0.5 * z * z).exp() / (sigma * (2.0 * std::f64::consts::PI).sqrt() * mass.max(1e-12))
}

/// The mass of `[a, b]` under a normal `(mu, sigma)` truncated to `[low, high]`.
fn truncated_normal_mass(a: f64, b: f64, mu: f64, sigma: f64, low: f64, high: f64) -> f64 {
    let (a, b) = (a.max(low), b.min(high));
    if a >= b {
        return 0.0;
    }
    let cdf = |x: f64| normal_cdf((x - mu) / sigma);
    (cdf(b) - cdf(a)) / (cdf(high) - cdf(low)).max(1e-12)
}

/// Φ(z), through erf (Abramowitz and Stegun 7.1.26, error below 1.5e-7: plenty for a ratio of
/// densities).
fn normal_cdf(z: f64) -> f64 {
    let x = z / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.327_591_1 * x.abs());
    let poly = t
        * (0.254_829_592
            + t * (-0.284_496_736
                + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    let erf = 1.0 - poly * (-x * x).exp();
    0.5 * (1.0 + if x >= 0.0 { erf } else { -erf })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_same_seed_samples_the_same_trial() {
        let space = vec![
            Param::parse("a.x=uniform:-5:10").unwrap(),
            Param::parse("a.y=uniform:0:15").unwrap(),
        ];
        let sampler = Tpe::default();
        let history: Vec<Observation> = (0..12)
            .map(|t| {
                let x = sample_random(&space, &mut trial_rng(3, t));
                Observation { value: Some(-(x[0] * x[0] + x[1] * x[1])), params: x }
            })
            .collect();
        let a = sampler.sample(&space, &history, &mut trial_rng(3, 12));
        let b = sampler.sample(&space, &history, &mut trial_rng(3, 12));
        assert_eq!(a, b);
        assert_ne!(a, sampler.sample(&space, &history, &mut trial_rng(4, 12)));
    }

    /// 50 TPE picks after 30 random trials of `objective` on the one-parameter space `arg`.
    fn picks_after_random_trials(arg: &str, objective: fn(f64) -> f64) -> Vec<f64> {
        let space = vec![Param::parse(arg).unwrap()];
        let history: Vec<Observation> = (0..30u64)
            .map(|t| {
                let x = sample_random(&space, &mut trial_rng(1, t));
                Observation { value: Some(objective(x[0])), params: x }
            })
            .collect();
        (0..50).map(|t| Tpe::default().sample(&space, &history, &mut trial_rng(9, t))[0]).collect()
    }

    #[test]
    fn choices_and_integers_favour_the_good_values() {
        // One parameter at a time: TPE models each parameter on its own, so with several a
        // bad trial's good value of one parameter counts against it (its known weakness).
        let picks = picks_after_random_trials("a.c=choice:x,y,z", |c| -(c - 1.0).abs());
        let ys = picks.iter().filter(|&&c| c == 1.0).count();
        assert!(ys >= 35, "choice y in {ys} of 50 (at random about 17)");
        let picks = picks_after_random_trials("a.n=int:1:20", |n| -(n - 15.0).abs());
        // With 3 good trials of 30 the good density is wide (bandwidth at least a quarter of
        // the range), so the picks spread around 15 rather than sit on it.
        let distance = picks.iter().map(|n| (n - 15.0).abs()).sum::<f64>() / 50.0;
        // At random the mean is 6.0 with a standard error of about 0.6 over 50 draws.
        assert!(distance < 4.5, "mean |n - 15| of the picks {distance} (at random 6.0)");
        assert!(picks.iter().all(|n| n.fract() == 0.0 && (1.0..=20.0).contains(n)));
    }

    #[test]
    fn the_normal_cdf_is_accurate() {
        assert!((normal_cdf(0.0) - 0.5).abs() < 1e-7);
        assert!((normal_cdf(1.0) - 0.841_344_746).abs() < 1e-6);
        assert!((normal_cdf(-1.96) - 0.024_997_9).abs() < 1e-6);
    }
}

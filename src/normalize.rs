//! Running normalisation of observations and rewards (as Stable-Baselines3's `VecNormalize`).

use serde::{Deserialize, Serialize};

/// Clip applied to normalised observations and scaled rewards.
pub const CLIP: f64 = 10.0;
/// Added to variances before the square root.
pub const EPS: f64 = 1e-8;

/// Running mean and variance of vectors, merged batch by batch (Chan et al.'s parallel
/// algorithm), starting from one pseudo-observation of mean 0 and variance 1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunningMeanStd {
    /// Per-dimension mean.
    pub mean: Vec<f64>,
    /// Per-dimension (population) variance.
    pub var: Vec<f64>,
    /// Number of vectors seen (starts at a tiny pseudo-count, as SB3's 1e-4).
    pub count: f64,
}

impl RunningMeanStd {
    /// Statistics for `dim`-vectors.
    pub fn new(dim: usize) -> Self {
        RunningMeanStd { mean: vec![0.0; dim], var: vec![1.0; dim], count: 1e-4 }
    }

    /// Merges a batch of vectors (`[n, dim]` row-major).
    pub fn update(&mut self, batch: &[f64]) {
        let dim = self.mean.len();
        let n = (batch.len() / dim) as f64;
        if n == 0.0 {
            return;
        }
        for d in 0..dim {
            let column = batch.iter().skip(d).step_by(dim);
            let batch_mean = column.clone().sum::<f64>() / n;
            let batch_var = column.map(|x| (x - batch_mean).powi(2)).sum::<f64>() / n;
            let delta = batch_mean - self.mean[d];
            let total = self.count + n;
            self.mean[d] += delta * n / total;
            let m2 =
                self.var[d] * self.count + batch_var * n + delta * delta * self.count * n / total;
            self.var[d] = m2 / total;
        }
        self.count += n;
    }
}

/// Observation normaliser: `clip((x − mean) / sqrt(var + ε), ±10)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObsNormalizer {
    /// The statistics.
    pub rms: RunningMeanStd,
}

impl ObsNormalizer {
    /// A normaliser for `dim`-observations.
    pub fn new(dim: usize) -> Self {
        ObsNormalizer { rms: RunningMeanStd::new(dim) }
    }

    /// Normalises a batch (`[n, dim]`) into `f32`, without updating the statistics.
    pub fn normalize(&self, batch: &[f64]) -> Vec<f32> {
        let dim = self.rms.mean.len();
        batch
            .iter()
            .enumerate()
            .map(|(k, &x)| {
                let d = k % dim;
                ((x - self.rms.mean[d]) / (self.rms.var[d] + EPS).sqrt()).clamp(-CLIP, CLIP) as f32
            })
            .collect()
    }
}

/// Reward scaler: divides by the running std of each env's discounted return
/// `R ← γR + r` (reset at episode ends), then clips to ±10. The mean is not subtracted, so the
/// sign of rewards is kept.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RewardScaler {
    /// Statistics of the discounted return.
    pub rms: RunningMeanStd,
    /// Running discounted return per env copy.
    pub returns: Vec<f64>,
    /// The discount.
    pub gamma: f64,
}

impl RewardScaler {
    /// A scaler for `n_envs` copies with discount `gamma`.
    pub fn new(n_envs: usize, gamma: f64) -> Self {
        RewardScaler { rms: RunningMeanStd::new(1), returns: vec![0.0; n_envs], gamma }
    }

    /// Updates with one step's rewards and episode ends, and returns the scaled rewards.
    pub fn scale(&mut self, rewards: &[f64], done: impl Iterator<Item = bool>) -> Vec<f32> {
        for (ret, r) in self.returns.iter_mut().zip(rewards) {
            *ret = *ret * self.gamma + r;
        }
        self.rms.update(&self.returns);
        let std = (self.rms.var[0] + EPS).sqrt();
        for (ret, d) in self.returns.iter_mut().zip(done) {
            if d {
                *ret = 0.0;
            }
        }
        rewards.iter().map(|r| (r / std).clamp(-CLIP, CLIP) as f32).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn running_stats_match_the_whole_batch() {
        let data: Vec<f64> =
            (0..300).map(|k| ((k * 37 % 101) as f64).sin() * 3.0 + k as f64 * 0.01).collect();
        let mut rms = RunningMeanStd::new(3);
        for chunk in data.chunks(30) {
            rms.update(chunk);
        }
        for d in 0..3 {
            let col: Vec<f64> = data.iter().skip(d).step_by(3).copied().collect();
            let n = col.len() as f64;
            let m = col.iter().sum::<f64>() / n;
            let v = col.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n;
            // The 1e-4 pseudo-observation shifts the result by about 1e-6.
            assert!((rms.mean[d] - m).abs() < 1e-5, "mean {d}");
            assert!((rms.var[d] - v).abs() < 1e-4, "var {d}");
        }
    }

    #[test]
    fn obs_normalizer_standardises_and_clips() {
        let mut norm = ObsNormalizer::new(1);
        norm.rms.update(&[1.0, 3.0, 1.0, 3.0]);
        let out = norm.normalize(&[2.0, 3.0, 1e9]);
        assert!(out[0].abs() < 1e-3);
        assert!((out[1] - 1.0).abs() < 1e-3);
        assert_eq!(out[2], 10.0);
    }

    #[test]
    fn reward_scaler_resets_returns_at_episode_ends() {
        let mut s = RewardScaler::new(2, 0.5);
        s.scale(&[1.0, 1.0], [false, true].into_iter());
        assert_eq!(s.returns, vec![1.0, 0.0]);
        s.scale(&[1.0, 1.0], [false, false].into_iter());
        assert_eq!(s.returns, vec![1.5, 1.0]);
    }
}

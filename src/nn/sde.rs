//! Generalised state-dependent exploration (gSDE; Raffin, Kober & Stulp, "Smooth Exploration
//! for Robotic Reinforcement Learning", CoRL 2021), for Box actions.
//!
//! The noise is a linear function of the policy's last hidden features z(s) (`[latent]`): an
//! exploration matrix E `[latent, act]` is drawn with E_jd ~ N(0, σ_jd²), σ = exp(log_std) a
//! learned matrix, and held for several steps, so that the same state gets the same noise and
//! the actions along a trajectory are smooth:
//!
//! a = μ(s) + z(s)ᵀ E,   so   a_d ~ N(μ_d(s), v_d(s)),   v_d(s) = Σ_j z_j(s)² σ_jd² + ε
//!
//! log π(a|s) = Σ_d [ −(a_d − μ_d)² / (2 v_d) − ½ log v_d − ½ log 2π ]
//! H[π(·|s)]  = Σ_d [ ½ + ½ log 2π + ½ log v_d ]
//!
//! As in Stable-Baselines3 (`StateDependentNoiseDistribution`, its defaults `full_std = True`,
//! `learn_features = False`, ε = 1e-6): one σ per (feature, action) pair, the features enter
//! the variance without gradient (the policy loss trains them through μ only), and E is drawn
//! anew at the start of every rollout and, with a sample frequency k, every k steps of it.

use burn::tensor::Tensor;
use rand::Rng;
use rand_distr::StandardNormal;

use super::gaussian::HALF_LOG_2PI;

/// ε added to the variance (Stable-Baselines3's), so that a zero feature vector still gives a
/// proper distribution.
pub const SDE_EPSILON: f64 = 1e-6;

/// A batch of gSDE Gaussians, as tensors (for the loss).
#[derive(Debug, Clone)]
pub struct StateDependentGaussian {
    /// `[batch, act_dim]` means μ(s).
    pub mean: Tensor<2>,
    /// `[batch, act_dim]` variances v(s).
    pub variance: Tensor<2>,
}

impl StateDependentGaussian {
    /// The distribution of a = μ + zᵀE for features `latent` (`[batch, latent]`, taken without
    /// gradient) and `log_std` (`[latent, act_dim]`).
    pub fn new(mean: Tensor<2>, latent: Tensor<2>, log_std: Tensor<2>) -> Self {
        let std_sq = log_std.mul_scalar(2.0).exp();
        let variance = latent.detach().square().matmul(std_sq).add_scalar(SDE_EPSILON);
        StateDependentGaussian { mean, variance }
    }

    /// # Shapes
    /// - `actions`: `[batch, act_dim]` → `[batch]`, summed over action dimensions.
    pub fn log_prob(&self, actions: Tensor<2>) -> Tensor<1> {
        let z2 = (actions - self.mean.clone()).square() / self.variance.clone();
        let per_dim = z2.mul_scalar(-0.5) - self.variance.clone().log().mul_scalar(0.5);
        per_dim.sum_dim(1).squeeze_dim::<1>(1).sub_scalar(self.act_dim() as f64 * HALF_LOG_2PI)
    }

    /// The entropy of each state's distribution, `[batch]`.
    pub fn entropy(&self) -> Tensor<1> {
        let half_log_var = self.variance.clone().log().mul_scalar(0.5);
        let constant = self.act_dim() as f64 * (0.5 + HALF_LOG_2PI);
        half_log_var.sum_dim(1).squeeze_dim::<1>(1).add_scalar(constant)
    }

    /// The most likely action, μ: what deterministic evaluation plays.
    pub fn mode(&self) -> Tensor<2> {
        self.mean.clone()
    }

    fn act_dim(&self) -> usize {
        self.mean.dims()[1]
    }
}

/// The exploration matrices of the env copies a rollout steps, one E per copy (as
/// Stable-Baselines3 draws one per env), and how many steps they have been played for.
#[derive(Debug, Clone, PartialEq)]
pub struct ExplorationNoise {
    /// `[n, latent, act_dim]` row-major.
    matrices: Vec<f32>,
    rows: usize,
    steps: usize,
}

/// The host side of a gSDE head: its σ matrix, how often E is drawn, and the E being played.
#[derive(Debug, Clone, PartialEq)]
pub struct HostSde {
    /// `[latent, act_dim]` row-major.
    log_std: Vec<f32>,
    latent_dim: usize,
    /// Draw E every this many steps; `None`: once per rollout.
    sample_freq: Option<usize>,
    /// `None` until the first sample after a parameter update.
    noise: Option<ExplorationNoise>,
}

impl HostSde {
    /// A head with σ = exp(`log_std`) (`[latent_dim, act_dim]` row-major) that draws E once per
    /// rollout or every `sample_freq` steps; no E is drawn yet.
    pub fn new(log_std: Vec<f32>, latent_dim: usize, sample_freq: Option<usize>) -> Self {
        assert_eq!(log_std.len() % latent_dim, 0, "log_std is [latent, act_dim]");
        HostSde { log_std, latent_dim, sample_freq, noise: None }
    }

    /// The σ matrix's logarithm, `[latent, act_dim]` row-major.
    pub fn log_std(&self) -> &[f32] {
        &self.log_std
    }

    fn act_dim(&self) -> usize {
        self.log_std.len() / self.latent_dim
    }

    /// Draws a = μ + zᵀE for each row (`mean` `[n, act_dim]`, `latent` `[n, latent]`), drawing
    /// the rows' matrices E first if none are held, their number changed, or the sample
    /// frequency says so; returns the actions and their log-probabilities.
    pub fn sample(
        &mut self,
        mean: &[f32],
        latent: &[f32],
        rng: &mut impl Rng,
    ) -> (Vec<f32>, Vec<f32>) {
        let (act_dim, latent_dim) = (self.act_dim(), self.latent_dim);
        let rows = mean.len() / act_dim;
        let redraw = match &self.noise {
            None => true,
            Some(noise) => {
                noise.rows != rows || self.sample_freq.is_some_and(|k| noise.steps % k == 0)
            }
        };
        if redraw {
            let matrices = (0..rows)
                .flat_map(|_| self.log_std.iter())
                .map(|&ls| {
                    let eps: f64 = rng.sample(StandardNormal);
                    ((ls as f64).exp() * eps) as f32
                })
                .collect();
            self.noise = Some(ExplorationNoise { matrices, rows, steps: 0 });
        }
        let noise = self.noise.as_mut().expect("drawn above");
        noise.steps += 1;
        let mut actions = mean.to_vec();
        let per_row = latent_dim * act_dim;
        for ((a, z), e) in actions
            .chunks_exact_mut(act_dim)
            .zip(latent.chunks_exact(latent_dim))
            .zip(noise.matrices.chunks_exact(per_row))
        {
            for (&zj, e_row) in z.iter().zip(e.chunks_exact(act_dim)) {
                a.iter_mut().zip(e_row).for_each(|(a, &e)| *a += zj * e);
            }
        }
        let log_probs = self.log_prob(&actions, mean, latent);
        (actions, log_probs)
    }

    /// log π(a|s) of each row of `actions` under the rows of `mean` and `latent`.
    pub fn log_prob(&self, actions: &[f32], mean: &[f32], latent: &[f32]) -> Vec<f32> {
        let (act_dim, latent_dim) = (self.act_dim(), self.latent_dim);
        actions
            .chunks_exact(act_dim)
            .zip(mean.chunks_exact(act_dim))
            .zip(latent.chunks_exact(latent_dim))
            .map(|((a, mu), z)| {
                let mut lp = 0.0f64;
                for d in 0..act_dim {
                    let v = self.variance(z, d);
                    let dev = a[d] as f64 - mu[d] as f64;
                    lp += -0.5 * dev * dev / v - 0.5 * v.ln() - HALF_LOG_2PI;
                }
                lp as f32
            })
            .collect()
    }

    /// v_d = Σ_j z_j² σ_jd² + ε.
    fn variance(&self, z: &[f32], d: usize) -> f64 {
        let act_dim = self.act_dim();
        let sum: f64 = z
            .iter()
            .enumerate()
            .map(|(j, &zj)| {
                (zj as f64).powi(2) * (2.0 * self.log_std[j * act_dim + d] as f64).exp()
            })
            .sum();
        sum + SDE_EPSILON
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::tensor::{Device, TensorData};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use std::f64::consts::{E, PI};

    const LATENT: [f32; 6] = [0.5, -1.0, 0.0, 2.0, 0.3, -0.4]; // [2, 3]
    const LOG_STD: [f32; 6] = [-0.5, 0.2, 1.0, 0.0, -1.5, 0.4]; // [3, 2]
    const MEAN: [f32; 4] = [0.3, -1.2, 0.0, 2.0]; // [2, 2]
    const ACTIONS: [f32; 4] = [0.1, -1.0, 0.4, 1.0];

    /// v_d by hand, in f64.
    fn closed_form_variance(z: &[f32], d: usize) -> f64 {
        (0..3).map(|j| (z[j] as f64).powi(2) * (2.0 * LOG_STD[j * 2 + d] as f64).exp()).sum::<f64>()
            + SDE_EPSILON
    }

    fn tensor(v: &[f32], shape: [usize; 2]) -> Tensor<2> {
        Tensor::from_data(TensorData::new(v.to_vec(), shape), &Device::flex())
    }

    #[test]
    fn log_prob_and_entropy_match_closed_forms() {
        let dist = StateDependentGaussian::new(
            tensor(&MEAN, [2, 2]),
            tensor(&LATENT, [2, 3]),
            tensor(&LOG_STD, [3, 2]),
        );
        let got_lp: Vec<f32> =
            dist.log_prob(tensor(&ACTIONS, [2, 2])).into_data().try_into_vec().unwrap();
        let got_h: Vec<f32> = dist.entropy().into_data().try_into_vec().unwrap();
        let host = HostSde::new(LOG_STD.to_vec(), 3, None);
        let host_lp = host.log_prob(&ACTIONS, &MEAN, &LATENT);
        for row in 0..2 {
            let z = &LATENT[row * 3..row * 3 + 3];
            let (mut lp, mut h) = (0.0, 0.0);
            for d in 0..2 {
                let v = closed_form_variance(z, d);
                let dev = (ACTIONS[row * 2 + d] - MEAN[row * 2 + d]) as f64;
                lp += -dev * dev / (2.0 * v) - 0.5 * (2.0 * PI * v).ln();
                h += 0.5 * (2.0 * PI * E * v).ln();
            }
            assert!((got_lp[row] as f64 - lp).abs() < 1e-5, "row {row}: {} vs {lp}", got_lp[row]);
            assert!((host_lp[row] as f64 - lp).abs() < 1e-5, "row {row}: {} vs {lp}", host_lp[row]);
            assert!((got_h[row] as f64 - h).abs() < 1e-5, "row {row}: {} vs {h}", got_h[row]);
        }
    }

    /// The features enter the variance without gradient; σ gets d log π / d log σ_jd =
    /// Σ_d (dev²/v − 1) · z_j² σ_jd² / v, checked against that closed form.
    #[test]
    fn the_log_std_gradient_is_the_closed_form_and_features_get_none_through_the_variance() {
        let device = Device::flex().autodiff();
        let leaf = |v: &[f32], shape: [usize; 2]| {
            Tensor::<2>::from_data(TensorData::new(v.to_vec(), shape), &device).require_grad()
        };
        let (latent, log_std) = (leaf(&LATENT, [2, 3]), leaf(&LOG_STD, [3, 2]));
        let mean = Tensor::<2>::from_data(TensorData::new(MEAN.to_vec(), [2, 2]), &device);
        let actions = Tensor::<2>::from_data(TensorData::new(ACTIONS.to_vec(), [2, 2]), &device);
        let dist = StateDependentGaussian::new(mean, latent.clone(), log_std.clone());
        let grads = dist.log_prob(actions).sum().backward();
        assert!(latent.grad(&grads).is_none(), "the features take no gradient through v");
        let got: Vec<f32> = log_std.grad(&grads).unwrap().into_data().try_into_vec().unwrap();
        for j in 0..3 {
            for d in 0..2 {
                let want: f64 = (0..2)
                    .map(|row| {
                        let z = &LATENT[row * 3..row * 3 + 3];
                        let v = closed_form_variance(z, d);
                        let dev = (ACTIONS[row * 2 + d] - MEAN[row * 2 + d]) as f64;
                        let share = (z[j] as f64).powi(2) * (2.0 * LOG_STD[j * 2 + d] as f64).exp();
                        (dev * dev / v - 1.0) * share / v
                    })
                    .sum();
                let g = got[j * 2 + d] as f64;
                assert!((g - want).abs() < 1e-4 * (1.0 + want.abs()), "σ[{j},{d}]: {g} vs {want}");
            }
        }
    }

    /// Samples have the moments of N(μ, v) over fresh matrices; within a rollout the same
    /// features get the same noise until the sample frequency redraws E.
    #[test]
    fn samples_have_the_right_moments_and_the_noise_is_held() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let z = [0.8f32, -0.6, 1.1];
        let (mean, n) = ([0.25f32, -0.5], 20_000);
        let mut sums = [[0.0f64; 2]; 2];
        for _ in 0..n {
            let mut head = HostSde::new(LOG_STD.to_vec(), 3, None);
            let (a, lp) = head.sample(&mean, &z, &mut rng);
            assert!((lp[0] - head.log_prob(&a, &mean, &z)[0]).abs() < 1e-6);
            for d in 0..2 {
                let dev = (a[d] - mean[d]) as f64;
                sums[d][0] += dev;
                sums[d][1] += dev * dev;
            }
        }
        for (d, [s, s2]) in sums.iter().enumerate() {
            let v = closed_form_variance(&z, d);
            let (m, var) = (s / n as f64, s2 / n as f64);
            assert!(m.abs() < 5.0 * (v / n as f64).sqrt(), "dim {d}: mean {m}");
            assert!((var - v).abs() < 5.0 * v * (2.0 / n as f64).sqrt(), "dim {d}: {var} vs {v}");
        }
        // Held: the same features give the same action for 3 steps, then E is drawn again.
        let mut head = HostSde::new(LOG_STD.to_vec(), 3, Some(3));
        let actions: Vec<Vec<f32>> = (0..4).map(|_| head.sample(&mean, &z, &mut rng).0).collect();
        assert!(actions[0] == actions[1] && actions[1] == actions[2], "{actions:?}");
        assert_ne!(actions[2], actions[3]);
        // Once per rollout: held until the rows change (or the head is rebuilt by an update).
        let mut head = HostSde::new(LOG_STD.to_vec(), 3, None);
        let a1 = head.sample(&mean, &z, &mut rng).0;
        assert!((0..50).all(|_| head.sample(&mean, &z, &mut rng).0 == a1));
        // One matrix per row: two rows with the same features get different noise.
        let two = head.sample(&[mean, mean].concat(), &[z, z].concat(), &mut rng).0;
        assert_ne!(two[..2], two[2..]);
    }
}

//! The diagonal Gaussian policy distribution N(μ(s), diag(σ²)) with a state-independent σ.
//!
//! log π(a|s) = Σ_d [ −(a_d − μ_d)² / (2σ_d²) − log σ_d − ½ log 2π ]
//! H[π(·|s)]  = Σ_d [ ½ + ½ log 2π + log σ_d ]

use burn::tensor::Tensor;
use rand::Rng;
use rand_distr::StandardNormal;

/// ½ log 2π.
pub(super) const HALF_LOG_2PI: f64 = 0.918_938_533_204_672_7;

/// A batch of diagonal Gaussians sharing one log-std vector, as tensors (for the loss).
#[derive(Debug, Clone)]
pub struct DiagGaussian {
    /// `[batch, act_dim]` means.
    pub mean: Tensor<2>,
    /// `[act_dim]` log standard deviations.
    pub log_std: Tensor<1>,
}

impl DiagGaussian {
    /// # Shapes
    /// - `actions`: `[batch, act_dim]` → `[batch]`, summed over action dimensions.
    pub fn log_prob(&self, actions: Tensor<2>) -> Tensor<1> {
        let log_std = self.log_std.clone().unsqueeze_dim::<2>(0); // [1, act_dim]
        let inv_var = log_std.clone().mul_scalar(-2.0).exp();
        let z2 = (actions - self.mean.clone()).square() * inv_var; // [batch, act_dim]
        let per_dim = z2.mul_scalar(-0.5) - log_std - HALF_LOG_2PI;
        per_dim.sum_dim(1).squeeze_dim::<1>(1)
    }

    /// Entropy, the same for every state since σ does not depend on it: shape `[1]`.
    pub fn entropy(&self) -> Tensor<1> {
        let act_dim = self.log_std.dims()[0] as f64;
        self.log_std.clone().sum().add_scalar(act_dim * (0.5 + HALF_LOG_2PI))
    }

    /// The most likely action, μ: what deterministic evaluation plays.
    pub fn mode(&self) -> Tensor<2> {
        self.mean.clone()
    }
}

/// Host-side versions for rollouts, on `[n, act_dim]` row-major slices.
impl DiagGaussian {
    /// Draws `a = μ + σ·ε`, ε ~ N(0, I), for each row of `mean`; returns the actions and their
    /// log-probabilities.
    pub fn host_sample(mean: &[f32], log_std: &[f32], rng: &mut impl Rng) -> (Vec<f32>, Vec<f32>) {
        let act_dim = log_std.len();
        let mut actions = Vec::with_capacity(mean.len());
        let mut log_probs = Vec::with_capacity(mean.len() / act_dim);
        for row in mean.chunks(act_dim) {
            let mut lp = 0.0f64;
            for (&mu, &ls) in row.iter().zip(log_std) {
                let eps: f64 = rng.sample(StandardNormal);
                actions.push((mu as f64 + (ls as f64).exp() * eps) as f32);
                lp += -0.5 * eps * eps - ls as f64 - HALF_LOG_2PI;
            }
            log_probs.push(lp as f32);
        }
        (actions, log_probs)
    }

    /// log π(a|s) of each row of `actions` under the matching row of `mean`.
    pub fn host_log_prob(actions: &[f32], mean: &[f32], log_std: &[f32]) -> Vec<f32> {
        let act_dim = log_std.len();
        actions
            .chunks(act_dim)
            .zip(mean.chunks(act_dim))
            .map(|(a, mu)| {
                let mut lp = 0.0f64;
                for ((&a, &mu), &ls) in a.iter().zip(mu).zip(log_std) {
                    let z = (a as f64 - mu as f64) / (ls as f64).exp();
                    lp += -0.5 * z * z - ls as f64 - HALF_LOG_2PI;
                }
                lp as f32
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::tensor::{Device, TensorData};
    use rand::SeedableRng;

    fn closed_form_log_prob(a: &[f64], mu: &[f64], log_std: &[f64]) -> f64 {
        a.iter()
            .zip(mu)
            .zip(log_std)
            .map(|((a, m), s)| {
                let var = (2.0 * s).exp();
                -(a - m).powi(2) / (2.0 * var) - 0.5 * (2.0 * std::f64::consts::PI * var).ln()
            })
            .sum()
    }

    #[test]
    fn log_prob_and_entropy_match_closed_forms() {
        let device = Device::flex();
        let mu = [0.3, -1.2, 0.0, 2.0, 0.5, -0.7];
        let a = [0.1, -1.0, 0.4, 1.0, 0.5, 0.0];
        let log_std = [-0.5, 0.2, 1.0];
        let dist = DiagGaussian {
            mean: Tensor::from_data(
                TensorData::new(mu.map(|v| v as f32).to_vec(), [2, 3]),
                &device,
            ),
            log_std: Tensor::from_data(
                TensorData::new(log_std.map(|v| v as f32).to_vec(), [3]),
                &device,
            ),
        };
        let actions =
            Tensor::from_data(TensorData::new(a.map(|v| v as f32).to_vec(), [2, 3]), &device);
        let got: Vec<f32> = dist.log_prob(actions).into_data().try_into_vec().unwrap();
        for row in 0..2 {
            let want =
                closed_form_log_prob(&a[row * 3..row * 3 + 3], &mu[row * 3..row * 3 + 3], &log_std);
            assert!((got[row] as f64 - want).abs() < 1e-5, "row {row}: {} vs {want}", got[row]);
        }
        // H = ½ Σ log(2πe σ²)
        let want_h: f64 = log_std
            .iter()
            .map(|s| {
                0.5 * (2.0 * std::f64::consts::PI * std::f64::consts::E * (2.0 * s).exp()).ln()
            })
            .sum();
        let got_h: f32 = dist.entropy().into_scalar();
        assert!((got_h as f64 - want_h).abs() < 1e-5, "{got_h} vs {want_h}");
    }

    #[test]
    fn host_sample_log_prob_matches_closed_form() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mean = [0.5f32, -0.25];
        let log_std = [-1.0f32, 0.3];
        let (a, lp) = DiagGaussian::host_sample(&mean, &log_std, &mut rng);
        assert!((DiagGaussian::host_log_prob(&a, &mean, &log_std)[0] - lp[0]).abs() < 1e-5);
        let want = closed_form_log_prob(
            &[a[0] as f64, a[1] as f64],
            &[0.5, -0.25],
            &[-1.0, 0.3f32 as f64],
        );
        assert!((lp[0] as f64 - want).abs() < 1e-4, "{} vs {want}", lp[0]);
    }

    #[test]
    fn host_samples_have_the_right_moments() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let n = 20_000;
        let mean = vec![1.5f32; n];
        let (a, _) = DiagGaussian::host_sample(&mean, &[-0.5], &mut rng);
        let m = a.iter().map(|&x| x as f64).sum::<f64>() / n as f64;
        let v = a.iter().map(|&x| (x as f64 - m).powi(2)).sum::<f64>() / n as f64;
        let sd = (-0.5f64).exp();
        // 5 standard errors of the mean and of the variance.
        assert!((m - 1.5).abs() < 5.0 * sd / (n as f64).sqrt(), "mean {m}");
        assert!((v - sd * sd).abs() < 5.0 * sd * sd * (2.0 / n as f64).sqrt(), "var {v}");
    }
}

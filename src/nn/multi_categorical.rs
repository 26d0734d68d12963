//! The product of independent categoricals for a MultiDiscrete action space `nvec = [n_1, ..., n_k]`,
//! from one logits tensor split per component, with an optional action mask.
//!
//! log π(a|s) = Σ_i log π_i(a_i|s),  H[π(·|s)] = Σ_i H[π_i(·|s)]

use burn::tensor::{Bool, Int, Tensor, TensorData};
use rand::Rng;

use super::categorical::{
    Categorical, CategoricalError, draw_rows, host_log_prob_rows, host_mode_rows, host_sample_rows,
};

/// A batch of products of `k` categoricals, as tensors (for the loss).
#[derive(Debug, Clone)]
pub struct MultiCategorical {
    nvec: Vec<usize>,
    components: Vec<Categorical>,
}

impl MultiCategorical {
    /// Component `i` is the categorical of columns `n_1 + ... + n_{i-1} ..` (`n_i` of them) of
    /// `logits`, under the same columns of `mask`. Checking the mask reads it back to the host.
    ///
    /// # Shapes
    /// - `logits`: `[batch, Σ n_i]`
    /// - `mask`: `[batch, Σ n_i]`, `true` = allowed
    ///
    /// # Errors
    /// [`CategoricalError::NothingAllowed`] naming the first row and component whose mask
    /// allows nothing; [`CategoricalError::Shape`] if `nvec` is empty, holds a 0, or does not
    /// sum to the logits' width, or if the mask's shape differs from the logits'.
    pub fn new(
        logits: Tensor<2>,
        nvec: &[usize],
        mask: Option<Tensor<2, Bool>>,
    ) -> Result<Self, CategoricalError> {
        let dims = logits.dims();
        if nvec.is_empty() || nvec.contains(&0) || nvec.iter().sum::<usize>() != dims[1] {
            return Err(CategoricalError::Shape(format!("nvec {nvec:?} for logits {dims:?}")));
        }
        if let Some(mask) = &mask
            && mask.dims() != dims
        {
            let detail = format!("mask {:?} for logits {dims:?}", mask.dims());
            return Err(CategoricalError::Shape(detail));
        }
        let logits = logits.split_with_sizes(nvec.to_vec(), 1);
        let masks = match mask {
            Some(mask) => mask.split_with_sizes(nvec.to_vec(), 1).into_iter().map(Some).collect(),
            None => vec![None; nvec.len()],
        };
        let components = logits
            .into_iter()
            .zip(masks)
            .enumerate()
            .map(|(i, (logits, mask))| Categorical::component(logits, mask, i))
            .collect::<Result<_, _>>()?;
        Ok(MultiCategorical { nvec: nvec.to_vec(), components })
    }

    /// The components, in order.
    pub fn components(&self) -> &[Categorical] {
        &self.components
    }

    /// Σ_i log π_i(a_i|s): −∞ if any component's action is masked.
    ///
    /// # Shapes
    /// - `actions`: Int `[batch, k]`, column i in `0..n_i` → `[batch]`
    pub fn log_prob(&self, actions: Tensor<2, Int>) -> Tensor<1> {
        self.sum_over_components(|i, c| {
            c.log_prob(actions.clone().narrow(1, i, 1).squeeze_dim::<1>(1))
        })
    }

    /// Σ_i H(π_i) per state.
    ///
    /// # Shapes
    /// - → `[batch]`
    pub fn entropy(&self) -> Tensor<1> {
        self.sum_over_components(|_, c| c.entropy())
    }

    /// Each component's mode (ties to the lowest index, never masked).
    ///
    /// # Shapes
    /// - → Int `[batch, k]`
    pub fn mode(&self) -> Tensor<2, Int> {
        let modes = self.components.iter().map(|c| c.mode().unsqueeze_dim::<2>(1)).collect();
        Tensor::cat(modes, 1)
    }

    /// One action per component per row, by inverse CDF on a host copy of the probabilities with
    /// one uniform of `rng` per component, row by row: the same RNG state gives the same actions.
    ///
    /// # Shapes
    /// - → Int `[batch, k]`
    pub fn sample(&self, rng: &mut impl Rng) -> Tensor<2, Int> {
        let probs = Tensor::cat(self.components.iter().map(Categorical::probs).collect(), 1);
        let [batch, _] = probs.dims();
        let device = probs.device();
        let probs: Vec<f32> = probs.into_data().try_into_vec().expect("f32 probabilities");
        let actions = draw_rows(&probs, &self.nvec, rng);
        Tensor::from_data(TensorData::new(actions, [batch, self.nvec.len()]), &device)
    }

    fn sum_over_components(&self, f: impl Fn(usize, &Categorical) -> Tensor<1>) -> Tensor<1> {
        let mut terms = self.components.iter().enumerate().map(|(i, c)| f(i, c));
        let first = terms.next().expect("at least one component");
        terms.fold(first, |sum, term| sum + term)
    }
}

/// Host-side versions for rollouts, on `[rows, Σ n_i]` row-major slices of logits (and of the
/// mask, `true` = allowed); actions are `[rows, k]`.
impl MultiCategorical {
    /// Draws each component's action by inverse CDF, one uniform of `rng` per component, row by
    /// row; returns the actions and their log-probabilities (summed over components).
    pub fn host_sample(
        logits: &[f32],
        nvec: &[usize],
        mask: Option<&[bool]>,
        rng: &mut impl Rng,
    ) -> Result<(Vec<i64>, Vec<f32>), CategoricalError> {
        host_sample_rows(logits, nvec, mask, rng)
    }

    /// log π(a|s) of each row's actions (−∞ if any is masked).
    pub fn host_log_prob(
        actions: &[i64],
        logits: &[f32],
        nvec: &[usize],
        mask: Option<&[bool]>,
    ) -> Result<Vec<f32>, CategoricalError> {
        host_log_prob_rows(actions, logits, nvec, mask)
    }

    /// Each row's per-component modes (ties to the lowest index, never masked).
    pub fn host_mode(
        logits: &[f32],
        nvec: &[usize],
        mask: Option<&[bool]>,
    ) -> Result<Vec<i64>, CategoricalError> {
        host_mode_rows(logits, nvec, mask)
    }
}

#[cfg(test)]
mod tests {
    use super::super::categorical::testing::*;
    use super::*;
    use burn::tensor::Device;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    const NVEC: [usize; 3] = [3, 2, 4];
    const ROWS: usize = 3;

    fn logits() -> Vec<f32> {
        (0..ROWS * 9).map(|k| 1.3 * (k as f32 * 0.71).sin()).collect()
    }

    /// Row 1 allows one action of component 1; row 2 masks the largest logit of component 0.
    fn mask() -> Vec<bool> {
        let mut mask = vec![true; ROWS * 9];
        mask[9 + 3] = false;
        mask[18 + 1] = false;
        mask[18 + 7] = false;
        mask
    }

    /// Column `start..start + n` of a `[ROWS, 9]` row-major slice.
    fn columns<T: Copy>(v: &[T], start: usize, n: usize) -> Vec<T> {
        v.chunks(9).flat_map(|row| row[start..start + n].to_vec()).collect()
    }

    /// The product's log-prob, entropy and mode against separate Categoricals on the columns of
    /// each component, with and without the mask; the host versions agree with the tensors.
    #[test]
    fn equals_the_sum_of_independent_categoricals() {
        let device = Device::flex();
        let (z, m) = (logits(), mask());
        let actions = [2i64, 1, 3, 0, 1, 1, 2, 1, 3]; // all allowed
        for mask in [None, Some(&m[..])] {
            let product = MultiCategorical::new(
                float2(&z, [ROWS, 9], &device),
                &NVEC,
                mask.map(|m| bool2(m, [ROWS, 9], &device)),
            )
            .unwrap();
            let (mut want_lp, mut want_h) = (vec![0.0f32; ROWS], vec![0.0f32; ROWS]);
            let mut want_mode = vec![0i64; ROWS * 3];
            let mut start = 0;
            for (i, &n) in NVEC.iter().enumerate() {
                let comp_mask = mask.map(|m| bool2(&columns(m, start, n), [ROWS, n], &device));
                let logits = float2(&columns(&z, start, n), [ROWS, n], &device);
                let single = Categorical::new(logits, comp_mask).unwrap();
                let a: Vec<i64> = (0..ROWS).map(|r| actions[r * 3 + i]).collect();
                let lp = host(single.log_prob(ints(&a, [ROWS], &device)));
                let h = host(single.entropy());
                for r in 0..ROWS {
                    want_lp[r] += lp[r];
                    want_h[r] += h[r];
                    want_mode[r * 3 + i] = host_ints(single.mode())[r];
                }
                start += n;
            }
            let got_lp = host(product.log_prob(ints(&actions, [ROWS, 3], &device)));
            let close = |a: &[f32], b: &[f32]| a.iter().zip(b).all(|(a, b)| (a - b).abs() < 1e-6);
            assert!(close(&got_lp, &want_lp), "log_prob {got_lp:?} vs {want_lp:?}");
            let got_h = host(product.entropy());
            assert!(close(&got_h, &want_h), "entropy {got_h:?} vs {want_h:?}");
            assert_eq!(host_ints(product.mode()), want_mode);
            let host_lp = MultiCategorical::host_log_prob(&actions, &z, &NVEC, mask).unwrap();
            assert!(close(&host_lp, &want_lp), "host log_prob {host_lp:?} vs {want_lp:?}");
            assert_eq!(MultiCategorical::host_mode(&z, &NVEC, mask).unwrap(), want_mode);
        }
        // Row 2, component 0 plays its masked action 1: −∞.
        let masked = [0i64, 0, 0, 0, 1, 0, 1, 0, 0];
        let lp = MultiCategorical::host_log_prob(&masked, &z, &NVEC, Some(&m)).unwrap();
        assert_eq!(lp[2], f32::NEG_INFINITY);
        assert!(lp[0].is_finite() && lp[1].is_finite());
    }

    #[test]
    fn the_log_prob_gradient_is_one_hot_minus_softmax_per_component() {
        let device = Device::flex().autodiff();
        let (z, m) = (logits(), mask());
        let x = float2(&z, [ROWS, 9], &device).require_grad();
        let product =
            MultiCategorical::new(x.clone(), &NVEC, Some(bool2(&m, [ROWS, 9], &device))).unwrap();
        let actions = [2i64, 1, 3, 0, 1, 1, 2, 1, 3]; // all allowed
        let loss = product.log_prob(ints(&actions, [ROWS, 3], &device)) + product.entropy();
        let grad = host(x.grad(&loss.sum().backward()).unwrap());
        assert!(grad.iter().all(|g| g.is_finite()), "{grad:?}");
        for (k, &allowed) in m.iter().enumerate() {
            if !allowed {
                assert_eq!(grad[k], 0.0, "masked logit {k}");
            }
        }
        // Row 1's component 1 allows one action: log π = H = 0 whatever its logits.
        assert_eq!(&grad[9 + 3..9 + 5], &[0.0, 0.0]);
    }

    #[test]
    fn a_component_allowing_nothing_is_an_error_naming_row_and_component() {
        let device = Device::flex();
        let z = logits();
        let mut m = mask();
        m[18 + 5..18 + 9].fill(false);
        let want = CategoricalError::NothingAllowed { row: 2, component: 2 };
        let got = MultiCategorical::new(
            float2(&z, [ROWS, 9], &device),
            &NVEC,
            Some(bool2(&m, [ROWS, 9], &device)),
        );
        assert_eq!(got.unwrap_err(), want);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        assert_eq!(MultiCategorical::host_sample(&z, &NVEC, Some(&m), &mut rng).unwrap_err(), want);
        for nvec in [&[3, 2, 3][..], &[], &[3, 0, 2, 4]] {
            let got = MultiCategorical::new(float2(&z, [ROWS, 9], &device), nvec, None);
            assert!(matches!(got, Err(CategoricalError::Shape(_))), "nvec {nvec:?}");
            let host = MultiCategorical::host_mode(&z, nvec, None);
            assert!(matches!(host, Err(CategoricalError::Shape(_))), "host, nvec {nvec:?}");
        }
    }

    /// Sampling: deterministic per seed, never a masked action, and the host's log-probs are
    /// those of its actions; per-component marginals over many rows match (χ² 99.9% bounds).
    #[test]
    fn samples_are_deterministic_masked_and_well_distributed() {
        let device = Device::flex();
        let reps = 4000;
        let z: Vec<f32> = logits().into_iter().cycle().take(reps * ROWS * 9).collect();
        let m: Vec<bool> = mask().into_iter().cycle().take(reps * ROWS * 9).collect();
        let product = MultiCategorical::new(
            float2(&z, [reps * ROWS, 9], &device),
            &NVEC,
            Some(bool2(&m, [reps * ROWS, 9], &device)),
        )
        .unwrap();
        let draw = |seed| host_ints(product.sample(&mut ChaCha8Rng::seed_from_u64(seed)));
        let tensor_draws = draw(7);
        assert_eq!(tensor_draws, draw(7));
        assert_ne!(tensor_draws, draw(8));
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let (host_draws, host_lp) =
            MultiCategorical::host_sample(&z, &NVEC, Some(&m), &mut rng).unwrap();
        let want = MultiCategorical::host_log_prob(&host_draws, &z, &NVEC, Some(&m)).unwrap();
        assert_eq!(host_lp, want);
        let probs = host(product.components()[0].probs());
        for draws in [&tensor_draws, &host_draws] {
            // Component 0 of row 2 (every third row): probabilities from its own Categorical.
            let mut counts = [0usize; 3];
            for r in (2..reps * ROWS).step_by(ROWS) {
                assert!(m[r * 9 + draws[r * 3] as usize], "masked action drawn in row {r}");
                counts[draws[r * 3] as usize] += 1;
            }
            assert_eq!(counts[1], 0);
            let p = [probs[2 * 3] as f64, probs[2 * 3 + 2] as f64];
            let chi2: f64 = [counts[0], counts[2]]
                .iter()
                .zip(p)
                .map(|(&c, p)| (c as f64 - reps as f64 * p).powi(2) / (reps as f64 * p))
                .sum();
            assert!(chi2 < 10.83, "χ² {chi2} (1 degree of freedom)");
        }
    }
}

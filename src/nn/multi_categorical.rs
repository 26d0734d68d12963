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
        if nvec.is_empty() || nvec.iter().sum::<usize>() != dims[1] {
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

    /// Σ_i H[π_i] per state.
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

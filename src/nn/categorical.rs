//! The categorical policy distribution over logits, with an optional action mask: as tensors for
//! the loss, and sampled on the host for rollouts. Also the host-side row code that
//! [`MultiCategorical`](super::MultiCategorical) shares.
//!
//! log π(a|s) = z_a − log Σ_b exp z_b   (log-softmax, never the log of a softmax)
//! H[π(·|s)]  = −Σ_a p_a log p_a
//!
//! A masked action (mask `false`) has its logit replaced by [`MASKED_LOGIT`] before the softmax,
//! as sb3-contrib's MaskableCategorical: its probability is exactly 0, it is never the mode, its
//! term of the entropy is 0 and its log-probability is −∞.

use burn::tensor::activation::log_softmax;
use burn::tensor::{Bool, Int, Tensor, TensorData};
use rand::Rng;

/// The logit a masked action gets. Finite, so that 0 · log p stays 0 and gradients stay finite
/// (−∞ would give 0 · −∞ = NaN); low enough that its exp is exactly 0 in f32 next to any allowed
/// logit above −1e8 + 104.
pub const MASKED_LOGIT: f32 = -1e8;

/// Why a categorical distribution could not be built or sampled.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum CategoricalError {
    /// Row `row` of the batch allows no action of component `component` (always 0 for a
    /// [`Categorical`]): its distribution would be undefined.
    NothingAllowed { row: usize, component: usize },
    /// The logits, the mask, the actions or `nvec` do not fit together.
    Shape(String),
}

impl std::fmt::Display for CategoricalError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CategoricalError::NothingAllowed { row, component } => {
                write!(f, "row {row} of the action mask allows no action (component {component})")
            }
            CategoricalError::Shape(detail) => write!(f, "categorical distribution: {detail}"),
        }
    }
}

impl std::error::Error for CategoricalError {}

/// A batch of categorical distributions over `n` actions, as tensors (for the loss).
#[derive(Debug, Clone)]
pub struct Categorical {
    /// `[batch, n]` normalised log-probabilities of the (masked) logits.
    log_probs: Tensor<2>,
    /// `[batch, n]`, `true` where the action is masked out (the mask's complement).
    masked_out: Option<Tensor<2, Bool>>,
}

impl Categorical {
    /// The distributions softmax(`logits`), restricted to the actions `mask` allows.
    ///
    /// Checking the mask reads it back to the host (one sync).
    ///
    /// # Shapes
    /// - `logits`: `[batch, n]`, n ≥ 1
    /// - `mask`: `[batch, n]`, `true` = allowed
    ///
    /// # Errors
    /// [`CategoricalError::NothingAllowed`] naming the first row whose mask allows nothing;
    /// [`CategoricalError::Shape`] if n = 0 or the mask's shape differs from the logits'.
    pub fn new(logits: Tensor<2>, mask: Option<Tensor<2, Bool>>) -> Result<Self, CategoricalError> {
        Self::component(logits, mask, 0)
    }

    /// [`Categorical::new`] for component `component` of a product (named in errors).
    pub(super) fn component(
        logits: Tensor<2>,
        mask: Option<Tensor<2, Bool>>,
        component: usize,
    ) -> Result<Self, CategoricalError> {
        let dims = logits.dims();
        if dims[1] == 0 {
            return Err(CategoricalError::Shape(format!("component {component} has no actions")));
        }
        let Some(mask) = mask else {
            return Ok(Categorical { log_probs: log_softmax(logits, 1), masked_out: None });
        };
        if mask.dims() != dims {
            return Err(CategoricalError::Shape(format!(
                "mask {:?} for logits {dims:?} (component {component})",
                mask.dims()
            )));
        }
        let allowed: Vec<bool> =
            mask.clone().any_dim(1).into_data().try_into_vec_as().expect("a bool mask");
        if let Some(row) = allowed.iter().position(|&any| !any) {
            return Err(CategoricalError::NothingAllowed { row, component });
        }
        let masked_out = mask.bool_not();
        let logits = logits.mask_fill(masked_out.clone(), MASKED_LOGIT);
        Ok(Categorical { log_probs: log_softmax(logits, 1), masked_out: Some(masked_out) })
    }

    /// log π(a|s): −∞ for a masked action.
    ///
    /// # Shapes
    /// - `actions`: Int `[batch]`, each in `0..n` → `[batch]`
    pub fn log_prob(&self, actions: Tensor<1, Int>) -> Tensor<1> {
        let index = actions.unsqueeze_dim::<2>(1); // [batch, 1]
        let log_prob = self.log_probs.clone().gather(1, index.clone());
        let log_prob = match &self.masked_out {
            None => log_prob,
            // MASKED_LOGIT − log Σ exp would be a finite lie; the true value is −∞.
            Some(out) => log_prob.mask_fill(out.clone().gather(1, index), f32::NEG_INFINITY),
        };
        log_prob.squeeze_dim::<1>(1)
    }

    /// H = −Σ p log p per state; masked actions add exactly 0.
    ///
    /// # Shapes
    /// - → `[batch]`
    pub fn entropy(&self) -> Tensor<1> {
        let p_log_p = self.probs() * self.log_probs.clone();
        let p_log_p = match &self.masked_out {
            None => p_log_p,
            Some(out) => p_log_p.mask_fill(out.clone(), 0.0),
        };
        p_log_p.sum_dim(1).squeeze_dim::<1>(1).neg()
    }

    /// The most likely action (argmax, ties to the lowest index; never a masked action): what
    /// deterministic evaluation plays.
    ///
    /// # Shapes
    /// - → Int `[batch]`
    pub fn mode(&self) -> Tensor<1, Int> {
        self.log_probs.clone().argmax(1).squeeze_dim::<1>(1)
    }

    /// Probabilities, exactly 0 where masked.
    ///
    /// # Shapes
    /// - → `[batch, n]`
    pub fn probs(&self) -> Tensor<2> {
        let probs = self.log_probs.clone().exp();
        match &self.masked_out {
            None => probs,
            Some(out) => probs.mask_fill(out.clone(), 0.0),
        }
    }

    /// Normalised log-probabilities (≈ [`MASKED_LOGIT`] where masked; [`Categorical::log_prob`]
    /// says −∞).
    ///
    /// # Shapes
    /// - → `[batch, n]`
    pub fn log_probs(&self) -> Tensor<2> {
        self.log_probs.clone()
    }

    /// One action per row, drawn by inverse CDF on a host copy of the probabilities with one
    /// uniform of `rng` per row, in row order: the same RNG state gives the same actions.
    ///
    /// # Shapes
    /// - → Int `[batch]`
    pub fn sample(&self, rng: &mut impl Rng) -> Tensor<1, Int> {
        let probs = self.probs();
        let [batch, n] = probs.dims();
        let device = probs.device();
        let probs: Vec<f32> = probs.into_data().try_into_vec().expect("f32 probabilities");
        let actions = draw_rows(&probs, &[n], rng);
        Tensor::from_data(TensorData::new(actions, [batch]), &device)
    }
}

/// Host-side versions for rollouts, on `[rows, n]` row-major slices of logits (and of the mask,
/// `true` = allowed).
impl Categorical {
    /// Draws one action per row by inverse CDF of softmax(logits), one uniform of `rng` per row;
    /// returns the actions and their log-probabilities.
    pub fn host_sample(
        logits: &[f32],
        n: usize,
        mask: Option<&[bool]>,
        rng: &mut impl Rng,
    ) -> Result<(Vec<i64>, Vec<f32>), CategoricalError> {
        host_sample_rows(logits, &[n], mask, rng)
    }

    /// log π(a|s) of each row's action (−∞ if masked).
    pub fn host_log_prob(
        actions: &[i64],
        logits: &[f32],
        n: usize,
        mask: Option<&[bool]>,
    ) -> Result<Vec<f32>, CategoricalError> {
        host_log_prob_rows(actions, logits, &[n], mask)
    }

    /// The most likely action of each row (ties to the lowest index, never masked).
    pub fn host_mode(
        logits: &[f32],
        n: usize,
        mask: Option<&[bool]>,
    ) -> Result<Vec<i64>, CategoricalError> {
        host_mode_rows(logits, &[n], mask)
    }
}

/// Rows of components: row `r` of a product over `nvec` is `logits[r·Σn..(r+1)·Σn]`, one segment
/// of `nvec[i]` logits per component. A single categorical is the product with `nvec = [n]`.
/// Yields each row's per-component log-probabilities in f64.
fn log_prob_segments<'a>(
    logits: &'a [f32],
    nvec: &'a [usize],
    mask: Option<&'a [bool]>,
) -> Result<impl Iterator<Item = Result<Vec<Vec<f64>>, CategoricalError>> + 'a, CategoricalError> {
    let width: usize = nvec.iter().sum();
    if nvec.is_empty() || nvec.contains(&0) || !logits.len().is_multiple_of(width) {
        return Err(CategoricalError::Shape(format!("{} logits for nvec {nvec:?}", logits.len())));
    }
    if let Some(mask) = mask
        && mask.len() != logits.len()
    {
        let detail = format!("mask of {} entries for {} logits", mask.len(), logits.len());
        return Err(CategoricalError::Shape(detail));
    }
    Ok(logits.chunks(width).enumerate().map(move |(row, z)| {
        let mut start = 0;
        let mut out = Vec::with_capacity(nvec.len());
        for (component, &n) in nvec.iter().enumerate() {
            let m = mask.map(|m| &m[row * width + start..row * width + start + n]);
            let lp = host_log_softmax(&z[start..start + n], m)
                .ok_or(CategoricalError::NothingAllowed { row, component })?;
            out.push(lp);
            start += n;
        }
        Ok(out)
    }))
}

/// log-softmax of one segment in f64, −∞ where masked; `None` if the mask allows nothing.
fn host_log_softmax(z: &[f32], mask: Option<&[bool]>) -> Option<Vec<f64>> {
    let allowed = |i: usize| mask.is_none_or(|m| m[i]);
    let max = (0..z.len()).filter(|&i| allowed(i)).map(|i| z[i] as f64).reduce(f64::max)?;
    let sum: f64 = (0..z.len()).filter(|&i| allowed(i)).map(|i| (z[i] as f64 - max).exp()).sum();
    let log_sum = max + sum.ln();
    Some(
        (0..z.len())
            .map(|i| if allowed(i) { z[i] as f64 - log_sum } else { f64::NEG_INFINITY })
            .collect(),
    )
}

/// Inverse CDF: the first index whose cumulative probability exceeds `u` ∈ [0, 1). An action of
/// probability 0 adds nothing to the sum, so it is never the first to exceed `u`. If rounding
/// leaves the total below `u`, the last action of nonzero probability.
fn inverse_cdf(probs: impl Iterator<Item = f64>, u: f64) -> usize {
    let mut cumulative = 0.0;
    let mut last_possible = 0;
    for (i, p) in probs.enumerate() {
        if p > 0.0 {
            cumulative += p;
            last_possible = i;
            if u < cumulative {
                return i;
            }
        }
    }
    last_possible
}

/// One draw per component per row (row-major, components in order) from `[rows, Σn]`
/// probabilities.
pub(super) fn draw_rows(probs: &[f32], nvec: &[usize], rng: &mut impl Rng) -> Vec<i64> {
    let width: usize = nvec.iter().sum();
    let mut actions = Vec::with_capacity(probs.len() / width * nvec.len());
    for row in probs.chunks(width) {
        let mut start = 0;
        for &n in nvec {
            let u: f64 = rng.random();
            let segment = row[start..start + n].iter().map(|&p| p as f64);
            actions.push(inverse_cdf(segment, u) as i64);
            start += n;
        }
    }
    actions
}

/// Host sampling over `[rows, Σn]` logits: actions `[rows, k]` and their log-probabilities
/// `[rows]` (summed over components).
pub(super) fn host_sample_rows(
    logits: &[f32],
    nvec: &[usize],
    mask: Option<&[bool]>,
    rng: &mut impl Rng,
) -> Result<(Vec<i64>, Vec<f32>), CategoricalError> {
    let mut actions = Vec::new();
    let mut log_probs = Vec::new();
    for row in log_prob_segments(logits, nvec, mask)? {
        let mut total = 0.0;
        for lp in row? {
            let u: f64 = rng.random();
            let a = inverse_cdf(lp.iter().map(|l| l.exp()), u);
            actions.push(a as i64);
            total += lp[a];
        }
        log_probs.push(total as f32);
    }
    Ok((actions, log_probs))
}

/// Host log-probabilities `[rows]` of actions `[rows, k]`, summed over components.
pub(super) fn host_log_prob_rows(
    actions: &[i64],
    logits: &[f32],
    nvec: &[usize],
    mask: Option<&[bool]>,
) -> Result<Vec<f32>, CategoricalError> {
    let k = nvec.len();
    let width: usize = nvec.iter().sum();
    if actions.len() * width != logits.len() * k {
        let detail =
            format!("{} actions for {} logits of nvec {nvec:?}", actions.len(), logits.len());
        return Err(CategoricalError::Shape(detail));
    }
    let rows = log_prob_segments(logits, nvec, mask)?;
    let mut out = Vec::new();
    for (r, row) in rows.enumerate() {
        let row = row?;
        let mut total = 0.0;
        for (component, lp) in row.iter().enumerate() {
            let a = actions[r * k + component];
            let Some(&l) = usize::try_from(a).ok().and_then(|a| lp.get(a)) else {
                let detail = format!("action {a} of row {r}, component {component}");
                return Err(CategoricalError::Shape(detail));
            };
            total += l;
        }
        out.push(total as f32);
    }
    Ok(out)
}

/// Host modes `[rows, k]`: per component the first index of the largest log-probability.
pub(super) fn host_mode_rows(
    logits: &[f32],
    nvec: &[usize],
    mask: Option<&[bool]>,
) -> Result<Vec<i64>, CategoricalError> {
    let mut modes = Vec::new();
    for row in log_prob_segments(logits, nvec, mask)? {
        for lp in row? {
            let mut best = 0;
            for (i, &l) in lp.iter().enumerate() {
                if l > lp[best] {
                    best = i;
                }
            }
            modes.push(best as i64);
        }
    }
    Ok(modes)
}

/// Test helpers shared with the product's tests: tensors from slices, and back.
#[cfg(test)]
pub mod testing {
    use super::*;
    use burn::tensor::Device;

    pub fn float2(values: &[f32], shape: [usize; 2], device: &Device) -> Tensor<2> {
        Tensor::from_data(TensorData::new(values.to_vec(), shape), device)
    }

    pub fn bool2(values: &[bool], shape: [usize; 2], device: &Device) -> Tensor<2, Bool> {
        Tensor::from_data(TensorData::new(values.to_vec(), shape), device)
    }

    pub fn ints<const D: usize>(
        values: &[i64],
        shape: [usize; D],
        device: &Device,
    ) -> Tensor<D, Int> {
        Tensor::from_data(TensorData::new(values.to_vec(), shape), device)
    }

    pub fn host<const D: usize>(t: Tensor<D>) -> Vec<f32> {
        t.into_data().try_into_vec_as().unwrap()
    }

    pub fn host_ints<const D: usize>(t: Tensor<D, Int>) -> Vec<i64> {
        t.into_data().try_into_vec_as().unwrap()
    }
}

#[cfg(test)]
mod tests {
    use super::testing::*;
    use super::*;
    use burn::tensor::Device;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// Closed-form log-softmax of one row, in f64, −∞ where masked.
    fn closed_log_probs(z: &[f64], allowed: &[bool]) -> Vec<f64> {
        let sum: f64 = z.iter().zip(allowed).filter(|(_, a)| **a).map(|(z, _)| z.exp()).sum();
        z.iter()
            .zip(allowed)
            .map(|(z, &a)| if a { (z.exp() / sum).ln() } else { f64::NEG_INFINITY })
            .collect()
    }

    fn closed_entropy(lp: &[f64]) -> f64 {
        -lp.iter().filter(|l| l.is_finite()).map(|l| l.exp() * l).sum::<f64>()
    }

    fn assert_close(got: &[f32], want: &[f64], tol: f64, what: &str) {
        assert_eq!(got.len(), want.len(), "{what}");
        for (i, (&g, &w)) in got.iter().zip(want).enumerate() {
            let ok = if w.is_finite() { (g as f64 - w).abs() < tol } else { g as f64 == w };
            assert!(ok, "{what}[{i}]: {g} vs {w}");
        }
    }

    fn dist(
        logits: &[f32],
        shape: [usize; 2],
        mask: Option<&[bool]>,
        device: &Device,
    ) -> Categorical {
        let mask = mask.map(|m| bool2(m, shape, device));
        Categorical::new(float2(logits, shape, device), mask).unwrap()
    }

    /// ∂/∂z of Σ_rows f(π_z), through burn's autodiff.
    fn autodiff_grad(
        f: &dyn Fn(&Categorical) -> Tensor<1>,
        logits: &[f32],
        shape: [usize; 2],
        mask: Option<&[bool]>,
    ) -> Vec<f32> {
        let device = Device::flex().autodiff();
        let z = float2(logits, shape, &device).require_grad();
        let mask = mask.map(|m| bool2(m, shape, &device));
        let grads = f(&Categorical::new(z.clone(), mask).unwrap()).sum().backward();
        host(z.grad(&grads).unwrap())
    }

    /// Central finite differences of Σ_rows f(π_z), step 1e-2 (truncation error ~1e-5 for these
    /// smooth functions of O(1) logits, f32 rounding ~1e-5).
    fn finite_diff_grad(
        f: &dyn Fn(&Categorical) -> Tensor<1>,
        logits: &[f32],
        shape: [usize; 2],
        mask: Option<&[bool]>,
    ) -> Vec<f64> {
        let device = Device::flex();
        let eps = 1e-2f32;
        let value = |z: &[f32]| host(f(&dist(z, shape, mask, &device)).sum())[0] as f64;
        (0..logits.len())
            .map(|i| {
                let (mut up, mut down) = (logits.to_vec(), logits.to_vec());
                up[i] += eps;
                down[i] -= eps;
                (value(&up) - value(&down)) / (2.0 * eps as f64)
            })
            .collect()
    }

    #[test]
    fn log_prob_entropy_and_probs_match_closed_forms() {
        let device = Device::flex();
        let (ln2, ln3) = (2f64.ln(), 3f64.ln());
        // Row 0: probs 1/6, 2/6, 3/6. Row 2 overflows exp in f32: only a log-softmax survives.
        let z = [0.0, ln2, ln3, 1.5, -0.5, 0.25, 1000.0, 1001.0, 999.0];
        let logits: Vec<f32> = z.iter().map(|&v| v as f32).collect();
        let d = dist(&logits, [3, 3], None, &device);
        let all = [true; 3];
        let want_rows = [
            closed_log_probs(&z[0..3], &all),
            closed_log_probs(&z[3..6], &all),
            closed_log_probs(&[1.0, 2.0, 0.0], &all),
        ];
        let probs = [1.0 / 6.0, 2.0 / 6.0, 3.0 / 6.0];
        assert_close(&host(d.probs())[0..3], &probs, 1e-6, "probs of [0, ln 2, ln 3]");
        let want_h0 = -probs.iter().map(|p| p * p.ln()).sum::<f64>();
        assert!((want_h0 - closed_entropy(&want_rows[0])).abs() < 1e-12);
        for action in 0..3i64 {
            let got = host(d.log_prob(ints(&[action; 3], [3], &device)));
            let want: Vec<f64> = want_rows.iter().map(|r| r[action as usize]).collect();
            assert_close(&got, &want, 1e-5, &format!("log_prob of action {action}"));
            let host_lp = Categorical::host_log_prob(&[action; 3], &logits, 3, None).unwrap();
            assert_close(&host_lp, &want, 1e-5, &format!("host_log_prob of action {action}"));
        }
        let want_h: Vec<f64> = want_rows.iter().map(|r| closed_entropy(r)).collect();
        assert_close(&host(d.entropy()), &want_h, 1e-5, "entropy");
        assert!((want_h[0] - want_h0).abs() < 1e-12);
    }

    #[test]
    fn log_prob_gradient_is_one_hot_minus_softmax_and_matches_finite_differences() {
        let logits = [0.3f32, -1.2, 0.8, 0.1, 2.0, -0.4, 0.0, 0.5];
        let actions = [2i64, 0];
        let log_prob = |d: &Categorical| d.log_prob(ints(&actions, [2], &d.probs().device()));
        for mask in [None, Some(&[true, false, true, true, true, true, false, true][..])] {
            let got = autodiff_grad(&log_prob, &logits, [2, 4], mask);
            let mut want = Vec::new();
            for (row, &a) in actions.iter().enumerate() {
                let z: Vec<f64> = logits[row * 4..row * 4 + 4].iter().map(|&v| v as f64).collect();
                let allowed = mask.map_or(vec![true; 4], |m| m[row * 4..row * 4 + 4].to_vec());
                let lp = closed_log_probs(&z, &allowed);
                want.extend((0..4).map(|j| (j == a as usize) as u8 as f64 - lp[j].exp()));
            }
            assert_close(&got, &want, 1e-5, &format!("∂log π vs one-hot − softmax, mask {mask:?}"));
            let fd = finite_diff_grad(&log_prob, &logits, [2, 4], mask);
            assert_close(&got, &fd, 1e-3, &format!("∂log π vs finite differences, mask {mask:?}"));
        }
    }

    #[test]
    fn entropy_gradient_matches_finite_differences_and_closed_form() {
        let logits = [0.3f32, -1.2, 0.8, 0.1, 2.0, -0.4, 0.0, 0.5];
        let entropy = |d: &Categorical| d.entropy();
        for mask in [None, Some(&[true, false, true, true, true, true, false, true][..])] {
            let got = autodiff_grad(&entropy, &logits, [2, 4], mask);
            let fd = finite_diff_grad(&entropy, &logits, [2, 4], mask);
            assert_close(&got, &fd, 1e-3, &format!("∂H vs finite differences, mask {mask:?}"));
            // ∂H/∂z_j = −p_j (log p_j + H), and 0 for a masked logit.
            let mut want = Vec::new();
            for row in 0..2 {
                let z: Vec<f64> = logits[row * 4..row * 4 + 4].iter().map(|&v| v as f64).collect();
                let allowed = mask.map_or(vec![true; 4], |m| m[row * 4..row * 4 + 4].to_vec());
                let lp = closed_log_probs(&z, &allowed);
                let h = closed_entropy(&lp);
                want.extend(
                    lp.iter().map(|&l| if l.is_finite() { -l.exp() * (l + h) } else { 0.0 }),
                );
            }
            assert_close(&got, &want, 1e-5, &format!("∂H vs closed form, mask {mask:?}"));
        }
    }

    #[test]
    fn masked_actions_have_probability_zero_and_are_never_the_mode() {
        let device = Device::flex();
        let logits = [5.0f32, 1.0, 0.0, 0.0, 0.0, 0.0];
        let mask = [false, true, true, true, false, true];
        let d = dist(&logits, [2, 3], Some(&mask), &device);
        let e = std::f64::consts::E;
        let want_probs = [0.0, e / (e + 1.0), 1.0 / (e + 1.0), 0.5, 0.0, 0.5];
        let probs = host(d.probs());
        assert_close(&probs, &want_probs, 1e-6, "masked probs");
        assert!(probs[0] == 0.0 && probs[4] == 0.0, "exactly 0: {probs:?}");
        // The masked logit 5 would be the argmax; row 1 ties 0 and 2 and takes 0.
        assert_eq!(host_ints(d.mode()), [1, 0]);
        assert_eq!(Categorical::host_mode(&logits, 3, Some(&mask)).unwrap(), [1, 0]);
        let lp = host(d.log_prob(ints(&[0, 1], [2], &device)));
        assert_eq!(lp, [f32::NEG_INFINITY, f32::NEG_INFINITY]);
        let host_lp = Categorical::host_log_prob(&[0, 1], &logits, 3, Some(&mask)).unwrap();
        assert_eq!(host_lp, [f32::NEG_INFINITY, f32::NEG_INFINITY]);
        let want_h = [closed_entropy(&closed_log_probs(&[5.0, 1.0, 0.0], &mask[0..3])), 2f64.ln()];
        assert_close(&host(d.entropy()), &want_h, 1e-6, "masked entropy");
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let (actions, _) = Categorical::host_sample(&logits, 3, Some(&mask), &mut rng).unwrap();
        assert!(actions[0] != 0 && actions[1] != 1, "{actions:?}");
    }

    #[test]
    fn a_mask_leaving_one_action_has_zero_entropy_and_finite_gradients() {
        let device = Device::flex();
        let logits = [0.7f32, -3.0, 2.5];
        let mask = [false, true, false];
        let d = dist(&logits, [1, 3], Some(&mask), &device);
        assert_eq!(host(d.entropy()), [0.0]);
        assert_eq!(host(d.log_prob(ints(&[1], [1], &device))), [0.0]);
        assert_eq!(host(d.probs()), [0.0, 1.0, 0.0]);
        assert_eq!(host_ints(d.mode()), [1]);
        let loss = |d: &Categorical| d.entropy() + d.log_prob(ints(&[1], [1], &d.probs().device()));
        let grad = autodiff_grad(&loss, &logits, [1, 3], Some(&mask));
        assert!(grad.iter().all(|g| g.is_finite()), "{grad:?}");
        assert_eq!(grad, [0.0, 0.0, 0.0], "nothing to learn with one allowed action");
    }

    #[test]
    fn a_row_allowing_nothing_is_an_error_naming_it() {
        let device = Device::flex();
        let logits = float2(&[0.0; 6], [3, 2], &device);
        let mask = [true, false, false, false, true, true];
        let got = Categorical::new(logits.clone(), Some(bool2(&mask, [3, 2], &device)));
        let want = CategoricalError::NothingAllowed { row: 1, component: 0 };
        assert_eq!(got.unwrap_err(), want);
        assert!(want.to_string().contains("row 1"), "{want}");
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let host = Categorical::host_sample(&[0.0; 6], 2, Some(&mask), &mut rng);
        assert_eq!(host.unwrap_err(), want);
        assert_eq!(Categorical::host_mode(&[0.0; 6], 2, Some(&mask)).unwrap_err(), want);
        let wrong_shape = Categorical::new(logits, Some(bool2(&[true; 6], [2, 3], &device)));
        assert!(matches!(wrong_shape, Err(CategoricalError::Shape(_))));
        let bad_action = Categorical::host_log_prob(&[0, 2, 1], &[0.0; 6], 2, None);
        assert!(matches!(bad_action, Err(CategoricalError::Shape(_))), "{bad_action:?}");
    }

    #[test]
    fn mode_ties_go_to_the_lowest_index() {
        let device = Device::flex();
        let logits = [1.0f32, 3.0, 3.0, 0.0, -1.0, -1.0, -1.0, -1.0];
        assert_eq!(host_ints(dist(&logits, [2, 4], None, &device).mode()), [1, 0]);
        assert_eq!(Categorical::host_mode(&logits, 4, None).unwrap(), [1, 0]);
    }

    /// Pearson's χ² of `counts` against probabilities `p` (zero-probability cells must be empty).
    fn chi_square(counts: &[usize], p: &[f64]) -> f64 {
        let n: usize = counts.iter().sum();
        let mut chi2 = 0.0;
        for (&c, &p) in counts.iter().zip(p) {
            if p == 0.0 {
                assert_eq!(c, 0, "a zero-probability action was drawn");
            } else {
                chi2 += (c as f64 - n as f64 * p).powi(2) / (n as f64 * p);
            }
        }
        chi2
    }

    fn counts(actions: &[i64], n: usize) -> Vec<usize> {
        let mut c = vec![0; n];
        actions.iter().for_each(|&a| c[a as usize] += 1);
        c
    }

    /// 20 000 draws, tensor and host paths, with and without a mask. The bounds are the χ²
    /// 99.9% quantiles (16.27 for 3 degrees of freedom, 13.82 for 2): a correct sampler stays
    /// below them for all but one seed in a thousand (the seeds are fixed, so the test is
    /// deterministic), while an off-by-one or unnormalised inverse CDF gives χ² in the thousands.
    #[test]
    fn sampling_frequencies_match_the_probabilities() {
        let device = Device::flex();
        let rows = 20_000;
        let p = [0.1, 0.2, 0.3, 0.4];
        let row: Vec<f32> = p.iter().map(|p: &f64| p.ln() as f32 + 0.7).collect();
        let logits: Vec<f32> = row.iter().copied().cycle().take(4 * rows).collect();
        let mask: Vec<bool> =
            [true, true, false, true].into_iter().cycle().take(4 * rows).collect();
        let masked_p = [0.1 / 0.7, 0.2 / 0.7, 0.0, 0.4 / 0.7];
        for (mask, p, bound) in [(None, p, 16.27), (Some(&mask[..]), masked_p, 13.82)] {
            let d = dist(&logits, [rows, 4], mask, &device);
            let tensor_draws = host_ints(d.sample(&mut ChaCha8Rng::seed_from_u64(11)));
            let chi2 = chi_square(&counts(&tensor_draws, 4), &p);
            assert!(chi2 < bound, "tensor sample, mask {}: χ² {chi2}", mask.is_some());
            let mut rng = ChaCha8Rng::seed_from_u64(12);
            let (host_draws, _) = Categorical::host_sample(&logits, 4, mask, &mut rng).unwrap();
            let chi2 = chi_square(&counts(&host_draws, 4), &p);
            assert!(chi2 < bound, "host sample, mask {}: χ² {chi2}", mask.is_some());
        }
    }

    #[test]
    fn the_same_seed_gives_the_same_samples() {
        let device = Device::flex();
        let logits: Vec<f32> = (0..800).map(|k| (k as f32 * 0.37).sin()).collect();
        let d = dist(&logits, [200, 4], None, &device);
        let draw = |seed| host_ints(d.sample(&mut ChaCha8Rng::seed_from_u64(seed)));
        assert_eq!(draw(3), draw(3));
        assert_ne!(draw(3), draw(4));
        let host_draw = |seed| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            Categorical::host_sample(&logits, 4, None, &mut rng).unwrap()
        };
        let (actions, log_probs) = host_draw(3);
        assert_eq!(host_draw(3), (actions.clone(), log_probs.clone()));
        assert_ne!(host_draw(4).0, actions);
        // The log-probs it returns are those of its actions.
        let want = host(d.log_prob(ints(&actions, [200], &device)));
        assert_close(&log_probs, &want.iter().map(|&v| v as f64).collect::<Vec<_>>(), 1e-5, "lp");
    }
}

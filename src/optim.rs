//! Adam and RMSprop as one fused pass over each parameter on the host, after torch-style
//! clipping of the global gradient norm.
//!
//! Why not burn-optim: for networks this small (about 11k parameters in 13 tensors for the
//! Walker2d actor-critic), its per-tensor steps cost about 13 tensor ops each plus the ~40 ops
//! of the norm and the clip, and each op's fixed cost dwarfs its arithmetic. Here every
//! gradient is read to the host once, the norm, clip and update run as plain loops the compiler
//! vectorises, and each parameter is written back once (docs/benchmarks.md).
//!
//! Adam (Kingma & Ba 2015, Algorithm 1, in PyTorch's arrangement of the bias corrections):
//!
//! m ← β₁·m + (1 − β₁)·g,   v ← β₂·v + (1 − β₂)·g²
//! θ ← θ − (lr / (1 − β₁ᵗ)) · m / (√v / √(1 − β₂ᵗ) + ε)
//!
//! RMSprop (Tieleman & Hinton 2012; PyTorch's, no momentum, not centred):
//!
//! v ← α·v + (1 − α)·g²,   θ ← θ − lr · g / (√v + ε)

use std::collections::HashMap;

use burn::module::{Module, ModuleMapper, ModuleVisitor, Param, ParamId};
use burn::optim::GradientsParams;
use burn::tensor::{Tensor, TensorData};
use serde::{Deserialize, Serialize};

use crate::avx2::with_avx2;

/// Adam's β₁, β₂ (the paper's and PyTorch's defaults).
const ADAM_BETAS: (f32, f32) = (0.9, 0.999);
/// RMSprop's smoothing constant α (PyTorch's default, the A2C paper's 0.99).
const RMSPROP_ALPHA: f32 = 0.99;

/// Which optimiser updates the networks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum OptimizerKind {
    /// Adam (β = 0.9, 0.999).
    Adam,
    /// RMSprop (α = 0.99, no momentum), the A2C paper's optimiser.
    Rmsprop,
}

/// The optimiser's state: the step count and the moment estimates of every parameter, in the
/// order the module visits its parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FusedOptimizer {
    rule: OptimizerKind,
    eps: f32,
    /// Steps taken (t).
    steps: u64,
    /// Adam's first moments (empty for RMSprop), one vector per parameter.
    first: Vec<Vec<f32>>,
    /// Second moments (squared-gradient averages), one vector per parameter.
    second: Vec<Vec<f32>>,
}

/// What one step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// ‖g‖₂ over all parameters before clipping.
    pub grad_norm: f64,
}

impl FusedOptimizer {
    /// A fresh optimiser (zero moments, t = 0) with denominator constant `eps`.
    pub fn new(rule: OptimizerKind, eps: f64) -> Self {
        FusedOptimizer { rule, eps: eps as f32, steps: 0, first: vec![], second: vec![] }
    }

    /// Whether `other` follows the same rule with the same ε (so that its state can replace
    /// this one's).
    pub fn fits(&self, other: &FusedOptimizer) -> bool {
        self.rule == other.rule && self.eps == other.eps
    }

    /// Steps taken so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// One step of `module` along `grads` at learning rate `lr`, after scaling all gradients
    /// by `max_norm / (‖g‖ + 1e-6)` when that is below 1 (`torch.nn.utils.clip_grad_norm_`).
    /// Returns the updated module; a non-finite gradient norm leaves the state untouched and
    /// is returned as the error.
    pub fn step<M: Module>(
        &mut self,
        module: &M,
        grads: GradientsParams,
        lr: f64,
        max_norm: Option<f64>,
    ) -> Result<(M, StepReport), f64> {
        let mut host = HostParams { grads, params: vec![] };
        module.visit(&mut host);
        let params = host.params;

        let sum_sq: f64 = params.iter().flat_map(|p| &p.grad).map(|&g| g as f64 * g as f64).sum();
        let grad_norm = sum_sq.sqrt();
        if !grad_norm.is_finite() {
            return Err(grad_norm);
        }
        let clip = match max_norm {
            Some(max) if max / (grad_norm + 1e-6) < 1.0 => (max / (grad_norm + 1e-6)) as f32,
            _ => 1.0,
        };

        if self.second.is_empty() {
            let zeros = || params.iter().map(|p| vec![0.0; p.value.len()]).collect();
            self.second = zeros();
            if self.rule == OptimizerKind::Adam {
                self.first = zeros();
            }
        }
        assert_eq!(self.second.len(), params.len(), "the module's parameters changed");
        self.steps += 1;

        let mut updated = HashMap::with_capacity(params.len());
        for (k, mut p) in params.into_iter().enumerate() {
            if clip != 1.0 {
                p.grad.iter_mut().for_each(|g| *g *= clip);
            }
            with_avx2(
                #[inline(always)]
                || match self.rule {
                    OptimizerKind::Adam => self.adam(k, &mut p.value, &p.grad, lr),
                    OptimizerKind::Rmsprop => self.rmsprop(k, &mut p.value, &p.grad, lr),
                },
            );
            updated.insert(p.id, p.value);
        }
        let module = module.clone().map(&mut WriteParams { updated });
        Ok((module, StepReport { grad_norm }))
    }

    #[inline(always)]
    fn adam(&mut self, k: usize, theta: &mut [f32], grad: &[f32], lr: f64) {
        let (b1, b2) = ADAM_BETAS;
        let t = self.steps as i32;
        let step_size = (lr / (1.0 - (b1 as f64).powi(t))) as f32;
        let bias2_sqrt = (1.0 - (b2 as f64).powi(t)).sqrt() as f32;
        let eps = self.eps;
        let (m, v) = (&mut self.first[k], &mut self.second[k]);
        assert_eq!(m.len(), theta.len(), "parameter {k} changed shape");
        for (((theta, &g), m), v) in theta.iter_mut().zip(grad).zip(m.iter_mut()).zip(v.iter_mut())
        {
            *m = b1 * *m + (1.0 - b1) * g;
            *v = b2 * *v + (1.0 - b2) * (g * g);
            *theta -= step_size * *m / (v.sqrt() / bias2_sqrt + eps);
        }
    }

    #[inline(always)]
    fn rmsprop(&mut self, k: usize, theta: &mut [f32], grad: &[f32], lr: f64) {
        let alpha = RMSPROP_ALPHA;
        let (lr, eps) = (lr as f32, self.eps);
        let v = &mut self.second[k];
        assert_eq!(v.len(), theta.len(), "parameter {k} changed shape");
        for ((theta, &g), v) in theta.iter_mut().zip(grad).zip(v.iter_mut()) {
            *v = alpha * *v + (1.0 - alpha) * (g * g);
            *theta -= lr * g / (v.sqrt() + eps);
        }
    }
}

/// A parameter and its gradient on the host.
struct HostParam {
    id: ParamId,
    value: Vec<f32>,
    grad: Vec<f32>,
}

/// Reads every parameter that has a gradient, with the gradient, in visit order.
struct HostParams {
    grads: GradientsParams,
    params: Vec<HostParam>,
}

impl ModuleVisitor for HostParams {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        if let Some(grad) = self.grads.remove::<D>(param.id) {
            let host = |t: Tensor<D>| t.into_data().try_into_vec::<f32>().expect("f32 parameters");
            self.params.push(HostParam {
                id: param.id,
                value: host(param.val()),
                grad: host(grad),
            });
        }
    }
}

/// Replaces the parameters in `updated` with their new values (same id, same device, still
/// requiring gradients).
struct WriteParams {
    updated: HashMap<ParamId, Vec<f32>>,
}

impl ModuleMapper for WriteParams {
    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        let Some(values) = self.updated.remove(&param.id) else {
            return param;
        };
        let (id, tensor, mapper) = param.consume();
        let (shape, device) = (tensor.shape(), tensor.device());
        let fresh = Tensor::<D>::from_data(TensorData::new(values, shape), &device).require_grad();
        Param::from_mapped_value(id, fresh, mapper)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::nn::{Linear, LinearConfig};
    use burn::tensor::Device;

    #[derive(Module, Debug)]
    struct Two {
        a: Linear,
        b: Linear,
    }

    fn values<const D: usize>(t: Tensor<D>) -> Vec<f32> {
        t.into_data().try_into_vec().unwrap()
    }

    /// A 3→2→1 network and the gradient of a fixed quadratic loss.
    fn net_and_grads(net: Option<Two>) -> (Two, GradientsParams) {
        let device = Device::flex().autodiff();
        let net = net.unwrap_or_else(|| Two {
            a: LinearConfig::new(3, 2).init(&device),
            b: LinearConfig::new(2, 1).init(&device),
        });
        let x = Tensor::<2>::from_data(
            TensorData::new(vec![0.5, -1.0, 2.0, 1.5, 0.25, -0.75], [2, 3]),
            &device,
        );
        let y = net.b.forward(net.a.forward(x));
        let grads = y.square().sum().mul_scalar(3.0).backward();
        let grads = GradientsParams::from_grads(grads, &net);
        (net, grads)
    }

    /// Every parameter with its gradient, in visit order, as f64 vectors.
    fn host(net: &Two, grads: GradientsParams) -> Vec<(Vec<f64>, Vec<f64>)> {
        let mut h = HostParams { grads, params: vec![] };
        net.visit(&mut h);
        let f64s = |v: &[f32]| v.iter().map(|&x| x as f64).collect::<Vec<_>>();
        h.params.iter().map(|p| (f64s(&p.value), f64s(&p.grad))).collect()
    }

    fn flat(net: &Two) -> Vec<f64> {
        let mut out = vec![];
        for l in [&net.a, &net.b] {
            out.extend(values(l.weight.val()).iter().map(|&x| x as f64));
            out.extend(values(l.bias.as_ref().unwrap().val()).iter().map(|&x| x as f64));
        }
        out
    }

    /// Three Adam steps against the algorithm in f64, written out here, with clipping active
    /// on the first step; then the same for RMSprop.
    #[test]
    fn steps_follow_the_algorithms_with_clipping() {
        for rule in [OptimizerKind::Adam, OptimizerKind::Rmsprop] {
            let (b1, b2, alpha, eps, lr) = (0.9, 0.999, 0.99, 1e-5, 0.01);
            let mut opt = FusedOptimizer::new(rule, eps);
            let (mut net, mut grads) = net_and_grads(None);
            let mut m: Option<Vec<f64>> = None;
            let mut v: Option<Vec<f64>> = None;
            for t in 1..=3 {
                // The same gradients again, for the host-side reference.
                let expected_params = host(&net, net_and_grads(Some(net.clone())).1);
                let theta: Vec<f64> = expected_params.iter().flat_map(|p| p.0.clone()).collect();
                let g: Vec<f64> = expected_params.iter().flat_map(|p| p.1.clone()).collect();
                let norm = g.iter().map(|x| x * x).sum::<f64>().sqrt();
                // Clip hard on the first step only.
                let max_norm = if t == 1 { norm / 4.0 } else { 1e9 };
                let scale = (max_norm / (norm + 1e-6)).min(1.0);
                let g: Vec<f64> = g.iter().map(|x| x * scale).collect();
                let v_new: Vec<f64> = match (&v, rule) {
                    (prev, OptimizerKind::Adam) => g
                        .iter()
                        .enumerate()
                        .map(|(i, x)| b2 * prev.as_ref().map_or(0.0, |p| p[i]) + (1.0 - b2) * x * x)
                        .collect(),
                    (prev, OptimizerKind::Rmsprop) => g
                        .iter()
                        .enumerate()
                        .map(|(i, x)| {
                            alpha * prev.as_ref().map_or(0.0, |p| p[i]) + (1.0 - alpha) * x * x
                        })
                        .collect(),
                };
                let expected: Vec<f64> = match rule {
                    OptimizerKind::Adam => {
                        let m_new: Vec<f64> = g
                            .iter()
                            .enumerate()
                            .map(|(i, x)| b1 * m.as_ref().map_or(0.0, |p| p[i]) + (1.0 - b1) * x)
                            .collect();
                        let e = theta
                            .iter()
                            .zip(&m_new)
                            .zip(&v_new)
                            .map(|((th, mi), vi)| {
                                let m_hat = mi / (1.0 - b1.powi(t));
                                let v_hat = vi / (1.0 - b2.powi(t));
                                th - lr * m_hat / (v_hat.sqrt() + eps)
                            })
                            .collect();
                        m = Some(m_new);
                        e
                    }
                    OptimizerKind::Rmsprop => theta
                        .iter()
                        .zip(&g)
                        .zip(&v_new)
                        .map(|((th, gi), vi)| th - lr * gi / (vi.sqrt() + eps))
                        .collect(),
                };
                v = Some(v_new);

                let (next, report) = opt.step(&net, grads, lr, Some(max_norm)).unwrap();
                assert!((report.grad_norm - norm).abs() <= 1e-6 * norm, "{rule:?} t={t}");
                let got = flat(&next);
                for (i, (a, b)) in got.iter().zip(&expected).enumerate() {
                    assert!((a - b).abs() < 2e-6, "{rule:?} t={t} param {i}: {a} vs {b}");
                }
                // The update moved every parameter (each has a non-zero gradient here).
                assert!(got.iter().zip(&theta).all(|(a, b)| a != b));
                (net, grads) = net_and_grads(Some(next));
            }
            assert_eq!(opt.steps(), 3);
        }
    }

    #[test]
    fn a_non_finite_gradient_is_an_error_that_changes_nothing() {
        let device = Device::flex().autodiff();
        let net = Two {
            a: LinearConfig::new(3, 2).init(&device),
            b: LinearConfig::new(2, 1).init(&device),
        };
        let x = Tensor::<2>::from_data(TensorData::new(vec![f32::INFINITY; 3], [1, 3]), &device);
        let grads = net.b.forward(net.a.forward(x)).sum().backward();
        let grads = GradientsParams::from_grads(grads, &net);
        let mut opt = FusedOptimizer::new(OptimizerKind::Adam, 1e-5);
        let before = opt.clone();
        assert!(opt.step(&net, grads, 0.1, Some(0.5)).is_err());
        assert_eq!(opt, before);
    }

    #[test]
    fn the_state_round_trips_through_json_exactly() {
        let (net, grads) = net_and_grads(None);
        let mut opt = FusedOptimizer::new(OptimizerKind::Adam, 1e-5);
        opt.step(&net, grads, 3e-4, Some(0.5)).unwrap();
        let text = serde_json::to_string(&opt).unwrap();
        let back: FusedOptimizer = serde_json::from_str(&text).unwrap();
        assert_eq!(back, opt);
        assert_eq!(back.steps(), 1);
    }
}

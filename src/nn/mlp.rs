//! A multi-layer perceptron: hidden layers with one activation, then a linear output layer.

use burn::module::{Module, Param};
use burn::nn::Linear;
use burn::tensor::activation::{relu, sigmoid};
use burn::tensor::{Device, Tensor, TensorData};
use rand::Rng;
use serde::{Deserialize, Serialize};

use super::init::{Init, orthogonal};

/// Hidden-layer activation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Activation {
    /// tanh, the PPO paper's choice for MuJoCo.
    Tanh,
    /// max(0, x).
    Relu,
}

impl Activation {
    fn forward<const D: usize>(self, x: Tensor<D>) -> Tensor<D> {
        match self {
            Activation::Tanh => tanh(x),
            Activation::Relu => relu(x),
        }
    }
}

/// tanh(x), computed as 2·σ(2x) − 1 (equal in exact arithmetic; within 3e-7 of libm's
/// tanhf in f32, see the test). Why: burn-flex evaluates `tanh` element by element through
/// libm's `tanhf` (a third of a Walker2d training run's time) and `sigmoid` through `expf`; a
/// PPO minibatch update is about 30 % faster this way (docs/benchmarks.md).
///
/// Under autodiff, σ is evaluated once, off the graph: burn's sigmoid would recompute σ from
/// its input in the backward pass, and σ is the costliest op of the update. The graph instead
/// sees y + 2·(s·((1 − s)·2·(x − x̄))) with s, y and x̄ = x constants: its value is y exactly
/// (x − x̄ = 0) and its gradient is the chain rule of 2·σ(2x) − 1 with the same products in the
/// same order as burn's own backward, so the numbers are unchanged bit for bit (test below).
pub fn tanh<const D: usize>(x: Tensor<D>) -> Tensor<D> {
    let value = |x: Tensor<D>| {
        let s = sigmoid(x.mul_scalar(2.0));
        (s.clone().mul_scalar(2.0).sub_scalar(1.0), s)
    };
    if !x.is_tracked() {
        return value(x).0;
    }
    let x_const = x.clone().inner();
    let (y, s) = value(x_const.clone());
    let one_minus_s = s.clone().neg().add_scalar(1.0);
    (((x - x_const).mul_scalar(2.0) * one_minus_s) * s).mul_scalar(2.0) + y
}

/// Shape and init of an [`Mlp`].
#[derive(Debug, Clone, PartialEq)]
pub struct MlpConfig {
    /// Input width.
    pub d_input: usize,
    /// Hidden widths, in order.
    pub hidden: Vec<usize>,
    /// Output width.
    pub d_output: usize,
    /// Hidden activation.
    pub activation: Activation,
    /// Init scheme.
    pub init: Init,
    /// Orthogonal gain of the output layer (hidden layers use √2).
    pub output_gain: f64,
}

impl MlpConfig {
    /// Builds the MLP on `device`, drawing its weights from `rng`.
    pub fn init(&self, device: &Device, rng: &mut impl Rng) -> Mlp {
        let mut widths = vec![self.d_input];
        widths.extend(&self.hidden);
        let hidden = widths
            .windows(2)
            .map(|w| linear(w[0], w[1], self.init, std::f64::consts::SQRT_2, device, rng))
            .collect();
        let last = *widths.last().expect("widths holds the input at least");
        let output = linear(last, self.d_output, self.init, self.output_gain, device, rng);
        Mlp { hidden, output, activation: self.activation }
    }
}

/// A linear layer initialised from `rng` (burn stores weights as `[d_in, d_out]`).
fn linear(
    d_in: usize,
    d_out: usize,
    init: Init,
    gain: f64,
    device: &Device,
    rng: &mut impl Rng,
) -> Linear {
    let (weight, bias) = match init {
        Init::Orthogonal => (orthogonal(d_in, d_out, gain, rng), vec![0.0; d_out]),
        Init::Default => {
            let bound = 1.0 / (d_in as f64).sqrt();
            let mut draw = |n| (0..n).map(|_| rng.random_range(-bound..bound)).collect::<Vec<_>>();
            (draw(d_in * d_out), draw(d_out))
        }
    };
    let to_f32 = |v: Vec<f64>| v.into_iter().map(|x| x as f32).collect::<Vec<f32>>();
    Linear {
        weight: Param::from_data(TensorData::new(to_f32(weight), [d_in, d_out]), device),
        bias: Some(Param::from_data(TensorData::new(to_f32(bias), [d_out]), device)),
    }
}

/// Hidden linear layers with an activation each, then a linear output.
#[derive(Module, Debug)]
pub struct Mlp {
    hidden: Vec<Linear>,
    output: Linear,
    #[module(skip)]
    activation: Activation,
}

/// A dense layer's parameters on the host: `y = x·W + b`, W `[d_in, d_out]` row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct DenseLayer {
    /// Input width.
    pub d_in: usize,
    /// Output width.
    pub d_out: usize,
    /// `[d_in, d_out]` weights.
    pub weight: Vec<f32>,
    /// `[d_out]` biases (zeros if the layer has none).
    pub bias: Vec<f32>,
}

impl Mlp {
    /// The layers' parameters on the host, hidden layers first, the output layer last (for
    /// export to other runtimes).
    pub fn dense_layers(&self) -> Vec<DenseLayer> {
        let host = |layer: &Linear| {
            let [d_in, d_out] = layer.weight.val().dims();
            let weight = layer.weight.val().into_data().try_into_vec().expect("f32 weights");
            let bias = layer.bias.as_ref().map_or(vec![0.0; d_out], |b| {
                b.val().into_data().try_into_vec().expect("f32 biases")
            });
            DenseLayer { d_in, d_out, weight, bias }
        };
        self.hidden.iter().chain([&self.output]).map(host).collect()
    }

    /// The hidden layers' activation.
    pub fn activation(&self) -> Activation {
        self.activation
    }

    /// # Shapes
    /// - `x`: `[batch, d_input]` → `[batch, d_output]`
    pub fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        let x = self.hidden.iter().fold(x, |x, layer| self.activation.forward(layer.forward(x)));
        self.output.forward(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The value and gradient of [`tanh`] are those of `2·sigmoid(2x) − 1` through burn's own
    /// autodiff, bit for bit, also inside a network (a matmul between layers).
    #[test]
    fn tanh_is_bit_identical_to_the_plain_sigmoid_form() {
        let device = Device::flex().autodiff();
        let plain = |x: Tensor<2>| sigmoid(x.mul_scalar(2.0)).mul_scalar(2.0).sub_scalar(1.0);
        let data: Vec<f32> = (0..256).map(|k| 3.0 * (k as f32 * 0.37).sin()).collect();
        let w: Vec<f32> = (0..256).map(|k| 0.3 * (k as f32 * 0.11).cos()).collect();
        let w = Tensor::<2>::from_data(TensorData::new(w, [16, 16]), &device).require_grad();
        let run = |f: &dyn Fn(Tensor<2>) -> Tensor<2>| {
            let x = Tensor::<2>::from_data(TensorData::new(data.clone(), [16, 16]), &device)
                .require_grad();
            let y = f(f(x.clone()).matmul(w.clone()));
            let grads = (y.clone() * y.clone()).sum().backward();
            let bits = |t: Tensor<2>| -> Vec<u32> {
                t.into_data().try_into_vec::<f32>().unwrap().iter().map(|v| v.to_bits()).collect()
            };
            (bits(y), bits(x.grad(&grads).unwrap()), bits(w.grad(&grads).unwrap()))
        };
        assert!(run(&tanh) == run(&plain));
    }

    #[test]
    fn tanh_matches_libm_and_its_derivative() {
        let device = Device::flex().autodiff();
        let xs: Vec<f32> =
            (-2000..=2000).map(|k| k as f32 * 0.005).chain([1e-6, -30.0, 30.0]).collect();
        let x =
            Tensor::<1>::from_data(TensorData::new(xs.clone(), [xs.len()]), &device).require_grad();
        let y = tanh(x.clone());
        let grads = y.clone().sum().backward();
        let dy: Vec<f32> = x.grad(&grads).unwrap().into_data().try_into_vec().unwrap();
        let y: Vec<f32> = y.into_data().try_into_vec().unwrap();
        for ((&x, &y), &dy) in xs.iter().zip(&y).zip(&dy) {
            let exact = (x as f64).tanh();
            assert!((y as f64 - exact).abs() < 3e-7, "tanh({x}) = {y}, libm {exact}");
            let slope = 1.0 - exact * exact;
            assert!((dy as f64 - slope).abs() < 1e-6, "tanh'({x}) = {dy}, exact {slope}");
        }
    }
}

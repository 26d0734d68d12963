//! A multi-layer perceptron: hidden layers with one activation, then a linear output layer.

use burn::module::{Module, Param};
use burn::nn::Linear;
use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor, TensorData};
use rand::Rng;
use serde::{Deserialize, Serialize};

use super::init::{Init, orthogonal};
use super::tanh::tanh;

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
        self.forward_with_latent(x).1
    }

    /// The last hidden layer's activations (the features gSDE's noise is a function of) and
    /// the output.
    ///
    /// # Shapes
    /// - `x`: `[batch, d_input]` → `[batch, last hidden width]`, `[batch, d_output]`
    pub fn forward_with_latent(&self, x: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let x = self.hidden.iter().fold(x, |x, layer| self.activation.forward(layer.forward(x)));
        (x.clone(), self.output.forward(x))
    }
}

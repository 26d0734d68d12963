//! Export of a checkpoint's deterministic policy as an ONNX model, for deployment runtimes
//! (onnxruntime, TensorRT, ...) and Python.
//!
//! The graph (opset 17, IR version 8): input `obs`, float64 `[batch, obs_dim]`, raw
//! observations as the env returns them; the run's observation normalisation,
//! `clip((obs − mean) / sqrt(var + 1e-8), −10, 10)`, is computed in float64 as cinder does,
//! then cast to float32; then the actor's MLP (MatMul, Add, Tanh or Relu per hidden layer),
//! and with `squash_mean` the tanh squash into the action box; output `action`, float32
//! `[batch, act_dim]`: the policy's mean, unclipped (clip it to the action bounds as the env
//! does).
//!
//! The protocol buffer is written here (field numbers of `onnx.proto`): the ONNX crates on
//! crates.io need protoc or a protobuf runtime for the few messages this takes.

use std::path::Path;

use crate::agents::load_networks;
use crate::checkpoint::{Checkpoint, CheckpointError};
use crate::envs::EnvSpec;
use crate::nn::Activation;
use crate::normalize::{CLIP, EPS};

/// The ONNX operator set the exported graph uses.
pub const OPSET: i64 = 17;
/// The ONNX IR version of the file.
const IR_VERSION: i64 = 8;
/// TensorProto data types.
const FLOAT: i32 = 1;
const DOUBLE: i32 = 11;

/// Protocol-buffer encoding of the fields this module writes.
#[derive(Default)]
struct Message(Vec<u8>);

impl Message {
    fn varint(&mut self, mut v: u64) {
        while v >= 0x80 {
            self.0.push((v as u8) | 0x80);
            v >>= 7;
        }
        self.0.push(v as u8);
    }

    fn int(mut self, field: u64, v: i64) -> Self {
        self.varint(field << 3);
        self.varint(v as u64);
        self
    }

    fn bytes(mut self, field: u64, data: &[u8]) -> Self {
        self.varint((field << 3) | 2);
        self.varint(data.len() as u64);
        self.0.extend_from_slice(data);
        self
    }

    fn string(self, field: u64, s: &str) -> Self {
        self.bytes(field, s.as_bytes())
    }

    fn message(self, field: u64, m: Message) -> Self {
        self.bytes(field, &m.0)
    }
}

/// A named constant tensor (TensorProto: dims 1, data_type 2, name 8, raw_data 9).
fn tensor(name: &str, dims: &[usize], data_type: i32, raw: Vec<u8>) -> Message {
    let m = dims.iter().fold(Message::default(), |m, &d| m.int(1, d as i64));
    m.int(2, data_type.into()).string(8, name).bytes(9, &raw)
}

fn f32_tensor(name: &str, dims: &[usize], values: &[f32]) -> Message {
    tensor(name, dims, FLOAT, values.iter().flat_map(|v| v.to_le_bytes()).collect())
}

fn f64_tensor(name: &str, dims: &[usize], values: &[f64]) -> Message {
    tensor(name, dims, DOUBLE, values.iter().flat_map(|v| v.to_le_bytes()).collect())
}

/// A graph input or output `[batch, width]` (ValueInfoProto → TypeProto.Tensor → shape).
fn value_info(name: &str, elem_type: i32, width: usize) -> Message {
    let shape = Message::default()
        .message(1, Message::default().string(2, "batch"))
        .message(1, Message::default().int(1, width as i64));
    let tensor_type = Message::default().int(1, elem_type.into()).message(2, shape);
    Message::default().string(1, name).message(2, Message::default().message(1, tensor_type))
}

/// The graph's nodes and constants, built in order.
#[derive(Default)]
struct Graph {
    nodes: Vec<Message>,
    initializers: Vec<Message>,
}

impl Graph {
    /// Adds node `op` reading `inputs`, writing a value named `output`, which it returns.
    fn node(
        &mut self,
        op: &str,
        inputs: &[&str],
        output: &str,
        attributes: Vec<Message>,
    ) -> String {
        let mut m = inputs.iter().fold(Message::default(), |m, i| m.string(1, i));
        m = m.string(2, output).string(3, output).string(4, op);
        self.nodes.push(attributes.into_iter().fold(m, |m, a| m.message(5, a)));
        output.to_string()
    }

    fn constant(&mut self, t: Message) {
        self.initializers.push(t);
    }
}

/// What [`export_onnx`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct OnnxExport {
    /// Observation width (input `obs`, float64).
    pub obs_dim: usize,
    /// Action width (output `action`, float32).
    pub act_dim: usize,
    /// Whether the observation normalisation is folded into the graph.
    pub normalizes_obs: bool,
    /// Bytes written.
    pub bytes: usize,
}

/// Writes the deterministic policy of `checkpoint` (a run on an env like `spec`) to `path` as
/// ONNX, atomically (a temporary file renamed into place).
pub fn export_onnx(
    checkpoint: &Checkpoint,
    spec: &EnvSpec,
    path: &Path,
) -> Result<OnnxExport, CheckpointError> {
    checkpoint.check_env(spec)?;
    let networks = load_networks(&checkpoint.dir, spec, &checkpoint.config.nn)?;
    let actor = &networks.actor;
    let mut g = Graph::default();

    let mut x = match &checkpoint.normalizers.obs {
        Some(norm) => {
            let scale: Vec<f64> = norm.rms.var.iter().map(|v| (v + EPS).sqrt()).collect();
            g.constant(f64_tensor("obs_mean", &[spec.obs_dim], &norm.rms.mean));
            g.constant(f64_tensor("obs_scale", &[spec.obs_dim], &scale));
            g.constant(f64_tensor("obs_clip_low", &[], &[-CLIP]));
            g.constant(f64_tensor("obs_clip_high", &[], &[CLIP]));
            let centred = g.node("Sub", &["obs", "obs_mean"], "obs_centred", vec![]);
            let scaled = g.node("Div", &[&centred, "obs_scale"], "obs_scaled", vec![]);
            g.node("Clip", &[&scaled, "obs_clip_low", "obs_clip_high"], "obs_normalized", vec![])
        }
        None => "obs".to_string(),
    };
    let to_float = Message::default().string(1, "to").int(3, FLOAT.into()).int(20, 2);
    x = g.node("Cast", &[&x], "x0", vec![to_float]);

    let mlp = actor.mean_network();
    let layers = mlp.dense_layers();
    let activation = match mlp.activation() {
        Activation::Tanh => "Tanh",
        Activation::Relu => "Relu",
    };
    for (i, layer) in layers.iter().enumerate() {
        let (w, b) = (format!("layer{i}_weight"), format!("layer{i}_bias"));
        g.constant(f32_tensor(&w, &[layer.d_in, layer.d_out], &layer.weight));
        g.constant(f32_tensor(&b, &[layer.d_out], &layer.bias));
        let product = g.node("MatMul", &[&x, &w], &format!("layer{i}_matmul"), vec![]);
        x = g.node("Add", &[&product, &b], &format!("layer{i}_out"), vec![]);
        if i + 1 < layers.len() {
            x = g.node(activation, &[&x], &format!("layer{i}_act"), vec![]);
        }
    }
    if let Some((centre, half_width)) = actor.mean_squash() {
        g.constant(f32_tensor("action_centre", &[spec.act_dim], centre));
        g.constant(f32_tensor("action_half_width", &[spec.act_dim], half_width));
        let squashed = g.node("Tanh", &[&x], "mean_tanh", vec![]);
        let scaled = g.node("Mul", &[&squashed, "action_half_width"], "mean_scaled", vec![]);
        x = g.node("Add", &[&scaled, "action_centre"], "mean_squashed", vec![]);
    }
    g.node("Identity", &[&x], "action", vec![]);

    let bytes = model_bytes(g, checkpoint, spec);
    write_atomically(path, &bytes)?;
    let normalizes_obs = checkpoint.normalizers.obs.is_some();
    Ok(OnnxExport {
        obs_dim: spec.obs_dim,
        act_dim: spec.act_dim,
        normalizes_obs,
        bytes: bytes.len(),
    })
}

/// The ModelProto of graph `g`.
fn model_bytes(g: Graph, checkpoint: &Checkpoint, spec: &EnvSpec) -> Vec<u8> {
    let doc = format!(
        "cinder {} policy for {} ({} env steps): raw float64 obs in, float32 mean action out",
        checkpoint.meta.algo, spec.id, checkpoint.meta.env_steps
    );
    let mut graph = g.nodes.into_iter().fold(Message::default(), |m, n| m.message(1, n));
    graph = graph.string(2, "cinder_policy");
    graph = g.initializers.into_iter().fold(graph, |m, t| m.message(5, t));
    graph = graph
        .string(10, &doc)
        .message(11, value_info("obs", DOUBLE, spec.obs_dim))
        .message(12, value_info("action", FLOAT, spec.act_dim));
    Message::default()
        .int(1, IR_VERSION)
        .string(2, "cinder")
        .string(3, env!("CARGO_PKG_VERSION"))
        .string(6, &doc)
        .message(7, graph)
        .message(8, Message::default().string(1, "").int(2, OPSET))
        .0
}

fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), CheckpointError> {
    let io = |source| CheckpointError::Io { path: path.to_path_buf(), source };
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(format!(".tmp-{}", std::process::id()));
    std::fs::write(&tmp, bytes).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(io)
}

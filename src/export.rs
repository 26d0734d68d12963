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
//! A discrete policy (Discrete or MultiDiscrete actions) has two outputs: `logits`, float32
//! `[batch, Σ nvec]`, the network's raw outputs, and `action`, int64 `[batch, k]`, the most
//! likely action of each component (ArgMax over its slice of the logits, ties to the lowest
//! index, as cinder's mode), as the env takes it (`start` added). Exported with
//! [`ExportOptions::action_mask`], the graph has a second input, `action_mask`, bool
//! `[batch, Σ nvec]` (`true` = allowed), and masked logits are replaced by
//! [`MASKED_LOGIT`] before the ArgMax.
//!
//! The protocol buffer is written here (field numbers of `onnx.proto`): the ONNX crates on
//! crates.io need protoc or a protobuf runtime for the few messages this takes.

use std::path::Path;

use crate::agents::load_networks;
use crate::checkpoint::{Checkpoint, CheckpointError};
use crate::envs::{ActionSpace, EnvSpec};
use crate::nn::{Activation, MASKED_LOGIT, Mlp};
use crate::normalize::{CLIP, EPS};

/// The ONNX operator set the exported graph uses.
pub const OPSET: i64 = 17;
/// The ONNX IR version of the file.
const IR_VERSION: i64 = 8;
/// TensorProto data types.
const FLOAT: i32 = 1;
const INT64: i32 = 7;
const BOOL: i32 = 9;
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

fn i64_tensor(name: &str, dims: &[usize], values: &[i64]) -> Message {
    tensor(name, dims, INT64, values.iter().flat_map(|v| v.to_le_bytes()).collect())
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

/// How [`export_onnx`] builds the graph.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ExportOptions {
    /// Give a discrete policy the `action_mask` input (for envs that give action masks).
    pub action_mask: bool,
}

/// What [`export_onnx`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct OnnxExport {
    /// Observation width (input `obs`, float64).
    pub obs_dim: usize,
    /// Action width (output `action`: float32 for a Box, int64 for discrete actions).
    pub act_dim: usize,
    /// Width of the `logits` output of a discrete policy (Σ nvec); `None` for a Box.
    pub logits_dim: Option<usize>,
    /// Whether the graph takes the `action_mask` input.
    pub action_mask: bool,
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
    options: ExportOptions,
) -> Result<OnnxExport, CheckpointError> {
    checkpoint.check_env(spec)?;
    if options.action_mask && !spec.action_space.is_discrete() {
        let why = format!(
            "{}'s actions are {}: only discrete actions take a mask",
            spec.id, spec.action_space
        );
        return Err(CheckpointError::Mismatch(why));
    }
    let networks = load_networks(&checkpoint.dir, spec, &checkpoint.config.nn)?;
    let actor = &networks.actor;
    let mut g = Graph::default();

    let mut x = normalized_obs(&mut g, checkpoint, spec.obs_dim);
    x = actor_network(&mut g, actor.mean_network(), x);
    let mut inputs = vec![value_info("obs", DOUBLE, spec.obs_dim)];
    let outputs = match &spec.action_space {
        ActionSpace::Box { .. } => {
            if let Some((centre, half_width)) = actor.mean_squash() {
                g.constant(f32_tensor("action_centre", &[centre.len()], centre));
                g.constant(f32_tensor("action_half_width", &[centre.len()], half_width));
                let squashed = g.node("Tanh", &[&x], "mean_tanh", vec![]);
                let scaled =
                    g.node("Mul", &[&squashed, "action_half_width"], "mean_scaled", vec![]);
                x = g.node("Add", &[&scaled, "action_centre"], "mean_squashed", vec![]);
            }
            g.node("Identity", &[&x], "action", vec![]);
            vec![value_info("action", FLOAT, spec.act_dim())]
        }
        discrete => {
            let width = discrete.mask_len().expect("a discrete space");
            if options.action_mask {
                inputs.push(value_info("action_mask", BOOL, width));
            }
            categorical_mode(&mut g, &x, discrete, options.action_mask);
            vec![value_info("logits", FLOAT, width), value_info("action", INT64, spec.act_dim())]
        }
    };

    let bytes = model_bytes(g, checkpoint, spec, inputs, outputs);
    write_atomically(path, &bytes)?;
    let normalizes_obs = checkpoint.normalizers.obs.is_some();
    Ok(OnnxExport {
        obs_dim: spec.obs_dim,
        act_dim: spec.act_dim(),
        logits_dim: spec.action_space.mask_len(),
        action_mask: options.action_mask,
        normalizes_obs,
        bytes: bytes.len(),
    })
}

/// The graph from input `obs` to the float32 observations the networks take: the run's
/// normalisation (in float64), then a cast. Returns the value's name.
fn normalized_obs(g: &mut Graph, checkpoint: &Checkpoint, obs_dim: usize) -> String {
    let x = match &checkpoint.normalizers.obs {
        Some(norm) => {
            let scale: Vec<f64> = norm.rms.var.iter().map(|v| (v + EPS).sqrt()).collect();
            g.constant(f64_tensor("obs_mean", &[obs_dim], &norm.rms.mean));
            g.constant(f64_tensor("obs_scale", &[obs_dim], &scale));
            g.constant(f64_tensor("obs_clip_low", &[], &[-CLIP]));
            g.constant(f64_tensor("obs_clip_high", &[], &[CLIP]));
            let centred = g.node("Sub", &["obs", "obs_mean"], "obs_centred", vec![]);
            let scaled = g.node("Div", &[&centred, "obs_scale"], "obs_scaled", vec![]);
            g.node("Clip", &[&scaled, "obs_clip_low", "obs_clip_high"], "obs_normalized", vec![])
        }
        None => "obs".to_string(),
    };
    let to_float = Message::default().string(1, "to").int(3, FLOAT.into()).int(20, 2);
    g.node("Cast", &[&x], "x0", vec![to_float])
}

/// The actor's MLP on value `x`: MatMul, Add and the activation per hidden layer, then the
/// linear output. Returns the output's name.
fn actor_network(g: &mut Graph, mlp: &Mlp, mut x: String) -> String {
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
    x
}

/// The `logits` and `action` outputs of a discrete policy whose network output is `x`: per
/// component, the ArgMax of its slice of the (masked) logits, plus its `start`.
fn categorical_mode(g: &mut Graph, x: &str, space: &ActionSpace, masked: bool) {
    let nvec = space.nvec().expect("a discrete space");
    let start = match space {
        ActionSpace::Discrete { start, .. } => vec![*start],
        ActionSpace::MultiDiscrete { start, .. } => start.clone(),
        ActionSpace::Box { .. } => unreachable!("a discrete space"),
    };
    g.node("Identity", &[x], "logits", vec![]);
    let scores = if masked {
        g.constant(f32_tensor("masked_logit", &[], &[MASKED_LOGIT]));
        g.node("Where", &["action_mask", "logits", "masked_logit"], "logits_masked", vec![])
    } else {
        "logits".to_string()
    };
    let int_attribute =
        |name: &str, v: i64| Message::default().string(1, name).int(3, v).int(20, 2);
    g.constant(i64_tensor("component_axis", &[1], &[1]));
    let mut offset = 0;
    let mut modes = Vec::new();
    for (i, &n) in nvec.iter().enumerate() {
        let (from, to) = (format!("component{i}_from"), format!("component{i}_to"));
        g.constant(i64_tensor(&from, &[1], &[offset as i64]));
        g.constant(i64_tensor(&to, &[1], &[(offset + n) as i64]));
        let slice = g.node(
            "Slice",
            &[&scores, &from, &to, "component_axis"],
            &format!("component{i}_logits"),
            vec![],
        );
        let attributes = vec![int_attribute("axis", 1), int_attribute("keepdims", 1)];
        modes.push(g.node("ArgMax", &[&slice], &format!("component{i}_index"), attributes));
        offset += n;
    }
    let refs: Vec<&str> = modes.iter().map(String::as_str).collect();
    let index = g.node("Concat", &refs, "action_index", vec![int_attribute("axis", 1)]);
    g.constant(i64_tensor("action_start", &[start.len()], &start));
    g.node("Add", &[&index, "action_start"], "action", vec![]);
}

/// The ModelProto of graph `g`, with its inputs and outputs.
fn model_bytes(
    g: Graph,
    checkpoint: &Checkpoint,
    spec: &EnvSpec,
    inputs: Vec<Message>,
    outputs: Vec<Message>,
) -> Vec<u8> {
    let out = match spec.action_space {
        ActionSpace::Box { .. } => "float32 mean action out",
        _ => "float32 logits and int64 most likely action out",
    };
    let doc = format!(
        "cinder {} policy for {} ({} env steps): raw float64 obs in, {out}",
        checkpoint.meta.algo, spec.id, checkpoint.meta.env_steps
    );
    let mut graph = g.nodes.into_iter().fold(Message::default(), |m, n| m.message(1, n));
    graph = graph.string(2, "cinder_policy");
    graph = g.initializers.into_iter().fold(graph, |m, t| m.message(5, t));
    graph = graph.string(10, &doc);
    graph = inputs.into_iter().fold(graph, |m, i| m.message(11, i));
    graph = outputs.into_iter().fold(graph, |m, o| m.message(12, o));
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

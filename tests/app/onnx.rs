//! ONNX export: the exported graph, run in onnxruntime (the pinned Python venv of
//! `scripts/reference/venv.sh`), gives cinder's own deterministic actions to within float32
//! rounding, with the observation normalisation folded in, for tanh and relu networks with
//! and without the mean squash.

use std::path::Path;
use std::process::Command;

use cinder::config::Config;
use cinder::export::{ExportOptions, export_onnx};
use cinder::policy::Policy;
use cinder::train::{TrainOptions, train};

const PPO: &str = r#"
[env]
id = "Pendulum-v1"
n_envs = 2
[agent]
algo = "ppo"
n_steps = 64
minibatch_size = 32
n_epochs = 2
[train]
total_steps = 1024
normalize_obs = true
[eval]
every = 0
episodes = 2
"#;

fn check(name: &str, overrides: &[&str]) {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let config = Config::from_toml_str(PPO, name, &overrides).unwrap();
    let dir = std::env::temp_dir().join(format!("cinder-onnx-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    train(&config, &TrainOptions::new(&dir), &mut []).unwrap();

    let mut policy = Policy::load(&dir.join("last")).unwrap();
    let model = dir.join("policy.onnx");
    let out =
        export_onnx(policy.checkpoint(), policy.spec(), &model, ExportOptions::default()).unwrap();
    assert!(out.normalizes_obs);
    // Observations over and past the range the run saw (the clip at ±10 std included).
    let obs: Vec<Vec<f64>> = (0..64)
        .map(|i| {
            let th = i as f64 * 0.4;
            vec![th.cos(), th.sin(), (i as f64 - 32.0) * 0.5]
        })
        .collect();
    let actions: Vec<Vec<f64>> = obs.iter().map(|o| policy.act(o, None, true).unwrap()).collect();
    let cases = dir.join("cases.json");
    let json = serde_json::json!({ "obs": obs, "actions": actions });
    std::fs::write(&cases, json.to_string()).unwrap();

    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/onnx/run_onnx.py");
    let run =
        Command::new(crate::venv_python()).arg(script).arg(&model).arg(&cases).output().unwrap();
    let (stdout, stderr) =
        (String::from_utf8_lossy(&run.stdout), String::from_utf8_lossy(&run.stderr));
    assert!(run.status.success(), "{name}: {stdout}{stderr}");
    assert!(stdout.contains("64 observations"), "{stdout}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn exported_policies_act_as_cinder_does_in_onnxruntime() {
    check("tanh", &[]);
    check("relu_squash", &["nn.activation=\"relu\"", "nn.squash_mean=true"]);
    // gSDE explores differently; its deterministic action is the same mean network's.
    check("sde", &["nn.sde=true", "nn.sde_sample_freq=4"]);
}

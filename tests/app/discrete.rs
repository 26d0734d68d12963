//! A discrete policy through the app, as a user drives it: PPO on CartPole-v1 (Discrete(2))
//! stopped and resumed logs what an uninterrupted run does, `cinder eval` plays it, its ONNX
//! export, with and without the action-mask input, gives cinder's actions and logits in
//! onnxruntime, and `cinder render` draws its episode. (It shares the stop-and-resume helpers
//! of `resume`.)

use std::path::Path;
use std::process::Command;

use cinder::agents::load_networks;
use cinder::checkpoint::Checkpoint;
use cinder::export::{ExportOptions, export_onnx};
use cinder::nn::HostActorCritic;
use cinder::policy::Policy;

use super::resume::{assert_same_run, check, cinder, config_file, eval_steps, resume, tmp, train};

/// PPO on CartPole-v1, small: batch 256 on 4 copies, normalised observations.
const PPO_CARTPOLE: &str = r#"
[env]
id = "CartPole-v1"
n_envs = 4
[agent]
algo = "ppo"
n_steps = 64
n_epochs = 4
minibatch_size = 64
lr = 1e-3
[train]
seed = 5
total_steps = 4096
normalize_obs = true
normalize_reward = false
checkpoint_steps = [2048]
[eval]
every = 1024
episodes = 4
"#;

#[test]
fn a_discrete_run_resumes_evaluates_and_exports() {
    let config = config_file("ppo-cartpole", PPO_CARTPOLE);
    let (whole, pieces) = (tmp("cartpole-whole"), tmp("cartpole-pieces"));
    check(&train(&config, &whole, &[]));
    let out = check(&train(&config, &pieces, &["--stop-after-steps", "1500"]));
    assert!(out.contains("stopped at 1536 env steps"), "{out}");
    check(&resume(&pieces, &[]));
    assert_eq!(eval_steps(&whole), [0, 1024, 2048, 3072, 4096]);
    assert_same_run(&whole, &pieces);

    let best = whole.join("best");
    let out = check(&cinder(&["eval", "--checkpoint", best.to_str().unwrap(), "--json"]));
    let eval: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(eval["returns"].as_array().unwrap().len(), 4, "{out}");

    let model = whole.join("policy.onnx");
    let out = check(&cinder(&[
        "export",
        "--checkpoint",
        best.to_str().unwrap(),
        "-o",
        model.to_str().unwrap(),
    ]));
    assert!(out.contains("logits float32 [batch, 2], action int64 [batch, 1]"), "{out}");
    onnx_matches(&best, &model, false);
    let masked = whole.join("policy_masked.onnx");
    onnx_matches(&best, &masked, true);

    // One frame per step of the evaluation episode, plus the reset's, at Gymnasium's 600 × 400.
    let frames = whole.join("frames");
    let args = ["render", "--checkpoint", best.to_str().unwrap(), "--episodes", "1", "-o"];
    let out = check(&cinder(&[&args[..], &[&format!("{}/", frames.display())]].concat()));
    let length = eval["lengths"][0].as_u64().unwrap() as usize;
    let pngs = std::fs::read_dir(&frames).unwrap().count();
    assert_eq!(pngs, length + 1, "{out}");
    let first = std::fs::read_dir(&frames).unwrap().next().unwrap().unwrap().path();
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(first).unwrap()));
    let info = decoder.read_info().unwrap();
    assert_eq!((info.info().width, info.info().height), (600, 400));
    for d in [whole, pieces] {
        std::fs::remove_dir_all(d).unwrap();
    }
    std::fs::remove_file(config).unwrap();
}

/// Runs the export at `model` (written here first if `masked`) in onnxruntime on 64 raw
/// observations (under masks that allow one action in every third row, if `masked`) and
/// checks its int64 actions against `Policy::act` and its logits against cinder's networks.
fn onnx_matches(checkpoint_dir: &Path, model: &Path, masked: bool) {
    let mut policy = Policy::load(checkpoint_dir).unwrap();
    let spec = policy.spec().clone();
    if masked {
        let options = ExportOptions { action_mask: true };
        let out = export_onnx(policy.checkpoint(), &spec, model, options).unwrap();
        assert_eq!((out.logits_dim, out.action_mask), (Some(2), true));
    }
    // Observations over and past what the run saw (the normalisation's clip included).
    let obs: Vec<Vec<f64>> = (0..64)
        .map(|i| {
            let t = i as f64;
            vec![
                (t * 0.31).sin() * 2.0,
                (t * 0.17).cos() * 3.0,
                (t * 0.53).sin() * 0.3,
                (t * 0.11).cos() * 4.0,
            ]
        })
        .collect();
    let masks: Vec<Vec<bool>> = (0..64)
        .map(|i| if i % 3 == 0 { vec![i % 2 == 0, i % 2 == 1] } else { vec![true; 2] })
        .collect();
    let actions: Vec<Vec<f64>> = obs
        .iter()
        .zip(&masks)
        .map(|(o, m)| policy.act(o, masked.then_some(m.as_slice()), true).unwrap())
        .collect();
    if masked {
        assert!(
            actions.iter().zip(&masks).all(|(a, m)| m[a[0] as usize]),
            "masked actions never chosen"
        );
    }
    let checkpoint = Checkpoint::open(checkpoint_dir).unwrap();
    let networks = load_networks(checkpoint_dir, &spec, &checkpoint.config.nn).unwrap();
    let host = HostActorCritic::from_model(&networks);
    let norm = checkpoint.normalizers.obs.as_ref().unwrap();
    let logits: Vec<Vec<f32>> = obs.iter().map(|o| host.means(&norm.normalize(o))).collect();
    let mut cases = serde_json::json!({ "obs": obs, "actions": actions, "logits": logits });
    if masked {
        cases["masks"] = serde_json::json!(masks);
    }
    let file = model.with_extension("json");
    std::fs::write(&file, cases.to_string()).unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/onnx/run_onnx.py");
    let run =
        Command::new(crate::venv_python()).arg(script).arg(model).arg(&file).output().unwrap();
    let (stdout, stderr) =
        (String::from_utf8_lossy(&run.stdout), String::from_utf8_lossy(&run.stderr));
    assert!(run.status.success(), "masked {masked}: {stdout}{stderr}");
    assert!(stdout.contains("64 observations") && stdout.contains("actions equal"), "{stdout}");
}

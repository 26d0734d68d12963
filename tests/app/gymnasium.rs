//! Gymnasium envs run in Python (`backend = "gymnasium"`, the pinned venv of
//! `scripts/reference/venv.sh`): bridged CartPole-v1 and Pendulum-v1 step as cinder's own ports
//! do, bit for bit; an env of one's own (tests/fixtures/gymnasium/cinder_test_envs.py) trains,
//! evaluates, exports and resumes with each kind of action; an env that raises, hangs, dies,
//! or has a space cinder does not take ends the run with its error, in bounded time.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use cinder::envs::gymnasium::{GymnasiumEnv, GymnasiumSource};
use cinder::envs::{Action, Env, EnvKwargs, make_many};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{fresh_tmp, venv_python};

const TEST_ENVS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/gymnasium");

fn tmp(name: &str) -> PathBuf {
    fresh_tmp("gymnasium", name)
}

fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}

/// Each episode starts the bridged env from `reset(seed)` and cinder's port from the state
/// Gymnasium drew (the ports draw their own resets with another generator); then both take
/// the same random actions (every other one sent ahead with `send_step`, as a VecEnv does), and
/// every observation, reward, flag and state must be equal to the bit, to the episode's end
/// (termination, or the time limit's truncation).
#[test]
fn bridged_cartpole_and_pendulum_step_as_cinders_ports_bit_for_bit() {
    let python = venv_python();
    for id in ["CartPole-v1", "Pendulum-v1"] {
        let source = GymnasiumSource {
            python: python.clone(),
            id: id.into(),
            kwargs: EnvKwargs::new(),
            timeout: Duration::from_secs(60),
        };
        let mut bridged = GymnasiumEnv::make_many(&source, 1).unwrap().remove(0);
        let mut port = make_many(id, 1).unwrap().remove(0);
        assert_eq!(bridged.spec(), port.spec(), "{id}: the spec read from Gymnasium's spaces");
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut steps = 0;
        for seed in [0, 1, 42, 1234, u64::MAX] {
            let obs = bridged.reset(Some(seed)).unwrap();
            port.reset(Some(0)).unwrap();
            let state = bridged.state();
            assert_eq!(bits(&port.set_state(&state).unwrap()), bits(&obs), "{id} seed {seed}");
            for t in 1.. {
                let (discrete, values) = match id {
                    "CartPole-v1" => (rng.random_range(0..2), Vec::new()),
                    _ => (0, vec![rng.random_range(-3.0..3.0)]),
                };
                let action = if values.is_empty() {
                    Action::Discrete(discrete)
                } else {
                    Action::Box(&values)
                };
                // Every other step is sent ahead first, as a VecEnv sends its copies' steps.
                if t % 2 == 0 {
                    bridged.send_step(action).unwrap();
                }
                let (a, b) = (bridged.step(action).unwrap(), port.step(action).unwrap());
                let at = format!("{id} seed {seed} step {t}");
                assert_eq!(bits(&a.obs), bits(&b.obs), "{at}: obs");
                assert_eq!(a.reward.to_bits(), b.reward.to_bits(), "{at}: reward");
                assert_eq!((a.terminated, a.truncated), (b.terminated, b.truncated), "{at}");
                assert_eq!(bits(&bridged.state()), bits(&port.state()), "{at}: state");
                steps += 1;
                if a.terminated || a.truncated {
                    if id == "Pendulum-v1" {
                        assert!(a.truncated && t == 200, "{at}: Pendulum ends at its time limit");
                    }
                    break;
                }
            }
        }
        assert!(steps > 100, "{id}: {steps} steps compared");
        // A step sent ahead must be collected by the step with its action.
        bridged.reset(Some(0)).unwrap();
        let (zero, one) = ([0.0], [1.0]);
        let (a, b) = match id {
            "CartPole-v1" => (Action::Discrete(0), Action::Discrete(1)),
            _ => (Action::Box(&zero), Action::Box(&one)),
        };
        bridged.send_step(a).unwrap();
        let e = bridged.step(b).unwrap_err().to_string();
        assert!(e.contains("another action than the one send_step sent ahead"), "{e}");
    }
}

/// LunarLander-v3 (Box2D, the pinned venv's) is made with its spaces, with and without
/// `continuous`; its snapshot is refused, since it pickles as a fresh env.
#[test]
fn lunar_lander_is_made_and_refuses_snapshots_it_cannot_hold() {
    let mut source = GymnasiumSource {
        python: venv_python(),
        id: "LunarLander-v3".into(),
        kwargs: EnvKwargs::new(),
        timeout: Duration::from_secs(60),
    };
    let mut env = GymnasiumEnv::new(&source).unwrap();
    let spec = env.spec().clone();
    assert_eq!((spec.obs_dim, spec.max_episode_steps), (8, 1000));
    assert_eq!(spec.action_space, cinder::envs::ActionSpace::discrete(4));
    env.reset(Some(3)).unwrap();
    let e = env.snapshot().unwrap_err().to_string();
    assert!(
        e.starts_with(
            "LunarLander-v3 (pickle: TypeError: LunarLander pickles as a fresh env made from its \
             constructor arguments (gymnasium.utils.EzPickle), not as its current state) does \
             not support snapshots"
        ),
        "{e}"
    );
    source.kwargs.insert("continuous".into(), toml::Value::Boolean(true));
    let env = GymnasiumEnv::new(&source).unwrap();
    let boxed = cinder::envs::ActionSpace::Box { low: vec![-1.0; 2], high: vec![1.0; 2] };
    assert_eq!(env.spec().action_space, boxed);
}

/// `cinder` with the test envs importable (`module:Env-v0` ids).
fn cinder(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cinder"))
        .args(args)
        .env("PYTHONPATH", TEST_ENVS)
        .output()
        .expect("cinder runs")
}

/// A config on `cinder_test_envs:<env>` with `kwargs` (TOML lines of `[env.kwargs]`).
fn config(dir: &Path, env: &str, extra_env: &str, kwargs: &str) -> PathBuf {
    let python = venv_python();
    let text = format!(
        "[env]\nid = \"{env}\"\nbackend = \"gymnasium\"\npython = {python:?}\nn_envs = 4\n\
         {extra_env}\n[env.kwargs]\n{kwargs}\n\n[agent]\nalgo = \"ppo\"\ngamma = 0.9\nn_steps = 64\n\
         minibatch_size = 64\nn_epochs = 4\nlr = 3e-3\n\n[nn]\nactor_hidden = [16]\n\
         critic_hidden = [16]\n\n[eval]\nevery = 1024\nepisodes = 4\n",
    );
    std::fs::create_dir_all(dir).unwrap();
    let path = dir.join("config.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn train(config: &Path, run: &Path, steps: u64, extra: &[&str]) -> Output {
    let steps = steps.to_string();
    let mut args = vec!["train", "--config", config.to_str().unwrap(), "--quiet"];
    args.extend(["--run-dir", run.to_str().unwrap(), "--total-steps", &steps]);
    args.extend(extra);
    cinder(&args)
}

fn eval_returns(run: &Path) -> Vec<f64> {
    let text = std::fs::read_to_string(run.join("eval.csv")).unwrap();
    text.lines().skip(1).map(|l| l.split(',').nth(1).unwrap().parse().unwrap()).collect()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn a_python_env_of_ones_own_trains_evaluates_and_exports() {
    let dir = tmp("own");
    let config = config(&dir, "cinder_test_envs:Target-v0", "", "");
    let run = dir.join("run");
    let out = train(&config, &run, 8192, &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    let returns = eval_returns(&run);
    // Untrained, the point drifts around its start (about -20 over 20 steps); trained, it goes
    // to 0 within a few steps.
    let (first, last) = (returns[0], *returns.last().unwrap());
    assert!(last > -8.0 && last > first + 5.0, "eval returns {returns:?}");

    let best = run.join("best");
    let out = cinder(&["eval", "--checkpoint", best.to_str().unwrap(), "--episodes", "3"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let onnx = dir.join("policy.onnx");
    let out =
        cinder(&["export", "--checkpoint", best.to_str().unwrap(), "-o", onnx.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(std::fs::metadata(&onnx).unwrap().len() > 0);
}

#[test]
fn discrete_and_multi_discrete_python_envs_train() {
    for kind in ["discrete", "multi_discrete"] {
        let dir = tmp(kind);
        let config =
            config(&dir, "cinder_test_envs:Target-v0", "", &format!("action_kind = {kind:?}"));
        let run = dir.join("run");
        let out = train(&config, &run, 10240, &[]);
        assert!(out.status.success(), "{kind}: {}", stderr(&out));
        // Moves of ±0.5 get the point near 0 in a few steps: the best return from these
        // starts is about -2.6 (here, the untrained policy's about -7).
        let returns = eval_returns(&run);
        let (first, last) = (returns[0], *returns.last().unwrap());
        assert!(last > -4.0 && last > first + 3.0, "{kind}: eval returns {returns:?}");
    }
}

/// A pickled env continues bit for bit: a run stopped and resumed ends with the checkpoint of
/// a run never stopped.
#[test]
fn a_picklable_python_env_resumes_bit_for_bit() {
    let dir = tmp("resume");
    // A Gymnasium env: the checkpoints are compared in this process, which has no PYTHONPATH.
    let config = config(&dir, "CartPole-v1", "", "");
    let (whole, parts) = (dir.join("whole"), dir.join("parts"));
    let out = train(&config, &whole, 4096, &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    let out = train(&config, &parts, 4096, &["--stop-after-steps", "2048"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let out = cinder(&["train", "--resume", parts.to_str().unwrap(), "--quiet"]);
    assert!(out.status.success(), "{}", stderr(&out));
    crate::support::assert_same_checkpoint(&whole.join("last"), &parts.join("last"));
    assert_eq!(eval_returns(&whole), eval_returns(&parts));
}

/// A run ended by the env: its error, in bounded time, with the last good checkpoint kept.
fn failed_run(name: &str, env: &str, extra_env: &str, kwargs: &str) -> (String, PathBuf) {
    let dir = tmp(name);
    let config = config(&dir, env, extra_env, kwargs);
    let run = dir.join("run");
    let start = Instant::now();
    let out = train(&config, &run, 20_000, &[]);
    assert!(start.elapsed() < Duration::from_secs(60), "{name}: {:?}", start.elapsed());
    assert!(!out.status.success(), "{name}: the run failed");
    let err = stderr(&out);
    (err.lines().last().unwrap_or_default().to_string(), run)
}

#[test]
fn a_python_env_that_raises_hangs_or_dies_ends_the_run_with_its_error() {
    let target = "cinder_test_envs:Target-v0";
    // 1500 steps of one copy: after the evaluation at 1024 steps has written last/.
    let (err, run) = failed_run("raise", target, "", "fail = \"raise\"\nat = 1500");
    let file = Path::new(TEST_ENVS).join("cinder_test_envs.py");
    let source = std::fs::read_to_string(&file).unwrap();
    let line = 1 + source.lines().position(|l| l.contains("raise ValueError")).unwrap();
    let raised = format!(
        "the Python env raised ValueError: the target env broke (at {}, line {line}, in step), \
         in step; last good checkpoint: {}",
        file.display(),
        run.join("last").display()
    );
    assert!(err.contains(&raised) && err.contains("environment error at env step"), "{err}");
    assert!(run.join("last/resume.json").is_file(), "the last good checkpoint is kept");

    let (err, _) = failed_run("hang", target, "python_timeout = 2", "fail = \"hang\"\nat = 300");
    assert!(err.contains("gave no answer to step within 2s and was stopped"), "{err}");

    let (err, _) = failed_run("exit", target, "", "fail = \"exit\"\nat = 300");
    assert!(err.contains("it exited (exit status: 3) during step"), "{err}");
}

#[test]
fn python_envs_cinder_cannot_drive_are_refused_in_one_line() {
    let (err, _) = failed_run("dict", "cinder_test_envs:DictObs-v0", "", "");
    assert!(
        err.contains(
            "cinder_test_envs:DictObs-v0: its observation space Dict('x': Box(-10.0, 10.0, (1,), \
             float64)) is not supported (cinder takes Box observations"
        ),
        "{err}"
    );
    let (err, _) = failed_run("unknown", "cinder_test_envs:Nothing-v0", "", "");
    assert!(err.contains("raised gymnasium.error.NameNotFound") && err.contains("gymnasium.make"));
    let (err, _) = failed_run("argument", "cinder_test_envs:Target-v0", "", "speed = 2");
    assert!(err.contains("TypeError") && err.contains("'speed'"), "{err}");
    let dir = tmp("no-python");
    let path = config(&dir, "CartPole-v1", "", "");
    let text = std::fs::read_to_string(&path).unwrap();
    let python = format!("python = {:?}", venv_python());
    std::fs::write(&path, text.replace(&python, "python = \"/no/python\"")).unwrap();
    let err = stderr(&train(&path, &dir.join("run"), 1000, &[]));
    assert!(err.contains("cannot start the Python interpreter \"/no/python\""), "{err}");
}

/// A sweep of a Python env's runs, reported and plotted, a tuning study of it; a checkpoint of
/// one rendered from the frames the env draws itself (one PNG per step and the reset, at Gymnasium's 600 × 400).
#[test]
fn a_python_envs_runs_sweep_report_plot_tune_and_render() {
    let dir = tmp("sweep");
    let config = config(&dir, "CartPole-v1", "", "");
    let sweep = dir.join("sweep");
    let (config, sweep_dir) = (config.to_str().unwrap(), sweep.to_str().unwrap());
    let out = cinder(&[
        "sweep",
        "--config",
        config,
        "--seeds",
        "0-1",
        "--total-steps",
        "1024",
        "--jobs",
        "2",
        "--out",
        sweep_dir,
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let out = cinder(&["report", sweep_dir]);
    assert!(out.status.success(), "{}", stderr(&out));
    let report = String::from_utf8_lossy(&out.stdout);
    assert!(report.contains("CartPole-v1") && report.contains("| 2 "), "{report}");
    let plot = dir.join("curve.svg");
    let out = cinder(&["plot", sweep_dir, "--out", plot.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let study = dir.join("study");
    let out = cinder(&[
        "tune",
        "--config",
        config,
        "--space",
        "agent.lr=loguniform:1e-4:1e-2",
        "--trials",
        "2",
        "--total-steps",
        "1024",
        "--out",
        study.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(String::from_utf8_lossy(&out.stdout).contains("2 complete"));

    let run = std::fs::read_dir(&sweep).unwrap().flatten().find(|e| e.path().is_dir()).unwrap();
    let checkpoint = run.path().join("s0/last");
    let frames = dir.join("frames/");
    let args = ["render", "--checkpoint", checkpoint.to_str().unwrap(), "-o"];
    let out = cinder(&[&args[..], &[frames.to_str().unwrap()]].concat());
    assert!(out.status.success(), "{}", stderr(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let length: usize = stdout
        .lines()
        .find_map(|l| l.trim().strip_prefix("returns: "))
        .and_then(|r| r.parse::<f64>().ok())
        .map(|r| r as usize)
        .expect("one episode's return, its length for CartPole");
    let mut pngs: Vec<PathBuf> =
        std::fs::read_dir(&frames).unwrap().map(|e| e.unwrap().path()).collect();
    pngs.sort();
    assert_eq!(pngs.len(), length + 1, "{stdout}");
    let decode = |path: &Path| {
        let decoder =
            png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        ((info.width, info.height), buf)
    };
    let (first, last) = (decode(&pngs[0]), decode(pngs.last().unwrap()));
    assert_eq!(first.0, (600, 400));
    assert_ne!(first.1, last.1, "the cart moved");

    let out = cinder(&[
        "render",
        "--checkpoint",
        checkpoint.to_str().unwrap(),
        "--width",
        "300",
        "--height",
        "200",
        "-o",
        dir.join("small/").to_str().unwrap(),
    ]);
    let err = stderr(&out);
    assert!(err.contains("a Gymnasium env (CartPole-v1) draws its own frames"), "{err}");
}

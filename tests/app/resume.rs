//! Resuming: env snapshots continue bit for bit; a run stopped (by `--stop-after-steps` or
//! SIGINT) and resumed writes the same logs as one never stopped; logs written after the last
//! checkpoint are cut off; a diverged run stops and keeps a good `last/`; bad resumes are
//! refused in one line.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use crate::support::assert_same_checkpoint;
use cinder::envs::{Action, Env, Pendulum, Walker2d, Walker2dModel, make_many};
use cinder::logger::tensorboard::read_scalars;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// PPO on Pendulum, small enough for a test: batch 256, evaluations off the batch grid (every
/// 700 steps) and at two milestones.
const PPO_PENDULUM: &str = r#"
[env]
id = "Pendulum-v1"
n_envs = 4
[agent]
algo = "ppo"
n_steps = 64
n_epochs = 4
minibatch_size = 64
lr = 1e-3
anneal_lr = true
[train]
seed = 7
total_steps = 3072
normalize_obs = true
normalize_reward = true
checkpoint_steps = [1024, 2048]
target_return = -1400.0
[eval]
every = 700
episodes = 3
"#;

/// PPO on Walker2d: batch 512 on two threads, 4096 steps.
const PPO_WALKER: &str = r#"
[env]
id = "Walker2d-v4"
n_envs = 4
threads = 2
[agent]
algo = "ppo"
n_steps = 128
n_epochs = 2
minibatch_size = 128
lr = 3e-4
[train]
seed = 3
total_steps = 4096
normalize_obs = true
normalize_reward = true
checkpoint_steps = [2048]
[eval]
every = 1500
episodes = 2
"#;

pub(super) fn cinder(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cinder"))
        .args(args)
        .env("RUST_LOG", "warn")
        .output()
        .expect("cinder runs")
}

pub(super) fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cinder-resume-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Writes `toml` as a config file next to where the run directories go.
pub(super) fn config_file(name: &str, toml: &str) -> PathBuf {
    let path =
        std::env::temp_dir().join(format!("cinder-resume-{}-{name}.toml", std::process::id()));
    std::fs::write(&path, toml).unwrap();
    path
}

pub(super) fn check(out: &Output) -> String {
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(out.status.success(), "{}\n{stdout}", String::from_utf8_lossy(&out.stderr));
    stdout
}

pub(super) fn train(config: &Path, dir: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "train",
        "--config",
        config.to_str().unwrap(),
        "--quiet",
        "--run-dir",
        dir.to_str().unwrap(),
    ];
    args.extend(extra);
    cinder(&args)
}

pub(super) fn resume(dir: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["train", "--resume", dir.to_str().unwrap(), "--quiet"];
    args.extend(extra);
    cinder(&args)
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// `train.csv` without its wall-clock columns.
fn train_csv_without_wall_clock(dir: &Path) -> Vec<Vec<String>> {
    let text = read(&dir.join("train.csv"));
    let rows: Vec<Vec<&str>> = text.lines().map(|l| l.split(',').collect()).collect();
    let keep: Vec<usize> =
        (0..rows[0].len()).filter(|&i| !["wall_s", "sps"].contains(&rows[0][i])).collect();
    rows.iter().map(|r| keep.iter().map(|&i| r[i].to_string()).collect()).collect()
}

pub(super) fn eval_steps(dir: &Path) -> Vec<u64> {
    read(&dir.join("eval.csv"))
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect()
}

fn events_file(dir: &Path) -> PathBuf {
    let files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().unwrap().to_string_lossy().starts_with("events.out.tfevents"))
        .collect();
    assert_eq!(files.len(), 1, "one TensorBoard file: {files:?}");
    files[0].clone()
}

fn summary(dir: &Path) -> serde_json::Value {
    let mut json: serde_json::Value =
        serde_json::from_str(&read(&dir.join("summary.json"))).unwrap();
    // Timings differ from run to run.
    for key in ["wall_s", "train_sps", "time"] {
        json.as_object_mut().unwrap().remove(key);
    }
    json
}

fn checkpoint_steps(checkpoint: &Path) -> u64 {
    let meta: serde_json::Value =
        serde_json::from_str(&read(&checkpoint.join("meta.json"))).unwrap();
    meta["env_steps"].as_u64().unwrap()
}

/// The step of the best of `dir`'s evaluations up to `step` (the first of equal ones).
fn best_step(dir: &Path, step: u64) -> u64 {
    let rows: Vec<(u64, f64)> = read(&dir.join("eval.csv"))
        .lines()
        .skip(1)
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            (cells[0].parse().unwrap(), cells[1].parse().unwrap())
        })
        .filter(|r| r.0 <= step)
        .collect();
    let highest = rows.iter().map(|r| r.1).fold(f64::NEG_INFINITY, f64::max);
    rows.iter().find(|r| r.1 == highest).unwrap().0
}

/// Asserts that run `b` logged exactly what run `a` did (TensorBoard included) and summarised
/// it alike.
pub(super) fn assert_same_run(a: &Path, b: &Path) {
    assert_eq!(read(&a.join("eval.csv")), read(&b.join("eval.csv")), "eval.csv");
    assert_eq!(train_csv_without_wall_clock(a), train_csv_without_wall_clock(b), "train.csv");
    assert_eq!(summary(a), summary(b), "summary.json");
    // Values as bits: NaN (no episode ended in an update) equals itself.
    let scalars = |dir: &Path| -> Vec<(String, i64, u32)> {
        read_scalars(&events_file(dir))
            .unwrap()
            .into_iter()
            .filter(|s| !s.tag.ends_with("wall_s") && !s.tag.ends_with("sps"))
            .map(|s| (s.tag, s.step, s.value.to_bits()))
            .collect()
    };
    assert_eq!(scalars(a), scalars(b), "TensorBoard scalars");
    let milestones = std::fs::read_dir(a.join("checkpoints")).unwrap().map(|e| e.unwrap().path());
    for checkpoint in milestones.chain([a.join("best"), a.join("last")]) {
        assert_same_checkpoint(&checkpoint, &b.join(checkpoint.strip_prefix(a).unwrap()));
    }
}

/// Builds a fresh env.
type MakeEnv = Box<dyn Fn() -> Box<dyn Env>>;

/// A registry env's maker.
fn registered(id: &'static str) -> (&'static str, MakeEnv) {
    (id, Box::new(move || make_many(id, 1).unwrap().pop().unwrap()))
}

/// Snapshots continue bit for bit: Pendulum, Walker2d, and the MuJoCo tasks that read the
/// kinematics between steps (Ant's and Reacher-v4's body positions, Humanoid's centre of mass,
/// the humanoids' tendons in their v5 reset info).
#[test]
fn snapshots_continue_bit_for_bit() {
    let model = Walker2dModel::load_default().expect("run scripts/setup_mujoco.sh");
    let make: [(&str, MakeEnv); 6] = [
        ("Pendulum-v1", Box::new(|| Box::new(Pendulum::new()) as Box<dyn Env>)),
        ("Walker2d-v4", Box::new(move || Box::new(Walker2d::new(&model)) as Box<dyn Env>)),
        registered("Ant-v5"),
        registered("Reacher-v4"),
        registered("Humanoid-v4"),
        registered("HumanoidStandup-v5"),
    ];
    for (id, make) in &make {
        let mut env = make();
        let act_dim = env.spec().act_dim();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut actions =
            move || -> Vec<f64> { (0..act_dim).map(|_| rng.random_range(-1.0..1.0)).collect() };
        env.reset(Some(4)).unwrap();
        for _ in 0..150 {
            let step = env.step(Action::Box(&actions())).unwrap();
            if step.terminated || step.truncated {
                env.reset(None).unwrap();
            }
        }
        // Through JSON text, as a checkpoint stores it.
        let text = serde_json::to_string(&env.snapshot().unwrap()).unwrap();
        let mut copy = make();
        copy.reset(Some(99)).unwrap();
        copy.restore(&serde_json::from_str(&text).unwrap()).unwrap();
        assert_eq!(
            serde_json::to_string(&copy.snapshot().unwrap()).unwrap(),
            text,
            "{id}: snapshot of the copy"
        );
        assert_eq!(copy.state(), env.state(), "{id}");
        // Long enough for episode ends, hence resets drawing from the restored random streams.
        let (mut episodes, mut t) = (0, 0);
        while episodes < 3 || t < 500 {
            let action = actions();
            let (a, b) =
                (env.step(Action::Box(&action)).unwrap(), copy.step(Action::Box(&action)).unwrap());
            assert_eq!(a, b, "{id}: step {t} after the restore");
            assert_eq!(env.info(), copy.info(), "{id}");
            if a.terminated || a.truncated {
                assert_eq!(
                    env.reset(None).unwrap(),
                    copy.reset(None).unwrap(),
                    "{id}: reset after step {t}"
                );
                episodes += 1;
            }
            t += 1;
        }
        // Right after a reset, the info is the reset's, of the restored state.
        env.reset(Some(7)).unwrap();
        let mut copy = make();
        copy.reset(Some(8)).unwrap();
        copy.restore(&env.snapshot().unwrap()).unwrap();
        assert_eq!(env.info(), copy.info(), "{id}: the reset info after a restore");
        assert!(
            copy.restore(&serde_json::json!({"elapsed": 3})).is_err(),
            "{id}: a bad snapshot is refused"
        );
    }
}

#[test]
fn a_stopped_and_resumed_pendulum_run_logs_what_an_uninterrupted_one_does() {
    let config = config_file("ppo-pendulum", PPO_PENDULUM);
    let whole = tmp("whole");
    check(&train(&config, &whole, &[]));
    let steps = eval_steps(&whole);
    assert_eq!(steps, [0, 768, 1024, 1536, 2048, 2304, 2816, 3072]);

    // Stopped at 1024 (before that step's milestone evaluation), at 1280, at 2304, then finished.
    let pieces = tmp("pieces");
    let out = check(&train(&config, &pieces, &["--stop-after-steps", "1000"]));
    assert!(out.contains("stopped at 1024 env steps"), "{out}");
    assert!(out.contains(&format!("cinder train --resume {}", pieces.display())), "{out}");
    assert!(!pieces.join("summary.json").exists());
    assert_eq!(checkpoint_steps(&pieces.join("last")), 1024);
    // The stop waited for the evaluation at 768, under way since then: last/ holds its result,
    // with its row for the resumed run to log at the next evaluation point (1024), as the
    // uninterrupted run does; the stopped run's eval.csv has it past the checkpoint meanwhile.
    assert_eq!(eval_steps(&pieces), [0, 768]);
    let resume_json: serde_json::Value =
        serde_json::from_str(&read(&pieces.join("last/resume.json"))).unwrap();
    let loop_state = &resume_json["loop_state"];
    assert_eq!(loop_state["last_eval"]["env_steps"], 768);
    assert_eq!(loop_state["unlogged_eval"]["point"]["env_steps"], 768, "{loop_state}");
    assert_eq!(checkpoint_steps(&pieces.join("best")), best_step(&pieces, 768));
    // A best/ candidate left by a session that quit at once: resuming removes it.
    std::fs::create_dir(pieces.join(".best.tmp-1")).unwrap();

    // As if the process had been killed after logging past its checkpoint: those rows go.
    let append = |file: &str, text: &[u8]| {
        use std::io::Write;
        let path = pieces.join(file);
        std::fs::OpenOptions::new().append(true).open(path).unwrap().write_all(text).unwrap();
    };
    append("eval.csv", b"1024,-1.0,0.0,3\n");
    append("train.csv", b"1280,garbage\n");
    append(&events_file(&pieces).file_name().unwrap().to_string_lossy(), b"torn record");

    // Between two evaluation points, with the evaluation at 1024 under way.
    let out = check(&resume(&pieces, &["--stop-after-steps", "1100"]));
    assert!(out.contains("stopped at 1280 env steps"), "{out}");
    assert_eq!(eval_steps(&pieces), [0, 768, 1024]);
    let out = check(&resume(&pieces, &["--stop-after-steps", "2200"]));
    assert!(out.contains("stopped at 2304 env steps"), "{out}");
    assert!(!pieces.join(".best.tmp-1").exists());
    check(&resume(&pieces, &[]));
    assert_same_run(&whole, &pieces);
    for d in ["best", "checkpoints/step_1024", "checkpoints/step_2048"] {
        assert!(pieces.join(d).join("model.bpk").is_file(), "{d}");
    }

    // A finished run is not resumed, unless given more steps.
    let out = resume(&pieces, &[]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(stderr.contains("is finished (3072 env steps)"), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    check(&resume(&pieces, &["--total-steps", "3584"]));
    assert_eq!(*eval_steps(&pieces).last().unwrap(), 3584);
    for d in [whole, pieces] {
        std::fs::remove_dir_all(d).unwrap();
    }
    std::fs::remove_file(config).unwrap();
}

#[test]
fn a_stopped_and_resumed_walker2d_run_logs_what_an_uninterrupted_one_does() {
    let config = config_file("ppo-walker", PPO_WALKER);
    let (whole, pieces) = (tmp("walker-whole"), tmp("walker-pieces"));
    check(&train(&config, &whole, &[]));
    let out = check(&train(&config, &pieces, &["--stop-after-steps", "1700"]));
    assert!(out.contains("stopped at 2048 env steps"), "{out}");
    check(&resume(&pieces, &[]));
    assert_eq!(eval_steps(&whole), [0, 1536, 2048, 3072, 4096]);
    assert_same_run(&whole, &pieces);
    for d in [whole, pieces] {
        std::fs::remove_dir_all(d).unwrap();
    }
    std::fs::remove_file(config).unwrap();
}

/// gSDE's exploration matrices are drawn from the policy RNG at the start of each rollout and
/// every `sde_sample_freq` steps of it (3, which does not divide the 64-step rollout), so a run
/// stopped between updates and resumed explores exactly as one never stopped, for both
/// algorithms; and the noise is gSDE's (the run differs from the same config without it).
#[test]
fn gsde_runs_of_both_algorithms_resume_bit_for_bit() {
    let a2c = PPO_PENDULUM
        .replace("algo = \"ppo\"", "algo = \"a2c\"")
        .replace("n_epochs = 4\nminibatch_size = 64\n", "n_step_returns = true\n");
    for (algo, toml) in [("ppo", PPO_PENDULUM.to_string()), ("a2c", a2c)] {
        let sde = format!("{toml}[nn]\nsde = true\nsde_sample_freq = 3\nlog_std_init = -1.0\n");
        let config = config_file(&format!("{algo}-sde"), &sde);
        let (whole, pieces) =
            (tmp(&format!("{algo}-sde-whole")), tmp(&format!("{algo}-sde-pieces")));
        check(&train(&config, &whole, &[]));
        let out = check(&train(&config, &pieces, &["--stop-after-steps", "1000"]));
        assert!(out.contains("stopped at 1024 env steps"), "{algo}: {out}");
        check(&resume(&pieces, &[]));
        assert_same_run(&whole, &pieces);

        let plain = tmp(&format!("{algo}-no-sde"));
        let no_sde = sde.replace("sde = true", "sde = false");
        let plain_config = config_file(&format!("{algo}-no-sde"), &no_sde);
        check(&train(&plain_config, &plain, &[]));
        assert_ne!(read(&whole.join("eval.csv")), read(&plain.join("eval.csv")), "{algo}");
        for d in [whole, pieces, plain] {
            std::fs::remove_dir_all(d).unwrap();
        }
        for f in [config, plain_config] {
            std::fs::remove_file(f).unwrap();
        }
    }
}

/// The return statistics of `normalize_value_target` are part of the checkpoint: a run stopped
/// between updates and resumed equals one never stopped (and the option changes the run).
#[test]
fn value_target_normalisation_resumes_bit_for_bit() {
    let toml = PPO_PENDULUM
        .replace("anneal_lr = true\n", "anneal_lr = true\nnormalize_value_target = true\n");
    assert_ne!(toml, PPO_PENDULUM);
    let config = config_file("value-norm", &toml);
    let (whole, pieces) = (tmp("value-norm-whole"), tmp("value-norm-pieces"));
    check(&train(&config, &whole, &[]));
    let out = check(&train(&config, &pieces, &["--stop-after-steps", "1000"]));
    assert!(out.contains("stopped at 1024 env steps"), "{out}");
    assert!(pieces.join("last/return_stats.json").is_file(), "the statistics are checkpointed");
    check(&resume(&pieces, &[]));
    assert_same_run(&whole, &pieces);
    let (plain, plain_config) =
        (tmp("value-norm-off"), config_file("value-norm-off", PPO_PENDULUM));
    check(&train(&plain_config, &plain, &[]));
    assert_ne!(read(&whole.join("eval.csv")), read(&plain.join("eval.csv")));
    for d in [whole, pieces, plain] {
        std::fs::remove_dir_all(d).unwrap();
    }
    for f in [config, plain_config] {
        std::fs::remove_file(f).unwrap();
    }
}

#[test]
fn sigint_writes_last_and_the_run_resumes() {
    let config = config_file(
        "sigint",
        &PPO_PENDULUM.replace("total_steps = 3072", "total_steps = 10_000_000"),
    );
    let dir = tmp("sigint");
    let mut child = Command::new(env!("CARGO_BIN_EXE_cinder"))
        .args([
            "train",
            "--config",
            config.to_str().unwrap(),
            "--quiet",
            "--run-dir",
            dir.to_str().unwrap(),
        ])
        .env("RUST_LOG", "warn")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("cinder starts");
    // Interrupted once it has evaluated twice, i.e. mid-run.
    let started = Instant::now();
    while std::fs::read_to_string(dir.join("eval.csv")).map_or(0, |t| t.lines().count()) < 3 {
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "no second evaluation within 2 minutes"
        );
        assert!(child.try_wait().unwrap().is_none(), "cinder exited early");
        std::thread::sleep(Duration::from_millis(20));
    }
    let kill = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    let (stdout, stderr) =
        (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert_eq!(out.status.code(), Some(130), "{stdout}\n{stderr}");
    assert!(stdout.contains("cinder train --resume"), "{stdout}");
    assert!(stderr.contains("stopping after this update"), "{stderr}");
    assert!(dir.join("last/resume.json").is_file());

    let stopped_at = checkpoint_steps(&dir.join("last"));
    assert!(stopped_at > 0 && stopped_at.is_multiple_of(256), "stopped at {stopped_at}");
    let total = (stopped_at + 512).to_string();
    check(&resume(&dir, &["--total-steps", &total]));
    let steps = eval_steps(&dir);
    assert!(steps.windows(2).all(|w| w[0] < w[1]), "evaluations are not repeated: {steps:?}");
    assert_eq!(steps.last().unwrap().to_string(), total);
    let summary: serde_json::Value =
        serde_json::from_str(&read(&dir.join("summary.json"))).unwrap();
    assert_eq!(summary["env_steps"].as_u64().unwrap().to_string(), total);
    std::fs::remove_dir_all(&dir).unwrap();
    std::fs::remove_file(config).unwrap();
}

#[test]
fn a_diverged_run_stops_and_keeps_a_good_last_checkpoint() {
    let config = config_file("diverge", PPO_PENDULUM);
    let dir = tmp("diverge");
    let out = train(&config, &dir, &["--set", "agent.lr=1e30"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains("training diverged"), "{stderr}");
    assert!(
        stderr.contains(&format!("last good checkpoint: {}", dir.join("last").display())),
        "{stderr}"
    );

    // last/ holds the agent from before the divergence: it evaluates to its eval.csv row.
    let out =
        check(&cinder(&["eval", "--checkpoint", dir.join("last").to_str().unwrap(), "--json"]));
    let json: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(json["return_mean"].as_f64().unwrap().is_finite());
    let eval = read(&dir.join("eval.csv"));
    let row = eval.lines().last().unwrap();
    assert_eq!(row.split(',').next().unwrap(), json["env_steps"].to_string(), "{eval}");
    assert_eq!(
        row.split(',').nth(1).unwrap().parse::<f64>().unwrap(),
        json["return_mean"].as_f64().unwrap()
    );
    std::fs::remove_dir_all(&dir).unwrap();
    std::fs::remove_file(config).unwrap();
}

#[test]
fn bad_resumes_are_refused_in_one_line() {
    let config = config_file("refuse", PPO_PENDULUM);
    let dir = tmp("refuse");
    let d = dir.to_str().unwrap();
    check(&train(&config, &dir, &["--stop-after-steps", "256"]));
    let run = |args: &[&str], want: &str| {
        let out = cinder(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        assert!(stderr.contains(want), "{args:?}: {stderr}");
    };
    let c = config.to_str().unwrap();
    run(&["train", "--resume", d, "--config", c], "cannot be used with");
    run(&["train", "--resume", d, "--seed", "1"], "cannot be used with");
    run(&["train", "--resume", d, "--set", "agent.lr=1"], "cannot be used with");
    run(
        &["train", "--resume", "/no/such/run"],
        "/no/such/run: not a run directory (no config.toml)",
    );
    run(&["train", "--resume", d, "--total-steps", "100"], "more than total_steps = 100");

    let text = read(&dir.join("config.toml"));
    std::fs::write(dir.join("config.toml"), text.replace("n_epochs = 4", "n_epochs = 5")).unwrap();
    run(&["train", "--resume", d], "the config differs from");
    std::fs::write(dir.join("config.toml"), text).unwrap();

    // A checkpoint of format 1 (burn-optim's optimiser state in optimizer.bpk) evaluates but
    // does not resume.
    let meta_path = dir.join("last/meta.json");
    let meta = read(&meta_path);
    std::fs::write(&meta_path, meta.replace("\"format\": 2", "\"format\": 1")).unwrap();
    std::fs::rename(dir.join("last/optimizer.json"), dir.join("last/optimizer.bpk")).unwrap();
    run(&["train", "--resume", d], "has checkpoint format 1, written by an older cinder");
    let last = dir.join("last");
    let eval = cinder(&["eval", "--checkpoint", last.to_str().unwrap(), "--episodes", "1"]);
    assert!(eval.status.success(), "{}", String::from_utf8_lossy(&eval.stderr));
    std::fs::rename(dir.join("last/optimizer.bpk"), dir.join("last/optimizer.json")).unwrap();
    std::fs::write(&meta_path, meta).unwrap();

    std::fs::remove_file(dir.join("last/resume.json")).unwrap();
    run(&["train", "--resume", d], "resume.json: missing");
    std::fs::remove_dir_all(dir.join("last")).unwrap();
    run(&["train", "--resume", d], "last is missing: the run wrote no checkpoint to resume from");
    std::fs::remove_dir_all(&dir).unwrap();
    std::fs::remove_file(config).unwrap();
}

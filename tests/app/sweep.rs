//! `cinder sweep` end to end, on a tiny A2C Pendulum sweep (2 learning rates × 2 seeds): bad
//! input fails in one line before anything starts; a sweep stopped (by `--stop-after-steps` or
//! by SIGINT) and continued writes the same `eval.csv` bytes as one never stopped; `--task i`
//! for every i gives the same runs as the local pool; `report` groups a folder mixing A2C and
//! PPO runs and says which unfinished run it skipped, and reads and plots discrete runs.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use super::cinder;

fn tmp(name: &str) -> PathBuf {
    super::fresh_tmp("sweep", name)
}

const A2C: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/a2c_pendulum_no_sde.toml");
const PPO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/ppo_pendulum_no_sde.toml");

/// The sweep every test runs: `--config`, grid, seeds, steps and settings, then `--out DIR`.
fn sweep_args(out: &Path) -> Vec<String> {
    let args = [
        "sweep",
        "--config",
        A2C,
        "--grid",
        "agent.lr=1e-3,3e-4",
        "--seeds",
        "0-1",
        "--total-steps",
        "12000",
        "--set",
        "eval.every=2000",
        "--set",
        "eval.episodes=2",
        "--jobs",
        "2",
        "--out",
    ];
    args.iter().map(|s| s.to_string()).chain([out.display().to_string()]).collect()
}

fn run_sweep(out: &Path, extra: &[&str]) -> Output {
    let mut args = sweep_args(out);
    args.extend(extra.iter().map(|s| s.to_string()));
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    cinder(&args)
}

const RUNS: [&str; 4] =
    ["agent.lr=1e-3/s0", "agent.lr=1e-3/s1", "agent.lr=3e-4/s0", "agent.lr=3e-4/s1"];

/// The sweep run once, uninterrupted: what every other way of running it must equal.
fn reference() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = tmp("reference");
        let out = run_sweep(&dir, &[]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        dir
    })
}

/// Every run's `eval.csv` equals the reference's, byte for byte.
fn assert_same_as_reference(dir: &Path) {
    for run in RUNS {
        let want = std::fs::read(reference().join(run).join("eval.csv")).unwrap();
        let got = std::fs::read(dir.join(run).join("eval.csv"))
            .unwrap_or_else(|e| panic!("{}/{run}/eval.csv: {e}", dir.display()));
        assert_eq!(got, want, "{run}: eval.csv differs from the uninterrupted sweep");
    }
}

fn status(dir: &Path) -> String {
    let out = cinder(&["sweep", "--status", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn the_reference_sweep_has_its_layout_and_status() {
    let dir = reference();
    for run in RUNS {
        for f in ["config.toml", "eval.csv", "summary.json", "last/resume.json", "sweep.log"] {
            assert!(dir.join(run).join(f).exists(), "{run}: missing {f}");
        }
    }
    let config = std::fs::read_to_string(dir.join("agent.lr=3e-4/s1/config.toml")).unwrap();
    assert!(config.contains("lr = 0.0003") && config.contains("seed = 1"), "{config}");
    let record = std::fs::read_to_string(dir.join("sweep.toml")).unwrap();
    assert!(record.contains("total_steps = 12000") && record.contains("seeds = [0, 1]"));
    let status = status(dir);
    assert!(status.ends_with("4 runs: 4 done\n"), "{status}");
    // Run again: nothing left to do, nothing changes.
    let out = run_sweep(dir, &[]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("4 of 4 runs done"));
    assert_same_as_reference(dir);
}

#[test]
fn bad_input_fails_in_one_line_before_anything_starts() {
    let dir = tmp("bad");
    let d = dir.to_str().unwrap();
    let cases: &[(&[&str], &str)] = &[
        (&["--grid", "agent.bogus=1,2"], "unknown field `bogus`"),
        (&["--grid", "agent.gamma=0.9,2"], "agent.gamma = 2.0 is not allowed"),
        (
            &["--grid", "agent.lr=1e-3", "--grid", "agent.lr=3e-4"],
            "agent.lr: the key is given twice",
        ),
        (&["--grid", "agent.lr="], "no values"),
        (&["--seeds", "5-2"], "the range 5-2 ends before it starts"),
        (&["--grid", "train.seed=1,2"], "give it with --seeds"),
    ];
    for (extra, want) in cases {
        let mut args = vec!["sweep", "--config", A2C, "--out", d, "--total-steps", "100"];
        args.extend_from_slice(extra);
        let out = cinder(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{extra:?} succeeded");
        assert_eq!(stderr.lines().count(), 1, "{extra:?}: {stderr}");
        assert!(stderr.contains(want), "{extra:?}: {stderr}");
        assert!(!dir.exists(), "{extra:?} left {d}");
    }
    // Another sweep in the folder of this one is refused, naming what differs.
    let out = cinder(&[
        "sweep",
        "--config",
        A2C,
        "--grid",
        "agent.lr=1e-3,3e-4",
        "--seeds",
        "0-2",
        "--total-steps",
        "12000",
        "--set",
        "eval.every=2000",
        "--set",
        "eval.episodes=2",
        "--out",
        reference().to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(stderr.contains("seeds: the sweep has 0-1, this command gives 0-2"), "{stderr}");
    let mut args = sweep_args(reference());
    let every = args.iter_mut().find(|a| *a == "eval.every=2000").unwrap();
    *every = "eval.every=3000".into();
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let stderr = String::from_utf8(cinder(&args).stderr).unwrap();
    assert!(stderr.contains("eval.every was 2000 when the sweep was made, now 3000"), "{stderr}");
}

#[test]
fn a_sweep_stopped_and_continued_equals_one_never_stopped() {
    let dir = tmp("stopped");
    let out = run_sweep(&dir, &["--stop-after-steps", "5000"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let first = status(&dir);
    assert!(first.ends_with("4 runs: 4 interrupted\n"), "{first}");
    assert!(first.contains("5056/12000 env steps  interrupted (resumable)"), "{first}");
    let out = run_sweep(&dir, &[]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(status(&dir).ends_with("4 runs: 4 done\n"));
    assert_same_as_reference(&dir);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn ctrl_c_stops_every_run_resumably_and_the_same_command_continues() {
    let dir = tmp("sigint");
    let child = Command::new(env!("CARGO_BIN_EXE_cinder"))
        .args(sweep_args(&dir))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Once a run has passed its first evaluation after the start, interrupt the sweep.
    let t0 = Instant::now();
    let started = |run: &str| {
        let log = std::fs::read_to_string(dir.join(run).join("sweep.log")).unwrap_or_default();
        log.contains("eval at 2")
    };
    while !RUNS.iter().any(|r| started(r)) {
        assert!(t0.elapsed() < Duration::from_secs(60), "no run got going");
        std::thread::sleep(Duration::from_millis(20));
    }
    let pid = child.id().to_string();
    assert!(Command::new("kill").args(["-INT", &pid]).status().unwrap().success());
    let out = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(130), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("stopped; continue with `cinder sweep --config"), "{stdout}");
    let after = status(&dir);
    assert!(after.contains("interrupted (resumable)") && !after.contains("running"), "{after}");
    let out = run_sweep(&dir, &[]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_same_as_reference(&dir);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn every_task_of_the_slurm_array_is_the_run_the_local_pool_makes() {
    let dir = tmp("tasks");
    let out = run_sweep(&dir, &["--emit", "slurm", "--time", "00:10:00"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let script = std::fs::read_to_string(dir.join("sweep.sbatch")).unwrap();
    for line in ["#SBATCH --array=0-3%2", "#SBATCH --cpus-per-task=1", "#SBATCH --time=00:10:00"] {
        assert!(script.contains(line), "{line} missing from\n{script}");
    }
    assert!(script.contains(&format!("--output={}/slurm/task_%a.out", dir.display())));
    assert!(dir.join("slurm").is_dir(), "the folder for the task outputs is made");
    assert!(status(&dir).ends_with("4 runs: 4 pending\n"));
    for i in ["3", "0", "2", "1"] {
        let out = cinder(&["sweep", "--task", i, dir.to_str().unwrap()]);
        assert!(out.status.success(), "task {i}: {}", String::from_utf8_lossy(&out.stderr));
    }
    assert_same_as_reference(&dir);
    let out = cinder(&["sweep", "--task", "4", dir.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("--task 4: "));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The sweep's arguments with its base config read from `config` instead.
fn sweep_args_with_config(out: &Path, config: &Path) -> Vec<String> {
    let mut args = sweep_args(out);
    let given = args.iter_mut().find(|a| *a == A2C).unwrap();
    *given = config.display().to_string();
    args
}

#[test]
fn runs_start_from_the_recorded_base_config_whatever_becomes_of_the_file() {
    let files = tmp("edited-config");
    std::fs::create_dir_all(&files).unwrap();
    let config = files.join("a2c.toml");
    let original = std::fs::read_to_string(A2C).unwrap();
    // The local pool, one run at a time: the file's discount changed once the first run is
    // going, so that the three runs started after it would differ if they read the file.
    std::fs::write(&config, &original).unwrap();
    let dir = tmp("edited");
    let mut args = sweep_args_with_config(&dir, &config);
    let jobs = args.iter().position(|a| a == "--jobs").unwrap();
    args[jobs + 1] = "1".into();
    let child = Command::new(env!("CARGO_BIN_EXE_cinder"))
        .args(&args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while !dir.join(RUNS[0]).join("sweep.log").is_file() {
        assert!(t0.elapsed() < Duration::from_secs(60), "the first run did not start");
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(original.contains("gamma = 0.97\n"), "the config's gamma line moved: {original}");
    std::fs::write(&config, original.replace("gamma = 0.97\n", "gamma = 0.9\n")).unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_same_as_reference(&dir);
    let base = std::fs::read_to_string(dir.join("base.toml")).unwrap();
    assert!(base.contains("every = 2000") && base.contains("gamma = 0.97\n"), "{base}");
    // Slurm's tasks, with the file gone before any runs.
    let dir = tmp("deleted");
    std::fs::write(&config, &original).unwrap();
    let mut args = sweep_args_with_config(&dir, &config);
    args.extend(["--emit".into(), "slurm".into()]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let out = cinder(&args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    std::fs::remove_file(&config).unwrap();
    for i in ["0", "1", "2", "3"] {
        let out = cinder(&["sweep", "--task", i, dir.to_str().unwrap()]);
        assert!(out.status.success(), "task {i}: {}", String::from_utf8_lossy(&out.stderr));
    }
    assert_same_as_reference(&dir);
    for d in [&files, &dir, &tmp("edited")] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// `cinder train` of `config` into `dir` with `extra` flags.
fn train(config: &str, dir: &Path, seed: &str, extra: &[&str]) {
    let d = dir.to_str().unwrap();
    let mut args = vec!["train", "--config", config, "--seed", seed, "--run-dir", d, "--quiet"];
    args.extend_from_slice(&["--total-steps", "4096", "--set", "eval.every=1024"]);
    args.extend_from_slice(&["--set", "eval.episodes=2", "--set", "agent.n_steps=64"]);
    args.extend_from_slice(extra);
    let out = cinder(&args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

/// The last evaluation's mean return of the run in `dir`, from its eval.csv.
fn final_return(dir: &Path) -> f64 {
    let csv = std::fs::read_to_string(dir.join("eval.csv")).unwrap();
    let column = csv.lines().next().unwrap().split(',').position(|c| c == "return_mean").unwrap();
    csv.lines().last().unwrap().split(',').nth(column).unwrap().parse().unwrap()
}

#[test]
fn report_groups_a_mixed_folder_and_names_what_it_skips() {
    let dir = tmp("mixed");
    train(A2C, &dir.join("a2c-s0"), "0", &[]);
    train(A2C, &dir.join("a2c-s1"), "1", &[]);
    train(PPO, &dir.join("ppo-s0"), "0", &[]);
    train(PPO, &dir.join("ppo-s1"), "1", &["--stop-after-steps", "1000"]);
    let out = cinder(&["report", dir.to_str().unwrap()]);
    let (stdout, stderr) =
        (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{stderr}");
    let rows: Vec<&str> =
        stdout.lines().filter(|l| l.starts_with("| a2c") || l.starts_with("| ppo")).collect();
    assert_eq!(rows.len(), 2, "{stdout}");
    assert!(rows[0].starts_with("| a2c | Pendulum-v1 | 2 |"), "{stdout}");
    assert!(rows[1].starts_with("| ppo | Pendulum-v1 | 1 |"), "{stdout}");
    // The runs' own target (-150) is the default.
    assert!(stdout.contains("first step ≥ -150 (seeds)"), "{stdout}");
    let skipped = format!("skipped {}: interrupted (resumable)", dir.join("ppo-s1").display());
    assert_eq!(stderr.trim(), format!("cinder: {skipped}"), "{stderr}");
    // By one key that both algorithms have: one group per value, whatever else differs.
    let out = cinder(&["report", dir.to_str().unwrap(), "--group-by", "agent.gamma"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("| agent.gamma | seeds |"), "{stdout}");
    assert!(stdout.contains("| 0.97 | 2 |") && stdout.contains("| 0.99 | 1 |"), "{stdout}");
    // And the plot of the same folder, as PNG and SVG.
    for name in ["mixed.png", "mixed.svg"] {
        let file = dir.join(name);
        let out = cinder(&["plot", dir.to_str().unwrap(), "--out", file.to_str().unwrap()]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        assert!(std::fs::metadata(&file).unwrap().len() > 5_000, "{name} is nearly empty");
    }
    let svg = std::fs::read_to_string(dir.join("mixed.svg")).unwrap();
    assert!(svg.contains("a2c · Pendulum-v1 (mean, band min–max of 2 seeds)"), "legend");
    assert!(svg.contains("ppo · Pendulum-v1 (mean, band min–max of 1 seed)"), "legend");
    assert!(svg.contains("environment steps"), "x axis label");

    // Every other group against a baseline: rliable's probability of improvement, here from
    // one PPO run's and two A2C runs' final evaluations (ties count half).
    let (ppo_final, a2c_finals) = (
        final_return(&dir.join("ppo-s0")),
        [0, 1].map(|s| final_return(&dir.join(format!("a2c-s{s}")))),
    );
    let wins: f64 = a2c_finals
        .iter()
        .map(|&a| {
            if ppo_final > a {
                1.0
            } else if ppo_final == a {
                0.5
            } else {
                0.0
            }
        })
        .sum();
    let out = cinder(&["report", dir.to_str().unwrap(), "--baseline", "a2c · Pendulum-v1"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("| setting | seeds | P(setting > baseline) |"), "{stdout}");
    let row = format!("| ppo · Pendulum-v1 | 1 | {:.2} [", wins / 2.0);
    assert!(stdout.contains(&row), "{row} missing from\n{stdout}");
    assert!(
        !stdout.contains("| a2c · Pendulum-v1 | 2 | 0."),
        "the baseline is not compared with itself"
    );
    let out = cinder(&["report", dir.to_str().unwrap(), "--baseline", "agent.gamma=0.5"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.contains("--baseline agent.gamma=0.5: no run has these values; groups are"),
        "{stderr}"
    );

    // Damaged files: the run is skipped with the file, the line and the column or key at fault.
    let (a2c, ppo) = (dir.join("a2c-s1"), dir.join("ppo-s0"));
    let mut eval_csv = std::fs::read_to_string(a2c.join("eval.csv")).unwrap();
    let bad_line = eval_csv.lines().count() + 1;
    eval_csv.push_str("5120,abc,1.0,2\n");
    std::fs::write(a2c.join("eval.csv"), eval_csv).unwrap();
    std::fs::write(ppo.join("summary.json"), "{\n  \"env\": \"Pendulum-v1\"\n}\n").unwrap();
    let out = cinder(&["report", dir.to_str().unwrap()]);
    let (stdout, stderr) =
        (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{stderr}");
    let eval_path = a2c.join("eval.csv");
    let want = format!(
        "cinder: skipped {}: {}: line {bad_line}, column return_mean: \"abc\" is not a number",
        a2c.display(),
        eval_path.display()
    );
    assert!(stderr.contains(&want), "{stderr}");
    let want = format!(
        "skipped {}: {}: missing field `algo`",
        ppo.display(),
        ppo.join("summary.json").display()
    );
    assert!(stderr.contains(&want) && stderr.contains("line 3"), "{stderr}");
    assert!(stdout.contains("| a2c | Pendulum-v1 | 1 |"), "{stdout}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Runs of discrete agents (PPO on CartPole-v1) report and plot as any others.
/// A run made before a config key existed has no line for it in its config.toml: the report
/// reads it as the key's default, so the run groups with one made after at the same value.
#[test]
fn report_reads_a_key_a_run_predates_as_its_default() {
    let dir = tmp("predates");
    train(A2C, &dir.join("s0"), "0", &[]);
    train(A2C, &dir.join("s1"), "1", &[]);
    let file = dir.join("s1/config.toml");
    let text = std::fs::read_to_string(&file).unwrap();
    let older: String = text
        .lines()
        .filter(|l| !l.starts_with("anneal_lr_to ="))
        .map(|l| format!("{l}\n"))
        .collect();
    assert_ne!(older, text, "config.toml has the key");
    std::fs::write(&file, older).unwrap();
    let out = cinder(&["report", dir.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let rows: Vec<&str> = stdout.lines().filter(|l| l.starts_with("| a2c")).collect();
    assert_eq!(rows.len(), 1, "{stdout}");
    assert!(rows[0].starts_with("| a2c | Pendulum-v1 | 2 |"), "{stdout}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn report_and_plot_read_discrete_runs() {
    let dir = tmp("discrete");
    let cartpole = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/ppo_cartpole.toml");
    train(cartpole, &dir.join("s0"), "0", &[]);
    train(cartpole, &dir.join("s1"), "1", &[]);
    let out = cinder(&["report", dir.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("| ppo | CartPole-v1 | 2 |"), "{stdout}");
    assert!(stdout.contains("first step ≥ 500 (seeds)"), "{stdout}");
    let file = dir.join("cartpole.svg");
    let out = cinder(&["plot", dir.to_str().unwrap(), "--out", file.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let svg = std::fs::read_to_string(&file).unwrap();
    assert!(svg.contains("ppo · CartPole-v1 (mean, band min–max of 2 seeds)"), "legend");
    std::fs::remove_dir_all(&dir).unwrap();
}

//! TensorBoard logs as TensorBoard reads them: the event file of a short run, read by
//! TensorBoard's own `EventAccumulator` (the pinned Python venv of `scripts/reference/venv.sh`),
//! holds exactly the scalars of the run's `train.csv` and `eval.csv`.

use std::path::Path;
use std::process::Command;

use cinder::config::Config;
use cinder::train::{TrainOptions, train};

// Updates of 64 steps per env, shorter than Pendulum's 200-step episodes, leave some
// `ep_return` cells empty: those must be absent from the events, not zero.
const RUN: &str = r#"
[env]
id = "Pendulum-v1"
n_envs = 2
[agent]
algo = "ppo"
n_steps = 64
minibatch_size = 32
n_epochs = 1
[train]
total_steps = 2048
[eval]
every = 512
episodes = 2
"#;

#[test]
fn tensorboard_reads_the_scalars_of_train_csv_and_eval_csv() {
    let config = Config::from_toml_str(RUN, "tensorboard", &[]).unwrap();
    let dir = std::env::temp_dir().join(format!("cinder-tensorboard-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    train(&config, &TrainOptions::new(&dir), &mut []).unwrap();
    let train_csv = std::fs::read_to_string(dir.join("train.csv")).unwrap();
    assert!(train_csv.contains(",,"), "some update without a finished episode:\n{train_csv}");

    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/tensorboard/read_events.py");
    let run = Command::new(crate::venv_python()).arg(script).arg(&dir).output().unwrap();
    let (stdout, stderr) =
        (String::from_utf8_lossy(&run.stdout), String::from_utf8_lossy(&run.stderr));
    assert!(run.status.success(), "{stdout}{stderr}");
    assert!(stdout.contains(" 0 differences"), "{stdout}");
    std::fs::remove_dir_all(&dir).unwrap();
}

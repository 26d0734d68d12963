//! Observers of training: one sees every logged update and evaluation, in order, with the
//! numbers of `train.csv` and `eval.csv`; one that stops the run leaves a `last/` that resumes
//! to the same `eval.csv` as a run never stopped.

use cinder::observer::{CheckpointSaved, Observed, Observer, RolloutEnd, RunStart, Signal};
use cinder::run_dir::{CheckpointKind, EvalRow, RunDir, TrainRow};
use cinder::train::{StopAtReturn, StopReason, TrainError, TrainOptions, train_with};

use crate::api::{config, copies, scratch};

/// What an observer was told, in order.
#[derive(Debug, Clone, PartialEq)]
enum Event {
    Start { env_steps: u64, planned: u64 },
    Rollout(u64),
    Update(TrainRow),
    Eval(EvalRow),
    Checkpoint(CheckpointKind, u64),
}

#[derive(Default)]
struct Recorder {
    events: Vec<Event>,
    /// Asks to stop at the first update at or past this step.
    stop_at: Option<u64>,
}

impl Observer for Recorder {
    fn on_start(&mut self, run: &RunStart<'_>) -> Observed {
        let (env_steps, planned) = (run.env_steps, run.planned_steps);
        self.events.push(Event::Start { env_steps, planned });
        Ok(Signal::Continue)
    }
    fn on_rollout(&mut self, rollout: &RolloutEnd<'_>) -> Observed {
        self.events.push(Event::Rollout(rollout.env_steps));
        Ok(Signal::Continue)
    }
    fn on_update(&mut self, row: &TrainRow) -> Observed {
        self.events.push(Event::Update(row.clone()));
        Ok(match self.stop_at {
            Some(n) if row.env_steps >= n => Signal::Stop(StopReason::Other("enough".into())),
            _ => Signal::Continue,
        })
    }
    fn on_eval(&mut self, row: &EvalRow) -> Observed {
        self.events.push(Event::Eval(*row));
        Ok(Signal::Continue)
    }
    fn on_checkpoint(&mut self, saved: &CheckpointSaved<'_>) -> Observed {
        assert!(saved.path.join("meta.json").is_file(), "{} is in place", saved.path.display());
        self.events.push(Event::Checkpoint(saved.kind, saved.env_steps));
        Ok(Signal::Continue)
    }
}

fn run(
    config: &cinder::config::Config,
    options: &TrainOptions,
    observers: &mut [&mut dyn Observer],
) -> Result<cinder::Summary, TrainError> {
    let (venv, eval_venv) = (copies(2), copies(config.eval.episodes));
    let mut agent = config.agent.build(venv.spec(), &config.nn, config.train.seed);
    train_with(config, options, observers, agent.as_mut(), venv, eval_venv)
}

#[test]
fn an_observer_sees_every_update_and_evaluation_as_logged() {
    let mut config = config();
    config.train.checkpoint_steps = vec![128];
    let dir = scratch("observed");
    let mut recorder = Recorder::default();
    run(&config, &TrainOptions::new(&dir), &mut [&mut recorder]).unwrap();
    let events = recorder.events;
    assert_eq!(events[0], Event::Start { env_steps: 0, planned: 256 });
    let run_dir = RunDir::new(&dir);
    let updates: Vec<TrainRow> = events
        .iter()
        .filter_map(|e| if let Event::Update(row) = e { Some(row.clone()) } else { None })
        .collect();
    assert_eq!(updates, run_dir.read_train().unwrap().rows, "train.csv, row for row");
    let evals: Vec<EvalRow> = events
        .iter()
        .filter_map(|e| if let Event::Eval(row) = e { Some(*row) } else { None })
        .collect();
    assert_eq!(evals, run_dir.read_eval().unwrap(), "eval.csv, row for row");
    assert_eq!(evals.len(), 5, "at 0, 64, 128, 192 and 256 env steps");
    // Each update follows its rollout.
    let rollouts = events.iter().filter(|e| matches!(e, Event::Rollout(_))).count();
    assert_eq!(rollouts, updates.len());
    for pair in events.windows(2) {
        if let Event::Update(row) = &pair[1] {
            assert_eq!(pair[0], Event::Rollout(row.env_steps));
        }
    }
    let checkpoints = |kind| {
        events.iter().filter(move |e| matches!(e, Event::Checkpoint(k, _) if *k == kind)).count()
    };
    assert!(checkpoints(CheckpointKind::Last) >= 5, "last/ at every evaluation point and the end");
    assert!(checkpoints(CheckpointKind::Best) >= 1);
    assert_eq!(checkpoints(CheckpointKind::Milestone(128)), 1);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_observers_stop_resumes_to_the_uninterrupted_run() {
    let config = config();
    let whole = scratch("observed-whole");
    run(&config, &TrainOptions::new(&whole), &mut []).unwrap();

    let dir = scratch("observed-stop");
    let mut recorder = Recorder { stop_at: Some(96), ..Recorder::default() };
    let error = run(&config, &TrainOptions::new(&dir), &mut [&mut recorder]).unwrap_err();
    let TrainError::Stopped { env_steps, checkpoint, reason } = error else {
        panic!("not a stop: {error}");
    };
    assert_eq!((env_steps, reason), (128, StopReason::Other("enough".into())));
    assert_eq!(checkpoint, RunDir::new(&dir).last());
    assert!(checkpoint.join("resume.json").is_file());

    // Resumed with an observer that stops at the first evaluation: the step it is logged at.
    let resume = TrainOptions { resume: true, ..TrainOptions::new(&dir) };
    let mut at_return = StopAtReturn::new(f64::NEG_INFINITY);
    let error = run(&config, &resume, &mut [&mut at_return]).unwrap_err();
    assert!(
        matches!(error, TrainError::Stopped { reason: StopReason::TargetReturn { .. }, .. }),
        "{error}"
    );
    run(&config, &resume, &mut []).unwrap();
    let read = |d| RunDir::new(d).read_eval().unwrap();
    assert_eq!(read(&dir), read(&whole), "eval.csv");
    let without_wall = |d| {
        let mut rows = RunDir::new(d).read_train().unwrap().rows;
        rows.iter_mut().for_each(|r| (r.wall_s, r.sps) = (0.0, 0.0));
        rows
    };
    assert_eq!(without_wall(&dir), without_wall(&whole), "train.csv");
    std::fs::remove_dir_all(&dir).unwrap();
    std::fs::remove_dir_all(&whole).unwrap();
}

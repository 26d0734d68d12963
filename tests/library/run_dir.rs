//! A run directory's files read back as they were written, and a damaged one refused with the
//! file, the line and the column or key at fault.

use cinder::run_dir::{EvalPoint, EvalRow, RunDir, RunDirError, Summary, TimeBreakdown, TrainRow};

use crate::api::scratch;

fn train_rows() -> Vec<TrainRow> {
    let row = |env_steps: u64, ep: Option<f64>| TrainRow {
        env_steps,
        wall_s: 0.1 + env_steps as f64 / 3.0,
        sps: 1e-3 / 7.0,
        stats: vec![("actor_loss".into(), -0.123456789012345), ("lr".into(), 3e-4)],
        ep_return: ep,
        ep_length: ep.map(|_| 200.0),
    };
    vec![row(64, None), row(128, Some(-1234.5678901234567)), row(192, Some(f64::INFINITY))]
}

fn eval_rows() -> Vec<EvalRow> {
    let row = |env_steps, return_mean, return_std| EvalRow {
        point: EvalPoint { env_steps, return_mean, return_std },
        episodes: 3,
    };
    vec![row(0, -1500.25, 12.0 / 7.0), row(64, -0.1 + 0.2, 0.0)]
}

/// Writes `rows` as `file` the way the run's logger does: a header, then one line each.
fn write(path: &std::path::Path, header: &str, lines: impl Iterator<Item = String>) {
    let text: String = std::iter::once(header.to_string()).chain(lines).map(|l| l + "\n").collect();
    std::fs::write(path, text).unwrap();
}

#[test]
fn rows_and_summary_read_back_as_written() {
    let dir = scratch("run-dir");
    std::fs::create_dir_all(&dir).unwrap();
    let run = RunDir::new(&dir);
    let rows = train_rows();
    write(&run.train_csv(), &rows[0].header(), rows.iter().map(TrainRow::to_csv));
    let text = std::fs::read_to_string(run.train_csv()).unwrap();
    assert!(text.starts_with("env_steps,wall_s,sps,actor_loss,lr,ep_return,ep_length\n"), "{text}");
    assert!(text.lines().nth(1).unwrap().ends_with(",,"), "undefined values are empty cells");
    let log = run.read_train().unwrap();
    assert_eq!(log.rows, rows);
    assert_eq!(log.columns.len(), 7);

    let evals = eval_rows();
    write(&run.eval_csv(), EvalRow::HEADER, evals.iter().map(EvalRow::to_csv));
    assert_eq!(run.read_eval().unwrap(), evals);

    let summary = Summary {
        env: "Line-v0".into(),
        algo: "ppo".into(),
        seed: 7,
        env_steps: 256,
        updates: 4,
        wall_s: 1.25,
        train_sps: 1000.0 / 3.0,
        time: TimeBreakdown { env_s: 0.1, update_s: 0.7, ..TimeBreakdown::default() },
        best_eval: Some(evals[1].point),
        final_eval: Some(evals[0].point),
        target_return: None,
        first_step_at_target: Some(64),
    };
    run.write_summary(&summary).unwrap();
    assert_eq!(run.read_summary().unwrap(), summary);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_damaged_file_names_its_line_and_column() {
    let dir = scratch("run-dir-damaged");
    std::fs::create_dir_all(&dir).unwrap();
    let run = RunDir::new(&dir);
    let rows = train_rows();
    let mut lines: Vec<String> = rows.iter().map(TrainRow::to_csv).collect();
    lines[1] = lines[1].replacen(",-0.123456789012345,", ",x,", 1);
    write(&run.train_csv(), &rows[0].header(), lines.into_iter());
    let error = run.read_train().unwrap_err();
    assert!(
        matches!(&error, RunDirError::Csv { line: 3, column: Some(c), .. } if c == "actor_loss")
    );
    let path = run.train_csv().display().to_string();
    assert_eq!(
        error.to_string(),
        format!("{path}: line 3, column actor_loss: \"x\" is not a number")
    );

    // A train.csv of other columns (an older cinder's, say) is refused at its header.
    write(&run.train_csv(), "env_steps,entropy", std::iter::once("64,1.0".to_string()));
    assert!(run.read_train().unwrap_err().to_string().starts_with(&format!("{path}: line 1: ")));

    let evals = eval_rows();
    let mut lines: Vec<String> = evals.iter().map(EvalRow::to_csv).collect();
    lines.push("128,-1.0".into());
    write(&run.eval_csv(), EvalRow::HEADER, lines.into_iter());
    let path = run.eval_csv().display().to_string();
    assert_eq!(
        run.read_eval().unwrap_err().to_string(),
        format!("{path}: line 4, column return_std: missing")
    );
    write(&run.eval_csv(), EvalRow::HEADER, std::iter::once("0,1,2,3,4".to_string()));
    let error = run.read_eval().unwrap_err().to_string();
    assert_eq!(error, format!("{path}: line 2: more than the header's 4 cells"));

    std::fs::write(run.summary_json(), "{\n  \"env\": \"Line-v0\",\n  \"seed\": \"seven\"\n}\n")
        .unwrap();
    let error = run.read_summary().unwrap_err().to_string();
    let path = run.summary_json().display().to_string();
    assert!(error.starts_with(&format!("{path}: ")) && error.contains("line 3"), "{error}");
    std::fs::write(run.summary_json(), "{\n  \"env\": \"Line-v0\"\n}\n").unwrap();
    let error = run.read_summary().unwrap_err().to_string();
    assert!(error.contains("missing field `algo`") && error.contains("line 3"), "{error}");
    std::fs::remove_dir_all(&dir).unwrap();
}

//! Pendulum-v1 against Gymnasium 1.1.1: every trace in tests/fixtures/ (one with `g` off its
//! default) is replayed from its
//! recorded initial state and must match observations (as f32), rewards and flags exactly.
//! A second test checks the reset distribution th ~ U(−π, π), thdot ~ U(−1, 1).

use std::path::PathBuf;

use cinder::envs::{Action, Env, Pendulum, PendulumArgs};
use serde_json::Value;

fn traces() -> Vec<(PathBuf, Vec<Value>)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    let mut out: Vec<_> = std::fs::read_dir(&dir)
        .expect("tests/fixtures exists")
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().unwrap().to_string_lossy().starts_with("pendulum_"))
        .map(|p| {
            let lines = std::fs::read_to_string(&p).unwrap();
            let values = lines.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
            (p, values)
        })
        .collect();
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

fn f64s(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

#[test]
fn replays_every_gymnasium_trace_exactly() {
    let traces = traces();
    assert_eq!(traces.len(), 5, "expected the 5 Pendulum traces");
    for (path, lines) in traces {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let header = &lines[0];
        // The shared reference set's four at the default `g`; the generator's fifth with its
        // own (`kwargs`), its initial state as `init.state`.
        let args: PendulumArgs = header.get("kwargs").map_or_else(PendulumArgs::default, |k| {
            serde_json::from_value(k.clone()).expect("Pendulum's kwargs")
        });
        let mut env = Pendulum::with_args(args);
        env.reset(Some(0)).unwrap();
        let init = &header["init"];
        let state = match init.get("state") {
            Some(state) => f64s(state),
            None => vec![init["th"].as_f64().unwrap(), init["thdot"].as_f64().unwrap()],
        };
        let obs0 = env.set_state(&state).unwrap();
        assert_eq!(obs0, f64s(&header["obs0"]), "{name}: obs0");
        let n_steps = header["n_steps"].as_u64().unwrap() as usize;
        assert_eq!(lines.len(), n_steps + 1, "{name}: line count");
        for line in &lines[1..] {
            let t = line["t"].as_u64().unwrap();
            let step = env.step(Action::Box(&f64s(&line["action"]))).unwrap();
            // Gymnasium's observation is float32: compare the f32 values bit for bit.
            let want: Vec<u32> = f64s(&line["obs"]).iter().map(|&x| (x as f32).to_bits()).collect();
            let got: Vec<u32> = step.obs.iter().map(|&x| (x as f32).to_bits()).collect();
            assert_eq!(got, want, "{name} t={t}: obs");
            assert_eq!(
                step.reward.to_bits(),
                line["reward"].as_f64().unwrap().to_bits(),
                "{name} t={t}: reward {} vs {}",
                step.reward,
                line["reward"]
            );
            assert_eq!(
                step.terminated,
                line["terminated"].as_bool().unwrap(),
                "{name} t={t}: terminated"
            );
            assert_eq!(
                step.truncated,
                line["truncated"].as_bool().unwrap(),
                "{name} t={t}: truncated"
            );
        }
        assert!(env_truncated_at_end(&lines), "{name}: ends truncated");
    }
}

fn env_truncated_at_end(lines: &[Value]) -> bool {
    lines.last().unwrap()["truncated"].as_bool().unwrap() && lines[0]["end"] == "truncated"
}

#[test]
fn reset_distribution_is_uniform_on_the_documented_box() {
    let mut env = Pendulum::new();
    let n = 20_000;
    let mut th = Vec::with_capacity(n);
    let mut thdot = Vec::with_capacity(n);
    env.reset(Some(123)).unwrap();
    for _ in 0..n {
        env.reset(None).unwrap();
        let s = env.state();
        th.push(s[0]);
        thdot.push(s[1]);
    }
    for (name, xs, half) in [("th", &th, std::f64::consts::PI), ("thdot", &thdot, 1.0)] {
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        let want_var = (2.0 * half) * (2.0 * half) / 12.0;
        // 5 standard errors: sd of the mean is half/√(3n); of the variance ≈ want_var·√(0.8/n).
        assert!(mean.abs() < 5.0 * half / (3.0 * n as f64).sqrt(), "{name} mean {mean}");
        assert!(
            (var - want_var).abs() < 5.0 * want_var * (0.8 / n as f64).sqrt(),
            "{name} var {var}"
        );
        assert!(xs.iter().all(|x| x.abs() <= half), "{name} out of range");
        // Each tenth of the range holds about a tenth of the draws (chi-square, 9 dof, p≈1e-4).
        let mut bins = [0usize; 10];
        for x in xs.iter() {
            bins[(((x + half) / (2.0 * half)) * 10.0).min(9.0) as usize] += 1;
        }
        let expected = n as f64 / 10.0;
        let chi2: f64 = bins.iter().map(|&b| (b as f64 - expected).powi(2) / expected).sum();
        assert!(chi2 < 33.7, "{name} chi2 {chi2}, bins {bins:?}");
    }
    // Reseeding repeats the stream; another seed does not.
    let a = env.reset(Some(5)).unwrap();
    assert_eq!(a, env.reset(Some(5)).unwrap());
    assert_ne!(a, env.reset(Some(6)).unwrap());
}

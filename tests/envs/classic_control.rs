//! The classic-control envs (CartPole-v1, Acrobot-v1, MountainCar-v0, MountainCarContinuous-v0)
//! against Gymnasium 1.1.1 (`gymnasium/envs/classic_control/`): every trace of
//! tests/fixtures/REFERENCE_CLASSIC.md (some with constructor arguments off their defaults)
//! replayed from its `init` state, observations (float32),
//! rewards, flags and states bit for bit; `set_state`, snapshot/restore, the reset
//! distributions, and wrong actions refused as `EnvError`s.

use std::path::PathBuf;

use cinder::envs::{
    Acrobot, Action, ActionSpace, CartPole, Env, EnvError, EnvKwargs, MountainCar,
    MountainCarContinuous, Step, make_many, make_many_with,
};
use serde_json::Value;

/// The ids, their trace file prefixes and trace counts.
const ENVS: [(&str, &str, usize); 4] = [
    ("CartPole-v1", "cartpole_", 5),
    ("Acrobot-v1", "acrobot_", 3),
    ("MountainCar-v0", "mountaincar_", 4),
    ("MountainCarContinuous-v0", "mountaincarcontinuous_", 5),
];

fn traces(prefix: &str) -> Vec<(String, Vec<Value>)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    let mut out: Vec<_> = std::fs::read_dir(&dir)
        .expect("tests/fixtures exists")
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().unwrap().to_string_lossy().starts_with(prefix))
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap();
            let lines = text.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
            (p.file_name().unwrap().to_string_lossy().into_owned(), lines)
        })
        .collect();
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

/// A trace header's constructor arguments (none: the defaults), as `[env.kwargs]` holds them.
fn kwargs(header: &Value) -> EnvKwargs {
    match header.get("kwargs") {
        None => EnvKwargs::new(),
        Some(json) => match toml::Value::try_from(json).expect("TOML-able kwargs") {
            toml::Value::Table(table) => table,
            other => panic!("kwargs {other}"),
        },
    }
}

fn f64s(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn bits(xs: &[f64]) -> Vec<u64> {
    xs.iter().map(|x| x.to_bits()).collect()
}

/// An action of either kind these envs take, owned.
#[derive(Debug, Clone)]
enum Owned {
    Box(Vec<f64>),
    Discrete(i64),
}

impl Owned {
    fn step(&self, env: &mut dyn Env) -> Result<Step, EnvError> {
        match self {
            Owned::Box(values) => env.step(Action::Box(values)),
            Owned::Discrete(a) => env.step(Action::Discrete(*a)),
        }
    }
}

/// The action a trace line holds: an index, or the Box action.
fn action(line: &Value) -> Owned {
    match &line["action"] {
        Value::Array(_) => Owned::Box(f64s(&line["action"])),
        index => Owned::Discrete(index.as_i64().unwrap()),
    }
}

/// Replays one trace on `env` from its `init` state; panics at the first differing bit.
fn replay(name: &str, lines: &[Value], env: &mut dyn Env) {
    let header = &lines[0];
    env.reset(Some(0)).unwrap();
    let obs0 = env.set_state(&f64s(&header["init"]["state"])).unwrap();
    assert_eq!(bits(&obs0), bits(&f64s(&header["obs0"])), "{name}: obs0 {obs0:?}");
    assert_eq!(lines.len(), header["n_steps"].as_u64().unwrap() as usize + 1, "{name}: lines");
    for line in &lines[1..] {
        let t = &line["t"];
        let step = action(line).step(env).unwrap();
        // Observations are float32 values held in f64: comparing the f64 bits compares them.
        assert_eq!(bits(&step.obs), bits(&f64s(&line["obs"])), "{name} t={t}: obs {:?}", step.obs);
        let want = line["reward"].as_f64().unwrap();
        assert_eq!(
            step.reward.to_bits(),
            want.to_bits(),
            "{name} t={t}: reward {} vs {want}",
            step.reward
        );
        assert_eq!(step.terminated, line["terminated"].as_bool().unwrap(), "{name} t={t}");
        assert_eq!(step.truncated, line["truncated"].as_bool().unwrap(), "{name} t={t}");
        assert_eq!(bits(&env.state()), bits(&f64s(&line["state"])), "{name} t={t}: state");
    }
    let last = lines.last().unwrap();
    let end = match (last["terminated"].as_bool(), last["truncated"].as_bool()) {
        (Some(true), _) => "terminated",
        (_, Some(true)) => "truncated",
        _ => "capped",
    };
    assert_eq!(header["end"], end, "{name}: end");
}

#[test]
fn replays_every_gymnasium_trace_exactly() {
    for (id, prefix, count) in ENVS {
        let traces = traces(prefix);
        assert_eq!(traces.len(), count, "{id}: expected {count} traces");
        for (name, lines) in traces {
            assert_eq!(lines[0]["env"], id, "{name}");
            // The last trace of an env that takes arguments has some off their defaults.
            let mut env = make_many_with(id, &kwargs(&lines[0]), 1).unwrap().pop().unwrap();
            replay(&name, &lines, env.as_mut());
        }
    }
}

/// Every registered classic env's future after a snapshot, through JSON text as a checkpoint
/// stores it, and after set_state of its own state.
#[test]
fn snapshot_restore_and_set_state_continue_bit_for_bit() {
    for (id, _, _) in ENVS {
        let mut env = make_many(id, 1).unwrap().pop().unwrap();
        let space = env.spec().action_space.clone();
        // Indices cycle for the Discrete envs; the Box one gets forces beyond its bounds too.
        let action = |t: usize| match space {
            ActionSpace::Discrete { n, .. } => Owned::Discrete((t % n) as i64),
            _ => Owned::Box(vec![((t as f64) * 0.7).sin() * 1.5]),
        };
        env.reset(Some(5)).unwrap();
        for t in 0..30 {
            if action(t).step(env.as_mut()).unwrap().terminated {
                env.reset(None).unwrap();
            }
        }
        let text = serde_json::to_string(&env.snapshot().unwrap()).unwrap();
        let mut copy = make_many(id, 1).unwrap().pop().unwrap();
        copy.restore(&serde_json::from_str(&text).unwrap()).unwrap();
        for t in 30..1200 {
            let (a, b) =
                (action(t).step(env.as_mut()).unwrap(), action(t).step(copy.as_mut()).unwrap());
            assert_eq!(a, b, "{id} step {t}");
            if a.terminated || a.truncated {
                assert_eq!(
                    env.reset(None).unwrap(),
                    copy.reset(None).unwrap(),
                    "{id}: the next reset"
                );
            }
        }
        assert!(copy.restore(&serde_json::json!({"elapsed": 1})).is_err(), "{id}");
        let state = env.state();
        let mut other = make_many(id, 1).unwrap().pop().unwrap();
        other.reset(Some(9)).unwrap();
        let obs = other.set_state(&state).unwrap();
        assert_eq!(other.state(), state, "{id}: state round trip");
        assert_eq!(obs.len(), env.spec().obs_dim, "{id}");
        assert!(matches!(other.set_state(&state[1..]), Err(EnvError::BadState(_))), "{id}");
        let mut nan = state.clone();
        nan[0] = f64::NAN;
        assert!(matches!(other.set_state(&nan), Err(EnvError::BadState(_))), "{id}");
    }
}

/// Mean, variance and a 10-bin chi-square of `xs` against U(low, high).
fn assert_uniform(name: &str, xs: &[f64], low: f64, high: f64) {
    let n = xs.len() as f64;
    let (mid, width) = ((low + high) / 2.0, high - low);
    let mean = xs.iter().sum::<f64>() / n;
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
    let want_var = width * width / 12.0;
    // 5 standard errors: sd of the mean is width/√(12n); of the variance ≈ want_var·√(0.8/n).
    assert!((mean - mid).abs() < 5.0 * width / (12.0 * n).sqrt(), "{name} mean {mean}");
    assert!((var - want_var).abs() < 5.0 * want_var * (0.8 / n).sqrt(), "{name} var {var}");
    assert!(xs.iter().all(|&x| (low..=high).contains(&x)), "{name} out of range");
    let mut bins = [0usize; 10];
    for x in xs {
        bins[(((x - low) / width) * 10.0).min(9.0) as usize] += 1;
    }
    let expected = n / 10.0;
    let chi2: f64 = bins.iter().map(|&b| (b as f64 - expected).powi(2) / expected).sum();
    // 9 degrees of freedom, p ≈ 1e-4.
    assert!(chi2 < 33.7, "{name} chi2 {chi2}, bins {bins:?}");
}

#[test]
fn reset_distributions_are_gymnasiums() {
    // (id, per state component: Some((low, high)) uniform, None fixed at 0.)
    type Component = Option<(f64, f64)>;
    let cases: [(&str, Vec<Component>); 4] = [
        ("CartPole-v1", vec![Some((-0.05, 0.05)); 4]),
        ("Acrobot-v1", vec![Some((-0.1, 0.1)); 4]),
        ("MountainCar-v0", vec![Some((-0.6, -0.4)), None]),
        ("MountainCarContinuous-v0", vec![Some((-0.6, -0.4)), None]),
    ];
    let n = 20_000;
    for (id, components) in cases {
        let mut env = make_many(id, 1).unwrap().pop().unwrap();
        env.reset(Some(123)).unwrap();
        let states: Vec<Vec<f64>> =
            (0..n).map(|_| (env.reset(None).unwrap(), env.state()).1).collect();
        for (i, component) in components.iter().enumerate() {
            let xs: Vec<f64> = states.iter().map(|s| s[i]).collect();
            match component {
                Some((low, high)) => assert_uniform(&format!("{id}[{i}]"), &xs, *low, *high),
                None => assert!(xs.iter().all(|&x| x == 0.0), "{id}[{i}] is 0"),
            }
        }
        let a = env.reset(Some(5)).unwrap();
        assert_eq!(a, env.reset(Some(5)).unwrap(), "{id}: reseeding repeats");
        assert_ne!(a, env.reset(Some(6)).unwrap(), "{id}");
    }
    // Acrobot's reset state is float32, as Gymnasium's `.astype(np.float32)`.
    let mut acrobot = Acrobot::new();
    acrobot.reset(Some(1)).unwrap();
    assert!(acrobot.state().iter().all(|&x| x as f32 as f64 == x));
}

#[test]
fn wrong_actions_are_env_errors() {
    for (id, n) in [("CartPole-v1", 2), ("Acrobot-v1", 3), ("MountainCar-v0", 3)] {
        let mut env = make_many(id, 1).unwrap().pop().unwrap();
        env.reset(Some(0)).unwrap();
        assert_eq!(env.spec().action_space, ActionSpace::Discrete { n, start: 0 }, "{id}");
        for value in [-1, n as i64, i64::MAX, i64::MIN] {
            let err = env.step(Action::Discrete(value)).unwrap_err();
            assert_eq!(
                err.to_string(),
                format!("{id}: bad action: Discrete({n}) takes 0..{n}, got {value}")
            );
        }
        let err = env.step(Action::Box(&[0.0])).unwrap_err();
        assert_eq!(
            err.to_string(),
            format!(
                "{id}: bad action: Discrete({n}) takes a Discrete action, got a Box one ([0.0])"
            )
        );
        assert!(matches!(env.step(Action::MultiDiscrete(&[0])), Err(EnvError::BadAction { .. })));
        // Refused actions did not step the env.
        assert!(env.step(Action::Discrete(0)).is_ok());
    }
    let mut car = MountainCarContinuous::new();
    assert!(matches!(
        car.step(Action::Box(&[f64::NAN])),
        Err(EnvError::NonFiniteAction { index: 0, .. })
    ));
    assert_eq!(
        car.step(Action::Box(&[1.0, 0.0])).unwrap_err().to_string(),
        "MountainCarContinuous-v0: bad action: Box(-1.0, 1.0, (1,)) takes 1 action values, got 2 ([1.0, 0.0])"
    );
    assert!(car.step(Action::Discrete(1)).is_err());
    assert!(
        car.step(Action::Box(&[7.5])).is_ok(),
        "a Box action beyond the bounds is clipped, not refused"
    );
}

#[test]
fn typed_envs_match_the_registry_and_the_time_limits_hold() {
    let mut typed = CartPole::new();
    let mut registered = make_many("CartPole-v1", 1).unwrap().pop().unwrap();
    typed.reset(Some(3)).unwrap();
    registered.reset(Some(3)).unwrap();
    for t in 0..10 {
        let a = Action::Discrete((t % 2) as i64);
        assert_eq!(typed.step(a).unwrap(), registered.step(a).unwrap());
    }
    assert!(MountainCar::new().step(Action::Discrete(3)).is_err());
    // CartPole pays 1 on the terminating step and 0 on steps after it, as Gymnasium does.
    let mut cart = CartPole::new();
    cart.set_state(&[2.39, 1.0, 0.0, 0.0]).unwrap();
    let first = cart.step(Action::Discrete(1)).unwrap();
    assert!(first.terminated && first.reward == 1.0);
    assert_eq!(cart.step(Action::Discrete(1)).unwrap().reward, 0.0);
    for (id, limit) in [
        ("CartPole-v1", 500),
        ("Acrobot-v1", 500),
        ("MountainCar-v0", 200),
        ("MountainCarContinuous-v0", 999),
    ] {
        let mut env = make_many(id, 1).unwrap().pop().unwrap();
        assert_eq!(env.spec().max_episode_steps, limit, "{id}");
        env.reset(Some(0)).unwrap();
        let state = env.state();
        for t in 1..=limit {
            // Held at the reset state: no episode ends inside the MDP before the limit.
            env.set_state(&state).unwrap();
            let one = match env.spec().action_space {
                ActionSpace::Box { .. } => Owned::Box(vec![1.0]),
                _ => Owned::Discrete(1),
            };
            let step = one.step(env.as_mut()).unwrap();
            assert_eq!(step.truncated, t == limit, "{id} step {t}");
        }
    }
}

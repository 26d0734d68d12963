//! Walker2d-v4 beyond the trace replays: the model file, the reset distribution, robustness
//! (non-finite actions, MuJoCo warnings) and parallel stepping.

use std::sync::{Arc, Mutex};

use cinder::envs::{Action, ActionSpace, Env, EnvError, VecEnv, Walker2d, Walker2dModel};
use mujoco_rs::prelude::{MjtIntegrator, MjtObjBase};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const NOISE: f64 = 5e-3;
const INIT_QPOS: [f64; 9] = [0.0, 1.25, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];

fn model() -> Walker2dModel {
    Walker2dModel::load_default().expect("run scripts/setup_mujoco.sh")
}

#[test]
fn walker2d_model_has_gymnasiums_physical_facts() {
    let model = model();
    let m = model.mj_model();
    assert_eq!((m.nq(), m.nv(), m.nu()), (9, 9, 6));
    assert_eq!(m.opt().timestep, 0.002);
    assert_eq!(m.opt().integrator, MjtIntegrator::mjINT_RK4 as i32);
    assert_eq!(m.qpos0(), INIT_QPOS);
    let friction = |geom: &str| {
        let id = m.name_to_id(MjtObjBase::mjOBJ_GEOM, geom).expect(geom);
        m.geom_friction()[id][0]
    };
    assert_eq!(friction("foot_geom"), 0.9, "right foot");
    assert_eq!(friction("foot_left_geom"), 1.9, "left foot");
    assert!(m.actuator_ctrlrange().iter().all(|&r| r == [-1.0, 1.0]));

    let env = Walker2d::new(&model);
    let spec = env.spec();
    assert_eq!((spec.id.as_str(), spec.obs_dim, spec.act_dim()), ("Walker2d-v4", 17, 6));
    assert_eq!(spec.action_space, ActionSpace::Box { low: vec![-1.0; 6], high: vec![1.0; 6] });
    assert_eq!(spec.max_episode_steps, 1000);
}

#[test]
fn walker2d_model_load_reports_missing_file() {
    let err = Walker2dModel::load("/nonexistent/walker2d.xml").unwrap_err();
    assert!(matches!(err, EnvError::Setup(_)), "{err:?}");
    assert!(err.to_string().contains("/nonexistent/walker2d.xml"), "{err}");
}

#[test]
fn walker2d_is_send() {
    fn assert_send<T: Send>() {}
    assert_send::<Walker2d>();
}

/// The reset draws qpos noise first, then qvel noise, from a ChaCha8 stream seeded by `reset`.
#[test]
fn walker2d_reset_draws_qpos_then_qvel_noise() {
    let mut env = Walker2d::new(&model());
    let obs = env.reset(Some(7)).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let noise: Vec<f64> = (0..18).map(|_| rng.random_range(-NOISE..NOISE)).collect();
    let qpos: Vec<f64> = INIT_QPOS.iter().zip(&noise[..9]).map(|(q, u)| q + u).collect();
    let want = [qpos.as_slice(), &noise[9..]].concat();
    assert_eq!(env.state(), want);
    assert_eq!(obs, want[1..], "obs = qpos[1..] ++ qvel (well inside the velocity clip)");
    assert!(env.info().is_empty(), "Walker2d-v4's reset info is empty");

    // Same seed, same state; no seed continues the stream.
    assert_eq!(env.reset(Some(7)).unwrap(), obs);
    assert_ne!(env.reset(None).unwrap(), obs);
}

/// Over many resets, each of the 18 noise coordinates looks like U(-5e-3, 5e-3): in range,
/// mean 0 and variance a²/3 within 5 standard errors, extremes near ±a, and uncorrelated.
#[test]
fn walker2d_reset_noise_is_uniform() {
    const N: usize = 4000;
    let mut env = Walker2d::new(&model());
    env.reset(Some(123)).unwrap();
    let samples: Vec<Vec<f64>> = (0..N)
        .map(|_| {
            env.reset(None).unwrap();
            let state = env.state();
            let init = INIT_QPOS.iter().chain(&[0.0; 9]);
            state.iter().zip(init).map(|(s, i)| s - i).collect()
        })
        .collect();

    let n = N as f64;
    let a = NOISE;
    let mean_se = a / (3.0 * n).sqrt();
    let var = a * a / 3.0;
    let var_se = a * a * (4.0 / 45.0f64).sqrt() / n.sqrt();
    let mut means = Vec::new();
    for k in 0..18 {
        let column: Vec<f64> = samples.iter().map(|s| s[k]).collect();
        // qpos[1] = 1.25 + u is rounded to 1.25's ulp (2.2e-16), far below the range's edge.
        let eps = 1e-15;
        assert!(column.iter().all(|&u| -a - eps <= u && u < a + eps), "coordinate {k} in range");
        let mean = column.iter().sum::<f64>() / n;
        let second = column.iter().map(|u| u * u).sum::<f64>() / n;
        assert!(mean.abs() < 5.0 * mean_se, "coordinate {k}: mean {mean:e}");
        assert!((second - var).abs() < 5.0 * var_se, "coordinate {k}: E[u²] {second:e} vs {var:e}");
        let (lo, hi) = column.iter().fold((a, -a), |(lo, hi), &u| (lo.min(u), hi.max(u)));
        assert!(lo < -0.99 * a && hi > 0.99 * a, "coordinate {k}: range [{lo:e}, {hi:e}]");
        means.push(mean);
    }
    // Neighbouring coordinates (qpos[8]/qvel[0] included) are uncorrelated.
    for k in 0..17 {
        let cov =
            samples.iter().map(|s| (s[k] - means[k]) * (s[k + 1] - means[k + 1])).sum::<f64>() / n;
        let corr = cov / var;
        assert!(corr.abs() < 5.0 / n.sqrt(), "coordinates {k}, {}: correlation {corr}", k + 1);
    }
}

#[test]
fn walker2d_rejects_non_finite_actions_before_mujoco() {
    let mut env = Walker2d::new(&model());
    env.reset(Some(1)).unwrap();
    let before = env.state();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut action = [0.1; 6];
        action[3] = bad;
        match env.step(Action::Box(&action)) {
            Err(EnvError::NonFiniteAction { index: 3, value, .. }) => {
                assert_eq!(value.to_bits(), bad.to_bits())
            }
            other => panic!("{bad}: {other:?}"),
        }
    }
    assert!(matches!(env.step(Action::Box(&[0.0; 5])), Err(EnvError::BadAction { .. })));
    assert_eq!(env.state(), before, "a rejected action leaves the simulation untouched");
    assert!(env.step(Action::Box(&[0.1; 6])).is_ok(), "the env goes on after a rejected action");
}

#[test]
fn walker2d_rejects_bad_states() {
    let mut env = Walker2d::new(&model());
    env.reset(Some(1)).unwrap();
    assert!(matches!(env.set_state(&[0.0; 17]), Err(EnvError::BadState(_))));
    let mut state = env.state();
    state[10] = f64::NAN;
    assert!(matches!(env.set_state(&state), Err(EnvError::BadState(_))));
    let err = env.set_sim_state(&[0.0; 9], &[0.0; 9], &[0.0; 8], 0.0).unwrap_err();
    assert!(matches!(err, EnvError::BadState(_)), "{err:?}");
}

/// A log sink for one test: `tracing` output collected in memory.
#[derive(Clone, Default)]
struct LogBuffer(Arc<Mutex<Vec<u8>>>);

impl std::io::Write for LogBuffer {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        self.0.lock().unwrap().extend_from_slice(bytes);
        Ok(bytes.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// A velocity MuJoCo flags as unstable (|qvel| > 1e10) makes it warn and reset its data; the
/// env truncates the episode with a `tracing` warning instead of panicking, and the next
/// episode runs normally.
#[test]
fn walker2d_mujoco_warning_truncates_the_episode() {
    let log = LogBuffer::default();
    let writer = log.clone();
    let subscriber =
        tracing_subscriber::fmt().with_writer(move || writer.clone()).with_ansi(false).finish();
    let mut env = Walker2d::new(&model());
    env.reset(Some(3)).unwrap();
    let mut state = env.state();
    state[9] = 1e12;
    env.set_state(&state).unwrap();
    let step =
        tracing::subscriber::with_default(subscriber, || env.step(Action::Box(&[0.0; 6])).unwrap());
    assert!(step.truncated && !step.terminated, "a MuJoCo warning truncates");
    assert!(step.obs.iter().all(|v| v.is_finite()), "{:?}", step.obs);
    assert!((env.state()[1] - 1.25).abs() < 0.01, "MuJoCo reset its data to the default pose");
    let log = String::from_utf8(log.0.lock().unwrap().clone()).unwrap();
    assert!(log.contains("WARN mujoco"), "MuJoCo's own message is routed to tracing: {log}");
    assert!(log.contains("bad qvel"), "the env names the warning: {log}");

    env.reset(None).unwrap();
    let step = env.step(Action::Box(&[0.0; 6])).unwrap();
    assert!(!step.truncated && !step.terminated, "the warning counters were cleared");
}

/// The time limit counts steps since the reset (set_state leaves the count, as in Gymnasium),
/// whether or not the walker has fallen: truncated on the 1000th step and not before.
#[test]
fn walker2d_truncates_at_the_1000th_step() {
    let mut env = Walker2d::new(&model());
    for _ in 0..2 {
        env.reset(Some(0)).unwrap();
        let start = env.state();
        for t in 1..=1000 {
            if t == 500 {
                env.set_state(&start).unwrap();
            }
            let step = env.step(Action::Box(&[0.0; 6])).unwrap();
            assert_eq!(step.truncated, t == 1000, "t={t}");
        }
    }
}

fn random_actions(rng: &mut ChaCha8Rng, len: usize) -> Vec<f64> {
    // Beyond the bounds on purpose: VecEnv clips them.
    (0..len).map(|_| rng.random_range(-1.5..1.5)).collect()
}

/// The batch is a function of the seed only: 1, 2 and 3 threads give the same bits.
#[test]
fn walker2d_parallel_vec_env_is_bit_identical_to_single_threaded() {
    let model = model();
    let run = |threads: usize| {
        let envs: Vec<Box<dyn Env>> =
            (0..8).map(|_| Box::new(Walker2d::new(&model)) as Box<dyn Env>).collect();
        let mut venv = VecEnv::new(envs, threads).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(99);
        let mut bits: Vec<u64> = venv.reset(11).unwrap().iter().map(|v| v.to_bits()).collect();
        let mut episodes = 0;
        for _ in 0..300 {
            let step = venv.step(&random_actions(&mut rng, 8 * 6)).unwrap();
            bits.extend(step.obs.iter().chain(&step.rewards).map(|v| v.to_bits()));
            bits.extend(step.terminated.iter().chain(&step.truncated).map(|&b| u64::from(b)));
            for final_obs in step.final_obs.iter().flatten() {
                bits.extend(final_obs.iter().map(|v| v.to_bits()));
            }
            episodes += step.episodes.len();
        }
        (bits, episodes)
    };
    let (single, episodes) = run(1);
    assert!(episodes > 8, "random actions end episodes, so auto-reset is exercised");
    assert!(single == run(2).0, "2 threads differ from 1");
    assert!(single == run(3).0, "3 threads differ from 1");
}

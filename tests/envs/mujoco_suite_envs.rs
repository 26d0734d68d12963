//! The Gymnasium 1.1.1 MuJoCo v4 suite beyond Hopper and Walker2d, and the v5 envs, against
//! Gymnasium 1.1.1 + MuJoCo 3.17.0: per env, every reference trace of `tests/fixtures/` replayed bit for bit from
//! its recorded state (by both start paths), the spec and model facts of
//! `tests/fixtures/REFERENCE_SUITE.md`, and the reset distribution, checked statistically.

use crate::mujoco_suite::{
    Noise, Start, assert_reset_distribution, normal, replay, traces, uniform,
};
use cinder::envs::mujoco::{MujocoEnv, MujocoModel, MujocoTask};
use cinder::envs::{
    Action, ActionSpace, AntTask, AntV5Task, Env, EnvError, EnvKwargs, HalfCheetahTask,
    HalfCheetahV5Task, HopperV5Task, HumanoidStandupTask, HumanoidStandupV5Task, HumanoidTask,
    HumanoidV5Task, InvertedDoublePendulumTask, InvertedDoublePendulumV5Task, InvertedPendulumTask,
    InvertedPendulumV5Task, PusherV5Task, ReacherTask, ReacherV5Task, SwimmerTask, SwimmerV5Task,
    Walker2dTask, Walker2dV5Task, make_many,
};
use mujoco_rs::prelude::MjtIntegrator;

/// Resets per reset-distribution test.
const RESETS: usize = 4000;

/// What an env of the suite must be, from `REFERENCE_SUITE.md`'s model table and its sections.
struct Facts {
    /// Trace file prefix and count.
    traces: (&'static str, usize),
    obs_dim: usize,
    /// Every actuator's ctrlrange is ±this.
    action_bound: f64,
    max_episode_steps: usize,
    frame_skip: usize,
    timestep: f64,
    integrator: MjtIntegrator,
    /// The model's `qpos0` (Gymnasium's `init_qpos`).
    init_qpos: Vec<f64>,
    /// The qpos the reset draws around, where it is not `init_qpos`.
    reset_qpos: Option<Vec<f64>>,
    /// The reset's noise on each coordinate of `qpos ++ qvel` (velocities around zero).
    reset_noise: Vec<Noise>,
}

fn model<T: MujocoTask>() -> MujocoModel<T> {
    MujocoModel::<T>::load_default().expect("run scripts/setup_mujoco.sh")
}

fn check_replays<T: MujocoTask>(facts: Facts) {
    let (prefix, count) = facts.traces;
    for trace in &traces(prefix, T::ID, count) {
        // The trace's constructor arguments, Gymnasium's defaults unless it names others.
        let model = trace.model::<T>();
        replay(&model, trace, Start::SimState);
        // Every trace starts from a reset-like state (zero warm start, time 0), so the
        // Env::set_state path must reproduce all of them too.
        replay(&model, trace, Start::EnvSetState);
    }
}

fn check_spec<T: MujocoTask>(facts: Facts) {
    let model = model::<T>();
    let m = model.mj_model();
    assert_eq!(m.opt().timestep, facts.timestep, "{}", T::ID);
    assert_eq!(m.opt().integrator, facts.integrator as i32, "{}", T::ID);
    assert_eq!(m.qpos0(), facts.init_qpos, "{}", T::ID);
    let env = MujocoEnv::<T>::new(&model);
    let spec = env.spec();
    assert_eq!(spec.id, T::ID);
    let (nq, nv, nu) = T::SIZES;
    assert_eq!((m.nq() as usize, m.nv() as usize, m.nu() as usize), (nq, nv, nu));
    assert_eq!((spec.obs_dim, spec.act_dim()), (facts.obs_dim, nu), "{}", T::ID);
    let bound = facts.action_bound;
    let (low, high) = (vec![-bound; nu], vec![bound; nu]);
    assert_eq!(spec.action_space, ActionSpace::Box { low, high }, "{}", T::ID);
    assert_eq!(spec.max_episode_steps, facts.max_episode_steps, "{}", T::ID);
    assert_eq!(MujocoEnv::<T>::FRAME_SKIP, facts.frame_skip, "{}", T::ID);
    assert_eq!(env.sim().dt(), facts.timestep * facts.frame_skip as f64, "{}", T::ID);
    assert_eq!(facts.reset_noise.len(), nq + nv, "{}", T::ID);
    let mut env = make_many(T::ID, 1).unwrap().pop().unwrap();
    assert_eq!(env.reset(Some(3)).unwrap().len(), facts.obs_dim, "{}: the reset's obs", T::ID);
    let step = env.step(Action::Box(&vec![0.0; nu])).unwrap();
    assert_eq!(step.obs.len(), facts.obs_dim, "{}: a step's obs", T::ID);
    let reset_again = env.reset(Some(3)).unwrap();
    assert_eq!(env.reset(Some(3)).unwrap(), reset_again, "{}: same seed, same reset", T::ID);
}

fn check_resets<T: MujocoTask>(facts: Facts) {
    let mut env = MujocoEnv::<T>::new(&model::<T>());
    let qpos = facts.reset_qpos.unwrap_or(facts.init_qpos);
    let init = [qpos, vec![0.0; T::SIZES.1]].concat();
    assert_reset_distribution(&mut env, &init, &facts.reset_noise, RESETS);
}

/// The three tests of one env, in a module named after it.
macro_rules! suite_env {
    ($name:ident, $task:ty, $facts:expr) => {
        mod $name {
            use super::*;

            #[test]
            fn matches_gymnasium_traces_bit_for_bit() {
                check_replays::<$task>($facts);
            }

            #[test]
            fn has_gymnasiums_spec() {
                check_spec::<$task>($facts);
            }

            #[test]
            fn resets_as_gymnasium() {
                check_resets::<$task>($facts);
            }
        }
    };
}

/// `[v]` followed by `n` zeros.
fn then_zeros(head: &[f64], n: usize) -> Vec<f64> {
    [head, &vec![0.0; n]].concat()
}

suite_env!(
    half_cheetah,
    HalfCheetahTask,
    Facts {
        traces: ("halfcheetah", 4),
        obs_dim: 17,
        action_bound: 1.0,
        max_episode_steps: 1000,
        frame_skip: 5,
        timestep: 0.01,
        integrator: MjtIntegrator::mjINT_EULER,
        init_qpos: vec![0.0; 9],
        reset_qpos: None,
        reset_noise: [uniform(9, 0.1), normal(9, 0.1)].concat(),
    }
);

suite_env!(
    swimmer,
    SwimmerTask,
    Facts {
        traces: ("swimmer", 4),
        obs_dim: 8,
        action_bound: 1.0,
        max_episode_steps: 1000,
        frame_skip: 4,
        timestep: 0.01,
        integrator: MjtIntegrator::mjINT_RK4,
        init_qpos: vec![0.0; 5],
        reset_qpos: None,
        reset_noise: uniform(10, 0.1),
    }
);

suite_env!(
    inverted_pendulum,
    InvertedPendulumTask,
    Facts {
        traces: ("invertedpendulum", 5),
        obs_dim: 4,
        action_bound: 3.0,
        max_episode_steps: 1000,
        frame_skip: 2,
        timestep: 0.02,
        integrator: MjtIntegrator::mjINT_RK4,
        init_qpos: vec![0.0; 2],
        reset_qpos: None,
        reset_noise: uniform(4, 0.01),
    }
);

suite_env!(
    inverted_double_pendulum,
    InvertedDoublePendulumTask,
    Facts {
        traces: ("inverteddoublependulum", 5),
        obs_dim: 11,
        action_bound: 1.0,
        max_episode_steps: 1000,
        frame_skip: 5,
        timestep: 0.01,
        integrator: MjtIntegrator::mjINT_RK4,
        init_qpos: vec![0.0; 3],
        reset_qpos: None,
        reset_noise: [uniform(3, 0.1), normal(3, 0.1)].concat(),
    }
);

suite_env!(
    reacher,
    ReacherTask,
    Facts {
        traces: ("reacher", 4),
        obs_dim: 11,
        action_bound: 1.0,
        max_episode_steps: 50,
        frame_skip: 2,
        timestep: 0.01,
        integrator: MjtIntegrator::mjINT_RK4,
        // The target's sliders are at (0.1, -0.1) in the model; the reset replaces them by the
        // goal, drawn in a disc around the origin, and holds the target still.
        init_qpos: vec![0.0, 0.0, 0.1, -0.1],
        reset_qpos: Some(vec![0.0; 4]),
        reset_noise: [
            uniform(2, 0.1),
            vec![Noise::Disc(0.2); 2],
            uniform(2, 0.005),
            vec![Noise::Exact; 2],
        ]
        .concat(),
    }
);

suite_env!(
    ant,
    AntTask,
    Facts {
        traces: ("ant", 6),
        obs_dim: 27,
        action_bound: 1.0,
        max_episode_steps: 1000,
        frame_skip: 5,
        timestep: 0.01,
        integrator: MjtIntegrator::mjINT_RK4,
        init_qpos: then_zeros(&[0.0, 0.0, 0.75, 1.0], 11),
        reset_qpos: None,
        reset_noise: [uniform(15, 0.1), normal(14, 0.1)].concat(),
    }
);

suite_env!(
    humanoid,
    HumanoidTask,
    Facts {
        traces: ("humanoid", 7),
        obs_dim: 376,
        action_bound: 0.4,
        max_episode_steps: 1000,
        frame_skip: 5,
        timestep: 0.003,
        integrator: MjtIntegrator::mjINT_RK4,
        init_qpos: then_zeros(&[0.0, 0.0, 1.4, 1.0], 20),
        reset_qpos: None,
        reset_noise: uniform(47, 1e-2),
    }
);

suite_env!(
    humanoid_standup,
    HumanoidStandupTask,
    Facts {
        traces: ("humanoidstandup", 3),
        obs_dim: 376,
        action_bound: 0.4,
        max_episode_steps: 1000,
        frame_skip: 5,
        timestep: 0.003,
        integrator: MjtIntegrator::mjINT_RK4,
        init_qpos: then_zeros(&[0.0, 0.0, 0.105, 1.0], 20),
        reset_qpos: None,
        reset_noise: uniform(47, 1e-2),
    }
);

// The v5 envs (their traces include one with non-default constructor arguments each).

suite_env!(
    walker2d_v5,
    Walker2dV5Task,
    Facts {
        traces: ("walker2d_v5", 5),
        obs_dim: 17,
        action_bound: 1.0,
        max_episode_steps: 1000,
        frame_skip: 4,
        timestep: 0.002,
        integrator: MjtIntegrator::mjINT_RK4,
        init_qpos: then_zeros(&[0.0, 1.25], 7),
        reset_qpos: None,
        reset_noise: uniform(18, 5e-3),
    }
);

suite_env!(
    hopper_v5,
    HopperV5Task,
    Facts {
        traces: ("hopper_v5", 6),
        obs_dim: 11,
        action_bound: 1.0,
        max_episode_steps: 1000,
        frame_skip: 4,
        timestep: 0.002,
        integrator: MjtIntegrator::mjINT_RK4,
        init_qpos: then_zeros(&[0.0, 1.25], 4),
        reset_qpos: None,
        reset_noise: uniform(12, 5e-3),
    }
);

suite_env!(
    half_cheetah_v5,
    HalfCheetahV5Task,
    Facts {
        traces: ("halfcheetah_v5", 4),
        obs_dim: 17,
        action_bound: 1.0,
        max_episode_steps: 1000,
        frame_skip: 5,
        timestep: 0.01,
        integrator: MjtIntegrator::mjINT_EULER,
        init_qpos: vec![0.0; 9],
        reset_qpos: None,
        reset_noise: [uniform(9, 0.1), normal(9, 0.1)].concat(),
    }
);

suite_env!(
    swimmer_v5,
    SwimmerV5Task,
    Facts {
        traces: ("swimmer_v5", 4),
        obs_dim: 8,
        action_bound: 1.0,
        max_episode_steps: 1000,
        frame_skip: 4,
        timestep: 0.01,
        integrator: MjtIntegrator::mjINT_RK4,
        init_qpos: vec![0.0; 5],
        reset_qpos: None,
        reset_noise: uniform(10, 0.1),
    }
);

suite_env!(
    inverted_pendulum_v5,
    InvertedPendulumV5Task,
    Facts {
        traces: ("invertedpendulum_v5", 6),
        obs_dim: 4,
        action_bound: 3.0,
        max_episode_steps: 1000,
        frame_skip: 2,
        timestep: 0.02,
        integrator: MjtIntegrator::mjINT_RK4,
        init_qpos: vec![0.0; 2],
        reset_qpos: None,
        reset_noise: uniform(4, 0.01),
    }
);

suite_env!(
    inverted_double_pendulum_v5,
    InvertedDoublePendulumV5Task,
    Facts {
        traces: ("inverteddoublependulum_v5", 6),
        obs_dim: 9,
        action_bound: 1.0,
        max_episode_steps: 1000,
        frame_skip: 5,
        timestep: 0.01,
        integrator: MjtIntegrator::mjINT_RK4,
        init_qpos: vec![0.0; 3],
        reset_qpos: None,
        reset_noise: [uniform(3, 0.1), normal(3, 0.1)].concat(),
    }
);

suite_env!(
    reacher_v5,
    ReacherV5Task,
    Facts {
        traces: ("reacher_v5", 5),
        obs_dim: 10,
        action_bound: 1.0,
        max_episode_steps: 50,
        frame_skip: 2,
        timestep: 0.01,
        integrator: MjtIntegrator::mjINT_RK4,
        init_qpos: vec![0.0, 0.0, 0.1, -0.1],
        reset_qpos: Some(vec![0.0; 4]),
        reset_noise: [
            uniform(2, 0.1),
            vec![Noise::Disc(0.2); 2],
            uniform(2, 0.005),
            vec![Noise::Exact; 2],
        ]
        .concat(),
    }
);

suite_env!(
    ant_v5,
    AntV5Task,
    Facts {
        traces: ("ant_v5", 6),
        obs_dim: 105,
        action_bound: 1.0,
        max_episode_steps: 1000,
        frame_skip: 5,
        timestep: 0.01,
        integrator: MjtIntegrator::mjINT_RK4,
        init_qpos: then_zeros(&[0.0, 0.0, 0.75, 1.0], 11),
        reset_qpos: None,
        reset_noise: [uniform(15, 0.1), normal(14, 0.1)].concat(),
    }
);

suite_env!(
    humanoid_v5,
    HumanoidV5Task,
    Facts {
        traces: ("humanoid_v5", 7),
        obs_dim: 348,
        action_bound: 0.4,
        max_episode_steps: 1000,
        frame_skip: 5,
        timestep: 0.003,
        integrator: MjtIntegrator::mjINT_RK4,
        init_qpos: then_zeros(&[0.0, 0.0, 1.4, 1.0], 20),
        reset_qpos: None,
        reset_noise: uniform(47, 1e-2),
    }
);

suite_env!(
    humanoid_standup_v5,
    HumanoidStandupV5Task,
    Facts {
        traces: ("humanoidstandup_v5", 4),
        obs_dim: 348,
        action_bound: 0.4,
        max_episode_steps: 1000,
        frame_skip: 5,
        timestep: 0.003,
        integrator: MjtIntegrator::mjINT_RK4,
        init_qpos: then_zeros(&[0.0, 0.0, 0.105, 1.0], 20),
        reset_qpos: None,
        reset_noise: uniform(47, 1e-2),
    }
);

/// Pusher-v5's replays and spec; its reset, whose object is drawn by rejection, has a test of
/// its own.
mod pusher_v5 {
    use super::*;

    fn facts() -> Facts {
        Facts {
            traces: ("pusher_v5", 5),
            obs_dim: 23,
            action_bound: 2.0,
            max_episode_steps: 100,
            frame_skip: 5,
            timestep: 0.01,
            integrator: MjtIntegrator::mjINT_EULER,
            init_qpos: vec![0.0; 11],
            reset_qpos: None,
            // Not read by these two tests.
            reset_noise: vec![Noise::Exact; 22],
        }
    }

    #[test]
    fn matches_gymnasium_traces_bit_for_bit() {
        check_replays::<PusherV5Task>(facts());
    }

    #[test]
    fn has_gymnasiums_spec() {
        check_spec::<PusherV5Task>(facts());
    }

    /// The arm starts at rest pose exactly, with U(±0.005) joint velocities; the goal at the
    /// origin, still; the object still, uniform on `[-0.3, 0) × [-0.2, 0.2)` outside the disc
    /// of radius 0.17 around the goal (of which the half with x < 0 lies in that rectangle).
    #[test]
    fn resets_as_gymnasium() {
        let mut env = MujocoEnv::<PusherV5Task>::new(&model::<PusherV5Task>());
        let states: Vec<Vec<f64>> = (0..RESETS as u64)
            .map(|seed| {
                env.reset(Some(1000 + seed)).unwrap();
                env.state()
            })
            .collect();
        let column = |k: usize| -> Vec<f64> { states.iter().map(|s| s[k]).collect() };
        for k in (0..7).chain([9, 10]).chain(18..22) {
            Noise::Exact.check(&format!("Pusher-v5 reset, state[{k}]"), &column(k));
        }
        for k in 11..18 {
            Noise::Uniform(0.005).check(&format!("Pusher-v5 reset, qvel[{}]", k - 11), &column(k));
        }
        for s in &states {
            let (x, y) = (s[7], s[8]);
            assert!((-0.3..0.0).contains(&x) && (-0.2..0.2).contains(&y), "object at ({x}, {y})");
            assert!(x.hypot(y) > 0.17, "object at ({x}, {y}), within 0.17 of the goal");
        }
        // Moments over the region A = rectangle minus half disc (r = 0.17), in closed form.
        let r: f64 = 0.17;
        let area = 0.3 * 0.4 - std::f64::consts::PI * r.powi(2) / 2.0;
        let half_disc_x2 = std::f64::consts::PI * r.powi(4) / 8.0;
        let x_mean = (-0.045 * 0.4 + 2.0 / 3.0 * r.powi(3)) / area;
        let x2 = (0.027 / 3.0 * 0.4 - half_disc_x2) / area;
        let y2 = (0.3 * 0.016 / 3.0 - half_disc_x2) / area;
        let n = RESETS as f64;
        for (what, values, mean, second) in
            [("x", column(7), x_mean, x2), ("y", column(8), 0.0, y2)]
        {
            let got = values.iter().sum::<f64>() / n;
            let tol = 5.0 * ((second - mean * mean) / n).sqrt();
            assert!((got - mean).abs() < tol, "object {what}: mean {got}, expected {mean} ± {tol}");
            let got2 = values.iter().map(|v| v * v).sum::<f64>() / n;
            // Var[v²] ≤ E[v⁴] ≤ max v² · E[v²], and |x| ≤ 0.3, |y| ≤ 0.2.
            let tol2 = 5.0 * (0.09 * second / n).sqrt();
            assert!(
                (got2 - second).abs() < tol2,
                "object {what}: E[{what}²] {got2}, expected {second} ± {tol2}"
            );
        }
    }
}

#[test]
fn walker2d_resets_as_gymnasium() {
    let mut env = MujocoEnv::<Walker2dTask>::new(&model());
    let init = then_zeros(&[0.0, 1.25], 16);
    assert_reset_distribution(&mut env, &init, &uniform(18, 5e-3), RESETS);
}

/// Bad input as for Walker2d, on one env of the suite: the action's length and finiteness are
/// checked before MuJoCo sees it, and the env goes on afterwards.
#[test]
fn ant_rejects_bad_actions() {
    let mut env = MujocoEnv::<AntTask>::new(&model());
    env.reset(Some(1)).unwrap();
    let before = env.state();
    let err = env.step(Action::Box(&[0.0; 7])).unwrap_err().to_string();
    assert!(err.contains("takes 8 action values, got 7"), "{err}");
    assert!(matches!(env.step(Action::Box(&[0.0; 9])), Err(EnvError::BadAction { .. })));
    let mut action = [0.1; 8];
    action[5] = f64::NAN;
    match env.step(Action::Box(&action)) {
        Err(EnvError::NonFiniteAction { index: 5, value, .. }) => assert!(value.is_nan()),
        other => panic!("{other:?}"),
    }
    assert_eq!(env.state(), before, "a rejected action leaves the simulation untouched");
    assert!(env.step(Action::Box(&[0.1; 8])).is_ok(), "the env goes on after a rejected action");
}

#[test]
fn unknown_env_ids_list_every_known_id() {
    let err = make_many("Pusher-v4", 1).err().expect("Pusher-v4 is not in the registry");
    let message = err.to_string();
    for entry in cinder::envs::REGISTRY {
        assert!(message.contains(entry.id), "{} is missing from: {message}", entry.id);
    }
    assert_eq!(cinder::envs::REGISTRY.len(), 26, "{message}");
}

/// The reset distribution of `T` with `reset_noise_scale = scale`: uniform on every qpos entry,
/// and uniform (`uniform_qvel`) or normal on every qvel entry.
fn check_scaled_reset<T: MujocoTask>(scale: f64, uniform_qvel: bool) {
    let kwargs: EnvKwargs = toml::from_str(&format!("reset_noise_scale = {scale}")).unwrap();
    let task = T::from_kwargs(&kwargs).unwrap();
    let model = MujocoModel::<T>::for_task(task).unwrap();
    let (nq, nv) = (model.mj_model().nq() as usize, model.mj_model().nv() as usize);
    let init = [model.mj_model().qpos0().to_vec(), vec![0.0; nv]].concat();
    let noise = match uniform_qvel {
        true => uniform(nq + nv, scale),
        false => [uniform(nq, scale), normal(nv, scale)].concat(),
    };
    let mut env = MujocoEnv::<T>::new(&model);
    assert_reset_distribution(&mut env, &init, &noise, RESETS);
}

/// `reset_noise_scale` off its default scales the reset noise, of the kind each env draws:
/// uniform on qpos and qvel (Walker2d-v5, Swimmer-v4, Humanoid-v5), uniform on qpos and normal
/// on qvel (HalfCheetah-v5, Ant-v4, InvertedDoublePendulum-v5). The traces cannot show it:
/// they start from Gymnasium's recorded reset state.
#[test]
fn reset_noise_scale_scales_the_reset_noise() {
    check_scaled_reset::<Walker2dV5Task>(0.1, true);
    check_scaled_reset::<SwimmerTask>(0.3, true);
    check_scaled_reset::<HumanoidV5Task>(0.05, true);
    check_scaled_reset::<HalfCheetahV5Task>(0.2, false);
    check_scaled_reset::<AntTask>(0.05, false);
    check_scaled_reset::<InvertedDoublePendulumV5Task>(0.3, false);
}

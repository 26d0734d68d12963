//! Hopper-v4 against Gymnasium 1.1.1 + MuJoCo 3.17.0: the 6 reference traces in
//! `tests/fixtures/` replayed from their recorded initial state, bit for bit; and the model's
//! facts (`tests/fixtures/REFERENCE_SUITE.md`).

use crate::mujoco_suite::{Start, assert_reset_distribution, replay, traces, uniform};
use cinder::envs::{
    ActionSpace, Env, EnvError, Hopper, HopperModel, HopperTask, Walker2dModel, make_many,
};

fn model() -> HopperModel {
    HopperModel::load_default().expect("run scripts/setup_mujoco.sh")
}

#[test]
fn hopper_matches_gymnasium_traces_bit_for_bit() {
    let traces = traces("hopper", "Hopper-v4", 6);
    for trace in &traces {
        // The last trace's env has non-default constructor arguments, from its header.
        let model = trace.model::<HopperTask>();
        replay(&model, trace, Start::SimState);
        // Every trace starts from a reset-like state (zero warm start, time 0), so the
        // Env::set_state path must reproduce all of them too.
        replay(&model, trace, Start::EnvSetState);
    }
}

#[test]
fn hopper_has_gymnasiums_spec_and_reset() {
    let model = model();
    let m = model.mj_model();
    assert_eq!(m.opt().timestep, 0.002);
    assert_eq!(m.qpos0(), [0.0, 1.25, 0.0, 0.0, 0.0, 0.0]);
    let mut env = Hopper::new(&model);
    let spec = env.spec().clone();
    assert_eq!((spec.id.as_str(), spec.obs_dim, spec.act_dim()), ("Hopper-v4", 11, 3));
    assert_eq!(spec.action_space, ActionSpace::Box { low: vec![-1.0; 3], high: vec![1.0; 3] });
    assert_eq!(spec.max_episode_steps, 1000);
    assert_eq!(Hopper::FRAME_SKIP, 4);

    let obs = env.reset(Some(2)).unwrap();
    let state = env.state();
    let init = [0.0, 1.25, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    assert!(state.iter().zip(init).all(|(s, i)| (s - i).abs() < 5e-3), "{state:?}");
    assert_ne!(state[..], init[..], "the reset adds noise");
    assert_eq!(obs, state[1..], "obs = qpos[1..] ++ qvel (well inside the velocity clip)");
    assert_eq!(env.reset(Some(2)).unwrap(), obs, "same seed, same reset");
}

#[test]
fn hopper_resets_as_gymnasium() {
    let mut env = Hopper::new(&model());
    let init = [0.0, 1.25, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    assert_reset_distribution(&mut env, &init, &uniform(12, 5e-3), 4000);
}

#[test]
fn hopper_is_in_the_registry() {
    let envs = make_many("Hopper-v4", 2).unwrap();
    assert!(envs.iter().all(|env| env.spec().id == "Hopper-v4"));
}

#[test]
fn a_model_of_other_sizes_is_refused() {
    let hopper_xml = cinder::envs::mujoco::model_path("Hopper-v4", "hopper.xml").unwrap();
    let err = Walker2dModel::load(&hopper_xml).unwrap_err();
    assert!(matches!(err, EnvError::Setup(_)), "{err:?}");
    assert!(
        err.to_string().ends_with("(nq, nv, nu) = (6, 6, 3), Walker2d-v4 has (9, 9, 6)"),
        "{err}"
    );
}

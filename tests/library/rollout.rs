//! The rollout keeps the observations its values were computed from, and PPO's
//! `recompute_advantage` uses them: a pass after the first is the update a fresh one would make
//! on the rollout with the current critic's values. PPO's `normalize_value_target` is the plain
//! update on the rollout with its rewards divided by the returns' running standard deviation.

use cinder::Rollout;
use cinder::agents::Agent;
use cinder::collector::Collector;
use cinder::config::Config;
use cinder::gae::{Advantages, gae};
use cinder::normalize::{EPS, ObsNormalizer, RunningMeanStd};
use cinder::train::build_venv;

/// PPO on Pendulum-v1: 4 copies × 256 steps, so each copy is truncated at its 200th step and
/// the rollout holds final observations; normalised observations, as the policy sees them. One
/// minibatch of the whole rollout, so that a pass's update does not depend on the shuffle, and
/// a large learning rate, so that one pass changes the critic enough to matter.
fn config(extra: &str) -> Config {
    let text = format!(
        "[env]\nid = \"Pendulum-v1\"\nn_envs = 4\n[agent]\nalgo = \"ppo\"\nn_steps = 256\n\
         minibatch_size = 1024\nlr = 1e-2\n{extra}\n[train]\nseed = 5\nnormalize_obs = true\n"
    );
    Config::from_toml_str(&text, "test config", &[]).unwrap()
}

fn collect(config: &Config, agent: &mut dyn Agent) -> Rollout {
    let venv = build_venv(config, config.env.n_envs).unwrap();
    let obs_norm = Some(ObsNormalizer::new(venv.spec().obs_dim));
    let mut collector = Collector::new(venv, 3, obs_norm, None).unwrap();
    collector.collect(agent, config.agent.n_steps()).unwrap().0
}

fn build(config: &Config) -> Box<dyn Agent> {
    let spec = build_venv(config, 1).unwrap().spec().clone();
    config.agent.build(&spec, &config.nn, config.train.seed)
}

/// The deterministic actions and values of a fixed set of observations.
fn outputs(agent: &mut dyn Agent, obs_dim: usize) -> (Vec<f32>, Vec<f32>) {
    let obs: Vec<f32> = (0..7 * obs_dim).map(|i| (i as f32 * 0.37).sin()).collect();
    (agent.act(&obs, None, true).actions, agent.values(&obs))
}

#[test]
fn a_rollout_keeps_the_observations_of_its_bootstrap_values() {
    let config = config("");
    let mut agent = build(&config);
    let rollout = collect(&config, agent.as_mut());
    let truncated = rollout.truncated.iter().filter(|&&t| t).count();
    assert_eq!(truncated, 4, "each copy is truncated once in 256 steps");
    assert_eq!(rollout.final_obs.len(), truncated * rollout.obs_dim);
    assert_eq!(rollout.last_obs.len(), rollout.n_envs * rollout.obs_dim);
    // The same critic gives back the rollout's own values, bit for bit.
    let again = rollout.values_under(|obs| agent.values(obs));
    let own = rollout.own_values();
    assert_eq!(own.values, rollout.values);
    assert_eq!(
        (&own.final_values, &own.last_values),
        (&rollout.final_values, &rollout.last_values)
    );
    assert_eq!(again, own);
    assert!(own.final_values.iter().filter(|&&v| v != 0.0).count() == truncated);
}

#[test]
fn a_recomputed_pass_is_an_update_on_the_rollout_with_the_current_critic() {
    // Two passes with recomputation ...
    let recompute = config("n_epochs = 2\nrecompute_advantage = true");
    let mut agent = build(&recompute);
    let rollout = collect(&recompute, agent.as_mut());
    agent.learn(&rollout, 0.25).unwrap();

    // ... are one pass, then one more on the rollout with the critic's values after the first.
    let one_pass = config("n_epochs = 1");
    let mut stepwise = build(&one_pass);
    assert_eq!(collect(&one_pass, stepwise.as_mut()), rollout, "the same rollout");
    stepwise.learn(&rollout, 0.25).unwrap();
    let now = rollout.values_under(|obs| stepwise.values(obs));
    assert_ne!(now.values, rollout.values, "the first pass changed the critic");
    let relabelled = Rollout {
        values: now.values,
        final_values: now.final_values,
        last_values: now.last_values,
        ..rollout.clone()
    };
    stepwise.learn(&relabelled, 0.25).unwrap();
    // Equal up to the order of the loss's sums (the shuffled rows of the one minibatch).
    let obs_dim = rollout.obs_dim;
    let (ours, theirs) = (outputs(agent.as_mut(), obs_dim), outputs(stepwise.as_mut(), obs_dim));
    let gap = largest_gap(&ours, &theirs);
    assert!(gap < 1e-5, "{gap}: {ours:?} against {theirs:?}");

    // Without recomputation the second pass uses the first critic's values: another update.
    let mut plain = build(&config("n_epochs = 2"));
    plain.learn(&rollout, 0.25).unwrap();
    let gap = largest_gap(&outputs(plain.as_mut(), obs_dim), &ours);
    assert!(gap > 1e-3, "without recomputation the update is {gap} away");
}

/// The largest difference between two agents' outputs.
fn largest_gap(a: &(Vec<f32>, Vec<f32>), b: &(Vec<f32>, Vec<f32>)) -> f32 {
    let pairs = a.0.iter().zip(&b.0).chain(a.1.iter().zip(&b.1));
    pairs.map(|(x, y)| (x - y).abs()).fold(0.0, f32::max)
}

/// With `normalize_value_target`, an update is the plain one on the rollout with its rewards
/// divided by σ, the returns' running standard deviation so far: GAE is linear, so
/// GAE(r/σ, V_θ) = GAE(r, σ·V_θ)/σ gives the targets R/σ, and Â/σ, which the per-minibatch
/// normalisation makes Â again. σ is 1 before the first update, so the second one tells.
#[test]
fn value_target_normalisation_is_the_plain_update_on_rewards_over_sigma() {
    let normalised = config("n_epochs = 2\nnormalize_value_target = true");
    let plain_config = config("n_epochs = 2");
    let (mut agent, mut plain) = (build(&normalised), build(&plain_config));
    let (gamma, lambda) = (0.99, 0.95);
    let mut stats = RunningMeanStd::new(1);
    let mut rollout = collect(&normalised, agent.as_mut());
    for update in 0..2 {
        let sigma = (stats.var[0] + EPS).sqrt() as f32;
        let scaled_values = rollout.own_values().scaled(sigma);
        let Advantages { returns, .. } = gae(rollout.gae_input_with(&scaled_values), gamma, lambda);
        stats.update(&returns.iter().map(|&r| f64::from(r)).collect::<Vec<_>>());
        let over_sigma = Rollout {
            rewards: rollout.rewards.iter().map(|r| r / sigma).collect(),
            ..rollout.clone()
        };
        agent.learn(&rollout, 0.25).unwrap();
        plain.learn(&over_sigma, 0.25).unwrap();
        if update == 1 {
            assert!(sigma > 10.0, "Pendulum's raw returns: σ = {sigma}");
        }
        rollout = collect(&normalised, agent.as_mut());
    }
    let obs_dim = rollout.obs_dim;
    let (ours, theirs) = (outputs(agent.as_mut(), obs_dim), outputs(plain.as_mut(), obs_dim));
    let gap = largest_gap(&ours, &theirs);
    assert!(gap < 1e-5, "{gap}: {ours:?} against {theirs:?}");

    // The second rollout's rewards unscaled: another update.
    let mut unscaled = build(&plain_config);
    let first = collect(&plain_config, unscaled.as_mut());
    unscaled.learn(&first, 0.25).unwrap();
    let second = collect(&normalised, unscaled.as_mut());
    unscaled.learn(&second, 0.25).unwrap();
    let gap = largest_gap(&outputs(unscaled.as_mut(), obs_dim), &ours);
    assert!(gap > 1e-3, "without normalisation the update is {gap} away");
}

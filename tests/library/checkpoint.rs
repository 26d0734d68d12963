//! Checkpoint round trip: an agent saved and loaded into a fresh one acts the same (mean and
//! sampled actions: the RNG is restored) and takes the same next update (the optimiser state
//! is restored, not re-initialised).

use cinder::agents::PPOConfig;
use cinder::collector::Collector;
use cinder::config::{AgentConfig, Config};
use cinder::envs::{Env, Pendulum, VecEnv};

fn config() -> Config {
    let agent = AgentConfig::Ppo(PPOConfig {
        n_steps: 32,
        minibatch_size: 16,
        n_epochs: 2,
        ..PPOConfig::default()
    });
    let mut config = Config { agent, ..Config::default() };
    config.env.n_envs = 2;
    config
}

fn collector() -> Collector {
    let envs = (0..2).map(|_| Box::new(Pendulum::new()) as Box<dyn Env>).collect();
    Collector::new(VecEnv::new(envs, 1).unwrap(), 11, None, None).unwrap()
}

#[test]
fn saved_and_loaded_agents_act_and_learn_alike() {
    let config = config();
    let spec = Pendulum::new().spec().clone();
    let mut agent = config.agent.build(&spec, &config.nn, config.train.seed);
    let mut collect = collector();
    // Train a little so that weights and Adam moments are far from their initial values.
    for _ in 0..3 {
        let (rollout, _) = collect.collect(agent.as_mut(), 32).unwrap();
        agent.learn(&rollout, 0.0).unwrap();
    }
    let dir = std::env::temp_dir().join(format!("cinder-ckpt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    agent.save(&dir).unwrap();

    let mut other = config.agent.build(&spec, &config.nn, 99);
    let obs = [0.1f32, -0.3, 0.5, 0.9, 0.2, -1.0];
    assert_ne!(
        agent.act(&obs, None, true).actions,
        other.act(&obs, None, true).actions,
        "differently seeded agents differ"
    );
    other.load(&dir).unwrap();
    assert_eq!(agent.act(&obs, None, true), other.act(&obs, None, true));
    assert_eq!(agent.act(&obs, None, false), other.act(&obs, None, false), "sampling RNG restored");

    // The same rollout gives the same update only if Adam's moments were restored.
    let (rollout, _) = collect.collect(agent.as_mut(), 32).unwrap();
    let a = agent.learn(&rollout, 0.5).unwrap();
    let b = other.learn(&rollout, 0.5).unwrap();
    assert_eq!(a, b);
    assert_eq!(agent.act(&obs, None, true), other.act(&obs, None, true));
    std::fs::remove_dir_all(&dir).unwrap();
}

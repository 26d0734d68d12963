//! What the library and app test targets share: comparing two checkpoints' agents.

use std::path::Path;

use cinder::checkpoint::Checkpoint;
use cinder::collector::Collector;
use cinder::train::build_venv;

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Asserts that two checkpoints hold the same agent: same weights and sampling stream (same
/// actions), same optimiser state and shuffling stream (same next update). Burn's files differ
/// in their random parameter ids, so the agents are compared, not the bytes.
pub fn assert_same_checkpoint(a: &Path, b: &Path) {
    for file in ["normalizers.json", "meta.json", "rng.json"] {
        assert_eq!(read(&a.join(file)), read(&b.join(file)), "{}", b.join(file).display());
    }
    let config = Checkpoint::open(a).unwrap().config;
    let venv = build_venv(&config, config.env.n_envs).unwrap();
    let spec = venv.spec().clone();
    let load = |dir: &Path| {
        let mut agent = config.agent.build(&spec, &config.nn, config.train.seed);
        agent.load(dir).unwrap();
        agent
    };
    let (mut agent_a, mut agent_b) = (load(a), load(b));
    let obs: Vec<f32> = (0..3 * spec.obs_dim).map(|i| (i as f32 * 0.37).sin()).collect();
    assert_eq!(agent_a.act(&obs, None, true), agent_b.act(&obs, None, true), "{}", b.display());
    assert_eq!(agent_a.act(&obs, None, false), agent_b.act(&obs, None, false), "{}", b.display());
    let mut collector = Collector::new(venv, 5, None, None).unwrap();
    let (rollout, _) = collector.collect(agent_a.as_mut(), config.agent.n_steps()).unwrap();
    let (update_a, update_b) =
        (agent_a.learn(&rollout, 0.5).unwrap(), agent_b.learn(&rollout, 0.5).unwrap());
    assert_eq!(update_a, update_b, "{}: next update", b.display());
    assert_eq!(agent_a.act(&obs, None, true), agent_b.act(&obs, None, true), "{}", b.display());
}

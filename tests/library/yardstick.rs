//! The Pendulum yardstick checks itself: each episode's stored actions, replayed on cinder's
//! Pendulum-v1 from the stored start, score the stored optimum, and that start is the one the
//! set's evaluation seed resets the episode's env copy to.

use cinder::envs::{Action, Env, Pendulum};
use cinder::seeding::derive_seed;
use cinder::yardstick::Yardstick;

#[test]
fn every_stored_action_sequence_scores_its_stored_optimum() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/pendulum_yardstick.json");
    let yardstick = Yardstick::load(&path).unwrap();
    assert_eq!(yardstick.env, "Pendulum-v1");
    let mut replayed = 0;
    for set in &yardstick.sets {
        assert_eq!(set.per_episode.len(), set.episodes, "{}", set.label);
        for (i, episode) in set.per_episode.iter().enumerate() {
            let at = format!("{}, episode {i}", set.label);
            let mut env = Pendulum::new();
            assert_eq!(
                env.reset(Some(derive_seed(set.seed, i as u64))).unwrap(),
                episode.start_obs,
                "{at}"
            );
            assert_eq!(env.state(), episode.start_state, "{at}");
            let mut env = Pendulum::new();
            assert_eq!(env.set_state(&episode.start_state).unwrap(), episode.start_obs, "{at}");
            assert_eq!(episode.actions.len(), env.spec().max_episode_steps, "{at}");
            let mut total = 0.0;
            for (t, &u) in episode.actions.iter().enumerate() {
                let step = env.step(Action::Box(&[u])).unwrap();
                total += step.reward;
                let last = t + 1 == episode.actions.len();
                assert_eq!((step.terminated, step.truncated), (false, last), "{at}, step {t}");
            }
            assert!((total - episode.optimum).abs() < 1e-9, "{at}: {total} vs {}", episode.optimum);
            replayed += 1;
        }
        let mean = set.per_episode.iter().map(|e| e.optimum).sum::<f64>() / set.episodes as f64;
        assert!((mean - set.optimum_mean).abs() < 1e-9, "{}: {mean}", set.label);
    }
    // The fixed 100-episode set and the evaluation episodes of run seeds 0-4.
    assert_eq!(replayed, 200);
}

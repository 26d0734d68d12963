//! Config parsing and validation: every shipped config loads and trains, and each kind of bad input is
//! an error that names the file, the key, the value and what is allowed.

use cinder::config::{AgentConfig, Config, ConfigError};

const BASE: &str = r#"
[env]
id = "Pendulum-v1"
n_envs = 4

[agent]
algo = "ppo"
n_steps = 64
minibatch_size = 32
"#;

fn err(text: &str, overrides: &[&str]) -> String {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Config::from_toml_str(text, "test.toml", &overrides).unwrap_err().to_string()
}

/// The shipped configs (`configs/*.toml`), sorted.
fn shipped_configs() -> Vec<std::path::PathBuf> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs");
    let mut paths: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|entry| entry.unwrap().path())
        .filter(|path| path.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    paths
}

/// Every shipped config loads and, shortened to two updates and a one-episode evaluation at
/// the end, trains: the whole budget, its updates and a finite evaluation return. Without the
/// `mujoco` feature the MuJoCo configs must fail, naming the feature.
#[test]
fn every_shipped_config_loads_and_trains_two_updates() {
    let paths = shipped_configs();
    let names: Vec<String> =
        paths.iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
    // The configs the README and the examples name are among them.
    for name in ["ppo_pendulum.toml", "a2c_pendulum.toml", "ppo_walker.toml", "a2c_walker.toml"] {
        assert!(names.iter().any(|n| n == name), "{name} not in {names:?}");
    }
    for path in &paths {
        let shown = path.display();
        let mut config = Config::load(path, &[]).unwrap_or_else(|e| panic!("{e}"));
        let per_update = (config.agent.n_steps() * config.env.n_envs) as u64;
        config.train.total_steps = 2 * per_update;
        config.eval.every = 0;
        config.eval.episodes = 1;
        let dir = std::env::temp_dir().join(format!(
            "cinder-config-{}-{}",
            std::process::id(),
            path.file_stem().unwrap().to_string_lossy()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        let result =
            cinder::train::train(&config, &cinder::train::TrainOptions::new(&dir), &mut []);
        let _ = std::fs::remove_dir_all(&dir);
        // An env of a feature this build lacks (MuJoCo's, without `mujoco`) must say so.
        if !cinder::envs::env_ids().contains(&config.env.id.as_str()) {
            if cfg!(feature = "mujoco") {
                panic!("{shown}: {} is not built with every feature on", config.env.id);
            }
            let e = result.err().unwrap_or_else(|| panic!("{shown} trained without mujoco"));
            assert!(e.to_string().contains("mujoco"), "{shown}: {e}");
            continue;
        }
        let summary = result.unwrap_or_else(|e| panic!("{shown}: {e}"));
        assert_eq!((summary.env_steps, summary.updates), (2 * per_update, 2), "{shown}");
        let eval = summary.final_eval.unwrap_or_else(|| panic!("{shown}: no evaluation"));
        assert!(eval.return_mean.is_finite(), "{shown}: {}", eval.return_mean);
    }
}

#[test]
fn defaults_fill_missing_keys_and_round_trip() {
    let config = Config::from_toml_str(BASE, "test.toml", &[]).unwrap();
    let AgentConfig::Ppo(ppo) = &config.agent else { panic!("algo = ppo") };
    assert_eq!((ppo.n_steps, ppo.minibatch_size, ppo.gae_lambda), (64, 32, 0.95));
    let again = Config::from_toml_str(&config.to_toml(), "resolved.toml", &[]).unwrap();
    assert_eq!(again, config);
}

#[test]
fn unknown_keys_are_errors_with_their_line() {
    let text = format!("{BASE}clip_rnage = 0.3\n");
    let e = err(&text, &[]);
    assert!(e.starts_with("test.toml:10: unknown field `clip_rnage`"), "{e}");
    let e = err("[envs]\nid = \"Pendulum-v1\"\n", &[]);
    assert!(e.starts_with("test.toml:1: unknown field `envs`"), "{e}");
    // A key of the other algorithm is unknown too.
    let e = err(&format!("{BASE}n_step_returns = true\n"), &[]);
    assert!(e.contains("unknown field `n_step_returns`"), "{e}");
}

#[test]
fn out_of_range_values_name_key_value_and_range() {
    for (set, want) in [
        ("agent.gamma=1.5", "test.toml: agent.gamma = 1.5 is not allowed (allowed: (0, 1])"),
        ("agent.gamma=0", "agent.gamma = 0.0 is not allowed (allowed: (0, 1])"),
        ("agent.lr=0", "agent.lr = 0.0 is not allowed (allowed: > 0)"),
        ("env.n_envs=0", "env.n_envs = 0 is not allowed (allowed: >= 1)"),
        ("nn.actor_hidden=[]", "nn.actor_hidden = [] is not allowed"),
        (
            "env.id=\"Foo-v0\"",
            "env.id = \"Foo-v0\" is not allowed (allowed: Pendulum-v1, CartPole-v1, Acrobot-v1, \
             MountainCar-v0, MountainCarContinuous-v0, Walker2d-v4, Hopper-v4, HalfCheetah-v4, \
             Swimmer-v4, InvertedPendulum-v4, InvertedDoublePendulum-v4, \
             Reacher-v4, Ant-v4, Humanoid-v4, HumanoidStandup-v4)",
        ),
        (
            "agent.minibatch_size=1000",
            "agent.minibatch_size = 1000 is not allowed (allowed: a divisor >= 2 of n_steps * n_envs = 256)",
        ),
        (
            "agent.clip_range=1.5",
            "agent.clip_range = 1.5 is not allowed (allowed: (0, 1), or inf for no clipping)",
        ),
        ("eval.episodes=0", "eval.episodes = 0 is not allowed (allowed: >= 1)"),
    ] {
        let e = err(BASE, &[set]);
        assert!(e.contains(want), "--set {set}: {e}");
    }
}

#[test]
fn unknown_algorithm_is_named() {
    let e = err(BASE, &["agent.algo=dqn"]);
    assert!(e.contains("unknown variant `dqn`, expected `a2c` or `ppo`"), "{e}");
}

#[test]
fn syntax_errors_carry_the_line() {
    let e = err("[env]\nid = \"Pendulum-v1\"\n[agent\nalgo = \"a2c\"\n", &[]);
    assert!(e.starts_with("test.toml:3:"), "{e}");
    let e = err("[env]\nn_envs = \"many\"\n", &[]);
    assert!(e.starts_with("test.toml:2: invalid type: string \"many\", expected usize"), "{e}");
}

#[test]
fn overrides_are_validated_like_the_file() {
    let c =
        Config::from_toml_str(BASE, "t", &["agent.lr=1e-3".into(), "train.seed=7".into()]).unwrap();
    let AgentConfig::Ppo(ppo) = &c.agent else { panic!() };
    assert_eq!((ppo.lr, c.train.seed), (1e-3, 7));
    assert!(matches!(
        Config::from_toml_str(BASE, "t", &["agent".into()]),
        Err(ConfigError::BadOverride { .. })
    ));
    assert!(err(BASE, &["agent.lrr=1"]).contains("unknown field `lrr`"));
    assert!(err(BASE, &["a.b.c=1"]).contains("expected section.key=value"));
}

#[test]
fn missing_file_is_named() {
    let e = Config::load(std::path::Path::new("/no/such/file.toml"), &[]).unwrap_err().to_string();
    assert!(e.starts_with("/no/such/file.toml: "), "{e}");
}

/// A Gaussian-only key set for an env of discrete actions is an error naming key, value and why.
#[test]
fn gaussian_keys_are_refused_for_discrete_actions() {
    let mut config = Config::default();
    config.env.id = "CartPole-v1".into();
    config.nn.squash_mean = true;
    let dir = std::env::temp_dir().join(format!("cinder-config-{}-squash", std::process::id()));
    let e = cinder::train::train(&config, &cinder::train::TrainOptions::new(&dir), &mut [])
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "config: nn.squash_mean = true is not allowed (allowed: false (a key of Box actions; \
         CartPole-v1's actions are Discrete(2)))"
    );
    assert!(!dir.exists(), "nothing is written");
    config.nn.squash_mean = false;
    config.nn.sde = true;
    let e = cinder::train::train(&config, &cinder::train::TrainOptions::new(&dir), &mut [])
        .unwrap_err();
    assert!(e.to_string().starts_with("config: nn.sde = true is not allowed"), "{e}");
    assert!(!dir.exists(), "nothing is written");
}

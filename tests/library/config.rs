//! Config parsing and validation: every shipped config loads and trains, and each kind of bad input is
//! an error that names the file, the key, the value and what is allowed.

use cinder::config::{AgentConfig, Config, ConfigError, EnvBackend};

/// The pinned Python venv's python, for the configs run by Gymnasium in Python
/// (`scripts/reference/venv.sh` makes it if needed).
fn venv_python() -> std::path::PathBuf {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let script = root.join("scripts/reference/venv.sh");
    let out = std::process::Command::new("bash").arg(script).output().unwrap();
    assert!(out.status.success(), "the venv: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap().trim().into()
}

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
        let bridged = config.env.backend == EnvBackend::Gymnasium;
        if bridged && cfg!(feature = "gymnasium") {
            config.env.python = Some(venv_python());
        }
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
        // An env of a feature this build lacks (MuJoCo's, without `mujoco`; Python's, without
        // `gymnasium`) must say so.
        if bridged && !cfg!(feature = "gymnasium") {
            let e = result.err().unwrap_or_else(|| panic!("{shown} trained without gymnasium"));
            assert!(e.to_string().contains("gymnasium"), "{shown}: {e}");
            continue;
        }
        if !bridged && !cinder::envs::env_ids().contains(&config.env.id.as_str()) {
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
        ("agent.anneal_lr_to=1.5", "agent.anneal_lr_to = 1.5 is not allowed (allowed: [0, 1])"),
        ("env.n_envs=0", "env.n_envs = 0 is not allowed (allowed: >= 1)"),
        ("nn.actor_hidden=[]", "nn.actor_hidden = [] is not allowed"),
        (
            "env.id=\"Foo-v0\"",
            "env.id = \"Foo-v0\" is not allowed (allowed: Pendulum-v1, CartPole-v1, Acrobot-v1, \
             MountainCar-v0, MountainCarContinuous-v0, Walker2d-v4, Hopper-v4, HalfCheetah-v4, \
             Swimmer-v4, InvertedPendulum-v4, InvertedDoublePendulum-v4, \
             Reacher-v4, Ant-v4, Humanoid-v4, HumanoidStandup-v4, Walker2d-v5, Hopper-v5, \
             HalfCheetah-v5, Swimmer-v5, InvertedPendulum-v5, InvertedDoublePendulum-v5, \
             Reacher-v5, Ant-v5, Humanoid-v5, HumanoidStandup-v5, Pusher-v5)",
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
        (
            "env.python=\"/usr/bin/python3\"",
            "env.python = \"/usr/bin/python3\" is not allowed (allowed: unset unless backend = \"gymnasium\")",
        ),
        ("env.python_timeout=0", "env.python_timeout = 0.0 is not allowed (allowed: > 0 seconds)"),
        ("env.backend=\"python\"", "unknown variant `python`, expected `cinder` or `gymnasium`"),
    ] {
        let e = err(BASE, &[set]);
        assert!(e.contains(want), "--set {set}: {e}");
    }
}

/// `[env.kwargs]`: an unknown argument, a bad value, or any argument for an env that takes
/// none is a one-line error naming the file, the env and the argument, before anything runs.
#[cfg(feature = "mujoco")]
#[test]
fn env_kwargs_errors_name_the_env_and_the_argument() {
    let config = |id: &str, kwargs: &str| {
        format!("[env]\nid = \"{id}\"\nn_envs = 1\n[env.kwargs]\n{kwargs}\n")
    };
    for (id, kwargs, want) in [
        (
            "Walker2d-v5",
            "foo = 1",
            "test.toml: env.kwargs of Walker2d-v5: unknown field `foo`, expected one of `xml_file`",
        ),
        (
            "Hopper-v5",
            "frame_skip = 0",
            "test.toml: env.kwargs of Hopper-v5: `frame_skip` = 0: must be >= 1",
        ),
        (
            "Hopper-v5",
            "healthy_z_range = [1.0, 0.5]",
            "`healthy_z_range` = (1.0, 0.5): must be (low, high) with low <= high",
        ),
        ("Walker2d-v5", "healthy_reward = \"a\"", "invalid type: string \"a\", expected f64"),
        (
            "Walker2d-v5",
            "xml_file = \"./no/such.xml\"",
            "`xml_file` = \"./no/such.xml\": ./no/such.xml is not a file",
        ),
        (
            "Reacher-v5",
            "reset_noise_scale = 0.1",
            "env.kwargs of Reacher-v5: unknown field `reset_noise_scale`, expected one of \
             `xml_file`, `frame_skip`, `default_camera_config`, `reward_dist_weight`, \
             `reward_control_weight`",
        ),
        (
            "Ant-v5",
            "main_body = \"nope\"",
            "env.kwargs of Ant-v5: `main_body` = \"nope\": the model has no such body (in ",
        ),
        (
            "Ant-v5",
            "main_body = 1.5",
            "expected a body's index (an integer >= 0) or its name (a string) in `main_body`",
        ),
        (
            "Humanoid-v5",
            "contact_cost_range = [1.0, 0.0]",
            "`contact_cost_range` = (1.0, 0.0): must be (low, high) with low <= high",
        ),
        (
            "Walker2d-v4",
            "frame_skip = 2",
            "env.kwargs of Walker2d-v4: unknown field `frame_skip`, expected one of \
             `forward_reward_weight`",
        ),
        (
            "InvertedPendulum-v4",
            "reset_noise_scale = 0.1",
            "env.kwargs of InvertedPendulum-v4: it takes no constructor arguments (got \
             `reset_noise_scale`)",
        ),
        (
            "Acrobot-v1",
            "g = 9.81",
            "env.kwargs of Acrobot-v1: it takes no constructor arguments (got `g`)",
        ),
        ("Pendulum-v1", "g = \"a\"", "env.kwargs of Pendulum-v1: invalid type: string \"a\""),
        ("Pendulum-v1", "g = nan", "env.kwargs of Pendulum-v1: `g` = NaN: must be finite"),
        (
            "CartPole-v1",
            "sutton_barto = true",
            "env.kwargs of CartPole-v1: unknown field `sutton_barto`, expected \
             `sutton_barto_reward`",
        ),
    ] {
        let e =
            Config::from_toml_str(&config(id, kwargs), "test.toml", &[]).unwrap_err().to_string();
        assert!(e.contains(want), "{id} {kwargs}: {e}");
        assert!(!e.contains('\n'), "one line: {e}");
    }
    let ok = config("Hopper-v5", "healthy_z_range = [0.5, inf]\nterminate_when_unhealthy = false");
    let parsed = Config::from_toml_str(&ok, "test.toml", &[]).unwrap();
    let copies = parsed.env.make_copies(1).unwrap();
    assert_eq!(copies[0].spec().obs_dim, 11);
    let humanoid = config(
        "Humanoid-v5",
        "include_cinert_in_observation = false\ninclude_cvel_in_observation = false\n\
         include_qfrc_actuator_in_observation = false\ninclude_cfrc_ext_in_observation = false",
    );
    let copies = Config::from_toml_str(&humanoid, "t.toml", &[]).unwrap().env.make_copies(1);
    assert_eq!(copies.unwrap()[0].spec().obs_dim, 22 + 23, "qpos[2..] and qvel only");
    // The resolved config (a run's config.toml) keeps the arguments, inf included.
    let again = Config::from_toml_str(&parsed.to_toml(), "config.toml", &[]).unwrap();
    assert_eq!(again.env.kwargs, parsed.env.kwargs);
}

/// A run's checkpoint rebuilds its env with the run's arguments: Walker2d-v5 observing its x
/// (18 values, not 17) trains, and its policy loads and acts on that env.
#[cfg(feature = "mujoco")]
#[test]
fn a_checkpoint_rebuilds_the_env_with_its_kwargs() {
    let text = "[env]\nid = \"Walker2d-v5\"\nn_envs = 1\n[env.kwargs]\n\
                exclude_current_positions_from_observation = false\n\
                [agent]\nalgo = \"ppo\"\nn_steps = 64\nminibatch_size = 32\n\
                [train]\ntotal_steps = 64\n[eval]\nevery = 0\nepisodes = 1\n";
    let config = Config::from_toml_str(text, "test.toml", &[]).unwrap();
    let dir = std::env::temp_dir().join(format!("cinder-kwargs-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    cinder::train::train(&config, &cinder::train::TrainOptions::new(&dir), &mut []).unwrap();
    let policy = cinder::policy::Policy::load(&dir.join("last")).unwrap();
    assert_eq!(policy.spec().obs_dim, 18);
    let mut env = config.env.make_copies(1).unwrap().remove(0);
    let obs = env.reset(Some(1)).unwrap();
    assert_eq!(obs.len(), 18);
    let _ = std::fs::remove_dir_all(&dir);
}

/// With `backend = "gymnasium"`, any id is taken (Gymnasium checks it when the workers make
/// the env) and a run's config.toml keeps the backend, the interpreter and the timeout.
#[test]
fn a_gymnasium_config_takes_any_id_and_round_trips() {
    let text = "[env]\nid = \"my_envs:Grid-v0\"\nbackend = \"gymnasium\"\n\
                python = \".venv/bin/python\"\npython_timeout = 5.0\n";
    let config = Config::from_toml_str(text, "test.toml", &[]).unwrap();
    assert_eq!(config.env.backend, EnvBackend::Gymnasium);
    let again = Config::from_toml_str(&config.to_toml(), "again.toml", &[]).unwrap();
    assert_eq!(again, config);
    let builtin = Config::from_toml_str(BASE, "test.toml", &[]).unwrap();
    assert_eq!((builtin.env.backend, builtin.env.python), (EnvBackend::Cinder, None));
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

//! Regret against a yardstick: the best return known for each episode of an evaluation set
//! (for Pendulum-v1, found by optimal control in `examples/pendulum_optimum.rs` and stored in
//! `data/pendulum_yardstick.json`, with the actions that score it). The regret of a policy on
//! an episode is that best return minus the policy's return; `cinder eval --yardstick FILE`
//! prints it per episode and grouped by the kind of start the yardstick labels each episode
//! with.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::eval::EvalResult;

/// Best known returns for some evaluation sets of one env.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Yardstick {
    /// Env id the returns are for.
    pub env: String,
    /// The command that made the file.
    pub command: String,
    /// How the file's `kind` labels are defined.
    pub kinds: String,
    /// The evaluation sets.
    pub sets: Vec<YardstickSet>,
}

/// The episodes of `cinder eval --seed SEED --episodes EPISODES`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct YardstickSet {
    /// What the set is, such as "run seed 3's evaluation episodes".
    pub label: String,
    /// The evaluation seed (`cinder eval --seed`).
    pub seed: u64,
    /// Number of episodes (`cinder eval --episodes`).
    pub episodes: usize,
    /// Mean of the episodes' best returns.
    pub optimum_mean: f64,
    /// One entry per episode, in env-copy order.
    pub per_episode: Vec<YardstickEpisode>,
}

/// One episode's start and best known return.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct YardstickEpisode {
    /// The observation the env resets to (checked against the env before use).
    pub start_obs: Vec<f64>,
    /// The start state as the env's own state variables (Pendulum: θ, θ̇).
    pub start_state: Vec<f64>,
    /// The best known return.
    pub optimum: f64,
    /// The kind of start (see [`Yardstick::kinds`]).
    pub kind: String,
    /// The actions that score `optimum` from `start_state`, one step after another (each
    /// step's action values in a row: Pendulum's torque), so that the figure can be checked
    /// by replaying them.
    pub actions: Vec<f64>,
}

/// A yardstick that cannot be used for an evaluation.
#[derive(Debug, Clone, PartialEq)]
pub enum YardstickError {
    /// The file could not be read or parsed.
    Read(String),
    /// The file is for another env.
    Env { file: String, eval: String },
    /// No set in the file is the evaluation's (seed, episode count).
    NoSet { eval_seed: u64, eval_episodes: usize, sets: Vec<(u64, usize)> },
    /// The env resets to another start than the file records.
    Start { episode: usize, file: Vec<f64>, env: Vec<f64> },
    /// The set is inconsistent (entry count) or the evaluation's result has another length.
    Length { expected: usize, found: usize },
}

impl std::fmt::Display for YardstickError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            YardstickError::Read(why) => write!(f, "yardstick: {why}"),
            YardstickError::Env { file, eval } => {
                write!(f, "the yardstick is for env {file}, the checkpoint's env is {eval}")
            }
            YardstickError::NoSet { eval_seed, eval_episodes, sets } => {
                let list: Vec<String> =
                    sets.iter().map(|(s, n)| format!("seed {s} with {n} episodes")).collect();
                write!(
                    f,
                    "the yardstick has no set for this evaluation (seed {eval_seed} with \
                     {eval_episodes} episodes); its sets: {}",
                    list.join(", ")
                )
            }
            YardstickError::Start { episode, file, env } => write!(
                f,
                "episode {episode}: the yardstick's start observation {file:?} is not the \
                 env's {env:?}"
            ),
            YardstickError::Length { expected, found } => {
                write!(f, "yardstick set of {expected} episodes, {found} returns")
            }
        }
    }
}

impl std::error::Error for YardstickError {}

impl Yardstick {
    /// Reads a yardstick JSON file.
    pub fn load(path: &Path) -> Result<Yardstick, YardstickError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| YardstickError::Read(format!("{}: {e}", path.display())))?;
        serde_json::from_str(&text)
            .map_err(|e| YardstickError::Read(format!("{}: {e}", path.display())))
    }

    /// The set of `cinder eval --seed seed --episodes episodes` on `env`.
    pub fn set_for(
        &self,
        env: &str,
        seed: u64,
        episodes: usize,
    ) -> Result<&YardstickSet, YardstickError> {
        if self.env != env {
            return Err(YardstickError::Env { file: self.env.clone(), eval: env.into() });
        }
        let set = self.sets.iter().find(|s| s.seed == seed && s.episodes == episodes).ok_or_else(
            || YardstickError::NoSet {
                eval_seed: seed,
                eval_episodes: episodes,
                sets: self.sets.iter().map(|s| (s.seed, s.episodes)).collect(),
            },
        )?;
        if set.per_episode.len() != set.episodes {
            let found = set.per_episode.len();
            return Err(YardstickError::Length { expected: set.episodes, found });
        }
        Ok(set)
    }
}

impl YardstickSet {
    /// Checks that the env copies reset to the recorded starts: `obs` is the concatenated
    /// reset observations of all copies.
    pub fn check_starts(&self, obs: &[f64]) -> Result<(), YardstickError> {
        let dim = self.per_episode.first().map_or(0, |e| e.start_obs.len());
        if obs.len() != dim * self.episodes {
            let found = obs.len().checked_div(dim).unwrap_or(0);
            return Err(YardstickError::Length { expected: self.episodes, found });
        }
        for (i, (ep, env)) in self.per_episode.iter().zip(obs.chunks(dim)).enumerate() {
            if ep.start_obs.iter().zip(env).any(|(a, b)| (a - b).abs() > 1e-9) {
                let (file, env) = (ep.start_obs.clone(), env.to_vec());
                return Err(YardstickError::Start { episode: i, file, env });
            }
        }
        Ok(())
    }

    /// The regret of each episode of `result` (played on this set) and its sums by kind.
    pub fn regret(&self, result: &EvalResult) -> Result<Regret, YardstickError> {
        if result.returns.len() != self.per_episode.len() {
            let (expected, found) = (self.per_episode.len(), result.returns.len());
            return Err(YardstickError::Length { expected, found });
        }
        let episodes: Vec<EpisodeRegret> = self
            .per_episode
            .iter()
            .zip(&result.returns)
            .enumerate()
            .map(|(index, (ep, &ret))| EpisodeRegret {
                index,
                start_state: ep.start_state.clone(),
                kind: ep.kind.clone(),
                policy_return: ret,
                optimum: ep.optimum,
                regret: ep.optimum - ret,
            })
            .collect();
        let mut kinds: BTreeMap<String, KindRegret> = BTreeMap::new();
        for e in &episodes {
            let k = kinds
                .entry(e.kind.clone())
                .or_insert_with(|| KindRegret { kind: e.kind.clone(), ..KindRegret::default() });
            k.count += 1;
            k.sum += e.regret;
            k.return_sum += e.policy_return;
            k.optimum_sum += e.optimum;
        }
        let by_kind = kinds.into_values().collect();
        Ok(Regret { seed: self.seed, episodes, by_kind })
    }
}

/// One episode's return next to its best known return.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EpisodeRegret {
    /// Episode (env copy) index.
    pub index: usize,
    /// Start state (Pendulum: θ, θ̇).
    pub start_state: Vec<f64>,
    /// Kind of start.
    pub kind: String,
    /// The policy's return.
    pub policy_return: f64,
    /// The best known return.
    pub optimum: f64,
    /// `optimum - policy_return`.
    pub regret: f64,
}

/// The regret summed over the episodes of one kind.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct KindRegret {
    /// Kind of start.
    pub kind: String,
    /// Episodes of this kind.
    pub count: usize,
    /// Sum of their regrets.
    pub sum: f64,
    /// Sum of the policy's returns on them.
    pub return_sum: f64,
    /// Sum of their best known returns.
    pub optimum_sum: f64,
}

impl KindRegret {
    /// Mean regret over the kind's episodes.
    pub fn mean(&self) -> f64 {
        self.sum / self.count as f64
    }
}

/// A policy's regret on an evaluation set.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Regret {
    /// Evaluation seed.
    pub seed: u64,
    /// Per episode.
    pub episodes: Vec<EpisodeRegret>,
    /// Per kind, sorted by kind label.
    pub by_kind: Vec<KindRegret>,
}

impl Regret {
    fn mean_of(&self, f: impl Fn(&EpisodeRegret) -> f64) -> f64 {
        self.episodes.iter().map(f).sum::<f64>() / self.episodes.len() as f64
    }

    /// Mean regret over all episodes.
    pub fn mean(&self) -> f64 {
        self.mean_of(|e| e.regret)
    }

    /// Mean return of the policy.
    pub fn return_mean(&self) -> f64 {
        self.mean_of(|e| e.policy_return)
    }

    /// Mean best known return.
    pub fn optimum_mean(&self) -> f64 {
        self.mean_of(|e| e.optimum)
    }

    /// Sum of the regrets.
    pub fn sum(&self) -> f64 {
        self.episodes.iter().map(|e| e.regret).sum()
    }

    /// The report `cinder eval --yardstick` prints: a table per episode, one per kind, and
    /// the totals.
    pub fn render(&self) -> String {
        let mut out = String::from("episode | start state | kind | return | optimum | regret\n");
        for e in &self.episodes {
            let state: Vec<String> = e.start_state.iter().map(|x| format!("{x:+.3}")).collect();
            let _ = writeln!(
                out,
                "{} | {} | {} | {:.2} | {:.2} | {:.2}",
                e.index,
                state.join(" "),
                e.kind,
                e.policy_return,
                e.optimum,
                e.regret
            );
        }
        out.push_str("\nkind | episodes | mean return | mean optimum | mean regret | regret sum\n");
        for k in &self.by_kind {
            let n = k.count as f64;
            let _ = writeln!(
                out,
                "{} | {} | {:.2} | {:.2} | {:.2} | {:.2}",
                k.kind,
                k.count,
                k.return_sum / n,
                k.optimum_sum / n,
                k.mean(),
                k.sum
            );
        }
        let _ = writeln!(
            out,
            "all | {} | {:.2} | {:.2} | {:.2} | {:.2}",
            self.episodes.len(),
            self.return_mean(),
            self.optimum_mean(),
            self.mean(),
            self.sum()
        );
        out
    }
}

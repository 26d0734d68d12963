//! Action spaces, as Gymnasium 1.1.1's `spaces.Box`, `spaces.Discrete` and
//! `spaces.MultiDiscrete` define them, and the [`Action`] an [`Env::step`](super::Env::step)
//! takes, whose kind matches its env's space.
//!
//! Observations are always a Box of `obs_dim` reals. A Discrete observation (FrozenLake's cell
//! index, say) would need a one-hot encoding in front of the networks, which cinder does not
//! have; wrap such an env to return the one-hot vector as its Box observation.

use std::fmt;

use serde::{Deserialize, Serialize};

use super::{EnvError, EnvSpec};

/// What an env's actions are.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ActionSpace {
    /// `Box(low, high)`: a vector of reals. Values outside the bounds are the env's to handle
    /// (Gymnasium's envs clip or clamp them, or, like MountainCarContinuous-v0, also cost them);
    /// cinder's [`VecEnv`](super::VecEnv) clips a policy's actions to the bounds first.
    Box {
        /// Lower bound per dimension.
        low: Vec<f64>,
        /// Upper bound per dimension.
        high: Vec<f64>,
    },
    /// `Discrete(n, start)`: one integer in `start..start + n`.
    Discrete {
        /// Number of actions.
        n: usize,
        /// The first action.
        start: i64,
    },
    /// `MultiDiscrete(nvec, start)`: integers `a_i` in `start_i..start_i + nvec_i`, one per
    /// component.
    MultiDiscrete {
        /// Number of actions of each component.
        nvec: Vec<usize>,
        /// The first action of each component.
        start: Vec<i64>,
    },
}

/// One action, of the kind of its env's [`ActionSpace`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Action<'a> {
    /// For a Box space: one real per dimension.
    Box(&'a [f64]),
    /// For a Discrete space: the action itself (`start` included, as Gymnasium passes it).
    Discrete(i64),
    /// For a MultiDiscrete space: one action per component (`start` included).
    MultiDiscrete(&'a [i64]),
}

impl ActionSpace {
    /// `Discrete(n)`, starting at 0.
    pub fn discrete(n: usize) -> Self {
        ActionSpace::Discrete { n, start: 0 }
    }

    /// `MultiDiscrete(nvec)`, every component starting at 0.
    pub fn multi_discrete(nvec: Vec<usize>) -> Self {
        let start = vec![0; nvec.len()];
        ActionSpace::MultiDiscrete { nvec, start }
    }

    /// `"Box"`, `"Discrete"` or `"MultiDiscrete"`.
    pub fn kind(&self) -> &'static str {
        match self {
            ActionSpace::Box { .. } => "Box",
            ActionSpace::Discrete { .. } => "Discrete",
            ActionSpace::MultiDiscrete { .. } => "MultiDiscrete",
        }
    }

    /// Values a policy emits per action: the Box's dimension, 1 for Discrete (the index), the
    /// number of components for MultiDiscrete.
    pub fn act_dim(&self) -> usize {
        match self {
            ActionSpace::Box { low, .. } => low.len(),
            ActionSpace::Discrete { .. } => 1,
            ActionSpace::MultiDiscrete { nvec, .. } => nvec.len(),
        }
    }

    /// The categorical components' sizes of a Discrete (`[n]`) or MultiDiscrete (`nvec`)
    /// space; `None` for a Box.
    pub fn nvec(&self) -> Option<Vec<usize>> {
        match self {
            ActionSpace::Box { .. } => None,
            ActionSpace::Discrete { n, .. } => Some(vec![*n]),
            ActionSpace::MultiDiscrete { nvec, .. } => Some(nvec.clone()),
        }
    }

    /// Entries of an action mask (one per action of each component, Σ nvec): `None` for a Box,
    /// which takes no mask.
    pub fn mask_len(&self) -> Option<usize> {
        self.nvec().map(|nvec| nvec.iter().sum())
    }

    /// Whether the space is discrete (Discrete or MultiDiscrete).
    pub fn is_discrete(&self) -> bool {
        self.nvec().is_some()
    }

    /// Checks one action mask against the space: a Box takes none; a discrete space one
    /// entry per action (Σ nvec), allowing at least one action of each component.
    pub fn check_mask(&self, mask: &[bool]) -> Result<(), String> {
        let space = self;
        let Some(nvec) = space.nvec() else {
            return Err(format!("the env returned an action mask, but {space} takes none"));
        };
        let len: usize = nvec.iter().sum();
        if mask.len() != len {
            return Err(format!("the action mask has {} entries, {space} needs {len}", mask.len()));
        }
        let mut offset = 0;
        for (component, n) in nvec.into_iter().enumerate() {
            if !mask[offset..offset + n].iter().any(|&allowed| allowed) {
                let which = if space.act_dim() > 1 {
                    format!(" of component {component}")
                } else {
                    String::new()
                };
                return Err(format!("the action mask allows no action{which}"));
            }
            offset += n;
        }
        Ok(())
    }

    /// What is wrong with the space, if anything: no dimension or component, an empty
    /// component, bounds of other lengths, non-finite or inverted bounds.
    pub(super) fn problem(&self) -> Option<String> {
        match self {
            ActionSpace::Box { low, high } => {
                if low.is_empty() {
                    return Some("the Box action space has no dimension".into());
                }
                if high.len() != low.len() {
                    let (l, h) = (low.len(), high.len());
                    return Some(format!("the Box action space has {l} low and {h} high bounds"));
                }
                for (name, bounds) in [("low", low), ("high", high)] {
                    if let Some(i) = bounds.iter().position(|b| !b.is_finite()) {
                        return Some(format!("action {name}[{i}] = {} is not finite", bounds[i]));
                    }
                }
                (0..low.len())
                    .find(|&i| low[i] > high[i])
                    .map(|i| format!("action low[{i}] = {} > high[{i}] = {}", low[i], high[i]))
            }
            ActionSpace::Discrete { n, start } => {
                let end = start.checked_add(*n as i64);
                match (n, end) {
                    (0, _) => Some("Discrete(0) has no action".into()),
                    (_, None) => Some(format!("{self} ends past i64::MAX")),
                    _ => None,
                }
            }
            ActionSpace::MultiDiscrete { nvec, start } => {
                if nvec.is_empty() {
                    return Some("the MultiDiscrete action space has no component".into());
                }
                if start.len() != nvec.len() {
                    let (n, s) = (nvec.len(), start.len());
                    return Some(format!("MultiDiscrete has {n} components and {s} starts"));
                }
                if let Some(i) = nvec.iter().position(|&n| n == 0) {
                    return Some(format!("component {i} of {self} has no action"));
                }
                let overflow =
                    nvec.iter().zip(start).position(|(&n, s)| s.checked_add(n as i64).is_none());
                overflow.map(|i| format!("component {i} of {self} ends past i64::MAX"))
            }
        }
    }
}

impl fmt::Display for ActionSpace {
    /// As Gymnasium prints spaces: `Box(-2.0, 2.0, (1,))`, `Discrete(2)`,
    /// `Discrete(3, start=-1)`, `MultiDiscrete([3 2])`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let join = |v: &[String]| v.join(" ");
        match self {
            ActionSpace::Box { low, high } => {
                let same = |b: &[f64]| b.iter().all(|&x| x == b[0]);
                if !low.is_empty() && same(low) && same(high) {
                    write!(f, "Box({:?}, {:?}, ({},))", low[0], high[0], low.len())
                } else {
                    write!(f, "Box({low:?}, {high:?}, ({},))", low.len())
                }
            }
            ActionSpace::Discrete { n, start: 0 } => write!(f, "Discrete({n})"),
            ActionSpace::Discrete { n, start } => write!(f, "Discrete({n}, start={start})"),
            ActionSpace::MultiDiscrete { nvec, start } => {
                let nvec: Vec<String> = nvec.iter().map(|n| n.to_string()).collect();
                write!(f, "MultiDiscrete([{}]", join(&nvec))?;
                if start.iter().any(|&s| s != 0) {
                    let start: Vec<String> = start.iter().map(|s| s.to_string()).collect();
                    write!(f, ", start=[{}]", join(&start))?;
                }
                write!(f, ")")
            }
        }
    }
}

impl Action<'_> {
    /// `"Box"`, `"Discrete"` or `"MultiDiscrete"`.
    pub fn kind(&self) -> &'static str {
        match self {
            Action::Box(_) => "Box",
            Action::Discrete(_) => "Discrete",
            Action::MultiDiscrete(_) => "MultiDiscrete",
        }
    }
}

impl Action<'_> {
    /// The action's values as reals (discrete actions as whole numbers), as scenes draw them.
    pub fn values(&self) -> Vec<f64> {
        match self {
            Action::Box(values) => values.to_vec(),
            Action::Discrete(a) => vec![*a as f64],
            Action::MultiDiscrete(values) => values.iter().map(|&a| a as f64).collect(),
        }
    }
}

impl fmt::Display for Action<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Action::Box(values) => write!(f, "{values:?}"),
            Action::Discrete(a) => write!(f, "{a}"),
            Action::MultiDiscrete(values) => write!(f, "{values:?}"),
        }
    }
}

/// Checking an action against the spec's space, as every env's `step` starts.
impl EnvSpec {
    /// The values of a Box action: `action` must be a Box action of the space's dimension,
    /// every value finite (out-of-bounds values are the env's to clip).
    pub fn box_action<'a>(&self, action: Action<'a>) -> Result<&'a [f64], EnvError> {
        let Action::Box(values) = action else { return Err(self.wrong_kind(action)) };
        let dim = self.act_dim();
        if values.len() != dim {
            return Err(self.bad_action(format!(
                "{} takes {dim} action values, got {} ({action})",
                self.action_space,
                values.len()
            )));
        }
        match values.iter().position(|v| !v.is_finite()) {
            Some(index) => {
                let env_id = self.id.clone();
                Err(EnvError::NonFiniteAction { env_id, index, value: values[index] })
            }
            None => Ok(values),
        }
    }

    /// The action of a Discrete space: an integer in `start..start + n`.
    pub fn discrete_action(&self, action: Action<'_>) -> Result<i64, EnvError> {
        let (Action::Discrete(a), ActionSpace::Discrete { n, start }) =
            (action, &self.action_space)
        else {
            return Err(self.wrong_kind(action));
        };
        if (*start..start + *n as i64).contains(&a) {
            Ok(a)
        } else {
            let space = &self.action_space;
            Err(self.bad_action(format!("{space} takes {start}..{}, got {a}", start + *n as i64)))
        }
    }

    /// The actions of a MultiDiscrete space: one per component, each in its range.
    pub fn multi_discrete_action<'a>(&self, action: Action<'a>) -> Result<&'a [i64], EnvError> {
        let (Action::MultiDiscrete(values), ActionSpace::MultiDiscrete { nvec, start }) =
            (action, &self.action_space)
        else {
            return Err(self.wrong_kind(action));
        };
        if values.len() != nvec.len() {
            let (k, got) = (nvec.len(), values.len());
            let space = &self.action_space;
            return Err(self.bad_action(format!("{space} takes {k} actions, got {got} ({action})")));
        }
        let outside =
            (0..nvec.len()).find(|&i| !(start[i]..start[i] + nvec[i] as i64).contains(&values[i]));
        match outside {
            Some(i) => Err(self.bad_action(format!(
                "component {i} of {} takes {}..{}, got {}",
                self.action_space,
                start[i],
                start[i] + nvec[i] as i64,
                values[i]
            ))),
            None => Ok(values),
        }
    }

    /// Checks an action of any kind against the space (what [`Env::step`](super::Env::step)
    /// implementations call when they read the action themselves).
    pub fn check_action(&self, action: Action<'_>) -> Result<(), EnvError> {
        match self.action_space {
            ActionSpace::Box { .. } => self.box_action(action).map(drop),
            ActionSpace::Discrete { .. } => self.discrete_action(action).map(drop),
            ActionSpace::MultiDiscrete { .. } => self.multi_discrete_action(action).map(drop),
        }
    }

    fn wrong_kind(&self, action: Action<'_>) -> EnvError {
        let (space, kind) = (&self.action_space, action.kind());
        self.bad_action(format!(
            "{space} takes a {} action, got a {kind} one ({action})",
            space.kind()
        ))
    }

    fn bad_action(&self, detail: String) -> EnvError {
        EnvError::BadAction { env_id: self.id.clone(), detail }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(action_space: ActionSpace) -> EnvSpec {
        EnvSpec { id: "Test-v0".into(), obs_dim: 1, action_space, max_episode_steps: 5 }
    }

    #[test]
    fn spaces_print_as_gymnasium_prints_them() {
        let cases = [
            (ActionSpace::Box { low: vec![-2.0], high: vec![2.0] }, "Box(-2.0, 2.0, (1,))"),
            (
                ActionSpace::Box { low: vec![-1.0, 0.0], high: vec![1.0; 2] },
                "Box([-1.0, 0.0], [1.0, 1.0], (2,))",
            ),
            (ActionSpace::discrete(2), "Discrete(2)"),
            (ActionSpace::Discrete { n: 3, start: -1 }, "Discrete(3, start=-1)"),
            (ActionSpace::multi_discrete(vec![3, 2]), "MultiDiscrete([3 2])"),
            (
                ActionSpace::MultiDiscrete { nvec: vec![3, 2], start: vec![0, 5] },
                "MultiDiscrete([3 2], start=[0 5])",
            ),
        ];
        for (space, text) in cases {
            assert_eq!(space.to_string(), text);
        }
    }

    #[test]
    fn sizes_of_each_kind() {
        let multi = ActionSpace::multi_discrete(vec![3, 2, 4]);
        assert_eq!(
            (multi.act_dim(), multi.mask_len(), multi.nvec()),
            (3, Some(9), Some(vec![3, 2, 4]))
        );
        let discrete = ActionSpace::discrete(5);
        assert_eq!((discrete.act_dim(), discrete.mask_len()), (1, Some(5)));
        let box_ = ActionSpace::Box { low: vec![0.0; 6], high: vec![1.0; 6] };
        assert_eq!((box_.act_dim(), box_.mask_len(), box_.is_discrete()), (6, None, false));
    }

    /// Wrong kind, wrong length and out-of-range actions are errors naming the env and value.
    #[test]
    fn actions_of_the_wrong_kind_length_or_range_are_refused() {
        let discrete = spec(ActionSpace::Discrete { n: 3, start: -1 });
        assert_eq!(discrete.discrete_action(Action::Discrete(1)), Ok(1));
        let cases = [
            (
                discrete.discrete_action(Action::Discrete(2)),
                "Discrete(3, start=-1) takes -1..2, got 2",
            ),
            (
                discrete.discrete_action(Action::Box(&[1.0])),
                "Discrete(3, start=-1) takes a Discrete action, got a Box one ([1.0])",
            ),
        ];
        let boxed = spec(ActionSpace::Box { low: vec![-1.0; 2], high: vec![1.0; 2] });
        let multi = spec(ActionSpace::multi_discrete(vec![3, 2]));
        let more = [
            (
                boxed.box_action(Action::Box(&[0.0])).map(drop),
                "Box(-1.0, 1.0, (2,)) takes 2 action values, got 1 ([0.0])",
            ),
            (
                boxed.box_action(Action::Box(&[0.0, f64::NAN])).map(drop),
                "action[1] = NaN is not finite",
            ),
            (
                boxed.box_action(Action::Discrete(0)).map(drop),
                "Box(-1.0, 1.0, (2,)) takes a Box action, got a Discrete one (0)",
            ),
            (
                multi.multi_discrete_action(Action::MultiDiscrete(&[2, 2])).map(drop),
                "component 1 of MultiDiscrete([3 2]) takes 0..2, got 2",
            ),
            (
                multi.multi_discrete_action(Action::MultiDiscrete(&[2])).map(drop),
                "MultiDiscrete([3 2]) takes 2 actions, got 1 ([2])",
            ),
        ];
        let all = cases.into_iter().map(|(r, m)| (r.map(drop), m)).chain(more);
        for (result, message) in all {
            assert_eq!(result.unwrap_err().to_string(), format!("Test-v0: bad action: {message}"));
        }
        assert_eq!(
            boxed.box_action(Action::Box(&[5.0, -5.0])),
            Ok(&[5.0, -5.0][..]),
            "the env clips"
        );
        assert_eq!(multi.check_action(Action::MultiDiscrete(&[2, 1])), Ok(()));
    }

    #[test]
    fn masks_must_fit_the_space_and_allow_something_per_component() {
        let multi = ActionSpace::multi_discrete(vec![2, 2]);
        assert_eq!(multi.check_mask(&[true, false, false, true]), Ok(()));
        assert_eq!(
            multi.check_mask(&[true, false, false, false]).unwrap_err(),
            "the action mask allows no action of component 1"
        );
        assert_eq!(
            ActionSpace::discrete(2).check_mask(&[false, false]).unwrap_err(),
            "the action mask allows no action"
        );
        assert_eq!(
            multi.check_mask(&[true]).unwrap_err(),
            "the action mask has 1 entries, MultiDiscrete([2 2]) needs 4"
        );
        let box_ = ActionSpace::Box { low: vec![0.0], high: vec![1.0] };
        assert!(box_.check_mask(&[true]).unwrap_err().contains("takes none"));
    }

    #[test]
    fn bad_spaces_are_named() {
        let cases = [
            (ActionSpace::discrete(0), "Discrete(0) has no action"),
            (
                ActionSpace::multi_discrete(vec![]),
                "the MultiDiscrete action space has no component",
            ),
            (
                ActionSpace::multi_discrete(vec![2, 0]),
                "component 1 of MultiDiscrete([2 0]) has no action",
            ),
            (
                ActionSpace::Box { low: vec![], high: vec![] },
                "the Box action space has no dimension",
            ),
            (
                ActionSpace::Box { low: vec![1.0], high: vec![0.0] },
                "action low[0] = 1 > high[0] = 0",
            ),
            (
                ActionSpace::Box { low: vec![0.0], high: vec![f64::INFINITY] },
                "action high[0] = inf is not finite",
            ),
        ];
        for (space, message) in cases {
            assert_eq!(space.problem().as_deref(), Some(message));
        }
    }
}

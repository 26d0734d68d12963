//! The search space: `KEY=DIST` arguments (`uniform:a:b`, `loguniform:a:b`, `int:a:b`,
//! `choice:v1,v2,...`) parsed into distributions over config keys, each value kept both as the
//! number the sampler works on (the log for `loguniform`, the index for `choice`) and as the
//! TOML text that overrides the config key.

use serde::{Deserialize, Serialize};

use crate::config::Config;

/// One searched config key and the distribution of its values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Param {
    /// `section.key`, as for `--set`.
    pub key: String,
    /// Its values.
    pub dist: Dist,
}

/// A distribution of values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Dist {
    /// Uniform on `[low, high]`.
    Uniform {
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
    /// Uniform in the logarithm on `[low, high]`, `0 < low < high`.
    LogUniform {
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
    /// An integer in `[low, high]`.
    Int {
        /// Lower bound.
        low: i64,
        /// Upper bound.
        high: i64,
    },
    /// One of the values (TOML text each, e.g. `[64, 64]`).
    Choice {
        /// The values, as given.
        values: Vec<String>,
    },
}

impl Dist {
    /// The sampler's bounds of the internal value: the log for `loguniform`, integers widened
    /// by half a step so that each gets equal mass, `[0, n)` for `n` choices.
    pub fn internal_bounds(&self) -> (f64, f64) {
        match self {
            Dist::Uniform { low, high } => (*low, *high),
            Dist::LogUniform { low, high } => (low.ln(), high.ln()),
            Dist::Int { low, high } => (*low as f64 - 0.5, *high as f64 + 0.5),
            Dist::Choice { values } => (0.0, values.len() as f64),
        }
    }

    /// Whether the sampler treats values as categories.
    pub fn is_categorical(&self) -> bool {
        matches!(self, Dist::Choice { .. })
    }

    /// An internal value snapped onto the distribution's values (integers rounded, indices
    /// floored, all clamped into range).
    pub fn snap(&self, x: f64) -> f64 {
        match self {
            Dist::Uniform { low, high } => x.clamp(*low, *high),
            Dist::LogUniform { low, high } => x.clamp(low.ln(), high.ln()),
            Dist::Int { low, high } => x.round().clamp(*low as f64, *high as f64),
            Dist::Choice { values } => x.floor().clamp(0.0, (values.len() - 1) as f64),
        }
    }

    /// The config value (TOML text) of an internal value.
    pub fn toml_value(&self, x: f64) -> String {
        match self {
            // Debug keeps a decimal point or an exponent, so TOML reads a float back.
            Dist::Uniform { .. } => format!("{:?}", self.snap(x)),
            Dist::LogUniform { low, high } => {
                format!("{:?}", self.snap(x).exp().clamp(*low, *high))
            }
            Dist::Int { .. } => format!("{}", self.snap(x) as i64),
            Dist::Choice { values } => values[self.snap(x) as usize].clone(),
        }
    }

    /// The distribution as written on the command line.
    pub fn to_arg(&self) -> String {
        match self {
            Dist::Uniform { low, high } => format!("uniform:{low}:{high}"),
            Dist::LogUniform { low, high } => format!("loguniform:{low}:{high}"),
            Dist::Int { low, high } => format!("int:{low}:{high}"),
            Dist::Choice { values } => format!("choice:{}", values.join(",")),
        }
    }

    /// The values at the edges of the range (every value of a choice), whose configs are
    /// loaded before a study starts.
    fn extremes(&self) -> Vec<String> {
        match self {
            Dist::Choice { values } => values.clone(),
            Dist::Uniform { low, high } | Dist::LogUniform { low, high } => {
                vec![format!("{low:?}"), format!("{high:?}")]
            }
            Dist::Int { low, high } => vec![low.to_string(), high.to_string()],
        }
    }
}

impl Param {
    /// Parses `KEY=DIST`; the error is one line naming the argument.
    pub fn parse(arg: &str) -> Result<Param, String> {
        let usage = "expected KEY=uniform:A:B, loguniform:A:B, int:A:B or choice:V1,V2,...";
        let (key, dist) = arg.split_once('=').ok_or_else(|| format!("--space {arg:?}: {usage}"))?;
        let key = key.trim().to_string();
        let (section, field) = key.split_once('.').unwrap_or(("", ""));
        if section.is_empty() || field.is_empty() || field.contains('.') {
            return Err(format!("--space {arg:?}: the key must be section.key, e.g. agent.lr"));
        }
        let special = [("train.seed", "--seeds"), ("train.total_steps", "--total-steps")];
        if let Some((_, flag)) = special.iter().find(|(k, _)| *k == key) {
            return Err(format!("--space {key}: give it with {flag}, not as a search space"));
        }
        let (kind, rest) =
            dist.split_once(':').ok_or_else(|| format!("--space {arg:?}: {usage}"))?;
        let dist = parse_dist(kind.trim(), rest).map_err(|why| format!("--space {arg}: {why}"))?;
        Ok(Param { key, dist })
    }

    /// The `--space` argument this parameter was parsed from.
    pub fn to_arg(&self) -> String {
        format!("{}={}", self.key, self.dist.to_arg())
    }

    /// The `--set` override giving the key the internal value `x`.
    pub fn override_for(&self, x: f64) -> String {
        format!("{}={}", self.key, self.dist.toml_value(x))
    }
}

/// The distribution `kind:rest`, or why not.
fn parse_dist(kind: &str, rest: &str) -> Result<Dist, String> {
    let bounds = rest.split_once(':').ok_or_else(|| format!("{kind} takes two bounds, {kind}:A:B"));
    let float = |s: &str| -> Result<f64, String> {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("{s:?} is not a finite number"))
    };
    match kind {
        "uniform" | "loguniform" => {
            let (a, b) = bounds?;
            let (low, high) = (float(a)?, float(b)?);
            if low >= high {
                return Err(format!("the range {low}..{high} is empty (A must be below B)"));
            }
            if kind == "uniform" {
                return Ok(Dist::Uniform { low, high });
            }
            if low <= 0.0 {
                return Err(format!("loguniform needs 0 < A, got A = {low}"));
            }
            Ok(Dist::LogUniform { low, high })
        }
        "int" => {
            let (a, b) = bounds?;
            let int = |s: &str| s.trim().parse::<i64>().map_err(|_| format!("{s:?} is no integer"));
            let (low, high) = (int(a)?, int(b)?);
            if low > high {
                return Err(format!("the range {low}..{high} is empty (A must not be above B)"));
            }
            Ok(Dist::Int { low, high })
        }
        "choice" => parse_choice(rest),
        other => Err(format!(
            "unknown distribution {other:?} (allowed: uniform, loguniform, int, choice)"
        )),
    }
}

/// `choice:V1,V2,...`: commas inside brackets or quotes belong to the value.
fn parse_choice(rest: &str) -> Result<Dist, String> {
    if rest.trim().is_empty() {
        return Err("choice has no values (choice:V1,V2,...)".into());
    }
    let values = crate::config::split_values(rest);
    if values.iter().any(String::is_empty) {
        return Err("an empty value in the choice list".into());
    }
    if let Some((_, dup)) = values.iter().enumerate().find(|(i, v)| values[..*i].contains(v)) {
        return Err(format!("value {dup} is given twice"));
    }
    Ok(Dist::Choice { values })
}

/// Parses every `--space` argument, refusing a key given twice or also given by `--set`.
pub fn parse_space(args: &[String], set: &[String]) -> Result<Vec<Param>, String> {
    let mut space: Vec<Param> = Vec::new();
    for arg in args {
        let param = Param::parse(arg)?;
        if space.iter().any(|p| p.key == param.key) {
            return Err(format!("--space {}: the key is given twice", param.key));
        }
        let fixed = |s: &String| s.split_once('=').is_some_and(|(k, _)| k.trim() == param.key);
        if set.iter().any(fixed) {
            return Err(format!("--space {}: the key is also fixed by --set", param.key));
        }
        space.push(param);
    }
    if space.is_empty() {
        return Err("give at least one --space KEY=DIST".into());
    }
    Ok(space)
}

/// Loads the base config (`text`, named `source`, with `set`) with each parameter at each edge
/// of its range (every value of a choice), so that a key or value the config refuses is an
/// error before the study starts.
pub fn validate_space(
    text: &str,
    source: &str,
    set: &[String],
    space: &[Param],
) -> Result<(), String> {
    for param in space {
        for value in param.dist.extremes() {
            let mut overrides = set.to_vec();
            overrides.push(format!("{}={value}", param.key));
            Config::from_toml_str(text, source, &overrides)
                .map_err(|e| format!("--space {}: at {value}: {e}", param.to_arg()))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distributions_parse() {
        let p = Param::parse("agent.lr=loguniform:1e-5:1e-2").unwrap();
        assert_eq!(p.dist, Dist::LogUniform { low: 1e-5, high: 1e-2 });
        let low: f64 = p.dist.toml_value(p.dist.internal_bounds().0).parse().unwrap();
        assert!((low - 1e-5).abs() < 1e-18, "{low}");
        assert_eq!(p.dist.extremes(), ["1e-5", "0.01"]);
        let p = Param::parse("nn.actor_hidden=choice:[64,64],[256,256]").unwrap();
        assert_eq!(p.dist, Dist::Choice { values: vec!["[64,64]".into(), "[256,256]".into()] });
        assert_eq!(p.override_for(1.7), "nn.actor_hidden=[256,256]");
        let p = Param::parse("agent.n_epochs=int:3:10").unwrap();
        assert_eq!(p.override_for(9.6), "agent.n_epochs=10");
        assert_eq!(p.dist.internal_bounds(), (2.5, 10.5));
        let p = Param::parse("agent.gamma=uniform:0.9:1").unwrap();
        assert_eq!(p.override_for(1.0), "agent.gamma=1.0");
        assert_eq!(p.to_arg(), "agent.gamma=uniform:0.9:1");
    }

    #[test]
    fn bad_spaces_are_one_line_errors() {
        let err = |arg: &str| Param::parse(arg).unwrap_err();
        assert!(err("agent.lr").contains("expected KEY=uniform"));
        assert!(err("lr=uniform:0:1").contains("section.key"));
        assert!(err("agent.lr=normal:0:1").contains("unknown distribution \"normal\""));
        assert!(err("agent.lr=uniform:1:0").contains("is empty"));
        assert!(err("agent.lr=uniform:1:1").contains("is empty"));
        assert!(err("agent.lr=loguniform:0:1").contains("0 < A"));
        assert!(err("agent.n_epochs=int:5:2").contains("is empty"));
        assert!(err("agent.n_epochs=int:a:2").contains("no integer"));
        assert!(err("agent.lr=uniform:1").contains("two bounds"));
        assert!(err("agent.lr=choice:").contains("no values"));
        assert!(err("agent.lr=choice:1,1").contains("given twice"));
        assert!(err("train.seed=int:0:3").contains("--seeds"));
        let twice = ["agent.lr=uniform:0:1".to_string(), "agent.lr=uniform:0:2".to_string()];
        assert!(parse_space(&twice, &[]).unwrap_err().contains("given twice"));
        let set = ["agent.lr=0.1".to_string()];
        assert!(parse_space(&twice[..1], &set).unwrap_err().contains("fixed by --set"));
        assert!(parse_space(&[], &[]).unwrap_err().contains("at least one"));
    }

    #[test]
    fn values_the_config_refuses_are_caught_before_a_study() {
        let base = "[env]\nid = \"Pendulum-v1\"\n[agent]\nalgo = \"ppo\"\n";
        let ok = [Param::parse("agent.gamma=uniform:0.9:0.999").unwrap()];
        validate_space(base, "base.toml", &[], &ok).unwrap();
        let bad_key = [Param::parse("agent.no_such_key=uniform:0:1").unwrap()];
        let e = validate_space(base, "base.toml", &[], &bad_key).unwrap_err();
        assert!(e.contains("no_such_key"), "{e}");
        let bad_value = [Param::parse("agent.gamma=uniform:0.5:2").unwrap()];
        let e = validate_space(base, "base.toml", &[], &bad_value).unwrap_err();
        assert!(e.contains("gamma") && e.contains("at 2.0"), "{e}");
    }
}

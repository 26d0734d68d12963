//! What a sweep is: a base config, grids of `--set` values and a list of seeds, expanded into
//! one ordered list of runs. The order is defined here and nowhere else, so that the local pool
//! and Slurm's `--task i` can never disagree on which run is number i.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use cinder::config::Config;

/// One `--grid KEY=V1,V2,...`: a config key and the values it takes.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Grid {
    /// `section.key`, as for `--set`.
    pub key: String,
    /// The values, each as given (TOML syntax, or a bare string).
    pub values: Vec<String>,
}

impl Grid {
    /// Parses `KEY=V1,V2,...`; commas inside `[...]` or quotes belong to the value, so
    /// `nn.actor_hidden=[64,64],[32]` has two values.
    pub fn parse(arg: &str) -> Result<Grid, String> {
        let (key, list) =
            arg.split_once('=').ok_or_else(|| format!("--grid {arg:?}: expected KEY=V1,V2,..."))?;
        let key = key.trim().to_string();
        let (section, field) = key.split_once('.').unwrap_or(("", ""));
        if section.is_empty() || field.is_empty() || field.contains('.') {
            return Err(format!("--grid {arg:?}: the key must be section.key, e.g. agent.lr"));
        }
        let special = [("train.seed", "--seeds"), ("train.total_steps", "--total-steps")];
        if let Some((_, flag)) = special.iter().find(|(k, _)| *k == key) {
            return Err(format!("--grid {key}: give it with {flag}, not as a grid"));
        }
        let values = cinder::config::split_values(list);
        if list.trim().is_empty() {
            return Err(format!("--grid {key}: no values (expected {key}=V1,V2,...)"));
        }
        if values.iter().any(String::is_empty) {
            return Err(format!("--grid {key}={list}: an empty value in the list"));
        }
        if let Some(dup) = values.iter().enumerate().find(|(i, v)| values[..*i].contains(v)) {
            return Err(format!("--grid {key}: value {} is given twice", dup.1));
        }
        Ok(Grid { key, values })
    }

    /// The grid as it is written on the command line.
    pub fn to_arg(&self) -> String {
        format!("{}={}", self.key, self.values.join(","))
    }
}

/// Parses `--seeds`: a comma list of seeds and inclusive ranges, e.g. `0-4` or `0,3,7` or
/// `0-2,9`, without repeats.
pub fn parse_seeds(arg: &str) -> Result<Vec<u64>, String> {
    let bad = |why: &str| format!("--seeds {arg}: {why} (expected e.g. 0-4 or 0,3,7)");
    let number = |s: &str| s.trim().parse::<u64>().map_err(|_| bad(&format!("{s:?} is no seed")));
    let mut seeds = Vec::new();
    for piece in arg.split(',') {
        match piece.split_once('-') {
            Some((a, b)) => {
                let (a, b) = (number(a)?, number(b)?);
                if b < a {
                    return Err(bad(&format!("the range {a}-{b} ends before it starts")));
                }
                seeds.extend(a..=b);
            }
            None => seeds.push(number(piece)?),
        }
    }
    if let Some(dup) = seeds.iter().enumerate().find(|(i, s)| seeds[..*i].contains(s)) {
        return Err(bad(&format!("seed {} is given twice", dup.1)));
    }
    Ok(seeds)
}

/// The seeds as `0-4` or `0,3,7`, the way `--seeds` takes them.
pub fn seeds_arg(seeds: &[u64]) -> String {
    let contiguous = seeds.windows(2).all(|w| w[1] == w[0] + 1);
    match seeds {
        [first, .., last] if contiguous => format!("{first}-{last}"),
        _ => seeds.iter().map(u64::to_string).collect::<Vec<_>>().join(","),
    }
}

/// One run of a sweep.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunSpec {
    /// The grid point's folder name (`base` without grids).
    pub point: String,
    /// The grid point as `--set` overrides, `key=value`.
    pub overrides: Vec<String>,
    /// The seed.
    pub seed: u64,
}

impl RunSpec {
    /// The run directory under the sweep folder `out`: `out/<point>/s<seed>`.
    pub fn dir(&self, out: &Path) -> PathBuf {
        out.join(&self.point).join(format!("s{}", self.seed))
    }

    /// `<point>/s<seed>`, as shown to the user.
    pub fn name(&self) -> String {
        format!("{}/s{}", self.point, self.seed)
    }
}

/// A whole sweep, as recorded in `sweep.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// The cinder version that made the sweep (recorded, not compared).
    pub cinder_version: String,
    /// The base config file (absolute) the sweep was made from. Runs start from `base` (in the
    /// sweep folder as `base.toml`), not from this file, which may change after.
    pub base_config: PathBuf,
    /// `--set` overrides of the base config, for every run (applied in `base`).
    #[serde(default)]
    pub set: Vec<String>,
    /// Env steps of every run.
    pub total_steps: u64,
    /// The seeds, in run order.
    pub seeds: Vec<u64>,
    /// The grids, outermost first.
    #[serde(default)]
    pub grid: Vec<Grid>,
    /// The base config as resolved when the sweep was made (defaults filled in).
    pub base: Config,
}

/// Longest folder name most file systems take.
const MAX_NAME: usize = 255;

impl SweepSpec {
    /// Every run, in the one order that `--task i` and the local pool share: grid points with
    /// the first grid outermost, then seeds.
    pub fn runs(&self) -> Vec<RunSpec> {
        let mut points: Vec<Vec<String>> = vec![Vec::new()];
        for grid in &self.grid {
            points = points
                .iter()
                .flat_map(|p| {
                    grid.values.iter().map(move |v| [&p[..], std::slice::from_ref(v)].concat())
                })
                .collect();
        }
        points
            .iter()
            .flat_map(|values| {
                let overrides: Vec<String> =
                    self.grid.iter().zip(values).map(|(g, v)| format!("{}={v}", g.key)).collect();
                let point = point_name(&overrides);
                self.seeds.iter().map(move |&seed| RunSpec {
                    point: point.clone(),
                    overrides: overrides.clone(),
                    seed,
                })
            })
            .collect()
    }

    /// The `--set` overrides that make `run` from `base`: its grid point, seed and step budget.
    pub fn overrides(&self, run: &RunSpec) -> Vec<String> {
        let mut all = run.overrides.clone();
        all.push(format!("train.seed={}", run.seed));
        all.push(format!("train.total_steps={}", self.total_steps));
        all
    }

    /// Loads every grid point's config, so that a bad value stops the sweep before any run
    /// starts; checks that the points' folder names are distinct. Returns the largest
    /// `env.threads` of any point.
    pub fn validate(&self) -> Result<usize, String> {
        let mut names: BTreeMap<String, String> = BTreeMap::new();
        let mut threads = 1;
        let (base, source) = (self.base.to_toml(), self.base_config.display().to_string());
        for run in self.runs().iter().filter(|r| r.seed == self.seeds[0]) {
            let config =
                Config::from_toml_str(&base, &source, &self.overrides(run)).map_err(|e| {
                    let point = if run.overrides.is_empty() { "base" } else { &run.point };
                    format!("grid point {point}: {e}")
                })?;
            threads = threads.max(config.env.resolved_threads());
            let given = run.overrides.join(" ");
            if let Some(other) = names.insert(run.point.clone(), given.clone()) {
                return Err(format!(
                    "grid points {other} and {given} get the same folder name {}",
                    run.point
                ));
            }
            if run.point.len() > MAX_NAME {
                return Err(format!(
                    "grid point {given}: its folder name is over {MAX_NAME} bytes"
                ));
            }
        }
        Ok(threads)
    }

    /// The first difference between this sweep and `recorded` (the one in `sweep.toml`), as
    /// `what: recorded X, given Y`.
    pub fn difference(&self, recorded: &SweepSpec) -> Option<String> {
        if self.base != recorded.base {
            let (a, b) = (flatten(&recorded.base), flatten(&self.base));
            // Every field serialises, so two configs that differ differ at some key.
            let key = a.keys().chain(b.keys()).find(|k| a.get(*k) != b.get(*k));
            let key = key.map_or("a value", String::as_str);
            let show = |m: &BTreeMap<String, String>| m.get(key).cloned().unwrap_or("unset".into());
            return Some(format!(
                "base config {}: {key} was {} when the sweep was made, now {}",
                self.base_config.display(),
                show(&a),
                show(&b)
            ));
        }
        let grids = |s: &SweepSpec| {
            let args: Vec<String> = s.grid.iter().map(Grid::to_arg).collect();
            if args.is_empty() { "none".to_string() } else { args.join(" ") }
        };
        let fields = [
            ("--set", recorded.set.join(" "), self.set.join(" ")),
            ("grids", grids(recorded), grids(self)),
            ("seeds", seeds_arg(&recorded.seeds), seeds_arg(&self.seeds)),
            ("total steps", recorded.total_steps.to_string(), self.total_steps.to_string()),
        ];
        fields
            .into_iter()
            .find(|(_, a, b)| a != b)
            .map(|(what, a, b)| format!("{what}: the sweep has {a}, this command gives {b}"))
    }
}

/// A folder name for a grid point: `key=value` pairs joined by `+`, with brackets, quotes and
/// spaces dropped, commas as `-` and other unsafe characters as `_`; `base` without grids.
pub fn point_name(overrides: &[String]) -> String {
    if overrides.is_empty() {
        return "base".into();
    }
    let safe = |c: char| c.is_ascii_alphanumeric() || "._=-".contains(c);
    let clean = |s: &String| -> String {
        s.chars()
            .filter(|c| !"[]{}\"' ".contains(*c))
            .map(|c| {
                if c == ',' {
                    '-'
                } else if safe(c) {
                    c
                } else {
                    '_'
                }
            })
            .collect()
    };
    overrides.iter().map(clean).collect::<Vec<_>>().join("+")
}

/// A config as `section.key → value` (TOML syntax), to name the key where two differ.
pub fn flatten(config: &Config) -> BTreeMap<String, String> {
    match toml::Value::try_from(config) {
        Ok(toml::Value::Table(root)) => flatten_table(root),
        _ => BTreeMap::new(),
    }
}

/// A parsed config file as `section.key → value` (TOML syntax).
fn flatten_table(root: toml::Table) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    for (section, value) in root {
        match value {
            toml::Value::Table(table) => {
                for (key, v) in table {
                    out.insert(format!("{section}.{key}"), bare(v));
                }
            }
            other => {
                out.insert(section, bare(other));
            }
        }
    }
    out
}

/// A value as TOML, but a string without its quotes.
fn bare(value: toml::Value) -> String {
    match value {
        toml::Value::String(s) => s,
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids_split_at_top_level_commas_only() {
        let g = Grid::parse("nn.actor_hidden=[64, 64],[32], \"a,b\"").unwrap();
        assert_eq!(g.key, "nn.actor_hidden");
        assert_eq!(g.values, ["[64, 64]", "[32]", "\"a,b\""]);
        assert_eq!(Grid::parse("agent.lr=1e-3,3e-4").unwrap().to_arg(), "agent.lr=1e-3,3e-4");
    }

    #[test]
    fn bad_grids_are_named() {
        let err = |arg: &str| Grid::parse(arg).unwrap_err();
        assert!(err("agent.lr").contains("expected KEY=V1,V2"), "{}", err("agent.lr"));
        assert!(err("lr=1,2").contains("section.key"));
        assert!(err("agent.lr=").contains("no values"));
        assert!(err("agent.lr=1,,2").contains("an empty value"));
        assert!(err("agent.lr=1,1").contains("value 1 is given twice"));
        assert!(err("train.seed=1,2").contains("--seeds"));
    }

    #[test]
    fn seeds_take_ranges_and_lists() {
        assert_eq!(parse_seeds("0-4").unwrap(), [0, 1, 2, 3, 4]);
        assert_eq!(parse_seeds("0,3,7").unwrap(), [0, 3, 7]);
        assert_eq!(parse_seeds("0-1,9").unwrap(), [0, 1, 9]);
        assert!(parse_seeds("5-2").unwrap_err().contains("ends before it starts"));
        assert!(parse_seeds("1,1").unwrap_err().contains("given twice"));
        assert!(parse_seeds("x").unwrap_err().contains("\"x\" is no seed"));
        assert_eq!(seeds_arg(&[0, 1, 2]), "0-2");
        assert_eq!(seeds_arg(&[0, 3]), "0,3");
        assert_eq!(seeds_arg(&[5]), "5");
    }

    #[test]
    fn point_names_are_readable_and_file_system_safe() {
        assert_eq!(point_name(&[]), "base");
        let o = ["agent.clip_range=0.1".to_string(), "agent.ent_coef=0.01".to_string()];
        assert_eq!(point_name(&o), "agent.clip_range=0.1+agent.ent_coef=0.01");
        assert_eq!(point_name(&["nn.actor_hidden=[64, 64]".into()]), "nn.actor_hidden=64-64");
        assert_eq!(point_name(&["env.id=\"a/b\"".into()]), "env.id=a_b");
    }

    #[test]
    fn runs_are_the_cartesian_product_seeds_innermost() {
        let spec = SweepSpec {
            cinder_version: String::new(),
            base_config: PathBuf::from("x.toml"),
            set: Vec::new(),
            total_steps: 10,
            seeds: vec![0, 1],
            grid: vec![
                Grid::parse("agent.lr=1,2").unwrap(),
                Grid::parse("agent.gamma=0.9,0.99,0.999").unwrap(),
            ],
            base: Config::default(),
        };
        let runs = spec.runs();
        assert_eq!(runs.len(), 12);
        assert_eq!(runs[0].name(), "agent.lr=1+agent.gamma=0.9/s0");
        assert_eq!(runs[1].name(), "agent.lr=1+agent.gamma=0.9/s1");
        assert_eq!(runs[2].name(), "agent.lr=1+agent.gamma=0.99/s0");
        assert_eq!(runs[11].name(), "agent.lr=2+agent.gamma=0.999/s1");
        assert_eq!(
            spec.overrides(&runs[3]),
            ["agent.lr=1", "agent.gamma=0.99", "train.seed=1", "train.total_steps=10"]
        );
    }

    #[test]
    fn differences_name_what_changed() {
        let a = SweepSpec {
            cinder_version: String::new(),
            base_config: PathBuf::from("x.toml"),
            set: Vec::new(),
            total_steps: 10,
            seeds: vec![0, 1],
            grid: vec![Grid::parse("agent.lr=1,2").unwrap()],
            base: Config::default(),
        };
        // The same sweep as its sweep.toml reads back, from another cinder version: the same.
        let recorded: SweepSpec = toml::from_str(&toml::to_string(&a).unwrap()).unwrap();
        let mut again = a.clone();
        again.cinder_version = "0.0.0".into();
        assert_eq!(again.difference(&recorded), None);
        let mut b = a.clone();
        b.seeds = vec![0, 1, 2];
        assert_eq!(b.difference(&a).unwrap(), "seeds: the sweep has 0-1, this command gives 0-2");
        let mut c = a.clone();
        c.base.eval.episodes = 3;
        let diff = c.difference(&a).unwrap();
        assert!(diff.contains("eval.episodes was 20 when the sweep was made, now 3"), "{diff}");
        let mut d = a.clone();
        d.grid.clear();
        assert!(
            d.difference(&a)
                .unwrap()
                .starts_with("grids: the sweep has agent.lr=1,2, this command gives none")
        );
    }
}

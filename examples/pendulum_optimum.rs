//! How high can a Pendulum-v1 evaluation score go? The best return found by optimal control
//! for each start state of an evaluation set, as a yardstick for learned policies.
//!
//! For every start state this runs finite-horizon dynamic programming over a (θ, θ̇) grid
//! (200 stages, bilinear interpolation), rolls the resulting time-varying policy out from the
//! exact start state, and then refines the 200 actions by projected gradient ascent through the
//! dynamics. The returned action sequence is scored by replaying it on cinder's own
//! `Pendulum` env, so every figure printed is a return that some action sequence achieves: it
//! is a lower bound on the optimum (a policy must act without knowing the future, so no policy
//! can beat the optimum of each episode). `--out` stores each episode's actions with its
//! return, so the file can be checked by replaying them.
//!
//! Run: `cargo run --release --example pendulum_optimum [-- RUN_SEEDS... [--sets N]]`
//! (defaults: the evaluation episodes of run seeds 0–4, and the `cinder eval --seed 1..=30`
//! sets), or `... -- --seed S --episodes N` for the episodes of `cinder eval --seed S
//! --episodes N`. `--grids 720x721x81,1024x1025x41` sets the DP grids (θ × θ̇ × torque points;
//! default `360x361x41,512x513x41`).

use cinder::envs::{Action, Env, Pendulum};
use cinder::seeding::{Stream, derive_seed, stream_seed};
use cinder::yardstick::{Yardstick, YardstickEpisode, YardstickSet};
use clap::Parser;

// Pendulum-v1's constants (Gymnasium 1.1.1, `classic_control/pendulum.py`). The dynamics are
// written out again here because the optimiser needs them inside tight loops and their
// derivatives; final scores go through `cinder::envs::Pendulum`, and the two are checked to agree.
const DT: f64 = 0.05;
const MAX_SPEED: f64 = 8.0;
const MAX_TORQUE: f64 = 2.0;
const HORIZON: usize = 200;

fn angle_normalize(x: f64) -> f64 {
    (x + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI
}

fn cost(th: f64, thdot: f64, u: f64) -> f64 {
    let a = angle_normalize(th);
    a * a + 0.1 * thdot * thdot + 0.001 * u * u
}

fn next_state(th: f64, thdot: f64, u: f64) -> (f64, f64) {
    let new_thdot = (thdot + (15.0 * th.sin() + 3.0 * u) * DT).clamp(-MAX_SPEED, MAX_SPEED);
    (th + new_thdot * DT, new_thdot)
}

/// Value tables `V_t` on a periodic θ grid × a bounded θ̇ grid, for t = 0..=HORIZON.
struct ValueTables {
    n_th: usize,
    n_w: usize,
    tables: Vec<Vec<f32>>,
}

impl ValueTables {
    fn index(&self, th: f64, thdot: f64) -> (usize, usize, f64, f64) {
        let two_pi = 2.0 * std::f64::consts::PI;
        let x = (th + std::f64::consts::PI).rem_euclid(two_pi) / two_pi * self.n_th as f64;
        let y = (thdot + MAX_SPEED) / (2.0 * MAX_SPEED) * (self.n_w - 1) as f64;
        let (i, j) = (x.floor() as usize % self.n_th, (y.floor() as usize).min(self.n_w - 2));
        (i, j, x - x.floor(), y - j as f64)
    }

    fn interpolate(&self, t: usize, th: f64, thdot: f64) -> f64 {
        let v = &self.tables[t];
        let (i, j, fx, fy) = self.index(th, thdot);
        let i1 = (i + 1) % self.n_th;
        let at = |i: usize, j: usize| v[i * self.n_w + j] as f64;
        (1.0 - fx) * ((1.0 - fy) * at(i, j) + fy * at(i, j + 1))
            + fx * ((1.0 - fy) * at(i1, j) + fy * at(i1, j + 1))
    }

    /// Backward induction: `V_t(s) = max_u −c(s, u) + V_{t+1}(f(s, u))`, `V_HORIZON = 0`.
    fn solve(n_th: usize, n_w: usize, n_u: usize) -> ValueTables {
        let mut vt = ValueTables { n_th, n_w, tables: vec![vec![0.0; n_th * n_w]] };
        let actions: Vec<f64> = (0..n_u)
            .map(|k| -MAX_TORQUE + 2.0 * MAX_TORQUE * k as f64 / (n_u - 1) as f64)
            .collect();
        for _ in 0..HORIZON {
            let mut next = vec![0.0f32; n_th * n_w];
            let rows_per_thread = n_th.div_ceil(2);
            std::thread::scope(|scope| {
                for (chunk, rows) in next.chunks_mut(rows_per_thread * n_w).enumerate() {
                    let (vt, actions) = (&vt, &actions);
                    scope.spawn(move || {
                        for (r, row) in rows.chunks_mut(n_w).enumerate() {
                            let i = chunk * rows_per_thread + r;
                            let th = -std::f64::consts::PI
                                + 2.0 * std::f64::consts::PI * i as f64 / n_th as f64;
                            for (j, cell) in row.iter_mut().enumerate() {
                                let w = -MAX_SPEED + 2.0 * MAX_SPEED * j as f64 / (n_w - 1) as f64;
                                *cell = actions
                                    .iter()
                                    .map(|&u| {
                                        let (th2, w2) = next_state(th, w, u);
                                        -cost(th, w, u) + vt.interpolate(0, th2, w2)
                                    })
                                    .fold(f64::NEG_INFINITY, f64::max)
                                    as f32;
                            }
                        }
                    });
                }
            });
            // The newest table goes first, so `tables[0]` is always V_{t+1} while solving V_t.
            vt.tables.insert(0, next);
        }
        vt
    }

    /// Greedy rollout of the DP policy from an exact start state, with a finer action grid.
    fn rollout(&self, th0: f64, thdot0: f64) -> Vec<f64> {
        let (mut th, mut w) = (th0, thdot0);
        let fine: Vec<f64> = (0..=400).map(|k| -MAX_TORQUE + 0.01 * k as f64).collect();
        (0..HORIZON)
            .map(|t| {
                let score = |u: f64| {
                    let (th2, w2) = next_state(th, w, u);
                    -cost(th, w, u) + self.interpolate(t + 1, th2, w2)
                };
                let u =
                    fine.iter().copied().max_by(|&a, &b| score(a).total_cmp(&score(b))).unwrap();
                (th, w) = next_state(th, w, u);
                u
            })
            .collect()
    }
}

fn total_return(th0: f64, thdot0: f64, actions: &[f64]) -> f64 {
    let (mut th, mut w) = (th0, thdot0);
    actions
        .iter()
        .map(|&u| {
            let c = cost(th, w, u);
            (th, w) = next_state(th, w, u);
            -c
        })
        .sum()
}

/// Projected gradient ascent on the action sequence (gradient by the adjoint recursion);
/// returns the best sequence seen.
fn refine(th0: f64, thdot0: f64, start: Vec<f64>) -> Vec<f64> {
    let mut best = (total_return(th0, thdot0, &start), start.clone());
    let mut actions = start;
    let mut step = 1e-2;
    for _ in 0..3000 {
        // Forward pass, keeping the states and whether the speed clip was active.
        let mut states = Vec::with_capacity(HORIZON + 1);
        let mut clipped = Vec::with_capacity(HORIZON);
        let (mut th, mut w) = (th0, thdot0);
        states.push((th, w));
        for &u in &actions {
            let raw = w + (15.0 * th.sin() + 3.0 * u) * DT;
            clipped.push(raw.abs() > MAX_SPEED);
            (th, w) = next_state(th, w, u);
            states.push((th, w));
        }
        // Backward pass: (gth, gw) = ∂(future return)/∂(θ_t, θ̇_t).
        let (mut gth, mut gw) = (0.0, 0.0);
        let mut grad = vec![0.0; HORIZON];
        for t in (0..HORIZON).rev() {
            let (th, w) = states[t];
            // Through s_{t+1}: θ' = θ + ω'·dt, ω' = clip(ω + (15 sin θ + 3u)·dt).
            let g_wnew = if clipped[t] { 0.0 } else { gw + gth * DT };
            grad[t] = -0.002 * actions[t] + g_wnew * 3.0 * DT;
            let new_gth = -2.0 * angle_normalize(th) + gth + g_wnew * 15.0 * th.cos() * DT;
            let new_gw = -0.2 * w + g_wnew;
            (gth, gw) = (new_gth, new_gw);
        }
        let candidate: Vec<f64> = actions
            .iter()
            .zip(&grad)
            .map(|(u, g)| (u + step * g).clamp(-MAX_TORQUE, MAX_TORQUE))
            .collect();
        let value = total_return(th0, thdot0, &candidate);
        if value > best.0 {
            best = (value, candidate.clone());
            actions = candidate;
            step *= 1.2;
        } else {
            step *= 0.5;
            if step < 1e-9 {
                break;
            }
        }
    }
    best.1
}

/// The return of `actions` played on cinder's Pendulum env from the state `seed` resets to.
fn score_on_env(seed: u64, actions: &[f64]) -> f64 {
    let mut env = Pendulum::new();
    env.reset(Some(seed)).unwrap();
    actions.iter().map(|&u| env.step(Action::Box(&[u])).expect("a valid action").reward).sum()
}

/// One solved episode: its start, the best action sequence found and its return.
struct Solved {
    start_obs: Vec<f64>,
    th0: f64,
    w0: f64,
    actions: Vec<f64>,
    optimum: f64,
}

/// Below this |θ| (rad) the pendulum counts as up, for [`swings`].
const TOP: f64 = 0.25;

/// The number of swings the optimal trajectory makes before the pendulum is first up
/// (|θ| < [`TOP`]): the times it passes through the bottom (θ = ±π) before then; `None` if
/// it never gets up in the episode.
fn swings(th0: f64, w0: f64, actions: &[f64]) -> Option<usize> {
    let (mut th, mut w) = (th0, w0);
    let mut passes = 0;
    for &u in actions {
        if angle_normalize(th).abs() < TOP {
            return Some(passes);
        }
        let (th2, w2) = next_state(th, w, u);
        // A step moves θ by at most 8 · 0.05 = 0.4, so a jump of the normalised angle by
        // more than π is a pass through ±π.
        if (angle_normalize(th2) - angle_normalize(th)).abs() > std::f64::consts::PI {
            passes += 1;
        }
        (th, w) = (th2, w2);
    }
    (angle_normalize(th).abs() < TOP).then_some(passes)
}

/// The kind label of an episode from its number of swings.
fn kind(swings: Option<usize>) -> String {
    match swings {
        Some(0) => "0 near the top".into(),
        Some(1) => "1 one swing".into(),
        Some(2) => "2 two swings".into(),
        Some(n) => format!("{n} swings"),
        None => "never up".into(),
    }
}

/// The best return found for each of the `episodes` episodes reset from `set_seed` (as
/// `cinder eval --seed set_seed --episodes episodes` plays them).
fn set_optimum(tables: &[ValueTables], set_seed: u64, episodes: usize) -> Vec<Solved> {
    let mut solved = Vec::with_capacity(episodes);
    for i in 0..episodes {
        let seed = derive_seed(set_seed, i as u64);
        let mut env = Pendulum::new();
        let start_obs = env.reset(Some(seed)).unwrap();
        let (th0, w0) = (env.state()[0], env.state()[1]);
        let best = tables
            .iter()
            .map(|vt| refine(th0, w0, vt.rollout(th0, w0)))
            .map(|a| (total_return(th0, w0, &a), a))
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .unwrap();
        let on_env = score_on_env(seed, &best.1);
        assert!((on_env - best.0).abs() < 1e-6, "env {on_env} vs model {}", best.0);
        solved.push(Solved { start_obs, th0, w0, actions: best.1, optimum: on_env });
    }
    solved
}

fn returns(solved: &[Solved]) -> Vec<f64> {
    solved.iter().map(|s| s.optimum).collect()
}

/// The yardstick entry of a solved set.
fn yardstick_set(label: String, seed: u64, solved: &[Solved]) -> YardstickSet {
    let per_episode: Vec<YardstickEpisode> = solved
        .iter()
        .map(|s| YardstickEpisode {
            start_obs: s.start_obs.clone(),
            start_state: vec![s.th0, s.w0],
            optimum: s.optimum,
            kind: kind(swings(s.th0, s.w0, &s.actions)),
            actions: s.actions.clone(),
        })
        .collect();
    YardstickSet {
        label,
        seed,
        episodes: solved.len(),
        optimum_mean: mean(&returns(solved)),
        per_episode,
    }
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// One DP grid: θ points × θ̇ points × torque levels, written `360x361x41`.
#[derive(Debug, Clone, Copy)]
struct Grid(usize, usize, usize);

impl std::str::FromStr for Grid {
    type Err = String;

    fn from_str(text: &str) -> Result<Grid, String> {
        match text.split('x').map(str::parse).collect::<Result<Vec<usize>, _>>() {
            Ok(d) if d.len() == 3 && d.iter().all(|&n| n >= 3) => Ok(Grid(d[0], d[1], d[2])),
            _ => Err(format!("`{text}` is not a grid such as 360x361x41 (each at least 3)")),
        }
    }
}

/// An evaluation set `SEED:EPISODES`, as `cinder eval --seed SEED --episodes EPISODES`.
#[derive(Debug, Clone, Copy)]
struct EvalSet(u64, usize);

impl std::str::FromStr for EvalSet {
    type Err = String;

    fn from_str(text: &str) -> Result<EvalSet, String> {
        let parsed = text.split_once(':').map(|(a, b)| (a.parse(), b.parse()));
        match parsed {
            Some((Ok(seed), Ok(n))) if n >= 1 => Ok(EvalSet(seed, n)),
            _ => Err(format!("`{text}` is not a set such as 777:100 (seed:episodes)")),
        }
    }
}

/// The best return optimal control finds on Pendulum-v1 evaluation episodes.
#[derive(Debug, Parser)]
struct Args {
    /// Run seeds whose evaluation episodes to solve (default 0 1 2 3 4).
    run_seeds: Vec<u64>,
    /// Also solve the sets of `cinder eval --seed 1..=N`.
    #[arg(long, default_value_t = 30)]
    sets: u64,
    /// Solve only the episodes of `cinder eval --seed S`.
    #[arg(long, value_name = "S")]
    seed: Option<u64>,
    /// Episodes per set, as `cinder eval --episodes`.
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u64).range(1..))]
    episodes: u64,
    /// Also solve these sets (`SEED:EPISODES`, comma-separated), e.g. `777:100`.
    #[arg(long, value_delimiter = ',', value_name = "SEED:N")]
    with_set: Vec<EvalSet>,
    /// DP grids; the best refined rollout over all of them is kept (their interpolation
    /// errors differ).
    #[arg(long, value_delimiter = ',', default_value = "360x361x41,512x513x41")]
    grids: Vec<Grid>,
    /// Write the per-episode optima of the run seeds' sets and the `--with-set` sets (or of
    /// `--seed`'s set) to this JSON file, a yardstick for `cinder eval --yardstick`.
    #[arg(long, value_name = "FILE")]
    out: Option<std::path::PathBuf>,
}

const KINDS: &str = "swings of the optimal trajectory before the pendulum is first up \
    (|θ| < 0.25 rad): the number of times it passes through the bottom (θ = ±π) before then; \
    0 = near the top (brought up without passing the bottom), 1 = one swing, 2 = two swings";

fn write_yardstick(path: &std::path::Path, sets: Vec<YardstickSet>) {
    let command = format!(
        "cargo run --release --example pendulum_optimum -- {}",
        std::env::args().skip(1).collect::<Vec<_>>().join(" ")
    );
    let file = Yardstick { env: "Pendulum-v1".into(), command, kinds: KINDS.into(), sets };
    let json = serde_json::to_string_pretty(&file).expect("a yardstick serialises");
    std::fs::write(path, json + "\n").expect("the --out file is writable");
    println!("wrote {}", path.display());
}

fn print_kinds(set: &YardstickSet) {
    let mut kinds: std::collections::BTreeMap<&str, Vec<f64>> = Default::default();
    for e in &set.per_episode {
        kinds.entry(&e.kind).or_default().push(e.optimum);
    }
    for (kind, opt) in kinds {
        let (lo, hi) = opt.iter().fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
        println!(
            "  {kind}: {} episodes, optimum mean {:.1} (from {lo:.1} to {hi:.1})",
            opt.len(),
            mean(&opt)
        );
    }
}

fn main() {
    let args = Args::parse();
    let episodes = args.episodes as usize;
    let run_seeds = if args.run_seeds.is_empty() { (0..5).collect() } else { args.run_seeds };
    let tables: Vec<ValueTables> =
        args.grids.iter().map(|&Grid(a, b, c)| ValueTables::solve(a, b, c)).collect();
    let mut out_sets = Vec::new();
    if let Some(seed) = args.seed {
        let solved = set_optimum(&tables, seed, episodes);
        println!(
            "episodes of `cinder eval --seed {seed} --episodes {episodes}`: best return found, mean {:.2}",
            mean(&returns(&solved))
        );
        let each: Vec<String> = solved.iter().map(|s| format!("{:.2}", s.optimum)).collect();
        println!("per episode: {}", each.join(" "));
        out_sets.push(yardstick_set(format!("cinder eval --seed {seed}"), seed, &solved));
        print_kinds(&out_sets[0]);
        if let Some(path) = &args.out {
            write_yardstick(path, out_sets);
        }
        return;
    }
    println!(
        "evaluation episodes of run seed | best return found: {episodes}-episode mean | per episode"
    );
    for &run_seed in &run_seeds {
        let eval_seed = stream_seed(run_seed, Stream::EvalEnvs);
        let solved = set_optimum(&tables, eval_seed, episodes);
        let each: Vec<String> = solved.iter().map(|s| format!("{:.1}", s.optimum)).collect();
        println!("{run_seed} | {:.1} | {}", mean(&returns(&solved)), each.join(" "));
        let label = format!("evaluation episodes of run seed {run_seed}");
        out_sets.push(yardstick_set(label, eval_seed, &solved));
    }
    for &EvalSet(seed, n) in &args.with_set {
        let solved = set_optimum(&tables, seed, n);
        println!("`cinder eval --seed {seed} --episodes {n}` | {:.2}", mean(&returns(&solved)));
        out_sets.push(yardstick_set(
            format!("cinder eval --seed {seed} --episodes {n}"),
            seed,
            &solved,
        ));
        print_kinds(out_sets.last().unwrap());
    }
    if let Some(path) = &args.out {
        write_yardstick(path, out_sets);
    }
    let sets = args.sets;
    if sets == 0 {
        return;
    }
    let mut means: Vec<f64> =
        (1..=sets).map(|s| mean(&returns(&set_optimum(&tables, s, episodes)))).collect();
    means.sort_by(f64::total_cmp);
    let list: Vec<String> = means.iter().map(|m| format!("{m:.0}")).collect();
    let at_least = means.iter().filter(|&&m| m >= -150.0).count();
    println!("`cinder eval --seed 1..={sets}` sets, sorted: {}", list.join(" "));
    println!("sets whose best found mean is >= -150: {at_least} of {sets}");
}

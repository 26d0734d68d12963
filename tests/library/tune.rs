//! `cinder::tune` through its public API: on a cheap synthetic objective (Branin), TPE finds
//! better values than random search at the same number of trials, over many seeded studies.

use cinder::tune::Param;
use cinder::tune::sampler::{Observation, Tpe, sample_random, trial_rng};

/// Branin on [-5, 10] × [0, 15] (minimum 0.397887), negated: higher is better.
fn neg_branin(x: f64, y: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let (b, c, t) = (5.1 / (4.0 * pi * pi), 5.0 / pi, 1.0 / (8.0 * pi));
    -((y - b * x * x + c * x - 6.0).powi(2) + 10.0 * (1.0 - t) * x.cos() + 10.0)
}

fn space() -> Vec<Param> {
    vec![Param::parse("a.x=uniform:-5:10").unwrap(), Param::parse("a.y=uniform:0:15").unwrap()]
}

/// The best value of a study of `trials` trials seeded `seed`, by TPE or at random.
fn best_of(seed: u64, trials: usize, tpe: bool) -> f64 {
    let (space, sampler) = (space(), Tpe::default());
    let mut history = Vec::new();
    for t in 0..trials {
        let mut rng = trial_rng(seed, t as u64);
        let x = if tpe {
            sampler.sample(&space, &history, &mut rng)
        } else {
            sample_random(&space, &mut rng)
        };
        let value = neg_branin(x[0], x[1]);
        history.push(Observation { params: x, value: Some(value) });
    }
    history.iter().filter_map(|o| o.value).fold(f64::NEG_INFINITY, f64::max)
}

#[test]
fn tpe_beats_random_search_on_branin() {
    // 60 studies of 40 trials each: TPE's regret against random search's, per seed.
    let (studies, trials) = (60u64, 40);
    let regret = |v: f64| -v - 0.397_887;
    let (mut tpe, mut random, mut wins) = (Vec::new(), Vec::new(), 0);
    for seed in 0..studies {
        let (t, r) = (regret(best_of(seed, trials, true)), regret(best_of(seed, trials, false)));
        wins += usize::from(t < r);
        tpe.push(t);
        random.push(r);
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let median = |v: &mut Vec<f64>| {
        v.sort_by(|a, b| a.partial_cmp(b).unwrap());
        v[v.len() / 2]
    };
    let (mt, mr) = (mean(&tpe), mean(&random));
    let (dt, dr) = (median(&mut tpe.clone()), median(&mut random.clone()));
    eprintln!(
        "Branin, {studies} studies × {trials} trials: mean regret TPE {mt:.4} random {mr:.4}; \
         median TPE {dt:.4} random {dr:.4}; TPE better in {wins}/{studies}"
    );
    // A sign test: under "no better than random", 60 paired studies give ≥ 40 wins with
    // probability below 0.01.
    assert!(wins >= 40, "TPE won only {wins} of {studies}");
    assert!(mt < 0.5 * mr, "mean regret TPE {mt} against random {mr}");
}

//! An evaluation under way: started at an evaluation point on a snapshot of the policy, the
//! observation normaliser frozen as it was then and the run's evaluation envs, it runs on its
//! own thread while training goes on, and the loop takes its result at a fixed later point (the
//! next evaluation point, the end of the run, a stop or a failure).

use std::io;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crate::agents::Agent;
use crate::envs::{EnvError, VecEnv};
use crate::eval::{EvalResult, evaluate, evaluate_snapshot};
use crate::normalize::ObsNormalizer;

/// An evaluation, on its own thread or already done.
pub(super) enum Evaluation {
    /// Running on a snapshot of the policy.
    Thread(JoinHandle<Outcome>),
    /// Done on the training thread, for an agent without a policy snapshot.
    Done(Box<Outcome>),
}

/// What an evaluation gives back.
pub(super) struct Outcome {
    /// The evaluation envs, for the next evaluation.
    pub venv: VecEnv,
    /// The episodes' returns, or why they could not be played.
    pub result: Result<EvalResult, EnvError>,
    /// Time spent playing them, on whichever thread did.
    pub compute: Duration,
}

impl Evaluation {
    /// Starts evaluating `agent`'s deterministic policy as it is now on `venv` (reset from
    /// `seed`), with observations normalised by `obs_norm`: on a thread of its own if the agent
    /// gives a policy snapshot and `background` is on, else right away on this thread.
    pub(super) fn start(
        agent: &mut dyn Agent,
        mut venv: VecEnv,
        obs_norm: Option<ObsNormalizer>,
        seed: u64,
        background: bool,
    ) -> io::Result<Self> {
        let Some(mut policy) = agent.policy_snapshot().filter(|_| background) else {
            let t = Instant::now();
            let result = evaluate(agent, &mut venv, obs_norm.as_ref(), seed);
            return Ok(Evaluation::Done(Box::new(Outcome { venv, result, compute: t.elapsed() })));
        };
        let thread = std::thread::Builder::new().name("cinder-eval".into()).spawn(move || {
            let t = Instant::now();
            let result = evaluate_snapshot(policy.as_mut(), &mut venv, obs_norm.as_ref(), seed);
            Outcome { venv, result, compute: t.elapsed() }
        })?;
        Ok(Evaluation::Thread(thread))
    }

    /// The outcome, waiting for the thread if it is not done yet, and how long training was
    /// held up for it: the wait, or all of an evaluation done on the training thread.
    pub(super) fn join(self) -> (Outcome, Duration) {
        match self {
            Evaluation::Done(outcome) => {
                let held_up = outcome.compute;
                (*outcome, held_up)
            }
            Evaluation::Thread(thread) => {
                let t = Instant::now();
                // A panic while evaluating (a bug, or a user's env) is the training thread's.
                let outcome =
                    thread.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic));
                (outcome, t.elapsed())
            }
        }
    }
}

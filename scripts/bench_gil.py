"""What an interpreter embedded in cinder could do with two cores: 16 copies of an env stepped
in one Python process by 1 thread and by 2 threads (each stepping half the copies), random
actions, auto-reset. Python runs one thread at a time (the GIL) unless the env's own code
releases it, so 2 threads here measure what embedding (pyo3) would get from a second core.
For docs/benchmarks.md; run in the pinned venv:

    .venv-reference/bin/python scripts/bench_gil.py [--env LunarLander-v3] [--steps 20000]
"""

import argparse
import threading
import time

import gymnasium as gym


def step_copies(envs, actions, batches):
    for b in range(batches):
        for i, env in enumerate(envs):
            _, _, terminated, truncated, _ = env.step(actions[(b * len(envs) + i) % len(actions)])
            if terminated or truncated:
                env.reset()


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--env", default="LunarLander-v3")
    parser.add_argument("--copies", type=int, default=16)
    parser.add_argument("--steps", type=int, default=20000)
    args = parser.parse_args()
    envs = [gym.make(args.env) for _ in range(args.copies)]
    for i, env in enumerate(envs):
        env.reset(seed=i)
        env.action_space.seed(i)
    actions = [envs[0].action_space.sample() for _ in range(1024)]
    batches = args.steps // args.copies
    for threads in (1, 2):
        groups = [envs[t::threads] for t in range(threads)]
        workers = [
            threading.Thread(target=step_copies, args=(group, actions, batches)) for group in groups
        ]
        start = time.perf_counter()
        for w in workers:
            w.start()
        for w in workers:
            w.join()
        elapsed = time.perf_counter() - start
        print(f"{args.env}: {args.copies} copies in one process, {threads} thread(s): "
              f"{batches * args.copies / elapsed:.0f} env steps/s")


if __name__ == "__main__":
    main()

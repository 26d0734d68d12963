"""Plays a policy exported by `cinder export` in Gymnasium's own environment: the end-to-end
check that cinder's env and Gymnasium's agree (a policy scores alike in both).

Each episode i starts from env.reset(seed=SEED + i); the action is the ONNX policy's mean, passed
to env.step unclipped, as cinder's evaluation does. Prints the mean return, its standard deviation
and standard error, and writes them as JSON with --json.

Usage: python scripts/onnx/play_gymnasium.py POLICY.onnx --env Walker2d-v4 --episodes 100 --seed 0
"""

import argparse
import json
import math
import sys

import gymnasium as gym
import numpy as np
import onnxruntime as ort


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("model")
    parser.add_argument("--env", required=True)
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()

    session = ort.InferenceSession(args.model, providers=["CPUExecutionProvider"])
    env = gym.make(args.env)
    returns, lengths = [], []
    for i in range(args.episodes):
        obs, _ = env.reset(seed=args.seed + i)
        total, steps, done = 0.0, 0, False
        while not done:
            action = session.run(["action"], {"obs": np.asarray(obs, dtype=np.float64)[None]})[0][0]
            obs, reward, terminated, truncated, _ = env.step(action.astype(np.float64))
            total += float(reward)
            steps += 1
            done = terminated or truncated
        returns.append(total)
        lengths.append(steps)
    mean = sum(returns) / len(returns)
    std = math.sqrt(sum((r - mean) ** 2 for r in returns) / len(returns))
    sem = std / math.sqrt(len(returns))
    result = {"env": args.env, "episodes": len(returns), "seed": args.seed,
              "return_mean": mean, "return_std": std, "return_sem": sem,
              "mean_length": sum(lengths) / len(lengths), "gymnasium": gym.__version__}
    if args.json:
        print(json.dumps(result))
    else:
        print(f"{args.env} in Gymnasium {gym.__version__}: return {mean:.1f} ± {std:.1f} "
              f"(s.e. {sem:.1f}) over {len(returns)} episodes, mean length {result['mean_length']:.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

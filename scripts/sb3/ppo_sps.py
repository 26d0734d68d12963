"""Stable-Baselines3 PPO's training speed on LunarLander-v3 with rl-baselines3-zoo's setting
(the one configs/ppo_lunarlander*.toml use), for docs/benchmarks.md: env steps per second of
`model.learn`, no evaluation. Run in the venv of scripts/sb3/venv.sh:

    .venv-sb3/bin/python scripts/sb3/ppo_sps.py --steps 200000 [--continuous] [--vec subproc]
"""

import argparse
import time

import gymnasium as gym
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=200_000)
    parser.add_argument("--continuous", action="store_true")
    parser.add_argument("--vec", choices=["dummy", "subproc"], default="dummy")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    vec_cls = DummyVecEnv if args.vec == "dummy" else SubprocVecEnv
    env = make_vec_env(
        "LunarLander-v3",
        n_envs=16,
        seed=args.seed,
        vec_env_cls=vec_cls,
        env_kwargs={"continuous": args.continuous},
    )
    # rl-zoo's hyperparams/ppo.yml, LunarLander-v2 and LunarLanderContinuous-v2.
    model = PPO(
        "MlpPolicy",
        env,
        n_steps=1024,
        batch_size=64,
        gae_lambda=0.98,
        gamma=0.999,
        n_epochs=4,
        ent_coef=0.01,
        seed=args.seed,
        device="cpu",
        verbose=0,
    )
    start = time.perf_counter()
    model.learn(total_timesteps=args.steps)
    elapsed = time.perf_counter() - start
    steps = model.num_timesteps
    kind = "LunarLanderContinuous" if args.continuous else "LunarLander-v3"
    print(
        f"SB3 {__import__('stable_baselines3').__version__} PPO, torch {torch.__version__} "
        f"({torch.get_num_threads()} threads), {kind}, {args.vec} vec env of 16: "
        f"{steps} env steps in {elapsed:.1f} s, {steps / elapsed:.0f} env steps/s"
    )


if __name__ == "__main__":
    main()

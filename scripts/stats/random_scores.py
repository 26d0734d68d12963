"""The random-policy scores of cinder::stats::NORMALIZATION (0 on the normalised scale).

Per env, the mean return of 100 episodes of uniform random actions in Gymnasium's own env
(the pinned venv of scripts/reference/venv.sh), seeded, printed as a Markdown table:
    "$(scripts/reference/venv.sh)" scripts/stats/random_scores.py
"""

import gymnasium as gym
import numpy as np

ENVS = [
    "Pendulum-v1", "Walker2d-v4", "Hopper-v4", "HalfCheetah-v4", "Ant-v4", "Humanoid-v4",
    "Swimmer-v4", "InvertedPendulum-v4", "InvertedDoublePendulum-v4", "Reacher-v4",
]
EPISODES = 100


def random_return(env_id: str) -> float:
    env = gym.make(env_id)
    env.action_space.seed(0)
    returns = []
    for episode in range(EPISODES):
        env.reset(seed=episode)
        total, done = 0.0, False
        while not done:
            _, reward, terminated, truncated, _ = env.step(env.action_space.sample())
            total += float(reward)
            done = terminated or truncated
        returns.append(total)
    return float(np.mean(returns))


print("| env | random policy, mean of 100 episodes |")
print("|---|---:|")
for env_id in ENVS:
    print(f"| {env_id} | {random_return(env_id):.1f} |")

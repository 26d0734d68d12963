"""Renders Gymnasium 1.1.1's `rgb_array` frames of recorded classic-control states, the
references that cinder's scenes are compared with (src/envs/render/cartpole.rs, acrobot.rs,
mountain_car.rs; test tests/envs/classic_render.rs).

For each of CartPole-v1, Acrobot-v1, MountainCar-v0 and MountainCarContinuous-v0: a fresh
`gymnasium.make(ID, render_mode="rgb_array")`, `env.reset(seed=0)`, then for each state of
STATES below `env.unwrapped.state = np.array(state)` and `env.render()` (pygame 2.6.1 drawing
on an off-screen surface; SDL_VIDEODRIVER=dummy needs no display). Writes
tests/fixtures/classic_frames/NAME_K.png (one frame each) and
tests/fixtures/classic_frames/states.json (env id, state and PNG name of every frame, and
each env's frame size).

Usage (from the repo root):
    py="$(scripts/reference/venv.sh)"
    SDL_VIDEODRIVER=dummy "$py" scripts/reference/render_classic_frames.py
"""

import json
import math
import os
import sys

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import pygame  # noqa: E402
from PIL import Image  # noqa: E402

GYMNASIUM = "1.1.1"
PYGAME = "2.6.1"
OUT = "tests/fixtures/classic_frames"

# (env id, file name prefix, states): upright or resting and centred, leaning or swung to
# extreme angles, and at the edges of what the screen shows.
STATES = [
    (
        "CartPole-v1",
        "cartpole",
        [
            [0.0, 0.0, 0.0, 0.0],  # upright, centred
            [0.5, 0.3, 0.15, -0.2],  # leaning right, right of centre
            [-1.0, -0.5, -0.2, 0.4],  # leaning left, left of centre
            [2.3, 1.0, 0.8, 1.5],  # near the right edge, far over
            [-2.4, -1.0, -1.2, 0.0],  # at the left edge (half the cart off screen), pole low
            [1.2, 0.0, math.pi / 2, 0.0],  # pole lying flat to the right
        ],
    ),
    (
        "Acrobot-v1",
        "acrobot",
        [
            [0.0, 0.0, 0.0, 0.0],  # hanging at rest
            [0.5, -0.8, 1.0, -2.0],  # swung right, elbow bent back
            [math.pi / 2, math.pi / 2, 0.0, 0.0],  # first link right, second up
            [math.pi, 0.0, 0.0, 0.0],  # upright, the tip above the line
            [-2.5, 1.9, -3.0, 5.0],  # swung far left, elbow folded
        ],
    ),
    (
        "MountainCar-v0",
        "mountaincar",
        [
            [-0.5235987755982988, 0.0],  # at the valley's bottom (-π/6)
            [-1.2, 0.0],  # at the left wall
            [0.5, 0.03],  # at the goal, under the flag
            [-0.9, -0.05],  # on the left slope
            [0.6, 0.07],  # at the right end
        ],
    ),
    (
        "MountainCarContinuous-v0",
        "mountaincarcontinuous",
        [
            [-0.5235987755982988, 0.0],  # at the valley's bottom
            [-1.2, 0.0],  # at the left wall
            [0.45, 0.02],  # at its goal, under its flag
            [0.2, 0.05],  # on the right slope
        ],
    ),
]


def render(env_id, state):
    """Gymnasium's frame of `state` (a fresh env each time: nothing carries over)."""
    env = gym.make(env_id, render_mode="rgb_array")
    env.reset(seed=0)
    env.unwrapped.state = np.array(state, dtype=np.float64)
    frame = env.render()
    env.close()
    return frame


def main():
    if os.environ.get("SDL_VIDEODRIVER") != "dummy":
        sys.exit("set SDL_VIDEODRIVER=dummy (no display needed), as the usage line says")
    if gym.__version__ != GYMNASIUM or pygame.version.ver != PYGAME:
        sys.exit(f"need gymnasium {GYMNASIUM} and pygame {PYGAME} (the pinned venv)")
    os.makedirs(OUT, exist_ok=True)
    frames = []
    sizes = {}
    for env_id, prefix, states in STATES:
        for k, state in enumerate(states):
            frame = render(env_id, state)
            name = f"{prefix}_{k}.png"
            Image.fromarray(frame).save(os.path.join(OUT, name), optimize=True)
            frames.append({"env": env_id, "state": state, "png": name})
            sizes[env_id] = [int(frame.shape[1]), int(frame.shape[0])]
        print(f"{env_id}: {len(states)} frames of {sizes[env_id][0]}x{sizes[env_id][1]}")
    meta = {"gymnasium": GYMNASIUM, "pygame": PYGAME, "sizes": sizes, "frames": frames}
    with open(os.path.join(OUT, "states.json"), "w") as f:
        json.dump(meta, f, indent=1)
        f.write("\n")
    print(f"wrote {len(frames)} frames and states.json to {OUT}")


if __name__ == "__main__":
    main()

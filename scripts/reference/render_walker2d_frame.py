"""Renders Gymnasium 1.1.1's `rgb_array` frame of one recorded Walker2d-v4 state, the
reference that cinder's Walker2d frames are compared with (src/bin/cinder/render/walker2d.rs, test
`frame_matches_gymnasium`).

The state is step T of a committed trace (tests/fixtures/walker2d_04_sinusoid_seed47.jsonl),
set with `env.unwrapped.set_state(qpos, qvel)` (which runs mj_forward) on
`gymnasium.make("Walker2d-v4", render_mode="rgb_array")` (480 x 480, the model's "track"
camera). Writes tests/fixtures/walker2d_frame.png and walker2d_frame.json (the state).

It also prints how far a frame rendered right after `env.step` is from the frame of the same
state after `set_state`: Gymnasium renders MjData as mj_step leaves it, whose body poses are
those of the last substep's start.

Usage (from the repo root; MUJOCO_GL=egl renders headless on Mesa's software EGL):
    py="$(scripts/reference/venv.sh)"
    MUJOCO_GL=egl "$py" scripts/reference/render_walker2d_frame.py
"""

import json
import os
import sys

import gymnasium as gym
import numpy as np
from PIL import Image

TRACE = "tests/fixtures/walker2d_04_sinusoid_seed47.jsonl"
STEP = 30
OUT = "tests/fixtures/walker2d_frame"


def main():
    if os.environ.get("MUJOCO_GL") != "egl":
        sys.exit("set MUJOCO_GL=egl (headless rendering on EGL), as the usage line says")
    with open(TRACE) as f:
        lines = [json.loads(line) for line in f]
    header, steps = lines[0], lines[1:]
    record = steps[STEP]
    env = gym.make("Walker2d-v4", render_mode="rgb_array")
    env.reset(seed=header["seed"])
    env.unwrapped.set_state(np.array(record["qpos"]), np.array(record["qvel"]))
    frame = env.render()
    Image.fromarray(frame).save(OUT + ".png", optimize=True)
    state = {"trace": TRACE, "t": record["t"], "qpos": record["qpos"], "qvel": record["qvel"]}
    with open(OUT + ".json", "w") as f:
        json.dump(state, f)
        f.write("\n")
    print(f"wrote {OUT}.png ({frame.shape[1]}x{frame.shape[0]}) and {OUT}.json (step {record['t']})")

    # A frame right after a step, against the frame of the state that step reached.
    env.step(np.array(steps[STEP + 1]["action"]))
    stepped = env.render().astype(np.int32)
    u = env.unwrapped
    u.set_state(u.data.qpos.copy(), u.data.qvel.copy())
    forwarded = env.render().astype(np.int32)
    diff = np.abs(stepped - forwarded).mean()
    print(f"after env.step vs after set_state of the same state: mean |diff| = {diff:.3f} / 255")
    env.close()


if __name__ == "__main__":
    main()

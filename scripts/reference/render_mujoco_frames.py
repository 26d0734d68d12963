"""Renders Gymnasium 1.1.1's `rgb_array` frame of one recorded state of every MuJoCo env, the
references that cinder's MuJoCo frames are compared with (src/envs/render/mujoco.rs, test
`every_mujoco_env_frame_matches_gymnasium`).

Each state is step STEP (or the trace's middle step, if shorter) of a committed trace, set with
`env.unwrapped.set_state(qpos, qvel)` (which runs mj_forward) on
`gymnasium.make(id, render_mode="rgb_array")` (480 x 480, Gymnasium's default camera of the env),
before the env's first `render()`: envs without a "track" camera aim Gymnasium's free camera at
the median geom position of the first frame drawn. Writes tests/fixtures/mujoco_frames/<name>.png
and <name>.json (the id, the trace, the step, the state and the constructor arguments: a few
frames are drawn with the renderer's own, `KWARGS_FRAMES`).

It also prints, per env, how far a frame rendered right after `env.step` is from the frame of
the same state after `set_state`: Gymnasium renders MjData as mj_step leaves it, whose body poses
are those of the last substep's start.

Usage (from the repo root; MUJOCO_GL=egl renders headless on Mesa's software EGL):
    py="$(scripts/reference/venv.sh)"
    MUJOCO_GL=egl "$py" scripts/reference/render_mujoco_frames.py
"""

import json
import os
import sys

import gymnasium as gym
import numpy as np
from PIL import Image

STEP = 30
OUT = "tests/fixtures/mujoco_frames"
# (file name, Gymnasium id, trace): traces long enough to hold a moving state.
FRAMES = [
    ("walker2d", "Walker2d-v4", "walker2d_04_sinusoid_seed47.jsonl"),
    ("hopper", "Hopper-v4", "hopper_01_random_uniform_seed17.jsonl"),
    ("halfcheetah", "HalfCheetah-v4", "halfcheetah_00_random_uniform_seed5.jsonl"),
    ("swimmer", "Swimmer-v4", "swimmer_00_random_uniform_seed5.jsonl"),
    ("invertedpendulum", "InvertedPendulum-v4", "invertedpendulum_03_lqr_seed53.jsonl"),
    (
        "inverteddoublependulum",
        "InvertedDoublePendulum-v4",
        "inverteddoublependulum_03_lqr_seed53.jsonl",
    ),
    ("reacher", "Reacher-v4", "reacher_00_random_uniform_seed5.jsonl"),
    ("ant", "Ant-v4", "ant_04_half_range_uniform_seed29.jsonl"),
    ("humanoid", "Humanoid-v4", "humanoid_04_zeros_seed53.jsonl"),
    ("humanoidstandup", "HumanoidStandup-v4", "humanoidstandup_00_random_uniform_seed5.jsonl"),
    ("walker2d_v5", "Walker2d-v5", "walker2d_v5_03_set_state_pd_stance_seed61.jsonl"),
    ("hopper_v5", "Hopper-v5", "hopper_v5_01_random_uniform_seed17.jsonl"),
    ("halfcheetah_v5", "HalfCheetah-v5", "halfcheetah_v5_00_random_uniform_seed5.jsonl"),
    ("swimmer_v5", "Swimmer-v5", "swimmer_v5_00_random_uniform_seed5.jsonl"),
    ("invertedpendulum_v5", "InvertedPendulum-v5", "invertedpendulum_v5_03_lqr_seed53.jsonl"),
    (
        "inverteddoublependulum_v5",
        "InvertedDoublePendulum-v5",
        "inverteddoublependulum_v5_03_lqr_seed53.jsonl",
    ),
    ("reacher_v5", "Reacher-v5", "reacher_v5_00_random_uniform_seed5.jsonl"),
    ("ant_v5", "Ant-v5", "ant_v5_04_half_range_uniform_seed29.jsonl"),
    ("humanoid_v5", "Humanoid-v5", "humanoid_v5_04_zeros_seed53.jsonl"),
    (
        "humanoidstandup_v5",
        "HumanoidStandup-v5",
        "humanoidstandup_v5_00_random_uniform_seed5.jsonl",
    ),
    ("pusher_v5", "Pusher-v5", "pusher_v5_00_random_uniform_seed5.jsonl"),
]

# Frames with the renderer's constructor arguments, as `[env.kwargs]` holds them (TOML keys are
# strings: `visual_options` maps mjtVisFlag indices, which Gymnasium takes as integers).
KWARGS_FRAMES = [
    (
        "walker2d_v5_free_camera",
        "Walker2d-v5",
        "walker2d_v5_00_random_uniform_seed5.jsonl",
        {"camera_id": -1, "width": 320, "height": 240},
    ),
    (
        "reacher_v5_visual_options",
        "Reacher-v5",
        "reacher_v5_00_random_uniform_seed5.jsonl",
        {"visual_options": {"2": True, "14": True}, "max_geom": 500},
    ),
]


def render_one(name, env_id, trace, kwargs=None):
    path = os.path.join("tests/fixtures", trace)
    with open(path) as f:
        lines = [json.loads(line) for line in f]
    header, steps = lines[0], lines[1:]
    step = min(STEP, len(steps) // 2)
    record = steps[step]
    kwargs = kwargs or {}
    made = dict(kwargs)
    if "visual_options" in made:
        made["visual_options"] = {int(k): v for k, v in made["visual_options"].items()}
    env = gym.make(env_id, render_mode="rgb_array", **made)
    env.reset(seed=header["seed"])
    env.unwrapped.set_state(np.array(record["qpos"]), np.array(record["qvel"]))
    frame = env.render()
    Image.fromarray(frame).save(os.path.join(OUT, name + ".png"), optimize=True)
    state = {
        "env": env_id,
        "trace": path,
        "t": record["t"],
        "qpos": record["qpos"],
        "qvel": record["qvel"],
        "kwargs": kwargs,
    }
    with open(os.path.join(OUT, name + ".json"), "w") as f:
        json.dump(state, f)
        f.write("\n")

    # A frame right after a step, against the frame of the state that step reached.
    env.step(np.array(steps[step + 1]["action"]))
    stepped = env.render().astype(np.int32)
    u = env.unwrapped
    u.set_state(u.data.qpos.copy(), u.data.qvel.copy())
    forwarded = env.render().astype(np.int32)
    diff = np.abs(stepped - forwarded).mean()
    env.close()
    print(
        f"{env_id}: wrote {OUT}/{name}.png ({frame.shape[1]}x{frame.shape[0]}, step {record['t']});"
        f" after env.step vs after set_state: mean |diff| = {diff:.3f} / 255"
    )


def main():
    if os.environ.get("MUJOCO_GL") != "egl":
        sys.exit("set MUJOCO_GL=egl (headless rendering on EGL), as the usage line says")
    os.makedirs(OUT, exist_ok=True)
    for name, env_id, trace in FRAMES:
        render_one(name, env_id, trace)
    for name, env_id, trace, kwargs in KWARGS_FRAMES:
        render_one(name, env_id, trace, kwargs)


if __name__ == "__main__":
    main()

"""Checks tests/fixtures/REFERENCE_SUITE.md against the v4 suite traces, without Gymnasium.

Each trace is replayed on a fresh MjData from its `init` (mj_forward, then per step `ctrl =
action; mj_step(nstep=frame_skip); mj_rnePostConstraint`), and obs0, every obs, reward, info and
terminated are recomputed from MjData with the formulas of REFERENCE_SUITE.md, written out in
scalar float64 arithmetic the way a port would do them (numpy's pairwise sum, the FMA chain of
np.linalg.norm, libm sin/cos), and must equal the recorded values bit for bit. This is the
Rust implementer's recipe, tested.

Usage (from the repo root):
    nice -n 10 "$(scripts/reference/venv.sh)" scripts/reference/check_formulas.py [tests/fixtures]
"""

import glob
import json
import math
import os
import sys
from fractions import Fraction

import mujoco

ASSETS = None  # set in main: gymnasium's assets folder


def fma(a, b, c):
    """a * b + c rounded once (exact rational arithmetic, then one rounding)."""
    return float(Fraction(a) * Fraction(b) + Fraction(c))


def psum(xs):
    """numpy's pairwise float64 sum for n <= 128 (the lengths used here)."""
    n = len(xs)
    assert n <= 128
    if n < 8:
        res = 0.0
        for x in xs:
            res += x
        return res
    r = list(xs[:8])
    i = 8
    while i < n - n % 8:
        for j in range(8):
            r[j] += xs[i + j]
        i += 8
    res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
    while i < n:
        res += xs[i]
        i += 1
    return res


def sumsq(xs):
    return psum([x * x for x in xs])


def norm(xs):
    """np.linalg.norm of a 1-D vector here: sqrt of an FMA chain x0*x0, fma(x1, x1, .), ..."""
    acc = xs[0] * xs[0]
    for x in xs[1:]:
        acc = fma(x, x, acc)
    return math.sqrt(acc)


def clip(xs, lo, hi):
    return [min(max(x, lo), hi) for x in xs]


def L(a):
    return [float(x) for x in a]


# ---------------------------------------------------------------------------------------------
# Per env: before(m, d) -> what step reads before simulating; after(m, d, a, b, dt) -> (obs,
# reward, terminated, info); obs(m, d).


def hopper_obs(m, d):
    return L(d.qpos[1:]) + clip(L(d.qvel), -10.0, 10.0)


def hopper_after(m, d, a, b, dt):
    xv = (float(d.qpos[0]) - b) / dt
    reward = (1.0 * xv + 1.0) - 1e-3 * sumsq(a)
    z, angle = float(d.qpos[1]), float(d.qpos[2])
    state = (L(d.qpos) + L(d.qvel))[2:]
    healthy = all(-100.0 < s < 100.0 for s in state) and 0.7 < z < math.inf and -0.2 < angle < 0.2
    return hopper_obs(m, d), reward, not healthy, {"x_position": float(d.qpos[0]), "x_velocity": xv}


def cheetah_obs(m, d):
    return L(d.qpos[1:]) + L(d.qvel)


def cheetah_after(m, d, a, b, dt):
    xv = (float(d.qpos[0]) - b) / dt
    fwd = 1.0 * xv
    ctrl = 0.1 * sumsq(a)
    info = {"x_position": float(d.qpos[0]), "x_velocity": xv, "reward_run": fwd, "reward_ctrl": -ctrl}
    return cheetah_obs(m, d), fwd - ctrl, False, info


def torso_xy(m, d):
    return L(d.xpos[1][:2])  # body 1 is "torso" (get_body_com reads data.xpos)


def ant_obs(m, d):
    return L(d.qpos[2:]) + L(d.qvel)


def ant_after(m, d, a, b, dt):
    x, y = torso_xy(m, d)
    xv, yv = (x - b[0]) / dt, (y - b[1]) / dt
    state = L(d.qpos) + L(d.qvel)
    healthy = all(math.isfinite(s) for s in state) and 0.2 <= state[2] <= 1.0
    ctrl = 0.5 * sumsq(a)
    reward = (xv + 1.0) - ctrl
    info = {"reward_forward": xv, "reward_ctrl": -ctrl, "reward_survive": 1.0, "x_position": x,
            "y_position": y, "distance_from_origin": norm([x, y]), "x_velocity": xv,
            "y_velocity": yv, "forward_reward": xv}
    return ant_obs(m, d), reward, not healthy, info


def mass_center(m, d):
    acc = [float(m.body_mass[0]) * float(v) for v in d.xipos[0]]
    for i in range(1, m.nbody):
        acc = [acc[j] + float(m.body_mass[i]) * float(d.xipos[i][j]) for j in range(3)]
    total = psum(L(m.body_mass))
    return [acc[0] / total, acc[1] / total]


def humanoid_obs(m, d):
    return (L(d.qpos[2:]) + L(d.qvel) + L(d.cinert.flat) + L(d.cvel.flat) + L(d.qfrc_actuator)
            + L(d.cfrc_ext.flat))


def humanoid_after(m, d, a, b, dt):
    x, y = mass_center(m, d)
    xv, yv = (x - b[0]) / dt, (y - b[1]) / dt
    ctrl = 0.1 * sumsq(L(d.ctrl))
    fwd = 1.25 * xv
    reward = (fwd + 5.0) - ctrl
    z = float(d.qpos[2])
    info = {"reward_linvel": fwd, "reward_quadctrl": -ctrl, "reward_alive": 5.0, "x_position": x,
            "y_position": y, "distance_from_origin": norm([x, y]), "x_velocity": xv,
            "y_velocity": yv, "forward_reward": fwd}
    return humanoid_obs(m, d), reward, not (1.0 < z < 2.0), info


def standup_after(m, d, a, b, dt):
    uph = (float(d.qpos[2]) - 0) / m.opt.timestep
    quad = 0.1 * sumsq(L(d.ctrl))
    impact = min(0.5e-6 * sumsq(L(d.cfrc_ext.flat)), 10)
    reward = uph - quad - impact + 1
    info = {"reward_linup": uph, "reward_quadctrl": -quad, "reward_impact": -impact}
    return humanoid_obs(m, d), reward, False, info


def swimmer_obs(m, d):
    return L(d.qpos[2:]) + L(d.qvel)


def swimmer_after(m, d, a, b, dt):
    x, y = float(d.qpos[0]), float(d.qpos[1])
    xv, yv = (x - b[0]) / dt, (y - b[1]) / dt
    fwd = 1.0 * xv
    ctrl = 1e-4 * sumsq(a)
    info = {"reward_fwd": fwd, "reward_ctrl": -ctrl, "x_position": x, "y_position": y,
            "distance_from_origin": norm([x, y]), "x_velocity": xv, "y_velocity": yv,
            "forward_reward": fwd}
    return swimmer_obs(m, d), fwd - ctrl, False, info


def ip_obs(m, d):
    return L(d.qpos) + L(d.qvel)


def ip_after(m, d, a, b, dt):
    ob = ip_obs(m, d)
    term = not all(math.isfinite(v) for v in ob) or abs(ob[1]) > 0.2
    return ob, 1.0, term, {}


def idp_obs(m, d):
    q = L(d.qpos)
    return ([q[0]] + [math.sin(v) for v in q[1:]] + [math.cos(v) for v in q[1:]]
            + clip(L(d.qvel), -10.0, 10.0) + clip(L(d.qfrc_constraint), -10.0, 10.0))


def idp_after(m, d, a, b, dt):
    x, _, y = L(d.site_xpos[0])
    dist = 0.01 * (x * x) + (y - 2) * (y - 2)
    v1, v2 = float(d.qvel[1]), float(d.qvel[2])
    vel = 1e-3 * (v1 * v1) + 5e-3 * (v2 * v2)
    return idp_obs(m, d), 10 - dist - vel, y <= 1, {}


def fingertip_minus_target(m, d):
    tip = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "fingertip")
    tgt = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "target")
    return [float(d.xpos[tip][j]) - float(d.xpos[tgt][j]) for j in range(3)]


def reacher_obs(m, d):
    q = L(d.qpos)
    return ([math.cos(q[0]), math.cos(q[1]), math.sin(q[0]), math.sin(q[1])] + q[2:]
            + L(d.qvel[:2]) + fingertip_minus_target(m, d))


def reacher_after(m, d, a, b, dt):
    dist = -norm(b)
    ctrl = -sumsq(a)
    return reacher_obs(m, d), dist + ctrl, False, {"reward_dist": dist, "reward_ctrl": ctrl}


ENVS = {
    # env id: (xml, frame_skip, obs, before, after)
    "Hopper-v4": ("hopper.xml", 4, hopper_obs, lambda m, d: float(d.qpos[0]), hopper_after),
    "HalfCheetah-v4": ("half_cheetah.xml", 5, cheetah_obs, lambda m, d: float(d.qpos[0]), cheetah_after),
    "Ant-v4": ("ant.xml", 5, ant_obs, torso_xy, ant_after),
    "Humanoid-v4": ("humanoid.xml", 5, humanoid_obs, mass_center, humanoid_after),
    "HumanoidStandup-v4": ("humanoidstandup.xml", 5, humanoid_obs, lambda m, d: None, standup_after),
    "Swimmer-v4": ("swimmer.xml", 4, swimmer_obs, lambda m, d: L(d.qpos[:2]), swimmer_after),
    "InvertedPendulum-v4": ("inverted_pendulum.xml", 2, ip_obs, lambda m, d: None, ip_after),
    "InvertedDoublePendulum-v4": ("inverted_double_pendulum.xml", 5, idp_obs, lambda m, d: None, idp_after),
    "Reacher-v4": ("reacher.xml", 2, reacher_obs, fingertip_minus_target, reacher_after),
}


def same(a, b):
    """Bitwise equality of JSON-ish values (floats compared as float64 bit patterns; -0.0 != 0.0)."""
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, dict) and isinstance(b, dict):
        return list(a) == list(b) and all(same(a[k], b[k]) for k in a)
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    return float(a).hex() == float(b).hex()


def check(path):
    with open(path) as f:
        lines = [json.loads(line) for line in f]
    header, steps = lines[0], lines[1:]
    xml, frame_skip, obs_fn, before_fn, after_fn = ENVS[header["env"]]
    m = mujoco.MjModel.from_xml_path(os.path.join(ASSETS, xml))
    d = mujoco.MjData(m)
    init = header["init"]
    d.qpos[:], d.qvel[:] = init["qpos"], init["qvel"]
    d.qacc_warmstart[:], d.time = init["qacc_warmstart"], init["time"]
    mujoco.mj_forward(m, d)
    if not same(obs_fn(m, d), header["obs0"]):
        return "obs0"
    dt = m.opt.timestep * frame_skip
    for s in steps:
        b = before_fn(m, d)
        a = s["action"]
        d.ctrl[:] = a
        mujoco.mj_step(m, d, nstep=frame_skip)
        mujoco.mj_rnePostConstraint(m, d)
        obs, reward, terminated, info = after_fn(m, d, a, b, dt)
        for key, mine in (("qpos", L(d.qpos)), ("qvel", L(d.qvel)), ("obs", obs), ("reward", reward),
                          ("terminated", bool(terminated)), ("info", info)):
            if not same(mine, s[key]):
                return f"step {s['t']}: {key}"
    return None


def main():
    global ASSETS
    import gymnasium.envs.mujoco as gm

    ASSETS = os.path.join(os.path.dirname(gm.__file__), "assets")
    mujoco.set_mju_user_warning(lambda msg: None)  # half_cheetah.xml's deprecated settotalmass
    folder = sys.argv[1] if len(sys.argv) > 1 else "tests/fixtures"
    prefixes = tuple(env.split("-")[0].lower() + "_" for env in ENVS)
    paths = sorted(p for p in glob.glob(os.path.join(folder, "*.jsonl"))
                   if os.path.basename(p).startswith(prefixes))
    failed = 0
    for p in paths:
        bad = check(p)
        print(f"{os.path.basename(p)}: {'ok' if bad is None else 'MISMATCH at ' + bad}", flush=True)
        failed += bad is not None
    print(f"{len(paths) - failed} passed, {failed} failed")
    return 1 if failed or not paths else 0


if __name__ == "__main__":
    sys.exit(main())

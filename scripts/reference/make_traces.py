"""Records Gymnasium 1.1.1 reference traces (JSON Lines) and checks that they replay.

MuJoCo v4 suite:
Each episode: a fresh `gymnasium.make(ID)` (default kwargs), `env.reset(seed=SEED)`, optionally
`set_state(qpos, qvel)`, then `env.step(action)` until terminated, truncated or a step cap. The
format is the one of the Walker2d traces (header line, then one line per step); see
tests/fixtures/REFERENCE_SUITE.md. After writing a file, the episode is replayed on a fresh
`MjData` set to the header's `init` (qpos, qvel, qacc_warmstart, time) with the recorded actions
(`ctrl = action; mj_step(nstep=frame_skip); mj_rnePostConstraint`) and every qpos/qvel must
match bit for bit, else the script fails.

Classic control (CartPole-v1, Acrobot-v1, MountainCar-v0, MountainCarContinuous-v0): the same
episode loop with `env.unwrapped.state` in place of qpos/qvel; see
tests/fixtures/REFERENCE_CLASSIC.md. Each file is replayed on a fresh env whose state is set to
the header's `init` (with its dtype) and every observation, reward and flag must match bit for bit.

Usage (from the repo root):
    py="$(scripts/reference/venv.sh)"
    nice -n 10 "$py" scripts/reference/make_traces.py --out tests/fixtures
    nice -n 10 "$py" scripts/reference/make_traces.py --out /tmp/t --only Hopper-v4
    nice -n 10 "$py" scripts/reference/make_traces.py --out tests/fixtures --only CartPole-v1
    nice -n 10 "$py" scripts/reference/make_traces.py --check-walker /work/shared/reference
"""

import argparse
import json
import os
import sys
import warnings

import gymnasium as gym
import mujoco
import numpy as np

GYMNASIUM = "1.1.1"
MUJOCO = "3.17.0"


# ---------------------------------------------------------------------------------------------
# Action patterns. Each is called as policy(env, t, rng) -> float32 array of shape (nu,), with
# env the unwrapped MujocoEnv (read only). Every action is float32, passed to Gymnasium as float64.


def random_uniform(low, high):
    """Uniform in [low, high] per dimension (bounds may exceed the action space)."""

    def policy(env, t, rng):
        return rng.uniform(low, high, size=env.model.nu).astype(np.float32)

    return policy


def zeros():
    def policy(env, t, rng):
        return np.zeros(env.model.nu, dtype=np.float32)

    return policy


def pd_hold(kp, kd, first_joint_qpos, first_joint_qvel):
    """PD on the actuated joints toward init_qpos: a = kp*(q0 - q) - kd*qd, clipped to the action
    space. Actuated joints are qpos[first_joint_qpos:], qvel[first_joint_qvel:]."""

    def policy(env, t, rng):
        q = env.data.qpos[first_joint_qpos:]
        qd = env.data.qvel[first_joint_qvel:]
        q0 = env.init_qpos[first_joint_qpos:]
        a = kp * (q0 - q) - kd * qd
        lo, hi = env.model.actuator_ctrlrange.T
        return np.clip(a, lo, hi).astype(np.float32)

    return policy


def lqr_gain(model, frame_skip, qpos0, Q, R, iters=5000, eps=1e-6):
    """Discrete LQR gain K (u = -K [qpos - qpos0; qvel]) for the control held over frame_skip
    mj_steps, linearised by central differences of one env step at qpos0, qvel = 0, ctrl = 0
    (own differences: mjd_transitionFD does not support RK4). Hinge/slide joints only (nq == nv)."""
    assert model.nq == model.nv
    nx, nu = 2 * model.nv, model.nu

    def step(x, u):
        data = mujoco.MjData(model)
        data.qpos[:], data.qvel[:] = x[: model.nq], x[model.nq :]
        data.qpos[:] += qpos0
        data.ctrl[:] = u
        mujoco.mj_step(model, data, nstep=frame_skip)
        return np.concatenate([data.qpos - qpos0, data.qvel])

    A, B = np.zeros((nx, nx)), np.zeros((nx, nu))
    for i in range(nx):
        d = np.zeros(nx)
        d[i] = eps
        A[:, i] = (step(d, np.zeros(nu)) - step(-d, np.zeros(nu))) / (2 * eps)
    for i in range(nu):
        d = np.zeros(nu)
        d[i] = eps
        B[:, i] = (step(np.zeros(nx), d) - step(np.zeros(nx), -d)) / (2 * eps)
    P = Q.copy()
    for _ in range(iters):
        K = np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
        P = Q + A.T @ P @ (A - B @ K)
    return K


def lqr(Qdiag, Rdiag):
    """LQR balance about the upright init_qpos; the gain is computed on the first call."""
    cache = {}

    def policy(env, t, rng):
        if "K" not in cache:
            cache["K"] = lqr_gain(
                env.model, env.frame_skip, env.init_qpos, np.diag(Qdiag), np.diag(Rdiag)
            )
        x = np.concatenate([env.data.qpos - env.init_qpos, env.data.qvel])
        a = -cache["K"] @ x
        lo, hi = env.model.actuator_ctrlrange.T
        return np.clip(a, lo, hi).astype(np.float32)

    return policy


def bisect(f, lo, hi, iters=60):
    """A root of f in [lo, hi], where f changes sign."""
    f_lo = f(lo)
    for _ in range(iters):
        mid = (lo + hi) / 2
        f_mid = f(mid)
        if (f_mid > 0) == (f_lo > 0):
            lo, f_lo = mid, f_mid
        else:
            hi = mid
    return (lo + hi) / 2


def humanoid_stance(model, knee=-0.1):
    """A standing equilibrium of Humanoid-v4: init_qpos with both knees at `knee`, both hip_y
    angles chosen so that the pitch residual of the inverse dynamics vanishes (the centre of mass
    over the feet) and the torso height so that the vertical residual vanishes (the feet carry the
    weight); ctrl0 is the control that holds it (least squares on the actuator moments)."""
    data = mujoco.MjData(model)

    def qpos_adr(name):
        return model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)]

    def inverse(q):
        data.qpos[:], data.qvel[:], data.qacc[:] = q, 0.0, 0.0
        mujoco.mj_inverse(model, data)
        return data.qfrc_inverse.copy()

    def pose(hip):
        q = data.qpos.copy()
        q[:] = model.qpos0
        for side in ("right", "left"):
            q[qpos_adr(side + "_knee")] = knee
            q[qpos_adr(side + "_hip_y")] = hip
        return q

    def on_feet(q):
        def vertical(z):
            qz = q.copy()
            qz[2] = z
            return inverse(qz)[2]

        zs = np.linspace(1.1, 1.45, 351)
        vals = [vertical(z) for z in zs]
        k = next(i for i in range(len(zs) - 1) if (vals[i] > 0) != (vals[i + 1] > 0))
        q = q.copy()
        q[2] = bisect(vertical, zs[k], zs[k + 1])
        return q

    hip = bisect(lambda h: inverse(on_feet(pose(h)))[4], -0.3, 0.1, iters=40)
    qeq = on_feet(pose(hip))
    qfrc = inverse(qeq)
    mujoco.mj_forward(model, data)
    moment = np.zeros((model.nu, model.nv))
    mujoco.mju_sparse2dense(moment, data.actuator_moment, data.moment_rownnz, data.moment_rowadr,
                            data.moment_colind)
    ctrl0 = np.linalg.lstsq(moment.T, qfrc, rcond=None)[0]
    return qeq, ctrl0


def free_lqr_gain(model, frame_skip, qeq, ctrl0, Q, R, eps=1e-4, iters=20000):
    """Discrete LQR gain (u = ctrl0 - K [dq; qvel], dq = qpos - qeq in the tangent space) from
    central differences of one env step at (qeq, 0, ctrl0). eps = 1e-4: with 1e-6 the Humanoid's
    PGS contact solution makes the differences too rough and the loop drifts off after ~400 steps."""
    nv, nu = model.nv, model.nu

    def step(x, u):
        data = mujoco.MjData(model)
        q = qeq.copy()
        mujoco.mj_integratePos(model, q, x[:nv], 1.0)
        data.qpos[:], data.qvel[:], data.ctrl[:] = q, x[nv:], u
        mujoco.mj_step(model, data, nstep=frame_skip)
        dq = np.zeros(nv)
        mujoco.mj_differentiatePos(model, dq, 1.0, qeq, data.qpos)
        return np.concatenate([dq, data.qvel])

    A, B = np.zeros((2 * nv, 2 * nv)), np.zeros((2 * nv, nu))
    for i in range(2 * nv):
        d = np.zeros(2 * nv)
        d[i] = eps
        A[:, i] = (step(d, ctrl0) - step(-d, ctrl0)) / (2 * eps)
    for i in range(nu):
        d = np.zeros(nu)
        d[i] = eps
        B[:, i] = (step(np.zeros(2 * nv), ctrl0 + d) - step(np.zeros(2 * nv), ctrl0 - d)) / (2 * eps)
    P = Q.copy()
    for _ in range(iters):
        K = np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
        P_next = Q + A.T @ P @ (A - B @ K)
        done = np.abs(P_next - P).max() < 1e-9 * np.abs(P).max()
        P = P_next
        if done:
            break
    return K


HUMANOID_STAND = {"knee": -0.1, "q_xy": 1.0, "q_z": 10.0, "q_rot": 100.0, "q_joints": 1.0,
                  "q_vel": 1.0, "r": 1.0, "fd_eps": 1e-4, "qvel_noise": 0.005, "noise_seed": 4073}


def humanoid_stand():
    """(set_state, policy) for Humanoid-v4: start at humanoid_stance's equilibrium with qvel ~
    U(-0.005, 0.005) and balance it with LQR. It stands to the 1000-step limit from such starts
    (6 of 6 noise seeds tried; with U(-0.01, 0.01) only about half do, and from the reset pose,
    0.1 m above the stance with straight knees, it falls within ~70 steps)."""
    p = HUMANOID_STAND
    cache = {}

    def solve(env):
        if "K" not in cache:
            m = env.model
            qeq, ctrl0 = humanoid_stance(m, p["knee"])
            Q = np.diag([p["q_xy"]] * 2 + [p["q_z"]] + [p["q_rot"]] * 3 + [p["q_joints"]] * (m.nv - 6)
                        + [p["q_vel"]] * m.nv)
            K = free_lqr_gain(m, env.frame_skip, qeq, ctrl0, Q, p["r"] * np.eye(m.nu), eps=p["fd_eps"])
            cache.update(qeq=qeq, ctrl0=ctrl0, K=K)
        return cache

    def set_state(env):
        c = solve(env)
        noise = np.random.default_rng(p["noise_seed"]).uniform(-p["qvel_noise"], p["qvel_noise"], env.model.nv)
        return c["qeq"], noise

    def policy(env, t, rng):
        c = solve(env)
        dq = np.zeros(env.model.nv)
        mujoco.mj_differentiatePos(env.model, dq, 1.0, c["qeq"], env.data.qpos)
        a = c["ctrl0"] - c["K"] @ np.concatenate([dq, env.data.qvel])
        lo, hi = env.model.actuator_ctrlrange.T
        return np.clip(a, lo, hi).astype(np.float32)

    return set_state, policy


# ---------------------------------------------------------------------------------------------
# Termination causes: which of the env's health conditions failed, on the state after the
# terminating step (the conditions are copied from the env's is_healthy / step).


def hopper_cause(env):
    # v5 envs keep their (possibly non-default) ranges; v4's are these defaults.
    lo_s, hi_s = getattr(env, "_healthy_state_range", (-100.0, 100.0))
    lo_z, hi_z = getattr(env, "_healthy_z_range", (0.7, float("inf")))
    lo_a, hi_a = getattr(env, "_healthy_angle_range", (-0.2, 0.2))
    z, angle = env.data.qpos[1:3]
    state = env.state_vector()[2:]
    causes = []
    if not np.all(np.logical_and(lo_s < state, state < hi_s)):
        causes.append("state")
    if not lo_z < z < hi_z:
        causes.append("z")
    if not lo_a < angle < hi_a:
        causes.append("angle")
    return "+".join(causes)


def walker2d_cause(env):
    lo_z, hi_z = getattr(env, "_healthy_z_range", (0.8, 2.0))
    lo_a, hi_a = getattr(env, "_healthy_angle_range", (-1.0, 1.0))
    z, angle = env.data.qpos[1:3]
    c = [n for n, ok in (("z", lo_z < z < hi_z), ("angle", lo_a < angle < hi_a)) if not ok]
    return "+".join(c)


def ant_cause(env):
    state = env.state_vector()
    if not np.isfinite(state).all():
        return "not_finite"
    return "z_low" if state[2] < 0.2 else "z_high"


def humanoid_cause(env):
    return "z_low" if env.data.qpos[2] <= 1.0 else "z_high"


def inverted_pendulum_cause(env):
    ob = np.concatenate([env.data.qpos, env.data.qvel])
    return "not_finite" if not np.isfinite(ob).all() else "angle"


def inverted_double_pendulum_cause(env):
    return "tip_y"  # site_xpos[0][2] <= 1


# ---------------------------------------------------------------------------------------------
# The suite: per env, (pattern, seed, pattern_params, policy, set_state or None, step cap or None).


def ep(pattern, seed, params, policy, set_state=None, cap=None, kwargs=None):
    return dict(pattern=pattern, seed=seed, params=params, policy=policy, set_state=set_state, cap=cap,
                kwargs=kwargs or {})


def uniform_ep(pattern, seed, bound, scale, cap=None, set_state=None, kwargs=None):
    lo, hi = -scale * bound, scale * bound
    params = {"action_seed": 2000 + seed, "low": lo, "high": hi}
    return ep(pattern, seed, params, random_uniform(lo, hi), set_state=set_state, cap=cap, kwargs=kwargs)


def suite():
    s = {}
    s["Hopper-v4"] = dict(
        cause=hopper_cause,
        episodes=[
            uniform_ep("random_uniform", 5, 1.0, 1.0),
            uniform_ep("random_uniform", 17, 1.0, 1.0),
            uniform_ep("out_of_range_uniform", 31, 1.0, 2.0),
            ep("pd_stance", 53, {"kp": 1.0, "kd": 0.05}, pd_hold(1.0, 0.05, 3, 3)),
            ep(
                "set_state_pd_stance",
                61,
                {"kp": 1.0, "kd": 0.05},
                pd_hold(1.0, 0.05, 3, 3),
                set_state=([0.0, 1.2, 0.05, -0.1, -0.2, 0.1], [0.3, -0.1, 0.2, 0.5, -0.5, 0.3]),
            ),
        ],
    )
    s["HalfCheetah-v4"] = dict(
        cause=None,
        episodes=[
            uniform_ep("random_uniform", 5, 1.0, 1.0),
            uniform_ep("out_of_range_uniform", 31, 1.0, 2.0, cap=200),
            uniform_ep(
                "set_state_random_uniform",
                61,
                1.0,
                1.0,
                cap=200,
                set_state=(
                    [0.0, 0.2, 2.5, 0.3, -0.4, 0.5, -0.3, 0.2, -0.1],
                    [1.0, -0.5, 3.0, 2.0, -2.0, 1.0, -1.0, 3.0, -3.0],
                ),
            ),
        ],
    )
    ant_q = [0.0, 0.0, 0.75, np.cos(0.1), np.sin(0.1), 0.0, 0.0, 0.3, 0.6, -0.3, -0.6, 0.3, -0.6, -0.3, 0.6]
    s["Ant-v4"] = dict(
        cause=ant_cause,
        episodes=[
            uniform_ep("random_uniform", 5, 1.0, 1.0),
            uniform_ep("out_of_range_uniform", 31, 1.0, 2.0, cap=300),
            uniform_ep(
                "set_state_random_uniform",
                61,
                1.0,
                1.0,
                cap=300,
                set_state=(ant_q, [0.5, -0.3, 1.0, 0.2, -0.1, 0.3] + [1.0, -1.0] * 4),
            ),
            uniform_ep(
                "set_state_falling_random_uniform",
                67,
                1.0,
                1.0,
                set_state=([0.0, 0.0, 1.3, 1.0, 0.0, 0.0, 0.0] + ant_q[7:], [0.0] * 14),
            ),
            # Full-range random actions make the Ant jump above z = 1 (within 50-550 steps in the
            # seeds tried); at half range this seed walks to the time limit.
            uniform_ep("half_range_uniform", 29, 1.0, 0.5),
        ],
    )
    hum_q_set = [0.1, -0.1, 1.35, np.cos(0.05), 0.0, np.sin(0.05), 0.0] + [0.05, -0.05, 0.1] + [0.0] * 14
    hum_v_set = [0.5, 0.0, -0.2, 0.1, -0.1, 0.2] + [0.3, -0.3] * 8 + [0.1]
    stand_state, stand_policy = humanoid_stand()
    s["Humanoid-v4"] = dict(
        cause=humanoid_cause,
        episodes=[
            uniform_ep("random_uniform", 5, 0.4, 1.0),
            uniform_ep("random_uniform", 17, 0.4, 1.0),
            uniform_ep("out_of_range_uniform", 31, 0.4, 2.0),
            uniform_ep("set_state_random_uniform", 61, 0.4, 1.0, set_state=(hum_q_set, hum_v_set)),
            ep("zeros", 53, {}, zeros()),
            # Stands to the time limit; capped at 600 steps (~4.4 MB) to keep the file small.
            ep("set_state_lqr_stand", 73, HUMANOID_STAND, stand_policy, set_state=stand_state, cap=600),
        ],
    )
    s["HumanoidStandup-v4"] = dict(
        cause=None,
        episodes=[
            uniform_ep("random_uniform", 5, 0.4, 1.0, cap=200),
            uniform_ep("out_of_range_uniform", 31, 0.4, 2.0, cap=100),
            uniform_ep(
                "set_state_random_uniform",
                61,
                0.4,
                1.0,
                cap=100,
                set_state=([0.0, 0.0, 0.2, np.cos(0.3), 0.0, np.sin(0.3), 0.0] + [0.0] * 17, [0.0] * 23),
            ),
        ],
    )
    s["Swimmer-v4"] = dict(
        cause=None,
        episodes=[
            uniform_ep("random_uniform", 5, 1.0, 1.0),
            uniform_ep("out_of_range_uniform", 31, 1.0, 2.0, cap=300),
            uniform_ep(
                "set_state_random_uniform",
                61,
                1.0,
                1.0,
                cap=300,
                set_state=([0.5, -0.5, 1.0, 0.8, -0.8], [0.2, 0.1, -0.5, 1.0, -1.0]),
            ),
        ],
    )
    s["InvertedPendulum-v4"] = dict(
        cause=inverted_pendulum_cause,
        episodes=[
            uniform_ep("random_uniform", 5, 3.0, 1.0),
            uniform_ep("random_uniform", 17, 3.0, 1.0),
            uniform_ep("out_of_range_uniform", 31, 3.0, 2.0),
            ep("lqr", 53, {"q": [1.0, 10.0, 0.1, 0.1], "r": [1.0]}, lqr([1.0, 10.0, 0.1, 0.1], [1.0])),
            ep(
                "set_state_lqr",
                61,
                {"q": [1.0, 10.0, 0.1, 0.1], "r": [1.0]},
                lqr([1.0, 10.0, 0.1, 0.1], [1.0]),
                set_state=([0.3, 0.1], [-0.2, 0.3]),
            ),
        ],
    )
    idp_q, idp_r = [1.0, 10.0, 10.0, 0.1, 0.1, 0.1], [1.0]
    s["InvertedDoublePendulum-v4"] = dict(
        cause=inverted_double_pendulum_cause,
        episodes=[
            uniform_ep("random_uniform", 5, 1.0, 1.0),
            uniform_ep("random_uniform", 17, 1.0, 1.0),
            uniform_ep("out_of_range_uniform", 31, 1.0, 2.0),
            ep("lqr", 53, {"q": idp_q, "r": idp_r}, lqr(idp_q, idp_r)),
            ep(
                "set_state_lqr",
                61,
                {"q": idp_q, "r": idp_r},
                lqr(idp_q, idp_r),
                set_state=([0.2, 0.05, -0.05], [0.0, 0.1, -0.1]),
            ),
        ],
    )
    s["Reacher-v4"] = dict(
        cause=None,
        episodes=[
            uniform_ep("random_uniform", 5, 1.0, 1.0),
            uniform_ep("random_uniform", 17, 1.0, 1.0),
            uniform_ep("out_of_range_uniform", 31, 1.0, 2.0),
            uniform_ep(
                "set_state_random_uniform",
                61,
                1.0,
                1.0,
                set_state=([2.0, -1.5, 0.1, -0.15], [1.0, -2.0, 0.0, 0.0]),
            ),
        ],
    )
    v5(s)  # first: the v5 envs take the v4 episodes at default arguments
    v4_kwargs(s)
    return s


def v4_kwargs(s):
    """One episode per v4 env that takes constructor arguments (Gymnasium's v4 classes of
    Walker2d, Hopper, HalfCheetah, Swimmer, Ant and Humanoid), every argument off its default,
    after the env's other episodes. Walker2d-v4's other traces are the shared reference set's
    seven, so its episode is number 07."""
    kwargs_eps = {
        "Walker2d-v4": (93, 1.0, dict(
            forward_reward_weight=2.0, ctrl_cost_weight=0.01, healthy_reward=0.5,
            terminate_when_unhealthy=False, healthy_z_range=(0.9, 1.9),
            healthy_angle_range=(-0.5, 0.5), reset_noise_scale=0.1,
            exclude_current_positions_from_observation=False)),
        "Hopper-v4": (95, 1.0, dict(
            forward_reward_weight=0.5, ctrl_cost_weight=0.1, healthy_reward=2.0,
            terminate_when_unhealthy=False, healthy_state_range=(-50.0, 50.0),
            healthy_z_range=(0.6, 3.0), healthy_angle_range=(-0.4, 0.4), reset_noise_scale=0.02,
            exclude_current_positions_from_observation=False)),
        "HalfCheetah-v4": (97, 1.0, dict(
            forward_reward_weight=2.0, ctrl_cost_weight=0.05, reset_noise_scale=0.2,
            exclude_current_positions_from_observation=False)),
        "Swimmer-v4": (99, 1.0, dict(
            forward_reward_weight=1.5, ctrl_cost_weight=1e-3, reset_noise_scale=0.05,
            exclude_current_positions_from_observation=False)),
        "Ant-v4": (101, 1.0, dict(
            ctrl_cost_weight=0.1, use_contact_forces=True, contact_cost_weight=1e-3,
            healthy_reward=0.5, terminate_when_unhealthy=False, healthy_z_range=(0.3, 0.9),
            contact_force_range=(-0.5, 0.5), reset_noise_scale=0.05,
            exclude_current_positions_from_observation=False)),
        "Humanoid-v4": (103, 0.4, dict(
            forward_reward_weight=1.0, ctrl_cost_weight=0.05, healthy_reward=2.0,
            terminate_when_unhealthy=False, healthy_z_range=(0.8, 2.1), reset_noise_scale=0.05,
            exclude_current_positions_from_observation=False)),
    }
    s["Walker2d-v4"] = dict(cause=walker2d_cause, episodes=[], first_index=7)
    for env_id, (seed, bound, kwargs) in kwargs_eps.items():
        s[env_id]["episodes"].append(
            uniform_ep("kwargs_random_uniform", seed, bound, 1.0, cap=300, kwargs=kwargs))


def v5(s):
    """The v5 envs at their default constructor arguments: the episodes of their v4 traces
    (same seeds, patterns and starts), so that each v5 file has a v4 twin, plus Walker2d-v5's
    own (v4's Walker2d traces come from the shared reference set) and Pusher-v5's, which has no
    v4 twin here (Gymnasium's Pusher-v4 refuses MuJoCo 3)."""
    s["Walker2d-v5"] = dict(
        cause=walker2d_cause,
        episodes=[
            uniform_ep("random_uniform", 5, 1.0, 1.0),
            uniform_ep("random_uniform", 17, 1.0, 1.0),
            uniform_ep("out_of_range_uniform", 31, 1.0, 2.0),
            ep(
                "set_state_pd_stance",
                61,
                {"kp": 1.0, "kd": 0.05},
                pd_hold(1.0, 0.05, 3, 3),
                set_state=([0.0, 1.25, 0.05, -0.1, -0.2, 0.1, 0.1, -0.2, 0.1],
                           [0.3, -0.1, 0.2, 0.5, -0.5, 0.3, -0.3, 0.5, -0.5]),
            ),
        ],
    )
    s["Pusher-v5"] = dict(
        cause=None,
        episodes=[
            uniform_ep("random_uniform", 5, 2.0, 1.0),
            uniform_ep("random_uniform", 17, 2.0, 1.0),
            uniform_ep("out_of_range_uniform", 31, 2.0, 2.0),
            uniform_ep(
                "set_state_random_uniform",
                61,
                2.0,
                1.0,
                set_state=([0.3, -0.2, 0.1, -0.5, 0.2, -0.3, 0.1, -0.25, 0.1, 0.0, 0.0],
                           [0.5, -0.5, 0.2, 0.3, -0.3, 0.1, -0.1, 0.0, 0.0, 0.0, 0.0]),
            ),
        ],
    )
    # Non-default constructor arguments: every argument of the two walkers but the model and
    # the camera, each off its default.
    s["Walker2d-v5"]["episodes"].append(
        uniform_ep(
            "kwargs_random_uniform",
            71,
            1.0,
            1.0,
            cap=300,
            kwargs=dict(
                frame_skip=2,
                forward_reward_weight=2.0,
                ctrl_cost_weight=0.01,
                healthy_reward=0.5,
                terminate_when_unhealthy=False,
                healthy_z_range=(0.9, 1.9),
                healthy_angle_range=(-0.5, 0.5),
                reset_noise_scale=0.1,
                exclude_current_positions_from_observation=False,
            ),
        )
    )
    hopper_v5 = [dict(e) for e in s["Hopper-v4"]["episodes"]]
    hopper_v5.append(
        uniform_ep(
            "kwargs_random_uniform",
            73,
            1.0,
            1.0,
            cap=300,
            kwargs=dict(
                frame_skip=5,
                forward_reward_weight=0.5,
                ctrl_cost_weight=0.1,
                healthy_reward=2.0,
                terminate_when_unhealthy=False,
                healthy_state_range=(-50.0, 50.0),
                healthy_z_range=(0.6, 3.0),
                healthy_angle_range=(-0.4, 0.4),
                reset_noise_scale=0.02,
                exclude_current_positions_from_observation=False,
            ),
        )
    )
    s["Hopper-v5"] = dict(cause=hopper_cause, episodes=hopper_v5)
    for v4 in ("HalfCheetah-v4", "Swimmer-v4", "InvertedPendulum-v4",
               "InvertedDoublePendulum-v4", "Reacher-v4", "Ant-v4", "Humanoid-v4",
               "HumanoidStandup-v4"):
        s[v4.replace("-v4", "-v5")] = dict(s[v4], episodes=list(s[v4]["episodes"]))
    # Non-default constructor arguments for the other nine, every argument but the model and
    # the camera off its default. The humanoids split the `include_*` flags between them, so
    # that each flag is off in one trace and the observation still has body dynamics.
    kwargs_eps = {
        "HalfCheetah-v5": (75, 1.0, dict(
            frame_skip=4, forward_reward_weight=2.0, ctrl_cost_weight=0.05,
            reset_noise_scale=0.2, exclude_current_positions_from_observation=False)),
        "Swimmer-v5": (77, 1.0, dict(
            frame_skip=5, forward_reward_weight=1.5, ctrl_cost_weight=1e-3,
            reset_noise_scale=0.05, exclude_current_positions_from_observation=False)),

        "Reacher-v5": (83, 1.0, dict(
            frame_skip=3, reward_dist_weight=2.0, reward_control_weight=0.5)),
        "Pusher-v5": (85, 2.0, dict(
            frame_skip=4, reward_near_weight=1.0, reward_dist_weight=0.5,
            reward_control_weight=0.2)),
        "Ant-v5": (87, 1.0, dict(
            frame_skip=4, forward_reward_weight=2.0, ctrl_cost_weight=0.1,
            contact_cost_weight=1e-3, healthy_reward=0.5, main_body="front_left_leg",
            terminate_when_unhealthy=False, healthy_z_range=(0.3, 0.9),
            contact_force_range=(-0.5, 0.5), reset_noise_scale=0.05,
            exclude_current_positions_from_observation=False,
            include_cfrc_ext_in_observation=False)),
        "Humanoid-v5": (89, 0.4, dict(
            frame_skip=4, forward_reward_weight=1.0, ctrl_cost_weight=0.05,
            contact_cost_weight=1e-6, contact_cost_range=(1e-3, 5.0), healthy_reward=2.0,
            terminate_when_unhealthy=False, healthy_z_range=(0.8, 2.1),
            reset_noise_scale=0.05, exclude_current_positions_from_observation=False,
            include_cinert_in_observation=False, include_qfrc_actuator_in_observation=False)),
        "HumanoidStandup-v5": (91, 0.4, dict(
            frame_skip=4, uph_cost_weight=2.0, ctrl_cost_weight=0.05, impact_cost_weight=1e-6,
            impact_cost_range=(1e-3, 2.0), reset_noise_scale=0.05,
            exclude_current_positions_from_observation=False,
            include_cvel_in_observation=False, include_cfrc_ext_in_observation=False)),
    }
    for env_id, (seed, bound, kwargs) in kwargs_eps.items():
        s[env_id]["episodes"].append(
            uniform_ep("kwargs_random_uniform", seed, bound, 1.0, cap=300, kwargs=kwargs))
    # The pendulums fall within a few random steps: balanced by LQR instead, so that the
    # arguments act over a long episode (the LQR gain is computed for the episode's frame_skip).
    ip_q, ip_r = [1.0, 10.0, 0.1, 0.1], [1.0]
    s["InvertedPendulum-v5"]["episodes"].append(
        ep("kwargs_lqr", 79, {"q": ip_q, "r": ip_r}, lqr(ip_q, ip_r), cap=300,
           kwargs=dict(frame_skip=3, reset_noise_scale=0.05)))
    idp_q, idp_r = [1.0, 10.0, 10.0, 0.1, 0.1, 0.1], [1.0]
    s["InvertedDoublePendulum-v5"]["episodes"].append(
        ep("kwargs_lqr", 81, {"q": idp_q, "r": idp_r}, lqr(idp_q, idp_r), cap=300,
           kwargs=dict(frame_skip=4, healthy_reward=5.0, reset_noise_scale=0.05)))


# ---------------------------------------------------------------------------------------------


def jsonable(v):
    if isinstance(v, np.ndarray):
        return [jsonable(x) for x in v.tolist()]
    if isinstance(v, (list, tuple)):
        return [jsonable(x) for x in v]
    if isinstance(v, dict):
        return {k: jsonable(x) for k, x in v.items()}
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v)
    return v


def dumps(obj):
    return json.dumps(jsonable(obj), separators=(",", ":"), allow_nan=False)


def reset_info_entry(env_id, set_state, reset_info):
    """The header's `reset_info`: the info `reset` returned, for the v5 envs (Gymnasium's v4
    classes return none), when the episode starts from the reset's state (not `set_state`)."""
    if not env_id.endswith("-v5") or set_state:
        return {}
    return {"reset_info": reset_info}


def record(env_id, spec, episode):
    # Constructor arguments other than the defaults (v5 envs), as `gymnasium.make` takes them.
    env = gym.make(env_id, **episode.get("kwargs", {}))
    u = env.unwrapped
    obs, reset_info = env.reset(seed=episode["seed"])
    # Copied now: Humanoid-v5's tendon arrays are views of MjData, which the steps overwrite.
    reset_info = {k: v.copy() if isinstance(v, np.ndarray) else v for k, v in reset_info.items()}
    set_state = episode["set_state"] is not None
    if set_state:
        chosen = episode["set_state"]
        chosen = chosen(u) if callable(chosen) else chosen
        qpos, qvel = (np.array(x, dtype=np.float64) for x in chosen)
        u.set_state(qpos, qvel)
        obs = u._get_obs()
    obs0 = obs
    init = {
        "qpos": u.data.qpos.copy(),
        "qvel": u.data.qvel.copy(),
        "qacc_warmstart": u.data.qacc_warmstart.copy(),
        "time": float(u.data.time),
        "set_state": set_state,
    }
    # The whole integration state right after reset: anything beyond qpos/qvel/qacc_warmstart/time
    # that is not at its mj_resetData value would have to go into `init` too.
    extra = integration_state_extra(u.model, u.data)
    if extra:
        raise SystemExit(f"{env_id}: state beyond init after reset: {extra}")
    policy = episode["policy"]
    rng = np.random.default_rng(episode["params"].get("action_seed", 2000 + episode["seed"]))
    steps = []
    end, cause = "capped", None
    t = 0
    while True:
        a32 = policy(u, t, rng)
        assert a32.dtype == np.float32 and a32.shape == (u.model.nu,)
        action = a32.astype(np.float64)
        obs, reward, terminated, truncated, info = env.step(action)
        # Humanoid-v5's tendon arrays are views of MjData, which the next step overwrites.
        info = {k: v.copy() if isinstance(v, np.ndarray) else v for k, v in info.items()}
        steps.append(
            {
                "t": t,
                "action": action,
                "obs": obs,
                "reward": reward,
                "terminated": terminated,
                "truncated": truncated,
                "info": info,
                "qpos": u.data.qpos.copy(),
                "qvel": u.data.qvel.copy(),
            }
        )
        t += 1
        if terminated or truncated:
            end = "terminated" if terminated else "truncated"
            if terminated:
                cause = spec["cause"](u)
            break
        if episode["cap"] is not None and t >= episode["cap"]:
            break
    header = {
        "env": env_id,
        "gymnasium": GYMNASIUM,
        "mujoco": MUJOCO,
        "seed": episode["seed"],
        "pattern": episode["pattern"],
        "pattern_params": episode["params"],
        "kwargs": episode.get("kwargs", {}),
        **reset_info_entry(env_id, set_state, reset_info),
        "init": init,
        "obs0": obs0,
        "n_steps": len(steps),
        "end": end,
        "termination_cause": cause,
    }
    env.close()
    return header, steps, u.fullpath, u.frame_skip


def integration_state_extra(model, data):
    """Fields of mjSTATE_INTEGRATION other than time/qpos/qvel/qacc_warmstart that differ from a
    freshly made MjData (act, mocap, userdata, qfrc_applied, xfrc_applied, eq_active, ctrl)."""
    fresh = mujoco.MjData(model)
    out = []
    for name in ["act", "ctrl", "qfrc_applied", "xfrc_applied", "mocap_pos", "mocap_quat", "userdata", "eq_active"]:
        a, b = getattr(data, name), getattr(fresh, name)
        if a.size and not np.array_equal(a, b):
            out.append(name)
    return out


def replay(xml_path, frame_skip, header, steps, forward=True):
    """Replays the episode on a fresh MjData set to `init`; returns the first mismatching step or
    None. Checks qpos and qvel bit for bit (float64 bit patterns). `forward`: call mj_forward after
    setting the state, as set_state does (mj_step does not need it for qpos/qvel)."""
    model = mujoco.MjModel.from_xml_path(xml_path)
    data = mujoco.MjData(model)
    init = header["init"]
    data.qpos[:] = init["qpos"]
    data.qvel[:] = init["qvel"]
    data.qacc_warmstart[:] = init["qacc_warmstart"]
    data.time = init["time"]
    if forward:
        mujoco.mj_forward(model, data)
    for s in steps:
        data.ctrl[:] = s["action"]
        mujoco.mj_step(model, data, nstep=frame_skip)
        mujoco.mj_rnePostConstraint(model, data)
        if data.qpos.tobytes() != np.asarray(s["qpos"]).tobytes() or data.qvel.tobytes() != np.asarray(
            s["qvel"]
        ).tobytes():
            return s["t"]
    return None


def file_name(env_id, index, pattern, seed):
    """`hopper_00_...` for Hopper-v4 (and the classic envs), `hopper_v5_00_...` for Hopper-v5."""
    name, version = env_id.split("-")
    short = name.lower() if version != "v5" else f"{name.lower()}_v5"
    return f"{short}_{index:02d}_{pattern}_seed{seed}.jsonl"


def write(path, header, steps):
    lines = [dumps(header)] + [dumps(s) for s in steps]
    for line in lines:
        # Every float round-trips: parsing the line and writing it again gives the same text.
        assert dumps(json.loads(line)) == line, line[:80]
    text = "".join(line + "\n" for line in lines)
    with open(path, "w") as f:
        f.write(text)
    return len(text)


def run_env(env_id, spec, out):
    rows = []
    for i, episode in enumerate(spec["episodes"], start=spec.get("first_index", 0)):
        header, steps, xml, frame_skip = record(env_id, spec, episode)
        name = file_name(env_id, i, episode["pattern"], episode["seed"])
        path = os.path.join(out, name)
        size = write(path, header, steps)
        # Replayed from the file as written, as a parity test would read it.
        with open(path) as f:
            parsed = [json.loads(line) for line in f]
        for forward in (True, False):
            bad = replay(xml, frame_skip, parsed[0], parsed[1:], forward=forward)
            if bad is not None:
                raise SystemExit(f"{name}: replay from init (mj_forward after init: {forward}) "
                                 f"differs at step {bad}")
        rows.append((name, header["n_steps"], header["end"], header["termination_cause"], size))
        print(f"{name}: {header['n_steps']} steps, {header['end']}, cause {header['termination_cause']}, "
              f"{size} bytes, replay bitwise ok (with and without mj_forward after init)", flush=True)
    return rows


def check_walker(ref_dir):
    """Regenerates the first four Walker2d traces (random/out-of-range uniform) with this script's
    conventions and compares them byte for byte with the existing files."""
    spec = {"cause": None, "episodes": []}
    for i, (pattern, seed, scale) in enumerate(
        [("random_uniform", 5, 1.0), ("random_uniform", 17, 1.0), ("random_uniform", 29, 1.0),
         ("out_of_range_uniform", 31, 2.0)]
    ):
        spec["cause"] = walker2d_cause
        episode = uniform_ep(pattern, seed, 1.0, scale)
        header, steps, _, _ = record("Walker2d-v4", spec, episode)
        name = file_name("Walker2d-v4", i, pattern, seed)
        mine = dumps(header) + "\n" + "".join(dumps(s) + "\n" for s in steps)
        theirs = open(os.path.join(ref_dir, name)).read()
        print(f"{name}: {'identical' if mine == theirs else 'DIFFERENT'}")
        if mine != theirs:
            raise SystemExit(1)


# ---------------------------------------------------------------------------------------------
# Classic control. A policy is called as policy(env, t, rng) with env the unwrapped env (read
# only) and returns the action as Gymnasium takes it: a Python int for the Discrete envs, a
# float32 array of shape (1,) for MountainCarContinuous-v0 (passed to Gymnasium as float64).


def random_discrete(n):
    def policy(env, t, rng):
        return int(rng.integers(n))

    return policy


def random_box(low, high):
    def policy(env, t, rng):
        return rng.uniform(low, high, size=1).astype(np.float32)

    return policy


def pump(index, forward, backward):
    """Energy pumping: `forward` while state[index] >= 0, else `backward` (the cars' velocity,
    Acrobot's second joint speed)."""

    def policy(env, t, rng):
        return forward if env.state[index] >= 0 else backward

    return policy


def box(value):
    return np.array([value], dtype=np.float32)


CARTPOLE_PD = {"x": 0.1, "x_dot": 0.2, "theta": 10.0, "theta_dot": 2.0}


def cartpole_pd(gains):
    """Push right (1) when the weighted sum of the state is positive: balances to the limit."""
    w = np.array([gains["x"], gains["x_dot"], gains["theta"], gains["theta_dot"]])

    def policy(env, t, rng):
        return int(w @ np.asarray(env.state) > 0)

    return policy


def cartpole_cause(env):
    x, _, theta, _ = env.state
    return "x" if abs(x) > env.x_threshold else "theta"


def goal_cause(env):
    return "goal"


def classic_ep(pattern, seed, params, policy, set_state=None, cap=None, kwargs=None):
    params = {"action_seed": 3000 + seed, **params}
    return ep(pattern, seed, params, policy, set_state=set_state, cap=cap, kwargs=kwargs)


def classic_suite():
    s = {}
    s["CartPole-v1"] = dict(
        cause=cartpole_cause,
        episodes=[
            classic_ep("random", 5, {}, random_discrete(2)),
            classic_ep("random", 17, {}, random_discrete(2)),
            classic_ep("set_state_random", 61, {}, random_discrete(2), set_state=[1.5, 0.8, 0.1, -0.4]),
            classic_ep("pd_balance", 53, CARTPOLE_PD, cartpole_pd(CARTPOLE_PD)),
        ],
    )
    s["Acrobot-v1"] = dict(
        cause=lambda env: "height",
        episodes=[
            classic_ep("random", 5, {}, random_discrete(3), cap=300),
            # Fast enough to hit both velocity bounds and to wrap both angles.
            classic_ep("set_state_random", 61, {}, random_discrete(3), set_state=[0.3, -3.1, 12.5, -28.2],
                       cap=300),
            classic_ep("pump", 53, {"index": 3}, pump(3, 2, 0)),
        ],
    )
    s["MountainCar-v0"] = dict(
        cause=goal_cause,
        episodes=[
            classic_ep("random", 5, {}, random_discrete(3)),
            classic_ep("pump", 53, {"index": 1}, pump(1, 2, 0)),
            # Into the left wall: the position is clipped and the velocity zeroed.
            classic_ep("set_state_pump", 61, {"index": 1}, pump(1, 2, 0), set_state=[-1.1, -0.05]),
        ],
    )
    s["MountainCarContinuous-v0"] = dict(
        cause=goal_cause,
        episodes=[
            classic_ep("random_uniform", 5, {"low": -1.0, "high": 1.0}, random_box(-1.0, 1.0), cap=300),
            classic_ep("out_of_range_uniform", 31, {"low": -3.0, "high": 3.0}, random_box(-3.0, 3.0),
                       cap=300),
            classic_ep("pump", 53, {"index": 1, "force": 1.0}, pump(1, box(1.0), box(-1.0))),
            # Clipped (out-of-range) pumping into the left wall and up to the goal.
            classic_ep("set_state_pump", 61, {"index": 1, "force": 2.0}, pump(1, box(2.0), box(-2.0)),
                       set_state=[-1.15, -0.06]),
        ],
    )
    # Constructor arguments off their defaults, one episode per env that takes any (Acrobot
    # takes none). Pendulum-v1's other traces are the shared reference set's four, in their own
    # format, so its episode is number 04.
    s["CartPole-v1"]["episodes"].append(
        classic_ep("kwargs_random", 71, {}, random_discrete(2), kwargs=dict(sutton_barto_reward=True)))
    s["MountainCar-v0"]["episodes"].append(
        classic_ep("kwargs_pump", 73, {"index": 1}, pump(1, 2, 0), kwargs=dict(goal_velocity=0.05)))
    s["MountainCarContinuous-v0"]["episodes"].append(
        classic_ep("kwargs_pump", 75, {"index": 1, "force": 1.0}, pump(1, box(1.0), box(-1.0)),
                   kwargs=dict(goal_velocity=0.065)))
    s["Pendulum-v1"] = dict(
        cause=None,
        first_index=4,
        episodes=[classic_ep("kwargs_random_uniform", 77, {"low": -2.0, "high": 2.0},
                             random_box(-2.0, 2.0), kwargs=dict(g=9.81))],
    )
    return s


def classic_obs(env):
    """The observation of env's current state, as its reset and step build it."""
    if hasattr(env, "_get_ob"):  # Acrobot
        return env._get_ob()
    if hasattr(env, "_get_obs"):  # Pendulum
        return env._get_obs()
    return np.array(env.state, dtype=np.float32)


def classic_action(env, a):
    """The action as passed to Gymnasium: an int, or a float32 array as float64."""
    if isinstance(env.action_space, gym.spaces.Discrete):
        assert isinstance(a, int)
        return a
    assert a.dtype == np.float32 and a.shape == (1,)
    return a.astype(np.float64)


def record_classic(env_id, spec, episode):
    env = gym.make(env_id, **episode.get("kwargs", {}))
    u = env.unwrapped
    obs, _ = env.reset(seed=episode["seed"])
    set_state = episode["set_state"] is not None
    if set_state:
        u.state = np.array(episode["set_state"], dtype=np.float64)
        obs = classic_obs(u)
    # The dtype matters: Acrobot's reset state is float32 (its observation takes float32 cos/sin),
    # MountainCarContinuous's first step from a float64 state is computed in float64.
    state = np.asarray(u.state)
    obs0 = obs
    init = {"state": state.astype(np.float64), "dtype": str(state.dtype), "set_state": set_state}
    rng = np.random.default_rng(episode["params"]["action_seed"])
    steps = []
    end, cause = "capped", None
    t = 0
    while True:
        action = classic_action(u, episode["policy"](u, t, rng))
        obs, reward, terminated, truncated, info = env.step(action)
        # A Python float (Pendulum's is NumPy's float64, a subclass, of the same value).
        assert obs.dtype == np.float32 and type(reward) in (float, np.float64)
        steps.append(
            {
                "t": t,
                "action": action,
                "obs": obs,
                "reward": reward,
                "terminated": terminated,
                "truncated": truncated,
                "state": np.asarray(u.state, dtype=np.float64),
            }
        )
        t += 1
        if terminated or truncated:
            end = "terminated" if terminated else "truncated"
            if terminated:
                cause = spec["cause"](u)
            break
        if episode["cap"] is not None and t >= episode["cap"]:
            break
    header = {
        "env": env_id,
        "gymnasium": GYMNASIUM,
        "numpy": np.__version__,
        "seed": episode["seed"],
        "pattern": episode["pattern"],
        "pattern_params": episode["params"],
        "kwargs": episode.get("kwargs", {}),
        "init": init,
        "obs0": obs0,
        "n_steps": len(steps),
        "end": end,
        "termination_cause": cause,
    }
    env.close()
    return header, steps


def replay_classic(header, steps):
    """Replays the episode on a fresh env whose state is set to `init` (with its dtype) after
    reset; returns the first step (or "obs0") whose observation, reward, flags or state differ
    in any bit, else None."""
    env = gym.make(header["env"], **header.get("kwargs", {}))
    u = env.unwrapped
    env.reset(seed=header["seed"])
    init = header["init"]
    u.state = np.array(init["state"], dtype=init["dtype"])
    if classic_obs(u).tobytes() != np.array(header["obs0"], dtype=np.float32).tobytes():
        return "obs0"
    for s in steps:
        a = s["action"]
        action = a if isinstance(a, int) else np.array(a, dtype=np.float64)
        obs, reward, terminated, truncated, _ = env.step(action)
        same = (
            obs.tobytes() == np.array(s["obs"], dtype=np.float32).tobytes()
            and float(reward).hex() == float(s["reward"]).hex()
            and (terminated, truncated) == (s["terminated"], s["truncated"])
            and np.asarray(u.state, dtype=np.float64).tobytes() == np.array(s["state"]).tobytes()
        )
        if not same:
            return s["t"]
    env.close()
    return None


def run_classic(env_id, spec, out):
    rows = []
    for i, episode in enumerate(spec["episodes"], start=spec.get("first_index", 0)):
        header, steps = record_classic(env_id, spec, episode)
        name = file_name(env_id, i, episode["pattern"], episode["seed"])
        path = os.path.join(out, name)
        size = write(path, header, steps)
        with open(path) as f:
            parsed = [json.loads(line) for line in f]
        bad = replay_classic(parsed[0], parsed[1:])
        if bad is not None:
            raise SystemExit(f"{name}: replay from init differs at step {bad}")
        rows.append((name, header["n_steps"], header["end"], header["termination_cause"], size))
        print(f"{name}: {header['n_steps']} steps, {header['end']}, cause {header['termination_cause']}, "
              f"{size} bytes, replay bitwise ok", flush=True)
    return rows


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="tests/fixtures", help="folder the .jsonl files go to")
    p.add_argument("--only", action="append", help="record only this env id (repeatable)")
    p.add_argument("--check-walker", metavar="DIR", help="compare with DIR's walker2d_0[0-3] traces")
    args = p.parse_args()
    warnings.filterwarnings("ignore")  # v4 deprecation notices
    # MuJoCo's warnings (half_cheetah.xml's deprecated settotalmass) to stderr, not MUJOCO_LOG.TXT.
    mujoco.set_mju_user_warning(lambda msg: print(f"mujoco warning: {msg}", file=sys.stderr))
    if gym.__version__ != GYMNASIUM or mujoco.__version__ != MUJOCO:
        raise SystemExit(f"need gymnasium {GYMNASIUM} and mujoco {MUJOCO}, have {gym.__version__} "
                         f"and {mujoco.__version__} (use scripts/reference/venv.sh)")
    if args.check_walker:
        check_walker(args.check_walker)
        return
    os.makedirs(args.out, exist_ok=True)
    total = 0
    suites = [(suite(), run_env), (classic_suite(), run_classic)]
    for env_id, spec, run in [(i, spec, run) for s, run in suites for i, spec in s.items()]:
        if args.only and env_id not in args.only:
            continue
        total += sum(r[4] for r in run(env_id, spec, args.out))
    print(f"total {total} bytes")


if __name__ == "__main__":
    sys.exit(main())

"""cinder's Gymnasium worker: one env made by `gymnasium.make`, driven by cinder (src/envs/gymnasium.rs)
over this process's stdin and stdout.

Every message, both ways, is one byte (a request's op, a reply's status), a little-endian u32
payload length, then the payload. Numbers are little endian; observations, states and Box
actions are float64, discrete actions int64. A reply is b"K" (done) or b"E" with the Python
error as text; the worker ends when its stdin closes.
"""

import json
import os
import pickle
import signal
import struct
import sys
import time
import traceback


def main():
    # Ctrl-C and SIGTERM reach the whole process group: cinder stops at its next update and
    # still needs its envs then. A worker ends when cinder closes its stdin.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    # The protocol owns the original stdin and stdout: what the env prints goes to stderr, and
    # nothing it reads can swallow a request.
    requests = os.fdopen(os.dup(0), "rb")
    replies = os.fdopen(os.dup(1), "wb")
    os.dup2(os.open(os.devnull, os.O_RDONLY), 0)
    os.dup2(2, 1)

    def reply(status, payload=b""):
        replies.write(status + struct.pack("<I", len(payload)) + payload)
        replies.flush()

    worker = None
    while True:
        header = requests.read(5)
        if len(header) < 5:
            return
        op, size = header[:1], struct.unpack("<I", header[1:])[0]
        payload = requests.read(size)
        if len(payload) < size:
            return
        try:
            if op == b"I":
                worker = Worker(json.loads(payload, object_hook=special_floats))
                reply(b"K", json.dumps(worker.describe()).encode())
            else:
                reply(b"K", worker.handle(op, payload))
        except BaseException as e:  # SystemExit too: the env does not end the worker
            reply(b"E", describe_error(e).encode())


def special_floats(obj):
    """JSON has no infinities or NaN: cinder sends them as {"__float__": "inf"}."""
    if set(obj) == {"__float__"}:
        return float(obj["__float__"])
    return obj


def describe_error(e):
    """`Type: message (at file, line N, in function)`: the exception and its innermost frame
    outside this worker (none for the worker's own refusals)."""
    text = "".join(traceback.format_exception_only(type(e), e)).strip()
    frames = [f for f in traceback.extract_tb(e.__traceback__) if f.filename != "<string>"]
    if frames:
        last = frames[-1]
        text += f" (at {last.filename}, line {last.lineno}, in {last.name})"
    return text


class Worker:
    def __init__(self, request):
        import gymnasium
        import numpy

        self.np = numpy
        self.gymnasium = gymnasium
        kwargs = dict(request["kwargs"])
        if request.get("render"):
            kwargs["render_mode"] = "rgb_array"
        self.env = gymnasium.make(request["id"], **kwargs)

    def describe(self):
        """The env's spaces, time limit and frame rate, as cinder's EnvSpec needs them."""
        env = self.env
        spec = env.spec
        return {
            "observation": self.space(env.observation_space),
            "action": self.space(env.action_space),
            "max_episode_steps": spec.max_episode_steps if spec is not None else None,
            "render_fps": env.metadata.get("render_fps"),
            "versions": {
                "python": sys.version.split()[0],
                "gymnasium": self.gymnasium.__version__,
            },
        }

    def space(self, space):
        spaces, np = self.gymnasium.spaces, self.np
        if isinstance(space, spaces.Box):
            return {
                "kind": "box",
                "shape": list(space.shape),
                # repr: exact, and JSON has no infinities
                "low": [repr(float(x)) for x in np.asarray(space.low, dtype=np.float64).ravel()],
                "high": [repr(float(x)) for x in np.asarray(space.high, dtype=np.float64).ravel()],
            }
        if isinstance(space, spaces.Discrete):
            return {"kind": "discrete", "n": int(space.n), "start": int(space.start)}
        if isinstance(space, spaces.MultiDiscrete):
            return {
                "kind": "multi_discrete",
                "nvec": [int(x) for x in space.nvec.ravel()],
                "start": [int(x) for x in space.start.ravel()],
            }
        return {"kind": "other", "repr": str(space)}

    def floats(self, values):
        return self.np.asarray(values, dtype=self.np.float64).ravel().tobytes()

    def action(self, payload):
        space, np = self.env.action_space, self.np
        if isinstance(space, self.gymnasium.spaces.Discrete):
            return int(struct.unpack("<q", payload)[0])
        if isinstance(space, self.gymnasium.spaces.MultiDiscrete):
            values = np.frombuffer(payload, dtype="<i8").reshape(space.nvec.shape)
            return values.astype(space.dtype)
        # Box actions as float64, as the reference traces step Gymnasium's envs.
        return np.frombuffer(payload, dtype="<f8").reshape(space.shape).copy()

    def handle(self, op, payload):
        if op == b"R":
            seed = struct.unpack("<Q", payload[1:])[0] if payload[:1] == b"\x01" else None
            obs, _ = self.env.reset(seed=seed)
            return self.floats(obs)
        if op == b"S":
            obs, reward, terminated, truncated, _ = self.env.step(self.action(payload))
            return struct.pack("<dBB", float(reward), bool(terminated), bool(truncated)) + self.floats(obs)
        if op == b"T":
            return self.floats(self.physical_state())
        if op == b"P":
            return self.pickled()
        if op == b"L":
            self.env = pickle.loads(payload)
            return b""
        if op == b"B":
            return struct.pack("<d", self.time_steps(struct.unpack("<Q", payload)[0]))
        if op == b"F":
            frame = self.np.ascontiguousarray(self.env.render(), dtype=self.np.uint8)
            if frame.ndim != 3 or frame.shape[2] != 3:
                raise ValueError(f"render() returned an array of shape {frame.shape}, not (H, W, 3)")
            return struct.pack("<II", frame.shape[0], frame.shape[1]) + frame.tobytes()
        raise ValueError(f"unknown request {op!r}")

    def pickled(self):
        """The whole env (wrappers, time limit, random stream) as pickle bytes, unless pickling
        would lose its state: an EzPickle env (Box2D's, MuJoCo's) pickles only its constructor
        arguments, and unpickles as a fresh env."""
        unwrapped = self.env.unwrapped
        if isinstance(unwrapped, self.gymnasium.utils.EzPickle):
            raise TypeError(
                f"{type(unwrapped).__name__} pickles as a fresh env made from its constructor "
                "arguments (gymnasium.utils.EzPickle), not as its current state"
            )
        return pickle.dumps(self.env)

    def time_steps(self, n):
        """Seconds `n` steps of `action_space.sample()` actions (drawn first) take here, in
        Python: the env's own cost, without cinder's. Resets are not timed."""
        space = self.env.action_space
        space.seed(0)
        actions = [space.sample() for _ in range(n)]
        self.env.reset(seed=0)
        elapsed = 0.0
        for action in actions:
            start = time.perf_counter()
            _, _, terminated, truncated, _ = self.env.step(action)
            elapsed += time.perf_counter() - start
            if terminated or truncated:
                self.env.reset()
        return elapsed

    def physical_state(self):
        """What Gymnasium's own envs hold as their state: MuJoCo's qpos and qvel, a classic
        env's `state`; nothing for an env that keeps neither."""
        u = self.env.unwrapped
        data = getattr(u, "data", None)
        if data is not None and hasattr(data, "qpos") and hasattr(data, "qvel"):
            return self.np.concatenate([data.qpos, data.qvel])
        state = getattr(u, "state", None)
        try:
            return self.np.asarray(state, dtype=self.np.float64).ravel() if state is not None else []
        except (TypeError, ValueError):
            return []


main()

"""Runs an ONNX policy exported by `cinder export` in onnxruntime on the observations of a
JSON file ({"obs": [[...], ...], "actions": [[...], ...]}, cinder's own actions for them) and
checks that the two agree to within float32 rounding. For a discrete policy the file also holds
cinder's "logits" (compared to within the tolerance), its actions are compared exactly, and
"masks" (if present) are fed to the graph's `action_mask` input. Prints one line; exits 1 on a
mismatch.

Usage: python scripts/onnx/run_onnx.py POLICY.onnx CASES.json [--tolerance 1e-5]
"""

import argparse
import json
import sys

import numpy as np
import onnxruntime as ort


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("model")
    parser.add_argument("cases")
    parser.add_argument("--tolerance", type=float, default=1e-5)
    args = parser.parse_args()

    with open(args.cases) as f:
        cases = json.load(f)
    obs = np.asarray(cases["obs"], dtype=np.float64)

    session = ort.InferenceSession(args.model, providers=["CPUExecutionProvider"])
    inputs = {i.name: i.type for i in session.get_inputs()}
    outputs = {o.name: o.type for o in session.get_outputs()}
    assert inputs.get("obs") == "tensor(double)", inputs
    feed = {"obs": obs}
    if "masks" in cases:
        assert inputs.get("action_mask") == "tensor(bool)", inputs
        feed["action_mask"] = np.asarray(cases["masks"], dtype=bool)
    else:
        assert set(inputs) == {"obs"}, inputs

    if "logits" not in cases:
        assert outputs == {"action": "tensor(float)"}, outputs
        got = session.run(["action"], feed)[0]
        worst, diff = relative_difference(got, np.asarray(cases["actions"], dtype=np.float32))
        what = "actions"
    else:
        assert outputs == {"logits": "tensor(float)", "action": "tensor(int64)"}, outputs
        logits, actions = session.run(["logits", "action"], feed)
        want = np.asarray(cases["actions"], dtype=np.int64)
        if not np.array_equal(actions, want):
            rows = np.nonzero((actions != want).any(axis=1))[0]
            print(f"run_onnx: int64 actions differ in rows {rows[:10].tolist()}", file=sys.stderr)
            return 1
        worst, diff = relative_difference(logits, np.asarray(cases["logits"], dtype=np.float32))
        what = "logits (actions equal)"
    print(f"onnxruntime {ort.__version__}: {obs.shape[0]} observations, "
          f"max |onnx - cinder| = {diff:.3g} (relative {worst:.3g}) in {what}")
    if worst > args.tolerance:
        print(f"run_onnx: {what} differ by more than {args.tolerance}", file=sys.stderr)
        return 1
    return 0


def relative_difference(got: np.ndarray, want: np.ndarray) -> tuple[float, float]:
    """The largest |got - want| / max(1, |want|), and the largest |got - want|."""
    assert got.shape == want.shape, (got.shape, want.shape)
    diff = np.abs(got - want)
    return float((diff / np.maximum(1.0, np.abs(want))).max()), float(diff.max())


if __name__ == "__main__":
    sys.exit(main())

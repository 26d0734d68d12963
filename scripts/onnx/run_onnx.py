"""Runs an ONNX policy exported by `cinder export` in onnxruntime on the observations of a
JSON file ({"obs": [[...], ...], "actions": [[...], ...]}, cinder's own actions for them) and
checks that the two agree to within float32 rounding. Prints one line; exits 1 on a mismatch.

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
    want = np.asarray(cases["actions"], dtype=np.float32)

    session = ort.InferenceSession(args.model, providers=["CPUExecutionProvider"])
    (inp,), (out,) = session.get_inputs(), session.get_outputs()
    assert (inp.name, inp.type) == ("obs", "tensor(double)"), (inp.name, inp.type)
    assert (out.name, out.type) == ("action", "tensor(float)"), (out.name, out.type)
    assert inp.shape[1] == obs.shape[1] and out.shape[1] == want.shape[1], (inp.shape, out.shape)
    got = session.run(["action"], {"obs": obs})[0]

    diff = np.abs(got - want)
    scale = np.maximum(1.0, np.abs(want))
    worst = float((diff / scale).max())
    print(f"onnxruntime {ort.__version__}: {obs.shape[0]} observations, "
          f"max |onnx - cinder| = {float(diff.max()):.3g} (relative {worst:.3g})")
    if worst > args.tolerance:
        print(f"run_onnx: actions differ by more than {args.tolerance}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

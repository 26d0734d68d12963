"""Reads the TensorBoard event file of a cinder run directory with TensorBoard's own reader
(EventAccumulator) and checks that its scalars are exactly the run's train.csv and eval.csv:
every non-empty cell of train.csv is `train/<column>` at its row's env_steps, every row of
eval.csv is `eval/return_mean` and `eval/return_std`, each value the CSV's rounded to float32
(TensorBoard's simple_value), and nothing else. Prints one line; exits 1 on any difference.

Usage: python scripts/tensorboard/read_events.py RUN_DIR
"""

import csv
import glob
import os
import sys

import numpy as np
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator


def expected(run_dir: str) -> dict:
    """(tag, step) -> float32 value, from the CSV logs."""
    want = {}
    with open(os.path.join(run_dir, "train.csv")) as f:
        for row in csv.DictReader(f):
            step = int(row.pop("env_steps"))
            for name, cell in row.items():
                if cell != "":
                    want[(f"train/{name}", step)] = float(np.float32(float(cell)))
    with open(os.path.join(run_dir, "eval.csv")) as f:
        for row in csv.DictReader(f):
            step = int(row["env_steps"])
            for name in ("return_mean", "return_std"):
                want[(f"eval/{name}", step)] = float(np.float32(float(row[name])))
    return want


def main() -> int:
    (run_dir,) = sys.argv[1:]
    (path,) = glob.glob(os.path.join(run_dir, "events.out.tfevents.*"))
    # size_guidance 0: keep every scalar (the default samples 10 000 per tag).
    acc = EventAccumulator(path, size_guidance={"scalars": 0})
    acc.Reload()
    got, duplicates = {}, []
    for tag in acc.Tags()["scalars"]:
        for event in acc.Scalars(tag):
            if (tag, event.step) in got:
                duplicates.append((tag, event.step))
            got[(tag, event.step)] = event.value
    want = expected(run_dir)
    problems = [f"twice in the events: {d}" for d in duplicates]
    problems += [f"missing from the events: {k} = {v}" for k, v in want.items() if k not in got]
    problems += [f"not in the CSVs: {k} = {v}" for k, v in got.items() if k not in want]
    problems += [
        f"{k}: events {got[k]!r}, CSV {v!r}" for k, v in want.items() if k in got and got[k] != v
    ]
    tags = len({tag for tag, _ in want})
    print(f"tensorboard EventAccumulator: {len(got)} scalars in {tags} tags, "
          f"{len(problems)} differences from train.csv and eval.csv")
    for p in problems[:20]:
        print(p)
    return 1 if problems or not want else 0


if __name__ == "__main__":
    sys.exit(main())

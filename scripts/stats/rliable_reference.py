"""rliable's own statistics of a fixed score matrix, to check cinder::stats against.

    "$(scripts/reference/venv.sh)" scripts/stats/rliable_reference.py CASE.json

CASE.json holds `x` and `y` (runs x tasks score matrices), `taus` (thresholds of a
performance profile), `reps` and `seed`. Prints JSON: `points` (aggregate IQM, mean, median,
optimality gap of x; probability of improvement of x over y; x's profile at taus) and
`intervals` (their 95 % percentile intervals, [low, high], by rliable's stratified bootstrap
with `reps` repetitions; rliable draws from numpy's global generator, seeded here).
"""

import json
import sys

import numpy as np
from rliable import library as rly
from rliable import metrics


def main(path: str) -> None:
    with open(path) as f:
        case = json.load(f)
    x, y = np.array(case["x"], dtype=float), np.array(case["y"], dtype=float)
    taus, reps = np.array(case["taus"], dtype=float), int(case["reps"])
    np.random.seed(case["seed"])
    aggregates = {
        "iqm": metrics.aggregate_iqm,
        "mean": metrics.aggregate_mean,
        "median": metrics.aggregate_median,
        "optimality_gap": metrics.aggregate_optimality_gap,
    }
    points, intervals = {}, {}
    for name, func in aggregates.items():
        point, interval = rly.get_interval_estimates(
            {"x": x}, lambda s, func=func: np.array([func(s)]), reps=reps)
        points[name] = float(point["x"][0])
        intervals[name] = [float(interval["x"][0][0]), float(interval["x"][1][0])]
    point, interval = rly.get_interval_estimates(
        {"xy": [x, y]}, metrics.probability_of_improvement, reps=reps)
    points["probability_of_improvement"] = float(point["xy"])
    intervals["probability_of_improvement"] = [float(v) for v in interval["xy"].ravel()]
    profiles, bands = rly.create_performance_profile({"x": x}, taus, reps=reps)
    points["profile"] = [float(v) for v in profiles["x"]]
    intervals["profile"] = [[float(lo), float(hi)] for lo, hi in zip(*bands["x"])]
    json.dump({"points": points, "intervals": intervals}, sys.stdout)


if __name__ == "__main__":
    main(sys.argv[1])

"""airis-study's statistics (the verdict rule) against rliable and scipy.

Runs the `stats_check` example (built by `cargo test`; AIRIS_STATS_BIN names it) on
random scores and compares: the IQM and the probability of improvement exactly, their
stratified bootstrap intervals to within 15% of the interval's width (the two use
different random streams), Welch's interval, the TOST interval and the slope test to
1e-6. Skipped where rliable is not installed, unless AIRIS_REQUIRE_RLIABLE=1 (CI).
"""

import json
import os
import subprocess

import numpy as np
import pytest

REQUIRE = os.environ.get("AIRIS_REQUIRE_RLIABLE") == "1"
BIN = os.environ.get("AIRIS_STATS_BIN", "target/debug/examples/stats_check")


def _rliable():
    try:
        from rliable import library as rly
        from rliable import metrics
    except ImportError:
        if REQUIRE:
            raise
        pytest.skip("rliable is not installed")
    return rly, metrics


def _run(payload):
    if not os.path.exists(BIN):
        if REQUIRE:
            raise FileNotFoundError(BIN)
        pytest.skip(f"{BIN} not built")
    out = subprocess.run([BIN], input=json.dumps(payload), capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


@pytest.mark.parametrize("runs_x,runs_y,tasks", [(10, 10, 1), (7, 12, 3)])
def test_rust_statistics_match_rliable_and_scipy(runs_x, runs_y, tasks):
    rly, metrics = _rliable()
    import scipy.stats

    rng = np.random.default_rng(runs_x * 100 + tasks)
    x = rng.normal(10.0, 2.0, size=(runs_x, tasks))
    y = rng.normal(9.0, 3.0, size=(runs_y, tasks))
    y[0, 0] = x[0, 0]  # one tie
    tx = np.repeat([16.0, 36.0, 64.0, 100.0, 144.0], 3)
    ty = 4.0 + 0.07 * tx + rng.normal(0.0, 0.8, size=tx.size)
    reps = 3000
    got = _run(
        {
            "x": x.tolist(),
            "y": y.tolist(),
            "reps": reps,
            "seed": 3,
            "margin": 2.0,
            "trend_x": tx.tolist(),
            "trend_y": ty.tolist(),
        }
    )
    # Point estimates: exactly rliable's.
    assert got["iqm_x"] == pytest.approx(metrics.aggregate_iqm(x), abs=1e-12)
    assert got["iqm_y"] == pytest.approx(metrics.aggregate_iqm(y), abs=1e-12)
    assert got["poi"] == pytest.approx(metrics.probability_of_improvement(x, y), abs=1e-12)
    # Stratified bootstrap percentile intervals.
    _, ci = rly.get_interval_estimates({"x": x}, lambda s: np.array([metrics.aggregate_iqm(s)]), reps=reps)
    lo, hi = ci["x"][:, 0]
    width = hi - lo
    assert abs(got["iqm_x_ci"][1] - lo) < 0.15 * width and abs(got["iqm_x_ci"][2] - hi) < 0.15 * width
    pair = {"xy": [x, y]}
    poi_f = lambda a, b: np.array([metrics.probability_of_improvement(a, b)])  # noqa: E731
    _, ci = rly.get_interval_estimates(pair, poi_f, reps=reps)
    lo, hi = ci["xy"][:, 0]
    width = hi - lo
    assert abs(got["poi_ci"][1] - lo) < 0.15 * width and abs(got["poi_ci"][2] - hi) < 0.15 * width
    # Welch's interval and TOST (the 90% Welch interval) against scipy.
    a, b = x[:, 0], y[:, 0]
    for key, level in [("welch95", 0.95), ("tost90", 0.90)]:
        ref = scipy.stats.ttest_ind(a, b, equal_var=False).confidence_interval(confidence_level=level)
        assert got[key][1] == pytest.approx(ref.low, abs=1e-6)
        assert got[key][2] == pytest.approx(ref.high, abs=1e-6)
    assert got["equivalent"] == (got["tost90"][1] > -2.0 and got["tost90"][2] < 2.0)
    # The slope test against scipy's linregress.
    lr = scipy.stats.linregress(tx, ty)
    half = scipy.stats.t.ppf(0.975, tx.size - 2) * lr.stderr
    assert got["slope"][0] == pytest.approx(lr.slope, abs=1e-9)
    assert got["slope"][1] == pytest.approx(lr.slope - half, abs=1e-6)
    assert got["slope"][2] == pytest.approx(lr.slope + half, abs=1e-6)

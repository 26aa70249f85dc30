"""A sweep on a local Dask cluster (distributed.LocalCluster, worker processes on this
machine's loopback) through the Python API, against `rolltyre sweep` on the same runs."""

from __future__ import annotations

import csv

import rolltyre
from conftest import need, run_cli, rust_e

SPEEDS = [40.0, 60.0, 80.0]


def summary_fields(s):
    """sweep.csv's numeric columns 5–17 (all but real_time_factor), as the CLI prints them."""
    nine = [
        s["static_load_n"],
        s["static_hub_height_m"],
        s["fz_n"]["mean"],
        s["fz_n"]["rms_fluctuation"],
        s["fx_n"]["mean"],
        s["fx_n"]["rms_fluctuation"],
        s["my_nm"]["mean"],
        s["peak_contact_force_n"],
        s["mean_contact_length_m"],
        s["rolling_resistance_coefficient"],
        s["newton_iterations_mean"],
    ]
    return [rust_e(x, 9) for x in nine] + [str(s["newton_iterations_max"]), rust_e(s["momentum_check_rel"], 3)]


def test_a_sweep_on_a_local_dask_cluster_equals_the_cli_sweep(cli, tmp_path):
    distributed = need("distributed")
    args = ["sweep", "--speed-kmh", "40:80:3", "--set", "duration_s=0.02", "--set", "output.plots=false", "--jobs", "2", "-o", "sw"]
    code, _, err = run_cli(cli, args, tmp_path)
    assert code == 0, err
    with open(tmp_path / "sw" / "sweep.csv", newline="") as f:
        rows = list(csv.reader(f))[1:]
    assert [float(r[1]) for r in rows] == SPEEDS
    scenarios = [{"speed_kmh": v, "duration_s": 0.02, "output.plots": False} for v in SPEEDS]
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            futures = client.map(rolltyre.simulate, scenarios)
            results = client.gather(futures)
    for row, r in zip(rows, results):
        assert isinstance(r, rolltyre.Result) and r.summary["speed_kmh"] == float(row[1])
        assert row[3] == "ok"
        assert summary_fields(r.summary) == row[4:17], row[0]

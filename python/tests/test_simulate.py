"""rolltyre.simulate against `rolltyre simulate` on the same scenario (the printed digits)."""

from __future__ import annotations

import json
import pickle
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import rolltyre
from conftest import ROOT, cli_error, need, run_cli, rust_e

# A short run of the default scenario (class C road, 60 km/h, 3.5 kN), at another speed.
SHORT = {"duration_s": 0.02, "output.plots": False, "speed_kmh": 80}
SHORT_SETS = ["--set", "duration_s=0.02", "--set", "output.plots=false", "--set", "speed_kmh=80"]


def hub_csv_text(r: rolltyre.Result) -> str:
    """hub.csv as the CLI prints it (src/output/hub.rs), from the Python arrays."""
    lines = [",".join(rolltyre.HUB_COLUMNS)]
    for i in range(len(r)):
        w = r.wrench[i]
        fields = [f"{r.t_s[i]:.9f}"] + [rust_e(x, 9) for x in w]
        fields += [rust_e(r.contact_force_n[i], 9), rust_e(r.contact_length_m[i], 6)]
        fields += [str(r.points_in_contact[i]), str(r.newton_iterations[i]), rust_e(r.fz_momentum_n[i], 9)]
        lines.append(",".join(fields))
    return "\n".join(lines) + "\n"


TIMING = ("wall_time_s", "real_time_factor")


def test_simulate_equals_the_cli_run_to_the_printed_digits(cli, tmp_path):
    code, _, err = run_cli(cli, ["simulate", *SHORT_SETS, "-o", "out"], tmp_path)
    assert code == 0, err
    r = rolltyre.simulate(SHORT)
    got, want = hub_csv_text(r), (tmp_path / "out" / "hub.csv").read_text()
    assert len(r) == 400, f"{len(r)} steps, expected 0.02 s × 20 kHz = 400"
    if got != want:
        g, w = got.splitlines(), want.splitlines()
        bad = next(i for i in range(min(len(g), len(w))) if g[i] != w[i]) if g[: len(w)] != w[: len(g)] else min(len(g), len(w))
        pytest.fail(f"hub.csv differs from the CLI's at line {bad + 1}:\n got      {g[bad] if bad < len(g) else '<none>'}\n expected {w[bad] if bad < len(w) else '<none>'}")
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    for k in TIMING:
        summary.pop(k)
        r.summary.pop(k)
    assert r.summary == summary
    assert r.scenario_toml == (tmp_path / "out" / "scenario.toml").read_text()


def test_dotted_and_nested_keys_are_the_same_scenario():
    a = rolltyre.simulate({"duration_s": 0.005, "output": {"plots": False}, "contact": {"window_deg": 30.0}})
    b = rolltyre.simulate({"duration_s": 0.005, "output.plots": False, "contact.window_deg": 30.0})
    assert a.scenario_toml == b.scenario_toml
    assert np.array_equal(a.wrench, b.wrench)
    assert a.summary["contact_points"] < rolltyre.simulate({"duration_s": 0.005, "output.plots": False}).summary["contact_points"]


def test_none_removes_a_key_so_that_the_hub_height_can_replace_the_load(cli, tmp_path):
    h = 0.2975
    r = rolltyre.simulate({"duration_s": 0.005, "load_n": None, "hub_height_m": h})
    assert r.summary["static_hub_height_m"] == h
    # With both keys the scenario is refused, with the CLI's message.
    code, _, err = run_cli(cli, ["simulate", "--set", f"hub_height_m={h}", "-o", "o"], tmp_path)
    assert code == 2
    with pytest.raises(ValueError) as e:
        rolltyre.simulate({"hub_height_m": h})
    assert str(e.value) == cli_error(err)


@pytest.mark.parametrize(
    "py, sets",
    [
        ({"speed_kmh": -5}, ["speed_kmh=-5"]),
        ({"contact.bogus_key": 1}, ["contact.bogus_key=1"]),
        ({"road": "no-such-road.csv"}, ["road=no-such-road.csv"]),
        ({"contact": {"exponent": 7.0}}, ["contact.exponent=7.0"]),
        ({"tyre": "no-such-tyre"}, ["tyre=no-such-tyre"]),
    ],
)
def test_bad_input_raises_value_error_with_the_cli_message(cli, tmp_path, py, sets):
    args = ["simulate"]
    for s in sets:
        args += ["--set", s]
    code, _, err = run_cli(cli, [*args, "-o", "o"], tmp_path)
    assert code == 2, err
    with pytest.raises(ValueError) as e:
        rolltyre.simulate(py)
    assert str(e.value) == cli_error(err)
    assert "\n" not in str(e.value)


def test_a_scenario_file_and_overrides_are_read_as_the_cli_reads_them(cli, tmp_path):
    (tmp_path / "s.toml").write_text('tyre = "ring-fe-foundation"\nspeed_kmh = 40.0\nload_n = 3000.0\nroad = "bump.road.toml"\nduration_s = 0.01\n[output]\nplots = false\n')
    (tmp_path / "bump.road.toml").write_text('spacing_m = 0.001\nlead_in_m = 1.0\n[[section]]\nkind = "cosine_bump"\nheight_m = 0.001\nlength_m = 0.05\n[[section]]\nkind = "flat"\nlength_m = 2.0\n')
    code, _, err = run_cli(cli, ["simulate", "s.toml", "--set", "contact.window_deg=30", "-o", "out"], tmp_path)
    assert code == 0, err
    r = rolltyre.simulate(tmp_path / "s.toml", {"contact.window_deg": 30})
    assert hub_csv_text(r) == (tmp_path / "out" / "hub.csv").read_text()
    # An error in the file names the file and the line, as the CLI's does.
    (tmp_path / "bad.toml").write_text('tyre = "ring-fe-foundation"\nspeed_kmh = "fast"\n')
    code, _, err = run_cli(cli, ["simulate", "bad.toml", "-o", "o2"], tmp_path)
    assert code == 2
    with pytest.raises(ValueError) as e:
        rolltyre.simulate(str(tmp_path / "bad.toml"))
    assert str(e.value).replace(str(tmp_path) + "/", "") == cli_error(err)


def test_numerical_failure_raises_solver_error_with_the_finished_steps(cli, tmp_path):
    road = {"spacing_m": 0.005, "lead_in_m": 1.0, "section": [{"kind": "step", "height_m": 0.4}, {"kind": "flat", "length_m": 3.0}]}
    sets = ["--set", 'road={spacing_m=0.005, lead_in_m=1.0, section=[{kind="step", height_m=0.4}, {kind="flat", length_m=3.0}]}']
    sets += ["--set", "speed_kmh=20", "--set", "duration_s=0.3", "--set", "output.plots=false"]
    code, _, err = run_cli(cli, ["simulate", *sets, "-o", "out"], tmp_path)
    assert code == 1, err
    with pytest.raises(rolltyre.SolverError) as e:
        rolltyre.simulate({"road": road, "speed_kmh": 20, "duration_s": 0.3, "output.plots": False})
    assert isinstance(e.value, RuntimeError)
    assert str(e.value) == cli_error(err)
    partial = e.value.result
    assert partial is not None and len(partial) == partial.summary["steps"] > 0
    assert hub_csv_text(partial) == (tmp_path / "out" / "hub.csv").read_text()
    assert "contact-point displacement" in partial.summary["stopped_by"]


def test_a_road_from_arrays_is_the_same_road_as_its_csv_file(tmp_path):
    s = np.arange(0.0, 3.0, 0.002)
    h = np.where((s > 0.5) & (s < 0.55), 0.001 * 0.5 * (1 - np.cos(2 * np.pi * (s - 0.5) / 0.05)), 0.0)
    with open(tmp_path / "bump.csv", "w") as f:
        f.write("s_m,height_m\n")
        for a, b in zip(s, h):
            f.write(f"{float(a)!r},{float(b)!r}\n")
    sc = {"duration_s": 0.1, "speed_kmh": 30, "output.plots": False}
    a = rolltyre.simulate({**sc, "road": rolltyre.Road.from_profile(s, h)})
    b = rolltyre.simulate({**sc, "road": str(tmp_path / "bump.csv")})
    assert np.array_equal(a.wrench, b.wrench) and np.array_equal(a.contact_force_n, b.contact_force_n)
    # The bump passes: the vertical force changes (a flat road keeps it static).
    assert a.summary["fz_n"]["rms_fluctuation"] > 1.0, a.summary["fz_n"]
    with pytest.raises(ValueError, match="Road.from_profile.csv"):
        rolltyre.Road.from_profile([0.0, 2.0, 1.0], [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="samples"):
        rolltyre.Road.from_profile([0.0, 1.0], [0.0])


def test_to_pandas_has_the_hub_csv_columns(cli, tmp_path):
    pd = need("pandas")
    code, _, err = run_cli(cli, ["simulate", *SHORT_SETS, "-o", "out"], tmp_path)
    assert code == 0, err
    df = rolltyre.simulate(SHORT).to_pandas()
    ref = pd.read_csv(tmp_path / "out" / "hub.csv")
    assert list(df.columns) == list(ref.columns)
    # Equal to the CLI's printed digits (9 significant; contact length 6).
    for c in ref.columns:
        scale = np.maximum(np.abs(ref[c].to_numpy(dtype=float)), 1e-300)
        tol = 1e-6 if c == "contact_length_m" else 1e-9
        err_rel = np.abs(df[c].to_numpy(dtype=float) - ref[c].to_numpy(dtype=float)) / scale
        assert err_rel.max() <= tol, f"{c}: worst relative difference {err_rel.max():.3e}"


def test_a_result_pickles():
    r = rolltyre.simulate({"duration_s": 0.002})
    back = pickle.loads(pickle.dumps(r))
    assert np.array_equal(back.wrench, r.wrench) and back.summary == r.summary


def test_runs_release_the_gil():
    """With the switch interval made huge, another Python thread only runs while the run
    itself gives the GIL up: the main thread must get to set its flag between two of the
    run's progress calls (each of which holds the GIL)."""
    first, flag = threading.Event(), threading.Event()
    seen = []

    def progress(t):
        if not first.is_set():
            first.set()
        else:
            seen.append(flag.is_set())

    out = {}
    old = sys.getswitchinterval()
    sys.setswitchinterval(100.0)
    try:
        th = threading.Thread(target=lambda: out.setdefault("r", rolltyre.simulate({"duration_s": 0.2, "output.plots": False}, progress=progress)))
        th.start()
        assert first.wait(600), "the run never called progress"
        flag.set()
        th.join(600)
    finally:
        sys.setswitchinterval(old)
    assert "r" in out and any(seen), f"the main thread never ran during the run ({len(seen)} progress calls after the first)"


CHILD = r"""
import sys, rolltyre
def progress(t, said=[]):
    if not said:
        said.append(1)
        print("running", flush=True)
try:
    rolltyre.simulate({"duration_s": 100.0, "speed_kmh": 1.0, "output.plots": False}, progress=progress)
except KeyboardInterrupt:
    print("KeyboardInterrupt", flush=True)
    sys.exit(3)
print("finished", flush=True)
"""


def test_ctrl_c_raises_keyboard_interrupt():
    p = subprocess.Popen([sys.executable, "-c", CHILD], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = p.stdout.readline()
        if line.strip() != "running":
            p.wait(600)
            pytest.fail(f"child said {line!r}, exit {p.returncode}: {p.stderr.read()}")
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=600)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 3 and out.strip() == "KeyboardInterrupt", f"exit {p.returncode}: {out!r} {err!r}"


def test_the_package_ships_type_stubs():
    pkg = ROOT / "python" / "rolltyre"
    assert (pkg / "py.typed").exists() and (pkg / "_native.pyi").exists()
    import rolltyre._native as nat

    stub = (pkg / "_native.pyi").read_text()
    for name in ["simulate", "campbell", "frf", "modal_base", "road_profile_csv", "default_scenario", "scenario_sections"]:
        assert hasattr(nat, name) and f"def {name}(" in stub, name

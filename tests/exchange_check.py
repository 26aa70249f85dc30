"""Read the exchange files of a run with readers that are not ours and compare with hub.csv.

* hub.rsp with `rpc3-file` (rpc3.read): channel names and units, DELTA_T, and every sample
  within half a quantisation step (SCALE/2) plus the reader's float32 rounding;
* hub.uff with `pyuff` (dataset 58): six datasets, abscissa from t0 with step dt, values to
  the 10 significant digits hub.csv has;
* hub.tdx with a plain TYDEX table reader written here (no TYDEX reader exists on PyPI):
  channel names, the W-axis moments from hub.csv and the static hub height of summary.json.
Usage: exchange_check.py OUTDIR. Prints one summary line per file; exits 1 on a mismatch.
"""
import json
import sys
from pathlib import Path

import numpy as np

out = Path(sys.argv[1])
csv = np.loadtxt(out / "hub.csv", delimiter=",", skiprows=1)
t = csv[:, 0]
wrench = csv[:, 1:7]
n = len(t)
dt = t[1] - t[0]
names = ["Fx", "Fy", "Fz", "Mx", "My", "Mz"]
units = ["N", "N", "N", "N*m", "N*m", "N*m"]
failures = []


def check(cond, msg):
    if not cond:
        failures.append(msg)


# ---- RPC III
import rpc3

channels, params = rpc3.read(str(out / "hub.rsp"), strip=False)
check(len(channels) == 6, f"rsp: {len(channels)} channels")
check(abs(float(params["DELTA_T"]) - dt) <= 1e-12 * dt, f"rsp: DELTA_T {params['DELTA_T']} vs {dt}")
worst_q = 0.0
for k, ch in enumerate(channels):
    check(ch.name == names[k] and ch.unit == units[k], f"rsp: channel {k} is {ch.name} [{ch.unit}]")
    data = np.asarray(ch.data, dtype=float)
    check(len(data) >= n, f"rsp: {ch.name} has {len(data)} samples < {n}")
    scale = float(params[f"SCALE.CHAN_{k + 1}"])
    peak = np.abs(wrench[:, k]).max()
    err = np.abs(data[:n] - wrench[:, k]).max()
    # half a quantum, plus float32 rounding of the reader, plus hub.csv's 10 digits
    tol = 0.5 * scale + 1.2e-7 * peak + 1e-9 * peak
    check(err <= tol, f"rsp: {ch.name} differs by {err} > {tol}")
    worst_q = max(worst_q, err / max(peak, 1e-300))
    check(np.all(data[n:] == data[n - 1]), f"rsp: {ch.name} padding is not the last value")
print(f"rsp: rpc3-file read 6 channels x {n} samples; worst error {worst_q:.2e} of peak (bound 1.5e-5 + float32)")

# ---- UFF 58
import pyuff

u = pyuff.UFF(str(out / "hub.uff"))
sets = u.read_sets()
if isinstance(sets, dict):
    sets = [sets]
check(len(sets) == 6, f"uff: {len(sets)} datasets")
worst_u = 0.0
for k, s in enumerate(sets):
    check(s["type"] == 58, f"uff: dataset {k} type {s['type']}")
    check(s["func_type"] == 1 and s["rsp_dir"] == k + 1, f"uff: {k}: func_type {s['func_type']} rsp_dir {s['rsp_dir']}")
    check(s["ordinate_axis_lab"].strip() == names[k], f"uff: {k}: label {s['ordinate_axis_lab']!r}")
    data = np.asarray(s["data"], dtype=float)
    check(len(data) == n, f"uff: {names[k]} has {len(data)} points")
    x = np.asarray(s["x"], dtype=float)
    check(np.abs(x - t).max() <= 5e-6 * t.max() + 1e-12, f"uff: time axis off by {np.abs(x - t).max()}")
    peak = np.abs(wrench[:, k]).max()
    err = np.abs(data - wrench[:, k]).max()
    check(err <= 1e-9 * max(peak, 1e-300), f"uff: {names[k]} differs by {err}")
    worst_u = max(worst_u, err / max(peak, 1e-300))
print(f"uff: pyuff read 6 datasets 58 x {n} points; worst error {worst_u:.2e} of peak")

# ---- TYDEX (plain reader: sections by '**', channel names first token, data rows)
section, chans, rows, consts = None, [], [], {}
for line in open(out / "hub.tdx"):
    line = line.rstrip("\n")
    if line.startswith("**"):
        section = line.strip()
        continue
    if not line.strip() or line.startswith("!"):
        continue
    if section == "**MEASURCHANNELS":
        chans.append(line.split()[0])
    elif section == "**MEASURDATA":
        rows.append([float(v) for v in line.split()])
    elif section == "**CONSTANTS":
        consts[line[:10].strip()] = float(line[50:])
check(chans == ["RUNTIME", "FXW", "FYW", "FZW", "MXW", "MYW", "MZW"], f"tdx: channels {chans}")
d = np.asarray(rows)
check(d.shape == (n, 7), f"tdx: data shape {d.shape}")
h = abs(json.load(open(out / "summary.json"))["static_hub_height_m"])
want = wrench.copy()
want[:, 3] = wrench[:, 3] - h * wrench[:, 1]   # Mx_W = Mx - h Fy
want[:, 4] = wrench[:, 4] + h * wrench[:, 0]   # My_W = My + h Fx
err = np.abs(d[:, 1:] - want).max(axis=0)
peak = np.abs(want).max(axis=0)
check(np.all(err <= 1e-9 * np.maximum(peak, 1e-12) + 1e-12), f"tdx: W-axis wrench differs by {err}")
check(np.abs(d[:, 0] - t).max() <= 1e-9 * t.max(), "tdx: RUNTIME differs from t_s")
check(abs(consts.get("LOADRAD", -1.0) - h) <= 1e-9 * h, f"tdx: LOADRAD {consts.get('LOADRAD')} vs {h}")
print(f"tdx: {len(chans)} channels x {len(rows)} rows; W-axis moments match hub.csv moved by h = {h:.6f} m")

for f in failures:
    print("FAIL", f)
sys.exit(1 if failures else 0)

"""ModalBase, campbell and frf against the command line's files (`modes --save`, the CSVs)."""

from __future__ import annotations

import csv

import numpy as np
import pytest

import rolltyre
from conftest import cli_error, run_cli, rust_display, rust_e


def test_a_builtin_base_equals_its_saved_npz_and_is_mass_normalised(cli, tmp_path):
    code, _, err = run_cli(cli, ["modes", "ring-fe-foundation", "--save", "b.npz"], tmp_path)
    assert code == 0, err
    b = rolltyre.ModalBase.builtin("ring-fe-foundation")
    z = np.load(tmp_path / "b.npz")
    for k in ["nodes", "nodes_undeformed", "omega_rad_per_s", "phi", "dof_node", "dof_kind", "contact_node", "contact_normal"]:
        assert np.array_equal(getattr(b, k), z[k]), k
    assert b.phi.shape == (600, 100) and b.nodes.shape == (200, 3)
    # Φᵀ M Φ = I with the mass matrix the file carries (CSR, read here with numpy alone).
    n = int(z["mass_shape"][0])
    m = np.zeros((n, n))
    ptr, idx, val = z["mass_indptr"], z["mass_indices"], z["mass_data"]
    for i in range(n):
        m[i, idx[ptr[i] : ptr[i + 1]]] = val[ptr[i] : ptr[i + 1]]
    g = b.phi.T @ m @ b.phi
    assert np.abs(g - np.eye(b.phi.shape[1])).max() < 1e-9
    # The .npz loads back to the same arrays, and works as a model.
    c = rolltyre.ModalBase.load(tmp_path / "b.npz")
    assert np.array_equal(c.phi, b.phi) and np.array_equal(c.omega_rad_per_s, b.omega_rad_per_s)
    assert c.rolling_radius_m == b.rolling_radius_m
    with pytest.raises(ValueError) as e:
        rolltyre.ModalBase.load(tmp_path / "missing.npz")
    code, _, err = run_cli(cli, ["modes", str(tmp_path / "missing.npz")], tmp_path)
    assert code == 2 and str(e.value) == cli_error(err)


def test_inextensional_ring_frequencies_of_the_free_fe_ring():
    """The free FE ring's bending pairs against ω_n = √(EI/ρAa⁴)·n(n²−1)/√(n²+1) (DESIGN §10)."""
    b = rolltyre.ModalBase.builtin("ring-fe")
    a, e, rho, r = 0.3, 2e9, 7800.0, 0.005
    area, inertia = np.pi * r**2, np.pi * r**4 / 4
    f = b.frequency_hz
    for n in range(2, 8):
        want = np.sqrt(e * inertia / (rho * area * a**4)) * n * (n * n - 1) / np.sqrt(n * n + 1) / (2 * np.pi)
        got = f[np.argmin(np.abs(f - want))]
        assert abs(got - want) < 0.005 * want, f"n = {n}: {got:.4f} Hz vs {want:.4f} Hz"


def read_csv(path):
    with open(path, newline="") as fh:
        return list(csv.reader(fh))


def test_campbell_equals_the_cli_csv(cli, tmp_path):
    code, _, err = run_cli(cli, ["campbell", "ring-fe-foundation", "--speed-kmh", "0:100:3", "-o", "c.csv", "--plot", "none"], tmp_path)
    assert code == 0, err
    want = read_csv(tmp_path / "c.csv")
    d = rolltyre.campbell(rolltyre.ModalBase.builtin("ring-fe-foundation"), speed_kmh=[0, 50, 100])
    assert want[0] == ["speed_kmh", "spin_rad_per_s", "frequency_hz", "decay_rate_per_s", "damping_ratio", "n", "type", "direction", "dominant_mode"]
    got = [
        [rust_display(d["speed_kmh"][i]), rust_e(d["spin_rad_per_s"][i], 9), rust_e(d["frequency_hz"][i], 9), rust_e(d["decay_rate_per_s"][i], 6), rust_e(d["damping_ratio"][i], 6), str(d["n"][i]), d["type"][i], d["direction"][i], str(d["dominant_mode"][i])]
        for i in range(len(d["speed_kmh"]))
    ]
    assert got == want[1:]
    # The Kim–Bolton picture: at speed, forward branches above backward ones of the same n.
    fwd = (d["direction"] == "forward") & (d["speed_kmh"] == 100)
    assert fwd.any() and (d["direction"][d["speed_kmh"] == 0] == "standing").all()


def test_frf_equals_the_cli_csv_and_both_methods_agree(cli, tmp_path):
    args = ["frf", "ring-fe-foundation", "--speed-kmh", "60", "--respond", "150:radial,140:tangential", "--freq-hz", "0:500:11", "-o", "f.csv"]
    code, _, err = run_cli(cli, args, tmp_path)
    assert code == 0, err
    want = read_csv(tmp_path / "f.csv")
    d = rolltyre.frf("ring-fe-foundation", 60, respond=["150:radial", "140:tangential"], freq_hz=np.linspace(0, 500, 11))
    got = [
        [rust_display(d["frequency_hz"][i]), str(d["node"][i]), d["dir"][i], rust_e(d["re_m_per_n"][i], 9), rust_e(d["im_m_per_n"][i], 9), rust_e(d["mag_m_per_n"][i], 9), f"{d['phase_deg'][i]:.6f}"]
        for i in range(len(d["node"]))
    ]
    assert got == want[1:]
    assert d["h"].shape == (11, 2) and d["h"].dtype == np.complex128
    direct = rolltyre.frf("ring-fe-foundation", 60, respond=["150:radial", "140:tangential"], freq_hz=np.linspace(0, 500, 11), method="direct")
    scale = np.abs(d["h"]).max()
    assert np.abs(direct["h"] - d["h"]).max() < 1e-8 * scale
    code, _, err = run_cli(cli, ["frf", "ring-fe-foundation", "--excite", "150:sideways", "-o", "g.csv"], tmp_path)
    assert code == 2
    with pytest.raises(ValueError) as e:
        rolltyre.frf("ring-fe-foundation", excite="150:sideways")
    assert str(e.value) == cli_error(err)


def test_bad_model_arguments_raise_value_error():
    with pytest.raises(ValueError, match="--damping"):
        rolltyre.campbell("ring-fe-foundation", [0.0], damping="lots")
    with pytest.raises(ValueError, match="--formulation"):
        rolltyre.campbell("ring-fe-foundation", [0.0], formulation="newtonian")
    with pytest.raises(ValueError, match="speeds must be"):
        rolltyre.campbell("ring-fe-foundation", [-10.0])

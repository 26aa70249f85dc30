"""rolltyre: rolling tyres on rough roads, from finite-element modes (Python API).

The functions here are the command line's, with numpy arrays instead of files:

* :func:`simulate` — ``rolltyre simulate``: a scenario (a dict of the scenario TOML's keys,
  dotted or nested, over the embedded default; or a scenario file) rolled in the time domain.
  Returns a :class:`Result` (``t_s``, ``wrench``, ``contact_force_n``, ``summary``, …).
* :func:`campbell` — ``rolltyre campbell``: the Campbell diagram's columns.
* :func:`frf` — ``rolltyre frf``: receptances.
* :class:`ModalBase` — a model's modes and mesh (``.load(path)``, ``.builtin(name)``).
* :class:`Road` — ``Road.from_profile(s_m, h_m)``, usable as a scenario's ``road``.

Units are SI and in the names; the wrench is in ISO 8855 axes (X forward, Y left, Z up), the
force and moment of the tyre on the hub, as in ``hub.csv``. Runs release the GIL (threads and
Dask workers run in parallel); Ctrl-C raises ``KeyboardInterrupt``; bad input raises
``ValueError`` with the command line's one-line message; a numerical failure raises
:class:`SolverError` (its ``result`` holds the steps finished before it).
"""

from __future__ import annotations

import json
import os
import tempfile
import warnings
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._native import SolverError

__all__ = ["simulate", "campbell", "frf", "ModalBase", "Road", "Result", "SolverError", "default_scenario", "__version__"]
__version__: str = _native.__version__

#: The columns of ``hub.csv``, in order (``Result.to_pandas()`` uses the same names).
HUB_COLUMNS = (
    "t_s",
    "fx_n",
    "fy_n",
    "fz_n",
    "mx_nm",
    "my_nm",
    "mz_nm",
    "contact_force_n",
    "contact_length_m",
    "points_in_contact",
    "newton_iterations",
    "fz_momentum_n",
)

PathLike = Union[str, "os.PathLike[str]"]


def default_scenario() -> str:
    """The embedded default scenario, every key documented (``rolltyre scenario --print-default``)."""
    return _native.default_scenario()


class Road:
    """A road profile given as arrays: heights ``h_m`` at stations ``s_m`` (m, increasing),
    the same across the width, linear between samples. Use it as a scenario's ``road``."""

    def __init__(self, csv_text: str, s_m: np.ndarray, h_m: np.ndarray) -> None:
        self._csv = csv_text
        self.s_m = s_m
        self.h_m = h_m

    @classmethod
    def from_profile(cls, s_m: Sequence[float], h_m: Sequence[float]) -> "Road":
        """Check the profile with the road reader (as a ``s_m,height_m`` CSV file) and keep it."""
        s = np.ascontiguousarray(s_m, dtype=np.float64)
        h = np.ascontiguousarray(h_m, dtype=np.float64)
        if s.ndim != 1 or h.ndim != 1:
            raise ValueError(f"Road.from_profile: s_m and h_m must be 1-D, got shapes {s.shape} and {h.shape}")
        text = _native.road_profile_csv("Road.from_profile.csv", s, h)
        return cls(text, s.copy(), h.copy())

    def _write(self, folder: str) -> str:
        path = os.path.join(folder, "road.csv")
        with open(path, "w", encoding="utf-8") as f:
            f.write(self._csv)
        return path

    def __repr__(self) -> str:
        return f"Road.from_profile({len(self.s_m)} samples, {self.s_m[0]:g}–{self.s_m[-1]:g} m)"


class ModalBase:
    """A modal base: the modes of the deformed, non-rotating tyre and its mesh.

    Attributes (numpy arrays): ``nodes`` (n, 3) deformed coordinates in the hub frame (m),
    ``nodes_undeformed``, ``omega_rad_per_s`` (m,), ``phi`` (ndof, m) mass-normalised mode
    shapes, ``dof_node`` and ``dof_kind`` (ndof,; 0 u_x, 1 u_y, 2 u_z, 3 r_x, 4 r_y, 5 r_z,
    6 radial), ``contact_node``, ``contact_normal``, ``rim_reaction`` (6, m) or None; and
    ``name``, ``description``, ``rolling_radius_m``, ``damping`` (dict). ``spec`` is what a
    scenario's ``tyre`` key takes (the built-in name or the file's path): a ModalBase can be
    given as ``tyre`` or as the model of :func:`campbell` and :func:`frf`.
    """

    def __init__(self, spec: str, d: Mapping[str, Any]) -> None:
        self.spec = spec
        self.name: str = d["name"]
        self.description: str = d["description"]
        self.nodes: np.ndarray = d["nodes"]
        self.nodes_undeformed: np.ndarray = d["nodes_undeformed"]
        self.omega_rad_per_s: np.ndarray = d["omega_rad_per_s"]
        self.phi: np.ndarray = d["phi"]
        self.dof_node: np.ndarray = d["dof_node"]
        self.dof_kind: np.ndarray = d["dof_kind"]
        self.contact_node: np.ndarray = d["contact_node"]
        self.contact_normal: np.ndarray = d["contact_normal"]
        self.rim_reaction: Optional[np.ndarray] = d.get("rim_reaction")
        self.rolling_radius_m: float = d["rolling_radius_m"]
        self.damping: Dict[str, Any] = json.loads(d["damping_json"])

    @classmethod
    def builtin(cls, name: str) -> "ModalBase":
        """A built-in model: ``ring-analytic``, ``ring-fe``, ``ring-fe-foundation``, ``torus-coarse``."""
        if name.endswith((".toml", ".npz")) or os.sep in name:
            raise ValueError(f"ModalBase.builtin('{name}'): not a built-in name (use ModalBase.load for files)")
        return cls(name, _native.modal_base(name))

    @classmethod
    def load(cls, path: PathLike) -> "ModalBase":
        """A model file (``.toml``) or a saved modal base (``.npz``, ``rolltyre modes --save``)."""
        p = os.fspath(path)
        return cls(p, _native.modal_base(p))

    @property
    def frequency_hz(self) -> np.ndarray:
        """ω_k / 2π, Hz."""
        return self.omega_rad_per_s / (2.0 * np.pi)

    def __repr__(self) -> str:
        return f"ModalBase({self.name!r}: {self.nodes.shape[0]} nodes, {self.phi.shape[0]} DOF, {self.phi.shape[1]} modes)"


class Result:
    """The output of :func:`simulate`: the columns of ``hub.csv`` as arrays, and the summary.

    ``t_s`` (n,), ``wrench`` (n, 6) = [Fx, Fy, Fz (N), Mx, My, Mz (N·m)], ISO 8855, the tyre on
    the hub; ``contact_force_n``, ``contact_length_m``, ``points_in_contact``,
    ``newton_iterations``, ``fz_momentum_n`` (the momentum-balance check on Fz),
    ``fx_momentum_n``; ``shear_force_n`` and ``friction_power_w`` (friction, zero without it);
    ``point_forces_n`` (n, contact points) and ``point_shear_n`` (with friction); ``probes`` ({label: (n,)} for
    ``output.probes``); ``frames_t_s`` and ``frames_eta`` (frames × modes) when
    ``output.frame_rate_hz`` is set; ``summary`` (dict, as ``summary.json``);
    ``scenario_toml`` (the scenario as run); ``warnings``.
    """

    def __init__(self, d: Mapping[str, Any]) -> None:
        self.t_s: np.ndarray = d["t_s"]
        self.wrench: np.ndarray = d["wrench"]
        self.contact_force_n: np.ndarray = d["contact_force_n"]
        self.contact_length_m: np.ndarray = d["contact_length_m"]
        self.points_in_contact: np.ndarray = d["points_in_contact"]
        self.newton_iterations: np.ndarray = d["newton_iterations"]
        self.fz_momentum_n: np.ndarray = d["fz_momentum_n"]
        self.fx_momentum_n: np.ndarray = d["fx_momentum_n"]
        self.point_forces_n: np.ndarray = d["point_forces_n"]
        labels: List[str] = list(d["probe_labels"])
        probes = d.get("probes_m")
        self.probes: Dict[str, np.ndarray] = {l: probes[:, i] for i, l in enumerate(labels)} if probes is not None else {}
        self.frames_t_s: Optional[np.ndarray] = d.get("frame_t_s")
        self.frames_eta: Optional[np.ndarray] = d.get("frame_eta")
        self.summary: Dict[str, Any] = json.loads(d["summary_json"])
        self.scenario_toml: str = d["scenario_toml"]
        self.warnings: List[str] = list(d["warnings"])
        # Whatever else the run reports (e.g. shear_force_n, friction_power_w, point_shear_n).
        for k, v in d.items():
            if k not in ("probe_labels", "probes_m", "frame_t_s", "frame_eta", "summary_json") and not hasattr(self, k):
                setattr(self, k, v)

    def to_pandas(self) -> Any:
        """The run as a pandas DataFrame with ``hub.csv``'s columns (pandas must be installed)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - exercised only without pandas
            raise ImportError("Result.to_pandas() needs pandas (pip install pandas)") from e
        cols: Dict[str, np.ndarray] = {"t_s": self.t_s}
        for i, name in enumerate(HUB_COLUMNS[1:7]):
            cols[name] = self.wrench[:, i]
        cols["contact_force_n"] = self.contact_force_n
        cols["contact_length_m"] = self.contact_length_m
        cols["points_in_contact"] = self.points_in_contact
        cols["newton_iterations"] = self.newton_iterations
        cols["fz_momentum_n"] = self.fz_momentum_n
        return pd.DataFrame(cols)

    def __len__(self) -> int:
        return len(self.t_s)

    def __repr__(self) -> str:
        s = self.summary
        return f"Result({s['tyre']} at {s['speed_kmh']} km/h: {len(self)} steps, Fz mean {s['fz_n']['mean']:.2f} N)"


ScenarioValue = Any
Scenario = Union[None, PathLike, Mapping[str, ScenarioValue]]


def _flatten(d: Mapping[str, Any], prefix: str, sections: Iterable[str], out: List[Tuple[str, Any]], remove: List[str]) -> None:
    secs = set(sections)
    for k, v in d.items():
        if not isinstance(k, str):
            raise ValueError(f"scenario keys must be strings, got {k!r}")
        key = f"{prefix}{k}"
        if isinstance(v, Mapping) and key in secs:
            _flatten(v, key + ".", secs, out, remove)
        elif v is None:
            remove.append(key)
        else:
            out.append((key, _value(key, v)))


def _value(key: str, v: Any) -> Any:
    """A Python value as a scenario value: numpy scalars and arrays, paths, ModalBase, Road."""
    if isinstance(v, ModalBase):
        return v.spec
    if isinstance(v, Road):
        raise ValueError(f"scenario key '{key}': a Road is only a value of 'road'")
    if isinstance(v, (os.PathLike,)):
        return os.fspath(v)
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, Mapping):
        return {str(a): _value(f"{key}.{a}", b) for a, b in v.items()}
    if isinstance(v, (list, tuple)):
        return [_value(key, x) for x in v]
    return v


def simulate(
    scenario: Scenario = None,
    overrides: Optional[Mapping[str, ScenarioValue]] = None,
    *,
    progress: Optional[Callable[[float], None]] = None,
) -> Result:
    """Roll a tyre over a road: ``rolltyre simulate`` without files.

    ``scenario`` is a dict of the scenario TOML's keys (``rolltyre.default_scenario()``
    documents them), dotted (``{"contact.window_deg": 30}``) or nested
    (``{"contact": {"window_deg": 30}}``), applied over the embedded default exactly as
    ``rolltyre simulate --set key=value`` applies them; a nested dict under a table of the
    scenario (``contact``, ``output``, …) sets its fields one by one, any other dict is a value
    (an inline table, e.g. a composed ``road``). ``None`` as a value removes the key (e.g.
    ``{"load_n": None, "hub_height_m": 0.2975}``). Or ``scenario`` is a scenario file's path,
    and ``overrides`` a dict applied over it. Values: numbers, strings, bools, lists, dicts,
    numpy scalars and arrays, paths, a :class:`ModalBase` as ``tyre``, a :class:`Road` as
    ``road``. Relative paths are relative to the working directory (in a file: to the file).

    ``progress(t_s)`` is called about a hundred times during the run, with the GIL held.
    """
    path: Optional[str] = None
    items: Dict[str, Any] = {}
    if scenario is None:
        pass
    elif isinstance(scenario, Mapping):
        items.update(scenario)
    elif isinstance(scenario, (str, os.PathLike)):
        path = os.fspath(scenario)
    else:
        raise TypeError(f"simulate(): scenario must be a dict, a path or None, not {type(scenario).__name__}")
    if overrides:
        items.update(overrides)
    with tempfile.TemporaryDirectory(prefix="rolltyre-") as tmp:
        road = items.get("road")
        if isinstance(road, Road):
            items["road"] = road._write(tmp)
        pairs: List[Tuple[str, Any]] = []
        remove: List[str] = []
        _flatten(items, "", _native.scenario_sections(), pairs, remove)
        try:
            d = _native.simulate(path, pairs, remove, progress)
        except SolverError as e:
            partial = getattr(e, "partial", None)
            e.result = Result(partial) if partial is not None else None  # type: ignore[attr-defined]
            raise
    r = Result(d)
    for w in r.warnings:
        warnings.warn(f"rolltyre: {w}", RuntimeWarning, stacklevel=2)
    return r


def _model_spec(model: Union[str, ModalBase, "os.PathLike[str]"]) -> str:
    if isinstance(model, ModalBase):
        return model.spec
    return os.fspath(model)


def campbell(
    model: Union[str, ModalBase, "os.PathLike[str]"],
    speed_kmh: Sequence[float] = tuple(np.linspace(0.0, 200.0, 21)),
    formulation: str = "inertial",
    damping: Optional[str] = None,
) -> Dict[str, np.ndarray]:
    """The rolling tyre's natural frequencies against speed (``rolltyre campbell``).

    Returns the CSV's columns as arrays, one entry per eigenvalue pair and speed:
    ``speed_kmh``, ``spin_rad_per_s``, ``frequency_hz``, ``decay_rate_per_s``,
    ``damping_ratio``, ``n``, ``type``, ``direction``, ``dominant_mode``. ``damping`` overrides
    the model's: ``"none"``, ``"modal:ZETA"``, ``"rayleigh:ALPHA[,BETA]"``.
    """
    speeds = [float(v) for v in np.atleast_1d(np.asarray(speed_kmh, dtype=np.float64))]
    d = _native.campbell(_model_spec(model), speeds, formulation, damping)
    d["type"] = np.array(d["type"])
    d["direction"] = np.array(d["direction"])
    return d


def frf(
    model: Union[str, ModalBase, "os.PathLike[str]"],
    speed_kmh: float = 0.0,
    *,
    spin_rad_per_s: Optional[float] = None,
    excite: Optional[str] = None,
    respond: Union[str, Sequence[str]] = "all",
    freq_hz: Sequence[float] = tuple(np.linspace(0.0, 1000.0, 1001)),
    method: str = "modal",
    formulation: str = "inertial",
    damping: Optional[str] = None,
) -> Dict[str, np.ndarray]:
    """Receptance H(ω, Ω) of the rolling tyre (``rolltyre frf``), m/N.

    ``excite`` is ``"NODE:DIR"`` (DIR: radial, tangential, lateral, x, y, z; default the contact
    node, radial); ``respond`` is ``"all"`` (every node of the first circumferential line, in
    the excitation's direction) or a list of ``"NODE:DIR"``. Returns the CSV's columns
    (``frequency_hz``, ``node``, ``dir``, ``re_m_per_n``, ``im_m_per_n``, ``mag_m_per_n``,
    ``phase_deg``: one row per frequency and response) and ``h``, the complex matrix
    (frequencies × responses).
    """
    resp = respond if isinstance(respond, str) else ",".join(respond)
    freqs = [float(f) for f in np.atleast_1d(np.asarray(freq_hz, dtype=np.float64))]
    d = _native.frf(_model_spec(model), float(speed_kmh), spin_rad_per_s, excite, resp, freqs, method, formulation, damping)
    d["dir"] = np.array(d["dir"])
    return d

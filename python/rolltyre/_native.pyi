# Type stubs of the extension module rolltyre._native (python/src/lib.rs). The public API is
# rolltyre/__init__.py, which wraps these functions; their dicts are its classes' inputs.
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

__version__: str

class SolverError(RuntimeError):
    """A numerical failure of a run (the CLI's exit code 1)."""

    partial: Optional[Dict[str, Any]]
    result: Any

def default_scenario() -> str: ...
def scenario_sections() -> List[str]: ...
def simulate(
    path: Optional[str],
    overrides: List[Tuple[str, Any]],
    remove: List[str],
    progress: Optional[Callable[[float], None]] = None,
) -> Dict[str, Any]: ...
def modal_base(spec: str) -> Dict[str, Any]: ...
def campbell(model: str, speed_kmh: Sequence[float], formulation: str, damping: Optional[str] = None) -> Dict[str, Any]: ...
def frf(
    model: str,
    speed_kmh: float,
    spin_rad_per_s: Optional[float],
    excite: Optional[str],
    respond: str,
    freq_hz: Sequence[float],
    method: str,
    formulation: str,
    damping: Optional[str] = None,
) -> Dict[str, Any]: ...
def road_profile_csv(name: str, s_m: npt.NDArray[np.float64], h_m: npt.NDArray[np.float64]) -> str: ...

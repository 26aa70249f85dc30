"""Shared helpers for the pytest suite of the Python package (run by tests/run.sh).

The suite compares the Python API with the command line on the same scenario: the CLI binary
is `$ROLLTYRE_BIN` (tests/run.sh points it at the one `cargo test` built), else
`target/debug/rolltyre` beside this checkout. Under CI=true nothing skips: a missing binary or
package fails.
"""

from __future__ import annotations

import os
import pathlib
import subprocess
from typing import List, Tuple

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
UNDER_CI = os.environ.get("CI") in ("true", "1")


def need(module: str):
    """Import `module`, or skip (fail under CI) when it is missing."""
    if UNDER_CI:
        return __import__(module)
    return pytest.importorskip(module)


@pytest.fixture(scope="session")
def cli() -> str:
    b = os.environ.get("ROLLTYRE_BIN") or str(ROOT / "target" / "debug" / "rolltyre")
    if not os.access(b, os.X_OK):
        msg = f"no rolltyre binary at {b} (build it with cargo build, or set ROLLTYRE_BIN)"
        if UNDER_CI:
            pytest.fail(msg)
        pytest.skip(msg)
    return b


def run_cli(cli: str, args: List[str], cwd: pathlib.Path) -> Tuple[int, str, str]:
    p = subprocess.run([cli, *args], cwd=cwd, capture_output=True, text=True, timeout=1200)
    return p.returncode, p.stdout, p.stderr


def cli_error(stderr: str) -> str:
    """The CLI's one-line error message (without its `rolltyre: error: ` prefix)."""
    lines = [l for l in stderr.splitlines() if l.startswith("rolltyre: error: ")]
    assert len(lines) == 1, f"expected one error line, got: {stderr!r}"
    return lines[0][len("rolltyre: error: "):]


def rust_e(v: float, digits: int) -> str:
    """Rust's `{:.De}`: Python's `.De` with the exponent unpadded and without '+'."""
    m, e = f"{v:.{digits}e}".split("e")
    return f"{m}e{int(e)}"


def rust_display(v: float) -> str:
    """Rust's `{}` of an f64 (shortest round trip, never an exponent) for the values used here."""
    if v == int(v) and abs(v) < 1e15:
        return str(int(v))
    r = repr(v)
    assert "e" not in r, f"rust_display: {v} needs the exponent-free form"
    return r

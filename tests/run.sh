#!/usr/bin/env bash
# The one test command (README): installs what the tests need when it is missing, then runs
# every test. Needs only the Rust toolchain; as root it installs Debian packages itself.
#   fonts-dejavu-core  text in the PNG/SVG plots
#   python3-venv       a virtual environment (.venv) with the independent readers, pinned in
#                      the block below
#   calculix-ccx       CalculiX 2.20 (ccx), for the 3D tyre tests (tests/fe.rs)
set -euo pipefail
cd "$(dirname "$0")/.."

need_apt=()
[[ -f /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf ]] || need_apt+=(fonts-dejavu-core)
if ! python3 -c 'import venv, ensurepip' >/dev/null 2>&1; then need_apt+=(python3-venv); fi
command -v ccx >/dev/null || need_apt+=(calculix-ccx)
if ((${#need_apt[@]})); then
  if [[ $(id -u) -eq 0 ]] && command -v apt-get >/dev/null; then
    echo "tests/run.sh: installing ${need_apt[*]}"
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need_apt[@]}" >/dev/null
  else
    echo "tests/run.sh: missing ${need_apt[*]}; install them (apt-get install ${need_apt[*]})" >&2
  fi
fi

# ---- Python readers (the formats' independent checks): every reader pinned to the version the tests were
# checked with; a .venv holding other versions is brought to these. To move on, change a pin
# here and rerun this script.
#   numpy, mcap, mcap-ros2-support, mcap-protobuf-support, protobuf: the MCAP checks
#   rerun-sdk      its `rerun` CLI imports the MCAP logs
#   rpc3-file      reads hub.rsp (RPC III); tqdm is its dependency
#   pyuff          reads hub.uff (UFF dataset 58)
#   foxglove-sdk   foxglove.layouts: the schema the Foxglove layout is checked against
py_pins=(
  numpy==2.4.6
  mcap==1.6.0
  mcap-ros2-support==0.6.0
  mcap-protobuf-support==0.6.0
  protobuf==7.37.0
  rerun-sdk==0.46.1
  rpc3-file==1.0.0rc6
  tqdm==4.70.1
  pyuff==2.5.8
  foxglove-sdk==0.30.3
)
py_pinned_ok() {
  .venv/bin/python - "${py_pins[@]}" <<'PY' >/dev/null 2>&1
import sys
from importlib.metadata import version
sys.exit(0 if all(version(p.split("==")[0]) == p.split("==")[1] for p in sys.argv[1:]) else 1)
PY
}
if [[ ! -x .venv/bin/python ]] || ! py_pinned_ok; then
  echo "tests/run.sh: installing into .venv: ${py_pins[*]}"
  [[ -x .venv/bin/python ]] || python3 -m venv .venv
  .venv/bin/pip install -q --disable-pip-version-check "${py_pins[@]}"
fi
# ---- end of the Python readers block

# The API docs build without a warning (a broken intra-doc link, an unescaped bracket): the
# same check CI makes, failing here before the tests run.
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --lib -q

export ROLLTYRE_PYTHON="$PWD/.venv/bin/python"
cargo test "$@"

# ---- The Python package (python/, docs/python.md) -------------------------------------------
# Kept apart from the lines above (other developers edit those). Builds the extension module
# rolltyre._native with maturin in place (python/rolltyre/, nothing installed into .venv but
# the tools), in the same target/ directory and dev profile as `cargo test` above, so the
# rolltyre crate and its dependencies are not built twice; then runs its pytest suite, which
# compares the API with the CLI binary cargo test built. Installs the tools into .venv when
# missing: maturin, pytest, pandas (Result.to_pandas) and distributed (a local Dask cluster).
py_api_pkgs=(maturin==1.16.0 pytest==9.2.0 pandas==3.1.2 distributed==2026.11.0)
if [[ ! -x .venv/bin/maturin ]] || ! .venv/bin/python -c 'import pytest, pandas, distributed' >/dev/null 2>&1; then
  echo "tests/run.sh: installing ${py_api_pkgs[*]} into .venv"
  .venv/bin/pip install -q --disable-pip-version-check "${py_api_pkgs[@]}"
fi
py_t0=$(date +%s)
VIRTUAL_ENV="$PWD/.venv" .venv/bin/maturin develop --skip-install --profile dev -m python/Cargo.toml
echo "tests/run.sh: Python extension built in $(($(date +%s) - py_t0)) s (after cargo test, same target/)"
ROLLTYRE_BIN="$PWD/target/debug/rolltyre" PYTHONPATH="$PWD/python" .venv/bin/python -m pytest -q -p no:cacheprovider python/tests
# ---- end of the Python package's block ------------------------------------------------------

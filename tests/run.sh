#!/usr/bin/env bash
# The one test command (README): installs what the tests need when it is missing, then runs
# every test. Needs only the Rust toolchain; as root it installs Debian packages itself.
#   fonts-dejavu-core  text in the PNG/SVG plots
#   python3-venv       a virtual environment (.venv) with numpy, for the independent readers,
#                      and the MCAP readers: mcap, mcap-ros2-support, mcap-protobuf-support,
#                      rerun-sdk (its `rerun` CLI converts the logs)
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

py_pkgs=(numpy mcap mcap-ros2-support mcap-protobuf-support rerun-sdk)
py_mods='import numpy, mcap, mcap_ros2, mcap_protobuf, rerun'
if [[ ! -x .venv/bin/python ]] || ! .venv/bin/python -c "$py_mods" >/dev/null 2>&1; then
  echo "tests/run.sh: creating .venv with ${py_pkgs[*]}"
  [[ -x .venv/bin/python ]] || python3 -m venv .venv
  .venv/bin/pip install -q --disable-pip-version-check "${py_pkgs[@]}"
fi

export ROLLTYRE_PYTHON="$PWD/.venv/bin/python"
cargo test "$@"

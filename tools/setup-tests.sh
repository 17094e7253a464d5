#!/usr/bin/env bash
# Install what the test suite needs beyond the Rust toolchain: the Python VTK library, with which
# tests/vtk_readback.rs reads the written VTU/PVD files back.
#
#   bash tools/setup-tests.sh        # prints the Python interpreter to use on stdout
#
# The interpreter is $MPS_PYTHON if set, else python3. If it lacks `vtk`, `pip install vtk` is run
# for it; where that is refused (an "externally managed" system Python), a virtual environment
# is made in .venv (git-ignored) and vtk installed there. The last line of stdout is the
# interpreter that imports vtk: export it as MPS_PYTHON for `cargo test` (.ci/run does).
# Progress messages go to stderr.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
py="${MPS_PYTHON:-python3}"

has_vtk() { "$1" -c 'import vtk' >/dev/null 2>&1; }

if ! command -v "$py" >/dev/null 2>&1; then
    echo "setup-tests: Python interpreter '$py' not found; install Python 3 (3.9-3.13) or set MPS_PYTHON" >&2
    exit 1
fi

if has_vtk "$py"; then
    echo "setup-tests: vtk already importable with $py" >&2
    echo "$py"
    exit 0
fi

venv_py="$root/.venv/bin/python"
if [[ -z "${MPS_PYTHON:-}" ]] && [[ -x "$venv_py" ]] && has_vtk "$venv_py"; then
    echo "setup-tests: vtk already importable with $venv_py" >&2
    echo "$venv_py"
    exit 0
fi

echo "setup-tests: installing vtk for $py (pip install vtk)" >&2
if "$py" -m pip install --quiet vtk >&2 && has_vtk "$py"; then
    echo "$py"
    exit 0
fi

echo "setup-tests: pip install for $py failed; using a virtual environment in $root/.venv" >&2
if [[ ! -x "$venv_py" ]]; then
    "$py" -m venv "$root/.venv" >&2
fi
"$venv_py" -m pip install --quiet --upgrade pip >&2 || true
"$venv_py" -m pip install --quiet vtk >&2
if ! has_vtk "$venv_py"; then
    echo "setup-tests: vtk still not importable with $venv_py" >&2
    exit 1
fi
echo "$venv_py"

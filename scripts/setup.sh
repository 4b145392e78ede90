#!/usr/bin/env bash
# Shared set-up of the README commands: a local virtual environment `.venv` with what the
# command needs, and the extension module built (`maturin develop`). Idempotent. Source it:
#
#   source scripts/setup.sh [MODE]
#
# MODE (default `test`) picks the optional dependencies of pyproject.toml installed next to
# the run set (numpy, scipy, pandas, matplotlib, tqdm):
#   run        nothing more: what `./scripts/reproduce` uses;
#   test       the `test` extra: pytest, the linters, the independent references the tests
#              compare against (Pinocchio, osqp, clarabel, Dask, the notebook runner);
#   notebooks  the `notebooks` extra: JupyterLab and ipywidgets, to open notebooks/;
#   bench      the `bench` extra: numba and the PyPI solvers `./scripts/bench` compares with.
# EXOCTL_PROFILE picks the Cargo profile (default `release`; `fast` for iterating).
# The first build compiles the Rust core and its dependencies (see README.md, Prerequisites);
# cargo prints each crate as it goes, later builds only what changed.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
EXOCTL_MODE="${1:-test}"
case "$EXOCTL_MODE" in
  run) EXOCTL_EXTRAS="" ;;
  test | notebooks | bench) EXOCTL_EXTRAS="$EXOCTL_MODE" ;;
  *)
    echo "scripts/setup.sh: unknown mode '$EXOCTL_MODE' (run, test, notebooks or bench)" >&2
    return 2 2>/dev/null || exit 2
    ;;
esac
PYTHON="${PYTHON:-python3}"
if [ ! -x .venv/bin/python ]; then
  echo "setup: creating .venv with $("$PYTHON" --version)"
  "$PYTHON" -m venv .venv
fi
# shellcheck disable=SC1091
source .venv/bin/activate
python -m pip install --quiet --disable-pip-version-check --upgrade pip "maturin>=1.7,<2"
echo "setup ($EXOCTL_MODE): the run set${EXOCTL_EXTRAS:+ and the '$EXOCTL_EXTRAS' extra}, and the" \
  "extension (Cargo profile ${EXOCTL_PROFILE:-release})"
# maturin installs pyproject.toml's dependencies (and the extra) with pip, then builds; cargo
# shows its progress (a bar on a terminal, one line per crate otherwise). pip's "already
# satisfied" lines and maturin's chatter are filtered out; its exit status is kept (pipefail).
maturin develop --profile "${EXOCTL_PROFILE:-release}" ${EXOCTL_EXTRAS:+--extras "$EXOCTL_EXTRAS"} 2>&1 |
  { grep --line-buffered -v -E \
    -e '^(Requirement already satisfied|Ignoring |Looking in links)' \
    -e '(Including license file|Found CPython|Found pyo3|Building a mixed|Built wheel for)' ||
    true; }

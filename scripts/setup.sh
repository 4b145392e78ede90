#!/usr/bin/env bash
# Shared set-up of the two README commands: a local virtual environment with the project's
# Python dependencies and the extension module built in release mode. Idempotent.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
PYTHON="${PYTHON:-python3}"
if [ ! -x .venv/bin/python ]; then
  "$PYTHON" -m venv .venv
fi
# shellcheck disable=SC1091
source .venv/bin/activate
python -m pip install --quiet --disable-pip-version-check --upgrade pip
python -m pip install --quiet --disable-pip-version-check -r requirements-dev.txt
maturin develop --profile "${EXOCTL_PROFILE:-release}" --quiet

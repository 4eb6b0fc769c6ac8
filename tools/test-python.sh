#!/usr/bin/env bash
# The Python package's tests: build the wheel (crates/wlv-py), install it in a fresh virtual
# environment with its dependencies, run pytest (crates/wlv-py/tests). `.ci/run` runs this.
#   tools/test-python.sh            # the dev profile: shares `cargo test`'s build
#   WLV_PY_PROFILE=release tools/test-python.sh
set -euo pipefail
cd "$(dirname "$0")/.."
profile=${WLV_PY_PROFILE:-dev}
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
python3 -m venv "$scratch/venv"
py="$scratch/venv/bin/python"
"$py" -m pip install --quiet --upgrade pip
"$py" -m pip install --quiet "maturin>=1.9,<2"
(cd crates/wlv-py && "$scratch/venv/bin/maturin" build --profile "$profile" --interpreter "$py" \
    -o "$scratch/wheels" --quiet)
# MuJoCo for the cross-check's tests (test_crosscheck.py; WLV_REQUIRE_MUJOCO=1 makes it required)
"$py" -m pip install --quiet "$scratch"/wheels/wlv-*.whl pytest mujoco
# from outside the source tree, so that the installed wheel is what is tested
(cd "$scratch" && "$py" -m pytest -q -p no:cacheprovider "$OLDPWD/crates/wlv-py/tests")

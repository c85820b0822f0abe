#!/usr/bin/env bash
# The test command: installs what the tests need (Debian's chromium, for the replay
# test in headless mode) when it is missing, then runs the whole suite.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v chromium >/dev/null 2>&1 && ! command -v chromium-browser >/dev/null 2>&1; then
    echo "installing Debian's chromium for the replay test" >&2
    SUDO=""
    if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq chromium >/dev/null
fi
# One build for everything: the library, its tests and benches, and the Python
# extension (python/, a cdylib), all in one cargo invocation so that they share one
# resolution of features. maturin's own cargo call resolves the extension alone, which
# changed the features of serde, bitflags and others and rebuilt every dependency a
# second time (8 minutes here); the extension built here is the same module.
cargo build --release --workspace --lib --bins --tests
cargo test --release --workspace "$@"
# the layout's promises: no import cycle between the stage modules, and a library
# that builds without the command line, figures and parallel sweeps
python3 scripts/module_cycles.py >/dev/null
cargo check -q -p platoon --lib --no-default-features

# The Python front (python/): a virtual environment with maturin, numpy, pytest,
# gymnasium, pandas, jsonschema, pettingzoo, mypy, mcap and mcap-ros2-support (the
# independent MCAP writer and reader of python/tests/test_assess_mcap.py); the package
# built in place; its type stubs checked against the built module (mypy.stubtest); its tests.
if [ ! -x .venv/bin/python ]; then
    if ! python3 -m venv .venv 2>/dev/null; then
        echo "installing Debian's python3-venv" >&2
        SUDO=""
        if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
        $SUDO apt-get update -qq
        DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq python3-venv >/dev/null
        rm -rf .venv
        python3 -m venv .venv
    fi
fi
.venv/bin/pip install -q --disable-pip-version-check maturin numpy pytest gymnasium pandas jsonschema pettingzoo mypy mcap mcap-ros2-support
# the extension the workspace build made, put beside the package's Python sources
# (`maturin develop --release` in python/ builds and installs the same for local work)
cp target/release/lib_platoon.so python/platoon/_platoon.abi3.so
export PYTHONPATH="$PWD/python${PYTHONPATH:+:$PYTHONPATH}"
(cd python && ../.venv/bin/python -m mypy.stubtest platoon)
.venv/bin/python -m pytest -q python/tests

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def cli():
    """The platoon command-line binary (built by `cargo build --release`)."""
    exe = Path(os.environ.get("PLATOON_BIN", ROOT / "target" / "release" / "platoon"))
    if not exe.exists():
        subprocess.run(["cargo", "build", "--release", "--bin", "platoon"], cwd=ROOT, check=True)
    return exe


@pytest.fixture(autouse=True)
def at_root(monkeypatch):
    monkeypatch.chdir(ROOT)

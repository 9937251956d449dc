"""Shared fixtures: the `gearwear` binary whose JSON the Python results must equal.

GEARWEAR_BIN names it (CI passes the `cargo install`ed one); otherwise the workspace's
target/release/gearwear. A missing binary fails the tests that need it, loudly.
"""

import json
import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]


def _binary() -> pathlib.Path:
    env = os.environ.get("GEARWEAR_BIN")
    if env:
        return pathlib.Path(env)
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    return target / "release" / "gearwear"


@pytest.fixture(scope="session")
def cli():
    """Run `gearwear ARGS...` and return its stdout parsed as JSON."""
    exe = _binary()
    if not exe.exists():
        pytest.fail(
            f"the gearwear binary is not at {exe}: build it (cargo build --release -p "
            "gearwear-cli) or set GEARWEAR_BIN"
        )

    def run(*args: str):
        p = subprocess.run([str(exe), *args], capture_output=True, text=True, check=False)
        assert p.returncode == 0, f"gearwear {' '.join(args)}: {p.stderr}"
        return json.loads(p.stdout)

    return run

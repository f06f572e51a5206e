"""Shared fixtures: the command-line binary to compare against (and the JSON it prints),
and the repository's measured rig files (test-data/measured)."""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli():
    """The `epicycle` binary of this checkout (EPICYCLE_BIN, else target/release/epicycle)."""
    path = pathlib.Path(os.environ.get("EPICYCLE_BIN", ROOT / "target" / "release" / "epicycle"))
    assert path.is_file(), (
        f"the epicycle binary is not at {path}: build it with "
        "`cargo build --release -p epicycle-cli` or set EPICYCLE_BIN"
    )

    def run(*args):
        return subprocess.run(
            [str(path), *map(str, args)], capture_output=True, text=True, timeout=300, check=False
        )

    return run


@pytest.fixture(scope="session")
def cli_json(cli):
    """`epicycle ARGS --json`, asserted to succeed: the JSON it prints."""

    def run(*args):
        r = cli(*args, "--json")
        assert r.returncode == 0, r.stderr
        return json.loads(r.stdout)

    return run


@pytest.fixture(scope="session")
def measured():
    """The measured rig files of the repository (or EPICYCLE_MEASURED_DIR)."""
    d = pathlib.Path(os.environ.get("EPICYCLE_MEASURED_DIR", ROOT / "test-data" / "measured"))
    assert (d / "README.md").is_file(), f"measured data not found at {d}"
    return d

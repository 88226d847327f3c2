"""Shared fixtures: the repository root and the gearflex command-line binary.

The CLI comparisons need the release binary that `cargo test --release` (the first
half of the README's test command) builds; GEARFLEX_BIN overrides its path."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def cli():
    exe = pathlib.Path(os.environ.get("GEARFLEX_BIN", ROOT / "target" / "release" / "gearflex"))
    if not exe.exists():
        pytest.fail(f"{exe} missing: run `cargo build --release` first (or set GEARFLEX_BIN)")

    def run(*args):
        p = subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True)
        assert p.returncode == 0, f"gearflex {' '.join(map(str, args))} failed:\n{p.stderr}"
        return p.stdout

    return run

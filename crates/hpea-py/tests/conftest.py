"""Shared helpers: the `hpea` command line the Python results are compared with.

The CLI binary is `$HPEA_CLI`, else `target/release/hpea`, else `target/debug/hpea` of this
workspace (`cargo build --release -p hpea-cli` builds it; `.ci/run` does). Without one the
comparison tests fail: they are the point of the suite.
"""

import json
import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]


def cli_path() -> pathlib.Path:
    given = os.environ.get("HPEA_CLI")
    candidates = [pathlib.Path(given)] if given else [
        REPO / "target" / "release" / "hpea",
        REPO / "target" / "debug" / "hpea",
    ]
    for c in candidates:
        if c.is_file():
            return c
    raise RuntimeError(
        "no `hpea` binary: set HPEA_CLI or run `cargo build --release -p hpea-cli` "
        f"(looked for {', '.join(map(str, candidates))})"
    )


def run_cli(*args, check=True):
    """Runs the CLI; returns (exit status, stdout, stderr)."""
    p = subprocess.run([str(cli_path()), *map(str, args)], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"hpea {' '.join(map(str, args))}: exit {p.returncode}\n{p.stderr}")
    return p.returncode, p.stdout, p.stderr


def cli_json(*args):
    return json.loads(run_cli(*args)[1])


@pytest.fixture(scope="session")
def cli():
    cli_path()
    return run_cli


@pytest.fixture(scope="session")
def repo():
    return REPO

"""Shared fixtures: the repository's examples and the `heliform` binary the tests compare with
(the CLI is the reference the Python module must agree with)."""

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"


def heliform_binary() -> str:
    env = os.environ.get("HELIFORM_BIN")
    if env:
        return env
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    for candidate in (target / "release" / "heliform", ROOT / "target" / "release" / "heliform"):
        if candidate.is_file():
            return str(candidate)
    found = shutil.which("heliform")
    if found:
        return found
    pytest.fail("no heliform binary: build it with `cargo build --release` or set HELIFORM_BIN")


@pytest.fixture(scope="session")
def cli():
    """Runs the CLI and returns its completed process (stdout as text)."""
    binary = heliform_binary()

    def run(*args, check=True):
        return subprocess.run([binary, *map(str, args)], capture_output=True, text=True, check=check)

    return run


@pytest.fixture(scope="session")
def cli_report(cli, tmp_path_factory):
    """`heliform run FILE ... --report R` and the report as a dict."""

    def run(*args):
        out = tmp_path_factory.mktemp("report") / "report.json"
        cli("run", *args, "--report", out, "--quiet", check=False)
        return json.loads(out.read_text())

    return run

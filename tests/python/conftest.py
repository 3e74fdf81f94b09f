"""Shared fixtures for the Python module's tests: the CLI to compare with,
and the example materials."""
import json
import os
import pathlib
import subprocess

import pytest

SOURCE = pathlib.Path(os.environ.get("STRATA_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
BINARY = os.environ.get("STRATA_BINARY", str(SOURCE / "build" / "strata"))
MATERIALS = SOURCE / "examples" / "materials"


def cli(*args, stdin=None, check=True):
    """Run the CLI; returns (exit code, stdout)."""
    r = subprocess.run([BINARY, *map(str, args)], input=stdin, capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"strata {' '.join(map(str, args))} exited {r.returncode}: {r.stderr}")
    return r.returncode, r.stdout


def cli_json_lines(*args, stdin=None):
    return [json.loads(line) for line in cli(*args, stdin=stdin)[1].splitlines() if line.strip()]


@pytest.fixture
def materials():
    return MATERIALS

"""The jounce command line, for the tests that compare against it."""

import os
import shutil
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def cli() -> str:
    """The jounce binary: $JOUNCE_BIN (what .ci/run sets), else one on PATH or in target/."""
    for candidate in (os.environ.get("JOUNCE_BIN"), shutil.which("jounce"), ROOT / "target/release/jounce", ROOT / "target/debug/jounce"):
        if candidate and Path(candidate).is_file():
            return str(candidate)
    raise AssertionError("no jounce binary: build it (cargo build --release) or set JOUNCE_BIN")


def run_cli(*args, cwd=ROOT):
    p = subprocess.run([cli(), *map(str, args)], cwd=cwd, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return p

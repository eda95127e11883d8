"""The real command line in a subprocess, for the tests of each command."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path


def run_cli(*args: object, cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    """``python -m mothbem.cli ARGS`` in ``cwd``: the completed process (exit code, stdout,
    stderr as text)."""
    return subprocess.run(
        [sys.executable, "-m", "mothbem.cli", *map(str, args)],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=timeout,
    )

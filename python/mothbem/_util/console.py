"""Start-up of the ``mothbem`` console script: a Ctrl-C while numpy, scipy and the kernel load
exits with code 130 and one line, not a traceback of the import machinery."""

from __future__ import annotations

import os
import signal
import sys
from types import FrameType

__all__ = ["guard_startup", "release_startup"]


def _interrupted(signum: int, frame: FrameType | None) -> None:
    sys.stderr.write("mothbem: interrupted\n")
    sys.stderr.flush()
    os._exit(130)


def guard_startup() -> None:
    """Exit quietly on Ctrl-C until :func:`release_startup`, when this process is the console
    script (``sys.argv[0]`` is ``mothbem``); a no-op for every other program."""
    name = os.path.basename(sys.argv[0]) if sys.argv else ""
    if name in ("mothbem", "mothbem.exe") and signal.getsignal(signal.SIGINT) is (
        signal.default_int_handler
    ):
        signal.signal(signal.SIGINT, _interrupted)


def release_startup() -> None:
    """Give Ctrl-C back to Python (KeyboardInterrupt), once the command line is loaded."""
    if signal.getsignal(signal.SIGINT) is _interrupted:
        signal.signal(signal.SIGINT, signal.default_int_handler)

"""Test-suite settings.

Hypothesis runs derandomized (the same examples every run, no example database), so that a
run of the suite, in CI or here, is reproducible: a failure reproduces by running the test
again. ``HYPOTHESIS_PROFILE=explore`` searches new random examples instead.
"""

from __future__ import annotations

import os

from hypothesis import settings

settings.register_profile("reproducible", derandomize=True, database=None)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "reproducible"))

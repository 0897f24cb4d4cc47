"""Test-suite settings shared by every file."""

import os

from hypothesis import settings

# CI runs the property tests derandomized, so that a run is repeatable and a failure can be
# reproduced from its log; on a developer's machine they explore fresh examples each run.
settings.register_profile("ci", derandomize=True)
if os.environ.get("CI"):
    settings.load_profile("ci")

"""Test settings shared by every test file."""

import os
from pathlib import Path

from hypothesis import settings

# A relative PYTHONPATH (`PYTHONPATH=src pytest`) would point elsewhere in the subprocesses that
# tests start in other folders: make it absolute, so that they run the same swash as the tests.
if os.environ.get("PYTHONPATH"):
    os.environ["PYTHONPATH"] = os.pathsep.join(str(Path(p).resolve()) if p else p
                                               for p in os.environ["PYTHONPATH"].split(os.pathsep))

settings.register_profile("default", max_examples=30)
settings.register_profile("thorough", max_examples=500)
settings.load_profile("default")

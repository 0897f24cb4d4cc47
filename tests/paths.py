"""Where the tests' data and the repository are, for tests in any folder of tests/."""

from pathlib import Path

#: The tests/ folder (its data/ and golden/ are shared by every test).
TESTS = Path(__file__).resolve().parent
#: The repository.
ROOT = TESTS.parent

"""The examples in the docstrings run and give what they show."""

import doctest

import pytest

import lianpu
import lianpu._core
import lianpu._files
import lianpu.errors


@pytest.mark.parametrize("module", [lianpu._core, lianpu._files, lianpu.errors, lianpu])
def test_docstring_examples(module):
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE, verbose=False)
    assert result.failed == 0


def test_core_docstrings_have_examples():
    finder = doctest.DocTestFinder()
    tests = [t for t in finder.find(lianpu._core) if t.examples]
    assert len(tests) >= 3  # flatten_cubics, Lattice, Lattice.inverse_map

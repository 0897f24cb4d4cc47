"""The examples in the docstrings run and give what they show, in every module."""

import doctest
import importlib
import pkgutil

import numpy as np
import pytest

import lianpu
import lianpu._core

#: Every module of the package (the compiled core included), by name.
MODULES = sorted({"lianpu", "lianpu._core"} | {
    m.name for m in pkgutil.walk_packages(lianpu.__path__, "lianpu.")})


def _namespace() -> dict:
    # The examples are written as a notebook user types them: lianpu's public names in
    # scope (PatternBank, AUBank, preset, ...) and NumPy as np.
    return {"np": np, "lianpu": lianpu, **{n: getattr(lianpu, n) for n in lianpu.__all__}}


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, extraglobs=_namespace(), verbose=False,
                             optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0


def test_examples_are_many_and_run():
    """Most modules show an example, and few examples are skipped rather than run."""
    finder = doctest.DocTestFinder()
    examples = skipped = 0
    with_examples = set()
    for name in MODULES:
        for test in finder.find(importlib.import_module(name)):
            for ex in test.examples:
                examples += 1
                skipped += bool(ex.options.get(doctest.SKIP))
                with_examples.add(name)
    assert examples >= 60
    assert skipped <= examples // 10
    assert len(with_examples) >= 20


def test_core_docstrings_have_examples():
    finder = doctest.DocTestFinder()
    tests = [t for t in finder.find(lianpu._core) if t.examples]
    assert len(tests) >= 3  # flatten_cubics, Lattice, Lattice.inverse_map

"""The documentation site's sources are complete (the build itself is `./dev docs`).

`./dev test` builds the site with warnings as errors; these checks are the cheap part that
pytest can run alone: every notebook is in the gallery, every stage has its reference page,
and the internal link check finds a dangling link.
"""

import importlib.util
import sys

import pytest

from paths import ROOT

DOCS = ROOT / "docs"


def test_every_notebook_is_in_the_gallery():
    notebooks = sorted(p.name for p in (ROOT / "notebooks").glob("*.ipynb"))
    linked = sorted(p.name for p in (DOCS / "gallery").glob("*.ipynb"))
    assert notebooks and linked == notebooks
    for name in linked:
        assert (DOCS / "gallery" / name).resolve() == (ROOT / "notebooks" / name).resolve()


@pytest.mark.parametrize("stage", ["bank", "au", "rig", "render", "comparison", "animate",
                                   "editor", "importer"])
def test_every_stage_has_a_reference_page_with_all_its_modules(stage):
    page = (DOCS / "reference" / f"{stage}.rst").read_text(encoding="utf-8")
    modules = sorted(p.stem for p in (ROOT / "python" / "lianpu" / stage).glob("*.py")
                     if p.stem != "__init__")
    assert modules
    for module in modules:
        assert f"   {stage}.{module}\n" in page, f"lianpu.{stage}.{module} not in {stage}.rst"


def test_every_top_level_name_has_a_reference_entry():
    import lianpu

    sources = "".join(p.read_text(encoding="utf-8")
                      for p in (DOCS / "reference").glob("*.*") if p.suffix in (".rst", ".md"))
    entries = {line.strip() for line in sources.splitlines() if line.startswith("   ")}
    missing = [n for n in lianpu.__all__ if n not in entries and n not in ("__version__",
                                                                            "data")]
    assert not missing


def _links_module():
    spec = importlib.util.spec_from_file_location("lianpu_docs", DOCS / "_ext" /
                                                  "lianpu_docs.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("lianpu_docs", module)
    spec.loader.exec_module(module)
    return module


def test_the_link_check_finds_dangling_links(tmp_path):
    check_links = _links_module().check_links
    (tmp_path / "sub").mkdir()
    (tmp_path / "index.html").write_text(
        '<a href="sub/page.html#there">ok</a> <a href="sub/page.html#gone">bad id</a>'
        '<img src="missing.png"> <a href="https://example.org/x">external</a>'
        '<a href="#top" id="top">self</a><script src="https://cdn.example.org/x.js"></script>')
    (tmp_path / "sub" / "page.html").write_text('<p id="there"></p><a href="../index.html">up</a>')
    bad = check_links(tmp_path)
    assert len(bad) == 3
    assert any("cdn.example.org" in b and "offline" in b for b in bad)
    assert "sub/page.html#gone" in bad[0] or "sub/page.html#gone" in bad[1]
    assert any("missing.png" in b for b in bad)

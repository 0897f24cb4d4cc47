"""Sphinx configuration of lianpu's documentation site (``./dev docs`` builds it).

The build is offline: no intersphinx, no external link check, and maths rendered by the
MathJax that Debian's ``libjs-mathjax`` installs, copied into the site (no CDN). Warnings are
errors (``-W --keep-going``) and references are nitpicky, so a broken docstring, reference or
page fails ``./dev test``. ``LIANPU_DOCS_EXECUTE=0`` shows the notebooks unexecuted (the test
command does that); otherwise they are executed once and cached under ``_build/``.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import lianpu

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE / "_ext"))

project = "lianpu"
author = "The lianpu developers"
copyright = "2026, The lianpu developers (MIT licence)"
release = lianpu.__version__
version = ".".join(release.split(".")[:2])

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "myst_nb",
    "sphinx_design",
    "sphinxarg.ext",
    "lianpu_docs",
]

exclude_patterns = ["_build", "_ext", "**.ipynb_checkpoints", "README.md"]
templates_path = ["_templates"]
source_suffix = {".rst": "restructuredtext", ".md": "myst-nb", ".ipynb": "myst-nb"}
root_doc = "index"
language = "en"

# --- Warnings and references -------------------------------------------------------------
nitpicky = True
# Without intersphinx, names of Python, NumPy and the other libraries have nowhere to point;
# every lianpu name must resolve. Private helpers that a docstring names are listed one by one.
nitpick_ignore_regex = [
    (r"py:(class|exc|func|meth|obj|data|attr|mod)",
     r"(builtins\.)?(ValueError|TypeError|ImportError|OSError|FileNotFoundError|KeyError|"
     r"RuntimeError|Warning|UserWarning|Exception|int|float|str|bool|bytes|dict|list|tuple|"
     r"set|None|object|callable|iterable)"),
    (r"py:.*", r"(numpy|np|os|pathlib|typing|collections|cv2|skimage|matplotlib|pandas|"
               r"ipywidgets|dask|distributed|PIL|argparse|concurrent|tqdm|IPython|scipy|"
               r"xml|tinycss2|cssselect2|flip_evaluator)(\..*)?"),
]
nitpick_ignore = [
    # Private names that docstrings point readers at (no page of their own).
    ("py:func", "_chord_error_bound"),
    ("py:meth", "_displacement"),
    ("py:data", "_PER_CURVE"),
    # The base class that pybind11 gives the compiled classes.
    ("py:class", "pybind11_builtins.pybind11_object"),
]

# --- API reference ----------------------------------------------------------------------
autosummary_generate = True
autosummary_imported_members = False
autosummary_ignore_module_all = False
# The module pages link the names that lianpu re-exports to their top-level pages instead
# of documenting them twice (templates/autosummary/module.rst).
import lianpu_docs  # noqa: E402  (docs/_ext, on the path above)

autosummary_context = {"elsewhere": lianpu_docs.reexports(), "aliases": lianpu_docs.aliases()}
autodoc_typehints = "none"  # the numpydoc sections give the types, with shapes and units
autodoc_default_options = {"member-order": "bysource"}
autodoc_member_order = "bysource"
add_module_names = False
numpydoc_show_class_members = False  # the class pages document their members
numpydoc_show_inherited_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
numpydoc_attributes_as_param_list = True

# --- Notebooks (myst-nb) ------------------------------------------------------------------
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 3
nb_execution_mode = "cache" if os.environ.get("LIANPU_DOCS_EXECUTE", "1") != "0" else "off"
nb_execution_cache_path = str(HERE / "_build" / ".jupyter_cache")
nb_execution_in_temp = True
nb_execution_timeout = 900
nb_execution_raise_on_error = True
nb_execution_show_tb = True
nb_merge_streams = True
# No widget JavaScript from a CDN: the site is offline; an editor output shows its text.
nb_ipywidgets_js = {}
os.environ.setdefault("MPLBACKEND", "module://matplotlib_inline.backend_inline")

# --- HTML ---------------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"lianpu {release}"
html_static_path = ["_static"]
html_css_files = ["lianpu.css"]
html_show_sourcelink = False
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "header_links_before_dropdown": 6,
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
    "secondary_sidebar_items": ["page-toc"],
}
html_sidebars = {"index": [], "benchmarks": [], "cite": []}

# MathJax 2 from Debian's libjs-mathjax, copied into the site by lianpu_docs (SVG output:
# no web fonts are needed).
lianpu_mathjax_source = os.environ.get("LIANPU_MATHJAX", "/usr/share/javascript/mathjax")
mathjax_path = "mathjax/MathJax.js?config=TeX-AMS_SVG-full"
# MyST marks its pages mathjax_ignore and its maths with the class "math" (MathJax 3's
# processHtmlClass, which it would set); MathJax 2 says the same with processClass.
myst_update_mathjax = False
mathjax2_config = {"tex2jax": {"inlineMath": [["\\(", "\\)"]], "displayMath": [["\\[", "\\]"]],
                               "processEscapes": True,
                               "ignoreClass": "tex2jax_ignore|mathjax_ignore",
                               "processClass": "tex2jax_process|mathjax_process|math|output_area"},
                   "SVG": {"font": "TeX"}}

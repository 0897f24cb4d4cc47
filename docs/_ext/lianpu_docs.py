"""Sphinx helpers of lianpu's site: offline MathJax, the re-export map, internal links.

- :func:`reexports` (for conf.py's autosummary context): which module-level names are
  re-exported by :mod:`lianpu` (their reference page is the top-level one) or imported from
  another lianpu module (their page is that module's), so no object is documented twice.
- ``missing-reference``: a docstring's references resolve as in the module that wrote it
  (:func:`_missing_reference`).
- ``doctree-read``: the names of a class's Attributes section become
  reference targets (:func:`_attribute_targets`).
- ``include-read``: the links of the repository's Markdown files that pages include.
- ``build-finished``: copies the parts of Debian's MathJax 2 that SVG output needs into
  ``_static/mathjax`` (a missing install is a warning, hence an error under ``-W``), then
  checks every internal link of the written HTML: each relative ``href``/``src`` must name a
  file of the site, and each ``#fragment`` an ``id`` in that file, and no page may load a
  script, style or image from the network. A dangling one is a
  warning, so the build fails (``-b linkcheck`` checks external links, which an offline
  build cannot).
"""

from __future__ import annotations

import html.parser
import importlib
import pkgutil
import re
import shutil
import sys
import urllib.parse
from pathlib import Path

from sphinx.util import logging

logger = logging.getLogger(__name__)

#: What MathJax 2's ``TeX-AMS_SVG-full`` configuration loads, relative to its folder.
MATHJAX_PARTS = ("MathJax.js", "config/TeX-AMS_SVG-full.js", "jax/output/SVG/jax.js",
                 "jax/output/SVG/config.js", "jax/output/SVG/autoload",
                 "jax/output/SVG/fonts/TeX", "jax/element", "jax/input/TeX", "extensions")


def reexports() -> dict[str, str]:
    """``module.name`` -> the documented name, for names a module imports from elsewhere."""
    import lianpu

    # lianpu.__getattr__ imports the editor's names when they are asked for.
    public = [*lianpu.__all__, "EditorModel", "ExpressionEditor"]
    top = {id(getattr(lianpu, n)): n for n in public if not n.startswith("_")}
    # The NumPy twins are documented as lianpu._reference.NAME, beside the kernels they
    # mirror, and not in the modules they are written in.
    twins = importlib.import_module("lianpu._reference")
    twin = {id(getattr(twins, n)): n for n in twins.__all__}
    found = {}
    modules = [m.name for m in pkgutil.walk_packages(lianpu.__path__, "lianpu.")]
    for name in modules:
        if name.startswith("lianpu._core"):
            continue
        module = importlib.import_module(name)
        for item in getattr(module, "__all__", ()):
            obj = getattr(module, item)
            if not callable(obj):
                continue  # data: documented in the module that holds its comment
            home = getattr(obj, "__module__", None)
            if name.startswith("lianpu._reference"):
                if name != "lianpu._reference" and id(obj) in twin:
                    found[f"{name}.{item}"] = f"lianpu._reference.{twin[id(obj)]}"
            elif id(obj) in top and name != "lianpu":
                found[f"{name}.{item}"] = f"lianpu.{top[id(obj)]}"
            elif home not in (None, name) and home.startswith("lianpu") and not \
                    home.startswith("lianpu._core"):
                found[f"{name}.{item}"] = f"{home}.{item}"
    return found


def aliases() -> list[str]:
    """``module.name`` of the type aliases in the modules' ``__all__`` (documented as data)."""
    import types

    import lianpu

    found = []
    for info in pkgutil.walk_packages(lianpu.__path__, "lianpu."):
        module = importlib.import_module(info.name)
        for item in getattr(module, "__all__", ()):
            if isinstance(getattr(module, item), types.GenericAlias):
                found.append(f"{info.name}.{item}")
    return found


#: Files of the repository that pages include -> the page (relative to docs/guide/).
INCLUDED = {"patterns/FORMAT.md": "pattern-format.md", "patterns/SIDES.md": "pattern-format.md",
            "patterns/README.md": "pattern-bank.md", "au_bank/README.md": "au-bank.md"}
_LINK = re.compile(r"(?<!!)\[([^]]+)\]\(([^)\s]+)\)")


def _included(app, relative_path, parent_docname, content) -> None:
    """Links of an included repository file to the pages that include their targets.

    A Markdown file of ``patterns/`` or ``au_bank/`` links its neighbours by relative path;
    in the site, a neighbour that a page includes becomes a link to that page, any other
    file its repository path in code.
    """
    source = (Path(app.srcdir) / relative_path).resolve()
    root = Path(app.srcdir).resolve().parent
    if root / "docs" in source.parents:
        return

    def rewrite(match):
        text, target = match.groups()
        if re.match(r"[a-z]+:", target) or target.startswith("#"):
            return match.group(0)
        path = (source.parent / target.split("#")[0]).resolve()
        try:
            repo = path.relative_to(root).as_posix()
        except ValueError:
            return match.group(0)
        if repo in INCLUDED:
            return f"[{text}]({INCLUDED[repo]})"
        return text if repo.endswith(text.strip("`")) else f"{text} (`{repo}`)"

    content[0] = _LINK.sub(rewrite, content[0])


def _copy_mathjax(app, outdir: Path) -> None:
    source = Path(app.config.lianpu_mathjax_source)
    if not (source / "MathJax.js").is_file():
        logger.warning("MathJax not found in %s: install Debian's libjs-mathjax "
                       "(./dev docs does) or set LIANPU_MATHJAX", source)
        return
    target = outdir / "_static" / "mathjax"
    for part in MATHJAX_PARTS:
        src, dst = source / part, target / part
        if src.is_dir():
            shutil.copytree(src, dst, dirs_exist_ok=True)
        else:
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(src, dst)


class _Links(html.parser.HTMLParser):
    """The ids and the local link targets of one HTML file."""

    def __init__(self):
        super().__init__()
        self.ids: set[str] = set()
        self.links: list[str] = []
        self.remote: list[str] = []  # resources a page would load from the network

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if attrs.get("id"):
            self.ids.add(attrs["id"])
        if tag == "a" and attrs.get("name"):
            self.ids.add(attrs["name"])
        for key in ("href", "src"):
            value = attrs.get(key)
            if value and tag in ("a", "img", "link", "script", "source", "iframe"):
                self.links.append(value)
                if tag != "a" and urllib.parse.urlsplit(value).scheme in ("http", "https"):
                    self.remote.append(value)


def check_links(outdir: Path) -> list[str]:
    """Every dangling internal link of the HTML under ``outdir``, as ``page: link (why)``."""
    pages: dict[Path, _Links] = {}
    for page in outdir.rglob("*.html"):
        if "_static" in page.relative_to(outdir).parts:
            continue  # the theme's templates, not pages
        parser = _Links()
        parser.feed(page.read_text(encoding="utf-8"))
        pages[page.resolve()] = parser
    bad = []
    for page, parsed in sorted(pages.items()):
        for link in parsed.remote:
            bad.append(f"{page.relative_to(outdir.resolve())}: {link} (loaded from the "
                       "network: the site must work offline)")
        for link in parsed.links:
            url = urllib.parse.urlsplit(link)
            if url.scheme or url.netloc or link.startswith(("mailto:", "data:")):
                continue  # external: not this check's
            path = urllib.parse.unquote(url.path)
            target = (page.parent / path).resolve() if path else page
            if target.is_dir():
                target = target / "index.html"
            where = f"{page.relative_to(outdir.resolve())}: {link}"
            if not target.exists():
                bad.append(f"{where} (no such file)")
            elif url.fragment and target.suffix == ".html":
                ids = pages[target].ids if target in pages else set()
                if urllib.parse.unquote(url.fragment) not in ids:
                    bad.append(f"{where} (no id {url.fragment!r} there)")
    return bad


_SOURCE = re.compile(r"docstring of ([\w.]+)")


def _contexts(node) -> list[tuple[str, str | None]]:
    """(module, class) to read a reference in: the docstring's own, then ``lianpu``."""
    contexts = []
    found = _SOURCE.search(node.source or "")
    if found:
        parts = found.group(1).split(".")
        for i in range(len(parts), 0, -1):
            if ".".join(parts[:i]) in sys.modules:
                module, rest = ".".join(parts[:i]), parts[i:]
                if rest:
                    contexts.append((module, rest[0]))
                contexts.append((module, None))
                break
    contexts.append(("lianpu", None))
    return contexts


def _documented(target: str, homes: dict[str, str]) -> str:
    """``target`` with its longest prefix that is documented elsewhere replaced."""
    parts = target.split(".")
    for i in range(len(parts), 1, -1):
        head = ".".join(parts[:i])
        if head in homes:
            return ".".join([homes[head], *parts[i:]])
    return target


def _missing_reference(app, env, node, contnode):
    """Resolve a docstring's reference as in the module that wrote it.

    Names that :mod:`lianpu` re-exports are documented at the top level (``lianpu.Drawing``),
    so their docstrings are read in the context of ``lianpu``; a docstring of
    ``lianpu.bank.drawing`` that says :class:`Layout` means ``lianpu.bank.drawing.Layout``.
    Tried in order: the docstring's own class and module, then ``lianpu`` (a module path of
    a re-exported name, ``lianpu.au.tracks.read_pyfeat``, becomes its documented one); then
    the one documented object whose dotted name ends with the target (never a guess between
    two); last, an attribute or module constant that exists but has no entry of its own (a
    dataclass field, a value described in its class's Attributes) links to its class or
    module, where it is described.
    """
    if node.get("refdomain") != "py":
        return None
    domain = env.get_domain("py")
    homes = app.config.autosummary_context.get("elsewhere", {})
    contexts = _contexts(node)

    def resolve(target, reftype):
        for module, cls in contexts:
            trial = node.deepcopy()
            trial["py:module"], trial["py:class"] = module, cls
            trial["refspecific"] = False
            for name in dict.fromkeys([target, _documented(target, homes)]):
                result = domain.resolve_xref(env, node["refdoc"], app.builder, reftype,
                                             name, trial, contnode)
                if result is not None:
                    return result
        return None

    target = node["reftarget"]
    result = resolve(target, node["reftype"])
    if result is not None:
        return result
    suffix = "." + target
    names = {name for name, entry in domain.objects.items()
             if name.endswith(suffix) and not entry.aliased}
    if len(names) == 1:
        return resolve(names.pop(), node["reftype"])
    if node["reftype"] not in ("attr", "data", "obj"):
        return None
    head, _, last = target.rpartition(".")
    for module, cls in contexts:
        owner_name = head or cls
        holder = sys.modules.get(module)
        if owner_name:
            owner = holder
            for part in owner_name.split("."):
                owner = getattr(owner, part, None)
            if owner is None and head:
                owner = _import_path(_documented(head, homes))
            if isinstance(owner, type) and (
                    hasattr(owner, last) or last in getattr(owner, "__dataclass_fields__", {})
                    or re.search(rf"^\s*{re.escape(last)}\s*:", owner.__doc__ or "", re.M)):
                return resolve(f"{owner.__module__}.{owner.__qualname__}", "class") or \
                    resolve(f"{owner_name}", "class")
        elif holder is not None and hasattr(holder, last):
            return resolve(module, "mod")
    return None


def _import_path(dotted: str):
    """The object at ``dotted`` (a module path, then attributes), or None."""
    parts = dotted.split(".")
    for i in range(len(parts), 0, -1):
        module = sys.modules.get(".".join(parts[:i]))
        if module is not None:
            obj = module
            for part in parts[i:]:
                obj = getattr(obj, part, None)
            return obj
    return None


_ATTRIBUTES = re.compile(r"^Attributes\n-+\n(.*?)(?:\n\S[^\n]*\n-+\n|\Z)", re.S | re.M)


def _attribute_targets(app, doctree) -> None:
    """Entries of a class's numpydoc Attributes section become reference targets.

    Plain attributes (dataclass fields, values set by ``__init__``) have no entry of their
    own, so ``:attr:`tol``` in a method would find nothing, or another class's ``tol``.
    Each is noted as ``Class.name``, pointing at its class's description on its page;
    members that autodoc documents (properties, methods, commented fields) keep their own.
    """
    import inspect

    from sphinx import addnodes

    domain = app.env.get_domain("py")
    for desc in doctree.findall(addnodes.desc):
        if desc.get("domain") != "py" or desc.get("objtype") not in ("class", "exception"):
            continue
        for sig in desc.findall(addnodes.desc_signature):
            full, anchor = sig.get("fullname"), (sig.get("ids") or [None])[0]
            module = sig.get("module")
            if not full or not anchor:
                continue
            obj = _import_path(f"{module}.{full}" if module else full)
            if not isinstance(obj, type):
                continue
            section = _ATTRIBUTES.search(inspect.cleandoc(obj.__doc__ or ""))
            if not section:
                continue
            name = f"{module}.{full}" if module else full
            for match in re.finditer(r"^(\w+)(?:\s*:.*)?$", section.group(1), re.M):
                attr = match.group(1)
                member = inspect.getattr_static(obj, attr, None)
                if isinstance(member, (property, staticmethod, classmethod)) or callable(member):
                    continue
                if f"{name}.{attr}" not in domain.objects:
                    domain.note_object(f"{name}.{attr}", "attribute", anchor,
                                       location=(app.env.docname, 0))


def _finished(app, exception) -> None:
    if exception is not None or app.builder.format != "html":
        return
    outdir = Path(app.outdir)
    _copy_mathjax(app, outdir)
    for problem in check_links(outdir):
        logger.warning("internal link: %s", problem)


def setup(app):
    """Register the config value and the handlers with Sphinx."""
    app.add_config_value("lianpu_mathjax_source", "/usr/share/javascript/mathjax", "html")
    app.connect("include-read", _included)
    app.connect("missing-reference", _missing_reference)
    app.connect("doctree-read", _attribute_targets)
    app.connect("build-finished", _finished)
    return {"parallel_read_safe": True, "parallel_write_safe": True}

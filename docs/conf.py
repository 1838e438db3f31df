"""Sphinx configuration of headway's documentation site.

Sphinx with numpydoc is the scientific Python stack's choice (numpy, scipy and xarray document
themselves this way), so headway's numpydoc docstrings render as theirs do. The site joins:

- the Markdown pages of docs/ (the models and the topic pages), read as they are by myst-parser;
- the tutorials (docs/tutorials/) and the gallery of the paper's figures (docs/gallery/):
  sphinx-gallery scripts, run at build time, so a broken example breaks the build;
- the API reference (docs/api.rst): autosummary of the public names, numpydoc rendering.

Build with ``make docs`` (everything, the slow figures included). With the environment variable
``HEADWAY_DOCS_FAST=1`` only the tutorials and the quick figures are run; the scripts of the slow
figures are shown without their output (the test suite builds the site this way).
"""
from __future__ import annotations

import os
import re

import headway

# -- project -------------------------------------------------------------------------------------

project = "headway"
author = "The headway developers"
copyright = "The headway developers (MIT licence)"
release = headway.__version__
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "myst_parser",
    "sphinx_gallery.gen_gallery",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
templates_path = ["_templates"]
exclude_patterns = ["_build", "**.ipynb_checkpoints", "tutorials/README.rst", "gallery/README.rst"]

# -- Markdown pages (myst-parser) ------------------------------------------------------------------

# GitHub-style anchors of headings, so that links such as foil.md#far-wake-amalgamation work
myst_heading_anchors = 3
myst_enable_extensions = ["dollarmath"]

# -- API reference (autodoc, autosummary, numpydoc) ------------------------------------------------

autosummary_generate = True
autosummary_ignore_module_all = False  # a module's public names are its __all__
autosummary_imported_members = False
autodoc_typehints = "none"  # the types are in the numpydoc sections of the docstrings
autodoc_member_order = "bysource"
autodoc_default_options = {"show-inheritance": True}
numpydoc_show_class_members = False  # members are documented by the templates, not listed twice
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

# headway's docstrings are written to read as plain text too (``help()``): ``|c|`` is an absolute
# value, never a reST substitution (the project defines none). The pipes of running text are
# escaped before reST sees them; literal blocks (after ``::``), doctests, inline literals and roles,
# and lines that start with a pipe and a space (reST line blocks, table rows) are left as they are.
_INLINE_CODE = re.compile(r"(``.+?``|:[\w:+-]+:`[^`]*`|`[^`]*`_?)")


def _escape_pipes(line: str) -> str:
    parts = _INLINE_CODE.split(line)
    return "".join(p if i % 2 else re.sub(r"(?<!\\)\|", r"\\|", p) for i, p in enumerate(parts))


def _plain_text_pipes(app, what, name, obj, options, lines):
    literal_indent = None  # indentation of the paragraph that opened a literal block, or None
    in_doctest = False
    for i, line in enumerate(lines):
        stripped = line.lstrip()
        indent = len(line) - len(stripped)
        if literal_indent is not None:
            if not stripped or indent > literal_indent:
                continue
            literal_indent = None
        if in_doctest:
            if stripped:
                continue
            in_doctest = False
        if stripped.startswith(">>>"):
            in_doctest = True
            continue
        if "|" in line and not (stripped == "|" or stripped.startswith("| ")):
            lines[i] = _escape_pipes(line)
        if stripped.endswith("::"):
            literal_indent = indent


def setup(app):
    # after numpydoc (priority 500), on the reST it produces
    app.connect("autodoc-process-docstring", _plain_text_pipes, priority=600)

# -- tutorials and gallery (sphinx-gallery) --------------------------------------------------------

#: The figures of the gallery that take a minute or more: run by ``make docs``, not in fast mode.
SLOW_FIGURES = ("fig2", "fig5", "navigation", "cart_laws")
FAST = os.environ.get("HEADWAY_DOCS_FAST", "").strip().lower() not in ("", "0", "false", "no")

if FAST:
    # every tutorial, and the gallery's scripts but the slow ones (shown, not run)
    _slow = "|".join(re.escape(name) for name in SLOW_FIGURES)
    _pattern = rf"(tutorials[/\\]plot_|gallery[/\\]plot_(?!({_slow})\.py$))"
else:
    _pattern = r"[/\\]plot_"

sphinx_gallery_conf = {
    "examples_dirs": ["tutorials", "gallery"],
    "gallery_dirs": ["auto_tutorials", "auto_gallery"],
    "filename_pattern": _pattern,
    "within_subsection_order": "ExampleTitleSortKey",
    "download_all_examples": False,
    "remove_config_comments": True,
    "only_warn_on_example_error": False,  # an example that fails fails the build
    "matplotlib_animations": False,
    "show_memory": False,
    "min_reported_time": 1,
}

# -- HTML ------------------------------------------------------------------------------------------

html_theme = "pydata_sphinx_theme"
html_title = f"headway {release}"
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
}
html_show_sourcelink = False
html_static_path: list[str] = []

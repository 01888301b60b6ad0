"""Sphinx configuration of fuzzygear's documentation (``sphinx-build -W docs docs/_build/html``).

Pages are Markdown (myst-parser), the API reference comes from the docstrings (autodoc,
autosummary, numpydoc), the theme is pydata-sphinx-theme. The config reference
(``guide/config.md``) is not pasted: its table is put between the page's ``keys`` markers from
the schema itself (``fuzzygear.case.keys.markdown()``) as the page is read.
"""

import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
sys.path.insert(0, str(DOCS.parent / "src"))  # the source tree, installed or not

project = "fuzzygear"
author = "the fuzzygear developers"
copyright = "the fuzzygear developers"
release = version = "0.1.0"

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store"]
root_doc = "index"

myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 3

autosummary_generate = True
autodoc_default_options = {"members": True, "ignore-module-all": True}
autodoc_member_order = "bysource"
autodoc_typehints = "none"
numpydoc_show_class_members = False
numpydoc_xref_param_type = False

html_theme = "pydata_sphinx_theme"
html_title = "fuzzygear"
html_static_path = []
html_theme_options = {
    "navigation_depth": 2,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
}

KEYS_START, KEYS_END = "<!-- keys:start -->", "<!-- keys:end -->"


def insert_keys(text: str) -> str:
    """``text`` with the generated config table between its keys markers (a page without
    them is returned as it is)."""
    if KEYS_START not in text:
        return text
    from fuzzygear.case.keys import markdown

    head, rest = text.split(KEYS_START, 1)
    _, tail = rest.split(KEYS_END, 1)
    return f"{head}{KEYS_START}\n{markdown()}\n{KEYS_END}{tail}"


def _source_read(app, docname, source):
    source[0] = insert_keys(source[0])


def setup(app):
    app.connect("source-read", _source_read)

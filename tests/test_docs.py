"""The documentation says what the code does: the architecture page's layer table is the one
``tests/test_architecture.py`` enforces. (The config reference is generated from the schema,
tests/test_cli.py; the pages' Python blocks run, tests/test_examples.py; ``sphinx-build -W``
runs in .ci/run.)"""

import re

from .conftest import ROOT
from .test_architecture import LAYERS


def test_architecture_page_draws_the_layer_table():
    text = (ROOT / "docs" / "architecture.md").read_text()
    table = text.split("<!-- layers:start -->\n")[1].split("\n<!-- layers:end -->")[0]
    rows = {}
    for line in table.splitlines()[2:]:  # below the header and its rule
        layer, allowed = (cell.strip() for cell in line.strip("|").split("|"))
        rows[layer.strip("`")] = set(re.findall(r"`([\w.]+)`", allowed))
    assert rows == LAYERS
    # and every layer of the table is drawn in the page's diagram of the stack
    diagram = text.split("```text\n")[1].split("```")[0]
    for name in LAYERS:
        assert re.search(rf"(^|\s){re.escape(name)}(\s|$)", diagram, re.M), name


def test_the_api_reference_lists_every_public_module():
    # a module added without its entry would be missing from the site without a warning
    text = (ROOT / "docs" / "api" / "index.md").read_text()
    listed = set(re.findall(r"^\s+([a-z][\w.]*)$", text, re.M))
    src = ROOT / "src" / "fuzzygear"
    modules = set()
    for path in src.rglob("*.py"):
        parts = path.relative_to(src).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        if parts and not any(p.startswith("_") for p in parts):
            modules.add(".".join(parts))
    assert modules - listed == set()

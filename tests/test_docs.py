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

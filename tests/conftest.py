import signal
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "examples" / "paper.toml"

# The tests that send Ctrl-C (SIGINT) to a command need it to take it. A test run started in
# the background of a non-interactive shell (`./.ci/run &`) has SIGINT ignored, as POSIX
# asks, and every command it starts inherits that, rightly ignoring Ctrl-C; gmsh's
# initialize, which reset SIGINT to the default in this process, used to hide it. Handled
# here, SIGINT is the default again in each command started.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture(scope="session")
def paper_case():
    from fuzzygear.case import load_case

    return load_case(PAPER)


@pytest.fixture(scope="session")
def model_of(paper_case):
    """model_of({"model.tooth.k_phi": 1e9, ...}) builds the paper case with values replaced."""
    from fuzzygear.case import build_model

    def make(values=None, **kw):
        case = paper_case.with_values(values or {})
        if kw:
            data = case.model_dump()
            for key, val in kw.items():
                section, leaf = key.split("__")
                data[section][leaf] = val
            case = type(case).model_validate(data)
        return build_model(case)

    return make

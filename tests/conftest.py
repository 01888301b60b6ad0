from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "examples" / "paper.toml"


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

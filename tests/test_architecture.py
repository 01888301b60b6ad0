"""The package's shape: no import circle, each layer imports only the layers below it, no module
too long to read. Read from the source with ``ast``, every import counted (module-level and
inside functions), at module granularity."""

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "fuzzygear"
PACKAGE = "fuzzygear"

# what each layer may import, as module paths below fuzzygear (a path allows the modules under
# it); a layer always may import itself, and anyone the root package (fuzzygear.IMPORTED_AT)
LAYERS = {
    "errors": set(),
    "processes": set(),
    "fuzzy": {"errors"},  # it knows nothing of gears
    "geometry": {"errors", "output.csvtext"},  # a user's CSV read as the outputs' are
    "model": {"geometry", "errors"},
    "stiffness": {"geometry", "model", "errors"},
    # the solvers write their own results and caches whole (output.atomic: stdlib only) and
    # start processes (CalculiX, a pool, one a gear's coefficients) that die with the command
    "fem": {"geometry", "model", "output.atomic", "processes", "errors"},
    "ltca": {"geometry", "model", "fem", "output.atomic", "processes", "errors"},
    "case": {"geometry", "model", "stiffness", "fem", "ltca", "fuzzy", "errors"},
    "solve": {"case", "model", "fem", "ltca", "errors"},
    "output": {"case", "fuzzy", "model", "processes", "errors"},
    "study": {"case", "solve", "fuzzy", "model", "output", "processes", "errors"},
    "analysis": {"case", "solve", "model", "fem", "ltca", "stiffness", "output", "errors"},
    "commands": {"errors", "processes", "fuzzy", "geometry", "model", "stiffness", "fem", "ltca",
                 "case", "solve", "output", "study", "analysis"},
    "cli": {"commands", "output.terminal", "processes", "errors"},  # it takes SIGTERM
}
MAX_LINES = 500
KERNELS = {"model/_static_kernel.py", "model/_dynamic_kernel.py", "model/contact.py"}


def module_name(path: Path, root: Path = SRC) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join([PACKAGE, *parts])


def imports(path: Path, name: str, modules: set) -> set:
    """The package's modules that the file ``path`` (module ``name``) imports: ``import a.b``
    is a.b; ``from a import b`` is the module a.b where there is one, else a (its
    ``__init__``); relative imports resolved against the file's package."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                base = ".".join(base + ([node.module] if node.module else []))
            else:
                base = node.module
            for a in node.names:
                sub = f"{base}.{a.name}"
                out.add(sub if sub in modules else base)
    return {m for m in out if m in modules and m != name}


def import_graph(root: Path = SRC) -> dict:
    """{module: the package's modules it imports} over every file under ``root``."""
    files = {module_name(p, root): p for p in sorted(root.rglob("*.py"))}
    return {name: imports(path, name, set(files)) for name, path in files.items()}


def find_cycle(graph: dict):
    """One import circle of ``graph`` as [a, b, ..., a], or None."""
    state, stack = {}, []

    def visit(m):
        state[m] = "open"
        stack.append(m)
        for n in sorted(graph.get(m, ())):
            if state.get(n) == "open":
                return stack[stack.index(n):] + [n]
            if n not in state:
                found = visit(n)
                if found:
                    return found
        stack.pop()
        state[m] = "done"
        return None

    for m in sorted(graph):
        if m not in state:
            found = visit(m)
            if found:
                return found
    return None


def layer(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def layer_violations(graph: dict, layers: dict = LAYERS) -> list:
    """(importer, imported) pairs that the layer table does not allow; a module of a layer
    missing from the table is a violation in itself (importer, None)."""
    bad = []
    for m, targets in sorted(graph.items()):
        own = layer(m)
        if not own:
            continue  # the root package: the public API, lazy
        if own not in layers:
            bad.append((m, None))
            continue
        for t in sorted(targets):
            rel = t.removeprefix(PACKAGE + ".")
            if t == PACKAGE or layer(t) == own:
                continue
            if not any(rel == a or rel.startswith(a + ".") for a in layers[own]):
                bad.append((m, t))
    return bad


def long_files(root: Path = SRC, limit: int = MAX_LINES, exempt=KERNELS) -> list:
    """(path, lines) of the files over ``limit`` lines, the numba kernels aside."""
    out = []
    for p in sorted(root.rglob("*.py")):
        rel = p.relative_to(root).as_posix()
        n = len(p.read_text().splitlines())
        if n > limit and rel not in exempt:
            out.append((rel, n))
    return out


@pytest.fixture(scope="module")
def graph():
    return import_graph()


def test_no_import_circle(graph):
    cycle = find_cycle(graph)
    assert cycle is None, "import circle: " + " -> ".join(cycle)


def test_each_layer_imports_only_the_layers_it_may(graph):
    bad = layer_violations(graph)
    assert not bad, "imports across the layers: " + "; ".join(
        f"{m} is in no layer" if t is None else f"{m} imports {t}" for m, t in bad)


def test_no_module_is_longer_than_500_lines():
    assert not long_files(), f"over {MAX_LINES} lines: {long_files()}"


def test_the_graph_sees_every_kind_of_import(tmp_path):
    """The checks above can fail: each kind of import is an edge, and a circle, a forbidden
    layer, a file in no layer and a long file are each found."""
    pkg = tmp_path / PACKAGE
    for rel, text in {
        "__init__.py": "from .errors import E\n",
        "errors.py": "",
        "geometry/__init__.py": "from .gear import Gear\n",
        "geometry/gear.py": "def f():\n    from ..model import system\n",
        "model/__init__.py": "",
        "model/system.py": "import fuzzygear.geometry.gear\nfrom fuzzygear import errors\n",
        "study/runner.py": "from .. import geometry\nfrom ..geometry import Gear\n",
        "stray.py": "x = 1\n" * (MAX_LINES + 1),
    }.items():
        (pkg / rel).parent.mkdir(parents=True, exist_ok=True)
        (pkg / rel).write_text(text)
    g = import_graph(pkg)
    assert g["fuzzygear.geometry.gear"] == {"fuzzygear.model.system"}  # in a function
    assert g["fuzzygear.model.system"] == {"fuzzygear.geometry.gear", "fuzzygear.errors"}
    assert g["fuzzygear.study.runner"] == {"fuzzygear.geometry"}
    assert find_cycle(g) == ["fuzzygear.geometry.gear", "fuzzygear.model.system",
                             "fuzzygear.geometry.gear"]
    assert find_cycle({k: v - {"fuzzygear.model.system"} for k, v in g.items()}) is None
    bad = layer_violations(g, {**LAYERS, "study": {"errors"}})
    assert ("fuzzygear.geometry.gear", "fuzzygear.model.system") in bad
    assert ("fuzzygear.study.runner", "fuzzygear.geometry") in bad
    assert ("fuzzygear.stray", None) in bad
    assert ("fuzzygear.model.system", "fuzzygear.geometry.gear") not in bad
    assert long_files(pkg) == [("stray.py", MAX_LINES + 1)]

"""The package's layers (docs/architecture.md): imports go one way and no module is part of an
import circle. The import graph is read from the source with ``ast`` (every ``import`` and
``from ... import``, including the ones inside functions and under TYPE_CHECKING), so a lazy
import cannot hide a circle."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "gpnft"

# Lower layers first; a module may import its own layer's modules (peers inside one subpackage)
# and any lower layer, never a higher one. Layers on one level (plants, gp) are peers: neither
# imports the other (both build on controllers and config; what joins them sits above, in catalogue and sim).
LAYERS = [
    ("base", {"gpnft.errors", "gpnft.files", "gpnft.versions", "gpnft.kernels"}),
    ("config", {"gpnft.config"}),
    ("controllers", {"gpnft.controllers"}),
    ("plants", {"gpnft.plants"}),
    ("gp", {"gpnft.gp"}),
    ("catalogue", {"gpnft.catalogue"}),  # imports every built-in family
    ("sim", {"gpnft.sim"}),
    ("recording", {"gpnft.recording"}),
    ("studies", {"gpnft.studies"}),
    ("api and cli", {"gpnft.api", "gpnft.cli", "gpnft.__main__"}),
]


PEERS = [{"plants", "gp"}]  # layers on one level


def level_of(layer: int) -> int:
    """The layer's level: its index, where a peer shares the level of the first layer of its group."""
    name = LAYERS[layer][0]
    group = next((g for g in PEERS if name in g), {name})
    return min(i for i, (n, _) in enumerate(LAYERS) if n in group)


def goes_up(module: str, target: str) -> bool:
    """``module`` importing ``target`` leaves the layers: a higher level, or a peer layer on its own level."""
    a, b = layer_of(module), layer_of(target)
    return level_of(b) > level_of(a) or (level_of(b) == level_of(a) and a != b)


def module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules() -> dict[str, Path]:
    return {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def imports_of(name: str, path: Path, known: set[str]) -> set[str]:
    """The gpnft modules ``name`` imports (a ``from pkg import mod`` counts as importing pkg.mod)."""
    package = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package[: len(package) - node.level + 1] + ([base] if base else []))
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in known else base for a in node.names]
        else:
            continue
        out.update(t for t in targets if t in known and t != name)
    return out


def graph() -> dict[str, set[str]]:
    mods = modules()
    known = set(mods)
    return {m: imports_of(m, p, known) for m, p in mods.items() if m != "gpnft"}  # the facade imports lazily by name


def layer_of(module: str) -> int:
    for i, (_, prefixes) in enumerate(LAYERS):
        if any(module == p or module.startswith(p + ".") for p in prefixes):
            return i
    raise AssertionError(f"{module} is in no layer of tests/test_architecture.py")


def cycles(g: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in g.get(v, ()):
            if w not in g:
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(g):
        if v not in index:
            visit(v)
    return out


def test_the_graph_reader_sees_lazy_and_relative_imports(tmp_path):
    """The checker itself: a circle made only of a function-level relative import is found."""
    g = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert cycles(g) == [["a", "b", "c"]]
    g = graph()
    assert "gpnft.sim.loop" in g["gpnft.sim.runner"]  # a module-level relative import
    assert "gpnft.plants.mjcf" in g["gpnft.plants.kinds"]  # an import inside a function


def test_no_import_circle():
    assert cycles(graph()) == []


def test_imports_go_down_the_layers():
    bad = [
        f"{m} ({LAYERS[layer_of(m)][0]}) imports {t} ({LAYERS[layer_of(t)][0]})"
        for m, targets in graph().items()
        for t in sorted(targets)
        if goes_up(m, t)
    ]
    assert bad == []


def test_plants_and_gp_are_peers():
    """The checker itself: plants importing gp (or gp plants) is refused, as a higher layer would be."""
    assert goes_up("gpnft.plants.scenario", "gpnft.gp.methods") and goes_up("gpnft.gp.compensator", "gpnft.plants.base")
    assert not goes_up("gpnft.plants.scenario", "gpnft.controllers.registry") and not goes_up("gpnft.gp.exact", "gpnft.gp.io")
    assert goes_up("gpnft.plants.kinds", "gpnft.sim.loop") and not goes_up("gpnft.catalogue", "gpnft.gp.methods")


def loads_by_name(name: str, path: Path) -> set[str]:
    """The modules ``name`` loads with ``importlib.import_module`` of an absolute name: a string, a
    module-level string constant, or an f-string's constant start (``f"gpnft.controllers.{m}"``: its package)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    constants = {
        t.id: node.value.value
        for node in tree.body
        if isinstance(node, (ast.Assign, ast.AnnAssign)) and isinstance(node.value, ast.Constant)
        for t in (node.targets if isinstance(node, ast.Assign) else [node.target])
        if isinstance(t, ast.Name) and isinstance(node.value.value, str)
    }
    out = set()
    for node in ast.walk(tree):
        if not (isinstance(node, ast.Call) and node.args):
            continue
        f = node.func
        if (f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", None)) != "import_module":
            continue
        arg = node.args[0]
        if isinstance(arg, ast.Constant):
            target = arg.value
        elif isinstance(arg, ast.Name):
            target = constants.get(arg.id, "?")
        elif isinstance(arg, ast.JoinedStr) and arg.values and isinstance(arg.values[0], ast.Constant):
            target = arg.values[0].value.rstrip(".")
        else:
            target = "?"
        assert target != "?", f"{name}: import_module of a name this test cannot read"
        if not target.startswith("."):  # relative: the facade's own names, not part of the graph
            out.add(target)
    return out


def test_the_one_load_by_name_that_runs_up():
    """The configuration layer's registries load the built-in families by name when first read
    (gpnft/config/registries.py): an arrow no import statement shows. It is the only one running up."""
    known = set(modules())
    up = sorted(
        f"{m} -> {t}" for m, p in modules().items() if m != "gpnft" for t in loads_by_name(m, p) if t in known and goes_up(m, t)
    )
    assert up == ["gpnft.config.registries -> gpnft.catalogue"]


def test_every_module_imports_alone():
    """Each module imports in a fresh interpreter (no module relies on another having been imported first)."""
    import subprocess
    import sys

    names = sorted(m for m in modules() if m != "gpnft.__main__")
    code = (
        "import importlib, sys\n"
        "for n in sys.argv[1:]:\n"
        "    importlib.import_module(n)\n"
        "    for k in [k for k in sys.modules if k.startswith('gpnft')]:\n"
        "        del sys.modules[k]\n"
    )
    r = subprocess.run([sys.executable, "-c", code, *names], capture_output=True, text=True, cwd=PACKAGE.parent)
    assert r.returncode == 0, r.stderr[-2000:]

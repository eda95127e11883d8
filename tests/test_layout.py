"""The package's shape: no import cycles, no shadowed submodules, no private imports across
modules, a curated top level, functions short enough to read at once.

Every check reads the source with :mod:`ast` (an independent look at what the files say), so a
regression fails here before it confuses a user.
"""

from __future__ import annotations

import ast
import importlib
import pkgutil
from pathlib import Path

import pytest

import mothbem

PKG_DIR = Path(mothbem.__file__).parent
#: Constructors that import their outline code when called (shapely, heavy): the one kind of
#: function-level import the layout allows to point back, and only within their own
#: subpackage (test_lazy_constructors_stay_in_their_subpackage).
LAZY_CONSTRUCTORS = {"from_outline", "from_outlines"}
#: Deprecated methods that forward to their replacement in another subpackage for one release
#: (each must warn: test_deprecated_shims_warn). Remove an entry with its method.
DEPRECATED_SHIMS = {
    ("mothbem.geometry.morphology", "from_toml"),
    ("mothbem.geometry.morphology", "to_toml"),
}
MAX_FUNCTION_LINES = 120
# "about 40": the stages have grown by sweeps, sobol, sensitivity and calibration
MAX_TOP_LEVEL_NAMES = 48  # + stability, simulate (flight dynamics)


def _modules() -> dict[str, Path]:
    out = {}
    for path in PKG_DIR.rglob("*.py"):
        rel = path.relative_to(PKG_DIR.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


MODULES = _modules()


def _resolve(module: str, node: ast.ImportFrom) -> str:
    if node.level == 0:
        return node.module or ""
    base = module.split(".")
    if not MODULES[module].name == "__init__.py":
        base = base[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _imports(module: str) -> list[tuple[str, str, bool, str | None]]:
    """(imported module, imported name or '', at module level, enclosing function)."""
    tree = ast.parse(MODULES[module].read_text(encoding="utf-8"))
    found: list[tuple[str, str, bool, str | None]] = []

    def visit(node: ast.AST, func: str | None, top: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                visit(child, child.name, False)
            elif isinstance(child, ast.If) and "TYPE_CHECKING" in ast.unparse(child.test):
                continue  # annotations only: never executed
            elif isinstance(child, ast.ImportFrom):
                target = _resolve(module, child)
                for alias in child.names:
                    found.append((target, alias.name, top, func))
            elif isinstance(child, ast.Import):
                for alias in child.names:
                    found.append((alias.name, "", top, func))
            else:
                visit(child, func, top)

    visit(tree, None, True)
    return found


def _edges(include_lazy: bool) -> dict[str, set[str]]:
    graph: dict[str, set[str]] = {m: set() for m in MODULES}
    for mod in MODULES:
        for target, name, top, func in _imports(mod):
            if not target.startswith("mothbem") or (target, name) == ("mothbem", "_core"):
                continue  # the compiled kernel imports nothing of the package
            if not top and (
                not include_lazy or func in LAZY_CONSTRUCTORS or (mod, func) in DEPRECATED_SHIMS
            ):
                continue
            full = f"{target}.{name}" if f"{target}.{name}" in MODULES else target
            if full in MODULES and full != mod:
                graph[mod].add(full)
    return graph


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def dfs(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt) :] + [nxt]
            if nxt not in state and (found := dfs(nxt)):
                return found
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (found := dfs(node)):
            return found
    return None


def test_module_graph_has_no_cycle_lazy_imports_included():
    assert _cycle(_edges(include_lazy=True)) is None


def _stage(m: str) -> str:
    return ".".join(m.split(".")[:2])


def test_lazy_constructors_stay_in_their_subpackage():
    """An exempt constructor's function-level imports go only to its own subpackage."""
    bad = []
    for mod in MODULES:
        for target, name, top, func in _imports(mod):
            if not top and func in LAZY_CONSTRUCTORS and target.startswith("mothbem"):
                if _stage(target) != _stage(mod):
                    bad.append(f"{mod}.{func} imports {target}.{name}")
    assert bad == []


def test_geometry_does_not_import_io():
    """One direction: io's readers build geometry objects; nothing in mothbem.geometry imports
    mothbem.io, at module level or in a function (the deprecated shims aside, until removed)."""
    bad = []
    for mod in MODULES:
        if _stage(mod) != "mothbem.geometry":
            continue
        for target, name, _, func in _imports(mod):
            full = f"{target}.{name}" if name else target
            if (target == "mothbem" and name == "io") or _stage(full) == "mothbem.io":
                if (mod, func) not in DEPRECATED_SHIMS:
                    bad.append(f"{mod} ({func or 'module level'}) imports {full}")
    assert bad == []
    readers = {t for t, _, top, _ in _imports("mothbem.io.moth_file") if top}
    assert "mothbem.geometry.morphology" in readers  # the direction that stays


def test_deprecated_shims_warn(tmp_path):
    """Each exempt shim is a deprecated forwarder: it warns, naming its replacement, and gives
    what the replacement gives."""
    moth = mothbem.example_moth()
    assert {f for _, f in DEPRECATED_SHIMS} == {"from_toml", "to_toml"}
    with pytest.warns(DeprecationWarning, match=r"mothbem\.write_moth"):
        moth.to_toml(tmp_path / "m.toml")
    with pytest.warns(DeprecationWarning, match=r"mothbem\.read_moth"):
        back = mothbem.Moth.from_toml(tmp_path / "m.toml")
    direct = mothbem.read_moth(tmp_path / "m.toml")
    assert back.wing.area == direct.wing.area and back.body.mass == direct.body.mass


def _hidden_imports(path: Path) -> list[str]:
    """Calls that import a mothbem module by a string the graph cannot see."""
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if not isinstance(node, ast.Call) or not node.args:
            continue
        name = ast.unparse(node.func)
        if name.split(".")[-1] not in ("import_module", "__import__", "optional_import"):
            continue
        first = node.args[0]
        text = first.value if isinstance(first, ast.Constant) else None
        if isinstance(first, ast.JoinedStr) and isinstance(first.values[0], ast.Constant):
            text = first.values[0].value  # an f-string: its literal start
        if isinstance(text, str) and text.startswith("mothbem"):
            out.append(f"{path.name}:{node.lineno}: {ast.unparse(node)}")
    return out


def test_no_hidden_imports_of_the_package():
    """Every import of a mothbem module is an import statement the graphs above see (the top
    level's PEP 562 table, checked by its own test, is by variable)."""
    bad = [hit for mod, path in MODULES.items() for hit in _hidden_imports(path)]
    assert bad == []


def test_hidden_import_finder_finds_them(tmp_path):
    """The finder itself, on a probe with three hidden imports and two that are not."""
    probe = tmp_path / "probe.py"
    probe.write_text(
        "import importlib\n"
        'a = importlib.import_module("mothbem.model")\n'
        'b = __import__("mothbem.io")\n'
        'c = importlib.import_module(f"mothbem.{x}")\n'
        'd = importlib.import_module("numpy")\n'
        'e = importlib.import_module(f"{__name__}.{x}")\n',
        encoding="utf-8",
    )
    assert [h.split(":")[1] for h in _hidden_imports(probe)] == ["2", "3", "4"]


def test_subpackage_graph_has_no_cycle():
    """Stages depend one way: collapse modules to their subpackage and look again."""

    def stage(m: str) -> str:
        parts = m.split(".")
        return ".".join(parts[:2])

    graph: dict[str, set[str]] = {}
    for mod, targets in _edges(include_lazy=False).items():
        graph.setdefault(stage(mod), set())
        for t in targets:
            if stage(t) != stage(mod) and stage(mod) != "mothbem":
                graph[stage(mod)].add(stage(t))
                graph.setdefault(stage(t), set())
    assert _cycle(graph) is None


def test_no_private_names_imported_across_modules():
    bad = []
    for mod in MODULES:
        for target, name, _, _ in _imports(mod):
            if target.startswith("mothbem") and name.startswith("_") and name != "__version__":
                if target in ("mothbem._core",) or name == "_core":
                    continue
                bad.append((mod, target, name))
    assert bad == []


@pytest.mark.parametrize(
    "package", sorted(m for m, p in MODULES.items() if p.name == "__init__.py")
)
def test_no_submodule_is_shadowed(package):
    pkg = importlib.import_module(package)
    for info in pkgutil.iter_modules(pkg.__path__):
        if info.name == "__main__":
            continue  # running it is the command line
        sub = importlib.import_module(f"{package}.{info.name}")
        assert getattr(pkg, info.name, sub) is sub, f"{package}.{info.name} is not the module"


def test_top_level_is_curated():
    names = mothbem.__all__
    assert len(names) == len(set(names))
    assert len(names) <= MAX_TOP_LEVEL_NAMES
    for name in names:
        assert hasattr(mothbem, name), name
    for stage in (
        "conventions",
        "geometry",
        "io",
        "tracks",
        "kinematics",
        "model",
        "equilibrium",
        "configurations",
        "reference",
        "output",
        "cli",
    ):
        module = importlib.import_module(f"mothbem.{stage}")
        assert getattr(mothbem, stage) is module


def test_every_module_declares_all():
    missing = []
    for mod, path in MODULES.items():
        if path.name in ("__main__.py",) or mod == "mothbem":
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        names = {
            t.id
            for n in tree.body
            if isinstance(n, ast.Assign)
            for t in n.targets
            if isinstance(t, ast.Name)
        }
        if "__all__" not in names:
            missing.append(mod)
    assert missing == []


def test_no_attributes_set_on_classes_from_outside():
    bad = []
    for mod, path in MODULES.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in tree.body:
            if isinstance(node, ast.Assign):
                for t in node.targets:
                    if isinstance(t, ast.Attribute) and isinstance(t.value, ast.Name):
                        bad.append(f"{mod}: {ast.unparse(t)}")
    assert bad == []


def _docstring_lines(node: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    first = node.body[0] if node.body else None
    if isinstance(first, ast.Expr) and isinstance(getattr(first, "value", None), ast.Constant):
        if isinstance(first.value.value, str):
            return first.end_lineno - first.lineno + 1
    return 0


def test_functions_are_short():
    """At most MAX_FUNCTION_LINES lines a function, its docstring not counted (a docstring
    names one parameter a line, so a function with many parameters has a long one)."""
    long = []
    for mod, path in MODULES.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1 - _docstring_lines(node)
                if n > MAX_FUNCTION_LINES:
                    long.append(f"{mod}.{node.name}: {n} lines")
    assert long == []


def test_version_is_defined_once():
    import tomllib

    from mothbem._version import __version__

    root = Path(__file__).resolve().parents[1]
    meta = tomllib.loads((root / "pyproject.toml").read_text(encoding="utf-8"))
    assert meta["project"]["version"] == __version__ == mothbem.__version__

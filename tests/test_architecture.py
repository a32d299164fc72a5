"""The layout's rules, read from the source: layers, no import circles, small modules.

Imports are read with :mod:`ast` from every module of ``potplan``, ``baselines`` and
``benchmarks``, at module level and inside functions alike (a deferred import is still a
dependency), and resolved to the suite's modules.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from support import REPO

PACKAGES = ("potplan", "baselines", "benchmarks")
MAX_MODULE_LINES = 450  # "about 400"
MAX_FUNCTION_LINES = 70  # "about 60"
#: functions that are one algorithm's loop (or one table of options), allowed to be long
LONG_FUNCTIONS = {
    "benchmarks.world.loader.parse_scene", "benchmarks.harness.dynamic.run_dynamic",
    "potplan.globalmap.findpath.find_path", "benchmarks.report.claims.thick_claim",
    "benchmarks.report.figures.set_plots", "baselines.reactive.ReactivePlanner.solve",
    "potplan.globalmap.astar.astar_kernel", "benchmarks.report.render.document",
    "benchmarks.harness.isolation.run_many",
    "potplan.globalmap.ours.exact_distance.octile_kernel",
    "potplan.globalmap.ours.toward_ring.ring_kernel",  # the 8 moves written out
    "potplan.globalmap.ours.wave26.kernel26",  # generated: every move written out
}


def _modules() -> dict[str, Path]:
    out = {}
    for pkg in PACKAGES:
        for f in sorted((REPO / pkg).rglob("*.py")):
            parts = list(f.relative_to(REPO).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = f
    return out


MODULES = _modules()


def _is_package(name: str) -> bool:
    return MODULES[name].name == "__init__.py"


def _imported_by_call(node: ast.Call) -> str:
    """The module an ``importlib.import_module("a.b")`` (or ``import_module``, or
    ``__import__``) call names by a constant, else ''."""
    f = node.func
    called = f.attr if isinstance(f, ast.Attribute) else f.id if isinstance(f, ast.Name) else ""
    if called not in ("import_module", "__import__") or not node.args:
        return ""
    arg = node.args[0]
    return arg.value if isinstance(arg, ast.Constant) and isinstance(arg.value, str) else ""


def _imports(name: str) -> set[str]:
    """The suite's modules that module ``name`` imports."""
    tree = ast.parse(MODULES[name].read_text(encoding="utf-8"))
    package = name if _is_package(name) else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.Call) and _imported_by_call(node):
            targets = [_imported_by_call(node)]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            targets = [mod] + [f"{mod}.{a.name}" for a in node.names]
        else:
            continue
        for t in targets:
            while t and t not in MODULES:
                t = t.rpartition(".")[0]
            if t and t != name:
                found.add(t)
    return found


GRAPH = {name: _imports(name) for name in MODULES}


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph[v]:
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

    for v in graph:
        if v not in index:
            visit(v)
    return out


def _edges_into(source_prefix: str, target_prefixes: tuple[str, ...]) -> list[str]:
    bad = []
    for name, deps in GRAPH.items():
        if name == source_prefix or name.startswith(source_prefix + "."):
            bad += [f"{name} -> {d}" for d in deps
                    if any(d == t or d.startswith(t + ".") for t in target_prefixes)]
    return bad


def test_imports_by_a_call_are_imports_too():
    call = ast.parse("importlib.import_module('benchmarks.cli.run')").body[0].value
    assert _imported_by_call(call) == "benchmarks.cli.run"
    assert _imported_by_call(ast.parse("import_module(name)").body[0].value) == ""


def test_the_circle_finder_finds_circles():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert _cycles(graph) == [["a", "b", "c"]]


def test_there_is_no_import_circle():
    # package __init__ -> its own submodules is how a package exposes them, not a circle
    graph = {n: {d for d in deps if not (_is_package(n) and d.startswith(n + "."))}
             for n, deps in GRAPH.items()}
    assert _cycles(graph) == []


@pytest.mark.parametrize("source, forbidden", [
    ("potplan", ("baselines", "benchmarks")),
    ("baselines", ("benchmarks",)),
    ("benchmarks.world", ("benchmarks.harness", "benchmarks.report", "benchmarks.cli",
                          "baselines")),
    ("benchmarks.harness", ("benchmarks.report", "benchmarks.cli")),
    ("benchmarks.report", ("benchmarks.cli",)),
])
def test_imports_point_down_the_layers(source, forbidden):
    assert _edges_into(source, forbidden) == []


# -- potplan shows the paper (issue 25) ----------------------------------------------------
#: what stands at potplan's top: the OMPL planner, the Problem seam, config, errors, the
#: warm-up, the finder of the 0.1 names, and the paper's two maps
POTPLAN_TOP = {"potplan", "potplan._moved", "potplan.planner", "potplan.problem",
               "potplan.config", "potplan.errors", "potplan.warm", "potplan.globalmap",
               "potplan.localmap",
               # our extension's OMPL planner for SE(2) (its steps: globalmap/ours/slices)
               "potplan.sliced"}
#: our extensions of the paper, each in an ``ours`` subpackage of the map it extends
OURS = ("potplan.globalmap.ours", "potplan.localmap.ours")
#: the modules that pick between the paper's step and ours by the config (and say so)
ASSEMBLY = {"potplan.globalmap.field", "potplan.globalmap.pipeline", "potplan.localmap"}


def _is_ours(name: str) -> bool:
    return any(name == o or name.startswith(o + ".") for o in OURS)


def _papers_modules() -> list[str]:
    return [n for n in MODULES if n.startswith(("potplan.globalmap", "potplan.localmap"))
            and not _is_ours(n) and n not in ASSEMBLY]


def test_potplan_is_laid_out_as_the_papers_two_maps():
    top = {n for n in MODULES if n.startswith("potplan") and n.count(".") <= 1}
    assert top == POTPLAN_TOP
    assert {"potplan.globalmap.grown", "potplan.globalmap.scanline",
            "potplan.globalmap.potentials", "potplan.globalmap.astar",
            "potplan.localmap.snapshot", "potplan.localmap.subgoals"} <= set(_papers_modules())


def test_the_global_map_is_potplans_bottom_layer():
    bad = [f"{n} -> {d}" for n, deps in GRAPH.items() if n.startswith("potplan.globalmap")
           for d in deps if d.startswith("potplan") and not d.startswith("potplan.globalmap")]
    assert bad == []


def test_the_papers_modules_import_none_of_our_extensions():
    bad = [f"{n} -> {d}" for n in _papers_modules() for d in GRAPH[n] if _is_ours(d)]
    assert bad == []


def test_the_extension_rule_finds_an_import_of_ours():
    graph = dict(GRAPH, **{"potplan.globalmap.astar": {"potplan.globalmap.ours.exact_distance"}})
    bad = [f"{n} -> {d}" for n in _papers_modules() for d in graph[n] if _is_ours(d)]
    assert bad == ["potplan.globalmap.astar -> potplan.globalmap.ours.exact_distance"]


def test_each_module_says_whose_method_it_holds():
    for name in MODULES:
        if not name.startswith(("potplan.globalmap", "potplan.localmap")):
            continue
        doc = ast.get_docstring(ast.parse(MODULES[name].read_text(encoding="utf-8"))) or ""
        if _is_ours(name):
            assert "our extension" in doc.lower(), name  # named as ours
        else:
            assert "6.2" in doc, name  # cites the paper's section it implements


def test_no_local_planner_branches_on_the_config_enum():
    # the config's enum picks the class from the package's table, nowhere else
    for name in MODULES:
        if name.startswith("potplan.localmap.") or name.startswith("potplan.globalmap"):
            assert "LocalSearch" not in MODULES[name].read_text(encoding="utf-8"), name


def test_the_registry_is_a_leaf():
    # variants (a planner's config with fields set, named by them) are part of it
    assert GRAPH["baselines.registry"] <= {"potplan.errors", "potplan", "baselines.variants"}
    assert GRAPH["baselines.variants"] <= {"potplan.errors", "potplan"}


def test_the_layers_import():
    import benchmarks.harness  # noqa: F401
    import benchmarks.report  # noqa: F401
    import benchmarks.world  # noqa: F401


def test_modules_are_small():
    long = {n: len(f.read_text().splitlines()) for n, f in MODULES.items()}
    assert {n: k for n, k in long.items() if k > MAX_MODULE_LINES} == {}


def test_functions_are_short_unless_they_are_one_algorithms_loop():
    too_long = []
    for name, f in MODULES.items():
        tree = ast.parse(f.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.ClassDef):
                for item in node.body:
                    if isinstance(item, (ast.FunctionDef, ast.AsyncFunctionDef)):
                        item.qual = f"{name}.{node.name}.{item.name}"
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                qual = getattr(node, "qual", f"{name}.{node.name}")
                lines = node.end_lineno - node.lineno + 1
                if lines > MAX_FUNCTION_LINES and qual not in LONG_FUNCTIONS:
                    too_long.append(f"{qual}: {lines} lines")
    assert too_long == []


def test_every_package_says_what_it_holds_and_may_import():
    for name in MODULES:
        if _is_package(name) and name.count(".") <= 1 and name != "benchmarks.perf":
            doc = ast.get_docstring(ast.parse(MODULES[name].read_text())) or ""
            assert "import" in doc.lower() and len(doc) > 200, name


# -- the judge shares no code with the contestants (DESIGN: "The judge is independent") --
#: the certifier, the references, the space-time oracle and the geometry they build with
JUDGE = ("benchmarks.world.collision", "benchmarks.world.reference",
         "benchmarks.world.reference3d", "benchmarks.world.oracle", "benchmarks.world.shapes")
#: what the judge may take from potplan: the problem's data types, nothing that computes
DATA_TYPES = {"potplan.problem": {"Perception", "Problem", "SensorConfig", "FailureCode",
                                  "Observation"},
              "potplan.globalmap.pipeline": {"PlanningGeometry"},
              # the suite's error base (benchmarks.errors derives from it): no computation
              "potplan.errors": {"PotplanError"},
              "potplan.globalmap.ours.raster_layers": {"OccupancyLayer"}}


def _potplan_imports(source: str) -> list[tuple[str, str]]:
    """(module, name) of every potplan import in ``source`` (``import potplan.x`` gives
    (potplan.x, '*'): a whole module is never a data type)."""
    out = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            out += [(a.name, "*") for a in node.names if a.name.split(".")[0] == "potplan"]
        elif isinstance(node, ast.ImportFrom) and not node.level and node.module \
                and node.module.split(".")[0] == "potplan":
            out += [(node.module, a.name) for a in node.names]
    return out


def _judge_closure() -> set[str]:
    """The judge's modules and every module of the suite they import, transitively."""
    seen, todo = set(), list(JUDGE)
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        todo += [d for d in GRAPH[name] if d.startswith("benchmarks.")]
    return seen


def _not_data(imports) -> list[tuple[str, str]]:
    return [(m, n) for m, n in imports if n not in DATA_TYPES.get(m, set())]


def test_the_judge_imports_only_potplans_data_types():
    closure = _judge_closure()
    assert set(JUDGE) <= closure and "benchmarks.world.scene" in closure
    bad = {name: _not_data(_potplan_imports(MODULES[name].read_text(encoding="utf-8")))
           for name in sorted(closure)}
    assert {k: v for k, v in bad.items() if v} == {}


def test_the_judge_rule_refuses_a_planner_import_in_the_certifier():
    certifier = MODULES["benchmarks.world.collision"].read_text(encoding="utf-8")
    for line in ("from potplan.globalmap.geometry import convex_hull_2d\n",
                 "import potplan.globalmap.ours.raster_layers\n",
                 "    from potplan.globalmap.pipeline import GeometryChecker\n"):
        broken = certifier.replace("import fcl\n", "import fcl\n" + line.strip() + "\n", 1)
        assert _not_data(_potplan_imports(broken)), line
    assert _not_data(_potplan_imports(certifier)) == []


def _compiled_without_refcounts_calls_only_likewise(module_names) -> list[str]:
    """Functions compiled with ``_nrt=False`` (numba without reference counting: the hot
    helpers) whose compiled callees are neither ``_nrt=False`` nor inlined at numba's IR
    level.  Such a callee is compiled in the caller's context the first time it is
    needed: if it allocates, that fails, or not, depending on which path compiled it
    first (a 3D wave's re-key did, in a process that had not run a 2D wave before)."""
    import importlib
    import inspect

    from numba.core.registry import CPUDispatcher

    bad = []
    for name in module_names:
        module = importlib.import_module(name)
        for attr, fn in vars(module).items():
            if not isinstance(fn, CPUDispatcher) or fn.py_func.__module__ != name:
                continue
            if fn.targetoptions.get("_nrt", True):
                continue
            todo, seen = [fn], set()
            while todo:
                f = todo.pop()
                if id(f) in seen:
                    continue
                seen.add(id(f))
                tree = ast.parse(inspect.getsource(f.py_func).lstrip())
                for node in ast.walk(tree):
                    if not isinstance(node, ast.Call) or not isinstance(node.func, ast.Name):
                        continue
                    callee = f.py_func.__globals__.get(node.func.id)
                    if not isinstance(callee, CPUDispatcher):
                        continue
                    opts = callee.targetoptions
                    if opts.get("inline") == "always":
                        todo.append(callee)  # compiled inside the caller: its callees too
                    elif opts.get("_nrt", True):
                        bad.append(f"{name}.{attr} -> {node.func.id}")
    return sorted(set(bad))


def test_functions_without_reference_counting_call_only_functions_without_it():
    names = [n for n in MODULES if n.startswith("potplan")]
    assert _compiled_without_refcounts_calls_only_likewise(names) == []

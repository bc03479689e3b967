"""The import rules of docs/architecture.md, read from the source with ``ast`` (no module is imported):
no cycles among the package's modules (counting imports inside functions too), project imports inside
functions only where they defer Exudyn or numba, Exudyn only in ``mbs/`` and the reduction, nothing in the
package importing ``models/``, and no absolute machine paths in the repository's text files."""

import ast
import re
import subprocess
from pathlib import Path

import pytest

import gearbox_mbs

PKG = Path(gearbox_mbs.__file__).resolve().parent
REPO = PKG.parent

#: importer prefix → target prefixes it may import inside a function (docs/architecture.md, "What may import what")
DEFERRED = {
    "gearbox_mbs.cli": ("gearbox_mbs",),                     # one command loads its own modules when it runs
    "gearbox_mbs.simulation": ("gearbox_mbs.mbs",),          # Exudyn when a model is built
    "gearbox_mbs.contact.mesh_force": ("gearbox_mbs.contact.mesh_kernel",),   # numba kernel on first use
    "gearbox_mbs.mbs": ("gearbox_mbs.contact.mesh_kernel", "gearbox_mbs.mbs.shaft_kernel",
                        "gearbox_mbs.mbs.lie_group_kernel"),
    "gearbox_mbs.workflows.validation": ("gearbox_mbs.mbs",),
}


def _modules():
    mods = {}
    for f in PKG.rglob("*.py"):
        name = ".".join(f.relative_to(PKG.parent).with_suffix("").parts)
        mods[name.removesuffix(".__init__")] = f
    return mods


def _imports(tree, mods):
    """(target module, inside a function?, line) for every gearbox_mbs import outside ``if TYPE_CHECKING``."""
    out = []

    def resolve(name):
        while name and name not in mods:
            name = name.rpartition(".")[0]
        return name

    def visit(node, in_func):
        for ch in ast.iter_child_nodes(node):
            if isinstance(ch, ast.If) and getattr(ch.test, "id", "") == "TYPE_CHECKING":
                continue
            inner = in_func or isinstance(ch, (ast.FunctionDef, ast.AsyncFunctionDef))
            if isinstance(ch, ast.Import):
                out.extend((resolve(a.name), inner, ch.lineno) for a in ch.names if a.name.startswith("gearbox_mbs"))
            elif isinstance(ch, ast.ImportFrom) and ch.level == 0 and (ch.module or "").startswith("gearbox_mbs"):
                for a in ch.names:
                    full = f"{ch.module}.{a.name}"
                    out.append((full if full in mods else resolve(ch.module), inner, ch.lineno))
            visit(ch, inner)
    visit(tree, False)
    return out


@pytest.fixture(scope="module")
def trees():
    """Module name → (file, parsed source), read once for all tests."""
    return {m: (f, ast.parse(f.read_text())) for m, f in _modules().items()}


@pytest.fixture(scope="module")
def graph(trees):
    mods = {m: f for m, (f, _) in trees.items()}
    return mods, {m: _imports(tree, mods) for m, (_, tree) in trees.items()}


def test_no_import_cycles(graph):
    mods, imp = graph
    edges = {m: {t for t, _, _ in imp[m] if t and t != m} for m in mods}
    state, stack = {}, []

    def dfs(v):                      # colour DFS; a grey target closes a cycle
        state[v] = 1
        stack.append(v)
        for w in sorted(edges[v]):
            if state.get(w) == 1:
                raise AssertionError("import cycle: " + " -> ".join(stack[stack.index(w):] + [w]))
            if w not in state:
                dfs(w)
        stack.pop()
        state[v] = 2
    for m in sorted(mods):
        if m not in state:
            dfs(m)


def test_imports_inside_functions_only_defer_exudyn_or_numba(graph):
    mods, imp = graph
    bad = [f"{m}:{line} imports {t} inside a function" for m in sorted(mods) for t, inner, line in imp[m]
           if inner and t != m and not any(m.startswith(src) and t.startswith(dst)
                                           for src, dsts in DEFERRED.items() for dst in dsts)]
    assert not bad, "\n".join(bad)


def test_exudyn_only_in_the_engine_and_nothing_imports_models(trees):
    for f, tree in trees.values():
        rel = f.relative_to(PKG).as_posix()
        names = [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
        names += [n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.level == 0]
        if any(n == "exudyn" or n.startswith("exudyn.") for n in names):
            assert rel.startswith("mbs/") or rel == "fem/craig_bampton.py", f"{rel} imports Exudyn"
        assert not any(n == "models" or n.startswith("models.") for n in names), f"{rel} imports models/"


def test_no_absolute_machine_paths_in_the_repository():
    files = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True).stdout.split()
    if not files:
        pytest.skip("not a git checkout")
    pat = re.compile(r"(?<![\w.])/(?:work|home|root|tmp/[\w-]+|Users)/[\w.-]+")
    hits = []
    for rel in files:
        if not rel.endswith((".py", ".md", ".toml", ".txt", ".json", ".cfg", ".yml")) or rel.startswith(".ci/"):
            continue
        for i, line in enumerate((REPO / rel).read_text(errors="replace").splitlines(), 1):
            if pat.search(line):
                hits.append(f"{rel}:{i}: {line.strip()[:100]}")
    assert not hits, "\n".join(hits)

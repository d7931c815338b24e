"""The package's layout rules (STYLE.md, issue 25): no import cycle between pixelview's
modules, counting the imports inside functions (they run too, only later); an import inside a
function says beside it why it is there (``# heavy: ...`` or ``# optional: ...``); no module
over 400 lines. Read from the source with ``ast``: nothing is imported."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pixelview

ROOT = Path(pixelview.__file__).resolve().parent
MAX_LINES = 400
#: imports inside functions, at most: 33 when this ceiling was set (issue 25 item 5; 105 before,
#: 218 before that): the window toolkit, Pillow, trimesh, DracoPy, matplotlib, OpenCV, psutil,
#: Dask, watchfiles and the library API kept off ``import pixelview`` and the command line's
#: parse. A new one needs a module that is heavy or optional for its importer; else import it
#: at the top
MAX_INNER_IMPORTS = 36
#: cycles landed while this test was written, each with the fix due (a cycle not named here
#: fails, and so does one named here that is gone: take it off the list)
KNOWN_CYCLES: dict = {}
#: modules over MAX_LINES today, each being split by the session that edits it (issue 25
#: item 5); a module not named here fails, and so does one named here that is short again
#: (take it off the list)
KNOWN_LONG: dict = {}


def modules() -> dict[str, Path]:
    """Dotted name -> file of every module of the package (a package is its __init__)."""
    out = {}
    for path in sorted(ROOT.rglob("*.py")):
        parts = ("pixelview",) + path.relative_to(ROOT).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _imported(name: str, path: Path, tree: ast.AST, known) -> set[str]:
    """The package modules ``name`` imports anywhere in its file (TYPE_CHECKING blocks left
    out: they never run)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()

    def visit(node) -> None:
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            for child in node.orelse:
                visit(child)
            return
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name in known)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            for a in node.names:      # ``from . import x``: the submodule x, else mod's name
                if f"{mod}.{a.name}" in known:
                    found.add(f"{mod}.{a.name}")
                elif mod in known:
                    found.add(mod)
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    found.discard(name)
    return found


def import_graph() -> dict[str, set[str]]:
    mods = modules()
    graph = {}
    for name, path in mods.items():
        graph[name] = _imported(name, path, ast.parse(path.read_text()), mods)
    # (importing a.b.c first runs the packages a and a.b: Python's, not an edge of a.b.c)
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []
    counter = [0]

    def strong(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                strong(w)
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

    for v in sorted(graph):
        if v not in index:
            strong(v)
    return out


def test_the_cycle_finder_finds_a_cycle():
    g = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert cycles(g) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_no_import_cycles():
    found = {tuple(c) for c in cycles(import_graph())}
    new = found - set(KNOWN_CYCLES)
    assert not new, "import cycles (counting imports inside functions): " + "; ".join(
        " <-> ".join(c) for c in sorted(new))
    gone = set(KNOWN_CYCLES) - found
    assert not gone, f"{sorted(gone)} are no cycles any more: off KNOWN_CYCLES"


def test_imports_inside_functions_say_why():
    """Heavy (a module the rest of its importer does not need, e.g. the window toolkit or
    moderngl kept out of the command line's parser) or optional (may be missing); everything
    else is imported at the top of the module."""
    silent = []
    for name, path in modules().items():
        src = path.read_text().splitlines()
        for f in ast.walk(ast.parse("\n".join(src))):
            if not isinstance(f, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for x in ast.walk(f):
                if isinstance(x, (ast.Import, ast.ImportFrom)):
                    near = " ".join(src[max(0, x.lineno - 2):x.end_lineno])
                    if not re.search(r"#.*\b(heavy|optional)\b", near):
                        silent.append(f"{name}:{x.lineno}: {src[x.lineno - 1].strip()}")
    assert not silent, "imports inside functions without '# heavy: ...' or '# optional: " \
        "...' beside them (else import at the top):\n" + "\n".join(silent)


def inner_imports() -> list[str]:
    """Every import statement inside a function of the package (a nested function's once)."""
    found = {}
    for name, path in modules().items():
        src = path.read_text().splitlines()
        for f in ast.walk(ast.parse("\n".join(src))):
            if isinstance(f, (ast.FunctionDef, ast.AsyncFunctionDef)):
                for x in ast.walk(f):
                    if isinstance(x, (ast.Import, ast.ImportFrom)):
                        found[(name, x.lineno)] = f"{name}:{x.lineno}: {src[x.lineno - 1].strip()}"
    return sorted(found.values())


def test_the_imports_inside_functions_stay_few():
    found = inner_imports()
    assert len(found) <= MAX_INNER_IMPORTS, (
        f"{len(found)} imports inside functions (at most {MAX_INNER_IMPORTS}: hoist the ones "
        "that are neither heavy nor optional):\n" + "\n".join(found))


def test_no_module_over_400_lines():
    long = {name: n for name, path in modules().items()
            if (n := len(path.read_text().splitlines())) > MAX_LINES}
    new = {k: v for k, v in long.items() if k not in KNOWN_LONG}
    assert not new, f"modules over {MAX_LINES} lines: {new}"
    short = set(KNOWN_LONG) - set(long)
    assert not short, f"{sorted(short)} are {MAX_LINES} lines or fewer now: off KNOWN_LONG"

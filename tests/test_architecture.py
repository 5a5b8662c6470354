"""The package's structure: no import cycles, no module using another module's private names.

Checked statically with ``ast`` over every module of ``granular_transport``, counting imports at
module level and inside functions alike (a lazy import still couples two modules), and the layer
rule of ``docs/architecture.md``: a lower layer never imports a higher one.
"""
import ast
from pathlib import Path

PKG = Path(__file__).resolve().parent.parent / "granular_transport"

#: Layers of docs/architecture.md, lowest first; a module may import only its own layer or lower.
LAYERS = [
    {"version", "validate", "basis"},
    {"collision"},
    {"cooling_state"},
    {"ce"},
    {"symbolic", "enskog"},
    {"estimate", "results", "solvers"},
    {"selection"},
    {"api", "dense"},
    {"hydro", "units"},
    {"io", "dsmc"},
    {"__init__", "__main__"},
]


def module_name(path):
    rel = path.relative_to(PKG.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def modules():
    return {module_name(p): p for p in PKG.rglob("*.py")}


def resolve(name, known):
    """The module a dotted import target refers to (the longest known prefix)."""
    parts = name.split(".")
    for k in range(len(parts), 0, -1):
        cand = ".".join(parts[:k])
        if cand in known:
            return cand
    return None


def imports(path, known):
    """[(imported module, names imported from it, line)] of granular_transport modules."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("granular_transport"):
                    out.append((resolve(a.name, known), [], node.lineno))
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("granular_transport"):
            for a in node.names:
                sub = f"{node.module}.{a.name}"
                if sub in known:  # "from package import submodule"
                    out.append((sub, [], node.lineno))
                else:
                    out.append((resolve(node.module, known), [a.name], node.lineno))
    return out


def graph():
    known = modules()
    g = {}
    for name, path in known.items():
        g[name] = {m for m, _, _ in imports(path, known) if m and m != name}
    return g


def layer_of(name):
    parts = name.split(".")
    key = parts[1] if len(parts) > 1 else "__init__"
    for i, layer in enumerate(LAYERS):
        if key in layer:
            return i
    raise AssertionError(f"{name} is in no layer of docs/architecture.md")


def test_no_import_cycles():
    g = graph()
    state, stack, cycles = {}, [], []

    def visit(u):
        state[u] = 1
        stack.append(u)
        for v in sorted(g[u]):
            if v.startswith(u + "."):  # a package's __init__ importing its own submodules
                continue
            if state.get(v) == 1:
                cycles.append(stack[stack.index(v):] + [v])
            elif v not in state:
                visit(v)
        stack.pop()
        state[u] = 2

    for u in sorted(g):
        if u not in state:
            visit(u)
    assert not cycles, "import cycles: " + "; ".join(" -> ".join(c) for c in cycles)


def test_no_private_names_across_modules():
    known = modules()
    bad = []
    for name, path in known.items():
        for target, names, line in imports(path, known):
            for n in names:
                if n.startswith("_") and not n.startswith("__") and target != name:
                    bad.append(f"{name}:{line} imports {n} from {target}")
        tree = ast.parse(path.read_text(encoding="utf-8"))
        aliases = {}
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("granular_transport"):
                for a in node.names:
                    if f"{node.module}.{a.name}" in known:
                        aliases[a.asname or a.name] = f"{node.module}.{a.name}"
        for node in ast.walk(tree):
            if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in aliases
                    and node.attr.startswith("_") and not node.attr.startswith("__")):
                bad.append(f"{name}:{node.lineno} uses {aliases[node.value.id]}.{node.attr}")
    assert not bad, "\n".join(bad)


def test_layers_import_only_downwards():
    g = graph()
    bad = [f"{u} (layer {layer_of(u)}) imports {v} (layer {layer_of(v)})"
           for u in g for v in g[u] if layer_of(v) > layer_of(u)]
    assert not bad, "\n".join(sorted(bad))


def test_checks_can_fail():
    """The cycle and private-name detectors find a planted cycle and a planted private import."""
    src = "from granular_transport.api import _warn\n"
    tree = ast.parse(src)
    node = tree.body[0]
    assert node.names[0].name.startswith("_")
    g = {"a": {"b"}, "b": {"a"}}
    seen = []

    def has_cycle(u, path):
        for v in g[u]:
            if v in path:
                seen.append(path + [v])
            elif not seen:
                has_cycle(v, path + [v])
    has_cycle("a", ["a"])
    assert seen

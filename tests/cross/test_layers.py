"""The package's shape: no import circles among dexlib's modules (import-linter checks the
layers between packages; a circle inside one package it would not see)."""
import grimp


def _strongly_connected(graph, modules):
    index, low, stack, on, out, count = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = count[0]
        count[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.find_modules_directly_imported_by(v):
            if w not in modules:
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = set()
            while True:
                w = stack.pop()
                on.discard(w)
                comp.add(w)
                if w == v:
                    break
            out.append(comp)
    for m in sorted(modules):
        if m not in index:
            visit(m)
    return out


def _circles(graph):
    # a package's __init__ importing its own submodules (and a submodule its package) is how
    # a package is made, not a circle between modules
    mods = {m for m in graph.modules if m.startswith("dexlib")}
    g = grimp.ImportGraph()
    for m in mods:
        g.add_module(m)
    for m in mods:
        for w in graph.find_modules_directly_imported_by(m):
            if w in mods and not (w.startswith(m + ".") or m.startswith(w + ".")):
                g.add_import(importer=m, imported=w)
    return [c for c in _strongly_connected(g, mods) if len(c) > 1]


def test_no_import_circles():
    assert _circles(grimp.build_graph("dexlib")) == []


def test_a_circle_is_found():
    g = grimp.ImportGraph()
    for m in ("dexlib", "dexlib.a", "dexlib.b", "dexlib.c"):
        g.add_module(m)
    g.add_import(importer="dexlib.a", imported="dexlib.b")
    g.add_import(importer="dexlib.b", imported="dexlib.c")
    assert _circles(g) == []
    g.add_import(importer="dexlib.c", imported="dexlib.a")
    assert _circles(g) == [{"dexlib.a", "dexlib.b", "dexlib.c"}]

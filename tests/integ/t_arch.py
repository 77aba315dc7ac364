"""The house's shape (issue 14; ARCHITECTURE.md): every `#include "..."` and every call of a
function defined in another file is an arrow between two modules (foo.c + foo.h), and

  * arrows between rooms point down only: cli -> ui -> analysis -> engine -> the plugin ABI
    (plugins/sarec_plugin.h); the built-in plugins use the ABI alone; plantgen stands alone;
  * another room is reached through its one public header (app/engine/sarec_engine.h,
    app/analysis/sarec_analysis.h, ui/tui.h) and the module headers it includes, never
    a room-private header;
  * no two modules reach each other, directly or round a longer loop (no cycle).
"""
import os
import sys

import srcmap

TOP = os.environ.get("SAREC_TOP", os.path.join(os.path.dirname(__file__), "../.."))
t = srcmap.Tree(TOP)
nfunc = sum(len(v) for v in t.funcs.values())
print(f"{len(t.files)} files, {nfunc} function definitions")
assert nfunc > 400, "the source map found too few functions: has the layout changed?"

room = {f: srcmap.room_of(f) for f in t.files}
for f, r in room.items():
    assert r, f"{f}: in no room"

# the public surface of each room: its public header and the headers of its room it includes
surface = {}
for r, pub in srcmap.PUBLIC.items():
    seen, todo = set(), [pub]
    assert pub in t.text, f"{pub}: missing"
    while todo:
        h = todo.pop()
        if h in seen:
            continue
        seen.add(h)
        for inc in t.incs[h]:
            g = t.header(h, inc)
            if g and room.get(g) == r:
                todo.append(g)
    surface[r] = {srcmap.module(h) for h in seen}

bad = []
edges = {}
for f in t.files:
    a = srcmap.module(f)
    out = []
    for inc in t.incs[f]:
        g = t.header(f, inc)
        if g:
            out.append(("includes", g, inc))
    for name, g in t.calls(f).items():
        out.append(("calls", g, name))
    for how, g, what in out:
        b = srcmap.module(g)
        if a == b:
            continue
        edges.setdefault(a, set()).add(b)
        ra, rb = room[f], room[g]
        if ra == rb:
            continue
        if rb not in srcmap.ALLOWED[ra]:
            bad.append(f"upward arrow: {f} ({ra}) {how} {what} of {g} ({rb})")
        elif how == "includes" and rb in srcmap.PUBLIC and rb != "abi" and \
                g != srcmap.PUBLIC[rb]:
            bad.append(f"private header: {f} ({ra}) includes {g}, not {srcmap.PUBLIC[rb]}")
        elif how == "calls" and rb in surface and b not in surface[rb]:
            bad.append(f"private function: {f} ({ra}) calls {what} of {g}, which "
                       f"{srcmap.PUBLIC[rb]} does not name")

# cycles: strongly connected components of the module graph (Tarjan)
index, low, stack, on, comps = {}, {}, [], set(), []
sys.setrecursionlimit(10000)


def visit(v):
    index[v] = low[v] = len(index)
    stack.append(v)
    on.add(v)
    for w in edges.get(v, ()):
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
            comps.append(sorted(comp))


for v in sorted(edges):
    if v not in index:
        visit(v)
for c in comps:
    bad.append("cycle: " + " <-> ".join(c))

narrows = sum(len(v) for v in edges.values())
print(f"{len(edges)} modules with {narrows} arrows")
for b in bad:
    print(b)
assert not bad, f"{len(bad)} violations"
print("ok")

"""Small functions (issue 14; DESIGN.md section 7): no function of the product (app/, ui/,
plugins/, models/) is longer than 120 lines, from its head to its closing brace."""
import os

import srcmap

LIMIT = 120
TOP = os.environ.get("SAREC_TOP", os.path.join(os.path.dirname(__file__), "../.."))
t = srcmap.Tree(TOP)
rows = sorted(((b - a + 1, f, name, a) for f in t.files for name, _, a, b, _ in t.funcs[f]),
              reverse=True)
assert len(rows) > 400, "the source map found too few functions: has the layout changed?"
print(f"{len(rows)} functions; the longest:")
for n, f, name, a in rows[:8]:
    print(f"  {n:4d} lines  {f}:{a} {name}")
long = [r for r in rows if r[0] > LIMIT]
for n, f, name, a in long:
    print(f"too long: {f}:{a}: {name}: {n} lines (limit {LIMIT})")
assert not long, f"{len(long)} functions over {LIMIT} lines"
print("ok")

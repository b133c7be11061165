# Rewrites PEP 695 generics (Python 3.12 syntax) into typing.TypeVar form so that motulator 0.18,
# whose numerics need nothing newer, runs on Python 3.11. Only needed where 3.12 is missing.
# usage: python3 patch_pep695.py FILE...
import re, sys, ast
def split_params(s):
    out, depth, cur = [], 0, ""
    for ch in s:
        if ch in "[(": depth += 1
        if ch in "])": depth -= 1
        if ch == "," and depth == 0:
            out.append(cur); cur = ""
        else:
            cur += ch
    if cur.strip(): out.append(cur)
    return [p.split(":")[0].strip() for p in out]
for f in sys.argv[1:]:
    src = open(f).read()
    names = set()
    def cls(m):
        name, params, rest = m.group(1), m.group(2), (m.group(3) or "")
        ps = split_params(params); names.update(ps)
        g = ", ".join(ps)
        if rest.startswith("("):
            inner = rest[1:]
            if re.match(r"\s*Protocol\s*\)", inner):
                return f"class {name}(Protocol[{g}])"
            return f"class {name}({inner.rstrip()[:-1].rstrip().rstrip(',')}, Generic[{g}])"
        return f"class {name}(Generic[{g}])"
    src = re.sub(r"class (\w+)\[((?:[^\[\]]|\[[^\]]*\])*)\](\((?:[^()]|\([^)]*\))*\))?", lambda m: cls(m) if m.group(3) else cls(m), src, flags=re.S)
    def fn(m):
        names.update(split_params(m.group(2)))
        return f"def {m.group(1)}("
    src = re.sub(r"def (\w+)\[([^\]]*)\]\(", fn, src)
    header = "from typing import TypeVar as _TV, Generic, Protocol\n" + "".join(f"{n} = _TV('{n}')\n" for n in sorted(names))
    lines = src.split("\n")
    # after __future__ imports / docstring: put after the last top-level import line block start
    idx = 0
    tree = ast.parse(open(f).read()) if False else None
    for i, l in enumerate(lines):
        if l.startswith("from __future__"):
            idx = i + 1
    if idx == 0:
        for i, l in enumerate(lines):
            if l.startswith("import ") or l.startswith("from "):
                idx = i; break
    lines.insert(idx, header)
    open(f, "w").write("\n".join(lines))

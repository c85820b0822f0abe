"""Import graph between the crate's top-level modules (code only, not docs or tests),
and any cycle in it.   python3 scripts/module_cycles.py   (exit 1 on a cycle)"""
import collections
import glob
import re
import sys

g = collections.defaultdict(set)
where = collections.defaultdict(list)
for f in glob.glob("src/**/*.rs", recursive=True):
    m = f.split("/")[1].removesuffix(".rs")
    if m in ("lib", "main"):
        continue
    code = open(f).read().split("#[cfg(test)]")[0]
    for n, line in enumerate(code.split("\n"), 1):
        s = line.strip()
        if s.startswith("//"):
            continue
        for d in re.findall(r"crate::([a-z_]+)", s):
            if d != m:
                g[m].add(d)
                where[(m, d)].append(f"{f}:{n}")
for k in sorted(g):
    print(f"{k} -> {', '.join(sorted(g[k]))}")
cycles = set()


def dfs(n, stack):
    for d in g.get(n, ()):
        if d in stack:
            c = stack[stack.index(d):]
            i = c.index(min(c))
            cycles.add(tuple(c[i:] + c[:i]))
        else:
            dfs(d, stack + [d])


for n in list(g):
    dfs(n, [n])
for c in sorted(cycles):
    edges = list(zip(c, c[1:] + c[:1]))
    print("CYCLE", " -> ".join(c + (c[0],)), "|", "; ".join(f"{a}->{b} at {where[(a, b)][0]}" for a, b in edges))
sys.exit(1 if cycles else 0)

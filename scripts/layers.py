#!/usr/bin/env python3
"""The import graph of the core library (`src/`): which file uses which, by layer.

Every `crate::…` and `super::…` path in a file (in `use` items, brace groups expanded, and in
expressions) is resolved to the file that defines the module it names. A file's layer comes from
the LAYERS table below (longest matching path prefix), which is the map of docs/architecture.md.
Two findings are reported:

* back-edges: a file that uses a file of a higher layer (the layers must point one way, down);
* circles: strongly connected sets of two or more files. A module's own `mod.rs` (or `foo.rs`
  for `foo/`) re-exporting its children is the ordinary Rust shape, so the edges between a parent
  module file and its direct children are left out of the circle search.

`--check` compares the findings with `scripts/layers-known.txt` (the back-edges and circles the
tree had when the check was introduced, to be paid off) and fails on any that is not listed, so
the graph can only get better; `--write-known` rewrites that list. Comments and string literals
are stripped before the paths are read, so a doc comment that names a module is not an import.
"""
from __future__ import annotations

import os
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SRC = Path(os.environ.get("GEARWEAR_LAYERS_SRC", ROOT / "src"))
KNOWN = Path(os.environ.get("GEARWEAR_LAYERS_KNOWN", ROOT / "scripts" / "layers-known.txt"))

# (path prefix relative to src/, layer number, layer name). Lower numbers are lower layers.
LAYERS = [
    ("error.rs", 0, "base"),
    ("version.rs", 0, "base"),
    ("lib.rs", 99, "crate root"),
    ("config", 1, "configuration"),
    ("io", 1, "io"),
    ("plot", 1, "io"),
    ("gear", 2, "geometry"),
    ("stiffness", 3, "stiffness"),
    ("fourier.rs", 3, "stiffness"),
    ("profile", 4, "profiles"),
    ("contact", 5, "contact"),
    ("lubrication", 6, "lubrication"),
    ("wear", 7, "wear"),
    ("dynamics", 8, "dynamics models"),
    ("backend", 9, "backends"),
    ("analysis", 10, "analysis"),
    ("ensemble", 11, "ensembles"),
    ("response", 11, "ensembles"),
    ("basins", 11, "ensembles"),
    ("simulation", 11, "ensembles"),
    ("wear/dynamic", 12, "studies"),
    ("wear/scenarios.rs", 12, "studies"),
    ("wear/scenario_files.rs", 12, "studies"),
    ("wear/scenarios/", 12, "studies"),
    ("study", 12, "studies"),
    ("report", 13, "writers"),
]


def layer_of(rel: str) -> tuple[int, str]:
    best = None
    for prefix, num, name in LAYERS:
        if rel == prefix or rel.startswith(prefix.rstrip("/") + "/") or (
            prefix.endswith(".rs") is False and rel == prefix + ".rs"
        ):
            if best is None or len(prefix) > len(best[0]):
                best = (prefix, num, name)
    if best is None:
        raise SystemExit(f"layers.py: {rel} has no layer in LAYERS (add it)")
    return best[1], best[2]


def strip(text: str) -> str:
    """Removes comments, string and char literals (keeps line structure)."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text.startswith("/*", i):
            depth, i = 1, i + 2
            while i < n and depth:
                if text.startswith("/*", i):
                    depth, i = depth + 1, i + 2
                elif text.startswith("*/", i):
                    depth, i = depth - 1, i + 2
                else:
                    i += 1
        elif c == "r" and re.match(r'r#*"', text[i:]) and (i == 0 or not text[i - 1].isalnum()):
            m = re.match(r'r(#*)"', text[i:])
            end = '"' + m.group(1)
            j = text.find(end, i + len(m.group(0)))
            i = n if j < 0 else j + len(end)
            out.append('""')
        elif c == '"':
            i += 1
            while i < n and text[i] != '"':
                i += 2 if text[i] == "\\" else 1
            i += 1
            out.append('""')
        elif c == "'" and re.match(r"'(\\.[^']*|[^\\'])'", text[i:]):
            m = re.match(r"'(\\.[^']*|[^\\'])'", text[i:])
            i += len(m.group(0))
            out.append("' '")
        else:
            out.append(c)
            i += 1
    return "".join(out)


def module_path(rel: str) -> list[str]:
    parts = rel[:-3].split("/")
    if parts[-1] in ("mod", "lib"):
        parts = parts[:-1]
    return parts


def expand_use(tree: str, prefix: list[str]) -> list[list[str]]:
    """Expands `a::{b, c::{d, e}}` into paths (as segment lists)."""
    tree = tree.strip()
    paths = []
    depth, start, items = 0, 0, []
    for k, ch in enumerate(tree):
        if ch == "{":
            depth += 1
        elif ch == "}":
            depth -= 1
        elif ch == "," and depth == 0:
            items.append(tree[start:k])
            start = k + 1
    items.append(tree[start:])
    for item in items:
        item = item.strip()
        if not item:
            continue
        brace = item.find("{")
        if brace >= 0:
            head = [s for s in item[:brace].split("::") if s.strip()]
            inner = item[brace + 1 : item.rfind("}")]
            paths.extend(expand_use(inner, prefix + [h.strip() for h in head]))
        else:
            seg = item.split(" as ")[0].strip()
            paths.append(prefix + [s.strip() for s in seg.split("::") if s.strip()])
    return paths


def resolve(segments: list[str], files: dict[tuple, str]) -> str | None:
    """The file of the longest module prefix of `segments` (crate-absolute)."""
    for k in range(len(segments), 0, -1):
        key = tuple(segments[:k])
        if key in files:
            return files[key]
    return None


def absolute(path: list[str], here: list[str]) -> list[str] | None:
    if not path:
        return None
    if path[0] == "crate":
        return path[1:]
    if path[0] in ("super", "self"):
        base = list(here)
        while path and path[0] in ("super", "self"):
            if path[0] == "super":
                if not base:
                    return None
                base = base[:-1]
            path = path[1:]
        return base + path
    return None


def graph() -> tuple[dict[str, set[str]], dict[str, list[str]]]:
    files = {}
    for f in sorted(SRC.rglob("*.rs")):
        rel = f.relative_to(SRC).as_posix()
        files[tuple(module_path(rel))] = rel
    edges: dict[str, set[str]] = {rel: set() for rel in files.values()}
    for key, rel in files.items():
        text = strip((SRC / rel).read_text())
        here = list(key)
        # a file's own module for `self::`/`super::`: for mod.rs the module is its folder
        paths = []
        for m in re.finditer(r"\buse\s+((?:crate|super|self)\b[^;]*);", text):
            paths.extend(expand_use(m.group(1), []))
        for m in re.finditer(r"\b((?:crate|super)(?:::\w+)+)", text):
            paths.append(m.group(1).split("::"))
        for p in paths:
            a = absolute(p, here)
            if a is None:
                continue
            target = resolve(a, files)
            if target and target != rel:
                edges[rel].add(target)
    return edges, {}


def parent_child(a: str, b: str) -> bool:
    pa, pb = module_path(a), module_path(b)
    return (len(pb) == len(pa) + 1 and pb[:-1] == pa) or (
        len(pa) == len(pb) + 1 and pa[:-1] == pb
    )


def circles(edges: dict[str, set[str]]) -> list[list[str]]:
    """Tarjan's strongly connected components of size ≥ 2, parent–child edges left out."""
    adj = {a: sorted(b for b in bs if not parent_child(a, b)) for a, bs in edges.items()}
    index, low, on, stack, out = {}, {}, set(), [], []
    counter = [0]
    sys.setrecursionlimit(10000)

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in adj[v]:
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

    for v in sorted(adj):
        if v not in index:
            visit(v)
    return sorted(out)


def findings() -> list[str]:
    edges, _ = graph()
    lines = []
    for a in sorted(edges):
        la, _na = layer_of(a)
        for b in sorted(edges[a]):
            lb, nb = layer_of(b)
            if la < lb and la != 99:
                lines.append(f"back-edge {a} -> {b} ({_na} uses {nb})")
    for comp in circles(edges):
        lines.append("circle " + " <-> ".join(comp))
    return lines


def main() -> int:
    found = findings()
    backs = [f for f in found if f.startswith("back-edge")]
    circs = [f for f in found if f.startswith("circle")]
    if "--write-known" in sys.argv:
        KNOWN.write_text(
            "# Back-edges and circles of src/ still to be paid off (scripts/layers.py writes this;\n"
            "# remove lines as they are fixed, never add any by hand).\n"
            + "".join(f + "\n" for f in found)
        )
        print(f"layers: wrote {len(backs)} back-edges and {len(circs)} circles to {KNOWN.name}")
        return 0
    print(f"layers: {len(backs)} back-edges, {len(circs)} circles in src/")
    if "--check" not in sys.argv:
        for f in found:
            print("  " + f)
        return 0
    known = set()
    if KNOWN.exists():
        known = {
            line.strip()
            for line in KNOWN.read_text().splitlines()
            if line.strip() and not line.startswith("#")
        }
    new = [f for f in found if f not in known]
    paid = sorted(known - set(found))
    for f in paid:
        print(f"  paid off (remove it from {KNOWN.name}): {f}")
    for f in new:
        print(f"  NEW: {f}")
    if new:
        print(
            "layers: the imports above point up a layer or close a circle; move the code to its "
            "layer (docs/architecture.md) instead"
        )
        return 1
    if paid:
        print(f"layers: {len(paid)} known findings are gone: run scripts/layers.py --write-known")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

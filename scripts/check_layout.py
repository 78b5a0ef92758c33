"""Checks the source tree's shape: no source file over 600 lines, no import cycle between files.

Rust: within each crate, a file depends on the files whose modules its `crate::`, `super::` and
`self::` paths name (an item re-exported by a parent module counts as the file that defines it);
test modules (from the first `#[cfg(test)]` on) are left out, since they are not the library's
dependencies. Python: within each package, a module depends on every module it imports, lazily
or not. Exits 1, listing every offence.

    python scripts/check_layout.py [ROOT]
"""

from __future__ import annotations

import ast
import re
import sys
from pathlib import Path

MAX_LINES = 600
ROOT = Path(__file__).resolve().parent.parent
SOURCE_DIRS = ("crates", "python", "scripts", "tests")
# Compiled modules: leaves of the Python graph (no .py file to read).
EXTENSIONS = {("tracesynth", "_core")}
PATH = re.compile(r"\b(crate|super|self)((?:::\w+)+)")
USE_GROUP = re.compile(r"\buse\s+(crate|super|self)((?:::\w+)*)::\{([^;]*)\};", re.S)
REEXPORT = re.compile(r"\bpub(?:\([^)]*\))?\s+use\s+(\w+)((?:::\w+)*)::\{?([^;]*?)\}?;", re.S)


def long_files(root: Path) -> list[str]:
    found = []
    for top in SOURCE_DIRS:
        for path in sorted((root / top).rglob("*")):
            if path.suffix in (".rs", ".py") and "target" not in path.parts:
                lines = path.read_text(encoding="utf-8").count("\n")
                if lines > MAX_LINES:
                    found.append(f"{path.relative_to(root)}: {lines} lines (at most {MAX_LINES})")
    return found


def module_of(src: Path, file: Path) -> tuple[str, ...]:
    parts = file.relative_to(src).with_suffix("").parts
    if parts[-1] in ("lib", "main", "mod"):
        parts = parts[:-1]
    return tuple(parts)


def library_text(file: Path) -> str:
    text = file.read_text(encoding="utf-8")
    text = re.sub(r"//[^\n]*", "", text)
    cut = text.find("#[cfg(test)]")
    return text if cut < 0 else text[:cut]


def rust_cycles(root: Path, src: Path) -> list[list[str]]:
    files = {module_of(src, f): f for f in sorted(src.rglob("*.rs")) if f.name != "main.rs"}
    texts = {m: library_text(f) for m, f in files.items()}
    reexports: dict[tuple[str, ...], tuple[str, ...]] = {}
    for module, text in texts.items():
        for m in REEXPORT.finditer(text):
            head = (m.group(1),) + tuple(p for p in m.group(2).split("::") if p)
            if head[0] not in ("crate", "self", "super"):
                if module + (head[0],) not in files:
                    continue  # another crate's item
                head = ("self",) + head
            for name in re.findall(r"\w+", m.group(3)):
                target = resolve(module, head + (name,), files, {})
                if target is not None and (module + (name,)) not in files:
                    reexports[module + (name,)] = target

    def edges(module: tuple[str, ...]) -> set[tuple[str, ...]]:
        text = texts[module]
        paths = [(m.group(1),) + tuple(m.group(2).split("::")[1:]) for m in PATH.finditer(text)]
        for m in USE_GROUP.finditer(text):
            head = (m.group(1),) + tuple(p for p in m.group(2).split("::") if p)
            for item in re.split(r",", m.group(3)):
                names = tuple(p for p in re.findall(r"\w+", item.split(" as ")[0]))
                if names and names[0] != "self":
                    paths.append(head + names)
        found = {resolve(module, p, files, reexports) for p in paths}
        return {t for t in found if t is not None and t != module}

    graph = {m: edges(m) for m in files}
    return [[str(files[m].relative_to(root)) for m in c] for c in cycles(graph)]


def resolve(module, path, files, reexports):
    head, rest = path[0], list(path[1:])
    base = (
        {"crate": (), "self": module, "super": module[:-1]}[head]
        if head
        in (
            "crate",
            "self",
            "super",
        )
        else None
    )
    if base is None:
        return None
    while rest and rest[0] == "super":
        base, rest = base[:-1], rest[1:]
    best = base if base in files else None
    current = base
    for part in rest:
        current = current + (part,)
        if current in reexports:
            return reexports[current]
        if current in files:
            best = current
        else:
            break
    return best


def python_cycles(root: Path, package: Path) -> list[list[str]]:
    name = package.name
    files = {}
    for f in sorted(package.rglob("*.py")):
        parts = f.relative_to(package.parent).with_suffix("").parts
        files[parts[:-1] if parts[-1] == "__init__" else parts] = f

    def edges(module: tuple[str, ...]) -> set[tuple[str, ...]]:
        is_package = files[module].name == "__init__.py"
        tree = ast.parse(files[module].read_text(encoding="utf-8"))
        found = set()
        for node in ast.walk(tree):
            targets: list[tuple[str, ...]] = []
            if isinstance(node, ast.Import):
                targets = [tuple(a.name.split(".")) for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    anchor = module if is_package else module[:-1]
                    base = anchor[: len(anchor) - (node.level - 1)]
                else:
                    base = ()
                base = base + tuple((node.module or "").split(".")) if node.module else base
                targets = [base + (a.name,) for a in node.names] or [base]
            for t in targets:
                if t[:2] in EXTENSIONS:
                    continue
                while t and t not in files:
                    t = t[:-1]
                if t and t[0] == name and t != module:
                    found.add(t)
        return found

    graph = {m: edges(m) for m in files}
    return [[str(files[m].relative_to(root)) for m in c] for c in cycles(graph)]


def cycles(graph):
    """Strongly connected components of more than one node (Tarjan), each sorted."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    sys.setrecursionlimit(10_000)
    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def problems(root: Path) -> list[str]:
    """Every offence in the tree at `root`, one line each."""
    found = long_files(root)
    for src in sorted(root.glob("crates/*/src")):
        for c in rust_cycles(root, src):
            found.append("import cycle: " + " <-> ".join(c))
    for package in sorted(p.parent for p in root.glob("python/*/__init__.py")):
        for c in python_cycles(root, package):
            found.append("import cycle: " + " <-> ".join(c))
    return found


def main() -> int:
    problems_found = problems(Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT)
    for p in problems_found:
        print(p)
    print(f"layout: {len(problems_found)} problem(s)")
    return 1 if problems_found else 0


if __name__ == "__main__":
    sys.exit(main())

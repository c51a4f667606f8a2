#!/usr/bin/env python3
"""Checks the dependency order of vo-bench's folders, file by file.

Folder order is dependency order: a file may include project headers from its
own folder and from folders before it, never from a folder after it. Also
fails on include cycles between project files. Prints every violation with
its file and line; exit 1 when there is one. Usage: check-layering.py [ROOT]
"""
import os
import re
import sys

# Lowest first. vo_bench/ is the generated version header (CMake), usable by all.
ORDER = ["vo_bench", "util", "metrics", "gta_capture_format", "loaders", "benchmark", "reports", "cli"]
# Folders that sit on top of everything and that nothing includes.
TOP = {"tests": len(ORDER), "python": len(ORDER)}
RANK = {name: i for i, name in enumerate(ORDER)} | TOP
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')


def project_files(root):
    for folder in RANK:
        base = os.path.join(root, folder)
        for directory, _, names in os.walk(base):
            for name in names:
                if name.endswith((".h", ".cc", ".c")):
                    yield os.path.relpath(os.path.join(directory, name), root)


def main():
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
    problems = []
    graph = {}
    for path in sorted(project_files(root)):
        top = path.split(os.sep)[0]
        edges = graph.setdefault(path, [])
        with open(os.path.join(root, path), encoding="utf-8", errors="replace") as f:
            for number, line in enumerate(f, 1):
                m = INCLUDE.match(line)
                if not m:
                    continue
                target = m.group(1)
                folder = target.split("/")[0]
                if folder not in RANK:
                    continue  # a system or third-party header in quotes
                if folder in TOP and top not in TOP:
                    problems.append(f"{path}:{number}: includes {target}: nothing below {folder}/ may include it")
                elif RANK[folder] > RANK[top]:
                    problems.append(f"{path}:{number}: includes {target}: {top}/ comes before {folder}/ in the "
                                    f"dependency order ({' <- '.join(ORDER[1:])})")
                if os.path.exists(os.path.join(root, target)):
                    edges.append(target)
    # Include cycles: depth-first search with colours.
    colour = {}
    def visit(node, stack):
        colour[node] = 1
        stack.append(node)
        for nxt in graph.get(node, []):
            if colour.get(nxt) == 1:
                cycle = stack[stack.index(nxt):] + [nxt]
                problems.append("include cycle: " + " -> ".join(cycle))
            elif colour.get(nxt) is None:
                visit(nxt, stack)
        stack.pop()
        colour[node] = 2
    for node in sorted(graph):
        if colour.get(node) is None:
            visit(node, [])
    for p in problems:
        print(p)
    files = len(graph)
    includes = sum(len(v) for v in graph.values())
    print(f"check-layering: {files} files, {includes} project includes, {len(problems)} problem(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())

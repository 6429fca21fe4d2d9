#!/usr/bin/python3
"""Checks that the includes between modules follow the module graph declared in CMake.

usage: check_layering.py GRAPH SOURCE_DIR

GRAPH is the file src/CMakeLists.txt writes at configure time (build/mogras_layering.txt):
one line per target, "name<TAB>source dir<TAB>linked items (;-separated)". A module owns its
source dir (src/io/h5 is mogras_h5, src/io the rest of io) and the matching header dir
(include/mogras/io/h5, include/mogras/io); src/app (the executable) has no headers. An
interface target without a source dir (mogras_core) is an umbrella: linking it declares
every module it links.

Fails (exit status 1, one line per finding, file:line) on
  - an #include "mogras/<module>/..." of a module the including module does not link
    directly (PUBLIC or PRIVATE; reaching it through another module does not count),
  - an include of a header that belongs to no module,
  - a cycle in the declared graph (an upward edge),
  - an #include of mpi.h, hdf5.h or a PETSc header in a public header (include/mogras/), or in
    a module that does not link the library directly (MPI::MPI_C or MPI::MPI_CXX, mogras_hdf5,
    PkgConfig::PETSC): MPI, HDF5 and PETSc stay inside the modules that wrap them.
"""
import os
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s*[<"](mogras/[^">]+)[">]')
# Third-party headers that stay inside their wrapping modules, and the link items that allow
# a module to include them (mogras_hdf5 links MPI::MPI_C: parallel HDF5 is MPI-IO).
SYSTEM = [
    (re.compile(r'^\s*#\s*include\s*[<"](mpi\.h)[">]'), {"MPI::MPI_C", "MPI::MPI_CXX", "mogras_hdf5"}),
    (re.compile(r'^\s*#\s*include\s*[<"](hdf5\.h|H5\w*\.h)[">]'), {"mogras_hdf5"}),
    (re.compile(r'^\s*#\s*include\s*[<"](petsc\w*\.h)[">]'), {"PkgConfig::PETSC"}),
]
EXTENSIONS = (".cpp", ".hpp", ".h", ".cc", ".inl", ".ipp")


def read_graph(path):
    """name -> (source dir or '', [linked items])"""
    graph = {}
    with open(path) as f:
        for line in f:
            line = line.rstrip("\n")
            if not line:
                continue
            name, src, links = line.split("\t")
            graph[name] = (src, [x for x in links.split(";") if x])
    return graph


def declared_deps(graph):
    """Module name -> set of modules it declares (umbrellas expanded)."""
    def expand(item, seen):
        if item not in graph or item in seen:
            return set()
        seen.add(item)
        src, links = graph[item]
        if src:  # a module: declares itself
            return {item}
        out = set()  # an umbrella: declares what it links
        for x in links:
            out |= expand(x, seen)
        return out

    deps = {}
    for name, (src, links) in graph.items():
        if not src:
            continue
        d = set()
        for x in links:
            d |= expand(x, set())
        d.discard(name)
        deps[name] = d
    return deps


def header_dir(src):
    """src/io/h5 -> mogras/io/h5/; src/app -> None (the executable has no headers)."""
    rel = src[len("src/"):] if src.startswith("src/") else src
    return None if rel == "app" else "mogras/" + rel + "/"


def owner(path, prefixes):
    """The module whose directory is the longest prefix of path (None if none)."""
    best = None
    for prefix, name in prefixes:
        if path.startswith(prefix) and (best is None or len(prefix) > len(best[0])):
            best = (prefix, name)
    return best[1] if best else None


def find_cycles(deps):
    """Every edge that closes a cycle, as a list of module paths."""
    cycles, state = [], {}

    def visit(m, stack):
        state[m] = 1
        stack.append(m)
        for d in sorted(deps.get(m, ())):
            if state.get(d) == 1:
                cycles.append(stack[stack.index(d):] + [d])
            elif d not in state:
                visit(d, stack)
        stack.pop()
        state[m] = 2

    for m in sorted(deps):
        if m not in state:
            visit(m, [])
    return cycles


def check(graph_path, root):
    graph = read_graph(graph_path)
    deps = declared_deps(graph)
    modules = {n: graph[n][0] for n in deps}
    src_prefixes = [(src.rstrip("/") + "/", n) for n, src in modules.items()]
    hdr_prefixes = [(header_dir(src), n) for n, src in modules.items() if header_dir(src)]
    problems = []

    for cycle in find_cycles(deps):
        problems.append("cycle in the declared module graph: " + " -> ".join(cycle))

    files = 0
    for top in ("src", "include/mogras"):
        for dirpath, dirnames, filenames in os.walk(os.path.join(root, top)):
            dirnames.sort()
            for fn in sorted(filenames):
                if not fn.endswith(EXTENSIONS):
                    continue
                path = os.path.join(dirpath, fn)
                rel = os.path.relpath(path, root).replace(os.sep, "/")
                if rel.startswith("include/"):
                    me = owner(rel[len("include/"):], hdr_prefixes)
                else:
                    me = owner(rel, src_prefixes)
                if me is None:
                    problems.append(f"{rel}: belongs to no module in {graph_path}")
                    continue
                files += 1
                with open(path, errors="replace") as f:
                    for lineno, line in enumerate(f, 1):
                        for pattern, allowed in SYSTEM:
                            m = pattern.match(line)
                            if m and rel.startswith("include/"):
                                problems.append(f"{rel}:{lineno}: public header includes "
                                                f"{m.group(1)}")
                            elif m and not allowed & set(graph[me][1]):
                                problems.append(
                                    f"{rel}:{lineno}: {me} includes {m.group(1)} but links "
                                    f"none of {', '.join(sorted(allowed))}")
                        m = INCLUDE.match(line)
                        if not m:
                            continue
                        target = owner(m.group(1), hdr_prefixes)
                        if target is None:
                            problems.append(f"{rel}:{lineno}: {m.group(1)} belongs to no module")
                        elif target != me and target not in deps[me]:
                            problems.append(
                                f"{rel}:{lineno}: {me} includes {m.group(1)} of {target}, "
                                f"which {me} does not link (declared: "
                                f"{', '.join(sorted(deps[me])) or 'none'})")
    return files, problems


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    files, problems = check(argv[1], argv[2])
    for p in problems:
        print("layering:", p)
    if files == 0:
        print("layering: no source files found under", argv[2])
        return 1
    if problems:
        print(f"layering: {len(problems)} problem(s) in {files} files")
        return 1
    print(f"layering: {files} files, every include follows the declared module graph")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))

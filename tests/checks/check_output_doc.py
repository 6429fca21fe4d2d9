#!/usr/bin/python3
"""Checks an output file of `mogras run` against docs/output-format.md, both ways.

usage: check_output_doc.py FILE.h5 DOC.md

The documentation lists every dataset in a Markdown table whose first header is `dataset`
(one row per dataset or per group of datasets: "`a`, `b`"), under a heading that names its
group ("## `/scenes` ..."; a name with a slash, `clips/id`, names its own group). Tables whose
first header is `attribute` list the attributes of the heading's group (of the file under a
heading without a group name). Fails (exit status 1) on
  - a dataset or attribute in the file without a row in the documentation,
  - a documented dataset or attribute the file does not have,
  - a dtype, trailing shape (`N x 41`) or unit (`units` attribute) that differs from its row.
Every dataset's `description` and `units` attributes and every group's `description` are
documented once in the introduction, not per row.
"""
import re
import sys

import h5py

GENERIC_DATASET_ATTRS = {"description", "units"}
GENERIC_GROUP_ATTRS = {"description"}
DTYPES = {"int64": "i8", "int32": "i4", "int8": "i1", "uint8": "u1", "float64": "f8",
          "double": "f8", "float32": "f4",
          "string": "str"}


def split_row(line):
    cells = [c.strip() for c in line.strip().strip("|").split("|")]
    return cells


def names_of(cell):
    return re.findall(r"`([^`]+)`", cell)


def per_name(cell, n):
    """A cell's value for each of n names: 'int32, int8' pairs up, a single value applies to all."""
    parts = [p.strip() for p in cell.split(",")] if cell.strip() else [""]
    if len(parts) == n:
        return parts
    return [cell.strip()] * n


def read_doc(path):
    """{('dataset'|'attribute', group, name): {'dtype':..., 'shape':..., 'unit':..., 'line':n}}"""
    entries = {}
    group = ""  # "" is the file's root
    header = None
    with open(path) as f:
        lines = f.read().split("\n")
    for lineno, line in enumerate(lines, 1):
        if line.startswith("#"):
            header = None
            groups = re.findall(r"`/([A-Za-z0-9_]+)`", line)
            group = groups[0] if groups else ""
            continue
        if not line.startswith("|"):
            header = None
            continue
        cells = split_row(line)
        if header is None:
            header = [c.lower() for c in cells]
            continue
        if all(re.fullmatch(r":?-+:?", c) for c in cells):
            continue
        kind = header[0]
        if kind not in ("dataset", "attribute"):
            continue
        names = names_of(cells[0])
        if not names:
            raise SystemExit(f"{path}:{lineno}: no `name` in the first cell: {line}")
        col = {h: (cells[i] if i < len(cells) else "") for i, h in enumerate(header)}
        dtypes = per_name(col.get("dtype", col.get("type", "")), len(names))
        units = per_name(col.get("unit", ""), len(names))
        for name, dtype, unit in zip(names, dtypes, units):
            g, n = (name.split("/", 1) if "/" in name else (group, name))
            key = (kind, g.strip("/"), n)
            if key in entries:
                raise SystemExit(f"{path}:{lineno}: {kind} {g}/{n} documented twice")
            entries[key] = {"dtype": dtype, "shape": col.get("shape", ""),
                            "unit": unit if "unit" in col else None, "line": lineno}
    return entries


def kind_of(dtype):
    if h5py.check_string_dtype(dtype) is not None or dtype.kind in "SUO":
        return "str"
    return f"{dtype.kind}{dtype.itemsize}"


def read_file(path):
    """{('dataset'|'attribute', group, name): (dtype kind, shape, units)}"""
    found = {}
    with h5py.File(path, "r") as f:
        for name, value in f.attrs.items():
            found[("attribute", "", name)] = (kind_of(f.attrs.get_id(name).dtype), None, None)

        def visit(path_, obj):
            parts = path_.rsplit("/", 1)
            group, name = (parts if len(parts) == 2 else ("", parts[0]))
            if isinstance(obj, h5py.Group):
                for a in obj.attrs:
                    if a not in GENERIC_GROUP_ATTRS:
                        found[("attribute", path_, a)] = (kind_of(obj.attrs.get_id(a).dtype),
                                                          None, None)
                return
            units = obj.attrs.get("units", b"")
            units = units.decode() if isinstance(units, bytes) else str(units)
            for a in obj.attrs:
                if a not in GENERIC_DATASET_ATTRS:
                    found[("attribute", path_, a)] = (kind_of(obj.attrs.get_id(a).dtype),
                                                      None, None)
            found[("dataset", group, name)] = (kind_of(obj.dtype), obj.shape, units)

        f.visititems(visit)
    return found


def check(h5_path, doc_path):
    doc = read_doc(doc_path)
    found = read_file(h5_path)
    problems = []
    label = lambda k: f"{k[0]} /{k[1]}/{k[2]}".replace("//", "/")  # noqa: E731
    for key in sorted(found):
        if key not in doc:
            problems.append(f"{label(key)} is in {h5_path} but not documented in {doc_path}")
    for key in sorted(doc, key=lambda k: doc[k]["line"]):
        e = doc[key]
        where = f"{doc_path}:{e['line']}"
        if key not in found:
            problems.append(f"{where}: documented {label(key)} is not in {h5_path}")
            continue
        kind, shape, units = found[key]
        want = DTYPES.get(e["dtype"])
        if e["dtype"] and want is None:
            problems.append(f"{where}: unknown dtype '{e['dtype']}' for {label(key)}")
        elif want is not None and want != kind:
            problems.append(f"{where}: {label(key)} is documented as {e['dtype']}, file has {kind}")
        if shape is not None and e["shape"]:
            dims = [d.strip() for d in e["shape"].split(" x ")]
            # Trailing dimensions given as numbers must match; a symbol (B: the body model's
            # shape coefficients) stands for a size the file's attributes give.
            same = len(dims) == len(shape) and all(
                not d.isdigit() or int(d) == n for d, n in zip(dims[1:], shape[1:]))
            if not same:
                problems.append(f"{where}: {label(key)} is documented as {e['shape']}, file "
                                f"has shape {shape}")
        if units is not None and e["unit"] is not None and e["unit"] != units:
            problems.append(f"{where}: {label(key)} is documented in '{e['unit']}', its units "
                            f"attribute is '{units}'")
    return len(found), problems


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    n, problems = check(argv[1], argv[2])
    for p in problems:
        print("output doc:", p)
    if problems:
        print(f"output doc: {len(problems)} problem(s)")
        return 1
    print(f"output doc: all {n} datasets and attributes of {argv[1]} documented, and nothing more")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))

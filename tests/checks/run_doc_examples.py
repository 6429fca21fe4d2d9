#!/usr/bin/python3
"""Runs every ```python block of a documentation page, so the examples users copy keep working.

usage: run_doc_examples.py DOC.md [FROM=TO ...]

Each block runs on its own in a fresh interpreter (this one, with numpy and h5py), after every
FROM in its text is replaced by TO (e.g. output/demo.h5=/tmp/run/np2.h5: the page names the
demo's output, the test a file it made). Fails (exit status 1) when a block fails, naming the
page and the block's first line; and when the page has no python block at all.
"""
import re
import subprocess
import sys


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        return 2
    doc = sys.argv[1]
    subs = [a.split("=", 1) for a in sys.argv[2:]]
    text = open(doc, encoding="utf-8").read()
    blocks = [(text.count("\n", 0, m.start()) + 2, m.group(1))
              for m in re.finditer(r"^```python\n(.*?)^```$", text, re.M | re.S)]
    if not blocks:
        print(f"{doc}: no python example")
        return 1
    failed = 0
    for line, code in blocks:
        for a, b in subs:
            code = code.replace(a, b)
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
        if r.returncode != 0:
            failed += 1
            print(f"{doc}:{line}: example failed (exit {r.returncode}):\n{r.stderr.strip()}")
        else:
            print(f"{doc}:{line}: ok " + " | ".join(r.stdout.strip().splitlines()[:2]))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

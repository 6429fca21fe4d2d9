#!/usr/bin/python3
"""The grasp acceptance figures of docs/performance.md from a mogras output file.

usage: /usr/bin/python3 tests/bench/grasp_report.py OUTPUT.h5

Success rate over all grasps; the other figures over the successful ones (definitions in
docs/grasp-synthesis.md). CPU time per grasp is the /timing grasp column summed over the
scenes divided by the grasps (run with OMP_NUM_THREADS=1 for a per-core figure).
"""
import sys

import h5py
import numpy as np


def main(path):
    with h5py.File(path, "r") as f:
        g = f["grasps"]
        ok = g["success"][:] == 1
        n = len(ok)
        if n == 0:
            print("no grasps in", path)
            return 1
        s = ok.sum()
        obj = [x.decode() for x in f["objects/id"][:]]
        placed = f["approaches/object"][:] if "object" in f["approaches"] else None
        rows = [
            ("grasps / successes", f"{n} / {s} ({100.0 * s / n:.1f} %)"),
        ]
        if s:
            sp = g["scene_penetration"][:][ok]
            fp = g["floor_penetration"][:][ok]
            hm = g["hand_mean_depth"][:][ok]
            hx = g["hand_max_depth"][:][ok]
            ft = g["fingertips_in_contact"][:][ok]
            pc = g["palm_contact"][:][ok]
            fh = g["feet_height"][:][ok]
            rows += [
                ("scene penetration mean / max", f"{100 * sp.mean():.3f} % / {100 * sp.max():.3f} %"),
                ("floor penetration max", f"{100 * fp.max():.4f} %"),
                ("hand depth mean / deepest vertex", f"{1e3 * hm.mean():.2f} mm / {1e3 * hx.max():.2f} mm"),
                ("fingertips in contact mean / min", f"{ft.mean():.2f} / {ft.min()}"),
                ("palm in contact", f"{pc.sum()} of {s}"),
                ("feet above the floor max", f"{1e3 * fh.max():.1f} mm"),
            ]
        t = f["timing/grasp"][:].sum()
        rows.append(("grasp CPU time per grasp (all starts)", f"{t / n:.3f} s"))
        if placed is not None:
            arow = g["approach_row"][:]
            fails = {}
            for i in np.nonzero(~ok)[0]:
                o = obj[placed[arow[i]]]
                fails[o] = fails.get(o, 0) + 1
            rows.append(("failures by object", ", ".join(f"{k} {v}" for k, v in sorted(fails.items())) or "none"))
        if "failed_limits" in g:
            bits = {1: "scene penetration", 2: "floor penetration", 4: "feet height",
                    8: "hand contact", 16: "hand depth"}
            fl = g["failed_limits"][:]
            by = [f"{name} {int(((fl & b) != 0).sum())}" for b, name in bits.items() if ((fl & b) != 0).any()]
            rows.append(("failures by limit", ", ".join(by) or "none"))
    w = max(len(r[0]) for r in rows)
    for k, v in rows:
        print(f"{k:<{w}}  {v}")
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__)
        sys.exit(2)
    sys.exit(main(sys.argv[1]))

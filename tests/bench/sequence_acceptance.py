#!/usr/bin/python3
"""Acceptance figures of the sequences of a mogras output file (issue 12; docs/sequences.md).

    /usr/bin/python3 tests/bench/sequence_acceptance.py OUTPUT.h5

Prints the yield (kept per scene, drops by reason), the quality figures of the kept samples
(median / 95th percentile / max) and the stage times, and checks every kept sample against
the stated bounds, independently of the filter where the file allows it:
  - planted-sole sliding in the infill <= 2.5 cm/s;
  - every infill and grasp frame within the walk's scene limits (deepest vertex <= 1 cm,
    fewer than 0.5 % of the vertices in occupied voxels);
  - the velocity jump at the boundary and at the grasp within the walk's own largest;
  - the pelvis never moves back along the boundary frame's heading (recomputed from the
    stored SMPL-X translations and global orientation);
  - the grasp frames equal the /grasps pose exactly;
  - the feet on the local floor surface (issue 13; the file's own surface columns, which need
    the posed body): no foot vertex more than 5 mm below it in any frame (surface_depth), the
    lower sole at most 5 mm above it (sole_gap), and the grasp's feet likewise
    (/grasps surface_depth, feet_surface_height).
Exit status 1 when a kept sample breaks a bound.
"""
import sys

import h5py
import numpy as np


def heading(rv):
    th = np.linalg.norm(rv)
    k = rv / th if th > 0 else np.zeros(3)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    R = np.eye(3) + np.sin(th) * K + (1 - np.cos(th)) * K @ K
    h = R[:2, 2]
    return h / np.linalg.norm(h)


def stats(x):
    x = np.asarray(x, dtype=float)
    return "%8.4f %8.4f %8.4f" % (np.median(x), np.percentile(x, 95), x.max())


def main(path):
    f = h5py.File(path, "r")
    s, sc, fr, g = f["sequences"], f["scenes"], f["sequence_frames"], f["grasps"]
    kept = s["kept"][:] != 0
    reason = s["drop_reason"].asstr()[:]
    print(f"{path}: {kept.sum()} of {len(kept)} samples kept in {len(sc['id'])} scenes")
    print("kept per scene:", list(sc["sequences_kept"][:]))
    print("drops:", {r: int((reason == r).sum()) for r in np.unique(reason) if r != "kept"})
    print(f"{'kept samples':28s}   median      p95      max")
    for name, scale, unit in [("infill_skating", 100, "cm/s"), ("walk_skating", 100, "cm/s"),
                              ("boundary_velocity_jump", 1, "m/s"),
                              ("grasp_velocity_jump", 1, "m/s"),
                              ("walk_velocity_jump", 1, "m/s"), ("max_velocity_jump", 1, "m/s"),
                              ("scene_depth", 100, "cm"), ("inside_fraction", 100, "%"),
                              ("floor_penetration", 1000, "mm"),
                              ("surface_depth", 1000, "mm"), ("surface_fraction", 100, "%"),
                              ("sole_gap", 1000, "mm"), ("ik_error", 1000, "mm"),
                              ("infill_duration", 1, "s"), ("infill_distance", 1, "m"),
                              ("steps", 1, "")]:
        print(f"{name + ' (' + unit + ')':28s} {stats(s[name][:][kept] * scale)}")
    gr = s["grasp_row"][:][kept]
    print("grasps of kept samples: foot vertices below the plane z = 0 %.3f %%, below the "
          "floor surface %.3f %% (deepest %.1f mm)" %
          (100 * g["floor_penetration"][:][gr].mean() if len(gr) else 0,
           100 * g["surface_penetration"][:][gr].mean() if len(gr) else 0,
           1000 * g["surface_depth"][:][gr].max() if len(gr) else 0))
    fc = s["forward_correction"][:][kept]
    print("forward_correction 0/1/2:", [int((fc == v).sum()) for v in (0, 1, 2)])
    t = f["timing"]
    total = float(t["total"][:].sum())
    parts = {k: float(t[k][:].sum()) for k in ("alignment", "grasp", "infill", "contacts")}
    print(f"scene work {total:.1f} s: " +
          ", ".join(f"{k} {v:.1f} s ({100 * v / total:.1f} %)" for k, v in parts.items()))
    print(f"{kept.sum() / total:.2f} kept sequences and {len(kept) / total:.2f} samples per "
          "second per core")

    bad = []
    for i in np.flatnonzero(kept):
        if s["infill_skating"][i] > 0.025:
            bad.append(("skating", i))
        if s["scene_depth"][i] > 0.01 or s["inside_fraction"][i] >= 0.005:
            bad.append(("scene", i))
        if max(s["boundary_velocity_jump"][i], s["grasp_velocity_jump"][i]) > \
                s["walk_velocity_jump"][i]:
            bad.append(("jump", i))
        if s["surface_depth"][i] > 0.005 or s["sole_gap"][i] > 0.005:
            bad.append(("floor surface", i))
        gi = s["grasp_row"][i]
        if g["surface_depth"][gi] > 0.005 or g["feet_surface_height"][gi] > 0.005:
            bad.append(("grasp floor surface", i))
        lo, w, m, n = (s["first_frame"][i], s["walk_frames"][i], s["infill_frames"][i],
                       s["num_frames"][i])
        for name in ("transl", "global_orient", "body_pose", "right_hand_pose",
                     "left_hand_pose"):
            if not np.all(fr[name][lo + w + m:lo + n] == g[name][s["grasp_row"][i]]):
                bad.append(("grasp frames", i, name))
        tr = fr["transl"][lo + w - 1:lo + w + m + 1]
        d = heading(fr["global_orient"][lo + w - 1])
        if np.min(np.diff(tr[:, :2], axis=0) @ d) < -1e-9:
            bad.append(("backward", i))
    print("bounds:", "all kept samples within them" if not bad else f"FAIL {bad[:10]}")
    return 1 if bad else 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1]))

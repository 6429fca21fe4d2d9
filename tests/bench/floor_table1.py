#!/usr/bin/python3
"""Table 1 of `mogras refine-floor` against the numpy peer (tests/bench/floor_peer.py) on
procedural rooms (issue 13), scored also against the known floor warp.

  /usr/bin/python3 tests/bench/floor_table1.py --mogras build/mogras --workdir /tmp/floor_t1

Writes `--count` scan-like and clean rooms with `mogras synth-scenes`, refines them with
mogras (OMP_NUM_THREADS=1, scenes.center_on_floor=false so the truth applies in the file
frame) and with the peer, and prints one markdown table per setting. Figures are averages
over the scenes of per-scene values over the floor-labelled vertices (labels 2, 20):
mean |z| and std of z (Table 1), and "true |z|": mean |z| after refinement over the true
floor vertices (floor-labelled, within --truth-band of the warped floor before refinement);
"true std z": the std of z over the same true floor vertices (Table 1 on the true floor);
"ideal": every vertex at its true height (the exact correction, noise left);
"clutter height error": mean |z after - true height above the floor| over the other
floor-labelled vertices (rugs, clutter, furniture bottoms: they should keep their height).
Time is the refinement alone, summed over the scenes (mogras: its printed ms; the peer:
time.perf_counter around floor_peer.refine, PLY reading excluded)."""
import argparse
import json
import math
import os
import pathlib
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import floor_peer  # noqa: E402


def warp_height(w, x, y):
    h = w["offset"] + w["slope_x"] * x + w["slope_y"] * y
    for v in w["waves"]:
        h = h + v["amplitude"] * np.sin(v["kx"] * x + v["ky"] * y + v["phase"])
    for s in w["steps"]:
        t = s["nx"] * x + s["ny"] * y - s["d"]
        if s["width"] <= 0:
            h = h + s["height"] * (t >= 0)
        else:
            u = np.clip(t / s["width"], 0, 1)
            h = h + s["height"] * u * u * (3 - 2 * u)
    return h


def run(cmd, env=None):
    r = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if r.returncode != 0:
        sys.exit(f"failed: {' '.join(cmd)}\n{r.stdout}\n{r.stderr}")
    return r.stdout


def scenes_of(d):
    return sorted(p for p in pathlib.Path(d).iterdir() if p.is_dir())


def stats(z):
    return float(np.abs(z).mean()), float(z.std())


def setting(args, env, src, name, W, S, extra):
    out = pathlib.Path(args.workdir) / f"out_{name}"
    sets = [f"scenes.center_on_floor=false", f"floor.window_size={W}",
            f"floor.window_stride={S}"] + extra
    cmd = [args.mogras, "refine-floor", *map(str, scenes_of(src)), "-o", str(out)]
    for s in sets:
        cmd += ["--set", s]
    text = run(cmd, env)
    ms = {ln.split()[0]: float(ln.split()[-1]) for ln in text.splitlines()
          if ln.startswith("proc") and len(ln.split()) == 8}
    rows = {"before": [], "ideal": [], "mogras": [], "peer": []}
    t_peer = 0.0
    for sc in scenes_of(src):
        sid = sc.name
        assert (sc / f"{sid}.txt").read_text().split("=")[1].split() == \
            "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1".split(), "axis alignment must be identity"
        xyz, lab = floor_peer.read_ply_vertices(sc / f"{sid}_vh_clean_2.labels.ply")
        warp = json.loads((sc / f"{sid}.floor_truth.json").read_text())
        fl = np.isin(lab, floor_peer.FLOOR_LABELS)
        true = fl & (np.abs(xyz[:, 2] - warp_height(warp, xyz[:, 0], xyz[:, 1])) <
                     args.truth_band)
        above = xyz[:, 2] - warp_height(warp, xyz[:, 0], xyz[:, 1])  # true height over floor
        clutter = fl & ~true
        m, _ = floor_peer.read_ply_vertices(out / sid / f"{sid}_vh_clean_2.labels.ply")
        t0 = time.perf_counter()
        p, _, _ = floor_peer.refine(xyz, lab, W, S, args.peer_min_vertices)
        t_peer += time.perf_counter() - t0
        ideal = xyz.copy()
        ideal[:, 2] = above  # the exact correction: every vertex at its true height
        for key, v in (("before", xyz), ("ideal", ideal), ("mogras", m), ("peer", p)):
            rows[key].append((*stats(v[fl, 2]), float(np.abs(v[true, 2]).mean()),
                              float(np.abs(v[clutter, 2] - above[clutter]).mean())
                              if clutter.any() else 0.0, float(v[true, 2].std())))
    before_true = np.array([r[2] for r in rows["before"]])
    times = {"before": math.nan, "ideal": math.nan, "mogras": sum(ms.values()), "peer": 1e3 * t_peer}
    print(f"\n#### {name}: W = {W} m, S = {S} m{', ' + ', '.join(extra) if extra else ''} "
          f"({len(before_true)} rooms)\n")
    print("| | mean \\|z\\| (m) | std z (m) | true \\|z\\| (m) | true std z (m) "
          "| true \\|z\\| worst room (m) | clutter height error (m) | rooms worse than before "
          "| time (ms) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for key, r in rows.items():
        a = np.array(r)
        worse = "" if key in ("before", "ideal") else str(int((a[:, 2] > before_true).sum()))
        t = "" if key in ("before", "ideal") else f"{times[key]:.1f}"
        print(f"| {key} | {a[:, 0].mean():.5f} | {a[:, 1].mean():.5f} | {a[:, 2].mean():.5f} "
              f"| {a[:, 4].mean():.5f} | {a[:, 2].max():.5f} | {a[:, 3].mean():.5f} | {worse} "
              f"| {t} |")
    mo, pe = np.array(rows["mogras"]).mean(0), np.array(rows["peer"]).mean(0)
    print(f"\nmogras vs peer: mean |z| {'better' if mo[0] < pe[0] else 'WORSE'} "
          f"({mo[0] / pe[0]:.3f}x), std {'better' if mo[1] < pe[1] else 'WORSE'} "
          f"({mo[1] / pe[1]:.3f}x), true |z| {'better' if mo[2] < pe[2] else 'WORSE'} "
          f"({mo[2] / pe[2]:.3f}x), true std {'better' if mo[4] < pe[4] else 'WORSE'} "
          f"({mo[4] / pe[4]:.3f}x), speed {times['peer'] / times['mogras']:.1f}x")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--mogras", default="build/mogras")
    ap.add_argument("--workdir", default="/tmp/floor_table1")
    ap.add_argument("--count", type=int, default=6)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--truth-band", type=float, default=0.015)
    ap.add_argument("--peer-min-vertices", type=int, default=10)
    args = ap.parse_args()
    env = dict(os.environ, OMP_NUM_THREADS="1")
    wd = pathlib.Path(args.workdir)
    wd.mkdir(parents=True, exist_ok=True)
    for name, extra in (("scan", ["--set", "procedural.scan_like=true"]), ("clean", [])):
        if not (wd / name).exists():
            run([args.mogras, "synth-scenes", str(wd / name), "--count", str(args.count),
                 "--seed", str(args.seed), *extra], env)
    scan, clean = wd / "scan", wd / "clean"
    setting(args, env, scan, "scan-default", 0.5, 0.35, [])
    setting(args, env, scan, "scan-default-nogrowth", 0.5, 0.35, ["floor.max_window_growth=1"])
    for W in (0.25, 0.5, 0.75, 1.0):
        setting(args, env, scan, f"scan-W{W}", W, round(0.7 * W, 4), [])
    setting(args, env, clean, "clean-default", 0.5, 0.35, [])


if __name__ == "__main__":
    main()

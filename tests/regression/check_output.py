#!/usr/bin/python3
"""Checks a mogras run file (h5py) and, given two files, that their datasets are identical.

usage: check_output.py FILE [OTHER_FILE] [--expect-scenes N] [--expect-skipped N]
                       [--expect-approaches] [--across-commits]
--across-commits: the two files come from builds of different commits (a before/after
comparison of a refactoring); their mogras_commit attributes may differ.
Exit status 0 when every check passes; each failure is printed.
"""
import sys

import h5py
import numpy as np

failures = []


def check(cond, msg):
    if not cond:
        failures.append(msg)


# Attributes that legitimately differ between runs of the same configuration.
RUN_DEPENDENT_ATTRS = {"start_time", "end_time", "wall_seconds", "ranks", "threads"}


# Keys that cannot change results (config::key_affects_results): where and how a run writes,
# restarts, reports progress, shards.
RUN_HANDLING_KEYS = ("output", "overwrite", "allow_empty", "progress_interval", "checkpoint",
                     "restart", "shard", "compression", "chunk_rows", "store_results",
                     "batch_mb", "export_dir")


def config_without_output(text):
    """The configuration without the keys of one run's handling (where it writes, restarts)."""
    return "\n".join(l for l in text.splitlines()
                     if not l.startswith(tuple(k + " = " for k in RUN_HANDLING_KEYS)))


def text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def check_clip_betas(f):
    """/clips/betas: C x body_betas; an AMASS clip's row is its file's betas (cut or zero-padded
    to body_betas), every other clip's row zeros (the template shape)."""
    c = f["clips"]
    nb = int(f.attrs["body_betas"])
    if nb == 0:
        check("betas" not in c, "/clips/betas written for a body without shape coefficients")
        return
    check("betas" in c, "/clips/betas missing")
    if "betas" not in c:
        return
    b = c["betas"][:]
    check(b.shape == (c["id"].shape[0], nb), f"/clips/betas is {b.shape}, expected (C, {nb})")
    for k in range(min(b.shape[0], c["id"].shape[0])):
        src, path = text(c["source"][k]), text(c["file"][k])
        want = np.zeros(nb)
        if src == "amass":
            own = np.asarray(np.load(path)["betas"], dtype=np.float64).ravel()[:nb]
            want[:len(own)] = own
        check(np.array_equal(b[k], want), f"/clips/betas row {k} ({src} {path}) is not its shape")


def check_approaches(f, s, n):
    """The approach tables and the library tables they point into."""
    for g in ["approaches", "approach_frames", "clips", "objects"]:
        check(g in f, f"/{g} missing")
        if g not in f:
            return
    ap, fr = f["approaches"], f["approach_frames"]
    na = ap["scene_row"].shape[0]
    for name, ds in ap.items():
        check(ds.shape[0] == na, f"/approaches/{name} has {ds.shape[0]} rows, expected {na}")
        check("description" in ds.attrs, f"/approaches/{name} lacks a description attribute")
    nf = fr["transl"].shape[0]
    for name, ds in fr.items():
        check(ds.shape[0] == nf, f"/approach_frames/{name} has {ds.shape[0]} rows, expected {nf}")
    check(fr["body_pose"].shape[1:] == (63,), "body_pose is not (N, 63)")
    nclips = f["clips"]["id"].shape[0]
    nobj = f["objects"]["id"].shape[0]
    check_clip_betas(f)
    if na == 0:
        check(nf == 0, "approach frames without approaches")
        return
    cnt = ap["num_frames"][:]
    first = ap["first_frame"][:]
    check(np.all(cnt > 0), "an approach without frames")
    check(np.array_equal(first, np.concatenate([[0], np.cumsum(cnt)[:-1]])),
          "first_frame is not the exclusive prefix sum of num_frames")
    check(int(cnt.sum()) == nf, "num_frames do not add up to the /approach_frames rows")
    rows = ap["scene_row"][:]
    check(np.all(np.diff(rows) >= 0) and np.all(rows < n), "approach scene_row out of order")
    check(np.array_equal(ap["scene_index"][:], s["index"][:][rows]), "approach scene_index mismatch")
    rrows = ap["receptacle_row"][:]
    check(np.array_equal(f["receptacles"]["scene_row"][:][rrows], rows),
          "approach receptacle_row points at another scene's receptacle")
    clip = ap["clip"][:]
    check(np.all((clip >= 0) & (clip < nclips)), "approach clip outside /clips")
    obj = ap["object"][:]
    check(np.all((obj >= -1) & (obj < nobj)), "approach object outside /objects")
    check(np.all(np.isfinite(fr["transl"][:])) and np.all(np.isfinite(fr["body_pose"][:])),
          "non-finite approach frames")
    check(np.all(ap["facing_error"][:] >= 0), "negative facing error")
    per_scene = np.bincount(rows, minlength=n)
    check(np.array_equal(per_scene, s["align_accepted"][:]), "align_accepted != approaches per scene")
    check_grasps(f, s, n, ap)


def check_grasps(f, s, n, ap):
    """/grasps: one row per approach with an object (when grasp.enabled), limits of successes."""
    check("grasps" in f and "grasp_contacts" in f, "/grasps or /grasp_contacts missing")
    if "grasps" not in f:
        return
    g = f["grasps"]
    ng = g["success"].shape[0]
    for name, ds in g.items():
        check(ds.shape[0] == ng, f"/grasps/{name} has {ds.shape[0]} rows, expected {ng}")
        check("description" in ds.attrs, f"/grasps/{name} lacks a description attribute")
    check(int(s["grasps"][:].sum()) == ng, "/scenes/grasps does not add up to /grasps rows")
    check(int(s["grasp_successes"][:].sum()) == int(g["success"][:].sum()),
          "/scenes/grasp_successes != successful grasps")
    if ng == 0:
        return
    arow = g["approach_row"][:]
    check(np.all(np.diff(arow) > 0), "grasp approach_row not strictly increasing")
    check(np.all(ap["object"][:][arow] >= 0), "a grasp of an approach without an object")
    check(np.array_equal(g["scene_row"][:], ap["scene_row"][:][arow]), "grasp scene_row mismatch")
    import tomllib
    cfg = tomllib.loads(text(f.attrs["config"]))["grasp"]
    if cfg["enabled"]:
        check(ng == int((ap["object"][:] >= 0).sum()), "an approach with an object lacks a grasp")
    ok = g["success"][:] == 1
    check(np.all(g["scene_penetration"][:][ok] <= cfg["max_scene_penetration"] + 1e-12),
          "successful grasp above the scene penetration limit")
    # The floor limits hold on the local floor surface (the plane's columns are reported only),
    # or on the plane with collision.floor_placement = false (the ablation).
    on_surface = tomllib.loads(text(f.attrs["config"]))["collision"]["floor_placement"]
    below, foot = (("surface_penetration", "feet_surface_height") if on_surface else
                   ("floor_penetration", "feet_height"))
    check(np.all(g[below][:][ok] <= cfg["max_floor_penetration"] + 1e-12),
          "successful grasp above the floor penetration limit")
    if on_surface:
        check(np.all(g["surface_depth"][:][ok] <= cfg["max_floor_depth"] + 1e-12),
              "successful grasp with a foot too deep below the floor surface")
    check(np.all(g[foot][:][ok] <= cfg["max_feet_height"] + 1e-12),
          "successful grasp with a floating foot")
    check(np.all(g["hand_max_depth"][:][ok] <= cfg["max_hand_depth"] + 1e-12),
          "successful grasp with the hand too deep in the object")
    check(np.all(g["fingertips_in_contact"][:][ok] >= cfg["min_fingertips"]),
          "successful grasp with too few fingertips in contact")
    check(np.all(g["palm_contact"][:][ok] == 1), "successful grasp without palm contact")
    cnt, first = g["num_contacts"][:], g["first_contact"][:]
    check(np.array_equal(first, np.concatenate([[0], np.cumsum(cnt)[:-1]])),
          "first_contact is not the exclusive prefix sum of num_contacts")
    verts = f["grasp_contacts"]["vertex"][:]
    check(verts.shape[0] == int(cnt.sum()), "grasp_contacts rows != sum of num_contacts")
    nv = int(f.attrs["body_vertices"])
    check(np.all((verts >= 0) & (verts < nv)), "contact vertex outside the body model")
    check(np.all(np.isfinite(g["right_hand_pose"][:])), "non-finite grasp pose")
    # Diagnostics: the failed-limit flags say exactly when a grasp fails; each flag matches
    # its metric; the block costs are non-negative and sum to the cost.
    failed = g["failed_limits"][:]
    check(np.array_equal(failed == 0, ok), "failed_limits == 0 is not the same as success")
    scene_bad = g["scene_penetration"][:] > cfg["max_scene_penetration"]
    check(np.array_equal((failed & 1) != 0, scene_bad), "failed_limits bit 1 (scene) mismatch")
    depth_bad = g["hand_max_depth"][:] > cfg["max_hand_depth"]
    check(np.array_equal((failed & 16) != 0, depth_bad), "failed_limits bit 16 (hand depth) mismatch")
    check(np.all(np.isin(g["hand_resolve"][:], [0, 1, 2])), "hand_resolve outside 0, 1, 2")
    bc, cost = g["block_costs"][:], g["cost"][:]
    names = text(g.attrs["block_names"]).split(",")
    check(bc.shape == (ng, len(names)), "block_costs columns != block_names")
    check(np.all(bc >= 0), "negative block cost")
    check(np.allclose(bc.sum(axis=1), cost, rtol=1e-9, atol=1e-12), "block costs do not sum to cost")
    check(np.all(g["initial_cost"][:] >= 0), "negative initial cost")


def check_approach_limits(f):
    """Approaches exist and meet the configured alignment limits; placed objects sit on
    their support within 1 mm."""
    import tomllib
    cfg = tomllib.loads(text(f.attrs["config"]))["alignment"]
    ap = f["approaches"]
    na = ap["scene_row"].shape[0]
    check(na > 0, "no approaches")
    if na == 0:
        return
    eps = 1e-9
    check(np.all(ap["facing_error"][:] <= cfg["max_facing_error"] + eps), "facing error above limit")
    e = ap["edge_distance"][:]
    check(np.all((e >= cfg["min_reach"] - eps) & (e <= cfg["max_reach"] + eps)),
          "end pelvis outside the reach band")
    check(np.all(ap["max_penetration"][:] <= cfg["max_penetration"] + 1e-6), "penetration above limit")
    check(np.all(ap["inside_fraction"][:] < cfg["max_inside_fraction"]), "inside fraction above limit")
    check(np.all(ap["max_sole_deviation"][:] <= cfg["max_sole_deviation"] + 1e-6),
          "soles off the floor")
    obj = ap["object"][:]
    placed = obj >= 0
    check(placed.sum() > 0, "no object placed")
    check(np.all(ap["object_gap"][:][placed] < 1e-3), "object floats more than 1 mm")
    check(np.all(ap["object_penetration"][:][placed] < 1e-3), "object sinks more than 1 mm")
    # The pelvis of the last frame is the end_pelvis column's x-y (transl is the pelvis
    # joint minus its rest offset, so only the horizontal distance travelled can be compared).
    first, cnt = ap["first_frame"][:], ap["num_frames"][:]
    fr = f["approach_frames"]["transl"][:]
    last = fr[first + cnt - 1]
    start = fr[first]
    check(np.all(np.linalg.norm(last[:, :2] - start[:, :2], axis=1) > 0.2),
          "an approach that does not walk")


def check_file(path, expect_scenes=None, expect_skipped=None):
    f = h5py.File(path, "r")
    a = {k: (text(v) if isinstance(v, (bytes, str)) else v) for k, v in f.attrs.items()}
    for key in ["schema_version", "mogras_version", "mogras_commit", "config", "units",
                "scenes_processed", "scenes_skipped", "ranks", "threads", "start_time",
                "end_time", "catalogue_size"]:
        check(key in a, f"{path}: root attribute {key} missing")
    check(a["schema_version"] == 2, "schema_version != 2")
    check("[collision]" in a["config"] and "voxel_size" in a["config"],
          "config attribute lacks the effective configuration")
    n = int(a["scenes_processed"])
    k = int(a["scenes_skipped"])
    check(n + k == int(a["catalogue_size"]), "processed + skipped != catalogue size")
    if expect_scenes is not None:
        check(n == expect_scenes, f"expected {expect_scenes} processed scenes, got {n}")
    if expect_skipped is not None:
        check(k == expect_skipped, f"expected {expect_skipped} skipped scenes, got {k}")

    s = f["scenes"]
    for name, ds in s.items():
        check(ds.shape[0] == n, f"/scenes/{name} has {ds.shape[0]} rows, expected {n}")
        check("description" in ds.attrs, f"/scenes/{name} lacks a description attribute")
    idx = s["index"][:]
    check(np.all(np.diff(idx) > 0), "/scenes/index not strictly increasing")
    hist = s["label_histogram"][:]
    check(hist.shape == (n, 41), f"label_histogram shape {hist.shape}")
    check(np.array_equal(hist.sum(axis=1), s["num_vertices"][:]),
          "label histogram rows do not sum to the vertex count")
    check(np.array_equal(s["floor_vertices"][:], hist[:, 2] + hist[:, 20]),
          "floor_vertices != histogram[2] + histogram[20]")
    dims = s["voxel_dims"][:]
    total = dims.prod(axis=1)
    check(np.all(total > 0), "empty voxel grids")
    check(np.allclose(s["occupied_fraction"][:] * total, s["occupied_voxels"][:], atol=0.5),
          "occupied_fraction * voxels != occupied_voxels")
    check(np.all(s["occupied_voxels"][:] > 0), "a scene with no occupied voxel")
    check(np.all(s["sdf_min"][:] < 0) and np.all(s["sdf_max"][:] > 0),
          "signed distance field lacks inside or outside values")
    bmin, bmax = s["bbox_min"][:], s["bbox_max"][:]
    check(np.all(bmax > bmin), "degenerate bounding boxes")
    origin = s["voxel_origin"][:]
    h = s["voxel_size"][:][:, None]
    check(np.all(origin <= bmin + 1e-9) and np.all(origin + dims * h >= bmax - 1e-9),
          "voxel grid does not cover the scene bounding box")
    ids = [x.decode() if isinstance(x, bytes) else x for x in s["id"][:]]
    check(len(set(ids)) == n, "duplicate scene ids")

    r = f["receptacles"]
    cnt = s["receptacle_count"][:]
    off = s["receptacle_offset"][:]
    m = int(cnt.sum())
    for name, ds in r.items():
        check(ds.shape[0] == m, f"/receptacles/{name} has {ds.shape[0]} rows, expected {m}")
    check(np.array_equal(off, np.concatenate([[0], np.cumsum(cnt)[:-1]]) if n else off),
          "receptacle_offset is not the exclusive prefix sum of receptacle_count")
    if m:
        rows = r["scene_row"][:]
        check(np.array_equal(rows, np.repeat(np.arange(n), cnt)), "receptacle scene_row mismatch")
        check(np.array_equal(r["scene_index"][:], idx[rows]), "receptacle scene_index mismatch")
        check(np.all(r["area"][:] > 0), "receptacle with non-positive area")
        areas = np.bincount(rows, weights=r["area"][:], minlength=n)
        check(np.allclose(areas, s["receptacle_area"][:]), "receptacle_area != sum of areas")
        cfg = a["config"]
        check(np.all(np.isin(r["label"][:], [7, 12, 14, 15, 17, 32, 3])) or "labels = [7" not in cfg,
              "receptacle with a label outside the configured set")

    if "floor_windows" in f:
        w = f["floor_windows"]
        grid = s["floor_window_grid"][:]
        per_scene = grid.prod(axis=1)
        nw = int(per_scene.sum())
        for name, ds in w.items():
            check(ds.shape[0] == nw, f"/floor_windows/{name} has {ds.shape[0]} rows, expected {nw}")
        woff = s["floor_window_offset"][:]
        check(np.array_equal(woff, np.concatenate([[0], np.cumsum(per_scene)[:-1]]) if n else woff),
              "floor_window_offset is not the exclusive prefix sum of the window counts")
        if nw:
            wrows = w["scene_row"][:]
            check(np.array_equal(wrows, np.repeat(np.arange(n), per_scene)), "window scene_row mismatch")
            interp = np.bincount(wrows, weights=w["interpolated"][:], minlength=n)
            check(np.array_equal(interp, s["floor_interpolated_windows"][:]),
                  "floor_interpolated_windows != interpolated windows")
        refined = s["floor_refined"][:] == 1
        check(np.all(s["refined_floor_abs_z_mean"][:][refined] <= s["floor_abs_z_mean"][:][refined] + 1e-4),
              "floor refinement made a floor worse")

    check_approaches(f, s, n)

    sk = f["skipped"]
    for name, ds in sk.items():
        check(ds.shape[0] == k, f"/skipped/{name} has {ds.shape[0]} rows, expected {k}")
    t = f["timing"]
    check(t["index"].shape[0] == n + k, "/timing rows != processed + skipped")
    check(np.all(t["total"][:] >= 0), "negative timings")
    all_idx = np.sort(np.concatenate([idx, sk["index"][:]]))
    check(np.array_equal(all_idx, np.arange(n + k)), "scenes and skipped do not cover the catalogue")
    return f


def compare(fa, fb):
    def visit(g1, g2, path):
        check(sorted(g1.keys()) == sorted(g2.keys()), f"{path}: members differ")
        for key in g1.keys():
            p = f"{path}/{key}"
            if p == "/timing" or key not in g2:
                continue
            x, y = g1[key], g2[key]
            if isinstance(x, h5py.Group):
                visit(x, y, p)
            else:
                check(x.dtype == y.dtype and x.shape == y.shape, f"{p}: dtype/shape differ")
                if x.shape == y.shape:
                    check(np.array_equal(x[()], y[()]), f"{p}: values differ")

    visit(fa, fb, "")
    for key in fa.attrs:
        if key in RUN_DEPENDENT_ATTRS:
            continue
        va, vb = fa.attrs[key], fb.attrs.get(key)
        if isinstance(va, bytes):
            va, vb = text(va), text(vb)
        if key == "config":
            va, vb = config_without_output(va), config_without_output(vb)
        check(np.array_equal(va, vb), f"root attribute {key} differs: {va!r} vs {vb!r}")


def main():
    args = sys.argv[1:]
    opts = {}
    for flag in ["--expect-scenes", "--expect-skipped"]:
        if flag in args:
            i = args.index(flag)
            opts[flag] = int(args[i + 1])
            del args[i:i + 2]
    if "--across-commits" in args:
        args.remove("--across-commits")
        RUN_DEPENDENT_ATTRS.add("mogras_commit")
    expect_approaches = "--expect-approaches" in args
    if expect_approaches:
        args.remove("--expect-approaches")
    fa = check_file(args[0], opts.get("--expect-scenes"), opts.get("--expect-skipped"))
    if expect_approaches:
        check_approach_limits(fa)
    if len(args) > 1:
        fb = check_file(args[1], opts.get("--expect-scenes"), opts.get("--expect-skipped"))
        compare(fa, fb)
    for msg in failures:
        print("FAIL:", msg)
    print(f"check_output: {len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

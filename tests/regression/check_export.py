#!/usr/bin/python3
"""Checks a `mogras export` file against the run output it came from.

usage: check_export.py EXPORT.h5 OUTPUT.h5

Recomputed from the output, independently of mogras's C++ code:
  - every exported frame is a frame of a kept sequence with the stored SMPL-X parameters,
    scene, split, object and object pose;
  - contact: the right-hand contact counts, recomputed from /sequence_contacts and the
    export's /body vertex groups, equal the exported ones and meet the stated thresholds;
  - held: grasp segment, or hand_speed <= max_hand_speed;
  - scene: inside_fraction <= max_inside_fraction, and for grasp-segment frames it equals the
    run's own /grasps/scene_penetration of that pose (fraction of body vertices in occupied
    voxels of the same grid);
  - completeness of the grasp segments: a kept sequence's first grasp frame is exported exactly
    when its contact and the run's scene_penetration meet the thresholds (and it is not a
    repeat of the previous exported pose), and no other grasp-segment copy is (distinct poses);
  - crops: one per sequence with frames, centred on the object; the voxel crop on the scene's
    lattice and column-filled; the BEV image agrees with the voxel crop's column tops.
"""
import sys

import h5py
import numpy as np


def attr(obj, name):
    v = obj.attrs[name]
    return v.decode() if isinstance(v, bytes) else v


def main(export_path, output_path):
    e, f = h5py.File(export_path, "r"), h5py.File(output_path, "r")
    fr, cr, body = e["frames"], e["crops"], e["body"]
    n = fr["sequence_row"].shape[0]
    assert n > 0
    min_contacts, min_tips = int(e.attrs["min_hand_contacts"]), int(e.attrs["min_fingertips"])
    palm_counts, distinct = bool(e.attrs["palm_counts"]), bool(e.attrs["distinct_poses"])
    max_speed, max_inside = float(e.attrs["max_hand_speed"]), float(e.attrs["max_inside_fraction"])
    assert attr(e, "source_file").endswith(output_path.split("/")[-1])
    assert int(e.attrs["source_schema_version"]) == int(f.attrs["schema_version"])
    assert attr(e, "source_config") == attr(f, "config")

    hand = set(body["right_hand"][:].tolist())
    palm = set(body["right_palm"][:].tolist())
    tips = {}
    for v, k in zip(body["right_fingertip"][:], body["right_fingertip_finger"][:]):
        tips[int(v)] = int(k)
    assert palm <= hand and set(tips) <= hand and len(set(tips.values())) == 5

    s, sf = f["sequences"], f["sequence_frames"]
    vertex = f["sequence_contacts/vertex"][:]
    first_contact, n_obj = sf["first_contact"][:], sf["num_object_contacts"][:]
    segment_all = sf["segment"][:]
    kept, first, num = s["kept"][:], s["first_frame"][:], s["num_frames"][:]
    scene_split = f["scenes/split"][:]
    grasp_pen = f["grasps/scene_penetration"][:]
    params = ("transl", "global_orient", "body_pose", "left_hand_pose", "right_hand_pose")
    P = {k: sf[k][:] for k in params}

    def contact(row):
        c = set(vertex[first_contact[row]:first_contact[row] + n_obj[row]].tolist())
        h = c & hand
        return len(h), len({tips[v] for v in h if v in tips}), bool(h & palm)

    def stable(c):
        return c[0] >= min_contacts and (c[1] >= min_tips or (palm_counts and c[2]))

    seq = fr["sequence_row"][:]
    rows = fr["frame_row"][:]
    split_filter = attr(e, "split")
    names = attr(e, "split_names").split(",")
    for i in range(n):
        q, row = int(seq[i]), int(rows[i])
        assert kept[q] == 1 and first[q] <= row < first[q] + num[q], i
        assert row == first[q] + fr["frame"][i]
        assert fr["segment"][i] == segment_all[row]
        assert fr["scene_row"][i] == s["scene_row"][q] and fr["object"][i] == s["object"][q]
        assert fr["split"][i] == scene_split[s["scene_row"][q]]
        if split_filter != "all":
            assert names[fr["split"][i]] == split_filter
        assert fr["scene_id"].asstr()[i] == f["scenes/id"].asstr()[s["scene_row"][q]]
        assert fr["object_id"].asstr()[i] == f["objects/id"].asstr()[s["object"][q]]
        assert np.array_equal(fr["object_position"][i], s["object_position"][q])
        assert fr["object_yaw"][i] == s["object_yaw"][q]
        pose = fr["object_pose"][i]
        c, sn = np.cos(s["object_yaw"][q]), np.sin(s["object_yaw"][q])
        assert np.allclose(pose[:3, :3], [[c, -sn, 0], [sn, c, 0], [0, 0, 1]], atol=1e-12)
        assert np.array_equal(pose[:3, 3], s["object_position"][q])
        for k in params:
            assert np.array_equal(fr[k][i], P[k][row]), (i, k)
        ct = contact(row)
        assert ct == (fr["hand_contacts"][i], fr["fingertips"][i], bool(fr["palm"][i])), (i, ct)
        assert stable(ct), (i, ct)
        assert fr["segment"][i] == 2 or fr["hand_speed"][i] <= max_speed, i
        assert fr["inside_fraction"][i] <= max_inside, i
        if fr["segment"][i] == 2:
            g = s["grasp_row"][q]
            assert abs(fr["inside_fraction"][i] - grasp_pen[g]) < 1e-12, (i, grasp_pen[g])
    assert len(set(zip(seq.tolist(), rows.tolist()))) == n  # no frame twice
    assert np.all(np.diff(seq) >= 0)  # source order

    # Completeness of the grasp segments (decided from the output alone).
    exported = set(rows.tolist())
    by_seq = {}
    for q_, r_ in zip(seq.tolist(), rows.tolist()):
        by_seq.setdefault(q_, []).append(r_)
    candidates = 0
    for q in np.flatnonzero(kept == 1):
        if split_filter != "all" and names[scene_split[s["scene_row"][q]]] != split_filter:
            continue
        grasp_rows = [r for r in range(first[q], first[q] + num[q]) if segment_all[r] == 2]
        g0 = grasp_rows[0]
        ok = stable(contact(g0)) and grasp_pen[s["grasp_row"][q]] <= max_inside
        before = [r for r in by_seq.get(int(q), []) if r < g0]
        repeat = distinct and before and all(np.array_equal(P[k][before[-1]], P[k][g0])
                                             for k in params)
        want = ok and not repeat
        assert (g0 in exported) == want, (q, ok, repeat)
        if distinct:
            assert not any(r in exported for r in grasp_rows[1:]), q
        candidates += want
    assert candidates > 0

    # Crops.
    crop = fr["crop"][:]
    C = cr["sequence_row"].shape[0]
    assert sorted(set(crop.tolist())) == list(range(C))
    assert np.array_equal(cr["sequence_row"][:][crop], seq)
    assert np.all(np.diff(cr["sequence_row"][:]) > 0)
    h = float(cr.attrs["voxel_size"])
    size, npix = float(cr.attrs["bev_size"]), int(cr.attrs["bev_pixels"])
    extent = cr.attrs["voxel_extent"]
    bev, vox = cr["bev"], cr["voxels"]
    assert bev.shape[1:] == (npix, npix) and bev.dtype == np.float32
    assert vox.shape[1:] == tuple(int(round(x / h)) for x in extent[::-1])
    agree_total, pixels_total = 0, 0
    for c in range(C):
        q = cr["sequence_row"][c]
        p = s["object_position"][q]
        assert np.allclose(cr["bev_origin"][c] + size / 2, p[:2], atol=1e-9)
        vo = cr["voxel_origin"][c]
        scene_row = cr["scene_row"][c]
        so = f["scenes/voxel_origin"][scene_row]
        assert np.allclose((vo - so) / h, cr["voxel_first"][c], atol=1e-6)
        assert np.all(np.abs(vo[:2] + extent[:2] / 2 - p[:2]) <= h / 2 + 1e-9)
        v = vox[c].astype(np.int8)  # (z, y, x)
        assert set(np.unique(v)) <= {0, 1}
        assert np.all(v[:-1] >= v[1:]), c  # column fill: under an occupied voxel, occupied
        # BEV vs voxels: at each pixel centre, the top of the voxel column there.
        b = bev[c]
        assert np.all(b >= 0) and np.all(b <= float(cr.attrs["bev_top"]))
        px = size / npix
        centres = cr["bev_origin"][c][:, None] + px * (np.arange(npix) + 0.5)[None, :]
        ii = np.floor((centres[0] - vo[0]) / h).astype(int)  # x index per column j
        jj = np.floor((centres[1] - vo[1]) / h).astype(int)  # y index per row i
        inside = (ii >= 0) & (ii < v.shape[2])
        inside_y = (jj >= 0) & (jj < v.shape[1])
        col = v[:, jj.clip(0, v.shape[1] - 1)][:, :, ii.clip(0, v.shape[2] - 1)]  # (z, i, j)
        occupied = col.any(axis=0)
        top_k = v.shape[0] - 1 - np.argmax(col[::-1], axis=0)
        top = np.where(occupied, vo[2] + (top_k + 1) * h, 0.0)
        mask = inside_y[:, None] & inside[None, :] & (top < vo[2] + v.shape[0] * h - h)
        close = np.abs(b - top) <= 2 * h + 1e-6
        agree_total += int(close[mask].sum())
        pixels_total += int(mask.sum())
    frac = agree_total / max(pixels_total, 1)
    assert frac >= 0.9, f"BEV and voxel column tops agree at only {frac:.3f} of the pixels"

    counts = [int((fr["split"][:] == k).sum()) for k in range(3)]
    assert list(e.attrs["frames_per_split"]) == counts
    print(f"check_export: {n} frames ({counts} per split), {C} crops, {candidates} grasp frames "
          f"as predicted from the output; BEV agrees with the voxel column tops at {frac:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))

#!/usr/bin/python3
"""Convert per-sample SMPL-X grasps in NumPy .npz files (the way GOAL, SAGA and most grasp
generators save their outputs) into the predictions layout of `mogras evaluate`
(docs/evaluation.md, "Predictions file").

Input, either:
  - one .npz with arrays of leading dimension K and an int array `sequence_row` (K), or
  - a directory of per-sample files `<sequence_row>.npz` (any other name is an error),
each holding `transl` (3), `global_orient` (3), `body_pose` (63 or 21 x 3),
`right_hand_pose` and `left_hand_pose` (45 or 15 x 3, full axis-angle; PCA coefficients are
refused) and optionally `betas` (B). Arrays are read with allow_pickle=False: object arrays
(pickles) are refused, never loaded.

usage: npz_to_predictions.py DATASET.h5 INPUT.npz|DIR -o PRED.h5 --method NAME
       [--description TEXT] [--append]
"""
import argparse
import os
import sys

import h5py
import numpy as np

WIDTHS = {"transl": 3, "global_orient": 3, "body_pose": 63, "left_hand_pose": 45,
          "right_hand_pose": 45}


def fingerprint(dataset):
    """The dataset's fingerprint: hex FNV-1a 64 of the little-endian float64 bytes of
    /sequences/object_position then /sequences/object_yaw (dataset/predictions.hpp)."""
    with h5py.File(dataset, "r") as f:
        data = (np.ascontiguousarray(f["sequences/object_position"][()], "<f8").tobytes() +
                np.ascontiguousarray(f["sequences/object_yaw"][()], "<f8").tobytes())
    h = 0xcbf29ce484222325
    for byte in data:
        h = ((h ^ byte) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return "%016x" % h


def fail(msg):
    sys.exit("npz_to_predictions: " + msg)


def load(path):
    try:
        with np.load(path, allow_pickle=False) as z:
            return {k: z[k] for k in z.files}
    except ValueError as e:  # object arrays need pickle: refused
        fail(f"{path}: {e} (object arrays are not read)")
    except (OSError, EOFError) as e:
        fail(f"{path}: not a readable .npz file ({e})")


def column(arrays, name, k, path):
    if name not in arrays:
        fail(f"{path}: no array {name}")
    a = np.asarray(arrays[name], dtype=np.float64)
    width = WIDTHS[name]
    if a.size == k * width:
        return a.reshape(k, width)
    if name.endswith("hand_pose") and a.size in (k * 6, k * 12, k * 24):
        fail(f"{path}: {name} has {a.size // k} values per sample: PCA coefficients; convert "
             "them to 45 full axis-angle values with the model's hand components first")
    fail(f"{path}: {name} has shape {a.shape}, expected {k} x {width} values")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dataset")
    ap.add_argument("input")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--method", required=True)
    ap.add_argument("--description", default="")
    ap.add_argument("--append", action="store_true", help="add the method to an existing file")
    a = ap.parse_args()

    if os.path.isdir(a.input):
        names = sorted(os.listdir(a.input))
        rows, parts = [], []
        for n in names:
            stem, ext = os.path.splitext(n)
            if ext != ".npz" or not stem.isdigit():
                fail(f"{os.path.join(a.input, n)}: expected <sequence_row>.npz")
            rows.append(int(stem))
            parts.append(load(os.path.join(a.input, n)))
        if not parts:
            fail(f"{a.input}: no .npz file")
        cols = {name: np.stack([column(p, name, 1, a.input)[0] for p in parts])
                for name in WIDTHS}
        if any("betas" in p for p in parts):
            if not all("betas" in p for p in parts):
                fail(f"{a.input}: betas in some files only")
            cols["betas"] = np.stack([np.asarray(p["betas"], np.float64).reshape(-1)
                                      for p in parts])
        sequence_row = np.asarray(rows, np.int64)
    else:
        arrays = load(a.input)
        if "sequence_row" not in arrays:
            fail(f"{a.input}: no array sequence_row")
        sequence_row = np.asarray(arrays["sequence_row"]).astype(np.int64).reshape(-1)
        k = sequence_row.size
        cols = {name: column(arrays, name, k, a.input) for name in WIDTHS}
        if "betas" in arrays:
            cols["betas"] = np.asarray(arrays["betas"], np.float64).reshape(k, -1)

    with h5py.File(a.output, "a" if a.append else "w") as f:
        f.attrs["predictions_version"] = np.int64(1)
        f.attrs["dataset_fingerprint"] = fingerprint(a.dataset)
        g = f.require_group("methods").create_group(a.method)
        g.attrs["description"] = a.description
        g["sequence_row"] = sequence_row
        for name, values in cols.items():
            g[name] = values
    print(f"npz_to_predictions: {sequence_row.size} grasps of method {a.method} -> {a.output}")


if __name__ == "__main__":
    main()

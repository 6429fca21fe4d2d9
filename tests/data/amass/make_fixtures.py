#!/usr/bin/python3
"""AMASS-like clip fixtures for tests/unit/motion (run with /usr/bin/python3 from any folder).

Both AMASS layouts (docs/motion.md): SMPL+H `*_poses.npz` and SMPL-X `*_stageii.npz`, a few
frames each with values given by formulas the C++ tests recompute, plus broken files. The
`babel_*` clips are longer (a few seconds) for the BABEL tests (tests/data/babel/*.json).
"""
import os

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


def path(name):
    return os.path.join(HERE, name)


def smplh(n, rate, dtype=np.float64, gender="male", width=156):
    f = np.arange(n, dtype=np.float64)[:, None]
    c = np.arange(width, dtype=np.float64)[None, :]
    return {
        # poses[f, c] = 1e-3 (f * 156 + c) (values of the test formulas)
        "poses": (1e-3 * (f * 156 + c)).astype(dtype),
        "trans": (0.1 * f + 0.01 * np.arange(3)[None, :]).astype(dtype),
        "betas": (0.01 * np.arange(16)).astype(dtype),
        "dmpls": np.zeros((n, 8), dtype=dtype),
        "gender": np.array(gender),
        "mocap_framerate": np.array(rate),
    }


def smplx(n, rate, gender=b"female"):
    f = np.arange(n, dtype=np.float64)[:, None]
    root = 0.01 * f + 0.001 * np.arange(3)[None, :]
    body = 0.002 * f + 1e-4 * np.arange(63)[None, :]
    poses = np.zeros((n, 165))
    poses[:, :3] = root
    poses[:, 3:66] = body
    return {
        "gender": np.array(gender),  # bytes, as some AMASS files store it
        "surface_model_type": np.array("smplx"),
        "mocap_frame_rate": np.array(rate),
        "mocap_time_length": np.array(n / rate),
        "markers_latent": np.zeros((4, 3)),
        "latent_labels": np.array(["a", "b", "c", "d"]),
        "trans": (0.05 * f + np.array([[1.0, 2.0, 0.9]])).astype(np.float32),
        "poses": poses.astype(np.float32),
        "betas": (0.1 * np.arange(16)).astype(np.float32),
        "num_betas": np.array(16),
        "root_orient": root.astype(np.float32),
        "pose_body": body.astype(np.float32),
        "pose_hand": np.zeros((n, 90), dtype=np.float32),
        "pose_jaw": np.zeros((n, 3), dtype=np.float32),
        "pose_eye": np.zeros((n, 6), dtype=np.float32),
    }


def walk_smplx(seconds, rate):
    """A longer SMPL-X clip: pose_body[f, 0] = 0.01 f, trans x = f / rate (1 m/s)."""
    n = int(round(seconds * rate)) + 1
    f = np.arange(n, dtype=np.float64)
    body = np.zeros((n, 63), dtype=np.float32)
    body[:, 0] = 0.01 * f
    trans = np.zeros((n, 3), dtype=np.float32)
    trans[:, 0] = f / rate
    trans[:, 2] = 0.9
    root = np.zeros((n, 3), dtype=np.float32)
    root[:, 0] = np.pi / 2
    return {"root_orient": root, "pose_body": body, "trans": trans,
            "betas": np.zeros(16, dtype=np.float32), "mocap_frame_rate": np.array(rate),
            "gender": np.array("neutral")}


def walk_smplh(seconds, rate):
    """A longer SMPL+H clip: poses[f, 3] = 0.01 f (left hip), trans x = f / rate."""
    n = int(round(seconds * rate)) + 1
    f = np.arange(n, dtype=np.float64)
    poses = np.zeros((n, 156), dtype=np.float32)
    poses[:, 3] = 0.01 * f
    trans = np.zeros((n, 3), dtype=np.float32)
    trans[:, 0] = f / rate
    return {"poses": poses, "trans": trans, "betas": np.zeros(16, dtype=np.float32),
            "mocap_framerate": np.array(rate), "gender": np.array(b"male")}


def main():
    # Good clips.
    np.savez(path("tiny_smplh_poses.npz"), **smplh(13, 120.0))             # stride 4 -> 4 frames
    np.savez(path("tiny_smplh100_poses.npz"), **smplh(7, 100.0, gender=b"female"))  # stride 3
    np.savez_compressed(path("tiny_smplx_stageii.npz"), **smplx(9, 60.0))  # stride 2 -> 5 frames
    np.savez_compressed(path("babel_walk_stageii.npz"), **walk_smplx(5.0, 60.0))  # 151 @ 30
    np.savez_compressed(path("babel_long_poses.npz"), **walk_smplh(9.0, 30.0))  # 271 @ 30

    # Broken clips: one defect each.
    d = smplh(5, 120.0)
    del d["trans"]
    np.savez(path("broken_missing_trans_poses.npz"), **d)
    d = smplh(5, 120.0, width=60)
    np.savez(path("broken_shape_poses.npz"), **d)
    d = smplh(0, 120.0)
    np.savez(path("broken_empty_poses.npz"), **d)
    d = smplx(6, 60.0)
    d["pose_body"][3, 10] = np.nan
    np.savez(path("broken_nan_stageii.npz"), **d)
    d = smplh(5, 120.0)
    d["poses"] = (d["poses"] * 1000).astype(np.int32)
    np.savez(path("broken_dtype_poses.npz"), **d)
    d = smplh(5, 120.0)
    del d["mocap_framerate"]
    np.savez(path("broken_no_rate_poses.npz"), **d)
    d = smplx(5, 60.0)
    d["trans"] = d["trans"][:4]
    np.savez(path("broken_trans_rows_stageii.npz"), **d)
    with open(path("broken_not_a_zip_poses.npz"), "wb") as f:
        f.write(b"this is not a zip archive\n")

    # numpy must read back what the tests read.
    z = np.load(path("tiny_smplx_stageii.npz"))
    assert z["gender"].dtype.kind == "S" and z["pose_body"].shape == (9, 63)
    z = np.load(path("tiny_smplh_poses.npz"))
    assert z["gender"].dtype.kind == "U" and z["poses"].shape == (13, 156)


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""Benchmark peer of `mogras refine-floor` (issue 13): the simple windowed 3-DOF method in
plain numpy. Square windows of side W on a grid of stride <= S over the floor vertices'
bounding box; per window a Huber IRLS plane fit z = a x + b y + c of the floor vertices
(labels 2, 20) inside; windows with fewer than `min_vertices` take the mean of their fitted
4-neighbours (harmonic fill); every vertex gets z -= bilinear blend of the window planes.
Not part of the product; used by tests/bench/floor_table1.py."""
import numpy as np

FLOOR_LABELS = (2, 20)
PLY_TYPES = {"char": "i1", "uchar": "u1", "short": "<i2", "ushort": "<u2", "int": "<i4",
             "uint": "<u4", "float": "<f4", "double": "<f8"}


def read_ply_vertices(path):
    """Vertices (N x 3 float64) and labels of a binary little-endian PLY (vertex element first)."""
    with open(path, "rb") as f:
        assert f.readline().strip() == b"ply"
        props, count, element = [], 0, None
        while (line := f.readline().decode().split()) != ["end_header"]:
            if line[0] == "format":
                assert line[1] == "binary_little_endian", line
            elif line[0] == "element":
                element = line[1]
                count = int(line[2]) if element == "vertex" else count
            elif line[0] == "property" and element == "vertex":
                props.append((line[2], PLY_TYPES[line[1]]))
        v = np.frombuffer(f.read(np.dtype(props).itemsize * count), dtype=props, count=count)
    return np.stack([v["x"], v["y"], v["z"]], 1).astype(np.float64), v["label"].astype(np.int64)


def huber_plane(x, y, z, iterations=20, k=1.345, tol=1e-6):
    """Huber IRLS fit of z = a x + b y + c (3 x 3 weighted normal equations)."""
    A = np.stack([x, y, np.ones_like(x)], 1)
    w, p = np.ones_like(z), np.zeros(3)
    for _ in range(iterations):
        Aw = A * w[:, None]
        p, p_old = np.linalg.solve(Aw.T @ A + 1e-12 * np.eye(3), Aw.T @ z), p
        if np.abs(p - p_old).max() < tol:
            break
        r = z - A @ p
        sigma = max(1.4826 * np.median(np.abs(r - np.median(r))), 1e-4)
        w = np.minimum(1.0, k * sigma / np.maximum(np.abs(r), 1e-12))
    return p


def refine(xyz, labels, W=0.5, S=0.35, min_vertices=10):
    """Refined copy of xyz (z corrected) and the number of fitted / all windows."""
    fl = np.isin(labels, FLOOR_LABELS)
    f = xyz[fl]
    lo, hi = f[:, :2].min(0), f[:, :2].max(0)
    n = np.maximum(np.ceil((hi - lo) / S).astype(int), 1)
    d = (hi - lo) / n
    order = np.argsort(f[:, 0])
    fx, fy, fz = f[order, 0], f[order, 1], f[order, 2]
    P = np.full((n[0], n[1], 3), np.nan)  # plane (a, b, c) in world x, y
    for i in range(n[0]):
        cx = lo[0] + (i + 0.5) * d[0]
        s0, s1 = np.searchsorted(fx, cx - W / 2, "left"), np.searchsorted(fx, cx + W / 2, "right")
        wx, wy, wz = fx[s0:s1], fy[s0:s1], fz[s0:s1]
        for j in range(n[1]):
            cy = lo[1] + (j + 0.5) * d[1]
            m = np.abs(wy - cy) <= W / 2
            if m.sum() >= min_vertices:
                a, b, c = huber_plane(wx[m] - cx, wy[m] - cy, wz[m])
                P[i, j] = (a, b, c - a * cx - b * cy)
    fitted = ~np.isnan(P[..., 0])
    if not fitted.any():
        return xyz.copy(), 0, int(n[0] * n[1])
    Q = np.where(fitted[..., None], P, np.nanmean(P.reshape(-1, 3), 0))
    cnt = np.pad(np.ones(n), 1)
    cnt = cnt[:-2, 1:-1] + cnt[2:, 1:-1] + cnt[1:-1, :-2] + cnt[1:-1, 2:]
    for _ in range(300):  # Jacobi harmonic fill: unfitted window = mean of its 4-neighbours
        R = np.pad(Q, ((1, 1), (1, 1), (0, 0)))
        Q = np.where(fitted[..., None], Q, (R[:-2, 1:-1] + R[2:, 1:-1] + R[1:-1, :-2] +
                                            R[1:-1, 2:]) / cnt[..., None])
    t = [np.clip((xyz[:, k] - lo[k]) / d[k] - 0.5, 0, n[k] - 1) for k in (0, 1)]
    i0 = [np.minimum(np.floor(tk).astype(int), n[k] - 2 if n[k] > 1 else 0)
          for k, tk in enumerate(t)]
    u = [t[k] - i0[k] for k in (0, 1)]
    i1 = [np.minimum(i0[k] + 1, n[k] - 1) for k in (0, 1)]
    blend = ((1 - u[0]) * (1 - u[1]))[:, None] * Q[i0[0], i0[1]] + \
        (u[0] * (1 - u[1]))[:, None] * Q[i1[0], i0[1]] + \
        ((1 - u[0]) * u[1])[:, None] * Q[i0[0], i1[1]] + (u[0] * u[1])[:, None] * Q[i1[0], i1[1]]
    out = xyz.copy()
    out[:, 2] -= blend[:, 0] * xyz[:, 0] + blend[:, 1] * xyz[:, 1] + blend[:, 2]
    return out, int(fitted.sum()), int(n[0] * n[1])

#!/usr/bin/python3
"""Writes a tiny model in the SMPL-X .npz key layout and numpy's own evaluation of the SMPL-X
forward model on it (the expected answers of tests/unit/body/test_smplx_io.cpp).

    /usr/bin/python3 tests/data/smplx/make_fixture.py

tiny_smplx.npz: 55 joints (SMPL-X's kintree), 32 vertices, 12 shape + 4 expression
coefficients, dense J_regressor, posedirs, hand PCA, kintree root stored as uint32 -1
(as SMPL-X files do), float32 shapedirs/posedirs, and a pickled object array `extra` that the reader must not touch.
tiny_smplx_expected.npz: for 3 poses, the posed vertices and joints.
"""
import numpy as np

rng = np.random.default_rng(20261212)
V, J, B, E = 32, 55, 10, 10  # 10 shape + 10 expression, as SMPL-X v1.0
parents = np.array([-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19,
                    15, 15, 15] + [20, 25, 26, 20, 28, 29, 20, 31, 32, 20, 34, 35, 20, 37, 38]
                   + [21, 40, 41, 21, 43, 44, 21, 46, 47, 21, 49, 50, 21, 52, 53])
assert len(parents) == J

v_template = rng.normal(size=(V, 3)) * 0.3
f = rng.integers(0, V, size=(20, 3)).astype(np.int32)
J_regressor = rng.random((J, V))
J_regressor[J_regressor < 0.8] = 0.0
J_regressor[:, 0] += 1e-3  # every row non-empty
J_regressor /= J_regressor.sum(axis=1, keepdims=True)
weights = rng.random((V, J)) ** 6
weights /= weights.sum(axis=1, keepdims=True)
kintree = np.stack([parents.astype(np.int64), np.arange(J)]).astype(np.uint32)
# float32 like the released SMPL-X files; the expected answers use these float32 values.
shapedirs = (rng.normal(size=(V, 3, B + E)) * 0.01).astype(np.float32)
posedirs = (rng.normal(size=(V, 3, 9 * (J - 1))) * 0.001).astype(np.float32)
hands_componentsl = np.linalg.qr(rng.normal(size=(45, 45)))[0]
hands_componentsr = np.linalg.qr(rng.normal(size=(45, 45)))[0]
hands_meanl = rng.normal(size=45) * 0.1
hands_meanr = rng.normal(size=45) * 0.1
extra = np.array([{"not": "numeric"}], dtype=object)

np.savez("tiny_smplx.npz", v_template=v_template, f=f, J_regressor=J_regressor,
         weights=weights, kintree_table=kintree, shapedirs=shapedirs, posedirs=posedirs,
         hands_componentsl=hands_componentsl, hands_componentsr=hands_componentsr,
         hands_meanl=hands_meanl, hands_meanr=hands_meanr, extra=extra)


def rodrigues(r):
    a = np.linalg.norm(r)
    if a < 1e-12:
        return np.eye(3)
    k = r / a
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K


def lbs(transl, full_pose, betas, expression):
    coeffs = np.zeros(B + E)
    coeffs[:len(betas)] = betas
    coeffs[B:B + len(expression)] = expression
    v_shaped = v_template + np.einsum("vcb,b->vc", shapedirs.astype(np.float64), coeffs)
    Jr = J_regressor @ v_shaped
    R = np.stack([rodrigues(full_pose[k]) for k in range(J)])
    feature = (R[1:] - np.eye(3)).reshape(-1)
    v_posed = v_shaped + np.einsum("vcp,p->vc", posedirs.astype(np.float64), feature)
    G = np.zeros((J, 4, 4))
    for k in range(J):
        T = np.eye(4)
        T[:3, :3] = R[k]
        T[:3, 3] = Jr[k] - (Jr[parents[k]] if parents[k] >= 0 else 0)
        G[k] = T if parents[k] < 0 else G[parents[k]] @ T
    A = G.copy()
    for k in range(J):
        A[k, :3, 3] -= G[k, :3, :3] @ Jr[k]
    Tv = np.einsum("vk,kij->vij", weights, A)
    verts = np.einsum("vij,vj->vi", Tv[:, :3, :3], v_posed) + Tv[:, :3, 3] + transl
    joints = G[:, :3, 3] + transl
    return verts, joints


poses, transls, betas_all, expr_all, verts_all, joints_all = [], [], [], [], [], []
for i in range(3):
    fp = rng.normal(size=(J, 3)) * (0.0 if i == 0 else 0.4)
    if i == 2:  # right hand from 6 PCA coefficients, flat_hand_mean = False
        c = rng.normal(size=6)
        fp[40:55] = (c @ hands_componentsr[:6] + hands_meanr).reshape(15, 3)
    t = rng.normal(size=3)
    b = rng.normal(size=B) * (0 if i == 0 else 1)
    e = rng.normal(size=E) * (0 if i == 0 else 1)
    v, j = lbs(t, fp, b, e)
    poses.append(fp)
    transls.append(t)
    betas_all.append(b)
    expr_all.append(e)
    verts_all.append(v)
    joints_all.append(j)
    if i == 2:
        pca_coeffs = c

np.savez("tiny_smplx_expected.npz", full_pose=np.array(poses), transl=np.array(transls),
         betas=np.array(betas_all), expression=np.array(expr_all),
         vertices=np.array(verts_all), joints=np.array(joints_all), right_hand_pca=pca_coeffs)
print("wrote tiny_smplx.npz and tiny_smplx_expected.npz")

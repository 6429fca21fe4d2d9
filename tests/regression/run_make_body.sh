#!/usr/bin/env bash
# End-to-end of `mogras make-body`: the built-in body as an SMPL-X .npz, reproducible to the
# byte, readable by numpy with SMPL-X's keys and shapes, plus its rest mesh.
# usage: run_make_body.sh MOGRAS WORK_DIR
set -euo pipefail
trap 'echo "$(basename "$0"): failed at line $LINENO: $BASH_COMMAND" >&2' ERR
mogras=$1 work=$2
rm -rf "$work" && mkdir -p "$work" && cd "$work"
"$mogras" -q make-body a.npz --mesh rest.ply
"$mogras" -q make-body b.npz
cmp a.npz b.npz || { echo "FAIL: make-body is not reproducible"; exit 1; }
"$mogras" -q make-body tall.npz --stature 1.9
/usr/bin/python3 - <<'PY'
import numpy as np, sys
d, t = np.load("a.npz"), np.load("tall.npz")
V = d["v_template"].shape[0]
bad = []
want = {"v_template": (V, 3), "J_regressor": (55, V), "weights": (V, 55), "kintree_table": (2, 55)}
for k, s in want.items():
    if d[k].shape != s:
        bad.append(f"{k} shape {d[k].shape} != {s}")
if not 8000 <= V <= 12000:
    bad.append(f"{V} vertices")
if not np.allclose(d["weights"].sum(axis=1), 1.0):
    bad.append("weights do not sum to 1")
if d["f"].max() >= V or d["f"].min() < 0:
    bad.append("face index out of range")
if d["kintree_table"][0, 0] != -1 or d["kintree_table"][0, 21] != 19:
    bad.append("kintree parents")
# Height of the rest body (Y up): the default is 1.70 m, --stature 1.9 gives 1.90 m.
for f, h in [(d, 1.70), (t, 1.90)]:
    y = f["v_template"][:, 1]
    if abs((y.max() - y.min()) - h) > 0.01:
        bad.append(f"height {y.max() - y.min():.3f} != {h}")
print("make-body:", bad or "ok")
sys.exit(1 if bad else 0)
PY
head -c 3 rest.ply | grep -q ply || { echo "FAIL: no rest mesh"; exit 1; }
echo "run_make_body: all checks passed"

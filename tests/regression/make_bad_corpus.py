#!/usr/bin/env python3
"""Generates the large or special cases of the hostile-input corpus (docs/robustness.md) into
OUTDIR: files too big to check in (deep BVH, a million-vertex polygon, zip bombs), FIFOs,
symlinks to /dev/zero, and binary archives whose headers lie. Standard library only.
Usage: make_bad_corpus.py OUTDIR SOURCE_DIR"""
import array
import io
import math
import os
import struct
import sys
import zipfile
import zlib

out, src = sys.argv[1], sys.argv[2]
os.makedirs(out, exist_ok=True)


def path(name):
    return os.path.join(out, name)


def fifo(name):
    p = path(name)
    if os.path.lexists(p):
        os.remove(p)
    os.mkfifo(p)


def devzero(name):
    p = path(name)
    if os.path.lexists(p):
        os.remove(p)
    os.symlink("/dev/zero", p)


# --- BVH: 20,000 nested joints (the recursive parser overflowed the stack) -------------------
n = 20000
with open(path("deep_nesting.bvh"), "w") as f:
    f.write("HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n")
    for i in range(n):
        f.write("JOINT j%d\n{\nOFFSET 0 1 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n" % i)
    f.write("End Site\n{\nOFFSET 0 1 0\n}\n")
    f.write("}\n" * (n + 1))
    f.write("MOTION\nFrames: 1\nFrame Time: 0.033\n" + " ".join(["0"] * (3 * (n + 1))) + "\n")
fifo("fifo.bvh")
devzero("devzero.bvh")
os.makedirs(path("directory.bvh"), exist_ok=True)
with open(path("garbage.bvh"), "wb") as f:
    f.write(bytes((i * 131 + 7) % 256 for i in range(4096)))

# --- OBJ: one polygon of 1,000,000 vertices (not flat: a crown), and special files -----------
m = 1000000
with open(path("polygon_1m.obj"), "w") as f:
    for j in range(m):
        a = 2 * math.pi * j / m
        f.write("v %.7f %.7f %.4f\n" % (0.05 * math.cos(a), 0.05 * math.sin(a), 0.01 * (j % 2)))
    f.write("f " + " ".join(str(i + 1) for i in range(m)) + "\n")
fifo("fifo.obj")
devzero("devzero.ply")
# PLY headers of 100,000 properties and of 100,000 elements (the duplicate-name checks were
# quadratic: minutes each), and an ASCII element of 20,000 columns whose rows are missing (it
# reserved two bytes' worth of rows per column: 80 GB).
xyz = "property float x\nproperty float y\nproperty float z\n"
with open(path("properties_100k.ply"), "w") as f:
    f.write("ply\nformat binary_little_endian 1.0\nelement vertex 0\n" + xyz)
    f.write("".join("property float p%d\n" % i for i in range(100000)) + "end_header\n")
with open(path("elements_100k.ply"), "w") as f:
    f.write("ply\nformat binary_little_endian 1.0\nelement vertex 0\n" + xyz)
    f.write("".join("element e%d 0\n" % i for i in range(100000)) + "end_header\n")
with open(path("columns_20k.ply"), "w") as f:
    f.write("ply\nformat ascii 1.0\nelement vertex 1000000\n" + xyz)
    f.write("".join("property float p%d\n" % i for i in range(20000)) + "end_header\n")
    f.write(("1 " * 20003 + "\n") * 13)


# --- npz: headers that lie -----------------------------------------------------------------
def npy_bytes(shape, dtype="<f8", payload=b""):
    header = "{'descr': '%s', 'fortran_order': False, 'shape': (%s), }" % (
        dtype, "".join("%d, " % s for s in shape))
    header += " " * ((64 - (10 + len(header) + 1) % 64) % 64) + "\n"
    return b"\x93NUMPY\x01\x00" + struct.pack("<H", len(header)) + header.encode() + payload


def raw_deflate(data_iter):
    c = zlib.compressobj(9, zlib.DEFLATED, -15)
    parts = [c.compress(d) for d in data_iter]
    parts.append(c.flush())
    return b"".join(parts)


def zip_with(name, member, stored_data, method, crc, csize, usize):
    """A one-member zip whose directory states the given sizes (which may lie)."""
    fn = member.encode()
    local = struct.pack("<IHHHHHIIIHH", 0x04034B50, 20, 0, method, 0, 0, crc, csize, usize,
                        len(fn), 0) + fn
    cd = struct.pack("<IHHHHHHIIIHHHHHII", 0x02014B50, 20, 20, 0, method, 0, 0, crc, csize,
                     usize, len(fn), 0, 0, 0, 0, 0, 0) + fn
    body = local + stored_data
    end = struct.pack("<IHHHHIIH", 0x06054B50, 0, 0, 1, 1, len(cd), len(body), 0)
    with open(path(name), "wb") as f:
        f.write(body + cd + end)


# A directory that claims 4 GB for a 4 MB deflated member (allocated and zero-filled before).
chunk = b"\0" * (1 << 20)

filler = os.urandom(4 << 20)  # incompressible: 4 MB of "deflated" data
zip_with("claims_4gb.npz", "v_template.npy", filler, 8, 0, len(filler), (4 << 30) - 1)
# A zip bomb whose directory lies: 1 MB stated, 200 MB of zeros inside (stopped at 1 MB).
bomb = raw_deflate([npy_bytes((200 << 17,))] + [chunk] * 200)
zip_with("bomb_lying.npz", "poses.npy", bomb, 8, 0, len(bomb), 1 << 20)
# An honest bomb: 1.5 GB of zeros in ~1.5 MB (over the 1 GiB cap of one array).
big = 3 << 29
bomb2 = raw_deflate([npy_bytes((big // 8,))] + [b"\0" * (16 << 20)] * (big // (16 << 20)))
zip_with("bomb_honest.npz", "poses.npy", bomb2, 8, 0, len(bomb2), big + 128)
fifo("fifo.npz")

# A directory of 100,000 entries (zip64 end record), all naming one member's data: the
# duplicate-name check searched every earlier entry (a minute for this 6 MB file).
n = 100000
head = b"{'descr': '<f8', 'fortran_order': False, 'shape': (), }".ljust(117) + b"\n"
member = b"\x93NUMPY\x01\x00" + struct.pack("<H", len(head)) + head + struct.pack("<d", 1.0)
crc = zlib.crc32(member)
local = struct.pack("<IHHHHHIIIHH", 0x04034B50, 20, 0, 0, 0, 0, crc, len(member), len(member), 5,
                    0) + b"a.npy" + member
cd = b"".join(
    struct.pack("<IHHHHHHIIIHHHHHII", 0x02014B50, 20, 20, 0, 0, 0, 0, crc, len(member),
                len(member), 12, 0, 0, 0, 0, 0, 0) + b"k%07d.npy" % i for i in range(n))
with open(path("members_100k.npz"), "wb") as f:
    f.write(local + cd)
    f.write(struct.pack("<IQHHIIQQQQ", 0x06064B50, 44, 45, 45, 0, 0, n, n, len(cd), len(local)))
    f.write(struct.pack("<IIQI", 0x07064B50, 0, len(local) + len(cd), 1))
    f.write(struct.pack("<IHHHHIIH", 0x06054B50, 0, 0, 0xFFFF, 0xFFFF, len(cd), len(local), 0))

# An AMASS clip whose npy header claims 10^8 frames of 165 poses in a small member.
buf = io.BytesIO()
with zipfile.ZipFile(buf, "w") as z:
    z.writestr("poses.npy", npy_bytes((100000000, 165), payload=b"\0" * 8000))
    z.writestr("trans.npy", npy_bytes((100000000, 3), payload=b"\0" * 800))
    z.writestr("mocap_framerate.npy", npy_bytes((), payload=struct.pack("<d", 120.0)))
with open(path("amass_shape_huge.npz"), "wb") as f:
    f.write(buf.getvalue())

# A body model in millimetres: the tiny SMPL-X fixture with v_template x 1000.
with zipfile.ZipFile(os.path.join(src, "tests/data/smplx/tiny_smplx.npz")) as zin:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zout:
        for info in zin.infolist():
            data = zin.read(info.filename)
            if info.filename == "v_template.npy":
                hlen = struct.unpack("<H", data[8:10])[0]
                head, body = data[:10 + hlen], data[10 + hlen:]
                assert b"'<f8'" in head, head
                a = array.array("d")
                a.frombytes(body)
                data = head + array.array("d", (1000.0 * x for x in a)).tobytes()
            zout.writestr(info.filename, data)
with open(path("body_millimetres.npz"), "wb") as f:
    f.write(buf.getvalue())

# An npy header of 200,000 unit extents in Fortran order: the conversion to C order cost
# elements x dimensions (this 2 MB archive ran for hours). Refused by the header's size (NumPy
# reads 10000 bytes at most; a shorter header of more than 64 dimensions is refused too).
n, dims = 1400000, ", ".join(["1"] * 200000)
h = "{'descr': '|u1', 'fortran_order': True, 'shape': (%d, %s), }" % (n, dims)
h += " " * (63 - (12 + len(h)) % 64) + "\n"
with zipfile.ZipFile(path("fortran_dims.npz"), "w") as z:
    z.writestr("a.npy", b"\x93NUMPY\x02\x00" + struct.pack("<I", len(h)) + h.encode() + b"\1" * n)

# --- BABEL and scene lists --------------------------------------------------------------
# An act_cat entry nested 1,000,000 deep: describing it with json::dump overflowed the stack.
d = 1000000
with open(path("deep_nesting_babel.json"), "w") as f:
    f.write('{"a": {"feat_p": "x.npz", "dur": 3, "frame_ann": {"labels": [{"act_cat": [')
    f.write("[" * d + "]" * d + "]}]}}}\n")
devzero("devzero_babel.json")
fifo("fifo_scene_list.txt")
devzero("devzero_scene_list.txt")

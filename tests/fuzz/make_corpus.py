#!/usr/bin/python3
"""Writes the seed corpora of the fuzz targets, tests/fuzz/corpus/<format>/.

Run from anywhere with a Python that has numpy (/usr/bin/python3, Debian's python3-numpy):
    /usr/bin/python3 tests/fuzz/make_corpus.py
Seeds are small valid files of each format (written here, or copied from tests/data/), a few
broken ones from tests/data/bad/, and the regression inputs found by fuzzing (kept in the
corpus folders by hand, see docs/robustness.md, "Fuzzing"; this script never deletes a file).
The real files of ../shared/data/real/ are not copied (its SOURCES.md: reference, do not copy).
"""
import io
import os
import shutil
import struct
import zipfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
DATA = os.path.join(ROOT, "tests", "data")


def out(fmt, name, content):
    d = os.path.join(HERE, "corpus", fmt)
    os.makedirs(d, exist_ok=True)
    mode = "wb" if isinstance(content, bytes) else "w"
    with open(os.path.join(d, name), mode, newline="" if mode == "w" else None) as f:
        f.write(content)


def copy(fmt, rel, name=None):
    src = os.path.join(DATA, rel)
    assert os.path.getsize(src) < 50_000, src
    d = os.path.join(HERE, "corpus", fmt)
    os.makedirs(d, exist_ok=True)
    shutil.copyfile(src, os.path.join(d, name or os.path.basename(rel)))


# ---- PLY -----------------------------------------------------------------------------------


def ply_header(fmt, elements, comments=()):
    h = ["ply", "format %s 1.0" % fmt]
    h += ["comment " + c for c in comments]
    for name, count, props in elements:
        h.append("element %s %d" % (name, count))
        h += ["property " + p for p in props]
    h.append("end_header")
    return ("\n".join(h) + "\n").encode()


def ply_seeds():
    out("ply", "ascii_colors_normals.ply",
        "ply\r\nformat ascii 1.0\r\ncomment a quad and a triangle\r\nobj_info made by hand\r\n"
        "element vertex 5\r\nproperty float x\r\nproperty float y\r\nproperty float z\r\n"
        "property uchar red\r\nproperty uchar green\r\nproperty uchar blue\r\n"
        "property uchar alpha\r\nproperty float nx\r\nproperty float ny\r\nproperty float nz\r\n"
        "element face 2\r\nproperty list uchar int vertex_indices\r\nend_header\r\n"
        "0 0 0 255 0 0 255 0 0 1\r\n1 0 0 0 255 0 255 0 0 1\r\n1 1 0 0 0 255 128 0 0 1\r\n"
        "0 1 0 10 20 30 40 0 0 1\r\n0.5 0.5 1e-3 1 2 3 4 0 0 1\r\n\r\n"
        "4 0 1 2 3\r\n3 0 1 4\r\n")
    # ScanNet-like: float xyz, ushort label, faces as list uchar int.
    v = [(0, 0, 0, 2), (1, 0, 0, 2), (1, 1, 0.5, 5), (0, 1, 0.5, 7)]
    body = b"".join(struct.pack("<fffH", *p) for p in v)
    body += b"".join(struct.pack("<Biii", 3, *f) for f in [(0, 1, 2), (0, 2, 3)])
    out("ply", "binary_le_label.ply",
        ply_header("binary_little_endian",
                   [("vertex", 4, ["float x", "float y", "float z", "ushort label"]),
                    ("face", 2, ["list uchar int vertex_indices"])]) + body)
    # Big-endian doubles, float colours, faces with an extra property (the general face path),
    # and an element after the faces.
    v = [(0, 0, 0, 1.0, 0.0, 0.5), (2, 0, 0, 0.0, 1.0, 0.5), (0, 2, 0, 0.25, 0.75, 1.0)]
    body = b"".join(struct.pack(">dddfff", *p) for p in v)
    body += struct.pack(">BIIIB", 3, 0, 1, 2, 7)
    body += struct.pack(">ii", 0, 1)
    out("ply", "binary_be_double.ply",
        ply_header("binary_big_endian",
                   [("vertex", 3, ["double x", "double y", "double z", "float red",
                                   "float green", "float blue"]),
                    ("face", 1, ["list uint8 uint32 vertex_index", "uchar flags"]),
                    ("edge", 1, ["int vertex1", "int vertex2"])],
                   comments=["big-endian"]) + body)
    # A list property in the vertex element and the face element first (the general path).
    body = struct.pack("<Bhhh", 3, 0, 1, 2)
    for p in [(0, 0, 0), (1, 0, 0), (0, 1, 0)]:
        body += struct.pack("<fff", *p) + struct.pack("<B", 1) + struct.pack("<f", 0.5)
    out("ply", "binary_face_first_vertex_list.ply",
        ply_header("binary_little_endian",
                   [("face", 1, ["list char short vertex_indices"]),
                    ("vertex", 3, ["float32 x", "float32 y", "float32 z",
                                   "list uint8 float32 weights"])]) + body)
    out("ply", "ascii_int_types.ply",
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty char x\nproperty short y\n"
        "property int z\nproperty ushort label\nelement face 1\n"
        "property list ushort uint vertex_indices\nelement empty 0\nend_header\n"
        "-1 2 +3 0\n4 -5 6.0 40\n7 8 -9 65535\n3 0 1 2\n")
    copy("ply", "bad/face_count_huge.ply")
    copy("ply", "bad/vertex_count_huge.ply")


# ---- OBJ -----------------------------------------------------------------------------------


def obj_seeds():
    out("obj", "cube_vt_vn.obj",
        "# a unit cube with texture coordinates and normals\nmtllib cube.mtl\no cube\n"
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
        "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1 0\nvn 0 0 -1\nvn 0 0 1\nvn 0 -1 0\ng sides\ns 1\n"
        "usemtl red\nf 1/1/1 4/4/1 3/3/1 2/2/1\nf 5/1/2 6/2/2 7/3/2 8/4/2\n"
        "f 1//3 2//3 6//3 5//3\nf 2/2 3/3 7/3\nf -1 -2 -3\nl 1 2\np 3\n")
    out("obj", "colors_crlf_continuation.obj",
        "v 0 0 0 1 0 0\r\nv 1 0 0 0 1 0\r\nv 1 1 0 \\\r\n  0 0 1\r\nv 0 1 0 0.5 0.5 0.5\r\n"
        "f 1 2 3 4 # a quad\r\nf -4 -3 -1\r\n")
    out("obj", "colors_255_w.obj",
        "v 0 0 0 1.0 255 0 0\nv 2 0 0 1.0 0 255 0\nv 0 2 0 1.0 0 0 255\n"
        "v +1e-3 -0.5e1 .25\nvn 0 0 1\nf 1 2 3\nf 1 3 4\n")
    for name in ["flat_sheet.obj", "index_out_of_range.obj", "nan_vertex.obj",
                 "single_triangle.obj", "two_sided_triangle.obj"]:
        copy("obj", "bad/" + name)


# ---- BVH -----------------------------------------------------------------------------------


def bvh_seeds():
    out("bvh", "two_legs.bvh",
        "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n"
        "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
        "\tJOINT LeftUpLeg\n\t{\n\t\tOFFSET 1 -1 0\n\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
        "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 -4 0\n\t\t}\n\t}\n"
        "\tJOINT RightUpLeg\n\t{\n\t\tOFFSET -1 -1 0\n\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
        "\t\tJOINT RightLeg\n\t\t{\n\t\t\tOFFSET 0 -4 0\n\t\t\tCHANNELS 1 Xrotation\n"
        "\t\t\tEnd Site\n\t\t\t{\n\t\t\t\tOFFSET 0 -4 0.5\n\t\t\t}\n\t\t}\n\t}\n}\n"
        "MOTION\nFrames: 3\nFrame Time: 0.0083333\n"
        "0 90 0 0 0 0 0 0 0 0 0 0 0\n"
        "0.5 90.1 1 1.5 -2 3 10 0 0 -10 0 0 5\n"
        "1 90.2 2 3 -4 6 20 0 0 -20 0 0 10\n")
    out("bvh", "brace_on_line_bom_crlf.bvh",
        "\xef\xbb\xbfhierarchy\r\nroot Root Joint {\r\n  offset 0 0 0\r\n"
        "  channels 3 xposition yposition zposition\r\n  joint Child {\r\n    offset 0 1 0\r\n"
        "    channels 3 yrotation zrotation xrotation\r\n  }\r\n}\r\n"
        "ROOT Second\r\n{\r\n  OFFSET 5 0 0\r\n  CHANNELS 0\r\n}\r\n"
        "motion\r\nFrames:2\r\nFrame Time:.5\r\n1 2 3 4 5 6\r\n\r\n-1 -2 -3 1e-320 +5 6e2\r\n")
    out("bvh", "no_channels.bvh",
        "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 0\nEnd Site\n{\nOFFSET 0 1 0\n}\n}\n"
        "MOTION\nFrames: 0\nFrame Time: 1\n")
    copy("bvh", "bad/truncated.bvh")
    copy("bvh", "bad/frames_huge.bvh")
    copy("bvh", "bad/no_channels_frames_huge.bvh", "regression_no_channels_frames_huge.bvh")
    out("bvh", "regression_name_ends_with_brace.bvh",
        "HIERARCHY\nROOT A{{\nOFFSET 0 0 0\nCHANNELS 0\n}\nMOTION\nFrames: 3\nFrame Time: 1\n")


# ---- npy / npz -----------------------------------------------------------------------------


def npy_bytes(a, version=None):
    f = io.BytesIO()
    if version is None:
        np.save(f, a)
    else:
        np.lib.format.write_array(f, a, version=version)
    return f.getvalue()


def npy_header(text):
    """A version 1.0 .npy header of `text`, padded as NumPy pads it."""
    text += " " * (63 - (10 + len(text)) % 64) + "\n"
    return b"\x93NUMPY\x01\x00" + struct.pack("<H", len(text)) + text.encode()


def npz_seeds():
    for name in ["v1.npy", "v2.npy", "v3.npy", "fortran_be.npy", "zip64.npz", "not_npy.npz",
                 "object.npz", "bzip2.npz", "streamed.npz", "dtypes_deflated.npz",
                 "truncated.npz", "amass_tiny_poses.npz"]:
        copy("npz", "npz/" + name)
    copy("npz", "bad/not_a_zip.npz")
    out("npz", "strings_u.npy", npy_bytes(np.array(["a", "bcd", "\u00e9\u20ac"])))
    out("npz", "bytes_s.npy", npy_bytes(np.array([b"xy", b"z"])))
    out("npz", "bool.npy", npy_bytes(np.array([True, False, True])))
    out("npz", "u64_be.npy", npy_bytes(np.arange(3).astype(">u8")))
    out("npz", "fortran_3d_i16.npy",
        npy_bytes(np.asfortranarray(np.arange(24, dtype=np.int16).reshape(2, 3, 4))))
    out("npz", "empty_0x3.npy", npy_bytes(np.zeros((0, 3), dtype=np.float32)))
    out("npz", "scalar_v2.npy", npy_bytes(np.array(2.5), version=(2, 0)))
    # Regressions (docs/robustness.md, "Fuzzing"): 65 unit extents in Fortran order; a zero
    # extent next to a huge one (as_matrix looped over 2^62 empty rows).
    out("npz", "regression_65_dims.npy",
        npy_header("{'descr': '<f8', 'fortran_order': True, 'shape': (3%s), }" % (", 1" * 64))
        + struct.pack("<3d", 1, 2, 3))
    out("npz", "regression_zero_by_huge.npy",
        npy_header("{'descr': '<f8', 'fortran_order': False, 'shape': (4611686018427387904, 0), }"))
    # A small archive of mixed members, stored and deflated.
    buf = io.BytesIO()
    members = [("betas.npy", np.arange(4, dtype=np.float64) * 0.5, zipfile.ZIP_STORED),
               ("gender.npy", np.array("neutral"), zipfile.ZIP_DEFLATED),
               ("faces.npy", np.array([[0, 1, 2], [0, 2, 3]], dtype=np.uint32),
                zipfile.ZIP_DEFLATED)]
    with zipfile.ZipFile(buf, "w") as z:
        for name, a, method in members:  # fixed timestamps: the same bytes on every run
            z.writestr(zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0)), npy_bytes(a),
                       compress_type=method)
    out("npz", "mixed.npz", buf.getvalue())


# ---- JSON ----------------------------------------------------------------------------------

SEGS = '{"sceneId": "scene0000_00", "segIndices": [0, 0, 1, 1]}\n'
AGGREGATION = ('{"sceneId": "scene0000_00", "segGroups": [\n'
               ' {"id": 0, "objectId": 0, "segments": [1], "label": "chair"},\n'
               ' {"id": 1, "objectId": 1, "segments": [0, 1], "label": "floor"},\n'
               ' {"id": 2, "objectId": 2, "segments": [9], "label": "lamp"}]}\n')
FLOOR = ('{"format": "mogras.floor_warp", "version": 1, "offset": 0.01, "slope_x": 0.002,\n'
         ' "slope_y": -0.001, "noise_sigma": 0.003,\n'
         ' "waves": [{"amplitude": 0.01, "kx": 1.5, "ky": 0.5, "phase": 0.25}],\n'
         ' "steps": [{"nx": 1, "ny": 0, "d": 0.5, "height": 0.02, "width": 0.1}]}\n')
AXIS = "axisAlignment = 0 -1 0 1 1 0 0 2 0 0 1 0.5 0 0 0 1\ncolorHeight = 968\n"


def json_seeds():
    for name in ["babel_extra.json", "babel_main.json", "babel_truncated.json"]:
        copy("json", "babel/" + name)
    copy("json", "bad/babel_malformed.json")
    out("json", "segs.json", SEGS)
    out("json", "aggregation.json", AGGREGATION)
    out("json", "floor_truth.json", FLOOR)
    out("json", "scene_segs_agg_floor_axis", SEGS + "\0" + AGGREGATION + "\0" + FLOOR + "\0" + AXIS)
    out("json", "scene_segs_agg", SEGS + "\0" + AGGREGATION)
    # Regressions (docs/robustness.md, "Fuzzing").
    copy("json", "bad/babel_label_1e300.json", "regression_babel_label_1e300.json")
    copy("json", "bad/babel_number_overflow.json", "regression_babel_number_overflow.json")
    out("json", "regression_scene_alignment_overflow",
        SEGS + "\0" + AGGREGATION + "\0\0" + "axisAlignment = 1 0 0 1e39 0 1 0 0 0 0 1 0 0 0 0 1\n")
    out("json", "regression_babel_sid_list.json",
        '{"a": {"feat_p": "x.npz", "babel_sid": [[[1]]], "dur": 2,'
        ' "seq_ann": {"labels": [{"act_cat": ["walk"]}]}}}\n')


# ---- TOML ----------------------------------------------------------------------------------


def toml_seeds():
    for name in ["demo.toml", "procedural.toml", "scannet.toml", "bench.toml"]:
        src = os.path.join(ROOT, "input", name)
        shutil.copyfile(src, os.path.join(HERE, "corpus", "toml", name))
    copy("toml", "bad/control_char.toml")
    copy("toml", "bad/subnormal.toml")
    out("toml", "overrides",
        '[run]\nseed = 3\noutput = "a \\"b\\".h5"\n[clips]\nbabel = ["x.json"]\n'
        'amass_root = "/data"\n\0scenes.count=4\nrun.output=out.h5\nobjects.builtin=["can","box"]\n'
        "procedural.noise_sigma=1e-3\nrun.shard=0/4\n")
    # Regression: an override that is not UTF-8 (docs/robustness.md, "Fuzzing").
    out("toml", "regression_override_not_utf8", b"[run]\nseed = 3\n\0run.output=out\xec\x74.h5\n")


if __name__ == "__main__":
    os.makedirs(os.path.join(HERE, "corpus", "toml"), exist_ok=True)
    ply_seeds()
    obj_seeds()
    bvh_seeds()
    npz_seeds()
    json_seeds()
    toml_seeds()

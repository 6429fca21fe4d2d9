#!/usr/bin/python3
"""Writes the .npy/.npz fixtures of tests/unit/io/test_npz.cpp with numpy's own writers.

Run from anywhere with a Python that has numpy (the test harness uses /usr/bin/python3):
    /usr/bin/python3 tests/data/npz/make_fixtures.py
Every value is a simple formula of arange; test_npz.cpp checks the same formulas. The output
is deterministic except for the zip member timestamps numpy writes.
"""
import io
import os
import struct
import zipfile
import zlib

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


def path(name):
    return os.path.join(HERE, name)


def dtype_arrays():
    """The dtype/layout zoo: every supported dtype, byte order and layout."""
    a = {}
    a["f64"] = np.arange(12, dtype=np.float64).reshape(3, 4) * 0.5 - 1.0
    a["f32"] = (np.arange(6, dtype=np.float32) * 0.25).reshape(2, 3)
    a["i8"] = np.arange(-4, 4, dtype=np.int8) * 30  # -120..90
    a["u8"] = (np.arange(5) * 60).astype(np.uint8)  # 0..240
    a["i16"] = np.arange(-3, 3, dtype=np.int16) * 10000
    a["u16"] = np.arange(4, dtype=np.uint16) * 20000
    a["i32"] = np.arange(-5, 5, dtype=np.int32) * 200000000  # -1e9..8e8
    a["u32"] = np.arange(4, dtype=np.uint32) + np.uint32(4000000000)
    a["i64"] = (np.arange(6, dtype=np.int64) - 3) * (2**40 + 7)
    a["u64"] = np.arange(3, dtype=np.uint64) * np.uint64(2**62)
    a["boolean"] = np.array([True, False, True, True, False])
    a["be_f64"] = (np.arange(5) * 1.5 - 2.0).astype(">f8")
    a["be_f32"] = (np.arange(4) * -0.75).astype(">f4")
    a["be_i32"] = (np.arange(6) - 3).astype(">i4") * 100000
    a["be_u16"] = (np.arange(3) * 1000 + 7).astype(">u2")
    a["be_i64"] = ((np.arange(4) - 2) * (2**33 + 1)).astype(">i8")
    # Fortran order: np.save records fortran_order=True for F-contiguous, non-C arrays.
    a["fortran_f64"] = np.asfortranarray(np.arange(24, dtype=np.float64).reshape(2, 3, 4))
    a["fortran_i32"] = np.asfortranarray(np.arange(12, dtype=np.int32).reshape(4, 3))
    a["fortran_be"] = np.asfortranarray(np.arange(6).reshape(2, 3).astype(">f8"))
    a["scalar_f64"] = np.array(3.25)
    a["scalar_i64"] = np.array(7, dtype=np.int64)
    a["gender_bytes"] = np.array(b"female")  # |S6
    a["gender_unicode"] = np.array("male")  # <U4
    a["gender_be"] = np.array("neutral", dtype=">U7")
    a["strings_u"] = np.array(["a", "bcd", "\u00e9\u20ac"])  # <U3, non-ASCII
    a["strings_s"] = np.array([b"xy", b"z"])  # |S2, second padded with NUL
    a["empty"] = np.zeros((0, 3))
    return a


def smplx_tiny():
    """An SMPL-X-like model with 8 vertices, 4 joints, 2 betas, 3 posed joints."""
    nv, nj = 8, 4
    a = {}
    a["v_template"] = np.arange(nv * 3, dtype=np.float64).reshape(nv, 3) * 0.01
    a["f"] = (np.arange(12 * 3, dtype=np.uint32) % nv).reshape(12, 3)
    a["J_regressor"] = np.full((nj, nv), 1.0 / nv)
    w = np.zeros((nv, nj))
    w[np.arange(nv), np.arange(nv) % nj] = 1.0
    a["weights"] = w
    a["kintree_table"] = np.array([[4294967295, 0, 1, 2], [0, 1, 2, 3]], dtype=np.int64)
    a["shapedirs"] = np.arange(nv * 3 * 2, dtype=np.float64).reshape(nv, 3, 2) * 1e-3
    a["posedirs"] = np.arange(nv * 3 * 27, dtype=np.float64).reshape(nv, 3, 27) * -1e-4
    a["hands_meanl"] = np.arange(45, dtype=np.float32) * 0.1
    return a


def amass_tiny():
    """An AMASS SMPL+H-like clip of 4 frames."""
    n = 4
    return {
        "poses": np.arange(n * 156, dtype=np.float64).reshape(n, 156) * 1e-3,
        "trans": np.arange(n * 3, dtype=np.float64).reshape(n, 3) * 0.1,
        "betas": np.arange(16, dtype=np.float64) * 0.01,
        "dmpls": np.zeros((n, 8)),
        "gender": np.array("female"),
        "mocap_framerate": np.array(120.0),
    }


def write_zip64(name, arrays):
    """A stored archive whose central directory uses zip64 extra fields (sizes and offset
    set to 0xFFFFFFFF) and a zip64 end of central directory record and locator, as large
    (> 4 GiB) archives are written. numpy must read it back (checked below)."""
    out = bytearray()
    central = bytearray()
    for key, arr in arrays.items():
        buf = io.BytesIO()
        np.lib.format.write_array(buf, arr)
        data = buf.getvalue()
        fname = (key + ".npy").encode()
        crc = zlib.crc32(data) & 0xFFFFFFFF
        offset = len(out)
        local_extra = struct.pack("<HHQQ", 1, 16, len(data), len(data))
        out += struct.pack("<IHHHHHIIIHH", 0x04034B50, 45, 0, 0, 0, 0x21, crc,
                           0xFFFFFFFF, 0xFFFFFFFF, len(fname), len(local_extra))
        out += fname + local_extra + data
        cd_extra = struct.pack("<HHQQQ", 1, 24, len(data), len(data), offset)
        central += struct.pack("<IHHHHHHIIIHHHHHII", 0x02014B50, 45, 45, 0, 0, 0, 0x21, crc,
                               0xFFFFFFFF, 0xFFFFFFFF, len(fname), len(cd_extra), 0, 0, 0, 0,
                               0xFFFFFFFF)
        central += fname + cd_extra
    cd_offset = len(out)
    out += central
    z64_offset = len(out)
    n = len(arrays)
    out += struct.pack("<IQHHIIQQQQ", 0x06064B50, 44, 45, 45, 0, 0, n, n, len(central),
                       cd_offset)
    out += struct.pack("<IIQI", 0x07064B50, 0, z64_offset, 1)
    out += struct.pack("<IHHHHIIH", 0x06054B50, 0, 0, 0xFFFF, 0xFFFF, 0xFFFFFFFF,
                       0xFFFFFFFF, 0)
    with open(path(name), "wb") as f:
        f.write(out)


def patch_first_member(src, dst, fn):
    """Copies src to dst with fn(bytearray, local_header_offset, data_offset) applied to the
    first member."""
    data = bytearray(open(src, "rb").read())
    with zipfile.ZipFile(src) as z:
        info = z.infolist()[0]
    lh = info.header_offset
    name_len, extra_len = struct.unpack_from("<HH", data, lh + 26)
    fn(data, lh, info, lh + 30 + name_len + extra_len)
    open(dst, "wb").write(data)


def main():
    zoo = dtype_arrays()
    np.savez(path("dtypes_stored.npz"), **zoo)
    np.savez_compressed(path("dtypes_deflated.npz"), **zoo)
    np.savez(path("smplx_tiny.npz"), **smplx_tiny())
    np.savez_compressed(path("amass_tiny_poses.npz"), **amass_tiny())

    # Single .npy files with each header version.
    arr = np.arange(6, dtype="<f8").reshape(2, 3) * 0.5
    for v in (1, 2, 3):
        with open(path("v%d.npy" % v), "wb") as f:
            np.lib.format.write_array(f, arr, version=(v, 0))
    np.save(path("fortran_be.npy"), np.asfortranarray(np.arange(6).reshape(3, 2).astype(">i2")))

    # Pickled object array next to a plain one: the plain one must stay readable.
    np.savez(path("object.npz"), ok=np.arange(3, dtype=np.int32),
             obj=np.array([{"a": 1}, None], dtype=object))

    # zip64 central directory.
    write_zip64("zip64.npz", {"a": np.arange(5, dtype=np.float64) * 2.0,
                              "b": np.array([[1, 2], [3, 4]], dtype=np.int32)})

    # Broken archives.
    full = open(path("dtypes_stored.npz"), "rb").read()
    open(path("truncated.npz"), "wb").write(full[: len(full) * 6 // 10])

    def flip_data_byte(d, lh, info, off):
        d[off + info.file_size - 1] ^= 0x01  # last data byte of member 0

    patch_first_member(path("smplx_tiny.npz"), path("bad_crc.npz"), flip_data_byte)

    def set_encrypted(d, lh, info, off):
        # flag bit 0 in the local header and in every central directory entry
        struct.pack_into("<H", d, lh + 6, struct.unpack_from("<H", d, lh + 6)[0] | 1)
        pos = d.find(b"PK\x01\x02")
        while pos >= 0:
            struct.pack_into("<H", d, pos + 8, struct.unpack_from("<H", d, pos + 8)[0] | 1)
            pos = d.find(b"PK\x01\x02", pos + 4)

    patch_first_member(path("smplx_tiny.npz"), path("encrypted.npz"), set_encrypted)

    with zipfile.ZipFile(path("bzip2.npz"), "w", compression=zipfile.ZIP_BZIP2) as z:
        buf = io.BytesIO()
        np.lib.format.write_array(buf, np.arange(4.0))
        z.writestr("x.npy", buf.getvalue())
    with zipfile.ZipFile(path("not_npy.npz"), "w") as z:
        buf = io.BytesIO()
        np.lib.format.write_array(buf, np.arange(4.0))
        z.writestr("x.npy", buf.getvalue())
        z.writestr("readme.txt", "not an array\n")

    # Written to an unseekable stream: flag bit 3, sizes and CRC only in data descriptors
    # after the data (the local headers hold zeros), deflated.
    class Unseekable(io.RawIOBase):
        def __init__(self, f):
            self.f = f

        def writable(self):
            return True

        def write(self, b):
            return self.f.write(b)

    with open(path("streamed.npz"), "wb") as raw:
        with zipfile.ZipFile(Unseekable(raw), "w", compression=zipfile.ZIP_DEFLATED) as z:
            for key, value in amass_tiny().items():
                buf = io.BytesIO()
                np.lib.format.write_array(buf, value)
                with z.open(key + ".npy", "w") as m:
                    m.write(buf.getvalue())
    with zipfile.ZipFile(path("streamed.npz")) as z:
        assert all(i.flag_bits & 0x08 for i in z.infolist())

    # Self-checks: numpy reads back what the C++ tests expect to read.
    with np.load(path("zip64.npz")) as z:
        assert np.array_equal(z["a"], np.arange(5) * 2.0)
        assert np.array_equal(z["b"], [[1, 2], [3, 4]])
    with np.load(path("dtypes_deflated.npz")) as z:
        for k, v in zoo.items():
            assert np.array_equal(z[k], v), k
    assert np.load(path("v3.npy")).tolist() == arr.tolist()
    with np.load(path("streamed.npz")) as z:
        assert np.array_equal(z["poses"], amass_tiny()["poses"])


if __name__ == "__main__":
    main()

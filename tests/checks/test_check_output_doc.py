#!/usr/bin/python3
"""Self-test of check_output_doc.py on a small fabricated file and documentation: a matching
pair passes, and each kind of disagreement fails naming the dataset."""
import io
import os
import sys
import tempfile
import unittest
from contextlib import redirect_stdout

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import check_output_doc  # noqa: E402

DOC = """\
# Output

Prose with `backticks` and a table that is not about datasets:

| key | value |
|---|---|
| `x` | 1 |

## Root attributes

| attribute | type | meaning |
|---|---|---|
| `schema_version` | int64 | layout |
| `start_time`, `wall_seconds` | string, double | when, how long |

## `/scenes` (N rows)

| dataset | shape | dtype | unit | meaning |
|---|---|---|---|---|
| `index` | N | int64 | | catalogue index |
| `id` | N | string | | scene id |
| `bbox_min`, `bbox_max` | N x 3 | float64 | m | bounding box |
| `tz`, `rx` | N | float64 | m, rad | transform |

## `/clips` and `/objects`

| dataset | shape | dtype | unit | meaning |
|---|---|---|---|---|
| `clips/fps` | C | float64 | 1/s | frame rate |
| `objects/watertight` | O | int8 | | closed |

### `/grasps`

| dataset | shape | dtype | unit | meaning |
|---|---|---|---|---|
| `block_costs` | G x 2 | float64 | | per block |

| attribute | type | meaning |
|---|---|---|
| `block_names` | string | names |
"""


def make_file(path, drop=None, change=None):
    """The file DOC describes; drop: a dataset path left out; change: {path: array}."""
    change = change or {}
    data = {
        "scenes/index": np.arange(2, dtype="<i8"),
        "scenes/id": np.array([b"a", b"b"], dtype="S1"),
        "scenes/bbox_min": np.zeros((2, 3)),
        "scenes/bbox_max": np.ones((2, 3)),
        "scenes/tz": np.zeros(2),
        "scenes/rx": np.zeros(2),
        "clips/fps": np.full(1, 30.0),
        "objects/watertight": np.ones(1, dtype="i1"),
        "grasps/block_costs": np.zeros((0, 2)),
    }
    units = {"scenes/bbox_min": "m", "scenes/bbox_max": "m", "scenes/tz": "m",
             "scenes/rx": "rad", "clips/fps": "1/s"}
    data.update(change)
    with h5py.File(path, "w") as f:
        f.attrs["schema_version"] = np.int64(2)
        f.attrs["start_time"] = np.bytes_("2026-01-01T00:00:00Z")
        f.attrs["wall_seconds"] = 1.5
        for name, value in data.items():
            if name == drop:
                continue
            ds = f.create_dataset(name, data=value)
            ds.attrs["description"] = np.bytes_("d")
            if name in units:
                ds.attrs["units"] = np.bytes_(units[name])
        f["grasps"].attrs["block_names"] = np.bytes_("a,b")
        f["scenes"].attrs["description"] = np.bytes_("generic, documented once")


def run(doc_text, **file_args):
    with tempfile.TemporaryDirectory() as d:
        h5, md = os.path.join(d, "out.h5"), os.path.join(d, "doc.md")
        make_file(h5, **file_args)
        with open(md, "w") as f:
            f.write(doc_text)
        out = io.StringIO()
        with redirect_stdout(out):
            rc = check_output_doc.main(["check_output_doc.py", h5, md])
        return rc, out.getvalue()


class CheckOutputDoc(unittest.TestCase):
    def test_matching_file_and_doc_pass(self):
        rc, out = run(DOC)
        self.assertEqual(rc, 0, out)
        self.assertIn("all 13 datasets and attributes", out)

    def test_undocumented_dataset_fails(self):
        rc, out = run(DOC.replace("| `tz`, `rx` | N | float64 | m, rad |", "| `tz` | N | float64 | m |"))
        self.assertEqual(rc, 1)
        self.assertIn("dataset /scenes/rx is in", out)
        self.assertIn("but not documented", out)

    def test_undocumented_table_row_fails(self):
        rc, out = run(DOC.replace("| `objects/watertight` | O | int8 | | closed |\n", ""))
        self.assertEqual(rc, 1)
        self.assertIn("dataset /objects/watertight is in", out)

    def test_documented_dataset_missing_from_file_fails(self):
        rc, out = run(DOC, drop="scenes/bbox_max")
        self.assertEqual(rc, 1)
        self.assertIn("documented dataset /scenes/bbox_max is not in", out)

    def test_undocumented_root_attribute_fails(self):
        rc, out = run(DOC.replace("| `schema_version` | int64 | layout |\n", ""))
        self.assertEqual(rc, 1)
        self.assertIn("attribute /schema_version is in", out)

    def test_undocumented_group_attribute_fails(self):
        rc, out = run(DOC.replace("| `block_names` | string | names |\n", ""))
        self.assertEqual(rc, 1)
        self.assertIn("attribute /grasps/block_names is in", out)

    def test_dtype_mismatch_fails(self):
        rc, out = run(DOC, change={"scenes/index": np.arange(2, dtype="<i4")})
        self.assertEqual(rc, 1)
        self.assertIn("dataset /scenes/index is documented as int64, file has i4", out)

    def test_pairwise_dtype_mismatch_fails(self):
        rc, out = run(DOC.replace("string, double", "string, int64"))
        self.assertEqual(rc, 1)
        self.assertIn("attribute /wall_seconds is documented as int64, file has f8", out)

    def test_shape_mismatch_fails(self):
        rc, out = run(DOC, change={"grasps/block_costs": np.zeros((0, 3))})
        self.assertEqual(rc, 1)
        self.assertIn("dataset /grasps/block_costs is documented as G x 2, file has shape (0, 3)",
                      out)

    def test_rank_mismatch_fails(self):
        rc, out = run(DOC, change={"scenes/tz": np.zeros((2, 1))})
        self.assertEqual(rc, 1)
        self.assertIn("dataset /scenes/tz is documented as N", out)

    def test_unit_mismatch_fails(self):
        rc, out = run(DOC.replace("| `tz`, `rx` | N | float64 | m, rad |",
                                  "| `tz`, `rx` | N | float64 | m, deg |"))
        self.assertEqual(rc, 1)
        self.assertIn("dataset /scenes/rx is documented in 'deg', its units attribute is 'rad'",
                      out)

    def test_documented_twice_fails(self):
        with self.assertRaises(SystemExit) as e:
            run(DOC.replace("| `id` | N | string | | scene id |",
                            "| `id` | N | string | | scene id |\n| `id` | N | string | | again |"))
        self.assertIn("documented twice", str(e.exception))


if __name__ == "__main__":
    unittest.main(verbosity=2)

#!/usr/bin/python3
"""Self-test of check_layering.py: it passes a clean tree and fails each kind of violation.

usage: test_check_layering.py GRAPH SOURCE_DIR   (the real graph and tree, for the last case)
"""
import io
import os
import shutil
import sys
import tempfile
import unittest
from contextlib import redirect_stdout

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import check_layering  # noqa: E402

REAL_GRAPH, REAL_SOURCE = None, None

GRAPH = """\
mogras_base\tsrc/core\tEigen3::Eigen;mogras_options
mogras_geometry\tsrc/geometry\tmogras_base;mogras_options
mogras_io\tsrc/io\tmogras_base;mogras_geometry
mogras_h5\tsrc/io/h5\tmogras_base;mogras_hdf5
mogras\tsrc/app\tmogras_core;mogras_options
mogras_core\t\tmogras_base;mogras_geometry;mogras_io;mogras_h5
"""

CLEAN = {
    "include/mogras/core/error.hpp": "#pragma once\n#include <string>\n",
    "src/core/error.cpp": '#include "mogras/core/error.hpp"\n',
    "include/mogras/geometry/mesh.hpp": '#pragma once\n#include "mogras/core/error.hpp"\n',
    "src/geometry/mesh.cpp": '#include "mogras/geometry/mesh.hpp"\n#include "mogras/core/error.hpp"\n',
    "include/mogras/io/ply.hpp": '#pragma once\n#include "mogras/geometry/mesh.hpp"\n',
    "src/io/ply.cpp": '#include "mogras/io/ply.hpp"\n#include  <mogras/core/error.hpp>\n',
    "include/mogras/io/h5/file.hpp": '#pragma once\n#include "mogras/core/error.hpp"\n',
    "src/io/h5/file.cpp": '#include "mogras/io/h5/file.hpp"\n#include <hdf5.h>\n#include <mpi.h>\n',
    "src/app/main.cpp": '#include "mogras/io/ply.hpp"\n#include "mogras/io/h5/file.hpp"\n',
}


def run(graph_text, files, graph_path=None):
    """(exit status, output) of check_layering on a tree made of files."""
    with tempfile.TemporaryDirectory() as root:
        for rel, text in files.items():
            os.makedirs(os.path.join(root, os.path.dirname(rel)), exist_ok=True)
            with open(os.path.join(root, rel), "w") as f:
                f.write(text)
        if graph_path is None:
            graph_path = os.path.join(root, "graph.txt")
            with open(graph_path, "w") as f:
                f.write(graph_text)
        out = io.StringIO()
        with redirect_stdout(out):
            rc = check_layering.main(["check_layering.py", graph_path, root])
        return rc, out.getvalue()


def with_file(rel, text):
    files = dict(CLEAN)
    files[rel] = text
    return files


class CheckLayering(unittest.TestCase):
    def test_clean_tree_passes(self):
        rc, out = run(GRAPH, CLEAN)
        self.assertEqual(rc, 0, out)
        self.assertIn("9 files", out)

    def test_upward_include_fails(self):
        rc, out = run(GRAPH, with_file("src/core/error.cpp",
                                       '#include "mogras/core/error.hpp"\n'
                                       '#include "mogras/geometry/mesh.hpp"\n'))
        self.assertEqual(rc, 1)
        self.assertIn("src/core/error.cpp:2: mogras_base includes mogras/geometry/mesh.hpp", out)

    def test_upward_include_in_public_header_fails(self):
        rc, out = run(GRAPH, with_file("include/mogras/geometry/mesh.hpp",
                                       '#pragma once\n#include "mogras/io/ply.hpp"\n'))
        self.assertEqual(rc, 1)
        self.assertIn("include/mogras/geometry/mesh.hpp:2: mogras_geometry includes", out)

    def test_include_only_reachable_transitively_fails(self):
        graph = GRAPH.replace("mogras_io\tsrc/io\tmogras_base;mogras_geometry",
                              "mogras_io\tsrc/io\tmogras_geometry")
        rc, out = run(graph, CLEAN)
        self.assertEqual(rc, 1)
        self.assertIn("src/io/ply.cpp:2: mogras_io includes mogras/core/error.hpp of mogras_base", out)

    def test_h5_is_its_own_module(self):
        rc, out = run(GRAPH, with_file("src/io/ply.cpp", '#include "mogras/io/h5/file.hpp"\n'))
        self.assertEqual(rc, 1)
        self.assertIn("mogras_io includes mogras/io/h5/file.hpp of mogras_h5", out)

    def test_cycle_in_declared_graph_fails(self):
        graph = GRAPH.replace("mogras_base\tsrc/core\tEigen3::Eigen",
                              "mogras_base\tsrc/core\tEigen3::Eigen;mogras_io")
        rc, out = run(graph, CLEAN)
        self.assertEqual(rc, 1)
        self.assertIn("cycle in the declared module graph: mogras_base -> mogras_io -> ", out)

    def test_unknown_module_fails(self):
        rc, out = run(GRAPH, with_file("src/io/obj.cpp", '#include "mogras/nosuch/x.hpp"\n'))
        self.assertEqual(rc, 1)
        self.assertIn("src/io/obj.cpp:1: mogras/nosuch/x.hpp belongs to no module", out)

    def test_file_outside_modules_fails(self):
        rc, out = run(GRAPH, with_file("src/stray/x.cpp", "int x;\n"))
        self.assertEqual(rc, 1)
        self.assertIn("src/stray/x.cpp: belongs to no module", out)

    def test_mpi_outside_its_modules_fails(self):
        rc, out = run(GRAPH, with_file("src/geometry/mesh.cpp", "#include <mpi.h>\n"))
        self.assertEqual(rc, 1)
        self.assertIn("src/geometry/mesh.cpp:1: mogras_geometry includes mpi.h", out)

    def test_mpi_in_public_header_fails(self):
        rc, out = run(GRAPH, with_file("include/mogras/io/h5/file.hpp", "#include <hdf5.h>\n"))
        self.assertEqual(rc, 1)
        self.assertIn("include/mogras/io/h5/file.hpp:1: public header includes hdf5.h", out)

    def test_petsc_needs_petsc_link(self):
        rc, out = run(GRAPH, with_file("src/io/h5/file.cpp", "#include <petsctao.h>\n"))
        self.assertEqual(rc, 1)
        self.assertIn("includes petsctao.h but links none of PkgConfig::PETSC", out)

    def test_empty_tree_fails(self):
        rc, out = run(GRAPH, {"README": "nothing\n"})
        self.assertEqual(rc, 1)

    def test_real_graph_catches_fabricated_upward_include(self):
        """The real tree and graph with one upward include added (core -> dataset)."""
        with tempfile.TemporaryDirectory() as root:
            for top in ("src", "include"):
                shutil.copytree(os.path.join(REAL_SOURCE, top), os.path.join(root, top))
            victim = os.path.join(root, "src", "core", "error.cpp")
            with open(victim) as f:
                text = f.read()
            with open(victim, "w") as f:
                f.write('#include "mogras/dataset/pipeline.hpp"\n' + text)
            out = io.StringIO()
            with redirect_stdout(out):
                rc = check_layering.main(["check_layering.py", REAL_GRAPH, root])
        self.assertEqual(rc, 1)
        self.assertIn("src/core/error.cpp:1: mogras_base includes mogras/dataset/pipeline.hpp "
                      "of mogras_dataset", out.getvalue())


if __name__ == "__main__":
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    REAL_GRAPH, REAL_SOURCE = sys.argv[1], sys.argv[2]
    unittest.main(argv=sys.argv[:1], verbosity=2)

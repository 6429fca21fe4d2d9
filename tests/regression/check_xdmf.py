# Loads a viewer file of `mogras render --export DIR --format xdmf` with ParaView's own XDMF
# readers (run by pvbatch, docs/pictures.md) and checks what a user would see against figures
# taken from the run's output file by the caller, not from the viewer file:
#   pvbatch check_xdmf.py SAMPLE.xmf EXPECT.json
# EXPECT: {"scene": [points, triangles], "body_points": N, "frames": F or 0 (no series),
#          "fps": fps, "object_contacts": [per frame count of object-contact vertices] or [],
#          "object": true/false}
# ParaView offers three readers for .xmf: Xdmf3ReaderT and XDMFReader (XDMF 2) give named
# blocks, which must match EXPECT; Xdmf3ReaderS reads a spatial collection as the pieces of one
# partitioned dataset, which must hold the same meshes. Exit status 1 with the differences.
import json
import sys

from paraview.simple import XDMFReader, Xdmf3ReaderS, Xdmf3ReaderT
from paraview.vtk.numpy_interface import dataset_adapter as dsa
from vtkmodules.vtkCommonDataModel import vtkCompositeDataSet

xmf, expect = sys.argv[1], json.load(open(sys.argv[2]))
bad = []


def blocks(data):
    """{name: dataset} of the leaves of a multiblock; XDMFReader names them "scene[k]" at step
    k, Xdmf3ReaderS not at all (its leaves are pieces: named piece0, piece1, ...)."""
    out = {}
    it = data.NewIterator()
    it.InitTraversal()
    while not it.IsDoneWithTraversal():
        md = it.GetCurrentMetaData()
        name = md.Get(vtkCompositeDataSet.NAME()) if md.Has(vtkCompositeDataSet.NAME()) else None
        name = name.split("[")[0] if name else f"piece{len(out)}"
        out[name] = it.GetCurrentDataObject()
        it.GoToNextItem()
    return out


sizes = {}  # (step) -> sorted leaf point counts of the first reader (named blocks)


def check(reader_name, reader):
    reader.UpdatePipelineInformation()
    times = list(reader.TimestepValues) if reader.TimestepValues else []
    frames = expect["frames"]
    if frames:
        if len(times) != frames:
            bad.append(f"{reader_name}: {len(times)} time steps, expected {frames}")
        for k, t in enumerate(times[:frames]):
            if abs(t - k / expect["fps"]) > 1e-6:
                bad.append(f"{reader_name}: time step {k} at {t}, expected {k / expect['fps']}")
                break
    steps = [times[0], times[-1]] if frames and times else [None]
    for step in steps:
        if step is None:
            reader.UpdatePipeline()
        else:
            reader.UpdatePipeline(step)
        got = blocks(reader.GetClientSideObject().GetOutputDataObject(0))
        where = f"{reader_name} at t={step}"
        counts = sorted(d.GetNumberOfPoints() for d in got.values())
        if reader_name == "Xdmf3ReaderS":
            # Pieces of one dataset (the reader for partitioned data): the same meshes, unnamed.
            if counts != sizes.get(step):
                bad.append(f"{where}: pieces of {counts} points, the named blocks have "
                           f"{sizes.get(step)}")
            continue
        sizes.setdefault(step, counts)
        scene = next((d for n, d in got.items() if n == "scene"), None)
        if scene is None:
            bad.append(f"{where}: no scene block (blocks {sorted(got)})")
            continue
        if [scene.GetNumberOfPoints(), scene.GetNumberOfCells()] != expect["scene"]:
            bad.append(f"{where}: scene {scene.GetNumberOfPoints()} points, "
                       f"{scene.GetNumberOfCells()} cells, expected {expect['scene']}")
        for a in ("colour", "nyu40"):
            if scene.GetPointData().GetArray(a) is None:
                bad.append(f"{where}: the scene has no {a} array")
        floor = got.get("floor")
        if floor is None or not 0 < floor.GetNumberOfCells() < scene.GetNumberOfCells():
            bad.append(f"{where}: no floor block or a floor of every scene face")
        elif floor.GetPointData().GetArray("refinement_mm") is None:
            bad.append(f"{where}: the floor has no refinement_mm array")
        if expect["object"] and ("object" not in got or got["object"].GetNumberOfPoints() < 8):
            bad.append(f"{where}: no object")
        bodies = [d for n, d in got.items() if n.startswith("body")]
        if len(bodies) != 1:
            bad.append(f"{where}: {len(bodies)} body blocks at one time, expected 1 "
                       f"(blocks {sorted(got)})")
            continue
        body = bodies[0]
        if body.GetNumberOfPoints() != expect["body_points"]:
            bad.append(f"{where}: body of {body.GetNumberOfPoints()} points, "
                       f"expected {expect['body_points']}")
        contacts = expect["object_contacts"]
        if contacts:
            c = dsa.WrapDataObject(body).PointData["contact"]
            k = 0 if step is None or step == steps[0] else len(contacts) - 1
            n = int((c == 1).sum()) if c is not None else -1
            if n != contacts[k]:
                bad.append(f"{where}: {n} object-contact vertices, the output file says "
                           f"{contacts[k]}")
    print(f"{reader_name}: {len(times)} time steps, blocks {sorted(got)}")


check("Xdmf3ReaderT", Xdmf3ReaderT(FileName=[xmf]))
check("XDMFReader", XDMFReader(FileNames=[xmf]))
check("Xdmf3ReaderS", Xdmf3ReaderS(FileName=[xmf]))
if bad:
    print("\n".join(bad))
    sys.exit(1)
print("xdmf: ParaView's readers see what the output file says")

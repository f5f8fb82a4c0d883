#!/usr/bin/python3
"""Connected components beside VTK's (issue 30): vkiso's meshes of the noised
sphere (mc, ccl) and of ch2 at iso 20 and 49.5 (mc) read by vtkPLYReader and
split by vtkPolyDataConnectivityFilter (all regions, point-connected, seeded
in cell order: the order vkiso numbers its components in); each region's
triangle count must be vkiso measure's, component for component. And ch2
through VTK's own vtkFlyingEdges3D gives the same number of regions.
Usage: post_vtk_components.py VKISO"""
import json
import os
import subprocess
import sys
import tempfile

import vtk
from vtk.util import numpy_support

VKISO = sys.argv[1]
CH2 = "/usr/share/mricron/templates/ch2.nii.gz"


def vkiso(*args):
    r = subprocess.run([VKISO, *args], capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"vkiso {' '.join(args)}: {r.stderr.strip()}")
    return r.stdout


def vtk_regions(polydata):
    conn = vtk.vtkPolyDataConnectivityFilter()
    conn.SetInputData(polydata)
    conn.SetExtractionModeToAllRegions()
    conn.Update()
    sizes = numpy_support.vtk_to_numpy(conn.GetRegionSizes())
    return [int(x) for x in sizes[:conn.GetNumberOfExtractedRegions()]]


failed = []
with tempfile.TemporaryDirectory(prefix="post_vtk_components.") as tmp:
    cases = [("noisedsph mc", ["--object", "noisedsph", "--method", "mc"]),
             ("noisedsph ccl", ["--object", "noisedsph", "--method", "ccl"])]
    if os.path.exists(CH2):
        cases += [(f"ch2 mc at {iso}", [CH2, "--iso", iso, "--method", "mc", "--space", "index"]) for iso in ("20", "49.5")]
    for name, args in cases:
        ply = os.path.join(tmp, "m.ply")
        vkiso("extract", *args, "--device", "cpu", "-q", "-o", ply)
        ours = [c["triangles"] for c in json.loads(vkiso("measure", ply, "--json"))["components"]]
        reader = vtk.vtkPLYReader()
        reader.SetFileName(ply)
        reader.Update()
        theirs = vtk_regions(reader.GetOutput())
        same = ours == theirs
        print(f"{name}: vkiso {len(ours)} components, VTK {len(theirs)} regions; "
              f"sizes {'the same, in the same order' if same else 'DIFFER'}")
        if not same:
            failed.append(name)
    if os.path.exists(CH2):
        reader = vtk.vtkNIFTIImageReader()
        reader.SetFileName(CH2)
        for iso in (20.0, 49.5):
            fe = vtk.vtkFlyingEdges3D()
            fe.SetInputConnection(reader.GetOutputPort())
            fe.SetValue(0, iso)
            fe.Update()
            theirs = vtk_regions(fe.GetOutput())
            ply = os.path.join(tmp, "c.ply")
            count = json.loads(vkiso("extract", CH2, "--iso", str(iso), "--method", "mc", "--device", "cpu", "-q",
                                     "-o", ply, "--json"))
            ours = json.loads(vkiso("measure", ply, "--json"))["component_count"]
            print(f"ch2 at {iso}: VTK's Flying Edges {len(theirs)} regions ({sum(theirs):,} triangles), "
                  f"vkiso mc {ours} components ({count['triangles']:,} triangles)")
            if ours != len(theirs):
                failed.append(f"ch2 Flying Edges at {iso}")
if failed:
    print("FAILED: " + ", ".join(failed))
    sys.exit(1)

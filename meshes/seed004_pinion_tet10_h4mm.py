#!/usr/bin/env python3
"""Gmsh (pip install gmsh, 4.15) mesh of the seed-004 pinion body: solid shaft
r 0..18 mm, z -100..100 mm, pinion disc r 18..24.9375 mm (teeth replaced by the
rim up to the pitch circle), z -12.5..12.5 mm. Quadratic tetrahedra (tet10),
characteristic size 4 mm. Coordinates written in METRES (SI).

Physical groups: volume `body`; surfaces `seat_1` (r = 18 mm, z -100..-90),
`seat_2` (z 90..100), `pinion_rim` (r = 24.9375 mm).

    python3 meshes/seed004_pinion_tet10_h4mm.py            # writes the .msh next to this script
    python3 meshes/seed004_pinion_tet10_h4mm.py --inp X.inp  # also an Abaqus file with the volume only
"""
import os, sys
import gmsh

mm = 1e-3
here = os.path.dirname(os.path.abspath(__file__))
out = os.path.join(here, "seed004_pinion_tet10_h4mm.msh")
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
gmsh.model.add("pinion")
occ = gmsh.model.occ
segs = [(-100, -90, 18), (-90, -12.5, 18), (-12.5, 12.5, 24.9375), (12.5, 90, 18), (90, 100, 18)]
vols = [occ.addCylinder(0, 0, z0 * mm, 0, 0, (z1 - z0) * mm, r * mm) for z0, z1, r in segs]
occ.fragment([(3, v) for v in vols], [])
occ.synchronize()
eps = 1e-6
def surf_in(xmin, ymin, zmin, xmax, ymax, zmax):
    return [t for d, t in gmsh.model.getEntitiesInBoundingBox(xmin - eps, ymin - eps, zmin - eps, xmax + eps, ymax + eps, zmax + eps, 2)]
r1, rp = 18 * mm, 24.9375 * mm
seat1 = [s for s in surf_in(-r1, -r1, -100 * mm, r1, r1, -90 * mm) if gmsh.model.getType(2, s) == "Cylinder"]
seat2 = [s for s in surf_in(-r1, -r1, 90 * mm, r1, r1, 100 * mm) if gmsh.model.getType(2, s) == "Cylinder"]
rim = [s for s in surf_in(-rp, -rp, -12.5 * mm, rp, rp, 12.5 * mm) if gmsh.model.getType(2, s) == "Cylinder" and
       abs(gmsh.model.getBoundingBox(2, s)[3] - rp) < 1e-6]
assert seat1 and seat2 and rim, (seat1, seat2, rim)
gmsh.model.addPhysicalGroup(3, [t for d, t in gmsh.model.getEntities(3)], name="body")
g1 = gmsh.model.addPhysicalGroup(2, seat1, name="seat_1")
g2 = gmsh.model.addPhysicalGroup(2, seat2, name="seat_2")
g3 = gmsh.model.addPhysicalGroup(2, rim, name="pinion_rim")
gmsh.option.setNumber("Mesh.MeshSizeMax", 4 * mm)
gmsh.option.setNumber("Mesh.MeshSizeMin", 4 * mm)
gmsh.option.setNumber("Mesh.ElementOrder", 2)
gmsh.option.setNumber("Mesh.SecondOrderLinear", 0)
gmsh.option.setNumber("Mesh.Optimize", 1)
gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
gmsh.option.setNumber("Mesh.Binary", 0)
gmsh.model.mesh.generate(3)
gmsh.write(out)
print("wrote", out)
if "--inp" in sys.argv:
    inp = sys.argv[sys.argv.index("--inp") + 1]
    gmsh.model.removePhysicalGroups([(2, g1), (2, g2), (2, g3)])
    gmsh.write(inp)
    print("wrote", inp)
gmsh.finalize()

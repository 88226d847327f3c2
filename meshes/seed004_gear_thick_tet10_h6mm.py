#!/usr/bin/env python3
"""Gmsh (pip install gmsh, 4.15) mesh of the seed-004 THICK-web driven gear and its
hollow shaft, for the reduction benchmark (issue 22): hollow shaft r 20..30 mm,
z -100..100 mm; solid web r 30..131.25 mm (hub, web and rim in one; the teeth
replaced by the rim up to the pitch circle), z -12.5..12.5 mm. Quadratic tetrahedra
(tet10), characteristic size 6 mm (--size-mm to change). Coordinates in METRES.

Physical groups: volume `body`; surfaces `seat_1` (r = 30 mm, z -100..-90),
`seat_2` (z 90..100), `rim_outer` (r = 131.25 mm).

The mesh is made on demand, not committed (about 65 000 nodes, 190 000 DOF, 40 MB):

    python3 meshes/seed004_gear_thick_tet10_h6mm.py [--size-mm 6] [--out FILE.msh]

Then, for example (`benches`-style timing, see docs/solid_fe.md):

    GEARFLEX_TIMING=1 gearflex reduce FILE.msh --masters O2:rbe2:rim_outer,B2_1:rbe2:seat_1,B2_2:rbe2:seat_2 --out red
"""
import os
import sys

import gmsh

mm = 1e-3
here = os.path.dirname(os.path.abspath(__file__))
size = 6.0
out = None
args = sys.argv[1:]
while args:
    a = args.pop(0)
    if a == "--size-mm":
        size = float(args.pop(0))
    elif a == "--out":
        out = args.pop(0)
    else:
        sys.exit(f"unknown argument {a!r} (--size-mm S, --out FILE)")
if out is None:
    out = os.path.join(here, f"seed004_gear_thick_tet10_h{size:g}mm.msh")

gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
gmsh.model.add("gear_thick")
occ = gmsh.model.occ
r_in, r_shaft, r_pitch = 20.0, 30.0, 131.25
# shaft in five segments (seats, the stretches between, the part under the web) so
# that the seat surfaces and the web are separate entities; the web a ring on it
segs = [(-100, -90), (-90, -12.5), (-12.5, 12.5), (12.5, 90), (90, 100)]
vols = []
for z0, z1 in segs:
    o = occ.addCylinder(0, 0, z0 * mm, 0, 0, (z1 - z0) * mm, r_shaft * mm)
    i = occ.addCylinder(0, 0, z0 * mm, 0, 0, (z1 - z0) * mm, r_in * mm)
    cut, _ = occ.cut([(3, o)], [(3, i)])
    vols.extend(t for d, t in cut)
o = occ.addCylinder(0, 0, -12.5 * mm, 0, 0, 25 * mm, r_pitch * mm)
i = occ.addCylinder(0, 0, -12.5 * mm, 0, 0, 25 * mm, r_shaft * mm)
web, _ = occ.cut([(3, o)], [(3, i)])
vols.extend(t for d, t in web)
occ.fragment([(3, v) for v in vols], [])
occ.synchronize()

eps = 1e-6


def cylinders_in(r, z0, z1):
    """Cylindrical surfaces of radius r within z0..z1 [mm]."""
    found = []
    for d, t in gmsh.model.getEntitiesInBoundingBox(
        -r * mm - eps, -r * mm - eps, z0 * mm - eps, r * mm + eps, r * mm + eps, z1 * mm + eps, 2
    ):
        if gmsh.model.getType(2, t) != "Cylinder":
            continue
        bb = gmsh.model.getBoundingBox(2, t)
        if abs(bb[3] - r * mm) < 1e-6:
            found.append(t)
    return found


seat1 = cylinders_in(r_shaft, -100, -90)
seat2 = cylinders_in(r_shaft, 90, 100)
rim = cylinders_in(r_pitch, -12.5, 12.5)
assert seat1 and seat2 and rim, (seat1, seat2, rim)
gmsh.model.addPhysicalGroup(3, [t for d, t in gmsh.model.getEntities(3)], name="body")
gmsh.model.addPhysicalGroup(2, seat1, name="seat_1")
gmsh.model.addPhysicalGroup(2, seat2, name="seat_2")
gmsh.model.addPhysicalGroup(2, rim, name="rim_outer")
gmsh.option.setNumber("Mesh.MeshSizeMax", size * mm)
gmsh.option.setNumber("Mesh.MeshSizeMin", size * mm)
gmsh.option.setNumber("Mesh.ElementOrder", 2)
gmsh.option.setNumber("Mesh.SecondOrderLinear", 0)
gmsh.option.setNumber("Mesh.Optimize", 1)
gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
gmsh.option.setNumber("Mesh.Binary", 0)
gmsh.model.mesh.generate(3)
gmsh.write(out)
nodes = len(gmsh.model.mesh.getNodes()[0])
print(f"wrote {out}: {nodes} nodes, {3 * nodes} DOF")
gmsh.finalize()

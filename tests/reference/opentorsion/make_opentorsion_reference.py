"""OpenTorsion 0.3.2 (pip install opentorsion) eigenfrequencies for gearflex's
torsional tests; writes opentorsion.json beside this script.

1. A geared 4-inertia chain (our numbers): disk J0 -k1- gear J1 (R 20 mm) => gear J2
   (R 60 mm, rigid mesh) -k2- disk J3.
2. The Aalto test-bench 22-inertia model, read from ../shared/measured (not copied):
   shaft i joins inertia i and i+1; a gear ratio r on shaft i is taken as a rigid
   gear at inertia i's end (a massless child turning r times as fast) followed by the
   shaft, so the shaft twists by r*theta_i - theta_(i+1).

Run from the repository root: python3 tests/reference/opentorsion/make_opentorsion_reference.py
"""
import json
import os
import tomllib
from fractions import Fraction

import numpy as np
import opentorsion as ot


def hz(assembly):
    lam, _ = assembly.undamped_modal_analysis()
    w = np.sqrt(np.abs(np.real(lam)))
    return sorted(float(x) / (2 * np.pi) for x in w)


def chain4():
    j = [0.02, 0.005, 0.03, 0.1]
    k1, k2 = 2.0e4, 5.0e4
    g1 = ot.Gear(1, I=j[1], R=20)
    g2 = ot.Gear(2, I=j[2], R=60, parent=g1)
    shafts = [ot.Shaft(0, 1, k=k1, I=0.0), ot.Shaft(2, 3, k=k2, I=0.0)]
    disks = [ot.Disk(0, I=j[0]), ot.Disk(3, I=j[3])]
    return hz(ot.Assembly(shafts, disk_elements=disks, gear_elements=[g1, g2]))


def aalto(path):
    with open(path, "rb") as f:
        p = tomllib.load(f)
    inertia = p["inertia_kgm2"]
    k = p["shaft_stiffness_Nm_per_rad"]
    ratio = [float(Fraction(r)) for r in p["gear_ratio"]]
    # nodes: each inertia a node; a geared shaft gets an extra massless node
    disks, shafts, gears = [], [], []
    node = 0
    node_of = []
    for i, J in enumerate(inertia):
        node_of.append(node)
        node += 1
        if i < len(k) and ratio[i] != 1.0:
            node += 1  # the child gear's node
    for i, J in enumerate(inertia):
        n = node_of[i]
        if i < len(k) and ratio[i] != 1.0:
            parent = ot.Gear(n, I=J, R=1.0)
            child = ot.Gear(n + 1, I=0.0, R=1.0 / ratio[i], parent=parent)
            gears += [parent, child]
            shafts.append(ot.Shaft(n + 1, node_of[i + 1], k=k[i], I=0.0))
        else:
            disks.append(ot.Disk(n, I=J))
            if i < len(k):
                shafts.append(ot.Shaft(n, node_of[i + 1], k=k[i], I=0.0))
    return hz(ot.Assembly(shafts, disk_elements=disks, gear_elements=gears))


here = os.path.dirname(os.path.abspath(__file__))
out = {"opentorsion": "0.3.2", "chain4_hz": chain4()}
aalto_path = os.path.join(here, "../../../../shared/measured/aalto_testbench/parameters.toml")
if os.path.exists(aalto_path):
    out["aalto_hz"] = aalto(aalto_path)
with open(os.path.join(here, "opentorsion.json"), "w") as f:
    json.dump(out, f, indent=1)
print(json.dumps(out, indent=1))

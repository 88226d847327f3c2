#!/usr/bin/env python3
"""CalculiX (ccx 2.20, `apt-get install -y calculix-ccx`) references for the
housing tests (tests/housing.rs). Run from the repository root:

    python3 tests/reference/calculix/make_housing_reference.py

The mesh is gearflex's own housing generator output for the seed-004 housing
with 20 mm walls, 20 mm elements, one hex20 layer through the wall:

    gearflex mesh housing --wall-m 0.02 --element-size-m 0.02 --layers 1 --out h.inp

so both codes see the same nodes and elements. CalculiX computes
  * natural frequencies with the node set `feet` fixed (*BOUNDARY 1-3),
  * static flexibilities of the four bores: each bore surface (H1_1, H1_2,
    H2_1, H2_2) tied by *RIGID BODY to a reference node at its centre, feet
    fixed; unit forces in x, y, z at each reference node (12 load cases); the
    translations of all four reference nodes are recorded. Its inverse is the
    Guyan stiffness with RBE2 bore couplings.
Output: tests/reference/calculix/ccx_housing.json. The tests never run ccx.
"""
import json, os, sys, tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from make_reference import GF, MAT, ROOT, ccx_version, frequencies, nodes_count, rigid, sh, static_flexibility  # noqa: E402

OUT = os.path.join(ROOT, "tests", "reference", "calculix", "ccx_housing.json")
MESH_ARGS = ["housing", "--wall-m", "0.02", "--element-size-m", "0.02", "--layers", "1"]
BORES = [("H1_1", (0.0, 0.0, -0.1)), ("H1_2", (0.0, 0.0, 0.1)),
         ("H2_1", (0.1561875, 0.0, -0.1)), ("H2_2", (0.1561875, 0.0, 0.1))]


def main():
    sh(["cargo", "build", "--release", "--quiet"], ROOT)
    ver = ccx_version()
    with tempfile.TemporaryDirectory() as tmp:
        sh(GF + ["mesh"] + MESH_ARGS + ["--out", os.path.join(tmp, "h.inp")], tmp)
        n = nodes_count(os.path.join(tmp, "h.inp"))
        # modes, feet fixed
        with open(os.path.join(tmp, "f.inp"), "w") as fh:
            fh.write("*INCLUDE, INPUT=h.inp\n" + MAT + "*BOUNDARY\nfeet, 1, 3\n*STEP\n*FREQUENCY\n12\n*END STEP\n")
        sh(["ccx", "-i", "f"], tmp)
        freqs = frequencies(os.path.join(tmp, "f.dat"))
        print("housing clamped at the feet [Hz]:", ["%.3f" % f for f in freqs])
        # bore flexibilities
        deck = "*INCLUDE, INPUT=h.inp\n"
        refs = []
        for k, (nset, pos) in enumerate(BORES):
            ref, rot = n + 2 * k + 1, n + 2 * k + 2
            refs.append(ref)
            deck += rigid(tmp, nset, ref, rot, pos)
        deck += "*NSET, NSET=NREFS\n" + ", ".join(str(r) for r in refs) + "\n"
        deck += MAT + "*BOUNDARY\nfeet, 1, 3\n"
        loads = [(r, d) for r in refs for d in (1, 2, 3)]
        flex = static_flexibility(tmp, deck, loads)
        print("bore flexibility diagonal [m/N]:", ["%.4e" % flex[i][i] for i in range(len(loads))])
    json.dump({"producer": ver, "script": "tests/reference/calculix/make_housing_reference.py",
               "mesh_args": MESH_ARGS, "material": {"E_pa": 200e9, "nu": 0.3, "rho_kg_m3": 7800.0},
               "clamped_feet_hz": freqs,
               "load_dofs": [f"{b}.{d}" for b, _ in BORES for d in ("ux", "uy", "uz")],
               "note": "feet fixed; RBE2 (*RIGID BODY) couplings of the bore surfaces to their centres; flexibility[j][i] = translation i under unit force j [m/N]",
               "flexibility": flex}, open(OUT, "w"), indent=1)


main()

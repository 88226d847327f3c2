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
import json, os, subprocess, sys, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
OUT = os.path.join(ROOT, "tests", "reference", "calculix", "ccx_housing.json")
GF = [os.path.join(ROOT, "target", "release", "gearflex")]
MESH_ARGS = ["housing", "--wall-m", "0.02", "--element-size-m", "0.02", "--layers", "1"]
MAT = """*MATERIAL, NAME=STEEL
*ELASTIC
200e9, 0.3
*DENSITY
7800.
*SOLID SECTION, ELSET=EALL, MATERIAL=STEEL
"""
BORES = [("H1_1", (0.0, 0.0, -0.1)), ("H1_2", (0.0, 0.0, 0.1)),
         ("H2_1", (0.1561875, 0.0, -0.1)), ("H2_2", (0.1561875, 0.0, 0.1))]


def sh(cmd, cwd):
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"failed: {' '.join(cmd)}\n{r.stdout}\n{r.stderr}")
    return r.stdout


def node_count(inp):
    n, on = 0, False
    for line in open(inp):
        if line.startswith("*"):
            on = line.upper().startswith("*NODE") and not line.upper().startswith("*NODE PRINT")
            continue
        if on and line.strip():
            n += 1
    return n


def main():
    sh(["cargo", "build", "--release", "--quiet"], ROOT)
    r = subprocess.run(["ccx", "-v"], capture_output=True, text=True)
    ver = ((r.stdout + r.stderr).strip().splitlines() or ["ccx"])[-1]
    with tempfile.TemporaryDirectory() as tmp:
        sh(GF + ["mesh"] + MESH_ARGS + ["--out", os.path.join(tmp, "h.inp")], tmp)
        n = node_count(os.path.join(tmp, "h.inp"))
        # modes, feet fixed
        with open(os.path.join(tmp, "f.inp"), "w") as fh:
            fh.write("*INCLUDE, INPUT=h.inp\n" + MAT + "*BOUNDARY\nfeet, 1, 3\n*STEP\n*FREQUENCY\n12\n*END STEP\n")
        sh(["ccx", "-i", "f"], tmp)
        txt = open(os.path.join(tmp, "f.dat")).read()
        block = txt.split("E I G E N V A L U E   O U T P U T")[1].split("P A R T I C I P A T I O N")[0]
        freqs = [float(p[3]) for p in (l.split() for l in block.splitlines()) if len(p) == 5 and p[0].isdigit()]
        print("housing clamped at the feet [Hz]:", ["%.3f" % f for f in freqs])
        # bore flexibilities
        deck = "*INCLUDE, INPUT=h.inp\n"
        refs = []
        for k, (nset, pos) in enumerate(BORES):
            ref, rot = n + 2 * k + 1, n + 2 * k + 2
            refs.append(ref)
            deck += (f"*NODE\n{ref}, {pos[0]:.13e}, {pos[1]:.13e}, {pos[2]:.13e}\n{rot}, {pos[0]:.13e}, {pos[1]:.13e}, {pos[2]:.13e}\n"
                     f"*RIGID BODY, NSET={nset}, REF NODE={ref}, ROT NODE={rot}\n")
        deck += "*NSET, NSET=NREFS\n" + ", ".join(str(r) for r in refs) + "\n"
        deck += MAT + "*BOUNDARY\nfeet, 1, 3\n"
        loads = [(r, d) for r in refs for d in (1, 2, 3)]
        for node, dof in loads:
            deck += f"*STEP\n*STATIC\n*CLOAD, OP=NEW\n{node}, {dof}, 1.0\n*NODE PRINT, NSET=NREFS\nU\n*END STEP\n"
        with open(os.path.join(tmp, "s.inp"), "w") as fh:
            fh.write(deck)
        sh(["ccx", "-i", "s"], tmp)
        txt = open(os.path.join(tmp, "s.dat")).read()
        parts = txt.split("displacements (vx,vy,vz) for set NREFS")[1:]
        if len(parts) != len(loads):
            sys.exit(f"expected {len(loads)} load cases, found {len(parts)}")
        flex = []
        for p in parts:
            u = {}
            for line in p.splitlines()[1:]:
                q = line.split()
                if len(q) == 4 and q[0].isdigit():
                    u[int(q[0])] = [float(x) for x in q[1:]]
            flex.append([u[node][dof - 1] for node, dof in loads])
        print("bore flexibility diagonal [m/N]:", ["%.4e" % flex[i][i] for i in range(len(loads))])
    json.dump({"producer": ver, "script": "tests/reference/calculix/make_housing_reference.py",
               "mesh_args": MESH_ARGS, "material": {"E_pa": 200e9, "nu": 0.3, "rho_kg_m3": 7800.0},
               "clamped_feet_hz": freqs,
               "load_dofs": [f"{b}.{d}" for b, _ in BORES for d in ("ux", "uy", "uz")],
               "note": "feet fixed; RBE2 (*RIGID BODY) couplings of the bore surfaces to their centres; flexibility[j][i] = translation i under unit force j [m/N]",
               "flexibility": flex}, open(OUT, "w"), indent=1)


main()

#!/usr/bin/env python3
"""CalculiX (ccx 2.20, `apt-get install -y calculix-ccx`) references for the
solid-FE tests. Run from the repository root:

    python3 tests/reference/calculix/make_reference.py

Meshes are written by gearflex's own generator (`gearflex mesh ... --out x.inp`)
so both codes see the very same nodes and elements; CalculiX then computes
  * free-free natural frequencies (*FREQUENCY) of blocks (tet10, hex8, hex20)
    and of the seed-004 gear bodies (thick and thin web, hex20),
  * natural frequencies of the thin-web body with its bearing seats tied by
    *RIGID BODY to axis nodes whose translations are fixed (rotations free),
  * static flexibilities at *RIGID BODY reference nodes (seat_2 -> B2_2 and
    base_circle -> O2, with B2_1 on seat_1 clamped): 12 unit load cases. Their
    inverse is the Guyan stiffness with RBE2 couplings (DESIGN.md section 5:
    ccx 2.20's *SUBSTRUCTURE GENERATE output is not the Guyan matrix).
Outputs: tests/reference/calculix/*.json. The tests never run ccx.
"""
import json, os, re, subprocess, sys, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
OUT = os.path.join(ROOT, "tests", "reference", "calculix")
GF = [os.path.join(ROOT, "target", "release", "gearflex")]
MAT = """*MATERIAL, NAME=STEEL
*ELASTIC
200e9, 0.3
*DENSITY
7800.
*SOLID SECTION, ELSET=EALL, MATERIAL=STEEL
"""

def sh(cmd, cwd):
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"failed: {' '.join(cmd)}\n{r.stdout}\n{r.stderr}")
    return r.stdout

def ccx_version():
    r = subprocess.run(["ccx", "-v"], capture_output=True, text=True)
    return (r.stdout + r.stderr).strip().splitlines()[-1] if (r.stdout + r.stderr).strip() else "ccx"

def frequencies(dat):
    txt = open(dat).read()
    block = txt.split("E I G E N V A L U E   O U T P U T")[1].split("P A R T I C I P A T I O N")[0]
    f = []
    for line in block.splitlines():
        p = line.split()
        if len(p) == 5 and p[0].isdigit():
            f.append(float(p[3]))
    return f

def nodes_count(inp):
    n = 0
    with open(inp) as fh:
        on = False
        for line in fh:
            if line.startswith("*"):
                on = line.upper().startswith("*NODE") and not line.upper().startswith("*NODE PRINT")
                continue
            if on and line.strip():
                n += 1
    return n

def run_freq(tmp, mesh_args, count, name, extra=""):
    sh(GF + ["mesh"] + mesh_args + ["--out", os.path.join(tmp, "m.inp")], tmp)
    with open(os.path.join(tmp, "f.inp"), "w") as fh:
        fh.write("*INCLUDE, INPUT=m.inp\n" + extra + MAT + f"*STEP\n*FREQUENCY\n{count}\n*END STEP\n")
    sh(["ccx", "-i", "f"], tmp)
    f = frequencies(os.path.join(tmp, "f.dat"))
    print(name, ["%.2f" % x for x in f])
    return f

def rigid(tmp, nset, ref, rot, pos):
    return (f"*NODE\n{ref}, {pos[0]:.13e}, {pos[1]:.13e}, {pos[2]:.13e}\n{rot}, {pos[0]:.13e}, {pos[1]:.13e}, {pos[2]:.13e}\n"
            f"*RIGID BODY, NSET={nset}, REF NODE={ref}, ROT NODE={rot}\n")

def static_flexibility(tmp, deck, loads, nset="NREFS"):
    """Append one *STATIC step per unit load (node, dof) to `deck`, run ccx and
    return flex[j][i] = displacement of load DOF i under unit load j, read from
    the *NODE PRINT of the node set `nset` (which must hold every load node)."""
    for node, dof in loads:
        deck += f"*STEP\n*STATIC\n*CLOAD, OP=NEW\n{node}, {dof}, 1.0\n*NODE PRINT, NSET={nset}\nU\n*END STEP\n"
    with open(os.path.join(tmp, "s.inp"), "w") as fh:
        fh.write(deck)
    sh(["ccx", "-i", "s"], tmp)
    txt = open(os.path.join(tmp, "s.dat")).read()
    parts = txt.split(f"displacements (vx,vy,vz) for set {nset}")[1:]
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
    return flex

def flexibility(tmp, body):
    sh(GF + ["mesh", body, "--out", os.path.join(tmp, "m.inp")], tmp)
    n = nodes_count(os.path.join(tmp, "m.inp"))
    r1, r1r, r2, r2r, r3, r3r = (n + k for k in range(1, 7))
    deck = "*INCLUDE, INPUT=m.inp\n"
    deck += rigid(tmp, "seat_1", r1, r1r, (0, 0, -0.095))
    deck += rigid(tmp, "seat_2", r2, r2r, (0, 0, 0.095))
    deck += rigid(tmp, "base_circle", r3, r3r, (0, 0, 0.0))
    deck += f"*NSET, NSET=NREFS\n{r2}, {r2r}, {r3}, {r3r}\n"
    deck += MAT + f"*BOUNDARY\n{r1}, 1, 3\n{r1r}, 1, 3\n"
    # load DOFs: B2_2 ux..rz, O2 ux..rz
    loads = [(r2, 1), (r2, 2), (r2, 3), (r2r, 1), (r2r, 2), (r2r, 3), (r3, 1), (r3, 2), (r3, 3), (r3r, 1), (r3r, 2), (r3r, 3)]
    flex = static_flexibility(tmp, deck, loads)
    print(body, "flexibility diag", ["%.4e" % flex[i][i] for i in range(12)])
    return flex

def main():
    sh(["cargo", "build", "--release", "--quiet"], ROOT)
    ver = ccx_version()
    with tempfile.TemporaryDirectory() as tmp:
        blocks = {}
        for e in ["tet10", "hex8", "hex20"]:
            args = ["block", "--element", e, "--lengths-m", "0.2,0.02,0.03", "--divisions", "10,2,2"]
            blocks[e] = {"mesh_args": args, "free_hz": run_freq(tmp, args, 14, "block " + e)}
        gears = {}
        for web in ["thick", "thin"]:
            args = [f"seed004-gear-{web}"]
            gears[web] = {"mesh_args": args, "free_hz": run_freq(tmp, args, 16, web)}
        # bearings on the thin web: seats tied to axis nodes, translations fixed
        args = ["seed004-gear-thin"]
        sh(GF + ["mesh"] + args + ["--out", os.path.join(tmp, "m.inp")], tmp)
        n = nodes_count(os.path.join(tmp, "m.inp"))
        extra = rigid(tmp, "seat_1", n + 1, n + 2, (0, 0, -0.095)) + rigid(tmp, "seat_2", n + 3, n + 4, (0, 0, 0.095))
        extra += f"*BOUNDARY\n{n + 1}, 1, 3\n{n + 3}, 1, 3\n"
        gears["thin"]["bearings_hz"] = run_freq(tmp, args, 10, "thin bearings", extra)
        flex = {web: flexibility(tmp, f"seed004-gear-{web}") for web in ["thick", "thin"]}
        # a Gmsh-made tet10 mesh: Gmsh writes the .inp itself (its own C3D10 node
        # order), gearflex reads the committed .msh (its own permutation)
        inp = os.path.join(tmp, "pinion.inp")
        sh([sys.executable, os.path.join(ROOT, "meshes", "seed004_pinion_tet10_h4mm.py"), "--inp", inp], tmp)
        with open(os.path.join(tmp, "p.inp"), "w") as fh:
            fh.write("*INCLUDE, INPUT=pinion.inp\n" + MAT.replace("ELSET=EALL", "ELSET=body") + "*STEP\n*FREQUENCY\n14\n*END STEP\n")
        sh(["ccx", "-i", "p"], tmp)
        pin = frequencies(os.path.join(tmp, "p.dat"))
        print("gmsh pinion", ["%.2f" % x for x in pin])
    meta = {"producer": ver, "material": {"E_pa": 200e9, "nu": 0.3, "rho_kg_m3": 7800.0}, "script": "tests/reference/calculix/make_reference.py"}
    json.dump({**meta, "mesh": "meshes/seed004_pinion_tet10_h4mm.msh", "free_hz": pin}, open(os.path.join(OUT, "ccx_gmsh_pinion.json"), "w"), indent=1)
    json.dump({**meta, "blocks": blocks, "gears": gears}, open(os.path.join(OUT, "ccx_frequencies.json"), "w"), indent=1)
    json.dump({**meta, "load_dofs": ["B2_2.ux", "B2_2.uy", "B2_2.uz", "B2_2.rx", "B2_2.ry", "B2_2.rz", "O2.ux", "O2.uy", "O2.uz", "O2.rx", "O2.ry", "O2.rz"],
               "note": "B2_1 (seat_1, RBE2) clamped; RBE2 couplings seat_2 -> B2_2 at z = +0.095 m, base_circle -> O2 at the origin; flexibility[j][i] = displacement i under unit load j [m/N, rad/(N m), ...]",
               "flexibility": flex}, open(os.path.join(OUT, "ccx_guyan_flexibility.json"), "w"), indent=1)

if __name__ == "__main__":
    main()

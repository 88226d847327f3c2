#!/usr/bin/env python3
"""Loaded static transmission error of the seed-004 spur pair by FE contact
(CalculiX ccx 2.20 + Gmsh 4.x), the third mesh-stiffness reference of issue 21.

    apt-get install -y calculix-ccx && pip install gmsh numpy
    python3 tests/reference/fe_contact/make_ste_reference.py [--quick]

Independent of gearflex: the tooth profiles (involute above the form circle,
the envelope of the 0.38 m tip rounding of the generating rack below it) are
computed here from the pair data only, meshed by Gmsh and solved by CalculiX.

Model, per mesh position q (fraction of a mesh cycle since a tooth pair entered
contact at A, the convention of `gearflex ste`):
  * transverse section, plane strain: a one-element-thick slab (t = 1 mm) of
    C3D8I hexahedra whose nodes all have u_z = 0; results scaled to b = 25 mm;
  * both complete gears (19 and 100 teeth), placed in the kinematic position
    where the drive flanks touch at s = (q + k) p_b along the path of contact;
  * the pinion bore (r = 18 mm) is a *RIGID BODY whose centre is fixed in
    translation and turned by a prescribed angle; the gear bore (r = 30 mm)
    is clamped: the bores of Sainsot's fillet-foundation term, held rigid as
    both potential-energy codes assume;
  * the drive flanks of every tooth space near the mesh zone (pairs before A
    and after E included: under load they close their rigid-body gap) in
    surface-to-surface penalty contact (linear pressure-overclosure, slope K),
    frictionless, defined both ways (each flank slave once), since a tip
    corner is caught only as a slave against the other's flank;
  * the mean rotation of a ring below the teeth of each gear (zeroth Fourier
    term of u_theta / r) splits the bodies' torsion from the teeth; its closed
    form (an annulus held at its bore) is stored beside it as a check;
  * the rigid-body gap of the pairs outside the path (corner to flank
    distance) is stored for the extended-contact test;
  * the reaction moment on the pinion's rotation node is recorded at every
    increment; the rotation at T = 250 N m is interpolated, STE = r_b1 theta.
Plane strain is the state of a wide face (b / m = 9.5); the potential-energy
codes use plane stress, which this script also solves with the equivalent
plane-strain constants E' = E (1 + 2 nu) / (1 + nu)^2, nu' = nu / (1 + nu)
(exact for the in-plane problem), so that the method error and the
plane-stress/plane-strain choice are seen separately.

Output: tests/reference/fe_contact/ste_seed004_250nm.json. The tests never run
ccx or gmsh.
"""
import argparse, json, math, os, re, subprocess, sys, tempfile, time

import numpy as np
from concurrent.futures import ProcessPoolExecutor

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "ste_seed004_250nm.json")

# ---- pair data (models/seed004_pair.toml), mm / N / MPa inside this script ----
M = 2.625
ALPHA = math.radians(20.0)
Z = (19, 100)
B = 25.0
E, NU = 200e3, 0.3
BORE = (18.0, 30.0)
HA, HF, RHO = 1.0, 1.25, 0.38
TORQUE_NMM = 250e3
RING = (20.0, 118.0)  # radii of the body rings [mm]
T_SLAB = 1.0


def inv(a):
    return math.tan(a) - a


class Gear:
    """One standard (x = 0) gear: radii [mm] and its tooth half-angle psi(r)."""

    def __init__(self, z):
        self.z = z
        self.rp = M * z / 2
        self.rb = self.rp * math.cos(ALPHA)
        self.ra = self.rp + HA * M
        self.rf = self.rp - HF * M
        self.psi_p = math.pi / (2 * z)
        self.fillet = self._fillet()  # (r, psi) ascending r, root circle to form radius
        self.r_form = self.fillet[-1][0]

    def psi_involute(self, r):
        return self.psi_p + inv(ALPHA) - inv(math.acos(self.rb / r))

    def _fillet(self):
        """Envelope of the rack's tip rounding (radius rho m, centre at depth
        (h_f - rho) m below the pitch line, tangent to the rack flank), in the
        gear frame, as the rack rolls on the pitch circle. In rack coordinates
        (u along the pitch line from the tooth centre, d depth towards the gear
        centre) the instantaneous centre is (rp phi, 0); the generating point of
        the circle lies on the line from it through the circle centre."""
        rho = RHO * M
        dc = HF * M - rho
        uc = math.pi * M / 4 + dc * math.tan(ALPHA) + rho / math.cos(ALPHA)
        pts = []
        # the generating direction sweeps from (0, 1) (root) to the flank normal
        top = uc + dc * math.tan(math.pi / 2 - ALPHA)  # rp phi at the flank tangency
        for s in np.linspace(0.0, 1.0, 400):
            x = uc + s * (top - uc)  # rp phi
            phi = x / self.rp
            w = np.array([uc - x, dc])
            w /= np.linalg.norm(w)
            pu, pd = uc + rho * w[0], dc + rho * w[1]
            X, Y = pu - x, self.rp - pd  # fixed frame, gear turned by phi
            gx = X * math.cos(phi) + Y * math.sin(phi)
            gy = -X * math.sin(phi) + Y * math.cos(phi)
            pts.append((math.hypot(gx, gy), math.atan2(gx, gy)))
        pts.sort()
        return pts

    def psi(self, r):
        """Tooth half-angle at radius r [rad]: what the rack leaves."""
        if r >= self.r_form:
            return self.psi_involute(r)
        rs = [p[0] for p in self.fillet]
        ps = [p[1] for p in self.fillet]
        return float(np.interp(r, rs, ps))


def profile(g, n_inv=60):
    """(r, psi) of one flank from the root circle to the tip, ascending r."""
    pts = list(g.fillet)
    for r in np.linspace(g.r_form, g.ra, n_inv)[1:]:
        pts.append((float(r), g.psi_involute(r)))
    # drop near-duplicates
    out = [pts[0]]
    for p in pts[1:]:
        if math.hypot(p[0] - out[-1][0], p[0] * (p[1] - out[-1][1])) > 1e-4:
            out.append(p)
    return out


G1, G2 = Gear(Z[0]), Gear(Z[1])
A_CD = M * (Z[0] + Z[1]) / 2
PB = 2 * math.pi * G1.rb / Z[0]
L_TOT = (G1.rb + G2.rb) * math.tan(ALPHA)
L_E = math.sqrt(G1.ra ** 2 - G1.rb ** 2)
L_A = L_TOT - math.sqrt(G2.ra ** 2 - G2.rb ** 2)
T1 = np.array([G1.rb * math.cos(ALPHA), -G1.rb * math.sin(ALPHA)])
DIR = np.array([math.sin(ALPHA), math.cos(ALPHA)])


def placement(q):
    """Pinion and gear tooth-0 angles [rad] and contact points for position q.
    Drive flanks are the counter-clockwise sides of the teeth of both gears;
    the pinion (centre 0) turns counter-clockwise, the gear (centre (a, 0))
    clockwise; the line of action runs from T1 on the pinion base circle."""
    L = L_A + q * PB
    th1 = -ALPHA + L / G1.rb - G1.psi_p - inv(ALPHA)
    th2 = math.pi - ALPHA + (L_TOT - L) / G2.rb - G2.psi_p - inv(ALPHA)
    pts = []
    k = 0
    while L_A + (q + k) * PB <= L_E + 1e-9:
        pts.append(T1 + (L_A + (q + k) * PB) * DIR)
        k += 1
    return th1, th2, pts


def build_body(name, g, centre, theta0, contacts, h):
    """Mesh one gear (Gmsh OCC, all-quad, extruded to one hex layer).
    Returns nodes (N x 3), hexes (M x 8, 0-based), bore node ids, drive-flank
    faces of the teeth near the contacts [(elem, face)]."""
    import gmsh

    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.model.add(name)
    occ = gmsh.model.occ
    prof = profile(g)
    cx, cy = centre

    def pt(r, ang):
        return occ.addPoint(cx + r * math.cos(ang), cy + r * math.sin(ang), 0.0)

    # outline: per tooth k a tip arc, then one spline over the tooth space that
    # follows the ccw (drive) flank of tooth k down, the root circle, and the cw
    # flank of tooth k + 1 up (no short root-arc curve to pinch the mesh)
    tooth_angle = 2 * math.pi / g.z
    c = occ.addPoint(cx, cy, 0.0)
    tips = []
    for k in range(g.z):
        tc = theta0 + k * tooth_angle
        tips.append((pt(prof[-1][0], tc - prof[-1][1]), pt(prof[-1][0], tc + prof[-1][1])))
    curves, spaces = [], []
    for k in range(g.z):
        tc = theta0 + k * tooth_angle
        tn = tc + tooth_angle
        curves.append(occ.addCircleArc(tips[k][0], c, tips[k][1]))
        a0, a1 = tc + prof[0][1], tn - prof[0][1]
        inner = [pt(r, tc + p) for r, p in reversed(prof[:-1])][1:]
        inner += [pt(g.rf, a) for a in np.linspace(a0, a1, 5)[1:-1]]
        inner += [pt(r, tn - p) for r, p in prof[1:-1]]
        s = occ.addSpline([tips[k][1]] + inner + [tips[(k + 1) % g.z][0]])
        curves.append(s)
        spaces.append((k, s, tc))
    outer = occ.addCurveLoop(curves)
    bore = occ.addCurveLoop([occ.addCircle(cx, cy, 0.0, BORE[0] if g is G1 else BORE[1])])
    surf = occ.addPlaneSurface([outer, bore])
    occ.synchronize()
    # sizes: fine at the contact points, graded to the teeth near the mesh zone, coarse elsewhere
    f = gmsh.model.mesh.field
    fields = []
    pitch = T1 + (L_TOT * G1.rb / (G1.rb + G2.rb)) * DIR
    # fine at the contact points and where pairs enter (A) and leave (E)
    for (x, y) in list(contacts) + [tuple(T1 + L_A * DIR), tuple(T1 + L_E * DIR)]:
        fid = f.add("MathEval")
        f.setString(fid, "F", f"{h['contact']} + {h['grade']}*Sqrt((x-({x}))^2+(y-({y}))^2)")
        fields.append(fid)
    fid = f.add("MathEval")
    f.setString(fid, "F", f"{h['zone']} + 0.15*Sqrt((x-({pitch[0]}))^2+(y-({pitch[1]}))^2)")
    fields.append(fid)
    fid = f.add("MathEval")  # coarser with depth below the root circle
    u = f"({g.rf - 2 * M} - Sqrt((x-({cx}))^2+(y-({cy}))^2))"
    f.setString(fid, "F", f"{h['far']} + 0.25*({u} + Abs({u}))")
    fields.append(fid)
    fid = f.add("MathEval")  # never coarser than 1/8 of the radius (the body's torsion)
    f.setString(fid, "F", f"0.125*Sqrt((x-({cx}))^2+(y-({cy}))^2)")
    fields.append(fid)
    fmin = f.add("Min")
    f.setNumbers(fmin, "FieldsList", fields)
    f.setAsBackgroundMesh(fmin)
    for opt, v in [("Mesh.MeshSizeExtendFromBoundary", 0), ("Mesh.MeshSizeFromPoints", 0),
                   ("Mesh.MeshSizeFromCurvature", 0), ("Mesh.Algorithm", 8),
                   ("Mesh.RecombineAll", 1), ("Mesh.RecombinationAlgorithm", 1),
                   ("Mesh.SubdivisionAlgorithm", 1)]:
        gmsh.option.setNumber(opt, v)
    gmsh.model.mesh.generate(2)
    # collect the 2D mesh, extrude by hand (one layer, z = 0 and z = t)
    ntags, xyz, _ = gmsh.model.mesh.getNodes(2, surf, includeBoundary=True)
    xyz = np.array(xyz).reshape(-1, 3)
    index = {int(t): i for i, t in enumerate(ntags)}
    etypes, etags, enodes = gmsh.model.mesh.getElements(2, surf)
    quads = None
    for et, en in zip(etypes, enodes):
        nm = gmsh.model.mesh.getElementProperties(et)[0]
        if not nm.startswith("Quadrilateral 4"):
            sys.exit(f"{name}: Gmsh left non-quad elements ({nm}); the mesh needs all quads")
        quads = np.array([index[int(t)] for t in en]).reshape(-1, 4)
    # orient counter-clockwise
    for e in range(len(quads)):
        p = xyz[quads[e], :2]
        area = 0.5 * sum(p[i, 0] * p[(i + 1) % 4, 1] - p[(i + 1) % 4, 0] * p[i, 1] for i in range(4))
        if area < 0:
            quads[e] = quads[e][::-1]
    # nodes on the bore and on drive flanks near the contacts
    def curve_nodes(ctag):
        t, _, _ = gmsh.model.mesh.getNodes(1, ctag, includeBoundary=True)
        return {index[int(x)] for x in t}
    bore_curves = [abs(ct[1]) for ct in gmsh.model.getBoundary([(2, surf)], oriented=False)
                   if math.hypot(*(np.array(gmsh.model.occ.getCenterOfMass(1, abs(ct[1]))[:2]) - centre)) < 1e-6]
    bore_nodes = set()
    for bc in bore_curves:
        bore_nodes |= curve_nodes(bc)
    flank_nodes = {}  # node -> tooth k whose drive flank it lies on
    for k, s, tc in spaces:
        ids = sorted(curve_nodes(s))
        p = xyz[ids, :2]
        # every space near the mesh zone: a pair about to enter (or just left)
        # comes into contact under load before A (after E)
        if np.hypot(p[:, 0] - pitch[0], p[:, 1] - pitch[1]).min() > 1.6 * PB:
            continue
        # the drive side of the space: tooth k's ccw flank, down to mid-space
        ang = np.arctan2(p[:, 1] - cy, p[:, 0] - cx) - tc
        ang = (ang + math.pi) % (2 * math.pi) - math.pi
        flank_nodes.update({i: k for i, a in zip(ids, ang) if 0.0 < a < 0.5 * tooth_angle})
    gmsh.finalize()
    n2 = len(xyz)
    nodes = np.vstack([xyz, xyz + np.array([0, 0, T_SLAB])])
    hexes = np.hstack([quads, quads + n2])
    faces = []
    for e, qd in enumerate(quads):
        for i in range(4):
            a, b = qd[i], qd[(i + 1) % 4]
            if a in flank_nodes and flank_nodes.get(b) == flank_nodes[a]:
                # C3D8 side faces: S3 (1-5-6-2), S4 (2-6-7-3), S5 (3-7-8-4), S6 (4-8-5-1)
                faces.append((e, 3 + i, flank_nodes[a]))
    bore = sorted(bore_nodes) + [i + n2 for i in sorted(bore_nodes)]
    return nodes, hexes, bore, faces


def deck(bodies, e, nu, theta_max, k_pen):
    (n1, h1, b1, f1), (n2, h2, b2, f2) = bodies
    off_n = len(n1)
    off_e = len(h1)
    lines = ["*NODE"]
    for i, p in enumerate(np.vstack([n1, n2])):
        lines.append(f"{i + 1},{p[0]:.9f},{p[1]:.9f},{p[2]:.9f}")
    ref, rot = len(n1) + len(n2) + 1, len(n1) + len(n2) + 2
    lines += [f"{ref},0,0,0", f"{rot},0,0,0"]
    lines.append("*ELEMENT, TYPE=C3D8I, ELSET=PINION")
    for i, hx in enumerate(h1):
        lines.append(f"{i + 1}," + ",".join(str(v + 1) for v in hx))
    lines.append("*ELEMENT, TYPE=C3D8I, ELSET=GEAR")
    for i, hx in enumerate(h2):
        lines.append(f"{off_e + i + 1}," + ",".join(str(v + off_n + 1) for v in hx))

    def nset(name, ids):
        out = [f"*NSET, NSET={name}"]
        ids = list(ids)
        for i in range(0, len(ids), 12):
            out.append(",".join(str(v) for v in ids[i:i + 12]))
        return out

    pb = set(v + 1 for v in b1)
    lines += nset("PBORE", sorted(pb))
    lines += nset("GBORE", [v + off_n + 1 for v in b2])
    lines += nset("PFREE", [i + 1 for i in range(len(n1)) if i + 1 not in pb])
    lines += nset("GALL", [i + off_n + 1 for i in range(len(n2))])
    lines += nset("NROT", [rot])
    # rings below the teeth (r 20 mm on the pinion, 118 mm on the gear, z = 0): their
    # mean rotation splits the body's torsion from the teeth
    r1 = np.hypot(n1[:, 0], n1[:, 1])
    r2 = np.hypot(n2[:, 0] - A_CD, n2[:, 1])
    lines += nset("PRING", [i + 1 for i in np.where((np.abs(r1 - RING[0]) < 0.4) & (n1[:, 2] == 0))[0]])
    lines += nset("GRING", [i + off_n + 1 for i in np.where((np.abs(r2 - RING[1]) < 1.0) & (n2[:, 2] == 0))[0]])
    lines.append("*SURFACE, NAME=PFLANK, TYPE=ELEMENT")
    lines += [f"{el + 1},S{fc}" for el, fc, _ in f1]
    lines.append("*SURFACE, NAME=GFLANK, TYPE=ELEMENT")
    lines += [f"{off_e + el + 1},S{fc}" for el, fc, _ in f2]
    lines += ["*MATERIAL, NAME=STEEL", "*ELASTIC", f"{e:.6e}, {nu:.9f}",
              "*SOLID SECTION, ELSET=PINION, MATERIAL=STEEL",
              "*SOLID SECTION, ELSET=GEAR, MATERIAL=STEEL",
              f"*RIGID BODY, NSET=PBORE, REF NODE={ref}, ROT NODE={rot}",
              "*SURFACE INTERACTION, NAME=SI", "*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=LINEAR",
              f"{k_pen:.6e}, 1e-3, 1e-4",
              ]
    # both ways: a corner of either gear can only enter the other's flank as a
    # slave (before A the gear's tip corner, after E the pinion's)
    for pair in ("PFLANK, GFLANK", "GFLANK, PFLANK"):
        lines += ["*CONTACT PAIR, INTERACTION=SI, TYPE=SURFACE TO SURFACE", pair]
    lines += [
              "*BOUNDARY", "PFREE,3,3", "GALL,3,3", "GBORE,1,2", f"{ref},1,3", f"{rot},1,2",
              "*STEP, INC=200", "*STATIC", "0.25, 1.0, 1e-5, 0.25",
              "*BOUNDARY", f"{rot},3,3,{theta_max:.9e}",
              "*NODE PRINT, NSET=NROT, FREQUENCY=1", "RF",
              "*NODE PRINT, NSET=PRING, FREQUENCY=1", "U",
              "*NODE PRINT, NSET=GRING, FREQUENCY=1", "U", "*END STEP", ""]
    return "\n".join(lines)


def moments(dat):
    """(time, M_z) pairs of the rotation node, every increment [N mm]."""
    txt = open(dat).read()
    out = []
    for m in re.finditer(r"forces \(fx,fy,fz\) for set NROT and time\s+(\S+)\s*\n\s*\n\s*\d+\s+(\S+)\s+(\S+)\s+(\S+)", txt):
        out.append((float(m.group(1)), float(m.group(4))))
    return out


def ring_rotations(dat, inp_nodes, name, centre):
    """Mean rotation of a ring of nodes at every increment [rad]: the zeroth
    Fourier term of u_theta / r around the ring, each node weighted by the arc it
    stands for (the mesh is finer near the contact). Below the teeth the body is an
    annulus, whose zeroth term is set by the torque alone (the closed form is in
    the JSON beside it)."""
    txt = open(dat).read()
    out = []
    pat = r"displacements \(vx,vy,vz\) for set " + name + r" and time\s+(\S+)\s*\n\s*\n((?:\s*\d+\s+\S+\s+\S+\s+\S+\s*\n)+)"
    for m in re.finditer(pat, txt):
        rows = []
        for line in m.group(2).strip().splitlines():
            p = line.split()
            x, y = inp_nodes[int(p[0]) - 1][:2] - centre
            ux, uy = float(p[1]), float(p[2])
            rows.append((math.atan2(y, x), (x * uy - y * ux) / (x * x + y * y)))
        rows.sort()
        ang = np.array([r[0] for r in rows])
        rot = np.array([r[1] for r in rows])
        gaps = np.diff(np.concatenate([ang, [ang[0] + 2 * math.pi]]))
        w = 0.5 * (gaps + np.roll(gaps, 1))
        out.append(float(np.sum(w * rot) / np.sum(w)))
    return out


def solve_position(q, h, e, nu, k_pen, workdir, theta_max=1.1e-3):
    th1, th2, contacts = placement(q)
    c2 = np.array([A_CD, 0.0])
    body1 = build_body("pinion", G1, np.array([0.0, 0.0]), th1, contacts, h)
    body2 = build_body("gear", G2, c2, th2, contacts, h)
    target = TORQUE_NMM * T_SLAB / B
    for attempt in range(3):
        inp = os.path.join(workdir, "run.inp")
        with open(inp, "w") as fh:
            fh.write(deck((body1, body2), e, nu, theta_max, k_pen))
        t0 = time.time()
        r = subprocess.run(["ccx", "-i", "run"], cwd=workdir, capture_output=True, text=True,
                           env=dict(os.environ, OMP_NUM_THREADS="1"))
        wall = time.time() - t0
        if r.returncode != 0 or "ERROR" in r.stdout:
            sys.exit(f"ccx failed at q = {q}:\n{r.stdout[-3000:]}")
        ms = moments(os.path.join(workdir, "run.dat"))
        tq = [(t * theta_max, abs(mz)) for t, mz in ms]
        if tq and tq[-1][1] >= target:
            break
        theta_max *= 1.6
    else:
        sys.exit(f"q = {q}: the torque never reached 250 N m")
    th = [0.0] + [a for a, _ in tq]
    mm = [0.0] + [b for _, b in tq]
    theta = float(np.interp(target, mm, th))
    allnodes = np.vstack([body1[0], body2[0]])
    dat = os.path.join(workdir, "run.dat")
    rp = [0.0] + ring_rotations(dat, allnodes, "PRING", np.array([0.0, 0.0]))
    rg = [0.0] + ring_rotations(dat, allnodes, "GRING", c2)
    ring = {}
    if len(rp) == len(mm) and len(rg) == len(mm):
        ring = {"pinion_body_m": G1.rb * (theta - float(np.interp(target, mm, rp))) * 1e-3,
                "gear_body_m": G2.rb * abs(float(np.interp(target, mm, rg))) * 1e-3}
    return {
        "q": q,
        "contacts": len(contacts),
        "theta_rad": theta,
        "ste_m": G1.rb * theta * 1e-3,
        "curve": [[a, b * B / T_SLAB * 1e-3] for a, b in zip(th, mm)],  # (rad, N m)
        "nodes": int(len(body1[0]) + len(body2[0])),
        "ccx_wall_s": round(wall, 1),
        "body_torsion_to_rings": ring,
    }


def run_task(task, h, k_pen):
    label, e, nu, q = task
    if label == "refined_mesh":
        h = {k: 0.6 * v for k, v in h.items()}
    if label == "half_penalty":
        k_pen = 0.5 * k_pen
    with tempfile.TemporaryDirectory() as wd:
        return label, solve_position(q, h, e, nu, k_pen, wd)


def annulus_torsion_m(torque_nmm, r_in, r_ring, rb):
    """Closed form: an annulus clamped at r_in under a torque T turns at r by
    T / (4 pi G b) (1 / r_in^2 - 1 / r^2) (plane elasticity, G = E / (2 (1 + nu)),
    the same in plane stress and plane strain); times r_b along the line of
    action [m]."""
    g = E / (2 * (1 + NU))
    return rb * torque_nmm / (4 * math.pi * g * B) * (1 / r_in ** 2 - 1 / r_ring ** 2) * 1e-3


def flank_polyline(g, centre, tooth_angle, n=4000):
    """Drive (counter-clockwise) flank of one tooth, root to tip, as points [mm]."""
    rs = np.linspace(g.rf, g.ra, n)
    a = np.array([tooth_angle + g.psi(r) for r in rs])
    return np.c_[centre[0] + rs * np.cos(a), centre[1] + rs * np.sin(a)]


def point_polyline_distance(p, poly):
    a, b = poly[:-1], poly[1:]
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.einsum("ij,ij->i", ab, ab), 0, 1)
    d = a + t[:, None] * ab - p
    return float(np.sqrt(np.einsum("ij,ij->i", d, d)).min())


def rigid_separations():
    """Gap [m] of the tooth pair before A (gear tip corner to the pinion flank) and
    after E (pinion tip corner to the gear flank), both gears in their kinematic
    positions: the shortest distance from the corner to the mating flank, a second
    method beside gearflex's angle formula."""
    c2 = np.array([A_CD, 0.0])
    out = []
    for s in list(np.linspace(-0.6, -0.05, 12)) + list((L_E - L_A) + np.linspace(0.05, 0.6, 12)):
        L = L_A + s
        th1 = -ALPHA + L / G1.rb - G1.psi_p - inv(ALPHA)
        th2 = math.pi - ALPHA + (L_TOT - L) / G2.rb - G2.psi_p - inv(ALPHA)
        if s < 0:
            a = th2 + G2.psi(G2.ra)
            p = c2 + G2.ra * np.array([math.cos(a), math.sin(a)])
            d = point_polyline_distance(p, flank_polyline(G1, np.zeros(2), th1))
        else:
            a = th1 + G1.psi(G1.ra)
            p = G1.ra * np.array([math.cos(a), math.sin(a)])
            d = point_polyline_distance(p, flank_polyline(G2, c2, th2))
        out.append([s * 1e-3, d * 1e-3])
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="two positions, coarse mesh (a smoke run)")
    ap.add_argument("--positions", type=int, default=12)
    ap.add_argument("--out", default=OUT)
    ap.add_argument("--jobs", type=int, default=2, help="CalculiX runs at once")
    args = ap.parse_args()
    # target sizes before Gmsh's quad subdivision (the final edges are half)
    h = {"contact": 0.05, "grade": 0.25, "zone": 0.4, "far": 2.0}
    if args.quick:
        h = {"contact": 0.1, "grade": 0.4, "zone": 0.6, "far": 2.0}
    k_pen = 5e7  # N/mm^3
    qs = [i / args.positions for i in range(args.positions)] if not args.quick else [0.0, 0.5]
    # plane-stress constants for the plane-strain solver
    e_ps = E * (1 + 2 * NU) / (1 + NU) ** 2
    nu_ps = NU / (1 + NU)
    result = {
        "source": "make_ste_reference.py: CalculiX + Gmsh FE contact, transverse section",
        "ccx": subprocess.run(["ccx", "-v"], capture_output=True, text=True).stdout.strip().splitlines()[-1],
        "pair": {"module_m": M * 1e-3, "teeth": Z, "pressure_angle_deg": 20.0, "face_width_m": B * 1e-3,
                 "bore_radius_m": [BORE[0] * 1e-3, BORE[1] * 1e-3], "youngs_modulus_pa": E * 1e6,
                 "poisson_ratio": NU, "rack": {"h_a": HA, "h_f": HF, "rho": RHO}},
        "torque_nm": TORQUE_NMM * 1e-3,
        "mesh_sizes_mm": h,
        "penalty_n_per_mm3": k_pen,
        "geometry": {"base_pitch_m": PB * 1e-3, "contact_ratio": (L_E - L_A) / PB,
                     "pinion_form_radius_m": G1.r_form * 1e-3, "gear_form_radius_m": G2.r_form * 1e-3},
    }
    cases = [("plane_strain", E, NU), ("plane_stress", e_ps, nu_ps)]
    tasks = [(label, e, nu, q) for label, e, nu in cases for q in qs]
    # convergence checks at mid-cycle (plane strain): all mesh sizes x 0.6, penalty / 2
    checks = [] if args.quick else [("refined_mesh", E, NU, 0.5), ("half_penalty", E, NU, 0.5)]
    tasks += checks
    t0 = time.time()
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        futs = [pool.submit(run_task, t, h, k_pen) for t in tasks]
        done = []
        for f in futs:
            label, row = f.result()
            print(f"{label} q = {row['q']:.3f}: STE {row['ste_m'] * 1e6:.3f} um, {row['contacts']} pairs, "
                  f"{row['nodes']} nodes, ccx {row['ccx_wall_s']} s (elapsed {time.time() - t0:.0f} s)", flush=True)
            done.append((label, row))
    for label, _, _ in cases:
        rows = [r for l, r in done if l == label]
        ste = [r["ste_m"] for r in rows]
        result[label] = {"positions": rows, "ste_mean_m": float(np.mean(ste)),
                         "ste_peak_to_peak_m": float(max(ste) - min(ste)),
                         "mesh_stiffness_mean_n_per_m": float(np.mean([TORQUE_NMM * 1e-3 / (G1.rb * 1e-3 * s) for s in ste]))}
    result["convergence_q_0_5_plane_strain"] = {
        l: r["ste_m"] for l, r in done if l in ("refined_mesh", "half_penalty")}
    result["wall_s"] = round(time.time() - t0)
    result["ring_radii_m"] = [RING[0] * 1e-3, RING[1] * 1e-3]
    result["closed_form_annulus_m"] = {
        "what": "STE share of the bodies' torsion between bore and ring at 250 N m, closed form",
        "pinion_body_m": annulus_torsion_m(TORQUE_NMM, BORE[0], RING[0], G1.rb),
        "gear_body_m": annulus_torsion_m(TORQUE_NMM * Z[1] / Z[0], BORE[1], RING[1], G2.rb)}
    result["rigid_separation_outside_path"] = {
        "what": "[s, gap]: path coordinate from A [m] (before A < 0, after E > g_alpha), corner-to-flank distance [m]",
        "g_alpha_m": (L_E - L_A) * 1e-3,
        "rows": rigid_separations()}
    with open(args.out, "w") as fh:
        json.dump(result, fh, indent=1)
    print("wrote", args.out)


if __name__ == "__main__":
    main()

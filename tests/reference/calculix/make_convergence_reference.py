#!/usr/bin/env python3
"""CalculiX (ccx 2.20, `apt-get install -y calculix-ccx`) convergence reference for the
built-in seed-004 gear bodies (issue 21 item 2). Run from the repository root:

    python3 tests/reference/calculix/make_convergence_reference.py

For each web (thick, thin) the generator's hex20 body is meshed at three levels of
uniform refinement, (refine, elements around) = (1, 36), (2, 72), (3, 108), i.e. element
size h, h/2, h/3 in every direction, by `gearflex mesh` (so both codes see the same
geometry), and CalculiX (C3D20) computes its free-free natural frequencies. Per
elastic mode, and for the compliance of the gear node O2 (RBE2 on the base circle;
B2_1 clamped, B2_2 held in translation) in ux, uz and rz, Richardson extrapolation of
the three levels, f(h) = f0 + C h^p with p
solved from the three values, gives the converged frequency f0 and the observed order
p. Output: tests/reference/calculix/ccx_convergence.json. The tests never run ccx.
GEARFLEX_NO_BUILD=1 skips the `cargo build` of target/release/gearflex;
GEARFLEX_STATICS_ONLY=1 reruns the statics and keeps the stored frequencies. Cost on a 2-core machine: about 2 min at level 2 and 15 min at level 3 per body.
"""
import json, os, subprocess, sys, tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import make_reference as mr  # noqa: E402  (sh, frequencies, ccx_version, MAT, GF)

LEVELS = [(1, 36), (2, 72), (3, 108)]
ELASTIC = 6  # elastic modes kept (after the six rigid ones)


def level_frequencies(tmp, web, refine, n_theta):
    args = [f"seed004-gear-{web}", "--refine", str(refine), "--n-theta", str(n_theta), "--quiet"]
    f = mr.run_freq(tmp, args, 6 + ELASTIC, f"{web} r{refine} n{n_theta}")
    return f[6:6 + ELASTIC]


def level_statics(tmp, web, refine, n_theta):
    """Compliance of the gear node O2 (RBE2 on the base circle, *RIGID BODY) with the
    bearing node B2_1 (seat_1) clamped and B2_2 (seat_2) held in translation, under
    unit loads at O2: radial ux [m/N], axial uz [m/N], torsion rz [rad/(N m)]."""
    args = [f"seed004-gear-{web}", "--refine", str(refine), "--n-theta", str(n_theta), "--quiet"]
    mr.sh(mr.GF + ["mesh"] + args + ["--out", os.path.join(tmp, "m.inp")], tmp)
    n = mr.nodes_count(os.path.join(tmp, "m.inp"))
    r1, r1r, r2, r2r, r3, r3r = (n + k for k in range(1, 7))
    deck = "*INCLUDE, INPUT=m.inp\n"
    deck += mr.rigid(tmp, "seat_1", r1, r1r, (0, 0, -0.095))
    deck += mr.rigid(tmp, "seat_2", r2, r2r, (0, 0, 0.095))
    deck += mr.rigid(tmp, "base_circle", r3, r3r, (0, 0, 0.0))
    deck += f"*NSET, NSET=NREFS\n{r3}, {r3r}\n"
    deck += mr.MAT + f"*BOUNDARY\n{r1}, 1, 3\n{r1r}, 1, 3\n{r2}, 1, 3\n"
    loads = [(r3, 1), (r3, 3), (r3r, 3)]
    flex = mr.static_flexibility(tmp, deck, loads)
    c = [flex[i][i] for i in range(3)]
    print(web, f"r{refine} n{n_theta}", "compliance ux, uz, rz", ["%.5e" % x for x in c])
    return c


def richardson(q):
    """f(h) = f0 + C h^p from values at h, h/2, h/3: p by bisection on
    (q1 - q2) / (q2 - q3) = (1 - 2^-p) / (2^-p - 3^-p), then f0."""
    q1, q2, q3 = q
    if q2 == q3 or (q1 - q2) / (q2 - q3) <= 0:
        return None, None
    target = (q1 - q2) / (q2 - q3)
    g = lambda p: (1 - 2 ** -p) / (2 ** -p - 3 ** -p) - target
    lo, hi = 0.05, 12.0
    if g(lo) * g(hi) > 0:
        return None, None
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if g(lo) * g(mid) <= 0:
            hi = mid
        else:
            lo = mid
    p = 0.5 * (lo + hi)
    c = (q2 - q3) / (2 ** -p - 3 ** -p)
    return q3 - c * 3 ** -p, p


def main():
    if not os.environ.get("GEARFLEX_NO_BUILD"):
        mr.sh(["cargo", "build", "--release", "--quiet"], mr.ROOT)
    only = os.environ.get("GEARFLEX_STATICS_ONLY")
    out = {"producer": mr.ccx_version(), "material": {"E_pa": 200e9, "nu": 0.3, "rho_kg_m3": 7800.0},
           "script": "tests/reference/calculix/make_convergence_reference.py",
           "levels": [{"refine": r, "n_theta": n} for r, n in LEVELS], "webs": {}}
    with tempfile.TemporaryDirectory() as tmp:
        for web in ["thick", "thin"]:
            if only:
                # statics only: the frequencies from the stored file
                prev = json.load(open(os.path.join(HERE, "ccx_convergence.json")))
                per_level = prev["webs"][web]["free_elastic_hz"]
            else:
                per_level = [level_frequencies(tmp, web, r, n) for r, n in LEVELS]
            conv, order = [], []
            for k in range(ELASTIC):
                f0, p = richardson([lv[k] for lv in per_level])
                conv.append(f0)
                order.append(p)
            statics = [level_statics(tmp, web, r, n) for r, n in LEVELS]
            c_conv, c_order = [], []
            for k in range(3):
                c0, p = richardson([lv[k] for lv in statics])
                c_conv.append(c0)
                c_order.append(p)
            out["webs"][web] = {"free_elastic_hz": per_level, "extrapolated_hz": conv, "observed_order": order,
                                "o2_compliance": statics, "o2_compliance_extrapolated": c_conv,
                                "o2_compliance_order": c_order}
            print(web, "extrapolated", conv, "order", order, "compliance", c_conv, c_order)
    json.dump(out, open(os.path.join(HERE, "ccx_convergence.json"), "w"), indent=1)


if __name__ == "__main__":
    main()

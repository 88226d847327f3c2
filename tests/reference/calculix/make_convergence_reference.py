#!/usr/bin/env python3
"""CalculiX (ccx 2.20, `apt-get install -y calculix-ccx`) convergence reference for the
built-in seed-004 gear bodies (issue 21 item 2). Run from the repository root:

    python3 tests/reference/calculix/make_convergence_reference.py

For each web (thick, thin) the generator's hex20 body is meshed at three levels of
uniform refinement, (refine, elements around) = (1, 36), (2, 72), (3, 108), i.e. element
size h, h/2, h/3 in every direction, by `gearflex mesh` (so both codes see the same
geometry), and CalculiX (C3D20) computes its free-free natural frequencies. Per
elastic mode, Richardson extrapolation of the three levels, f(h) = f0 + C h^p with p
solved from the three values, gives the converged frequency f0 and the observed order
p. Output: tests/reference/calculix/ccx_convergence.json. The tests never run ccx.
GEARFLEX_NO_BUILD=1 skips the `cargo build` of target/release/gearflex. Cost on a 2-core machine: about 2 min at level 2 and 15 min at level 3 per body.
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
    out = {"producer": mr.ccx_version(), "material": {"E_pa": 200e9, "nu": 0.3, "rho_kg_m3": 7800.0},
           "script": "tests/reference/calculix/make_convergence_reference.py",
           "levels": [{"refine": r, "n_theta": n} for r, n in LEVELS], "webs": {}}
    with tempfile.TemporaryDirectory() as tmp:
        for web in ["thick", "thin"]:
            per_level = [level_frequencies(tmp, web, r, n) for r, n in LEVELS]
            conv, order = [], []
            for k in range(ELASTIC):
                f0, p = richardson([lv[k] for lv in per_level])
                conv.append(f0)
                order.append(p)
            out["webs"][web] = {"free_elastic_hz": per_level, "extrapolated_hz": conv, "observed_order": order}
            print(web, "extrapolated", conv, "order", order)
    json.dump(out, open(os.path.join(HERE, "ccx_convergence.json"), "w"), indent=1)


if __name__ == "__main__":
    main()

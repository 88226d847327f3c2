"""Reference natural frequencies of the seed-004 pinion shaft from ROSS.

Shaft: solid, D = 36 mm, L = 200 mm, steel E = 200 GPa, nu = 0.3, rho = 7800 kg/m^3,
20 Timoshenko elements (ROSS ShaftElement: shear and rotary inertia on), free-free
(two bearings of negligible stiffness 1 N/m keep ROSS's solver happy), speed 0.

Run:  pip install ross-rotordynamics "plotly<7"; python3 ross_pinion_shaft.py
Writes ross_pinion_shaft.json next to this script.
"""
import json, os
import numpy as np
import ross as rs

steel = rs.Material(name="steel_seed004", rho=7800.0, E=200e9, Poisson=0.3)
n_el = 20
L = 0.2
shaft = [rs.ShaftElement(L / n_el, idl=0.0, odl=0.036, material=steel,
                         shear_effects=True, rotary_inertia=True, gyroscopic=True)
         for _ in range(n_el)]
bearings = [rs.BearingElement(n=0, kxx=1.0, cxx=0.0, scale_factor=0.1),
            rs.BearingElement(n=n_el, kxx=1.0, cxx=0.0, scale_factor=0.1)]
rotor = rs.Rotor(shaft, [], bearings)
modal = rotor.run_modal(speed=0.0, num_modes=40)
wn = np.sort(np.asarray(modal.wn)) / (2 * np.pi)
out = {
    "producer": f"ROSS {rs.__version__} run_modal(speed=0)",
    "shaft": {"length_m": L, "outer_diameter_m": 0.036, "elements": n_el,
              "E_pa": 200e9, "poisson": 0.3, "rho_kg_m3": 7800.0},
    "ndof_per_node": int(rotor.number_dof),
    "frequencies_hz": [float(f) for f in wn],
}
with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "ross_pinion_shaft.json"), "w") as f:
    json.dump(out, f, indent=1)
print(out["ndof_per_node"], [round(x, 2) for x in wn[:16]])

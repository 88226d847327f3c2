"""Reference TVMS of the seed-004 spur pair from ROSS 2.3 (GearElementTVMS + Mesh:
potential-energy method with Sainsot's fillet foundation and Hertz), an independent
implementation used only to make tests/reference/ross/tvms_seed004.json.

    pip install ross-rotordynamics==2.3.0
    python3 tests/reference/ross/make_tvms_reference.py

Seed-004 pair: 19/100 teeth, m = 2.625 mm, 20 deg, b = 25 mm, steel E = 200 GPa,
nu = 0.3; ROSS's defaults h_a* = 1, clearance 0.25 (h_f* = 1.25); bores 36 mm
(pinion shaft) and 60 mm (gear shaft).

Second pair (tvms_62_62.json): 62/62 teeth, m = 2 mm, 20 deg, b = 20 mm, the same
steel and rack, bores 40 mm (ratio 1: both gears alike, so the two codes' tooth
compliances are compared without a size contrast).

ROSS 2.3 needs plotly < 6 (its theme names `scattermapbox`):
    python3 -m venv /tmp/rossenv && /tmp/rossenv/bin/pip install ross-rotordynamics==2.3.0 "plotly<6"
    /tmp/rossenv/bin/python tests/reference/ross/make_tvms_reference.py
"""
import json
import warnings

import numpy as np
import ross as rs
from ross.gear_element import GearElementTVMS, Mesh

warnings.simplefilter("ignore")
steel = rs.Material(name="seed004_steel", rho=7800.0, E=200e9, Poisson=0.3)


def reference(z1, z2, module, width, bore1, bore2, name):
    common = dict(material=steel, width=width, module=module, pr_angle=np.radians(20.0))
    pinion = GearElementTVMS(n=0, bore_diameter=bore1, n_teeth=z1, **common)
    gear = GearElementTVMS(n=1, bore_diameter=bore2, n_teeth=z2, **common)
    mesh = Mesh(pinion, gear)
    theta, k = mesh.get_stiffness_for_mesh_period(n_mesh_period=1, n_points=2000)
    k = np.asarray(k, dtype=float)
    out = {
        "source": "ROSS %s GearElementTVMS/Mesh.get_stiffness_for_mesh_period" % rs.__version__,
        "pinion_teeth": z1,
        "gear_teeth": z2,
        "module_m": module,
        "pressure_angle_deg": 20.0,
        "face_width_m": width,
        "youngs_modulus_pa": 200e9,
        "poisson_ratio": 0.3,
        "pinion_bore_radius_m": bore1 / 2,
        "gear_bore_radius_m": bore2 / 2,
        "contact_ratio": float(mesh.contact_ratio),
        "mesh_stiffness_mean_n_per_m": float(k.mean()),
        "mesh_stiffness_max_n_per_m": float(k.max()),
        "mesh_stiffness_min_n_per_m": float(k.min()),
        "hertz_stiffness_n_per_m": float(mesh.hertzian_stiffness),
    }
    with open(__file__.replace("make_tvms_reference.py", name), "w") as f:
        json.dump(out, f, indent=2)
    print(name, json.dumps(out, indent=2))


reference(19, 100, 2.625e-3, 0.025, 0.036, 0.060, "tvms_seed004.json")
reference(62, 62, 2.0e-3, 0.020, 0.040, 0.040, "tvms_62_62.json")

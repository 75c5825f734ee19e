"""The same band brute force (band.py) under the planner's robust limits: band 4..78 deg
(S_MIN = delta/tan 78), jaw grown by 0.5 mm + 1 deg * 38.1 mm = 1.165 mm. (The pad is not
shrunk here; it never binds in these searches.) Compares with the bound with those numbers.
Usage: python robust_band.py"""
import numpy as np
import model
model.S_MIN = model.DELTA / np.tan(np.radians(78.0))
model.S_MAX = model.DELTA / np.tan(np.radians(4.0))
grow = 0.5 + np.radians(1.0) * 38.1
model.JAW_LO, model.JAW_HI = -3.0 - grow, model.PAD + 3.0 + grow
import bf, band  # noqa: E402  (bound to the modified constants)

K = 76.2 - model.DELTA
ps = np.arctan(model.S_MIN / K)
rng = np.random.default_rng(11)
for deg in (24.0, 28.0):
    phi = np.radians(deg)
    b = 38.1 * np.cos(phi) - (27.94 + 3.0 + grow)
    if phi > ps:
        b += K * (np.cos(ps) - np.cos(phi)) - model.S_MIN * (np.sin(phi) - np.sin(ps))
    v, ok = band.brute_band(phi, +1, rng, n=300, refine=4)
    print(f"robust {deg:.0f} deg: bound {b:.3f} mm, brute-force max dx {v:.3f} mm (paths ok: {ok})", flush=True)

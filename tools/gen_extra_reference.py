#!/usr/bin/env python3
"""Extra reference values for fracal's tests, computed with mpmath at 50 digits.

Run `python3 tools/gen_extra_reference.py` (needs `pip install mpmath`) to regenerate
`crates/fracal/tests/data/special.json`. The tests only read the JSON; mpmath is not needed to run them.
"""
import json
import os

import mpmath as mp

mp.mp.dps = 50
out = os.path.join(os.path.dirname(__file__), "..", "crates", "fracal", "tests", "data")
os.makedirs(out, exist_ok=True)

xs = [-4.5, -3.3, -2.5, -1.75, -1.25, -0.9, -0.5, -0.1, 1e-3, 0.01, 0.05, 0.2, 0.45, 0.55,
      0.75, 0.999, 0.9999999, 1.0000001, 1.001, 1.25, 1.49, 1.51, 1.75, 1.9, 1.999, 2.0,
      2.001, 2.1, 2.5, 2.75, 3.0, 3.5, 4.25, 5.5, 7.3, 9.9, 10.0, 12.5, 15.2, 19.99, 20.0,
      20.01, 25.5, 33.3, 50.0, 77.7, 100.0, 133.3, 150.5, 170.5]
gamma = []
for x in xs:
    xm = mp.mpf(x)
    g = mp.gamma(xm)
    lg = mp.log(abs(g))
    gamma.append({"x": x, "gamma": mp.nstr(g, 30), "gamma_f64": float(g),
                  "ln_abs_gamma": mp.nstr(lg, 30), "ln_abs_gamma_f64": float(lg)})

# Grünwald–Letnikov weights w_k = (-1)^k binom(nu, k) at large k.
gl = []
for nu in [-0.9, -0.6, -0.3, -0.1, 0.1, 0.3, 0.5, 0.6, 0.9, 1.5]:
    for k in [1, 2, 7, 63, 64, 65, 100, 1000, 12345, 10**5, 10**6, 10**7]:
        w = mp.gamma(k - mp.mpf(nu)) / (mp.gamma(-mp.mpf(nu)) * mp.gamma(k + 1))
        gl.append({"order": nu, "k": k, "w": mp.nstr(w, 30), "w_f64": float(w)})

json.dump({"generator": "tools/gen_extra_reference.py, mpmath %s at 50 digits" % mp.__version__,
           "gamma": gamma, "gl_weights": gl},
          open(os.path.join(out, "special.json"), "w"), indent=1)
print("wrote", os.path.join(out, "special.json"))

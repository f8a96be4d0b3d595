#!/usr/bin/python3
"""Copy a one-channel measurement file, adding /samples/sigma that makes the
brdf-coscos-soft least-squares rows weighted by a function of the pair alone:
row factor 1 for max(theta_i, theta_o) <= T, W beyond (docs/HALFDIFF_SKIN.md).

  /usr/bin/python3 tools/horizon_sigma.py IN.h5 OUT.h5 W T_DEG

A study device, not a user feature: `fit` divides 1 / sigma by the soft
target's factor s(theta_i) s(theta_o), s(t) = sqrt(cos^2 t + 0.02^2)
(fit_target.cpp), so sigma = s0 / (w s(theta_i) s(theta_o)) gives row weights
w / s0 on y = f s s. s0 = 0.01 median |y| puts sigma_y at the 1 % noise level
of the study's data, so covariances stay of the right size inside T. The
weight is symmetric in (i, o): every model fitted with it stays exactly
reciprocal. Any other target sees different row weights.
"""
import shutil
import sys

import h5py
import numpy as np

EPS = 0.02  # the soft target's epsilon (model.h, brdf-coscos-soft)


def main():
    if len(sys.argv) != 5:
        sys.exit("usage: horizon_sigma.py IN.h5 OUT.h5 W T_DEG")
    src, dst, w_out, t_deg = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
    if not w_out > 0:
        sys.exit("horizon_sigma.py: W must be > 0 (got %s)" % sys.argv[3])
    with h5py.File(src, "r") as f:
        s = f["samples"]
        if "sigma" in s:
            sys.exit("horizon_sigma.py: %s already has /samples/sigma" % src)
        ti, to = s["theta_i"][:], s["theta_o"][:]
        v = s["value"][:]
    if v.ndim != 2 or v.shape[1] != 1:
        sys.exit("horizon_sigma.py: %s: one channel expected, /samples/value has shape %s" % (src, v.shape))
    mult = np.sqrt(np.cos(ti) ** 2 + EPS ** 2) * np.sqrt(np.cos(to) ** 2 + EPS ** 2)
    s0 = 0.01 * np.median(np.abs(v[:, 0] * mult))
    w = np.where(np.maximum(ti, to) <= np.radians(t_deg), 1.0, w_out)
    tmp = dst + ".tmp"  # written whole, then renamed: no partial output
    shutil.copy(src, tmp)
    with h5py.File(tmp, "r+") as f:
        f["samples"].create_dataset("sigma", data=s0 / (w * mult))
    shutil.move(tmp, dst)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Directional albedo of a model file at given incidences (degrees).

    PYTHONPATH=build/python python3 tools/model_albedo.py MODEL.h5 THETA_DEG ...

a(theta_i) = int f(u_i, u_o) cos theta_o d omega_o at phi_i = 0 (channel 0),
by a 64 (Gauss-Legendre in cos theta_o) x 2048 (midpoint in phi_o) rule
(fine enough where both directions graze and face each other: within ~1e-4
of 4096 azimuths on a sharp lobe, plausibility_set.cpp), on
the model as `hshfit eval` evaluates it (the hshfit Python module). Prints
the values separated by " / ".
"""
import sys

import numpy as np

import hshfit


def albedo(model, theta_i_deg):
    x, w = np.polynomial.legendre.leggauss(64)
    mu, wm = 0.5 * (x + 1), 0.5 * w
    nphi = 2048
    phi = (np.arange(nphi) + 0.5) * 2 * np.pi / nphi
    MU, PH = np.meshgrid(mu, phi, indexing="ij")
    W = (wm[:, None] * np.full(nphi, 2 * np.pi / nphi)[None, :]).ravel()
    to, po, co = np.arccos(MU).ravel(), PH.ravel(), MU.ravel()
    ti = np.full_like(to, np.radians(theta_i_deg))
    f = np.asarray(model.predict(ti, 0 * ti, to, po))
    if f.ndim > 1:
        f = f[:, 0]
    return float(np.sum(W * co * f))


def main():
    if len(sys.argv) < 3:
        sys.exit("usage: model_albedo.py MODEL.h5 THETA_DEG ...")
    model = hshfit.load_model(sys.argv[1])
    print(" / ".join("%.4g" % albedo(model, float(t)) for t in sys.argv[2:]))


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Directional albedo of a model file at given incidences (degrees).

    PYTHONPATH=build/python python3 tools/model_albedo.py MODEL.h5 THETA_DEG ...

a(u_i) = int f(u_i, u_o) cos theta_o d omega_o (channel 0 printed, phi_i =
0), on the model as `hshfit eval` evaluates it (the hshfit Python module), by
48 Gauss-Legendre nodes in cos theta_o times the azimuths of
forward_graded_azimuths. Prints the values separated by " / ".
tools/plausibility_check.py uses the same rule.
"""
import sys

import numpy as np


def forward_graded_azimuths():
    """Offsets from the forward azimuth (phi_i + pi) and weights: 6-point
    Gauss-Legendre panels between the distances pi 3^-k (k = 0..7) and 0, on
    both sides. Where both directions graze and face each other a
    half/difference model turns within a fraction of a degree of azimuth, so
    a uniform rule needs thousands of azimuths there (64 read a sharp lobe's
    albedo at 89.5 degrees as 1.000, 4096 as 1.174); this one (96) is within
    1e-4 of 4096 uniform azimuths. Not the fit's rule (plausibility_set.cpp:
    ratio 2, 8 points)."""
    x, w = np.polynomial.legendre.leggauss(6)
    edges = [np.pi * 3.0 ** -k for k in range(8)] + [0.0]
    off, wt = [], []
    for far, near in zip(edges[:-1], edges[1:]):
        d = near + (far - near) * 0.5 * (x + 1)
        off += list(-d) + list(d)
        wt += list(0.5 * (far - near) * w) * 2
    return np.array(off), np.array(wt)


def albedo(model, theta_i, phi_i=0.0):
    """a(theta_i, phi_i) (radians) per channel, a 1-D array."""
    x, w = np.polynomial.legendre.leggauss(48)
    mu, wm = 0.5 * (x + 1), 0.5 * w  # cos theta_o in (0, 1)
    off, wphi = forward_graded_azimuths()
    to = np.repeat(np.arccos(mu), off.size)
    po = np.tile(np.mod(phi_i + np.pi + off, 2 * np.pi), mu.size)
    wq = np.repeat(wm * mu, off.size) * np.tile(wphi, mu.size)  # d omega = d mu d phi; times cos theta_o
    f = np.asarray(model.predict(np.full(to.size, theta_i), np.full(to.size, phi_i), to, po)).reshape(to.size, -1)
    return (wq[:, None] * f).sum(axis=0)


def main():
    if len(sys.argv) < 3:
        sys.exit("usage: model_albedo.py MODEL.h5 THETA_DEG ...")
    import hshfit  # the Python module (PYTHONPATH=build/python)

    model = hshfit.load_model(sys.argv[1])
    print(" / ".join("%.4g" % albedo(model, np.radians(float(t)))[0] for t in sys.argv[2:]))


if __name__ == "__main__":
    main()

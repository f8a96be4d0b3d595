#!/usr/bin/env python3
"""Physical plausibility of fitted models on an independent dense set (issue 16).

For each model file: f at N random direction pairs (theta uniform in [0, 90)
degrees on both sides, so ~11 % within 10 degrees of the horizon, plus N/5
pairs with both directions within 10 degrees of it; azimuths uniform; numpy
seed fixed), reported as min f, max f and min f / max f; and the directional
albedo a(theta_i) = int f cos theta_o d omega_o at 90 incidences (theta_i up
to 89.5 degrees, phi_i at 8 azimuths), by 48 Gauss-Legendre nodes in
cos theta_o times 96 azimuths graded toward the forward direction
(forward_graded_azimuths). Neither set is the one the fit or its checks use
(fitter/src/internal/plausibility_set.h).

Usage: PYTHONPATH=build/python tools/plausibility_check.py MODEL.h5 [...] [--n 400000]
Prints one markdown row per model.
"""
import argparse
import sys

import numpy as np


def independent_pairs(n, seed=2016):
    rng = np.random.default_rng(seed)
    ng = n // 5
    ti = np.concatenate([rng.uniform(0, np.pi / 2, n), rng.uniform(np.radians(80), np.pi / 2, ng)])
    to = np.concatenate([rng.uniform(0, np.pi / 2, n), rng.uniform(np.radians(80), np.pi / 2, ng)])
    pi = rng.uniform(0, 2 * np.pi, n + ng)
    po = rng.uniform(0, 2 * np.pi, n + ng)
    return ti, pi, to, po


def forward_graded_azimuths():
    """Offsets from the forward azimuth (phi_i + pi) and weights: 6-point
    Gauss-Legendre panels between the distances pi 3^-k (k = 0..7) and 0, on
    both sides. Where both directions graze and face each other a
    half/difference model turns within a fraction of a degree of azimuth, so
    a uniform rule needs thousands of azimuths there (64 read a sharp lobe's
    albedo at 89.5 degrees as 1.000, 4096 as 1.174); this one (96) is within 1e-4 of 4096
    uniform azimuths. Not the fit's rule (plausibility_set.cpp: ratio 2, 8
    points)."""
    x, w = np.polynomial.legendre.leggauss(6)
    edges = [np.pi * 3.0 ** -k for k in range(8)] + [0.0]
    off, wt = [], []
    for far, near in zip(edges[:-1], edges[1:]):
        d = near + (far - near) * 0.5 * (x + 1)
        off += list(-d) + list(d)
        wt += list(0.5 * (far - near) * w) * 2
    return np.array(off), np.array(wt)


def albedo_max(model):
    x, w = np.polynomial.legendre.leggauss(48)
    mu = 0.5 * (x + 1)  # cos theta_o in (0, 1)
    wm = 0.5 * w
    off, wphi = forward_graded_azimuths()
    to = np.repeat(np.arccos(mu), off.size)
    wq = np.repeat(wm * mu, off.size) * np.tile(wphi, mu.size)  # d omega = d mu d phi; times cos theta_o
    best = -np.inf
    for t in np.radians(np.linspace(0, 89.5, 90)):
        for a in np.linspace(0, 2 * np.pi, 9)[:-1]:
            po = np.tile(np.mod(a + np.pi + off, 2 * np.pi), mu.size)
            f = np.asarray(model.predict(np.full(to.size, t), np.full(to.size, a), to, po))
            f = f.reshape(to.size, -1)
            best = max(best, float((wq[:, None] * f).sum(axis=0).max()))
    return best


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("models", nargs="+")
    ap.add_argument("--n", type=int, default=400000)
    args = ap.parse_args(argv)
    import hshfit  # the Python module (PYTHONPATH=build/python)

    ti, pi, to, po = independent_pairs(args.n)
    print("| model | pairs | min f | max f | min / max | albedo max |")
    print("| --- | --- | --- | --- | --- | --- |")
    for path in args.models:
        m = hshfit.load_model(path)
        f = np.asarray(m.predict(ti, pi, to, po))
        print(f"| {path} | {ti.size} | {f.min():.4g} | {f.max():.4g} | {f.min() / f.max():.3g} | {albedo_max(m):.4f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())

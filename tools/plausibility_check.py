#!/usr/bin/env python3
"""Physical plausibility of fitted models on an independent dense set (issue 16).

For each model file: f at N random direction pairs (theta uniform in [0, 90)
degrees on both sides, so ~11 % within 10 degrees of the horizon, plus N/5
pairs with both directions within 10 degrees of it; azimuths uniform; numpy
seed fixed), reported as min f, max f and min f / max f; and the directional
albedo a(theta_i) = int f cos theta_o d omega_o at 90 incidences (theta_i up
to 89.5 degrees, phi_i = 0 and 8 more azimuths), by a 48 x 96 Gauss-Legendre x
uniform product rule. Neither set is the one the fit or its checks use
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


def albedo_max(model):
    x, w = np.polynomial.legendre.leggauss(48)
    mu = 0.5 * (x + 1)  # cos theta_o in (0, 1)
    wm = 0.5 * w
    phis = 2 * np.pi * (np.arange(96) + 0.5) / 96
    to = np.repeat(np.arccos(mu), 96)
    po = np.tile(phis, 48)
    wq = np.repeat(wm * mu, 96) * (2 * np.pi / 96)  # d omega = d mu d phi; times cos theta_o
    best = -np.inf
    for t in np.radians(np.linspace(0, 89.5, 90)):
        for a in np.linspace(0, 2 * np.pi, 9)[:-1]:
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

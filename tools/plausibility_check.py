#!/usr/bin/env python3
"""Physical plausibility of fitted models on an independent dense set (issue 16).

For each model file: f at N random direction pairs (theta uniform in [0, 90)
degrees on both sides, so ~11 % within 10 degrees of the horizon, plus N/5
pairs with both directions within 10 degrees of it; azimuths uniform; numpy
seed fixed), reported as min f, max f and min f / max f; and the directional
albedo a(theta_i) = int f cos theta_o d omega_o at 90 incidences (theta_i up
to 89.5 degrees, phi_i at 8 azimuths), by 48 Gauss-Legendre nodes in
cos theta_o times 96 azimuths graded toward the forward direction
(tools/model_albedo.py, forward_graded_azimuths). Neither set is the one the fit or its checks use
(fitter/src/internal/plausibility_set.h).

Usage: PYTHONPATH=build/python tools/plausibility_check.py MODEL.h5 [...] [--n 400000]
Prints one markdown row per model.
"""
import argparse
import sys

import numpy as np

import model_albedo  # tools/model_albedo.py, beside this file


def independent_pairs(n, seed=2016):
    rng = np.random.default_rng(seed)
    ng = n // 5
    ti = np.concatenate([rng.uniform(0, np.pi / 2, n), rng.uniform(np.radians(80), np.pi / 2, ng)])
    to = np.concatenate([rng.uniform(0, np.pi / 2, n), rng.uniform(np.radians(80), np.pi / 2, ng)])
    pi = rng.uniform(0, 2 * np.pi, n + ng)
    po = rng.uniform(0, 2 * np.pi, n + ng)
    return ti, pi, to, po


def albedo_max(model):
    return max(float(model_albedo.albedo(model, t, a).max())
               for t in np.radians(np.linspace(0, 89.5, 90)) for a in np.linspace(0, 2 * np.pi, 9)[:-1])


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

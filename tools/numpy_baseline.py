#!/usr/bin/python3
"""(Debian python3: /usr/bin/python3 with python3-numpy/scipy/h5py.)
The same least-squares fit as `hshfit fit`, done the way a researcher would
with numpy/scipy: the design matrix from scipy's associated Legendre
functions (scipy.special.lpmv includes the Condon-Shortley phase (-1)^m,
which CONVENTIONS.md section 2 excludes, so it is multiplied back out), then
np.linalg.lstsq (SVD-based, LAPACK gelsd) and the normal equations
A.T @ A + scipy.linalg.cho_solve.

Columns follow /model/index of an hshfit model file, so the coefficients can
be compared one to one. Timings: read (h5py), design, lstsq, normal
equations; wall-clock, in this process.

Usage: tools/numpy_baseline.py MEASUREMENTS.h5 MODEL.h5 [--skip-lstsq] [--json]
  MODEL.h5: an hshfit model of basis helmholtz-hsh or isotropic-hsh (it gives
  the basis, order and column order; its coefficients are the comparison).
"""
import argparse
import json
import math
import sys
import time

import h5py
import numpy as np
import scipy.linalg
from scipy.special import gammaln, lpmv


def t_nm(n, m, theta):
    """T_n^m(theta) = N_n^m P_n^m(2 cos theta - 1), no Condon-Shortley phase."""
    norm = math.exp(0.5 * (math.log((2 * n + 1) / (2 * math.pi)) + gammaln(n - m + 1) - gammaln(n + m + 1)))
    return norm * (-1.0) ** m * lpmv(m, n, 2.0 * np.cos(theta) - 1.0)


def phi_m(m, phi):
    if m > 0:
        return math.sqrt(2.0) * np.cos(m * phi)
    if m < 0:
        return (-1.0) ** m * math.sqrt(2.0) * np.sin(-m * phi)
    return np.ones_like(phi)


def design(basis, index, ti, pi, to, po):
    S, P = ti.size, len(index)
    A = np.empty((S, P))
    if basis == "isotropic-hsh":
        dphi = po - pi
        T = {}
        for n, m, p, _ in index:
            for k in (n, p):
                if (k, m) not in T:
                    T[(k, m)] = (t_nm(k, m, ti), t_nm(k, m, to))
        for j, (n, m, p, _) in enumerate(index):
            c = 1.0 if m == 0 else math.sqrt(2.0)
            a_i, a_o = T[(n, m)]
            b_i, b_o = T[(p, m)]
            A[:, j] = c * (a_i * b_o + b_i * a_o) * np.cos(m * dphi) / math.sqrt(2.0 + 2.0 * (n == p))
    elif basis == "helmholtz-hsh":
        H = {}
        for n, m, p, q in index:
            for k, l in ((n, m), (p, q)):
                if (k, l) not in H:
                    H[(k, l)] = (t_nm(k, abs(l), ti) * phi_m(l, pi), t_nm(k, abs(l), to) * phi_m(l, po))
        for j, (n, m, p, q) in enumerate(index):
            a_i, a_o = H[(n, m)]
            b_i, b_o = H[(p, q)]
            same = (n, m) == (p, q)
            A[:, j] = (a_i * b_o + b_i * a_o) / math.sqrt(2.0 + 2.0 * same)
    else:
        sys.exit(f"numpy_baseline: basis {basis} not implemented (helmholtz-hsh, isotropic-hsh)")
    return A


def attr(f, name):
    v = f.attrs[name]
    return v.decode() if isinstance(v, bytes) else (str(v) if not isinstance(v, str) else v)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("measurements")
    ap.add_argument("model")
    ap.add_argument("--skip-lstsq", action="store_true", help="only the normal equations")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    out = {}
    t0 = time.perf_counter()
    with h5py.File(a.measurements, "r") as f:
        s = f["samples"]
        ti, pi, to, po = (np.asarray(s[k], dtype=float) for k in ("theta_i", "phi_i", "theta_o", "phi_o"))
        y = np.asarray(s["value"], dtype=float)
        quantity = attr(f, "quantity") if "quantity" in f.attrs else "brdf"
    if y.ndim == 1:
        y = y[:, None]
    if quantity == "brdf_cos":
        y = y / np.cos(to)[:, None]
    with h5py.File(a.model, "r") as f:
        basis = attr(f, "basis")
        index = [tuple(int(v) for v in row) for row in np.asarray(f["model"]["index"])]
        ref = np.asarray(f["model"]["coefficients"], dtype=float)
    out["read_s"] = time.perf_counter() - t0
    t1 = time.perf_counter()
    A = design(basis, index, ti, pi, to, po)
    out["design_s"] = time.perf_counter() - t1
    out.update(S=int(A.shape[0]), P=int(A.shape[1]), basis=basis)
    if not a.skip_lstsq:
        t2 = time.perf_counter()
        c_l = np.linalg.lstsq(A, y, rcond=None)[0]
        out["lstsq_s"] = time.perf_counter() - t2
        out["lstsq_total_s"] = out["read_s"] + out["design_s"] + out["lstsq_s"]
        out["lstsq_rel_diff_vs_hshfit"] = float(np.linalg.norm(c_l - ref) / np.linalg.norm(ref))
        out["lstsq_rms"] = float(np.sqrt(np.mean((A @ c_l - y) ** 2)))
    t3 = time.perf_counter()
    G = A.T @ A
    c_n = scipy.linalg.cho_solve(scipy.linalg.cho_factor(G), A.T @ y)
    out["normal_s"] = time.perf_counter() - t3
    out["normal_total_s"] = out["read_s"] + out["design_s"] + out["normal_s"]
    out["normal_rel_diff_vs_hshfit"] = float(np.linalg.norm(c_n - ref) / np.linalg.norm(ref))
    out["normal_rms"] = float(np.sqrt(np.mean((A @ c_n - y) ** 2)))
    if a.json:
        print(json.dumps(out))
    else:
        for k, v in out.items():
            print(f"{k:28s} {v}")


if __name__ == "__main__":
    main()

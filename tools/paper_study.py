#!/usr/bin/python3
"""Regenerates docs/PAPER.md and docs/figures/paper_*.png: the seed paper's
claims, one verdict each (issue 20), on the well-defined measures of
CONVENTIONS 5 (issue 7 item 3), the half/difference fit-error curves (issue 9
item 4), the evaluation cost of the bases and the reciprocity filtering.

  tools/paper_study.py [--build BUILD_DIR]            # full run, writes docs/
  tools/paper_study.py --quick [--out-dir DIR] [--exe paper_study] [--hshfit hshfit]
                       [--basis-bench basis_bench]    # seconds, sanity checks only

The numerics are in tools/study/paper_study.cpp (slice fractions e_N,
captured energies E_N, quadrature doubling, Fig. 3 slice). The half/difference
curves and the reciprocity fits come from the hshfit command line (synth, fit,
eval), the evaluation cost from tools/bench/basis_bench. The verdicts are
computed by tools/paper_claims.py from these numbers only (unit-tested in
tests/tools/paper_claims_test.py). --quick runs reduced configurations,
checks the numbers for sanity (exit status 1 on a failed check) and writes
only into a temporary directory (or --out-dir, never docs/).
"""
import argparse
import csv
import json
import math
import os
import re
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hshtools.cli import Hshfit, ToolError, build_path  # noqa: E402
from hshtools.constants import DOCS, GRAZING_THETA_I, SCORE_MAX_THETA_DEG  # noqa: E402
from hshtools.report import Report, fmt_pct  # noqa: E402
import paper_claims  # noqa: E402

import numpy as np  # noqa: E402


def parse_args(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.environ.get("BUILD_DIR", "build"))
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out-dir", default=None, help="report directory (default docs/; quick: a temporary one)")
    ap.add_argument("--skin-count", type=int, default=64)
    ap.add_argument("--exe", default=None, help="paper_study executable (default BUILD/tools/study/paper_study)")
    ap.add_argument("--hshfit", default=None, help="hshfit executable (default BUILD/fitter/hshfit)")
    ap.add_argument("--basis-bench", default=None,
                    help="basis_bench executable (default BUILD/tools/bench/basis_bench in a full run; "
                         "--quick runs it only when given)")
    ap.add_argument("--study-json", default=None, help="reuse a saved paper_study JSON (skips the C++ run)")
    ap.add_argument("--halfdiff-json", default=None, help="reuse saved half/difference results (skips the fits)")
    ap.add_argument("--extra-json", default=None,
                    help="reuse saved basis_bench and reciprocity results (skips those runs)")
    ap.add_argument("--save", default=None, help="directory to save paper_study.json, halfdiff.json and extra.json in")
    return ap.parse_args(argv)


class Paths:
    """Executables and output directories of one run."""

    def __init__(self, args):
        self.study = args.exe or build_path(args.build, "tools", "study", "paper_study")
        self.hshfit = args.hshfit or build_path(args.build, "fitter", "hshfit")
        default_bench = None if args.quick else build_path(args.build, "tools", "bench", "basis_bench")
        self.basis_bench = args.basis_bench or default_bench
        if args.quick:
            self.out_dir = args.out_dir or tempfile.mkdtemp(prefix="paper-quick-")
            if os.path.realpath(self.out_dir).startswith(os.path.realpath(DOCS)):
                raise ToolError("--quick must not write into docs/")
        else:
            self.out_dir = args.out_dir or DOCS
        self.fig_dir = os.path.join(self.out_dir, "figures")
        os.makedirs(self.fig_dir, exist_ok=True)
        self.work = tempfile.mkdtemp(prefix="paper-work-")
        if args.save:
            os.makedirs(args.save, exist_ok=True)


# ------------------------------------------------------------------ study run
def run_study(args, paths):
    """paper_study's JSON (or the saved one) and its run time."""
    t0 = time.time()
    if args.study_json:
        with open(args.study_json) as fh:
            return json.load(fh), 0.0
    if not os.access(paths.study, os.X_OK):
        raise ToolError(f"no {paths.study} (build the paper_study target, or pass --build)")
    cmd = [paths.study] + (["--quick"] if args.quick else ["--skin-count", str(args.skin_count)])
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        raise ToolError(f"{' '.join(cmd)} failed: {r.stderr.strip()[-2000:]}")
    if args.save:
        with open(os.path.join(args.save, "paper_study.json"), "w") as fh:
            fh.write(r.stdout)
    return json.loads(r.stdout), time.time() - t0


# ------------------------------------------------------------- sanity checks

# Tolerances. The rules are discretely orthonormal to ~1e-13 (checked), so
# the discrete Bessel inequality bounds e_N by 1 + that; 1e-10 leaves margin.
TOL_BESSEL = 1e-10
# Oren-Nayar sigma = 0 is the constant 1/pi: e_0 = c_00^2 / ||f||^2 is a ratio
# of two quadratures of constants, equal to rounding (a few ulp per node sum).
TOL_LAMBERT = 1e-12
# Quadrature doubling: the change of any incidence-averaged e_N when either
# rule is refined 2x (q = 12 nodes per panel; 8 uniform panels quick, 16
# full). Measured up to ~5e-5 (Cook-Torrance, both configurations), so 2e-4
# flags a broken rule while leaving margin for other skin draws.
TOL_DOUBLING = 2e-4
# Known answers: f built from basis coefficients; E_N and e_N recovered to
# rounding of the (exact for these polynomials) quadrature.
TOL_KNOWN = 1e-10

# Independent reference at one slice: paper_study against scipy, orders <= 6.
# Both quadratures are split at the kinks; the HSH functions of odd m carry
# sqrt(cos theta), non-smooth at the horizon, where the plain scipy rule
# converges only algebraically (doubling its panels moves its HSH e_N by
# ~2e-8, its Zernike e_N by < 1e-12). 1e-6 is 1 % of the smallest residual
# compared (1 - e_6 ~ 1e-4).
TOL_REFERENCE = 1e-6


def reference_slice(sigma, theta_i, order):
    """Independent slice fractions (scipy lpmv, factorial Zernike sum, numpy
    Gauss-Legendre split at the kinks theta_o = theta_i and phi = +-90 deg)
    of Oren-Nayar (rho 1) for orders 0..order: (e_hsh, e_zer)."""
    from scipy.special import lpmv

    def gl(a, b, n, panels):
        x, wt = np.polynomial.legendre.leggauss(n)
        e = np.linspace(a, b, panels + 1)
        return (np.concatenate([(h - l) / 2 * x + (h + l) / 2 for l, h in zip(e[:-1], e[1:])]),
                np.concatenate([(h - l) / 2 * wt for l, h in zip(e[:-1], e[1:])]))

    t1, w1 = gl(0, theta_i, 16, 8)
    t2, w2 = gl(theta_i, math.pi / 2, 16, 16)
    th, wth = np.concatenate([t1, t2]), np.concatenate([w1, w2])
    p1, v1 = gl(0, math.pi / 2, 16, 8)
    p2, v2 = gl(math.pi / 2, 1.5 * math.pi, 16, 16)
    p3, v3 = gl(1.5 * math.pi, 2 * math.pi, 16, 8)
    ph, wph = np.concatenate([p1, p2, p3]), np.concatenate([v1, v2, v3])
    T, P = np.meshgrid(th, ph, indexing="ij")
    W = np.outer(wth * np.sin(th), wph)
    A = 1 - 0.5 * sigma**2 / (sigma**2 + 0.33)
    B = 0.45 * sigma**2 / (sigma**2 + 0.09)
    F = (A + B * np.maximum(0, np.cos(P)) * np.sin(np.maximum(theta_i, T)) * np.tan(np.minimum(theta_i, T))) / math.pi
    norm2 = np.sum(W * F * F)
    az = lambda m: math.sqrt(2) * np.cos(m * P) if m > 0 else (np.ones_like(P) if m == 0 else math.sqrt(2) * np.sin(-m * P))

    def zr(n, l, r):
        return sum((-1)**k * math.factorial(n - k) / (math.factorial(k) * math.factorial((n + l) // 2 - k) *
                   math.factorial((n - l) // 2 - k)) * r**(n - 2 * k) for k in range((n - l) // 2 + 1))

    eh, ez, sh, sz = [], [], 0.0, 0.0
    for n in range(order + 1):
        for m in range(-n, n + 1):
            nn = math.sqrt((2 * n + 1) * math.factorial(n - abs(m)) / (2 * math.pi * math.factorial(n + abs(m))))
            sh += np.sum(W * F * nn * lpmv(abs(m), n, 2 * np.cos(T) - 1) * az(m))**2
        for l in range(-n, n + 1, 2):
            zf = math.sqrt((n + 1) / (2 * math.pi)) * zr(n, abs(l), math.sqrt(2) * np.sin(T / 2))
            sz += np.sum(W * F * zf * az(l))**2
        eh.append(sh / norm2)
        ez.append(sz / norm2)
    return eh, ez



def sanity_checks(S):
    """(failures, info): the checks listed at the end of the page."""
    failures = []

    def check(ok, what):
        if not ok:
            failures.append(what)

    lambert_dev = float("nan")

    check(S["checks"]["orthonormality_err"] < 1e-12, f"rule orthonormality {S['checks']['orthonormality_err']}")
    for ka in S["checks"]["known_answer"]:
        check(ka["max_rel_err_E"] < TOL_KNOWN, f"known answer E_N {ka}")
        check(ka["max_err_slice"] < TOL_KNOWN, f"known answer slice {ka}")
        check(ka["counts_ok"], f"function count {ka}")
    brdfs = S["brdfs"]
    for b in brdfs:
        for key in ("e_hsh_ng", "e_hsh_g", "e_zer_ng", "e_zer_g"):
            e = b[key]
            check(all(-TOL_BESSEL <= v <= 1 + TOL_BESSEL for v in e), f"{b['name']} {key} outside [0, 1]: {e}")
            check(all(e[k + 1] >= e[k] - TOL_BESSEL for k in range(len(e) - 1)), f"{b['name']} {key} not monotone")
        for key in ("e_hsh", "e_zer"):
            for row in b.get(key, []):
                check(all(-TOL_BESSEL <= v <= 1 + TOL_BESSEL for v in row), f"{b['name']} {key} node outside [0, 1]")
        for key in ("E_hsh", "E_zer"):
            E = b[key]
            check(all(E[k + 1] >= E[k] for k in range(len(E) - 1)), f"{b['name']} {key} not monotone: {E}")
            check(all(v > 0 for v in E), f"{b['name']} {key} not positive")
    on0 = [b for b in brdfs if b["group"] == "oren-nayar" and b["params"]["sigma"] == 0]
    check(len(on0) == 1, "Oren-Nayar sigma = 0 missing")
    if on0:
        b = on0[0]
        dev = max(abs(b[k][0] - 1) for k in ("e_hsh_ng", "e_hsh_g", "e_zer_ng", "e_zer_g"))
        dev = max([dev] + [abs(row[0] - 1) for k in ("e_hsh", "e_zer") for row in b[k]])
        check(dev < TOL_LAMBERT, f"Oren-Nayar sigma = 0: |e_0 - 1| = {dev}")
        lambert_dev = dev
    rs = S["checks"]["reference_slice"]
    ref_h, ref_z = reference_slice(rs["sigma"], math.radians(rs["theta_i_deg"]), 6)
    ref_dev = max(max(abs(a - b) for a, b in zip(ref_h, rs["e_hsh"])), max(abs(a - b) for a, b in zip(ref_z, rs["e_zer"])))
    check(ref_dev < TOL_REFERENCE, f"reference slice: paper_study and scipy differ by {ref_dev}")
    for d in S["doubling"]:
        for key in ("inner_de_avg", "outer_de_avg"):
            check(d[key] < TOL_DOUBLING, f"doubling {d['name']} {key} = {d[key]}")
    return failures, {"lambert_dev": lambert_dev, "ref_dev": ref_dev, "rs": rs}


# ----------------------------------------------------------- halfdiff curves
HD_CASES = [
    ("skin means", "rho_s 0.3753, m 0.3032", ["--model", "cook-torrance"]),
    ("sharp lobe", "rho_s 0.458, m 0.125", ["--model", "cook-torrance", "--rho-s", 0.458, "--m", 0.125]),
]
# The standard families are fitted on both targets: on f cos theta_i cos
# theta_o (bounded for Cook-Torrance; halfdiff-hsh's set-up, docs/HALFDIFF.md)
# and on f itself, the quantity that is scored (issue 20 point 5).
HD_TARGETS = {"halfdiff-hsh": ["brdf-coscos"], "isotropic-hsh": ["brdf-coscos", "brdf"],
              "zernike-iso": ["brdf-coscos", "brdf"]}


def halfdiff_config(quick):
    orders = {
        "halfdiff-hsh": [2, 3] if quick else [2, 3, 4, 5, 6, 7, 8],
        "isotropic-hsh": [2, 3] if quick else [2, 4, 5, 6, 7, 8, 9, 10],
        "zernike-iso": [2, 4] if quick else [4, 6, 8, 10, 12, 14, 16],
    }
    return orders, (3000 if quick else 30000), (3000 if quick else 29400)


def score(hshfit, work, model, test):
    """rel_rms of f over theta_i, theta_o <= 80 deg: (all, non-grazing, grazing, n)."""
    pred = os.path.join(work, "pred.csv")
    hshfit.run("eval", model, test, "--max-theta-deg", SCORE_MAX_THETA_DEG, "-o", pred)
    acc = {"all": [0.0, 0], "ng": [0.0, 0], "g": [0.0, 0]}
    with open(pred) as fh:
        for row in csv.DictReader(fh):
            y = float(row["value_measured"])
            if y <= 0:
                continue
            r2 = ((float(row["value_pred"]) - y) / y) ** 2
            part = "g" if float(row["theta_i"]) > GRAZING_THETA_I else "ng"
            for k in ("all", part):
                acc[k][0] += r2
                acc[k][1] += 1
    return {k: math.sqrt(v[0] / v[1]) if v[1] else float("nan") for k, v in acc.items()} | {"n": acc["all"][1]}


def run_halfdiff(args, hshfit, work):
    """{case: [rows of family, order, target, k, all, ng, g, n]}: plain least
    squares fits (qr, lambda 0) scored on fresh uniform samples."""
    if args.halfdiff_json:
        with open(args.halfdiff_json) as fh:
            return json.load(fh)
    hshfit.check_executable()
    orders, n_train, n_test = halfdiff_config(args.quick)
    halfdiff = {}
    for name, _, synth in HD_CASES:
        train, test = os.path.join(work, "train.h5"), os.path.join(work, "test.h5")
        hshfit.run("synth", "-o", train, "--samples", n_train, "--seed", 1, *synth)
        hshfit.run("synth", "-o", test, "--samples", n_test, "--seed", 2, *synth)
        rows = []
        for fam, ns in orders.items():
            for target in HD_TARGETS[fam]:
                for n in ns:
                    model = os.path.join(work, "m.h5")
                    fit = hshfit.json("fit", train, "-o", model, "--basis", fam, "--order", n,
                                      "--target", target, "--solver", "qr", "--lambda", 0, "-q")
                    rows.append({"family": fam, "order": n, "target": target, "k": fit["n_coefficients"]}
                                | score(hshfit, work, model, test))
        halfdiff[name] = rows
    if args.save:
        with open(os.path.join(args.save, "halfdiff.json"), "w") as fh:
            json.dump(halfdiff, fh)
    return halfdiff


# ------------------------------------------------------- evaluation cost
BENCH_FAMILIES = ("isotropic-hsh", "zernike-iso", "helmholtz-hsh", "zernike-aniso")


def run_cost(args, paths):
    """basis_bench's Basis::Evaluate rates: [dict(family, order, size,
    rows_per_s)] (medians of 3 repetitions; quick: 1 repetition, 0.01 s),
    or None when basis_bench is not available."""


    if not paths.basis_bench or not os.access(paths.basis_bench, os.X_OK):
        return None
    reps = 1 if args.quick else 3
    cmd = [paths.basis_bench, "--benchmark_filter=BM_BasisEvaluate", f"--benchmark_repetitions={reps}",
           "--benchmark_report_aggregates_only=true", "--benchmark_format=json"]
    if args.quick:
        cmd.append("--benchmark_min_time=0.01")
    load_before = os.getloadavg()[0]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise ToolError(f"{' '.join(cmd)} failed: {r.stderr.strip()[-500:]}")
    data = json.loads(r.stdout)
    out = []
    for b in data["benchmarks"]:
        # Labels read "zernike-iso order 4 (14 functions)" (basis_bench.cpp: Basis::name()).
        m = re.match(r"(\S+) order (\d+) \((\d+) functions\)", b.get("label", ""))
        if b.get("aggregate_name", "median") != "median" or not m or m.group(1) not in BENCH_FAMILIES:
            continue
        out.append({"family": m.group(1), "order": int(m.group(2)), "size": int(m.group(3)),
                    "rows_per_s": b["items_per_second"]})
    return {"runs": out, "repetitions": reps, "context": {k: data["context"].get(k) for k in ("date", "num_cpus")},
            "load": [load_before, os.getloadavg()[0]]}


# ------------------------------------------------ reciprocity filtering
def run_filtering(args, hshfit, work):
    """Fits of a reciprocal basis (with the complement check) to samples of
    Lambert (Oren-Nayar sigma 0, which the basis represents exactly, so the
    noise-free fit removes nothing) with relative noise or an injected
    non-reciprocal part: the energy the projection removed and the fresh
    error against the noise-free truth."""
    basis, order = "isotropic-hsh", (3 if args.quick else 6)
    n_train, n_test = (3000, 3000) if args.quick else (20000, 20000)
    model_args = ["--model", "oren-nayar", "--sigma", 0]
    test = os.path.join(work, "recip-test.h5")
    hshfit.run("synth", "-o", test, *model_args, "--samples", n_test, "--seed", 2)
    runs = []
    for noise, inject in ((0, 0), (0.01, 0), (0.05, 0), (0, 0.05)):
        train, model = os.path.join(work, "recip-train.h5"), os.path.join(work, "recip.h5")
        extra = (["--noise", noise] if noise else []) + (["--nonreciprocal", inject] if inject else [])
        hshfit.run("synth", "-o", train, *model_args, "--samples", n_train, "--seed", 1, *extra)
        fit = hshfit.json("fit", train, "-o", model, "--basis", basis, "--order", order, "--solver", "qr",
                          "--lambda", 0, "-q")
        ev = hshfit.json("eval", model, test, "--max-theta-deg", SCORE_MAX_THETA_DEG)
        # The isotropic complement is the n < p part: all but the (N+1)(N+2)/2 n = p functions.
        runs.append({"noise": noise, "inject": inject, "k": fit["n_coefficients"],
                     "k_complement": fit["n_coefficients"] - (order + 1) * (order + 2) // 2, "samples": n_train,
                     "nonrec_fraction": fit["nonreciprocal_energy_fraction"], "fresh_rel_rms": ev["rel_rms"]})
    return {"basis": basis, "order": order, "samples": n_train, "brdf": "Lambert (`--model oren-nayar --sigma 0`)",
            "runs": runs}


def run_extra(args, paths, hshfit, work):
    if args.extra_json:
        with open(args.extra_json) as fh:
            return json.load(fh)
    extra = {"cost": run_cost(args, paths), "filtering": run_filtering(args, hshfit, work)}
    if args.save:
        with open(os.path.join(args.save, "extra.json"), "w") as fh:
            json.dump(extra, fh)
    return extra


def nearest(counts, k):
    """Index of the count nearest to k (ties: the smaller)."""
    return min(range(len(counts)), key=lambda j: (abs(counts[j] - k), counts[j]))


def interp_log(counts, values, k):
    """values at count k, linear in log(count), log(values) (k within range)."""
    x, y = np.log(counts), np.log(values)
    return float(np.exp(np.interp(math.log(k), x, y)))


def res(e):
    """Residual fraction 1 - e_N, floored for log plots."""
    return [max(1 - v, 1e-16) for v in e]



def fmt_res(e):
    """1 - e as a percentage."""
    return fmt_pct(max(1 - e, 0))


# ------------------------------------------------------------------ figures
def draw_figures(S, halfdiff, fig_dir):
    """The page's figures (PNG paths)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update({"font.size": 9, "axes.grid": True, "grid.alpha": 0.3, "lines.linewidth": 1.4})
    sd = paper_claims.StudyData(S)
    NH, NZ = sd.NH, sd.NZ
    slice_h, slice_z, iso_h, iso_z = sd.slice_h, sd.slice_z, sd.iso_h, sd.iso_z
    group, one = sd.group, lambda g: sd.group(g)[0]
    HD_ORDERS = halfdiff_config(False)[0]

    def savefig(fig, name):
        path = os.path.join(fig_dir, name)
        fig.savefig(path, dpi=95)
        plt.close(fig)
        return path

    COL = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    SHOW_ORDERS = [o for o in (2, 4, 8) if o <= NH]
    figs = []
    # 1. Oren-Nayar slice residuals against order and against coefficients.
    ons = group("oren-nayar")
    fig, ax = plt.subplots(2, 2, figsize=(9, 6.4), sharey="row")
    for row, part, title in ((0, "ng", "non-grazing (theta_i <= 70 deg)"), (1, "g", "grazing (theta_i > 70 deg)")):
        for j, b in enumerate(ons):
            s = b["params"]["sigma"]
            if s == 0:
                continue
            eh, ez = res(b[f"e_hsh_{part}"]), res(b[f"e_zer_{part}"])
            ax[row, 0].semilogy(range(NH + 1), eh, "-o", ms=3, color=COL[j], label=f"HSH sigma={s:g}")
            ax[row, 0].semilogy(range(NZ + 1), ez, "--s", ms=3, color=COL[j], label=f"Zernike sigma={s:g}")
            ax[row, 1].loglog(slice_h, eh, "-o", ms=3, color=COL[j])
            ax[row, 1].loglog(slice_z, ez, "--s", ms=3, color=COL[j])
        ax[row, 0].set_title(f"Oren-Nayar, {title}")
        ax[row, 1].set_title("same, against number of functions")
        ax[row, 0].set_ylabel("1 - e_N (slice residual)")
        ax[row, 0].set_xlabel("order N")
        ax[row, 1].set_xlabel("functions on the hemisphere ((N+1)^2 HSH, (N+1)(N+2)/2 Zernike)")
    ax[0, 0].legend(fontsize=7, ncol=2)
    fig.tight_layout()
    figs.append(savefig(fig, "paper_oren_nayar.png"))

    # 2. Cook-Torrance skin distribution.
    skin = group("skin")


    def skin_stats(key):
        a = np.array([b[key] for b in skin])
        r = np.maximum(1 - a, 1e-16)
        return np.mean(a, axis=0), np.std(a, axis=0), np.percentile(r, 10, axis=0), np.median(r, axis=0), np.percentile(r, 90, axis=0)


    fig, ax = plt.subplots(2, 2, figsize=(9, 6.4), sharey="row")
    for row, part, title in ((0, "ng", "non-grazing"), (1, "g", "grazing")):
        for key, counts, orders, col, lab, ls in (("e_hsh", slice_h, NH, COL[0], "HSH", "-"),
                                                   ("e_zer", slice_z, NZ, COL[1], "Zernike", "--")):
            _, _, lo, med, hi = skin_stats(f"{key}_{part}")
            for c, x in ((0, np.arange(orders + 1)), (1, np.array(counts))):
                ax[row, c].fill_between(x, lo, hi, color=col, alpha=0.2)
                ax[row, c].plot(x, med, ls, color=col, label=f"{lab}: skin draws, median and 10-90 %")
                for b, mk, nm in ((one("skin-means"), "o", "skin means"), (one("sharp"), "^", "rho_s 0.458, m 0.125")):
                    ax[row, c].plot(x, res(b[f"{key}_{part}"]), ls, marker=mk, ms=3, color=col, alpha=0.6, lw=0.8,
                                    label=f"{lab}: {nm}")
            ax[row, 0].set_yscale("log")
            ax[row, 1].set_xscale("log")
        ax[row, 0].set_title(f"Cook-Torrance, skin distribution, {title}")
        ax[row, 1].set_title("same, against number of functions")
        ax[row, 0].set_ylabel("1 - e_N (slice residual)")
        ax[row, 0].set_xlabel("order N")
        ax[row, 1].set_xlabel("functions on the hemisphere")
    ax[0, 1].legend(fontsize=6.5)
    fig.tight_layout()
    figs.append(savefig(fig, "paper_cook_torrance.png"))

    # 3. Slice residual against incidence (where grazing hurts).
    fig, ax = plt.subplots(1, 3, figsize=(11, 3.6), sharey=True)
    for c, b in enumerate((one("skin-means"), one("sharp"), [x for x in ons if x["params"]["sigma"] == 0.5][0])):
        th = np.degrees(b["theta_i"])
        for j, o in enumerate(SHOW_ORDERS):
            ax[c].semilogy(th, res([r[o] for r in b["e_hsh"]]), "-", color=COL[j], label=f"HSH order {o}")
            oz = nearest(slice_z, slice_h[o])
            ax[c].semilogy(th, res([r[oz] for r in b["e_zer"]]), "--", color=COL[j],
                           label=f"Zernike order {oz} ({slice_z[oz]} fns)")
        ax[c].axvline(70, color="k", lw=0.8, ls=":")
        ax[c].set_xlabel("theta_i (deg)")
        ax[c].set_title(b["name"])
    ax[0].set_ylabel("1 - e_N(theta_i)")
    ax[0].legend(fontsize=7)
    fig.tight_layout()
    figs.append(savefig(fig, "paper_incidence.png"))

    # 4. Captured energy ratios.
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.6))
    ratio_rows = [(b["name"], b) for b in ons if b["params"]["sigma"] > 0] + \
                 [("CT skin means", one("skin-means")), ("CT rho_s 0.458 m 0.125", one("sharp"))]
    for j, (nm, b) in enumerate(ratio_rows):
        n = min(NH, NZ)
        ax[0].plot(range(n + 1), [b["E_hsh"][k] / b["E_zer"][k] for k in range(n + 1)], "-o", ms=3, color=COL[j % 10], label=nm)
        ks = [k for k in iso_h if iso_z[0] <= k <= iso_z[-1]]
        ax[1].semilogx(ks, [b["E_hsh"][iso_h.index(k)] / interp_log(iso_z, b["E_zer"], k) for k in ks], "-o", ms=3,
                       color=COL[j % 10])
    ax[0].set_title("E_N(HSH) / E_N(Zernike), equal order N")
    ax[0].set_xlabel("order N")
    ax[1].set_title("E(HSH) / E(Zernike) at equal numbers of coefficients")
    ax[1].set_xlabel("isotropic reciprocal coefficients (Zernike interpolated in log K)")
    for a in ax:
        a.axhline(1, color="k", lw=0.8)
    ax[0].legend(fontsize=7)
    fig.tight_layout()
    figs.append(savefig(fig, "paper_energy.png"))

    # 5. Figs. 5/6: roughness and specular reflectivity.
    if group("sweep-m"):
        fig, ax = plt.subplots(2, 3, figsize=(11, 6.2), sharey="row")
        sweeps = (("sweep-m", "m", "roughness m (rho_s 0.3753)"),
                  ("sweep-rho_s", "rho_s", "specular reflectivity rho_s (m 0.3032)"),
                  ("sweep-rho_s-sharp", "rho_s", "rho_s at m 0.125"))
        for c, (g, p, lab) in enumerate(sweeps):
            bs = sorted(group(g), key=lambda b: b["params"][p])
            # Pure Lambert (rho_s = 0) has residual 0 (rounding): left out of the log plot.
            bs = [b for b in bs if b["params"].get("rho_s", 1) > 0]
            x = [b["params"][p] for b in bs]
            for row, part in ((0, "ng"), (1, "g")):
                for j, o in enumerate(SHOW_ORDERS):
                    oz = nearest(slice_z, slice_h[o])
                    ax[row, c].semilogy(x, [max(1 - b[f"e_hsh_{part}"][o], 1e-16) for b in bs], "-o", ms=3,
                                        color=COL[j], label=f"HSH order {o}")
                    ax[row, c].semilogy(x, [max(1 - b[f"e_zer_{part}"][oz], 1e-16) for b in bs], "--s", ms=3,
                                        color=COL[j], label=f"Zernike order {oz} ({slice_z[oz]} fns)")
                ax[row, c].set_title(("non-grazing" if part == "ng" else "grazing") + f": {lab}", fontsize=8.5)
                ax[row, c].set_xlabel(p)
            ax[0, 0].set_ylabel("1 - e_N (non-grazing)")
            ax[1, 0].set_ylabel("1 - e_N (grazing)")
        ax[0, 0].legend(fontsize=6.5)
        fig.tight_layout()
        figs.append(savefig(fig, "paper_roughness_specular.png"))

    # 6. Fig. 3.
    f3 = S["fig3"]
    x = f3["theta_o_signed_deg"]
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.6), sharey=True)
    ax[0].plot(x, f3["truth"], "k-", lw=2, label="true slice")
    for j, o in enumerate(k for k in ("2", "4", "8") if k in f3["hsh"]):
        ax[0].plot(x, f3["hsh"][o], "-", color=COL[j], label=f"HSH order {o} (e = {f3['e_hsh'][int(o)]:.3f})")
    ax[1].plot(x, f3["truth"], "k-", lw=2, label="true slice")
    for j, o in enumerate(k for k in ("3", "6", "12") if k in f3["zernike"]):
        ax[1].plot(x, f3["zernike"][o], "--", color=COL[j],
                   label=f"Zernike order {o} ({slice_z[int(o)]} fns, e = {f3['e_zer'][int(o)]:.3f})")
    for a in ax:
        a.set_xlabel("theta_o (deg); < 0: phi_o = 180 deg (mirror side)")
        a.legend(fontsize=7)
        a.set_xlim(-90, 90)
    ax[0].set_ylabel("f (1/sr)")
    ax[0].set_title("Fig. 3 slice: theta_i 60 deg, rho_s 0.458, m 0.125; HSH")
    ax[1].set_title("same, Zernike at about equal numbers of functions")
    fig.tight_layout()
    figs.append(savefig(fig, "paper_fig3.png"))

    # 7. Half/difference fit-error curves.
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.8), sharey=False)
    for c, (name, desc, _) in enumerate(HD_CASES):
        rows = halfdiff[name]
        series = [(fam, t) for fam in HD_ORDERS for t in HD_TARGETS[fam]]
        for j, (fam, target) in enumerate(series):
            rr = [r for r in rows if r["family"] == fam and r.get("target", "brdf-coscos") == target]
            k = [r["k"] for r in rr]
            lab = fam if fam == "halfdiff-hsh" else f"{fam} ({target})"
            ax[c].loglog(k, [r["ng"] for r in rr], "-o", ms=3, color=COL[j], label=f"{lab}, non-grazing")
            ax[c].loglog(k, [r["g"] for r in rr], "--s", ms=3, color=COL[j], label=f"{lab}, grazing")
        ax[c].set_title(f"Cook-Torrance {name} ({desc})", fontsize=8.5)
        ax[c].set_xlabel("coefficients")
    ax[0].set_ylabel("rel_rms of f, fresh samples, theta <= 80 deg")
    ax[0].legend(fontsize=6.5)
    fig.tight_layout()
    figs.append(savefig(fig, "paper_halfdiff.png"))

    for p in figs:
        if os.path.getsize(p) > 200_000:
            print(f"warning: {p} is {os.path.getsize(p)} bytes", file=sys.stderr)
    return figs


# ------------------------------------------------------------------ report
def write_report(args, paths, S, halfdiff, extra, claims, info, times):
    """docs/PAPER.md (or the quick run's copy)."""
    sd = paper_claims.StudyData(S)
    NH, NZ, brdfs = sd.NH, sd.NZ, sd.brdfs
    slice_h, slice_z, iso_h, iso_z = sd.slice_h, sd.slice_z, sd.iso_h, sd.iso_z
    group, one = sd.group, lambda g: sd.group(g)[0]
    ons, skin = group("oren-nayar"), group("skin")
    ratio_rows = [(b["name"], b) for b in ons if b["params"]["sigma"] > 0] + \
                 [("CT skin means", one("skin-means")), ("CT rho_s 0.458 m 0.125", one("sharp"))]
    sweeps = (("sweep-m", "m", "roughness m (rho_s 0.3753)"),
              ("sweep-rho_s", "rho_s", "specular reflectivity rho_s (m 0.3032)"),
              ("sweep-rho_s-sharp", "rho_s", "rho_s at m 0.125"))
    f3 = S["fig3"]
    x = f3["theta_o_signed_deg"]
    _, HD_TRAIN, _ = halfdiff_config(args.quick)
    SHOW_ORDERS = [o for o in (2, 4, 8) if o <= NH]
    lambert_dev, ref_dev, rs = info["lambert_dev"], info["ref_dev"], info["rs"]
    rep = Report()
    w = rep.w
    t_study, t_halfdiff = times
    rep.header("The seed paper's experiments, on well-defined measures",
               "tools/paper_study.py --build BUILD_DIR",
               (f"paper_study {t_study:.0f} s" if not args.study_json else "paper_study results reused from a saved run")
               + (f", hshfit fits and basis_bench {t_halfdiff:.0f} s" if not args.halfdiff_json
                  else ", halfdiff results reused"))
    w("The numerics are in `tools/study/paper_study.cpp`, whose header states the formulas; the verdicts are "
      "computed by `tools/paper_claims.py` from the numbers on this page (its rules are unit-tested in "
      "`tests/tools/paper_claims_test.py`, with numbers where each claim fails); the sanity checks the script "
      "applies (and `ctest -R tools.paper_quick` runs on a reduced configuration) are listed at the end.\n")
    w("## The paper's claims, one verdict each\n")
    w("One row per claim of the seed paper (\"where\": the figure as issue 20 cites it, or \"text\" for a claim "
      "made in the prose). Verdicts: **supported**, "
      "**partly** (with the conditions under which it holds), **not supported**, **not testable** (with the "
      "reason). Each is judged against what the paper states; where this report adds a criterion of its own "
      "(a tie band, a threshold, what \"low orders\" means) the verdict says so (\"criterion ours\"). Slice "
      "comparisons count one per BRDF and order; \"tie\" means within the tie band.\n")
    for line in paper_claims.table_lines(claims):
        w(line)
    w("")
    w(zernike_wins_paragraph(S))
    w("## What is measured, and why not the paper's energy fraction\n")
    w("The paper's 4D energy fraction does not exist for its own test BRDFs: Oren-Nayar (sigma > 0) and "
      "Cook-Torrance are not square-integrable on Omega x Omega (CONVENTIONS 5). We measure instead:\n")
    w("- **slice fraction** e_N(theta_i) = 1 - ||f(u_i,.) - P_N f(u_i,.)||^2 / ||f(u_i,.)||^2, P_N the orthogonal "
      "projection of the outgoing slice onto single-hemisphere functions of order <= N: HSH H_n^m ((N+1)^2 "
      "functions) or the Zernike disk functions on rho = sqrt(2) sin(theta/2) ((N+1)(N+2)/2 functions). "
      "Averaged over incidence with solid-angle weights, separately for non-grazing (theta_i <= 70 deg) and "
      "grazing (> 70 deg) incidence. We plot and tabulate the residual fraction 1 - e_N (smaller is better).\n")
    w("- **captured energy** E_N = sum of squared projection coefficients onto the isotropic reciprocal 4D "
      "bases (isotropic-hsh, zernike-iso) of order <= N: finite, growing without bound as N grows; families are "
      "compared by the ratio E_N(HSH)/E_N(Zernike) (> 1: HSH captures more).\n")
    w("Both families are compared at **equal order** and at **equal numbers of functions** (for slices "
      "(N+1)^2 HSH against (N+1)(N+2)/2 Zernike; for E_N the isotropic reciprocal sizes "
      "(N+1)(N+2)(N+3)/6 against zernike-iso's). Oren-Nayar uses rho = 1. Cook-Torrance uses "
      f"{S['skin_count']} parameter sets drawn from the paper's skin distribution (section 5: m ~ N(0.3032, "
      "0.0891), rho_s ~ N(0.3753, 0.1655), rho_d = 1 - rho_s, n 1.4433; `SampleSkinParameters`, "
      f"std::mt19937_64 seed {S['seed']}; m clipped to [0.05, 0.6] and rho_s to [0, 1], as documented in "
      "`fitter/include/hshfit/analytic_brdf.h`), plus the skin means and the paper's Fig. 3 lobe "
      "(rho_s 0.458, m 0.125).\n")
    c = S["config"]
    w("**Quadrature.** Composite Gauss-Legendre (libhsh `GaussLegendre`), "
      f"{c['q']} nodes per panel, with panel breakpoints at the integrands' kinks and peaks (theta_o = theta_i, "
      "phi = 90 and 180 deg) and geometric grading towards the peak and the horizon: "
      f"{c['n_theta_i']} incidence nodes, {c['n_theta_o_at_60deg']} theta_o nodes (at theta_i = 60 deg) and "
      f"{c['n_phi']} phi nodes on [0, pi] (the slice is even in phi). The azimuthal structure is used: each "
      "slice is reduced to its cosine moments g_m(theta_o), and only m >= 0 cosine functions are non-zero. "
      f"The rules are discretely orthonormal for all functions used to {S['checks']['orthonormality_err']:.1e}, "
      "so e_N <= 1 and E_N monotone hold on the nodes. Quadrature error, measured by doubling (each panel "
      "split in two, inner (theta_o, phi) and outer (theta_i) rules separately):\n")
    w("| BRDF | max change of e_N(theta_i) at a node (inner doubling) | of averaged e_N (inner) | (outer) | "
      "max relative change of E_N (inner) | (outer) |")
    w("| --- | --- | --- | --- | --- | --- |")
    for d in S["doubling"]:
        w(f"| {d['name']} | {d['inner_de_node']:.1e} | {d['inner_de_avg']:.1e} | {d['outer_de_avg']:.1e} | "
          f"{d['inner_rel_dE']:.1e} | {d['outer_rel_dE']:.1e} |")
    max_de = max(max(d["inner_de_avg"], d["outer_de_avg"]) for d in S["doubling"])
    max_dE = max(max(d["inner_rel_dE"], d["outer_rel_dE"]) for d in S["doubling"])
    w(f"\nSo the tabulated e_N are accurate to about {max_de:.0e} (absolute) and E_N to about {max_dE:.0e} "
      "(relative), where the doubling was run; the other skin draws and sweep points use the same rules.\n")

    # ---- Oren-Nayar table
    w("## Oren-Nayar: slice residual 1 - e_N\n")
    w("![Oren-Nayar](figures/paper_oren_nayar.png)\n")
    hdr_orders = [o for o in (0, 1, 2, 3, 4, 6, 8) if o <= NH]
    w("| sigma | incidence | " + " | ".join(f"HSH {o} ({slice_h[o]})" for o in hdr_orders) + " | " +
      " | ".join(f"Zernike {nearest(slice_z, slice_h[o])} ({slice_z[nearest(slice_z, slice_h[o])]})" for o in hdr_orders) + " |")
    w("| --- | --- | " + " | ".join("---" for _ in hdr_orders * 2) + " |")
    for b in ons:
        for part, pn in (("ng", "non-grazing"), ("g", "grazing")):
            w(f"| {b['params']['sigma']:g} | {pn} | " +
              " | ".join(fmt_res(b[f"e_hsh_{part}"][o]) for o in hdr_orders) + " | " +
              " | ".join(fmt_res(b[f"e_zer_{part}"][nearest(slice_z, slice_h[o])]) for o in hdr_orders) + " |")
    w("\nColumn heads: family, order (functions on the hemisphere). Zernike columns are at the order whose "
      "number of functions is nearest to the HSH column's.\n")
    w("Equal order (residual 1 - e_N, non-grazing / grazing):\n")
    w("| sigma | " + " | ".join(f"N = {o}: HSH | Zernike" for o in SHOW_ORDERS) + " |")
    w("| --- | " + " | ".join("--- | ---" for _ in SHOW_ORDERS) + " |")
    for b in ons:
        w(f"| {b['params']['sigma']:g} | " + " | ".join(
            f"{fmt_res(b['e_hsh_ng'][o])} / {fmt_res(b['e_hsh_g'][o])} | {fmt_res(b['e_zer_ng'][o])} / {fmt_res(b['e_zer_g'][o])}"
            for o in SHOW_ORDERS) + " |")
    w(f"\nOren-Nayar sigma = 0 (Lambert): e_0 = 1 to {lambert_dev:.1e} at every incidence, for both families.\n")

    # ---- Cook-Torrance tables
    w("## Cook-Torrance: the skin distribution\n")
    w("![Cook-Torrance](figures/paper_cook_torrance.png)\n")
    w(f"Residual 1 - e_N over the {len(skin)} skin draws: mean (standard deviation) [10th, 90th percentile].\n")
    w("| family, order (functions) | non-grazing | grazing |")
    w("| --- | --- | --- |")


    def skin_cell(key, o):
        r = np.array([1 - b[key][o] for b in skin])
        return f"{fmt_pct(r.mean())} ({fmt_pct(r.std(), 2)}) [{fmt_pct(np.percentile(r, 10), 2)}, {fmt_pct(np.percentile(r, 90), 2)}]"


    skin_rows = [(slice_h[o], 0, "HSH", o, "e_hsh") for o in hdr_orders] + \
        [(slice_z[oz], 1, "Zernike", oz, "e_zer") for oz in sorted({z for o in hdr_orders for z in (o, nearest(slice_z, slice_h[o]))})]
    for k, _, fam, o, key in sorted(skin_rows):
        w(f"| {fam} {o} ({k}) | {skin_cell(key + '_ng', o)} | {skin_cell(key + '_g', o)} |")
    w("")
    # Skin means and the sharp lobe.
    w("Single BRDFs (residual 1 - e_N, non-grazing / grazing):\n")
    w("| BRDF | " + " | ".join(f"HSH {o} ({slice_h[o]})" for o in SHOW_ORDERS) + " | " +
      " | ".join(f"Zernike {nearest(slice_z, slice_h[o])} ({slice_z[nearest(slice_z, slice_h[o])]})" for o in SHOW_ORDERS) + " |")
    w("| --- | " + " | ".join("---" for _ in SHOW_ORDERS * 2) + " |")
    for b in (one("skin-means"), one("sharp")):
        w(f"| {b['name']} | " + " | ".join(f"{fmt_res(b['e_hsh_ng'][o])} / {fmt_res(b['e_hsh_g'][o])}" for o in SHOW_ORDERS) +
          " | " + " | ".join(f"{fmt_res(b['e_zer_ng'][oz])} / {fmt_res(b['e_zer_g'][oz])}"
                             for oz in (nearest(slice_z, slice_h[o]) for o in SHOW_ORDERS)) + " |")
    w("\n![slice residual against incidence](figures/paper_incidence.png)\n")
    w("The slice residual against incidence angle, HSH (solid) against Zernike at about the same number of "
      "functions (dashed), for the skin means, the Fig. 3 lobe and Oren-Nayar sigma 0.5 (dotted line: 70 deg). "
      "The incidence averages are dominated by the large angles, where the residuals are orders of magnitude "
      "larger.\n")
    # Where HSH does win: near normal incidence.
    for b in (one("skin-means"), one("sharp"), [x for x in ons if x["params"]["sigma"] == 0.5][0]):
        parts = []
        for o in SHOW_ORDERS:
            oz = nearest(slice_z, slice_h[o])
            win = [t for t, rh, rz in zip(b["theta_i"], b["e_hsh"], b["e_zer"]) if 1 - rh[o] < 1 - rz[oz]]
            lim = 0.0
            for t, rh, rz in zip(b["theta_i"], b["e_hsh"], b["e_zer"]):
                if 1 - rh[o] < 1 - rz[oz]:
                    lim = t
                else:
                    break
            parts.append(f"HSH {o} against Zernike {oz}: " +
                         (f"HSH lower for theta_i up to {math.degrees(lim):.0f} deg" if lim > 0 else "HSH never lower")
                         + (f" ({len(win)} of {len(b['theta_i'])} incidence nodes)" if win else ""))
        w(f"- Per incidence, {b['name']}: " + "; ".join(parts) + ".")
    w("")

    # ---- Captured energy
    w("## Captured energy E_N(HSH) / E_N(Zernike)\n")
    w("![energy ratios](figures/paper_energy.png)\n")
    eo = [o for o in (1, 2, 4, 6, 8, 12, 16) if o <= min(NH, NZ)]
    w("Equal order (ratio E_N(isotropic-hsh) / E_N(zernike-iso)):\n")
    w("| BRDF | " + " | ".join(f"N = {o} ({iso_h[o]} / {iso_z[o]})" for o in eo) + " |")
    w("| --- | " + " | ".join("---" for _ in eo) + " |")
    ratio_rows_skin = ratio_rows + [("CT skin draws, mean", None)]
    for nm, b in ratio_rows_skin:
        if b is None:
            vals = [np.mean([s["E_hsh"][o] / s["E_zer"][o] for s in skin]) for o in eo]
        else:
            vals = [b["E_hsh"][o] / b["E_zer"][o] for o in eo]
        w(f"| {nm} | " + " | ".join(f"{v:.3f}" for v in vals) + " |")
    ek = [k for k in (10, 35, 84, 165, 286, 455, 969) if k in iso_h and iso_z[0] <= k <= iso_z[-1]]
    w("\nEqual numbers of coefficients (HSH order N with K functions against zernike-iso interpolated to K, "
      "linearly in log K and log E):\n")
    w("| BRDF | " + " | ".join(f"K = {k} (HSH {iso_h.index(k)})" for k in ek) + " |")
    w("| --- | " + " | ".join("---" for _ in ek) + " |")


    def eq_ratio(b, k):
        return b["E_hsh"][iso_h.index(k)] / interp_log(iso_z, b["E_zer"], k)


    for nm, b in ratio_rows_skin:
        if b is None:
            vals = [np.mean([eq_ratio(s, k) for s in skin]) for k in ek]
        else:
            vals = [eq_ratio(b, k) for k in ek]
        w(f"| {nm} | " + " | ".join(f"{v:.3f}" for v in vals) + " |")
    w("\nE_N itself (not a fraction: the total is infinite), for scale:\n")
    w("| BRDF | " + " | ".join(f"HSH N = {o}" for o in eo) + " | " + " | ".join(f"Zernike N = {o}" for o in eo) + " |")
    w("| --- | " + " | ".join("---" for _ in eo * 2) + " |")
    for nm, b in ratio_rows:
        w(f"| {nm} | " + " | ".join(f"{b['E_hsh'][o]:.4g}" for o in eo) + " | " +
          " | ".join(f"{b['E_zer'][o]:.4g}" for o in eo) + " |")
    asym = max(max(b["asym_hsh"], b["asym_zer"]) for b in brdfs)
    w(f"\nThe moment matrices M^m_np are symmetric (reciprocity) to {asym:.1e} relative over all BRDFs: "
      "another measure of the quadrature's accuracy.\n")

    # ---- Figs. 5/6
    if group("sweep-m"):
        w("## Roughness and specular reflectivity (the paper's Figs. 5 and 6)\n")
        w("![roughness and specularity](figures/paper_roughness_specular.png)\n")
        for g, p, lab in sweeps:
            bs = sorted(group(g), key=lambda b: b["params"][p])
            w(f"{lab}: residual 1 - e_N, non-grazing / grazing.\n")
            w(f"| {p} | " + " | ".join(f"HSH {o}" for o in SHOW_ORDERS) + " | " +
              " | ".join(f"Zernike {nearest(slice_z, slice_h[o])}" for o in SHOW_ORDERS) + " |")
            w("| --- | " + " | ".join("---" for _ in SHOW_ORDERS * 2) + " |")
            for b in bs:
                w(f"| {b['params'][p]:g} | " + " | ".join(
                    f"{fmt_res(b['e_hsh_ng'][o])} / {fmt_res(b['e_hsh_g'][o])}" for o in SHOW_ORDERS) + " | " +
                  " | ".join(f"{fmt_res(b['e_zer_ng'][oz])} / {fmt_res(b['e_zer_g'][oz])}"
                             for oz in (nearest(slice_z, slice_h[o]) for o in SHOW_ORDERS)) + " |")
            w("")

    # ---- Fig. 3
    w("## The Fig. 3 slice\n")
    w("![Fig. 3](figures/paper_fig3.png)\n")
    w("The in-plane slice f(theta_i = 60 deg, theta_o, phi_o in {0, 180 deg}) of Cook-Torrance with rho_s 0.458, "
      "m 0.125 (rho_d 0.542, n 1.4433), against its orthogonal projections (the L2-best fits on the outgoing "
      "hemisphere) of HSH orders 2, 4, 8 and Zernike orders 3, 6, 12 (about the same numbers of functions). "
      "Slice fractions of this one slice:\n")
    w("| order | " + " | ".join(str(o) for o in range(0, min(NH, 16) + 1, 2)) + " |")
    w("| --- | " + " | ".join("---" for _ in range(0, min(NH, 16) + 1, 2)) + " |")
    w("| HSH e_N | " + " | ".join(f"{f3['e_hsh'][o]:.4f}" for o in range(0, min(NH, 16) + 1, 2)) + " |")
    w("| Zernike e_N | " + " | ".join(f"{f3['e_zer'][o]:.4f}" for o in range(0, min(NH, 16) + 1, 2)) + " |")
    peak = max(f3["truth"])
    ipk = f3["truth"].index(peak)
    w(f"\nPeak of the true slice: {peak:.3f} 1/sr at theta_o = {abs(x[ipk]):.1f} deg on the mirror side; "
      + ", ".join(f"HSH {o} gives {f3['hsh'][o][ipk]:.3f}" for o in ("2", "4", "8") if o in f3["hsh"]) + "; "
      + ", ".join(f"Zernike {o} {f3['zernike'][o][ipk]:.3f}" for o in ("3", "6", "12") if o in f3["zernike"]) + ".\n")

    # ---- half/difference
    w("## Half/difference coordinates: fit error against size\n")
    w("![halfdiff](figures/paper_halfdiff.png)\n")
    w(f"halfdiff-hsh has no slice fraction (it is not a product of incoming and outgoing functions), so the "
      f"families are compared by fit error: {HD_TRAIN} uniform training pairs (seed 1), plain least squares "
      "(`hshfit fit --target brdf-coscos --solver qr --lambda 0`; the standard families also with `--target brdf`, "
      "since the score is an error of f: fitted on f cos theta_i cos theta_o their error of f can rise with order), "
      "scored as rel_rms of f at fresh uniform "
      f"pairs (seed 2, {halfdiff[HD_CASES[0][0]][0]['n']} with theta_i, theta_o <= 80 deg), split into "
      "non-grazing (theta_i <= 70 deg) and grazing incidence; set-up as in docs/HALFDIFF.md.\n")
    for name, desc, _ in HD_CASES:
        w(f"Cook-Torrance {name} ({desc}):\n")
        w("| family | target | order | coefficients | rel_rms (theta <= 80 deg) | non-grazing | grazing |")
        w("| --- | --- | --- | --- | --- | --- | --- |")
        for r in halfdiff[name]:
            w(f"| {r['family']} | {r.get('target', 'brdf-coscos')} | {r['order']} | {r['k']} | {fmt_pct(r['all'])} | "
              f"{fmt_pct(r['ng'])} | {fmt_pct(r['g'])} |")
        w("")

    # ---- evaluation cost and reciprocity filtering (claims 14, 15)
    write_extra_sections(w, extra)
    w("## Sanity checks (applied on every run; `ctest -R tools.paper_quick` on a reduced configuration)\n")
    w(f"- Oren-Nayar sigma = 0 (the constant 1/pi): e_0 = 1 to {TOL_LAMBERT:g} at every incidence (measured "
      f"{lambert_dev:.1e}).")
    w(f"- 0 <= e_N <= 1 (to {TOL_BESSEL:g}) and e_N, E_N non-decreasing in N, for every BRDF and incidence.")
    w(f"- Doubling either rule changes no averaged e_N by more than {TOL_DOUBLING:g}.")
    w("- Known answers: a random combination of isotropic-hsh (order 3) or zernike-iso (order 4) functions has "
      "E_N = the sum of its squared coefficients of order <= N (measured relative error "
      + ", ".join(f"{k['family']} {k['max_rel_err_E']:.1e}" for k in S["checks"]["known_answer"]) +
      ") and slice fraction 1 from its order on; the function counts equal `BasisSize`.")
    w(f"- An independent reference: the slice of Oren-Nayar sigma {rs['sigma']:g} at theta_i = {rs['theta_i_deg']:g} deg "
      "recomputed in this script with scipy's `lpmv` (Condon-Shortley sign squared away), the factorial Zernike "
      f"sum and numpy Gauss-Legendre; e_0..e_6 of both families agree with paper_study to {ref_dev:.1e} "
      f"(tolerance {TOL_REFERENCE:g}).")
    w("")
    w("")
    return rep.write(os.path.join(paths.out_dir, "PAPER.md"))


def zernike_wins_paragraph(S):
    """Why Zernike wins where it does, scoped to where it does (issue 20 point 4)."""
    d = paper_claims.StudyData(S)
    t = paper_claims.slice_tally(d, "ng", "count")
    to = paper_claims.slice_tally(d, "ng", "order")
    won = {g: t.where("hsh", g) for g in t.groups()}
    tied = {g: t.where("tie", g) for g in t.groups()}
    exc = "; ".join(f"{g}: HSH better at {paper_claims._cases(c)}" for g, c in won.items() if c)
    ties = "; ".join(f"{g}: ties at {paper_claims._cases(c)}" for g, c in tied.items() if c)
    return ("**Why Zernike wins where it does.** Every HSH function with m != 0 vanishes on the horizon: "
            "P_n^m(2 cos theta - 1) carries the factor (1 - x^2)^(m/2) = (4 cos theta (1 - cos theta))^(m/2), "
            "zero at theta = 90 deg (the hemisphere's rim is mapped to a pole of the sphere). So no finite HSH "
            "expansion varies in azimuth at the rim, while Zernike's R_n^l(1) = 1 does; Oren-Nayar varies there "
            "through max(0, cos dphi) sin theta_o tan theta_i, Cook-Torrance through its lobe as theta_i grows. "
            "This explains the results for Oren-Nayar and the skin distribution (claims 1-2); it is not a "
            "general law. At equal numbers of functions (non-grazing) the exceptions in these runs are: "
            + (exc or "none") + (f"; and {ties}" if ties else "") + f". Counted over every BRDF and order "
            f"(non-grazing slices), HSH is better in {t.count('hsh')} of {t.total()} comparisons at equal numbers of "
            f"functions and in {to.count('hsh')} of {to.total()} at equal order, where it has more functions "
            "(claims 3, 9, 10).\n")


def write_extra_sections(w, extra):
    cost, recip = extra.get("cost"), extra.get("filtering")
    w("## Evaluation cost of the bases\n")
    if cost:
        w(f"`basis_bench --benchmark_filter=BM_BasisEvaluate --benchmark_repetitions={cost['repetitions']}` "
          "(tools/bench/basis_bench.cpp; one thread, medians, design-matrix rows per second and, times the number "
          "of functions, function values per second)"
          + (f"; load average {cost['load'][0]:.1f} before, {cost['load'][1]:.1f} after" if cost.get("load") else "")
          + ":\n")
        w("| family | order | functions | rows/s | function values/s |")
        w("| --- | --- | --- | --- | --- |")
        for c in sorted(cost["runs"], key=lambda c: (c["family"], c["order"])):
            w(f"| {c['family']} | {c['order']} | {c['size']} | {c['rows_per_s']:.3g} | "
              f"{c['rows_per_s'] * c['size']:.3g} |")
        w("\nGoogle Benchmark reports CPU time, but on a loaded machine the two vCPUs' caches and memory bandwidth "
          "are shared: design blocks of ~100 MB and more (helmholtz-hsh orders 8 and 16) are the first to slow down. "
          "Compare with the quiet-machine table in the README (`tools/bench/run_basis_bench.sh`) before trusting "
          "a ratio at those sizes.\n")
    else:
        w("Not measured in this run (basis_bench not given).\n")
    w("## Reciprocity filtering\n")
    if recip:
        w(f"`hshfit fit --basis {recip['basis']} --order {recip['order']} --solver qr --lambda 0` on "
          f"{recip['samples']} uniform samples of {recip['brdf']}, seed 1 (the basis represents it exactly, so "
          "whatever the projection removes comes from the noise or the injected part), with relative "
          "noise (`synth --noise`) or an injected non-reciprocal part (`synth --nonreciprocal EPS`); the fit's "
          "`nonreciprocal_energy_fraction` is the energy the reciprocal projection removed (what the "
          "non-reciprocal complement would add) over sum y^2; fresh rel_rms against the noise-free truth "
          f"(seed 2, theta <= {SCORE_MAX_THETA_DEG:g} deg).\n")
        w("| noise | injected eps | coefficients (complement) | removed energy / sum y^2 | fresh rel_rms |")
        w("| --- | --- | --- | --- | --- |")
        for r in recip["runs"]:
            w(f"| {r['noise']:g} | {r['inject']:g} | {r['k']} ({r['k_complement']}) | {r['nonrec_fraction']:.3e} | "
              f"{fmt_pct(r['fresh_rel_rms'])} |")
        w("\nA reciprocal projection can remove only the part of the noise that lies in the complement's span: "
          "about k_complement / S of the noise energy sigma^2 for white noise, the rest of the noise is left in "
          "the residual by any model smaller than the data.\n")
    else:
        w("Not measured in this run.\n")


def main(argv=None):
    args = parse_args(argv)
    try:
        paths = Paths(args)
        S, t_study = run_study(args, paths)
        failures, info = sanity_checks(S)
        hshfit = Hshfit(paths.hshfit, paths.work)
        t0 = time.time()
        halfdiff = run_halfdiff(args, hshfit, paths.work)
        extra = run_extra(args, paths, hshfit, paths.work)
        t_fits = time.time() - t0
    except ToolError as e:
        sys.exit(f"paper_study.py: {e}")
    for name, rows in halfdiff.items():
        for r in rows:
            if not (0 <= r["all"] < 10 and r["n"] > 0):
                failures.append(f"halfdiff {name} {r}")
    claims = paper_claims.build_claims(S, halfdiff, (extra.get("cost") or {}).get("runs"), extra.get("filtering"))
    for c in claims:
        if c.verdict not in paper_claims.VERDICTS or not c.claim or (c.verdict != paper_claims.NOT_TESTABLE
                                                                      and not c.numbers):
            failures.append(f"claim row incomplete: {c}")
    if failures:
        print("paper_study.py: sanity checks FAILED:", file=sys.stderr)
        for f in failures:
            print("  " + f, file=sys.stderr)
        sys.exit(1)
    figs = draw_figures(S, halfdiff, paths.fig_dir)
    report = write_report(args, paths, S, halfdiff, extra, claims, info, (t_study, t_fits))
    print(json.dumps({"ok": True, "report": report, "figures": figs, "study_s": round(t_study, 2),
                      "fits_s": round(t_fits, 2), "verdicts": {c.key: c.verdict for c in claims}}))


if __name__ == "__main__":
    main()

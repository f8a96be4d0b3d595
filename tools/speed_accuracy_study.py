#!/usr/bin/python3
"""Speed against accuracy of hshfit's solvers (issue 7, item 1).

For each solver x basis family / order x sample count, fit synthetic
Cook-Torrance (the paper's skin means) and Oren-Nayar (sigma = 0.5) data with
1 % noise, then measure the error of the fitted model on FRESH noise-free
samples (another seed) with theta_i, theta_o <= 80 degrees; chart fit time
against that error with the Pareto front (non-dominated points) marked. A
second chart compares `fit --auto` with fixed orders.

Drives the `hshfit` CLI only (synth, fit --json, eval --json). Writes
OUT/SPEED_ACCURACY.md, OUT/figures/speed_accuracy_*.png and the raw numbers in
OUT/figures/speed_accuracy_results.csv.

Usage:
  tools/speed_accuracy_study.py [--hshfit PATH] [--out docs]        # full study (~25 min)
  tools/speed_accuracy_study.py --quick --check --out /tmp/sa-quick  # seconds (the ctest)
--quick refuses to write into the repository's docs/ directory.
"""
import argparse
import csv
import json
import math
import os
import platform
import signal
import subprocess
import sys
import tempfile
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.ticker import FuncFormatter, LogLocator  # noqa: E402


def percent_axis(ax):
    """Log error axis labelled in percent, with labelled minor ticks when the range is small."""
    f = FuncFormatter(lambda y, _: f"{100 * y:.3g}%")
    ax.yaxis.set_major_formatter(f)
    ax.yaxis.set_minor_locator(LogLocator(base=10, subs=(2, 3, 5)))
    ax.yaxis.set_minor_formatter(f)
    ax.tick_params(axis="y", which="minor", labelsize=7)
    ax.tick_params(axis="both", which="major", labelsize=8)
    ax.xaxis.set_major_formatter(FuncFormatter(lambda x, _: f"{x:g}"))
    ax.xaxis.set_minor_formatter(FuncFormatter(lambda x, _: ""))


def label_narrow_axes(fig):
    """Time axes spanning less than ~1.5 decades also get minor tick labels (2, 5)."""
    for ax in fig.axes:
        lo, hi = ax.get_xlim()
        if lo > 0 and hi / lo < 30:
            ax.xaxis.set_minor_locator(LogLocator(base=10, subs=(2, 5)))
            ax.xaxis.set_minor_formatter(FuncFormatter(lambda x, _: f"{x:g}"))
            ax.tick_params(axis="x", which="minor", labelsize=7)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# --------------------------------------------------------------------------
# Configuration
# --------------------------------------------------------------------------

BRDFS = {
    # key: (title, synth arguments)
    "ct": ("Cook-Torrance, skin means (rho_s 0.3753, m 0.3032, n 1.4433)", ["--model", "cook-torrance"]),
    "on": ("Oren-Nayar, sigma = 0.5, rho = 1", ["--model", "oren-nayar", "--sigma", "0.5", "--rho", "1"]),
}
NOISE = 0.01          # relative Gaussian noise of the training samples
TRAIN_SEED = 1
FRESH_SEED = 977      # another seed: the error samples are not the training samples
FRESH_SAMPLES = 20000  # noise-free; about 68 % of uniform pairs have theta_i, theta_o <= 80 deg
MAX_THETA_DEG = 80    # error domain (CONVENTIONS 5: f is unbounded towards grazing)
# Flags of every timed fit: the physical checks, the non-reciprocal energy check
# (a joint fit with the complement, ~3x the Gram) and the covariance are
# diagnostics, not solving; they are switched off so that the time is
# read + build + solve + statistics + write.
FIT_FLAGS = ["--no-checks", "--no-complement", "--no-covariance", "-q", "--json"]

ALL_SOLVERS = ["qr", "colpiv-qr", "cod", "llt", "ldlt", "svd", "tsqr", "ceres-dense-qr",
               "ceres-sparse-normal-cholesky", "ceres-cgnr", "lsqr", "sparse-qr"]
SOLVER_KIND = {
    "qr": "Householder QR (Eigen), holds S x P (runs as tsqr above 2e8 doubles)",
    "colpiv-qr": "column-pivoting QR (rank revealing), holds S x P",
    "cod": "complete orthogonal decomposition (rank revealing, minimum norm), holds S x P",
    "llt": "normal equations + Cholesky, streamed (never holds S x P)",
    "ldlt": "normal equations + LDL^T, streamed",
    "svd": "SVD (Eigen BDCSVD) of S x P",
    "tsqr": "tall-skinny QR over streamed row blocks (LAPACK)",
    "ceres-dense-qr": "Ceres, one residual block per sample, DENSE_QR",
    "ceres-sparse-normal-cholesky": "Ceres, SPARSE_NORMAL_CHOLESKY",
    "ceres-cgnr": "Ceres, CGNR (iterative, Jacobi preconditioner)",
    "lsqr": "LSQR (iterative, matrix-free products with the held S x P)",
    "sparse-qr": "Eigen SparseQR of the design with zeros dropped",
}

# Largest sample count per solver in the full study, and the reason. The
# fast (streamed / BLAS-3) solvers run to 1e6; the others are capped where a
# single fit would take minutes on this loaded 2-core machine or hold
# gigabytes. Within the cap, the largest models are also bounded by
# MAX_WORK (S * P^2 floating-point work units) where given.
SOLVER_CAPS = {
    "llt": (10**6, None, ""),
    "ldlt": (10**6, None, ""),
    "tsqr": (10**6, None, ""),
    "qr": (10**6, 1.1e10, "Eigen's Householder QR is ~4x the normal equations' work and holds the design"),
    "colpiv-qr": (10**5, None, "pivoted QR is BLAS-2 bound; 1e6 x P held in memory"),
    "cod": (10**5, None, "as colpiv-qr"),
    "svd": (10**5, 3e9, "BDCSVD of S x P: several times QR's cost"),
    "ceres-dense-qr": (10**4, None, "Ceres builds one residual block per sample and a dense Jacobian copy"),
    "ceres-sparse-normal-cholesky": (10**4, 1.1e9, "as ceres-dense-qr; the underdetermined helmholtz-hsh 6 at "
                                     "S = 1e3 (S P^2 = 1.5e9) ran for minutes in a trial before this study (CHOLMOD: not positive definite)"),
    "ceres-cgnr": (10**4, 1.1e9, "as ceres-dense-qr, plus up to 10 P CG iterations; helmholtz-hsh 6 at S = 1e3 "
                   "ran for minutes in a trial"),
    "lsqr": (10**4, 3e9, "up to 20 P + 100 iterations of two S x P products each"),
    "sparse-qr": (10**4, 1e9, "the design is dense (few zeros): SparseQR does dense work with sparse overhead"),
}

FULL = dict(
    sample_counts=[10**3, 10**4, 10**5, 10**6],
    solvers=ALL_SOLVERS,
    # (family, order, largest S); helmholtz-hsh order 6 (1225 coefficients)
    # is underdetermined at S = 1e3: that is where the failures show.
    models=[("isotropic-hsh", 2, None), ("isotropic-hsh", 4, None), ("isotropic-hsh", 6, None),
            ("isotropic-hsh", 8, None), ("helmholtz-hsh", 2, None), ("helmholtz-hsh", 4, 10**5),
            ("helmholtz-hsh", 6, 10**3), ("zernike-iso", 6, None), ("zernike-iso", 12, None)],
    check_point=("ct", "isotropic-hsh", 4, 10**4),
    order_check=("ct", "isotropic-hsh", 2, 6, 10**4),
    auto_samples=10**4,
    auto_settings=[("auto (defaults: all families, max order 16, <= 600 coefficients)", []),
                   ("auto --families isotropic-hsh,zernike-iso --max-order 10",
                    ["--families", "isotropic-hsh,zernike-iso", "--max-order", "10"]),
                   ("auto --families isotropic-hsh --max-order 8", ["--families", "isotropic-hsh", "--max-order", "8"])],
    auto_fixed=[("isotropic-hsh", list(range(1, 13))), ("zernike-iso", [2, 4, 6, 8, 10, 12]),
                ("halfdiff-hsh", [2, 4, 6, 8, 10]), ("helmholtz-hsh", [2, 4])],
    weighting=dict(sample_counts=[10**3, 10**4, 10**5], models=[("isotropic-hsh", 2), ("isotropic-hsh", 6),
                                                                   ("isotropic-hsh", 10)], solver="llt"),
)
QUICK = dict(
    sample_counts=[1000, 2000],
    solvers=["qr", "llt"],
    models=[("isotropic-hsh", 2, None), ("isotropic-hsh", 6, None)],
    check_point=("ct", "isotropic-hsh", 2, 2000),
    order_check=("ct", "isotropic-hsh", 2, 6, 2000),
    auto_samples=1000,
    auto_settings=[("auto --families isotropic-hsh --max-order 4", ["--families", "isotropic-hsh", "--max-order", "4"])],
    auto_fixed=[("isotropic-hsh", [1, 2, 3, 4, 5, 6])],
    weighting=dict(sample_counts=[1000, 2000], models=[("isotropic-hsh", 2), ("isotropic-hsh", 6)], solver="llt"),
)

SOLVER_COLOURS = {s: c for s, c in zip(ALL_SOLVERS, [
    "#1f77b4", "#aec7e8", "#17becf", "#d62728", "#ff9896", "#9467bd",
    "#2ca02c", "#ff7f0e", "#ffbb78", "#8c564b", "#e377c2", "#7f7f7f"])}
FAMILY_SHORT = {"isotropic-hsh": "iso HSH", "helmholtz-hsh": "aniso HSH", "zernike-iso": "Zernike",
                "halfdiff-hsh": "half/diff HSH"}
OFF_SCALE = 1.0  # errors above 100 % are drawn in a band at the top of the charts
MODEL_MARKERS = ["o", "s", "^", "v", "D", "P", "p", "*", "h", "<", ">"]


# --------------------------------------------------------------------------
# Running hshfit
# --------------------------------------------------------------------------

class Runner:
    def __init__(self, hshfit, tmp):
        self.hshfit = hshfit
        self.tmp = tmp
        self.log = []

    def run(self, args):
        """Runs hshfit; returns (returncode, parsed JSON or None, stderr, wall seconds)."""
        cmd = [self.hshfit, *map(str, args)]
        t0 = time.perf_counter()
        r = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        j = None
        if r.returncode == 0:
            try:
                j = json.loads(r.stdout)
            except json.JSONDecodeError:
                return 1, None, "unparsable JSON from: " + " ".join(cmd), wall
        return r.returncode, j, r.stderr.strip(), wall

    def must(self, args):
        rc, j, err, wall = self.run(args)
        if rc != 0:
            sys.exit(f"hshfit {' '.join(map(str, args))} failed ({rc}): {err}")
        return j, wall


def synth(runner, brdf, samples, seed, noise):
    path = os.path.join(runner.tmp, f"{brdf}-{samples}-{seed}.h5")
    if not os.path.exists(path):
        # With noise, --with-sigma stores the known 1-sigma (noise * |f|): the
        # fits are then weighted by 1 / sigma (the maximum-likelihood fit for
        # relative noise); see WEIGHTING in the report for the unweighted fit.
        runner.must(["synth", "-o", path, *BRDFS[brdf][1], "--samples", samples, "--seed", seed,
                     "--noise", noise, *(["--with-sigma"] if noise > 0 else []), "--json"])
    return path


def fresh_error(runner, model, fresh):
    j, _ = runner.must(["eval", model, fresh, "--max-theta-deg", MAX_THETA_DEG, "--json"])
    return j


def fit_and_score(runner, data, fresh, fit_args, tag):
    """One timed fit and its fresh error. Returns a dict (status ok/failed)."""
    model = os.path.join(runner.tmp, f"model-{tag}.h5")
    if os.path.exists(model):
        os.remove(model)
    rc, j, err, wall = runner.run(["fit", data, "-o", model, *fit_args, *FIT_FLAGS])
    row = {"wall_s": wall}
    if rc != 0:
        row.update(status="failed", message=(err.splitlines() or ["exit %d" % rc])[-1].replace("hshfit: ", "").replace("error: ", ""))
        return row, None
    e = fresh_error(runner, model, fresh)
    row.update(status="ok", message="; ".join(j.get("warnings", [])), time_s=j["time_s"],
               time_build_s=j.get("time_build_s", float("nan")), time_solve_s=j.get("time_solve_s", float("nan")),
               solver_used=j["solver"], n_coefficients=j["n_coefficients"], condition=j.get("condition"),
               rank=j.get("rank"), train_rel_rms=j["train"]["rel_rms"], rel_rms=e["rel_rms"], nrmse=e["nrmse"],
               fresh_n=e["n_samples"])
    if not (math.isfinite(e["rel_rms"]) and math.isfinite(e["nrmse"])):
        row.update(status="failed", message="non-finite fresh error " + row["message"])
    os.remove(model)
    return row, j


# --------------------------------------------------------------------------
# Pareto front
# --------------------------------------------------------------------------

def tie(e):
    """Errors equal to 9 significant digits are ties: the solvers agree to
    ~1e-14 where they all succeed, and such differences are not accuracy."""
    return float(f"{e:.9g}")


def pareto(points):
    """Indices of the non-dominated points of [(time, error)]: no other point
    has time <= and error <= with one of them strictly smaller."""
    points = [(t, tie(e)) for t, e in points]
    order = sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1]))
    front, best = [], math.inf
    for i in order:
        if points[i][1] < best:
            front.append(i)
            best = points[i][1]
    return front


def dominated(points, i):
    points = [(t, tie(e)) for t, e in points]
    t, e = points[i]
    return any((tt <= t and ee <= e and (tt < t or ee < e)) for k, (tt, ee) in enumerate(points) if k != i)


# --------------------------------------------------------------------------
# Study
# --------------------------------------------------------------------------

def n_coefficients(family, order):
    """Basis sizes of CONVENTIONS 3 (checked against the fit's n_coefficients)."""
    N = order
    if family == "isotropic-hsh":
        return (N + 1) * (N + 2) * (N + 3) // 6
    if family == "helmholtz-hsh":
        K = (N + 1) ** 2
        return K * (K + 1) // 2
    if family == "zernike-iso":
        return sum(1 for m in range(N + 1) for n in range(m + 1) for l in range(n + 1)
                   if (n - l) % 2 == 0 and (m - l) % 2 == 0)
    if family == "halfdiff-hsh":
        return (N + 1) * sum(p // 2 + 1 for p in range(N + 1))
    return None


def planned(cfg):
    """All (brdf, family, order, S, solver) runs, and the skipped ones with reasons."""
    runs, skipped = [], []
    for brdf in BRDFS:
        for fam, order, smax in cfg["models"]:
            for S in cfg["sample_counts"]:
                if smax is not None and S > smax:
                    continue
                for solver in cfg["solvers"]:
                    cap_s, cap_work, why = SOLVER_CAPS[solver]
                    runs.append((brdf, fam, order, S, solver, cap_s, cap_work, why))
    return runs


def main_study(runner, cfg, log):
    rows = []
    fresh = {b: synth(runner, b, FRESH_SAMPLES, FRESH_SEED, 0) for b in BRDFS}
    plan = planned(cfg)
    sizes = {}
    t_start = time.time()
    for k, (brdf, fam, order, S, solver, cap_s, cap_work, why) in enumerate(plan):
        base = dict(brdf=brdf, family=fam, order=order, S=S, solver=solver)
        P = sizes.get((fam, order)) or n_coefficients(fam, order)
        if S > cap_s or (cap_work is not None and P is not None and S * P * P > cap_work):
            rows.append(dict(base, n_coefficients=P, status="skipped", message=why))
            continue
        data = synth(runner, brdf, S, TRAIN_SEED, NOISE)
        row, j = fit_and_score(runner, data, fresh[brdf], ["--basis", fam, "--order", order, "--solver", solver],
                               f"{brdf}-{fam}-{order}-{S}-{solver}")
        if j is not None:
            sizes[(fam, order)] = j["n_coefficients"]
            if "ran as tsqr" in row["message"]:
                row["solver_used"] = "qr->tsqr"
        row.setdefault("n_coefficients", P)
        rows.append(dict(base, **row))
        log(f"[{k + 1}/{len(plan)} {time.time() - t_start:6.0f}s] {brdf} {fam} {order} S={S} {solver}: "
            f"{row['status']} wall {row['wall_s']:.3f}s" +
            (f" rel_rms {row['rel_rms']:.4g}" if row["status"] == "ok" else f" ({row['message']})"))
    return rows


def weighting_study(runner, cfg, log):
    """The same files fitted with the stored sigma (weighted) and with --no-sigma."""
    rows = []
    wc = cfg["weighting"]
    for brdf in BRDFS:
        fresh = synth(runner, brdf, FRESH_SAMPLES, FRESH_SEED, 0)
        for S in wc["sample_counts"]:
            data = synth(runner, brdf, S, TRAIN_SEED, NOISE)
            for fam, order in wc["models"]:
                for weighted in (True, False):
                    extra = [] if weighted else ["--no-sigma"]
                    row, _ = fit_and_score(runner, data, fresh, ["--basis", fam, "--order", order, "--solver",
                                                                 wc["solver"], *extra], f"w-{brdf}-{S}-{order}")
                    rows.append(dict(brdf=brdf, family=fam, order=order, S=S, weighted=weighted, **row))
                    log(f"[weighting] {brdf} S={S} {fam} {order} weighted={weighted}: {row['status']}")
    return rows


def auto_study(runner, cfg, log):
    rows = []
    S = cfg["auto_samples"]
    for brdf in BRDFS:
        fresh = synth(runner, brdf, FRESH_SAMPLES, FRESH_SEED, 0)
        data = synth(runner, brdf, S, TRAIN_SEED, NOISE)
        for fam, orders in cfg["auto_fixed"]:
            for order in orders:
                row, _ = fit_and_score(runner, data, fresh, ["--basis", fam, "--order", order, "--solver", "qr"],
                                       f"auto-{brdf}-{fam}-{order}")
                rows.append(dict(brdf=brdf, setting="fixed", family=fam, order=order, S=S, **row))
                log(f"[auto] {brdf} fixed {fam} {order}: {row['status']} wall {row['wall_s']:.3f}s")
        for label, extra in cfg["auto_settings"]:
            row, j = fit_and_score(runner, data, fresh, ["--auto", *extra], f"auto-{brdf}-{len(rows)}")
            if j is not None:
                c = j["auto"]["chosen"]
                row.update(family=c["basis"], order=c["order"], target=c["target"], lambda_=c["lambda"],
                           n_candidate_coefficients=c["n_coefficients"], n_kept=c.get("n_kept", c["n_coefficients"]),
                           cv_rel_rms=c["cv_rel_rms"], n_candidates=len(j["auto"]["candidates"]),
                           selection_s=j["auto"]["time_s"])
            rows.append(dict(brdf=brdf, setting=label, S=S, **row))
            log(f"[auto] {brdf} {label}: {row['status']} wall {row['wall_s']:.2f}s")
    return rows


# --------------------------------------------------------------------------
# Figures
# --------------------------------------------------------------------------

def model_key(r):
    return (r["family"], r["order"])


def model_label(key, sizes):
    fam, order = key
    p = sizes.get(key)
    return f"{FAMILY_SHORT.get(fam, fam)} {order}" + (f" ({p})" if p else "")


def speed_figure(rows, brdf, cfg, path):
    ok = [r for r in rows if r["brdf"] == brdf and r["status"] == "ok"]
    counts = cfg["sample_counts"]
    models = [(f, o) for f, o, _ in cfg["models"]]
    sizes = {model_key(r): r["n_coefficients"] for r in ok}
    markers = {m: MODEL_MARKERS[i % len(MODEL_MARKERS)] for i, m in enumerate(models)}
    measures = [("rel_rms", "fresh rel_rms"), ("nrmse", "fresh nrmse")]
    fig, axes = plt.subplots(len(measures), len(counts), figsize=(3.4 * len(counts) + 2.6, 6.6),
                             squeeze=False, sharey="row")
    failed = [r for r in rows if r["brdf"] == brdf and r["status"] == "failed"]
    fronts = {}
    for ci, S in enumerate(counts):
        pts = [r for r in ok if r["S"] == S]
        for mi, (key, ylabel) in enumerate(measures):
            ax = axes[mi][ci]
            offscale = any(r[key] > OFF_SCALE for r in ok) or failed
            vals = [r[key] for r in ok if r[key] <= OFF_SCALE]
            for r in pts:
                off = r[key] > OFF_SCALE
                col = SOLVER_COLOURS[r["solver"]]
                ax.scatter(r["wall_s"], min(r[key], OFF_SCALE * 1.35), marker=markers[model_key(r)], s=34,
                           alpha=0.85, zorder=3, facecolors="none" if off else col, edgecolors=col if off else "none")
            for r in failed:
                if r["S"] == S:
                    ax.scatter(r["wall_s"], OFF_SCALE * 2.0, marker="x", s=30, color=SOLVER_COLOURS[r["solver"]],
                               zorder=3)
            if offscale:
                ax.axhline(OFF_SCALE, color="0.5", lw=0.6, ls="--")
            if vals:  # explicit limits: the same for every panel of a row
                ax.set_ylim(min(vals) / 1.25, OFF_SCALE * 2.6 if offscale else max(vals) * 1.25)
                if ci == 0:
                    ax.text(0.02, OFF_SCALE * 1.15, f"hollow: > {OFF_SCALE:g} (drawn at the line); x: failed",
                            transform=ax.get_yaxis_transform(), fontsize=6.5, color="0.3")
            if pts:
                xy = [(r["wall_s"], r[key]) for r in pts]
                fr = pareto(xy)
                fronts[(S, key)] = [pts[i] for i in fr]
                fx = [xy[i][0] for i in fr]
                fy = [xy[i][1] for i in fr]
                ax.step(fx, fy, where="post", color="k", lw=1.0, zorder=2)
                ax.scatter(fx, fy, s=90, facecolors="none", edgecolors="k", lw=1.0, zorder=4)
            ax.set_xscale("log")
            ax.set_yscale("log")
            percent_axis(ax)
            ax.grid(True, which="both", alpha=0.25)
            if mi == 0:
                ax.set_title(f"S = {S:.0e}".replace("e+0", "e"), fontsize=10)
            if mi == len(measures) - 1:
                ax.set_xlabel("fit wall time (s)")
            if ci == 0:
                ax.set_ylabel(ylabel + f"\n(theta <= {MAX_THETA_DEG} deg)")
    solvers_present = [s for s in cfg["solvers"] if any(r["solver"] == s for r in ok)]
    h1 = [Line2D([], [], ls="", marker="o", color=SOLVER_COLOURS[s], label=s) for s in solvers_present]
    h2 = [Line2D([], [], ls="", marker=markers[m], color="0.35", label=model_label(m, sizes)) for m in models
          if m in sizes]
    h3 = [Line2D([], [], color="k", lw=1, marker="o", mfc="none", label="Pareto front")]
    l1 = fig.legend(handles=h1, title="solver (colour)", loc="upper left", bbox_to_anchor=(0.845, 0.92),
                    fontsize=7.5, title_fontsize=8, frameon=False)
    fig.legend(handles=h2 + h3, title="family order (P) (marker)", loc="lower left",
               bbox_to_anchor=(0.845, 0.02), fontsize=7.5, title_fontsize=8, frameon=False)
    fig.add_artist(l1)
    fig.suptitle(f"{BRDFS[brdf][0]}, {NOISE * 100:.0f} % noise: fit time against error on fresh samples",
                 fontsize=11)
    fig.subplots_adjust(left=0.085, right=0.84, top=0.9, bottom=0.09, wspace=0.08, hspace=0.12)
    label_narrow_axes(fig)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return fronts


def auto_figure(arows, path):
    fig, axes = plt.subplots(1, len(BRDFS), figsize=(12, 6.6), squeeze=False)
    fronts = {}
    fams = []
    for r in arows:
        if r["setting"] == "fixed" and r["family"] not in fams:
            fams.append(r["family"])
    fam_col = {f: c for f, c in zip(fams, ["#1f77b4", "#2ca02c", "#9467bd", "#8c564b"])}
    for bi, brdf in enumerate(BRDFS):
        ax = axes[0][bi]
        ok = [r for r in arows if r["brdf"] == brdf and r["status"] == "ok"]
        for f in fams:
            pts = sorted([r for r in ok if r["setting"] == "fixed" and r["family"] == f], key=lambda r: r["order"])
            ax.plot([r["wall_s"] for r in pts], [r["rel_rms"] for r in pts], "-o", color=fam_col[f], ms=4, lw=1,
                    label=f"fixed order, {FAMILY_SHORT.get(f, f)} (qr)")
            for r in pts:
                ax.annotate(str(r["order"]), (r["wall_s"], r["rel_rms"]), fontsize=6.5, color=fam_col[f],
                            xytext=(2, 2), textcoords="offset points")
        autos = [r for r in ok if r["setting"] != "fixed"]
        for ai, r in enumerate(autos):
            ax.scatter(r["wall_s"], r["rel_rms"], marker="*", s=180, color=["#d62728", "#ff7f0e", "#e377c2"][ai % 3],
                       zorder=5, label=f"{r['setting']}\n  -> {FAMILY_SHORT.get(r['family'], r['family'])} "
                                       f"{r['order']} {r['target']}")
        xy = [(r["wall_s"], r["rel_rms"]) for r in ok]
        fr = pareto(xy)
        fronts[brdf] = [ok[i] for i in fr]
        ax.step([xy[i][0] for i in fr], [xy[i][1] for i in fr], where="post", color="k", lw=0.8, zorder=1)
        ax.scatter([xy[i][0] for i in fr], [xy[i][1] for i in fr], s=80, facecolors="none", edgecolors="k", zorder=6)
        ax.set_xscale("log")
        ax.set_yscale("log")
        percent_axis(ax)
        ax.grid(True, which="both", alpha=0.25)
        ax.set_xlabel("fit wall time (s)")
        ax.set_ylabel(f"fresh rel_rms (theta <= {MAX_THETA_DEG} deg)")
        S = ok[0]["S"] if ok else 0
        ax.set_title(f"{BRDFS[brdf][0].split(',')[0]}{', sigma 0.5' if brdf == 'on' else ''}, S = {S}", fontsize=10)
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, frameon=False)
    fig.suptitle("Model selection: fit --auto against fixed orders (black rings: Pareto front)", fontsize=11)
    fig.tight_layout()
    label_narrow_axes(fig)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return fronts


# --------------------------------------------------------------------------
# Checks (--check)
# --------------------------------------------------------------------------

def run_checks(rows, arows, fronts, cfg):
    failures = []

    def expect(cond, what):
        if not cond:
            failures.append(what)

    ok = [r for r in rows if r["status"] == "ok"]
    expect(len(ok) > 0, "no successful fit")
    for r in ok + [a for a in arows if a["status"] == "ok"]:
        expect(r["wall_s"] > 0 and r["time_s"] > 0, f"non-positive time {r}")
        expect(r["rel_rms"] > 0 and r["nrmse"] > 0, f"non-positive error {r}")
    # Solvers agree at a well-conditioned point: the design's condition is
    # O(1-10) there, so direct solvers agree to ~1e-14 in the coefficients
    # and the iterative ones stop at a relative residual of 1e-14; a 1e-6
    # relative spread of the fresh error leaves room for Ceres' stopping rule.
    brdf, fam, order, S = cfg["check_point"]
    pts = [r for r in ok if (r["brdf"], r["family"], r["order"], r["S"]) == (brdf, fam, order, S)]
    expect(len(pts) >= 2, f"fewer than two solvers succeeded at {cfg['check_point']}")
    if pts:
        ref = min(r["rel_rms"] for r in pts)
        for r in pts:
            expect(abs(r["rel_rms"] - ref) <= 1e-6 * ref,
                   f"{r['solver']} fresh rel_rms {r['rel_rms']} differs from {ref} by more than 1e-6 relative")
    # More coefficients fit Cook-Torrance's specular lobe better: order 6
    # must beat order 2 for every solver (the gap is a factor of several).
    brdf, fam, lo, hi, S = cfg["order_check"]
    for solver in cfg["solvers"]:
        a = [r for r in ok if (r["brdf"], r["family"], r["order"], r["S"], r["solver"]) == (brdf, fam, lo, S, solver)]
        b = [r for r in ok if (r["brdf"], r["family"], r["order"], r["S"], r["solver"]) == (brdf, fam, hi, S, solver)]
        if a and b:
            expect(b[0]["rel_rms"] < a[0]["rel_rms"],
                   f"{solver}: order {hi} rel_rms {b[0]['rel_rms']} not below order {lo} {a[0]['rel_rms']}")
        elif solver in ("qr", "llt"):
            expect(False, f"{solver}: order check points missing at S={S}")
    # Pareto fronts: non-empty, and no front point is dominated.
    for name, (pts, front) in fronts.items():
        expect(len(front) > 0, f"empty Pareto front {name}")
        xy = [(t, e) for t, e in pts]
        for i in front:
            expect(not dominated(xy, i), f"Pareto front {name}: point {xy[i]} is dominated")
    # Every auto run produced a model with a finite fresh error.
    for a in arows:
        if a["setting"] != "fixed":
            expect(a["status"] == "ok", f"auto run failed: {a}")
    return failures


# --------------------------------------------------------------------------
# Report
# --------------------------------------------------------------------------

def fmt_S(S):
    """Sample counts as 1000, 1e4, 1e5, 1e6."""
    S = int(S)
    if S >= 10**4 and S == 10 ** (len(str(S)) - 1):
        return f"1e{len(str(S)) - 1}"
    return str(S)


def short(msg, n=160):
    """First clause of a hshfit message, without its 'error: ' prefix."""
    msg = msg.replace("error: ", "").split("; ")[0]
    return msg if len(msg) <= n else msg[:n - 3] + "..."


def fmt_s(x):
    return f"{x:.3g}"


def pct(x):
    return f"{100 * x:.3g} %"


def median(xs):
    xs = sorted(xs)
    n = len(xs)
    if n == 0:
        return float("nan")
    return xs[n // 2] if n % 2 else 0.5 * (xs[n // 2 - 1] + xs[n // 2])


def write_csv(rows, arows, wrows, path):
    keys = ["brdf", "setting", "family", "order", "n_coefficients", "S", "solver", "solver_used", "status", "wall_s",
            "time_s", "time_build_s", "time_solve_s", "rel_rms", "nrmse", "train_rel_rms", "condition", "rank",
            "target", "lambda_", "n_kept", "cv_rel_rms", "selection_s", "message"]
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow(dict(r, setting="grid"))
        for r in arows:
            w.writerow(r)
        for r in wrows:
            w.writerow(dict(r, setting="weighted" if r["weighted"] else "unweighted (--no-sigma)", solver="llt"))


def summary(rows, arows, cfg, p):
    """Findings computed from the numbers (nothing here is typed in by hand)."""
    ok = [r for r in rows if r["status"] == "ok"]
    counts = cfg["sample_counts"]
    p("## Summary (computed from the numbers below)\n")
    # Agreement between solvers where the problem is well determined.
    worst, n_pts = (0.0, None), 0
    groups = {}
    for r in ok:
        if r["S"] >= 2 * (r["n_coefficients"] or 0):
            groups.setdefault((r["brdf"], r["family"], r["order"], r["S"]), []).append(r)
    for key, rs in groups.items():
        if len(rs) < 2:
            continue
        n_pts += 1
        lo = min(r["rel_rms"] for r in rs)
        for r in rs:
            spread = (r["rel_rms"] - lo) / lo
            if spread > worst[0]:
                worst = (spread, (key, r["solver"]))
    vary = (0.0, None)
    for brdf in BRDFS:
        for fam, order, _ in cfg["models"]:
            best = [min(rs, key=lambda r: r["rel_rms"])["rel_rms"] for (b, f, o, S), rs in groups.items()
                    if (b, f, o) == (brdf, fam, order)]
            if len(best) >= 2 and max(best) / min(best) - 1 > vary[0]:
                vary = (max(best) / min(best) - 1, f"{brdf} {fam} {order}")
    if n_pts:
        p(f"- **Accuracy does not depend on the solver** where the design is well determined (S >= 2 P): over "
          f"{n_pts} points with two or more successful solvers, the largest relative spread of the fresh rel_rms "
          f"is {worst[0]:.1e}" + (f" ({worst[1][1]} at {worst[1][0][0]} {worst[1][0][1]} {worst[1][0][2]}, "
                                    f"S = {fmt_S(worst[1][0][3])})" if worst[1] else "") +
          ". The solver only sets the time." + (
              f" Across sample counts (S >= 2 P) the error of one family and order changes by at most "
              f"{100 * vary[0]:.2g} % relative ({vary[1]})." if vary[1] else ""))
    # Fastest solver per S by median ratio to llt.
    idx = {(r["brdf"], r["family"], r["order"], r["S"], r["solver"]): r for r in ok}
    parts = []
    for S in counts:
        med = {}
        for s in cfg["solvers"]:
            rw = [r["wall_s"] / idx[(r["brdf"], r["family"], r["order"], S, "llt")]["wall_s"] for r in ok
                  if r["solver"] == s and r["S"] == S and (r["brdf"], r["family"], r["order"], S, "llt") in idx]
            if rw:
                med[s] = median(rw)
        if med:
            order = sorted(med, key=med.get)
            parts.append(f"S = {fmt_S(S)}: " + ", ".join(f"{s} {med[s]:.2g}x" for s in order[:4]) +
                         (f" ... slowest {order[-1]} {med[order[-1]]:.2g}x" if len(order) > 4 else ""))
    if parts:
        p("- **Median wall time relative to llt** (fastest first): " + "; ".join(parts) + ".")
    shares = []
    for S in counts:
        llt = [r for r in ok if r["solver"] == "llt" and r["S"] == S]
        if llt:
            shares.append(f"{fmt_S(S)}: {100 * median([(r['wall_s'] - r['time_s']) / r['wall_s'] for r in llt]):.0f} %")
    if shares:
        p("- **Share of llt's wall time outside the fit** (process start-up, HDF5 read, model write; median): " +
          ", ".join(shares) + ". Where it is large, every solver pays it and the ratios are compressed towards 1.")
    # Failures / underdetermined.
    under = [r for r in rows if r["status"] != "skipped" and r["n_coefficients"] and r["S"] < r["n_coefficients"]]
    if under:
        nf = sum(r["status"] == "failed" for r in under)
        okr = [r for r in under if r["status"] == "ok"]
        p(f"- **Underdetermined designs (S < P)**: {len(under)} runs, {nf} refused with an error (qr, llt, ldlt ask "
          "for a rank-revealing solver or a penalty)" + (
              f"; the {len(okr)} that returned a model have fresh rel_rms "
              f"{pct(min(r['rel_rms'] for r in okr))} to {pct(max(r['rel_rms'] for r in okr))}: an unpenalised "
              "fit with more coefficients than samples interpolates the noise whatever the solver" if okr else "") +
          ".")
    # Best accuracy per BRDF.
    for brdf in BRDFS:
        rs = [r for r in ok if r["brdf"] == brdf]
        if rs:
            b = min(rs, key=lambda r: r["rel_rms"])
            fastest = min((r for r in rs if tie(r["rel_rms"]) <= tie(b["rel_rms"]) * 1.05),
                          key=lambda r: r["wall_s"])
            p(f"- **{brdf}**: lowest fresh rel_rms {pct(b['rel_rms'])} ({b['family']} {b['order']}, "
              f"P = {b['n_coefficients']}, S = {fmt_S(b['S'])}); within 5 % of it, fastest: {fastest['family']} "
              f"{fastest['order']} {fastest['solver']} at S = {fmt_S(fastest['S'])} in {fmt_s(fastest['wall_s'])} s.")
    autos = [r for r in arows if r["setting"] != "fixed" and r["status"] == "ok"]
    for brdf in BRDFS:
        fixed = [r for r in arows if r["brdf"] == brdf and r["setting"] == "fixed" and r["status"] == "ok"]
        au = [r for r in autos if r["brdf"] == brdf]
        if fixed and au:
            bf = min(fixed, key=lambda r: r["rel_rms"])
            p(f"- **--auto on {brdf}** (S = {fmt_S(cfg['auto_samples'])}): " + "; ".join(
                f"`{r['setting'].split(' (')[0]}` {fmt_s(r['wall_s'])} s for {pct(r['rel_rms'])}" for r in au) +
                f"; the best fixed order in hindsight ({bf['family']} {bf['order']}) {fmt_s(bf['wall_s'])} s for "
                f"{pct(bf['rel_rms'])}.")
    p("")


def report_header(p, rows, arows, wrows, cfg, meta, fronts, afronts, figs, command):
    """The title, provenance, summary and method."""
    p("# Speed against accuracy (issue 7, item 1)\n")
    p(f"Generated by `{command}` on {meta['date']} ({meta['host']}, {meta['cores']} cores, commit {meta['commit']}, "
      f"{meta['version']}); {meta['elapsed']:.0f} s in total. Raw numbers: "
      f"[`figures/{os.path.basename(figs['csv'])}`](figures/{os.path.basename(figs['csv'])}) and "
      "`figures/speed_accuracy_results.json` (from which `--replot` redraws the figures and this report "
      "without fitting)" + (f"; this text and the figures were rendered from them with `--replot` on "
                            f"{meta['replotted']}" if meta.get("replotted") else "") + ".\n")
    p("**Timings are load-dependent.** The machine (2 vCPUs) was shared with other sessions building and "
      "testing while this ran: `/proc/loadavg` before: `" + meta["load_before"] + "`, after: `" +
      meta["load_after"] + "`. Absolute seconds are therefore slower and noisier than on a quiet machine; "
      "the ratios between solvers measured in this one run are what matters. Each point is one fit (no "
      "repetitions), so differences below ~20 % between solvers are within the noise.\n")
    summary(rows, arows, cfg, p)
    p("## Method\n")
    p(f"- **Data.** `hshfit synth --model M --samples S --noise {NOISE} --seed {TRAIN_SEED}` (uniform pairs on "
      "Omega x Omega, 1 % relative Gaussian noise, `--with-sigma` so the file stores sigma = 1 % |f| and the fits are "
      "weighted by 1 / sigma, see the last section): Cook-Torrance at the paper's skin means (the synth defaults "
      "rho_s = 0.3753, rho_d = 1 - rho_s, m = 0.3032, n = 1.4433) and Oren-Nayar with sigma = 0.5, rho = 1.")
    p(f"- **Error on fresh samples.** `hshfit eval MODEL FRESH.h5 --max-theta-deg {MAX_THETA_DEG} --json` on "
      f"{FRESH_SAMPLES} **noise-free** samples from another seed ({FRESH_SEED}), so the error is the model's "
      "distance from the true BRDF, not from noise, and the fresh samples were never fitted. rel_rms and nrmse as in "
      "CONVENTIONS 5. Only pairs with theta_i, theta_o <= 80 degrees count: CONVENTIONS 5 explains that both "
      "BRDFs grow without bound as theta_i = theta_o -> 90 degrees, so an error over the whole hemisphere is set by "
      "the few fresh samples that happen to fall nearest grazing (a different number for every seed) rather than "
      "by the fit.")
    p("- **Time.** `wall` is the wall-clock time of the `hshfit fit` process (start-up, HDF5 read, design / normal "
      "equations, solve, statistics, model write), measured around `subprocess.run`; `time_s` is what the fit's "
      "JSON reports (the fit itself, without read and write). Charts use the wall time.")
    p("- **Flags.** Every fit runs with `" + " ".join(FIT_FLAGS) + "`. The physical checks (a grid of predictions, "
      "the coverage tree), the non-reciprocal energy check (a joint fit with the complement basis, ~3x the Gram at "
      "isotropic order 12) and the coefficient covariance are diagnostics that cost the same for every solver and "
      "are not solving; with them on, the ratios between solvers would shrink towards 1. A user who wants them pays "
      "the extra for any solver.")
    p("- **Pareto front.** Within each panel, a point is on the front when no other successful fit in the panel is "
      "both faster and more accurate (time <= and error <=, one strictly; errors equal to 9 significant digits are "
      "ties, since the solvers agree to ~1e-13). Drawn as a black staircase with rings. "
      "Failed fits are not points; they are listed below.")
    p("")


def report_what_was_run(p, rows, arows, wrows, cfg, meta, fronts, afronts, figs, command):
    """Families, orders and solvers run per sample count, with their caps."""
    # What was run
    p("## What was run\n")
    counts = cfg["sample_counts"]
    models = cfg["models"]
    p("Families and orders (P = number of coefficients): " + "; ".join(
        f"{f} {o} ({next((r['n_coefficients'] for r in rows if r['family'] == f and r['order'] == o and r.get('n_coefficients')), '?')})"
        + (f", S <= {fmt_S(smax)}" if smax else "") for f, o, smax in models) + ".\n")
    p("| solver | method | " + " | ".join(f"S = {fmt_S(S)}" for S in counts) + " | cap and why |")
    p("|---|---|" + "---|" * len(counts) + "---|")
    for s in cfg["solvers"]:
        cells = []
        for S in counts:
            rs = [r for r in rows if r["solver"] == s and r["S"] == S]
            nok = sum(r["status"] == "ok" for r in rs)
            nf = sum(r["status"] == "failed" for r in rs)
            nsk = sum(r["status"] == "skipped" for r in rs)
            cell = f"{nok} ok" if nok else ""
            if nf:
                cell += f", {nf} failed"
            if nsk:
                cell += (", " if cell else "") + f"{nsk} skipped"
            cells.append(cell.strip(", ") or "-")
        cap_s, cap_w, why = SOLVER_CAPS[s]
        cap = []
        if cap_s < max(counts):
            cap.append(f"S <= {fmt_S(cap_s)}")
        if cap_w:
            cap.append(f"S P^2 <= {cap_w:.2g}".replace("e+0", "e").replace("e+", "e"))
        p(f"| {s} | {SOLVER_KIND[s]} | " + " | ".join(cells) + " | " +
          (", ".join(cap) + ": " + why if cap else "none") + " |")
    n_qt = sum(1 for r in rows if r.get("solver_used") == "qr->tsqr")
    p("\nCounts are over both BRDFs and all family/order pairs; `skipped` = not run because of the cap. "
      "`qr` above S P = 2e8 held doubles runs as `tsqr` by design (fit.cpp, `kMaxHeldDesign`); " +
      (f"{n_qt} runs did, marked `qr->tsqr` in the CSV's `solver_used`.\n" if n_qt else
       "with the cap above no run reached that size.\n"))


def report_failures(p, rows, arows, wrows, cfg, meta, fronts, afronts, figs, command):
    """Failed fits, and fits that succeeded with a warning."""
    # Failures
    fails = [r for r in rows if r["status"] == "failed"]
    p("## Failures\n")
    if fails:
        p("Fits that exited with an error or gave a non-finite fresh error (recorded, not dropped):\n")
        p("| BRDF | family | order | P | S | solver | message |")
        p("|---|---|---|---|---|---|---|")
        for r in fails:
            p(f"| {r['brdf']} | {r['family']} | {r['order']} | {r.get('n_coefficients') or ''} | {fmt_S(r['S'])} | "
              f"{r['solver']} | {short(r['message'], 200)} |")
    else:
        p("None of the fits failed.")
    warned = [r for r in rows if r["status"] == "ok" and r.get("message")]
    if warned:
        p("\nFits that succeeded with a warning (the fresh error shows what the warning means):\n")
        p("| BRDF | family | order | S | solver | fresh rel_rms | warning |")
        p("|---|---|---|---|---|---|---|")
        for r in warned:
            p(f"| {r['brdf']} | {r['family']} | {r['order']} | {fmt_S(r['S'])} | {r['solver']} | {pct(r['rel_rms'])} | "
              f"{short(r['message'])} |")
    p("")


def report_charts(p, rows, arows, wrows, cfg, meta, fronts, afronts, figs, command):
    """Per BRDF: the chart, the Pareto fronts and the best error per model."""
    counts = cfg["sample_counts"]
    models = cfg["models"]
    # Charts
    for brdf in BRDFS:
        p(f"## {BRDFS[brdf][0]}\n")
        p(f"![{brdf}](figures/{os.path.basename(figs[brdf])})\n")
        p("Colour = solver, marker = family and order; one column per sample count; top row fresh rel_rms, bottom "
          "row fresh nrmse.\n")
        p("Pareto front (fresh rel_rms) per sample count:\n")
        p("| S | family | order | P | solver | wall s | time_s | fresh rel_rms | fresh nrmse |")
        p("|---|---|---|---|---|---|---|---|---|")
        for S in counts:
            for r in fronts[brdf].get((S, "rel_rms"), []):
                p(f"| {fmt_S(S)} | {r['family']} | {r['order']} | {r['n_coefficients']} | {r['solver']} | "
                  f"{fmt_s(r['wall_s'])} | {fmt_s(r['time_s'])} | {pct(r['rel_rms'])} | {pct(r['nrmse'])} |")
        ok = [r for r in rows if r["brdf"] == brdf and r["status"] == "ok"]
        allfront = [ok[i] for i in pareto([(r["wall_s"], r["rel_rms"]) for r in ok])]
        p("\nFront over all sample counts together (more samples are one more way to buy accuracy with time): " +
          "; ".join(f"{r['family']} {r['order']} {r['solver']} S = {fmt_S(r['S'])} ({fmt_s(r['wall_s'])} s, "
                    f"{pct(r['rel_rms'])})" for r in allfront) + ".\n")
        # Best error per model and S (solver-independent when all agree)
        p("Fresh rel_rms by model and sample count (the best solver's; the spread across successful solvers in "
          "brackets when it exceeds 1e-6 relative):\n")
        p("| family | order | P | " + " | ".join(f"S = {fmt_S(S)}" for S in counts) + " |")
        p("|---|---|---|" + "---|" * len(counts))
        for f, o, _ in models:
            cells = []
            P = None
            for S in counts:
                rs = [r for r in ok if r["family"] == f and r["order"] == o and r["S"] == S]
                if not rs:
                    cells.append("-")
                    continue
                P = rs[0]["n_coefficients"]
                lo = min(r["rel_rms"] for r in rs)
                hi = max(r["rel_rms"] for r in rs)
                cells.append(pct(lo) + (f" [to {pct(hi)}]" if hi > lo * (1 + 1e-6) else ""))
            p(f"| {f} | {o} | {P or ''} | " + " | ".join(cells) + " |")
        p("")


def report_front_solvers(p, rows, arows, wrows, cfg, meta, fronts, afronts, figs, command):
    """How often each solver reaches a front."""
    counts = cfg["sample_counts"]
    # Which solvers are on the fronts
    p("## Which solvers reach the fronts\n")
    p("Number of Pareto-front points per solver, over both BRDFs and both error measures, by sample count "
      "(ties in error count as ties, see the method):\n")
    p("| solver | " + " | ".join(f"S = {fmt_S(S)}" for S in counts) + " |")
    p("|---|" + "---|" * len(counts))
    for s in cfg["solvers"]:
        cells = []
        for S in counts:
            n = sum(1 for b in BRDFS for key in ("rel_rms", "nrmse") for r in fronts[b].get((S, key), [])
                    if r["solver"] == s)
            cells.append(str(n) if n else "-")
        p(f"| {s} | " + " | ".join(cells) + " |")
    p("")


def report_time_ratios(p, rows, arows, wrows, cfg, meta, fronts, afronts, figs, command):
    """Time relative to llt."""
    counts = cfg["sample_counts"]
    # Time ratios
    p("## Time relative to llt (same run)\n")
    p("Median over both BRDFs and all family/order pairs of wall(solver) / wall(llt) at the same point; in brackets "
      "the same for the JSON's time_s (the fit without process start-up, read and write). llt's median wall time "
      "is in the first row.\n")
    p("| solver | " + " | ".join(f"S = {fmt_S(S)}" for S in counts) + " |")
    p("|---|" + "---|" * len(counts))
    okrows = [r for r in rows if r["status"] == "ok"]
    idx = {(r["brdf"], r["family"], r["order"], r["S"], r["solver"]): r for r in okrows}
    cells = []
    for S in counts:
        ls = [r["wall_s"] for r in okrows if r["solver"] == "llt" and r["S"] == S]
        cells.append(f"{fmt_s(median(ls))} s" if ls else "-")
    p("| llt (median wall s) | " + " | ".join(cells) + " |")
    for s in cfg["solvers"]:
        cells = []
        for S in counts:
            rw, rt = [], []
            for r in okrows:
                if r["solver"] != s or r["S"] != S:
                    continue
                ref = idx.get((r["brdf"], r["family"], r["order"], S, "llt"))
                if ref:
                    rw.append(r["wall_s"] / ref["wall_s"])
                    if ref["time_s"] > 0:
                        rt.append(r["time_s"] / ref["time_s"])
            cells.append(f"{median(rw):.2g}x ({median(rt):.2g}x, n={len(rw)})" if rw else "-")
        p(f"| {s} | " + " | ".join(cells) + " |")
    over = [r["wall_s"] - r["time_s"] for r in okrows]
    p(f"\nProcess overhead wall - time_s (start-up, read, write): median {fmt_s(median(over))} s over all fits; "
      "by S: " + ", ".join(f"{fmt_S(S)}: {fmt_s(median([r['wall_s'] - r['time_s'] for r in okrows if r['S'] == S]))} s"
                           for S in counts) + ".\n")


def report_auto(p, rows, arows, wrows, cfg, meta, fronts, afronts, figs, command):
    """fit --auto against fixed orders."""
    # Auto
    p("## Model selection: `fit --auto` against fixed orders\n")
    p(f"![auto](figures/{os.path.basename(figs['auto'])})\n")
    p(f"S = {fmt_S(cfg['auto_samples'])} training samples (same data as above), same fresh samples and error domain. "
      "Fixed orders are `fit --basis F --order N` with `--solver qr` (the default when this study was written; the default is now `auto`, docs/FITTER.md), the same flags as above. `--auto` "
      "runs its cross-validated selection (every candidate family, both fitted quantities, nested orders, 12 "
      "smoothness lambdas; model_selection.h) and then the final fit with `--validate`; its wall time is the whole "
      "process.\n")
    p("`chosen` gives the family, order and (number of coefficients); `--auto` then prunes coefficients by "
      "backward elimination scored by CV (model_selection.h), and the final model keeps the stated number.\n")
    p("| BRDF | setting | chosen | target | lambda | CV rel_rms | selection s | wall s | fresh rel_rms | fresh nrmse |")
    p("|---|---|---|---|---|---|---|---|---|---|")
    for brdf in BRDFS:
        for r in arows:
            if r["brdf"] != brdf or r["setting"] == "fixed":
                continue
            if r["status"] != "ok":
                p(f"| {brdf} | {r['setting']} | failed: {r['message']} | | | | | {fmt_s(r['wall_s'])} | | |")
                continue
            p(f"| {brdf} | `{r['setting']}` | {r['family']} {r['order']} ({r['n_candidate_coefficients']}"
              + (f", pruned to {r['n_kept']}" if r["n_kept"] != r["n_candidate_coefficients"] else "") +
              f") | {r['target']} | "
              f"{r['lambda_']:.3g} | {pct(r['cv_rel_rms'])} | {fmt_s(r['selection_s'])} | {fmt_s(r['wall_s'])} | "
              f"{pct(r['rel_rms'])} | {pct(r['nrmse'])} |")
        fixed = [r for r in arows if r["brdf"] == brdf and r["setting"] == "fixed" and r["status"] == "ok"]
        if fixed:
            b = min(fixed, key=lambda r: r["rel_rms"])
            p(f"| {brdf} | best fixed order (by fresh error, in hindsight) | {b['family']} {b['order']} "
              f"({b['n_coefficients']}) | brdf | 0 | | | {fmt_s(b['wall_s'])} | {pct(b['rel_rms'])} | {pct(b['nrmse'])} |")
    p("")
    for brdf in BRDFS:
        fr = afronts.get(brdf, [])
        p(f"Front ({brdf}): " + "; ".join(
            (f"{r['setting']}" if r["setting"] != "fixed" else f"fixed {r['family']} {r['order']}") +
            f" ({fmt_s(r['wall_s'])} s, {pct(r['rel_rms'])})" for r in fr) + ".\n")
    fails = [r for r in arows if r["status"] != "ok"]
    if fails:
        p("Failed in this part: " + "; ".join(f"{r['brdf']} {r['setting']} {r.get('family', '')} "
                                              f"{r.get('order', '')}: {r['message']}" for r in fails) + ".\n")


def report_weighting(p, rows, arows, wrows, cfg, meta, fronts, afronts, figs, command):
    """Weighted against unweighted fits."""
    # Weighting
    p("## Weighting: why the fits use the stored sigma\n")
    p("The training files carry `/samples/sigma` = 1 % |f| (`synth --with-sigma`), so `fit` weights each sample by "
      "1 / sigma: the maximum-likelihood fit for relative noise, and the one that minimises relative error. The same "
      f"files fitted with `--no-sigma` ({cfg['weighting']['solver']}), fresh error as above:\n")
    wc = cfg["weighting"]
    p("| BRDF | family | order | " + " | ".join(f"S = {fmt_S(S)} weighted / unweighted" for S in wc["sample_counts"]) + " |")
    p("|---|---|---|" + "---|" * len(wc["sample_counts"]))
    for brdf in BRDFS:
        for fam, order in wc["models"]:
            cells = []
            for S in wc["sample_counts"]:
                def get(wt):
                    r = [x for x in wrows if (x["brdf"], x["family"], x["order"], x["S"], x["weighted"]) ==
                         (brdf, fam, order, S, wt)]
                    return pct(r[0]["rel_rms"]) if r and r[0]["status"] == "ok" else "failed"
                cells.append(f"{get(True)} / {get(False)}")
            p(f"| {brdf} | {fam} | {order} | " + " | ".join(cells) + " |")
    worse = sum(1 for x in wrows if x["status"] == "ok" and not x["weighted"] and any(
        y["status"] == "ok" and not y["weighted"] and y["S"] > x["S"] and y["rel_rms"] > x["rel_rms"] and
        (y["brdf"], y["family"], y["order"]) == (x["brdf"], x["family"], x["order"]) for y in wrows))
    better = sum(1 for a in wrows for b in wrows if a["status"] == b["status"] == "ok" and a["weighted"] and
                 not b["weighted"] and (a["brdf"], a["family"], a["order"], a["S"]) ==
                 (b["brdf"], b["family"], b["order"], b["S"]) and a["rel_rms"] < b["rel_rms"])
    total = sum(1 for x in wrows if x["weighted"] and x["status"] == "ok")
    p(f"\nWeighted beats unweighted in {better} of {total} cells. Unweighted, the least-squares fit of f is "
      "dominated by the few training samples nearest grazing, where both BRDFs are largest (unbounded as theta -> 90 "
      "degrees, CONVENTIONS 5)" + (f"; in {worse} of the unweighted fits a larger S gave a *larger* fresh error, "
                                   "because more samples land closer to the horizon" if worse else "") +
      ". Weighting costs nothing in time (the weights scale the design's rows).\n")


def report(rows, arows, wrows, cfg, meta, fronts, afronts, figs, out_md, command):
    """The page: its sections in order, written at once."""
    w = []
    for section in (report_header, report_what_was_run, report_failures, report_charts,
                    report_front_solvers, report_time_ratios, report_auto, report_weighting):
        section(w.append, rows, arows, wrows, cfg, meta, fronts, afronts, figs, command)
    with open(out_md, "w") as fh:
        fh.write("\n".join(w) + "\n")


# --------------------------------------------------------------------------

def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--hshfit", default=os.path.join(ROOT, "build", "fitter", "hshfit"))
    ap.add_argument("--out", default=None, help="output directory (default docs/; required with --quick)")
    ap.add_argument("--quick", action="store_true", help="reduced configuration (seconds)")
    ap.add_argument("--check", action="store_true", help="assert the sanity of the numbers (exit 1 otherwise)")
    ap.add_argument("--replot", metavar="RESULTS.json",
                    help="no fits: redraw the figures and rewrite the report from a saved results file")
    ap.add_argument("--verbose", action="store_true")
    args = ap.parse_args()
    # A terminated run still removes its temporary files (the with-block below).
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    args.hshfit = os.path.realpath(args.hshfit)
    docs = os.path.realpath(os.path.join(ROOT, "docs"))
    if args.out is None:
        if args.quick:
            sys.exit("--quick needs --out DIR (it must not overwrite docs/)")
        args.out = docs
    out = os.path.realpath(args.out)
    if args.quick and (out == docs or out.startswith(docs + os.sep)):
        sys.exit("--quick must not write into docs/ (pass --out elsewhere)")
    if not args.replot and not os.access(args.hshfit, os.X_OK):
        sys.exit(f"{args.hshfit}: not an executable (pass --hshfit)")
    cfg = QUICK if args.quick else FULL
    os.makedirs(os.path.join(out, "figures"), exist_ok=True)

    def log(msg):
        if args.verbose or not args.quick:
            print(msg, flush=True)

    figdir = os.path.join(out, "figures")
    results = os.path.join(figdir, "speed_accuracy_results.json")
    if args.replot:
        with open(args.replot) as fh:
            saved = json.load(fh)
        meta, rows, arows, wrows = saved["meta"], saved["rows"], saved["auto"], saved["weighting"]
        cfg = QUICK if meta.get("quick") else FULL
        meta["replotted"] = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    else:
        meta = dict(date=time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), host=platform.node(),
                    cores=os.cpu_count(), quick=args.quick)
        meta["load_before"] = open("/proc/loadavg").read().strip()
        try:
            meta["commit"] = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True,
                                            text=True).stdout.strip() or "?"
            dirty = subprocess.run(["git", "-C", ROOT, "status", "--porcelain", "--untracked-files=no"],
                                   capture_output=True, text=True).stdout.strip()
            if dirty:  # the hshfit binary may have been built from uncommitted sources
                meta["commit"] += f" with {len(dirty.splitlines())} modified tracked files"
        except OSError:
            meta["commit"] = "?"
        meta["version"] = subprocess.run([args.hshfit, "--version"], capture_output=True, text=True).stdout.strip() \
            or "hshfit"
        t0 = time.time()
        with tempfile.TemporaryDirectory(prefix="hshfit-sa-") as tmp:
            runner = Runner(args.hshfit, tmp)
            rows = main_study(runner, cfg, log)
            arows = auto_study(runner, cfg, log)
            wrows = weighting_study(runner, cfg, log)
        meta["elapsed"] = time.time() - t0
        meta["load_after"] = open("/proc/loadavg").read().strip()
        meta["command"] = "tools/speed_accuracy_study.py" + (" --quick" if args.quick else "") + (
            f" --hshfit {os.path.relpath(args.hshfit, ROOT)}" if args.hshfit.startswith(ROOT) else " --hshfit HSHFIT")
        with open(results, "w") as fh:
            json.dump(dict(meta=meta, rows=rows, auto=arows, weighting=wrows), fh)

    figs = {b: os.path.join(figdir, f"speed_accuracy_{b}.png") for b in BRDFS}
    figs["auto"] = os.path.join(figdir, "speed_accuracy_auto.png")
    figs["csv"] = os.path.join(figdir, "speed_accuracy_results.csv")
    fronts = {b: speed_figure(rows, b, cfg, figs[b]) for b in BRDFS}
    afronts = auto_figure(arows, figs["auto"])
    write_csv(rows, arows, wrows, figs["csv"])
    report(rows, arows, wrows, cfg, meta, fronts, afronts, figs, os.path.join(out, "SPEED_ACCURACY.md"),
           meta["command"])
    print(f"wrote {os.path.join(out, 'SPEED_ACCURACY.md')} ({len(rows)} grid runs, {len(arows)} model-selection runs, "
          f"{meta['elapsed']:.0f} s)")

    if args.check:
        check_fronts = {}
        for b in BRDFS:
            ok = [r for r in rows if r["brdf"] == b and r["status"] == "ok"]
            for S in cfg["sample_counts"]:
                for key in ("rel_rms", "nrmse"):
                    pts = [(r["wall_s"], r[key]) for r in ok if r["S"] == S]
                    check_fronts[f"{b} S={S} {key}"] = (pts, pareto(pts))
            aok = [r for r in arows if r["brdf"] == b and r["status"] == "ok"]
            pts = [(r["wall_s"], r["rel_rms"]) for r in aok]
            check_fronts[f"{b} auto"] = (pts, pareto(pts))
        failures = run_checks(rows, arows, check_fronts, cfg)
        for f in failures:
            print("CHECK FAILED: " + f, file=sys.stderr)
        if failures:
            sys.exit(1)
        print(f"checks passed ({len(check_fronts)} Pareto fronts, "
              f"{sum(r['status'] == 'ok' for r in rows)} successful fits)")


if __name__ == "__main__":
    main()

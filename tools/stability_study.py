#!/usr/bin/python3
"""Regenerates docs/STABILITY.md and docs/figures/stability_*.png: where the
fitting methods fail (issue 7, item 2). Every number comes from the study
program tools/study/stability_study.cpp, run by this script.

Usage:
  tools/stability_study.py [--build build] [--exe PATH] [--raw FILE]
  tools/stability_study.py --quick --check [--exe PATH]   (the ctest; writes only to a temp dir)

--raw FILE re-renders the report from a saved program output (the full run
keeps its output in docs/figures/stability_raw.csv) without re-running.
--check exits non-zero when a sanity check on the numbers fails.
"""
import argparse
import math
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hshtools.constants import DOCS  # noqa: E402

EPS = 2.220446049250313e-16
CEIL = 1e17  # where infinite / unresolved condition numbers are drawn
rule_mark = {"gcv": "^", "cv-random": "s", "cv-incidence": "D"}


def parse_args(argv):
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=os.environ.get("BUILD_DIR", "build"))
    ap.add_argument("--exe", help="the stability_study program (default BUILD/tools/study/stability_study)")
    ap.add_argument("--quick", action="store_true", help="reduced configuration, report into a temp dir")
    ap.add_argument("--check", action="store_true", help="sanity checks on the numbers (non-zero exit on failure)")
    ap.add_argument("--raw", help="render from a saved program output instead of running the program")
    ap.add_argument("--out", help="report path (default docs/STABILITY.md; a temp dir with --quick)")
    ap.add_argument("--keep", action="store_true", help="with --quick: keep the temporary report directory")
    return ap.parse_args(argv)


class Paths:
    """The program and the report's paths of one run."""

    def __init__(self, args):
        self.tmp_dir = None
        self.exe = args.exe or os.path.join(os.path.dirname(DOCS), args.build, "tools", "study", "stability_study")
        if args.out:
            self.out_md = args.out
        elif args.quick:
            self.tmp_dir = tempfile.mkdtemp(prefix="hsh-stability-")
            self.out_md = os.path.join(self.tmp_dir, "STABILITY.md")
        else:
            self.out_md = os.path.join(DOCS, "STABILITY.md")
        self.fig_dir = os.path.join(os.path.dirname(self.out_md), "figures")
        os.makedirs(self.fig_dir, exist_ok=True)


# ------------------------------------------------------------------ run / parse
def run_program(args, paths):
    """The program's output with its provenance (#meta lines), or the saved one (--raw)."""
    exe, fig_dir = paths.exe, paths.fig_dir
    t0 = time.time()
    load_before = os.getloadavg()[0]
    if args.raw:
        text = open(args.raw).read()
        run_s = None
    else:
        cmd = [exe] + (["--quick"] if args.quick else [])
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(f"{' '.join(cmd)} failed ({r.returncode}): {r.stderr.strip()}")
        run_s = time.time() - t0
        # Provenance of this run, kept with the raw output so --raw re-renders it.
        text = (f"#meta run_date {time.strftime('%Y-%m-%d')}\n#meta run_host {platform.node()}\n"
                f"#meta run_load {load_before:.2f}\n#meta run_seconds {run_s:.0f}\n" + r.stdout)
        if not args.quick:
            open(os.path.join(fig_dir, "stability_raw.csv"), "w").write(text)

    return text


def num(v):
    try:
        return float(v)
    except ValueError:
        return v



def uniq(seq):
    out = []
    for s in seq:
        if s not in out:
            out.append(s)
    return out


def fin(x):
    return isinstance(x, float) and math.isfinite(x)


def e(x, digits=2):
    if not isinstance(x, float):
        return str(x)
    if math.isinf(x):
        return "inf"
    if math.isnan(x):
        return "-"
    return f"{x:.{digits - 1}e}" if x != 0 else "0"


def pct(x):
    return f"{100 * x:.2f} %" if fin(x) else "-"



class Data:
    """The program's sections (name -> rows of dicts) and meta lines, and
    the lists and measures the figures, checks and report share."""

    def __init__(self, text):
        meta, sec = {}, {}
        cur = header = None
        for line in text.splitlines():
            if line.startswith("#meta "):
                k, _, v = line[6:].partition(" ")
                meta[k] = v
            elif line.startswith("#section "):
                cur, header = line.split()[1], None
                sec[cur] = []
            elif not line.strip():
                cur = None
            elif cur is not None:
                if header is None:
                    header = line.split(",")
                else:
                    sec[cur].append(dict(zip(header, map(num, line.split(",")))))
        quick = meta.get("mode") == "quick"
        self.meta, self.sec, self.quick = meta, sec, quick
        self.cond = sec.get("condition", [])
        self.fams = uniq(r["family"] for r in self.cond)
        self.samplings = uniq(r["sampling"] for r in self.cond)
        self.acc = sec.get("accuracy", [])
        self.solvers = uniq(r["solver"] for r in self.acc)
        self.path = sec.get("regularisation_path", [])
        self.choice = sec.get("regularisation_choice", [])
        self.designs = uniq(r["design"] for r in self.path)
        self.brdfs_c = uniq(r["brdf"] for r in self.path)
        self.bev = sec.get("basis_eval", [])
        self.outl = sec.get("outliers", [])
        self.brdfs_e = uniq(r["brdf"] for r in self.outl)
        self.methods_e = uniq(r["method"] for r in self.outl)
        self.gz = sec.get("grazing", [])
        self.brdfs_f = uniq(r["brdf"] for r in self.gz)
        self.fams_f = uniq(r["family"] for r in self.gz)
        self.bins = uniq(r["bin"] for r in self.gz)

    def unpack(self):
        return (self.meta, self.quick, self.cond, self.fams, self.samplings, self.acc, self.solvers, self.path,
                self.choice, self.designs, self.brdfs_c, self.bev, self.outl, self.brdfs_e, self.methods_e,
                self.gz, self.brdfs_f, self.fams_f, self.bins)

    def rows(self, name, **where):
        return [r for r in self.sec.get(name, []) if all(r[k] == v for k, v in where.items())]


    def slope(self, solver, lo=1e2, hi=1e12, key="coef_err"):
        """Least-squares slope of log10(error) on log10(kappa) over lo <= kappa <= hi, using only points whose
        error is below 1e-3 (not yet saturated at 'all digits lost')."""
        pts = [(math.log10(r["kappa"]), math.log10(r[key])) for r in self.acc
               if r["solver"] == solver and r["status"] == "ok" and fin(r["kappa"]) and lo <= r["kappa"] <= hi
               and fin(r[key]) and 0 < r[key] < 1e-3]
        if len(pts) < 3:
            return float("nan")
        mx = sum(p[0] for p in pts) / len(pts)
        my = sum(p[1] for p in pts) / len(pts)
        sxx = sum((p[0] - mx) ** 2 for p in pts)
        return sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx if sxx > 0 else float("nan")


    def breaks(self, solver, tol=1e-6):
        """Smallest kappa at which the coefficient error exceeds tol or the solver fails."""
        bad = [r["kappa"] for r in self.acc if r["solver"] == solver and fin(r["kappa"])
               and (r["status"] != "ok" or not fin(r["coef_err"]) or r["coef_err"] > tol)]
        good = [r["kappa"] for r in self.acc if r["solver"] == solver and fin(r["kappa"]) and r["status"] == "ok"
                and fin(r["coef_err"]) and r["coef_err"] <= tol]
        return (min(bad) if bad else float("inf")), (max(good) if good else float("nan"))


    def first_fail(self, solver):
        bad = [r["kappa"] for r in self.acc if r["solver"] == solver and fin(r["kappa"]) and r["status"] != "ok"]
        return min(bad) if bad else float("inf")

    def first_n(self, fn, mth, tol, key="max_scaled_err"):
        for r in self.rows("basis_eval", function=fn, method=mth):
            if not fin(r[key]) or r[key] > tol:
                return int(r["n"])
        return None


    def max_err(self, fn, mth, nmax=10 ** 9, key="max_scaled_err"):
        v = [r[key] for r in self.rows("basis_eval", function=fn, method=mth) if r["n"] <= nmax]
        return max(v) if v else float("nan")


# ------------------------------------------------------------------ figures
def draw_figures(D, paths):
    """The page's figures: {name: path relative to the report}."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    (meta, quick, cond, fams, samplings, acc, solvers, path, choice, designs, brdfs_c, bev, outl, brdfs_e,
     methods_e, gz, brdfs_f, fams_f, bins) = D.unpack()
    sec, rows, slope, breaks, first_fail, first_n, max_err = (D.sec, D.rows, D.slope, D.breaks, D.first_fail,
                                                             D.first_n, D.max_err)
    fig_dir, out_md = paths.fig_dir, paths.out_md

    def savefig(fig, name):
        path = os.path.join(fig_dir, name)
        fig.savefig(path, dpi=90)
        plt.close(fig)
        return os.path.relpath(path, os.path.dirname(out_md))

    figs = {}
    colors = dict(zip(["uniform", "gonio", "inplane", "holed", "few-incidence"], ["C0", "C1", "C2", "C3", "C4"]))
    if cond:
        fig, ax = plt.subplots(1, len(fams) + 1, figsize=(4.0 * (len(fams) + 1), 3.8))
        for a, fam in zip(ax, fams):
            for s in samplings:
                rr = rows("condition", family=fam, sampling=s)
                o = [r["order"] for r in rr]
                k = [min(r["kappa"], CEIL) for r in rr]
                a.semilogy(o, k, "-o", ms=3.5, color=colors.get(s), label=s)
                bad = [(r["order"], min(r["kappa"], CEIL)) for r in rr if r["rank"] < r["P"]]
                if bad:
                    a.semilogy(*zip(*bad), "x", color=colors.get(s), ms=8, mew=1.8)
            a.axhline(1 / EPS, color="grey", lw=0.8, ls=":")
            a.set_title(fam)
            a.set_xlabel("order N")
            a.set_ylim(1, 3 * CEIL)
            a.grid(alpha=0.3)
        ax[0].set_ylabel("kappa_2(A)  (x: rank < P)")
        ax[0].legend(fontsize=7, loc="upper left")
        a = ax[-1]
        for s in samplings:
            rr = [r for r in rows("condition", sampling=s) if fin(r["kappa"]) and r["rank"] == r["P"]]
            a.loglog([r["kappa"] ** 2 for r in rr], [min(r["kappa_normal"], CEIL * 1e3) for r in rr], "o", ms=3,
                     color=colors.get(s), label=s)
        accd = {(r["design"], r["order"]): r for r in sec.get("accuracy", []) if fin(r["kappa"])}
        if accd:
            a.loglog([r["kappa"] ** 2 for r in accd.values()],
                     [min(r["kappa_normal"], CEIL * 1e3) for r in accd.values()], "k+", ms=5, label="designs of (b)")
        lim = [1, 1e34]
        a.loglog(lim, lim, "k-", lw=0.8, label="exact: kappa(A)^2")
        a.axhline(1 / EPS, color="grey", lw=0.8, ls=":", label="1/eps")
        a.set_xlabel("kappa_2(A)^2")
        a.set_ylabel("computed kappa(A^T A)")
        a.set_title("normal matrix formed in double")
        a.legend(fontsize=7)
        a.grid(alpha=0.3)
        fig.tight_layout()
        figs["condition"] = savefig(fig, "stability_condition.png")
    scol = {s: f"C{i}" for i, s in enumerate(solvers)}
    smark = dict(zip(solvers, "ovs^Dx+*"))
    if acc:
        fig, ax = plt.subplots(1, 3, figsize=(14, 4.2))
        for a, key, title in zip(ax, ["coef_err", "resid_err", "fresh_err"],
                                 ["coefficients ||c - c*|| / ||c*||", "training residual ||Ac - y|| / ||y||",
                                  "fresh prediction (uniform pairs)"]):
            for s in solvers:
                rr = [r for r in acc if r["solver"] == s and fin(r["kappa"])]
                xs = [r["kappa"] for r in rr]
                ys = [min(max(r[key], 1e-17), 10) if r["status"] == "ok" else 10 for r in rr]
                a.loglog(xs, ys, smark[s], ms=4, color=scol[s], mfc="none", label=s, alpha=0.85)
            k = [1, 1e17]
            a.loglog(k, [EPS * x for x in k], "k--", lw=0.8, label="eps kappa")
            a.loglog(k, [EPS * x * x for x in k], "k:", lw=0.8, label="eps kappa^2")
            a.set_ylim(1e-17, 30)
            a.set_xlim(1, 1e17)
            a.set_xlabel("kappa_2(A)")
            a.set_title(title, fontsize=10)
            a.grid(alpha=0.3)
        ax[0].set_ylabel("relative error (10 = failed / non-finite)")
        ax[0].legend(fontsize=7, ncol=2, loc="upper left")
        fig.tight_layout()
        figs["accuracy"] = savefig(fig, "stability_accuracy.png")
    if path:
        fig, ax = plt.subplots(len(designs), len(brdfs_c), figsize=(5.2 * len(brdfs_c), 3.6 * len(designs)),
                               squeeze=False)
        for i, d in enumerate(designs):
            for j, b in enumerate(brdfs_c):
                a = ax[i][j]
                for reg, c in [("ridge", "C0"), ("smoothness", "C1")]:
                    rr = rows("regularisation_path", design=d, brdf=b, regulariser=reg)
                    a.loglog([r["rel_lambda"] for r in rr], [r["fresh_away"] for r in rr], "-", color=c,
                             label=f"{reg}: away")
                    a.loglog([r["rel_lambda"] for r in rr], [r["fresh_near"] for r in rr], "--", color=c, lw=0.8,
                             label=f"{reg}: near")
                    for ch in rows("regularisation_choice", design=d, brdf=b, regulariser=reg):
                        a.loglog([max(ch["rel_lambda"], 1e-12)], [ch["fresh_away"]], rule_mark[ch["rule"]], color=c,
                                 ms=7, mfc="none", mew=1.5)
                z = rows("regularisation_choice", design=d, brdf=b, regulariser="none")
                if z:
                    a.axhline(z[0]["fresh_away"], color="grey", lw=0.8, ls=":", label="lambda = 0 (cod): away")
                a.set_title(f"{d}, {b}", fontsize=10)
                a.set_xlabel("lambda / (trace(A^T A) / (S trace R))")
                a.grid(alpha=0.3)
                a.set_ylim(top=min(a.get_ylim()[1], 1e3))
        ax[0][0].set_ylabel("fresh nrmse")
        h, l = ax[0][0].get_legend_handles_labels()
        for rule, m in rule_mark.items():
            h.append(plt.Line2D([], [], ls="", marker=m, color="k", mfc="none"))
            l.append(rule)
        fig.legend(h, l, fontsize=7, loc="upper center", ncol=4)
        fig.tight_layout(rect=(0, 0, 1, 0.9))
        figs["regularisation"] = savefig(fig, "stability_regularisation.png")
    if bev:
        fig, ax = plt.subplots(1, 2, figsize=(11, 3.9))
        for a, fn, title in zip(ax, ["hsh-T", "zernike-R"],
                                ["HSH polar part T_n^m (max over m, theta)", "Zernike radial R_n^l (max over l, rho)"]):
            for mth, c in [("recurrence", "C0"), ("factorial", "C3")]:
                rr = rows("basis_eval", function=fn, method=mth)
                a.semilogy([r["n"] for r in rr], [max(r["max_scaled_err"], 1e-18) for r in rr], "-o", ms=2.5, color=c,
                           label=f"{mth} ({'normalised' if mth == 'recurrence' else 'long double'})")
            a.axhline(EPS, color="grey", lw=0.8, ls=":", label="eps")
            a.axhline(1e-12, color="grey", lw=0.8, ls="--", label="1e-12")
            a.set_xlabel("degree n")
            a.set_ylabel("max |error| / max_theta |value|")
            a.set_title(title, fontsize=10)
            a.set_ylim(1e-18, 1e3)
            a.grid(alpha=0.3)
            a.legend(fontsize=7, loc="upper left")
        fig.tight_layout()
        figs["basis_eval"] = savefig(fig, "stability_basis_eval.png")
    if outl:
        fig, ax = plt.subplots(1, len(brdfs_e), figsize=(5.2 * len(brdfs_e), 3.8), squeeze=False)
        for a, b in zip(ax[0], brdfs_e):
            for i, m in enumerate(methods_e):
                rr = rows("outliers", brdf=b, method=m)
                a.semilogy([100 * r["fraction"] for r in rr], [r["fresh_nrmse"] for r in rr], "-o", ms=4,
                           color=f"C{i}", label=m)
            r0 = rows("outliers", brdf=b)[0]
            a.set_title(f"{b}, {r0['family']} order {int(r0['order'])}", fontsize=10)
            a.set_xlabel("gross outliers (x10) [% of samples]")
            a.grid(alpha=0.3)
        ax[0][0].set_ylabel("fresh nrmse (theta <= 80 deg)")
        ax[0][0].legend(fontsize=7)
        fig.tight_layout()
        figs["outliers"] = savefig(fig, "stability_outliers.png")
    if gz:
        fig, ax = plt.subplots(1, len(brdfs_f), figsize=(max(11.0, 6.2 * len(brdfs_f)), 4.2), squeeze=False)
        combos = [(t, lr) for t in ["all", "no-grazing"] for lr in ["none", "smoothness-gcv"]]
        width = 0.8 / (len(bins) * len(combos))
        for a, b in zip(ax[0], brdfs_f):
            for fi, fam in enumerate(fams_f):
                k = 0
                for bi, bn in enumerate(bins):
                    for ci, (t, lr) in enumerate(combos):
                        rr = rows("grazing", brdf=b, family=fam, bin=bn, training=t, lambda_rule=lr)
                        if rr:
                            x = fi - 0.4 + (k + 0.5) * width
                            a.bar(x, max(rr[0]["rel_rms"], 1e-4), width, color=f"C{bi}",
                                  alpha=[1.0, 0.65, 0.45, 0.25][ci], hatch="" if t == "all" else "//",
                                  edgecolor="k", lw=0.3)
                        k += 1
            a.set_yscale("log")
            a.set_xticks(range(len(fams_f)))
            a.set_xticklabels([f"{f}\nN={int(rows('grazing', family=f)[0]['order'])}" for f in fams_f], fontsize=8)
            a.set_title(b, fontsize=10)
            a.set_ylabel("fresh rel_rms in the bin")
            a.grid(alpha=0.3, axis="y")
        h = [plt.Rectangle((0, 0), 1, 1, color=f"C{i}") for i in range(len(bins))]
        l = [f"max(theta_i, theta_o) {bn} deg" for bn in bins]
        for ci, (t, lr) in enumerate(combos):
            h.append(plt.Rectangle((0, 0), 1, 1, facecolor="grey", alpha=[1.0, 0.65, 0.45, 0.25][ci],
                                   hatch="" if t == "all" else "//", edgecolor="k", lw=0.3))
            l.append(f"train {t}, lambda {lr}")
        fig.legend(h, l, fontsize=7, loc="upper center", ncol=4)
        fig.tight_layout(rect=(0, 0, 1, 0.84))
        figs["grazing"] = savefig(fig, "stability_grazing.png")
    return figs


# ---------------------------------------------------------------- checks
def run_checks(D):
    """Sanity checks on the numbers (--check): the failed ones."""
    (meta, quick, cond, fams, samplings, acc, solvers, path, choice, designs, brdfs_c, bev, outl, brdfs_e,
     methods_e, gz, brdfs_f, fams_f, bins) = D.unpack()
    sec, rows, slope, breaks, first_fail, first_n, max_err = (D.sec, D.rows, D.slope, D.breaks, D.first_fail,
                                                             D.first_n, D.max_err)
    failures = []

    def check(cond, what):
        if not cond:
            failures.append(what)
        print(("ok    " if cond else "FAIL  ") + what)

    # (a) The order-N basis is a prefix of the order-(N+1) one and the quick
    # configuration samples the same pairs at every order (4000 >= 4P), so by
    # singular-value interlacing kappa cannot decrease with the order; 1e-9
    # relative slack covers the rounding of the computed singular values.
    rr = rows("condition", family="isotropic-hsh", sampling="few-incidence")
    ks = [r["kappa"] for r in rr]
    check(len(ks) >= 3 and all(b >= a * (1 - 1e-9) for a, b in zip(ks, ks[1:])) and ks[-1] > 100 * ks[0],
          f"condition grows with order on few-incidence samples: {[e(k) for k in ks]}")
    ru = rows("condition", family="isotropic-hsh", sampling="uniform")
    check(all(fin(r["kappa"]) and r["kappa"] < 1e4 for r in ru),
          f"uniform samples keep isotropic-hsh well conditioned (kappa < 1e4): {[e(r['kappa']) for r in ru]}")
    # (b) At the most ill-conditioned design of the quick run (finite kappa),
    # the normal equations lose at least as much as QR (theory: eps kappa^2
    # against eps kappa; a failed Cholesky counts as a total loss).
    fin_acc = [r for r in acc if fin(r["kappa"])]
    worst = max(r["kappa"] for r in fin_acc)
    at = {r["solver"]: r for r in fin_acc if r["kappa"] == worst}
    def err(r):
        return r["coef_err"] if r["status"] == "ok" and fin(r["coef_err"]) else float("inf")
    check(err(at["llt"]) >= err(at["qr"]) and err(at["ldlt"]) >= err(at["qr"]),
          f"normal equations lose more than QR at kappa {e(worst)}: llt {e(err(at['llt']))}, "
          f"ldlt {e(err(at['ldlt']))}, qr {e(err(at['qr']))}")
    # QR is backward stable: on a zero-residual problem its error is
    # O(eps kappa) times a modest dimension factor (1e3 leaves room for
    # P ~ 100 columns).
    check(err(at["qr"]) <= 1e3 * EPS * worst, f"qr error {e(err(at['qr']))} <= 1e3 eps kappa")
    best = [r for r in fin_acc if r["kappa"] < 100]
    # eps kappa^2 <= 2.2e-12 there; 1e-10 leaves a factor ~50 for the
    # dimension-dependent constants of the error bounds.
    check(len(best) > 0 and all(r["status"] == "ok" and r["coef_err"] < 1e-10 for r in best),
          "every solver recovers c* to 1e-10 when kappa < 100")
    # (e) Gross outliers pull least squares; a robust loss must do better.
    q = rows("outliers", fraction=0.1)
    ls = [r["fresh_nrmse"] for r in q if r["method"].startswith("least-squares")][0]
    hu = [r["fresh_nrmse"] for r in q if r["method"].startswith("huber")][0]
    ca = [r["fresh_nrmse"] for r in q if r["method"].startswith("cauchy")][0]
    check(hu < ls and ca < ls, f"10 % outliers: huber {e(hu)} and cauchy {e(ca)} < least squares {e(ls)}")
    # (d) The recurrences are accurate to 1e-12 (relative to the function's
    # largest value) through order 30; the factorial form is worse there.
    for fn in ["hsh-T", "zernike-R"]:
        rec = max_err(fn, "recurrence", 30)
        fac = [r["max_scaled_err"] for r in rows("basis_eval", function=fn, method="factorial", n=30.0)][0]
        check(rec < 1e-12, f"{fn} recurrence error through n = 30: {e(rec)} < 1e-12")
        check(fac > rec, f"{fn} factorial error at n = 30 ({e(fac)}) exceeds the recurrence's ({e(rec)})")
    check(fin(float(meta.get("basis_eval_legendre_reference_crosscheck", "nan")))
          and float(meta["basis_eval_legendre_reference_crosscheck"]) < 1e-25,
          "the two 50-digit Legendre references agree to 1e-25 (n <= 30)")
    # (c) On a rank-deficient design some penalty beats the unpenalised
    # minimum-norm fit away from the measured incidences.
    for d in designs:
        for b in brdfs_c:
            z = rows("regularisation_choice", design=d, brdf=b, regulariser="none")[0]["fresh_away"]
            bp = min(r["fresh_away"] for r in rows("regularisation_path", design=d, brdf=b))
            check(bp < z, f"{d}/{b}: best penalised fresh_away {e(bp)} < lambda = 0 {e(z)}")
    # (f) Training on all pairs fits the non-grazing bin to within 50 %.
    g = rows("grazing", training="all", lambda_rule="none", bin="0-70")
    check(all(fin(r["rel_rms"]) and r["rel_rms"] < 0.5 for r in g),
          f"grazing: rel_rms in 0-70 deg with all training pairs < 0.5: {[e(r['rel_rms']) for r in g]}")
    return failures


# ---------------------------------------------------------------- report
def write_report(D, figs, paths):
    (meta, quick, cond, fams, samplings, acc, solvers, path, choice, designs, brdfs_c, bev, outl, brdfs_e,
     methods_e, gz, brdfs_f, fams_f, bins) = D.unpack()
    sec, rows, slope, breaks, first_fail, first_n, max_err = (D.sec, D.rows, D.slope, D.breaks, D.first_fail,
                                                             D.first_n, D.max_err)
    out_md = paths.out_md

    W = []
    w = W.append
    cmd_line = "tools/stability_study.py --build build" + (" --quick" if quick else "")
    w("# Stability: where the fitting methods fail\n")
    w(f"Generated by `{cmd_line}` (program `tools/study/stability_study.cpp`, built as "
      f"`cmake --build build --target stability_study`) on {meta.get('run_date', '?')} ({meta.get('run_host', '?')}, "
      f"{os.cpu_count()} cores, load average {meta.get('run_load', '?')} at the start, "
      f"{meta.get('run_seconds', '?')} s for the program run). The raw output of the program is kept in "
      "`docs/figures/stability_raw.csv`; `tools/stability_study.py --raw docs/figures/stability_raw.csv` "
      "re-renders this page from it. Nothing here is a timing. "
      "`ctest -R tools.stability_quick` runs the reduced configuration and checks its numbers.\n")
    if quick:
        w("**Reduced (`--quick`) configuration: not the published numbers.**\n")

    # (a)
    if cond:
        w("## (a) Condition number against order\n")
        w("**Measure.** kappa_2(A) = sigma_max / sigma_min of the unweighted design matrix A (S x P, "
          "A_sj = B_j(u_i[s], u_o[s])), from its singular values (Eigen BDCSVD; absolute accuracy ~eps sigma_max, "
          "so values up to ~1e15 are resolved and larger ones mean 'numerically singular'). rank = number of "
          "singular values > 1e-10 sigma_max. Also the condition of the normal matrix A^T A *as formed in double* "
          "(ratio of its computed extreme eigenvalues; inf when the smallest is <= 0). Samplings "
          "(`fitter/include/hshfit/sampling.h`, seed 1): uniform and few-incidence (15, 30, 60 deg) with "
          "max(4000, 4P) pairs; gonio (6 incidences 0-75 deg x 18 theta_o x 36 phi_o = 3888 pairs) and holed "
          "(the same grid without theta > 60 deg and a 5 deg beam hole) as the library defaults; inplane with "
          "the theta_o grid refined to 90 (1080 pairs).\n")
        w(f"![condition]({figs['condition']})\n")
        w("Crosses mark rank-deficient designs (rank < P), drawn at 1e17 when sigma_min is 0. Right panel: "
          "the computed condition of A^T A against the exact kappa(A)^2, for these designs and those of (b) "
          "(+; inf drawn at 1e20).\n")
        for fam in fams:
            orders = uniq(int(r["order"]) for r in rows("condition", family=fam))
            show = [o for o in orders if o in (orders[0], orders[len(orders) // 2], orders[-1])
                    or o in (2, 4, 6, 8, 12)]
            show = sorted(set(show))
            w(f"**{fam}**: kappa_2(A) (rank / P when deficient)\n")
            w("| sampling | " + " | ".join(f"N={o} (P={int(rows('condition', family=fam, order=float(o))[0]['P'])})"
                                           for o in show) + " |")
            w("|---|" + "---|" * len(show))
            for s in samplings:
                cells = []
                for o in show:
                    r = rows("condition", family=fam, sampling=s, order=float(o))[0]
                    c = e(r["kappa"])
                    if r["rank"] < r["P"]:
                        c += f" ({int(r['rank'])}/{int(r['P'])})"
                    cells.append(c)
                w(f"| {s} | " + " | ".join(cells) + " |")
            w("")
        # first deficient order per family and sampling
        w("First order at which each design is rank deficient (rank < P), '-' if none up to the largest order:\n")
        w("| sampling | " + " | ".join(fams) + " |")
        w("|---|" + "---|" * len(fams))
        for s in samplings:
            cells = []
            for fam in fams:
                d = [int(r["order"]) for r in rows("condition", family=fam, sampling=s) if r["rank"] < r["P"]]
                cells.append(str(min(d)) if d else "-")
            w(f"| {s} | " + " | ".join(cells) + " |")
        w("")
        sat = [r["kappa_normal"] for r in cond + sec.get("accuracy", [])
               if fin(r["kappa"]) and r["kappa"] > 1e9 and r.get("rank", r.get("P")) == r["P"]]
        w("**What it shows.** Uniform sampling keeps every family well conditioned at every order tested "
          f"(largest kappa {e(max(r['kappa'] for r in cond if r['sampling'] == 'uniform'))}). The grids are limited "
          "by their geometry, not their size: a gonioreflectometer with phi_i = 0 only cannot separate the "
          "anisotropic functions that vanish on phi_i = 0 (helmholtz-hsh is rank deficient on gonio, holed, "
          "inplane and few-incidence samples from the lowest orders on), the in-plane grid (phi_o in {0, pi}) "
          "cannot separate cos(m dphi) for different m, a few incidences cannot separate more than a few "
          "functions of theta_i (few-incidence, 3 incidences, from order 3 for isotropic-hsh; Zernike, with only "
          "n - l even radial terms, holds out twice as long), and the holed grid only sees theta <= 60 "
          "degrees, so its condition grows geometrically with the order (the functions are extrapolated to the "
          "horizon). The normal matrix squares the condition, and once kappa(A) passes ~1e8 its computed "
          "condition no longer tracks kappa^2: it jumps to ~1/eps or beyond, or the smallest eigenvalue comes out "
          "<= 0 (inf)"
          + (f" (computed values {e(min(sat))} - {e(max(sat))} where kappa(A) > 1e9)" if sat else "")
          + ", i.e. A^T A is numerically singular although A is not.\n")
        w("**Use.** Check the condition (`hshfit fit` reports it and warns above 1e8) before trusting "
          "coefficients; for grids, the order that a design supports is set by its incidences and azimuths, not "
          "by its sample count. Fit anisotropic models only to data with several phi_i.\n")

    # (b)
    if acc:
        w("## (b) Accuracy lost by normal equations against QR and SVD\n")
        w(f"**Measure.** Designs with a condition that grows with the order ({meta.get('accuracy_family')}, "
          "orders " + ", ".join(str(o) for o in uniq(int(r["order"]) for r in acc)) + "): uniform pairs; uniform "
          "pairs with both theta <= 60 or <= 45 degrees (`cap60`, `cap45`); theta_i >= 75 degrees only "
          "(`grazing-only`); the holed grid with 13 incidences 0:5:60 degrees (`holed`). S = max(1500, 4P) for the "
          "random designs. A known c* ~ N(0, I) and exact in-span data y = A c* (no noise: the zero-residual "
          "problem, where a backward-stable method's error is O(eps kappa) and the normal equations' "
          "O(eps kappa^2)). Reported: ||c - c*|| / ||c*||, the training residual ||A c - y|| / ||y|| and the error "
          "of the predictions on 5000 fresh uniform pairs ||A_f (c - c*)|| / ||A_f c*||, per solver of "
          "`hshfit::SolveLeastSquares` (default rcond 1e-12 for the rank-revealing ones; `svd-rcond1e-15` is "
          "svd with rcond 1e-15). 'failed' = the solver threw (llt: matrix not positive definite).\n")
        w(f"![accuracy]({figs['accuracy']})\n")
        w("| solver | slope d log(err) / d log(kappa) (1e2 < kappa < 1e12, error < 1e-3) | largest kappa with error <= 1e-6 | "
          "smallest kappa with error > 1e-6 or failure | smallest kappa where it threw |")
        w("|---|---|---|---|---|")
        for s in solvers:
            b, g = breaks(s)
            w(f"| {s} | {slope(s):.2f} | {e(g)} | {e(b)} | {e(first_fail(s))} |")
        w("")
        # table at a few kappa levels: error per solver at designs nearest 1e4, 1e8, 1e12
        levels = [1e4, 1e6, 1e8, 1e10, 1e12, 1e14]
        dk = uniq((r["design"], r["order"]) for r in acc if fin(r["kappa"]))
        kap = {k: [r["kappa"] for r in acc if (r["design"], r["order"]) == k][0] for k in dk}
        picks = []
        for L in levels:
            k = min(dk, key=lambda k: abs(math.log10(kap[k]) - math.log10(L)))
            if abs(math.log10(kap[k]) - math.log10(L)) < 1 and k not in picks:
                picks.append(k)
        if picks:
            w("Coefficient error at designs near kappa = 1e4 ... 1e14:\n")
            w("| design | order | kappa | " + " | ".join(solvers) + " |")
            w("|---|---|---|" + "---|" * len(solvers))
            for k in picks:
                rr = {r["solver"]: r for r in acc if (r["design"], r["order"]) == k}
                w(f"| {k[0]} | {int(k[1])} | {e(kap[k])} | " + " | ".join(
                    e(rr[s]["coef_err"]) if rr[s]["status"] == "ok" else rr[s]["status"] for s in solvers) + " |")
            w("")
        w("**What it shows.** The slopes are the exponents of kappa in the error: the normal equations "
          f"(llt {slope('llt'):.2f}, ldlt {slope('ldlt'):.2f}) follow eps kappa^2 and keep 6 digits only to "
          f"kappa ~ {e(breaks('llt')[1], 1)}; they lose all digits near kappa ~ 1e8, and llt throws (matrix "
          f"not positive definite) from kappa {e(first_fail('llt'), 1)} on, while ldlt returns coefficients wrong "
          "by 100 % or more. Householder QR, column-pivoting QR, cod and svd follow eps kappa (slopes "
          f"{slope('qr'):.2f} - {max(slope(s_) for s_ in ['colpiv-qr', 'cod', 'svd']):.2f}) up to the largest "
          "resolved kappa (~1e14). svd and cod at their default rcond = 1e-12 drop the directions with "
          "sigma < 1e-12 sigma_max: beyond kappa ~ 1e12 they return the minimum-norm solution, and the "
          "coefficient error jumps to the share of c* in the dropped directions (svd with rcond 1e-15 does not; "
          "colpiv-qr's threshold, on the pivots of R, dropped nothing here). The middle panel is the trap: the "
          "training residuals stay orders of magnitude below the coefficient errors (at eps for the QR family "
          "whatever kappa), so a fit that reproduces its data can still have wrong coefficients; only the fresh "
          "predictions (right) show the loss.\n")
        w("**Use.** Normal equations (llt, the fastest and the streaming default) are safe while "
          "eps kappa^2 is well below the accuracy you need, i.e. kappa <~ 1e5 for 6 digits; above that use "
          "qr/tsqr (same cost order, eps kappa), and for rank-deficient or kappa > 1e12 designs a rank-revealing "
          "solver (cod, svd) or, better, a penalty (section c).\n")

    # (c)
    if path:
        w("## (c) Ridge against smoothness penalty on rank-deficient designs\n")
        P = meta.get("regularisation_P")
        w(f"**Measure.** {meta.get('regularisation_family')} order {meta.get('regularisation_order')} (P = {P}), "
          f"{float(meta.get('regularisation_noise', 0)) * 100:g} % relative Gaussian noise, on two rank-deficient "
          "designs: few-incidence (theta_i = 15, 30, 60 deg, outgoing uniform) and inplane (theta_i = 0:15:75 "
          "deg, 90 theta_o, phi_o in {0, pi}). "
          + " ".join(f"{k.split('_', 2)[2]}: {v}." for k, v in meta.items() if k.startswith("regularisation_design_"))
          + " Penalty lambda sum_j R_j c_j^2 with R_j = 1 (ridge) or n(n+1) + p(p+1) (smoothness), lambda in the "
          "units of `hshfit fit --lambda` (objective (1/S) sum r^2 + lambda c^T R c), drawn relative to the "
          "problem's scale trace(A^T A) / (S trace R). Error: nrmse of the fit on 20000 fresh uniform pairs with "
          "theta_i, theta_o <= 80 degrees, split into **away** (theta_i at least 5 degrees from every measured "
          "incidence) and near (within 2 degrees). Markers: the lambda chosen by `Fit` with `--lambda-rule gcv`, "
          "`cv` with random folds and `cv` with incidence folds (leave one incidence out); dotted: no penalty "
          "(lambda = 0, minimum-norm cod solution).\n")
        w(f"![regularisation]({figs['regularisation']})\n")
        w("| design | brdf | regulariser | best on path (rel. lambda) | gcv | cv-random | cv-incidence | lambda = 0 |")
        w("|---|---|---|---|---|---|---|---|")
        for d in designs:
            for b in brdfs_c:
                z = rows("regularisation_choice", design=d, brdf=b, regulariser="none")
                for reg in ["ridge", "smoothness"]:
                    rr = rows("regularisation_path", design=d, brdf=b, regulariser=reg)
                    bst = min(rr, key=lambda r: r["fresh_away"])
                    ch = {c["rule"]: c for c in rows("regularisation_choice", design=d, brdf=b, regulariser=reg)}
                    cells = [f"{e(bst['fresh_away'], 3)} ({e(bst['rel_lambda'], 1)})"]
                    for rule in ["gcv", "cv-random", "cv-incidence"]:
                        c = ch.get(rule)
                        cells.append(f"{e(c['fresh_away'], 3)} ({e(c['rel_lambda'], 1)})" if c else "-")
                    cells.append(e(z[0]["fresh_away"], 3) if z else "-")
                    w(f"| {d} | {b} | {reg} | " + " | ".join(cells) + " |")
        w("\nfresh nrmse away from the measured incidences (relative lambda in brackets).\n")

        def best(d, b, reg):
            return min(rows("regularisation_path", design=d, brdf=b, regulariser=reg), key=lambda r: r["fresh_away"])

        def zero(d, b):
            return rows("regularisation_choice", design=d, brdf=b, regulariser="none")[0]

        def ch(d, b, reg, rule):
            return [c for c in rows("regularisation_choice", design=d, brdf=b, regulariser=reg) if c["rule"] == rule][0]

        facts = []
        for d in designs:
            for b in brdfs_c:
                facts.append(f"{d} / {b}: ridge {pct(best(d, b, 'ridge')['fresh_away'])}, smoothness "
                             f"{pct(best(d, b, 'smoothness')['fresh_away'])}, lambda = 0 {pct(zero(d, b)['fresh_away'])} "
                             f"(near the measured incidences: {pct(best(d, b, 'smoothness')['fresh_near'])} with smoothness)")
        def ratio(d, b):
            return max(ch(d, b, "smoothness", rule)["fresh_away"] / best(d, b, "smoothness")["fresh_away"]
                       for rule in rule_mark)
        good = [(d, b) for d in designs for b in brdfs_c if ratio(d, b) < 1.2]
        bad = [(d, b) for d in designs for b in brdfs_c if ratio(d, b) >= 1.2]
        ridge_min = min(best(d, b, "ridge")["fresh_away"] for d in designs for b in brdfs_c)
        w("**What it shows.** On a rank-deficient design the data say nothing about the coefficients in the null "
          "space of A; the penalty decides them. As lambda -> 0 the ridge solution tends to the minimum-norm "
          "least-squares solution (the cod fit at lambda = 0: the last column equals ridge's small-lambda end), "
          "the smoothness solution to the least-squares solution of least sum_j R_j c_j^2, i.e. of least high-order "
          "content. So the *kind* of penalty matters far more than its size. Best fresh error away from the "
          "measured incidences on each path: " + "; ".join(facts) + ". Ridge never gets below "
          f"{pct(ridge_min)} at any lambda: shrinking all coefficients alike does not choose a better null-space "
          "component, it only adds bias. The in-plane grid never sees dphi other than 0 and pi: for the smooth "
          "Oren-Nayar model the smoothness penalty still predicts the out-of-plane values, ridge and lambda = 0 do "
          "not; for Cook-Torrance the best out-of-plane prediction is the most heavily smoothed end of the path "
          "(close to the lowest-order fit), since the out-of-plane shape of the specular lobe is not in the data "
          "and no penalty can invent it. The lambda rules (GCV, CV with random or incidence folds) land within "
          "20 % of the best smoothness lambda on the path for "
          + ", ".join(f"{d} / {b}" for d, b in good)
          + ("; they miss by a factor up to " + f"{max(ratio(d, b) for d, b in bad):.1f} for "
             + ", ".join(f"{d} / {b}" for d, b in bad)
             + ": GCV and random folds score the fit at measured pairs, incidence folds at a held-out measured "
             "incidence, and none of them sees the unmeasured azimuths" if bad else "")
          + ". None of them rescues ridge.\n")
        w("**Use.** For gonioreflectometer-like data with few incidences or azimuths, fit with "
          "`--regulariser smoothness` (any lambda rule); never rely on ridge or on a rank-revealing solver's "
          "minimum-norm answer to fill the gaps. Data that never sample an azimuth range cannot be completed "
          "there except for BRDFs that are smooth in it.\n")

    # (d)
    if bev:
        w("## (d) Basis evaluation accuracy against order\n")
        w("**Measure.** For each degree n, the largest error over all m <= n (HSH) or all l (Zernike) and over "
          f"{meta.get('basis_eval_thetas')} polar angles (40 midpoints of [0, pi/2] and both ends), divided by "
          "the largest |value| of that function over the angles (the functions are O(1)-normalised; the ratio is "
          "'digits lost'). Reference: T_n^m by the unnormalised three-term recurrence and factorial normalisation "
          "in 50-digit arithmetic (boost::multiprecision::cpp_bin_float_50) at the exact double theta, "
          "cross-checked against the explicit factorial formula in 50 digits for n <= 30 (agreement "
          f"{meta.get('basis_eval_legendre_reference_crosscheck')}); R_n^l by its factorial sum in 100 digits at "
          "the exact double rho. Evaluated: the library's normalised recurrences (`hsh::HemisphericalLegendre` "
          "batch, Kintner's recurrence `hsh::ZernikeRadial`) and its slow references, the factorial formulas in "
          "long double (`hsh::HemisphericalLegendreReference`, `hsh::ZernikeRadialReference`, the ones "
          "`Basis::EvaluateReference` uses).\n")
        w(f"![basis evaluation]({figs['basis_eval']})\n")
        w("| function | method | max error n <= 10 | n <= 30 | n <= 60 | all n | first n with error > 1e-12 | > 1e-8 | > 1e-3 |")
        w("|---|---|---|---|---|---|---|---|---|")
        for fn in ["hsh-T", "zernike-R"]:
            for mth in ["recurrence", "factorial"]:
                w(f"| {fn} | {mth} | {e(max_err(fn, mth, 10))} | {e(max_err(fn, mth, 30))} | "
                  f"{e(max_err(fn, mth, 60))} | {e(max_err(fn, mth))} | "
                  + " | ".join(str(first_n(fn, mth, t) or "-") for t in [1e-12, 1e-8, 1e-3]) + " |")
        w("")
        w(f"**What it shows.** The recurrences stay below {e(max_err('hsh-T', 'recurrence'))} (HSH) and "
          f"{e(max_err('zernike-R', 'recurrence'))} (Zernike) of the functions' scale through the highest order "
          "tested; the slow growth of the HSH error is consistent with the conditioning of T_n^m with respect to "
          "theta (the library rounds cos theta to double, the reference does not; the Zernike comparison is at "
          "the same rho on both sides). The factorial formulas sum alternating terms far larger than the result, so "
          "each term's rounding (long double, 64-bit mantissa) is amplified by the ratio of the largest term to "
          "the result: they lose digits steadily with n and are useless beyond the orders in the last columns. "
          "In double precision the factorial normalisation overflows outright at n + m > 170 (171! exceeds the "
          "double range).\n")
        w("**Use.** Always the recurrences (the library does); the factorial forms only as low-order test "
          "oracles.\n")

    # (e)
    if outl:
        w("## (e) Outliers with and without a robust loss\n")
        w(f"**Measure.** {meta.get('outliers_samples')} uniform pairs, {float(meta.get('outliers_noise', 0)) * 100:g} % "
          f"relative Gaussian noise, then a fraction of the samples multiplied by {meta.get('outliers_factor')} "
          "(`hshfit::AddOutliers`: gross outliers). Fit by plain least squares (qr) and by Ceres with a Huber or "
          "Cauchy loss (scale from 1.4826 MAD of the residuals, re-estimated). Error: nrmse of the fit against the "
          "clean BRDF on 20000 fresh uniform pairs with theta_i, theta_o <= 80 degrees.\n")
        w(f"![outliers]({figs['outliers']})\n")
        fr = uniq(r["fraction"] for r in outl)
        w("| brdf | method | " + " | ".join(f"{100 * f:g} %" for f in fr) + " |")
        w("|---|---|" + "---|" * len(fr))
        for b in brdfs_e:
            for m in methods_e:
                w(f"| {b} | {m} | " + " | ".join(
                    e(rows("outliers", brdf=b, method=m, fraction=f)[0]["fresh_nrmse"], 3) + " / "
                    + e(rows("outliers", brdf=b, method=m, fraction=f)[0]["fresh_rel_rms"], 2) for f in fr) + " |")
        w("\nfresh nrmse / fresh rel_rms, by share of outliers.\n")

        def oe(b, m, f):
            r = [r for r in rows("outliers", brdf=b, fraction=f) if r["method"].startswith(m)]
            return r[0] if r else None

        facts = []
        for b in brdfs_e:
            f1 = [f for f in fr if f > 0][0] if any(f > 0 for f in fr) else fr[0]
            rob = max(oe(b, m, f)["fresh_nrmse"] for m in ["huber", "cauchy"] for f in fr)
            facts.append(f"{b}: least squares {pct(oe(b, 'least', 0.0)['fresh_nrmse'])} without outliers, "
                         f"{pct(oe(b, 'least', f1)['fresh_nrmse'])} with {100 * f1:g} % and "
                         f"{pct(oe(b, 'least', fr[-1])['fresh_nrmse'])} with {100 * fr[-1]:g} %; Huber and Cauchy at "
                         f"most {pct(rob)} over all fractions")
        w("**What it shows.** " + "; ".join(facts) + ". A gross outlier is a large residual that least squares "
          "squares: one percent of them already costs an order of magnitude, and the error grows with their "
          "share, while both robust losses ignore them up to the largest share tested. The caveat is in the "
          "no-outlier column: a robust loss also down-weights samples that are simply not representable at the "
          "chosen order. For Oren-Nayar that helps on this measure (the low-order fit stops chasing the growth "
          "towards the horizon, which theta <= 80 degrees excludes), but for Cook-Torrance the Cauchy loss treats "
          "the specular peak as outliers: its rel_rms is lower than least squares' but its nrmse, which the peak "
          "dominates, is higher, i.e. it fits the diffuse part and gives up the highlight.\n")
        w("**Use.** A robust loss (`--loss huber` with a Ceres solver) when data may hold gross errors "
          "(saturated pixels, stray light, mis-registered samples); Huber is the safer of the two, as it keeps "
          "a linear pull on large residuals. Check that the order can represent the peaks before trusting any "
          "robust fit, since real structure the model cannot follow is down-weighted like an outlier.\n")

    # (f)
    if gz:
        w("## (f) Grazing incidence\n")
        w(f"**Measure.** {meta.get('grazing_samples')} training pairs with "
          f"{float(meta.get('grazing_noise', 0)) * 100:g} % noise, either uniform over Omega x Omega ('all') or "
          "uniform with theta_i and theta_o <= 70 degrees ('no-grazing': both, since a reciprocal basis learns "
          "grazing incidence from grazing outgoing pairs too). Fits without penalty (qr) and with the smoothness "
          "penalty at the GCV lambda. Error on 40000 fresh uniform pairs by theta_i bin, each pair ordered so that "
          "theta_i >= theta_o (the bins are of max(theta_i, theta_o): the models are reciprocal, so a pair with a "
          "grazing outgoing direction is a grazing-incidence pair, and the 0-70 bin is exactly the no-grazing "
          "training domain): rel_rms = sqrt(mean(((f_hat - f) / f)^2)) (CONVENTIONS 5), dominated by the worst "
          "pairs, and the median relative error, the typical pair. Both BRDFs grow without bound as both angles "
          "approach 90 degrees.\n")
        w(f"![grazing]({figs['grazing']})\n")
        w("| brdf | family (N, P) | training | lambda | " + " | ".join(f"rel_rms {bn}" for bn in bins)
          + " | " + " | ".join(f"median {bn}" for bn in bins) + " |")
        w("|---|---|---|---|" + "---|" * (2 * len(bins)))
        for b in brdfs_f:
            for fam in fams_f:
                for t in ["all", "no-grazing"]:
                    for lr in ["none", "smoothness-gcv"]:
                        rr = {r["bin"]: r for r in rows("grazing", brdf=b, family=fam, training=t, lambda_rule=lr)}
                        if not rr:
                            continue
                        r0 = next(iter(rr.values()))
                        w(f"| {b} | {fam} ({int(r0['order'])}, {int(r0['P'])}) | {t} | {lr} | "
                          + " | ".join(e(rr[bn]["rel_rms"]) for bn in bins) + " | "
                          + " | ".join(e(rr[bn]["median_rel"]) for bn in bins) + " |")
        w("")

        def gv(b, fam, t, lr, bn, key):
            rr = rows("grazing", brdf=b, family=fam, training=t, lambda_rule=lr, bin=bn)
            return rr[0][key] if rr else float("nan")

        lo_bin, hi_bin = bins[0], bins[-1]
        facts_all, facts_ng = [], []
        for b in brdfs_f:
            med = {fam: gv(b, fam, "all", "none", hi_bin, "median_rel") for fam in fams_f}
            facts_all.append(f"{b}: " + ", ".join(f"{fam} {pct(gv(b, fam, 'all', 'none', lo_bin, 'median_rel'))} -> "
                                                  f"{pct(med[fam])}" for fam in fams_f))
            facts_ng.append(f"{b}: " + ", ".join(
                f"{fam} {pct(gv(b, fam, 'no-grazing', 'none', hi_bin, 'median_rel'))} "
                f"({pct(gv(b, fam, 'no-grazing', 'smoothness-gcv', hi_bin, 'median_rel'))} with smoothness-gcv)"
                for fam in fams_f))
        w("**What it shows.** Trained on all pairs, the families lose accuracy towards grazing incidence, where "
          "both BRDFs grow fastest; median relative error from the " + lo_bin + " to the " + hi_bin
          + " degree bin: " + "; ".join(facts_all) + " (halfdiff-hsh, whose coordinates follow the specular "
          "lobe, keeps its median error flat). rel_rms (the worst pairs) grows much faster than the median. Without grazing training pairs the " + hi_bin + " degree bin is pure extrapolation, and it "
          "fails: median relative error there " + "; ".join(facts_ng) + ". The high-order HSH families "
          "extrapolate worst, by orders of magnitude in rel_rms, and the low-order helmholtz-hsh (N = 3) best; "
          "a likely reason for the HSH/Zernike difference is their polar variable "
          "x = 2 cos theta - 1, which puts theta in (70, 90] degrees on a third of its range [-1, -0.32), against "
          "rho = sqrt(2) sin(theta / 2) in (0.81, 1] for Zernike. Inside the training domain (the 0-70 degree "
          "bin) the no-grazing fits are accurate. The smoothness penalty at the GCV lambda lowers the rel_rms of "
          "the HSH fits in the grazing bin by roughly two to four orders of magnitude, but their median errors there stay at tens to hundreds of percent: it does "
          "not make the extrapolation usable.\n")
        w("**Use.** A fit predicts grazing incidence only if its data contain grazing pairs (either direction "
          "beyond 70 degrees); for such data report errors by theta bin, since an all-sample error hides the "
          "grazing band. Without grazing data, do not evaluate the model beyond the measured polar range; if "
          "it must be, use a low order or zernike-iso with the smoothness penalty and treat the result as a "
          "guess.\n")

    w("## Which method when\n")
    w("- kappa(A) (reported by `hshfit fit`) below ~1e5: any solver; llt (normal equations, streamed) is the "
      "fastest and loses ~eps kappa^2 (section b).\n"
      "- kappa between ~1e5 and ~1e12: qr / tsqr (~eps kappa); never llt/ldlt.\n"
      "- rank deficient (grids with few incidences or azimuths, see the table in a) or kappa > 1e12: no "
      "solver can recover what the data do not determine; use `--regulariser smoothness` (section c), not "
      "ridge and not a rank-revealing solver's minimum-norm answer, or lower the order.\n"
      "- anisotropic models (helmholtz-hsh) need several phi_i; every grid sampler here has phi_i = 0 only "
      "(section a).\n"
      "- data that may hold gross errors: `--loss huber` (section e), after checking that the order "
      "represents the peaks.\n"
      "- grazing incidence is predicted only from grazing data (section f).\n"
      "- basis functions beyond degree ~20: only the recurrences (section d).\n")

    open(out_md, "w").write("\n".join(W) + "\n")


def main(argv=None):
    args = parse_args(argv)
    paths = Paths(args)
    D = Data(run_program(args, paths))
    figs = draw_figures(D, paths)
    failures = run_checks(D) if args.check else []
    write_report(D, figs, paths)
    tmp_dir, out_md, fig_dir = paths.tmp_dir, paths.out_md, paths.fig_dir
    if tmp_dir and not args.keep:
        shutil.rmtree(tmp_dir)
        print(f"rendered the report and {len(figs)} figures in {tmp_dir} (removed; --keep keeps it)")
    else:
        print(f"wrote {out_md}" + (f" and figures in {fig_dir}" if figs else ""))
    if failures:
        sys.exit(f"{len(failures)} sanity check(s) failed")


if __name__ == "__main__":
    main()

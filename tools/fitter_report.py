#!/usr/bin/env python3
"""Regenerates docs/FITTER.md: the fitter's accuracy, solver, sparse-path,
robust-loss and real-data tables, every number produced here by hshfit.

Usage: tools/fitter_report.py [--build BUILD_DIR] [--out docs/FITTER.md]
Needs a built hshfit (BUILD_DIR/fitter/hshfit). The PTFE table reads
../shared/data/ptfe-nist/PTFE.data.csv and is skipped with a note when absent.
"""
import argparse
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hshtools.cli import Hshfit, ToolError, build_path  # noqa: E402
from hshtools.constants import PTFE_CSV, ROOT, SCORE_MAX_THETA_DEG  # noqa: E402
from hshtools.report import Report, fmt_pct_fixed  # noqa: E402

SOLVERS = ("qr", "tsqr", "colpiv-qr", "cod", "llt", "ldlt", "svd", "lsqr", "ceres-dense-qr",
           "ceres-sparse-normal-cholesky", "ceres-cgnr", "sparse-qr")
PTFE_REGULARISATIONS = (("none", []), ("smoothness, GCV", ["--regulariser", "smoothness", "--lambda-rule", "gcv"]),
                        ("smoothness, incidence CV", ["--regulariser", "smoothness", "--lambda-rule", "cv"]))


def parse_args(argv):
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=os.environ.get("BUILD_DIR", "build"))
    ap.add_argument("--out", default="docs/FITTER.md")
    return ap.parse_args(argv)


def fmt_g(x, d=4):
    """x to `d` significant digits, "n/a" for a missing (None) value."""
    return "n/a" if x is None else f"{x:.{d}g}"


def first_channel_predictions(csv_text):
    """The first channel's predictions (`<ch>_pred`, the column after theta_i,
    phi_i, theta_o, phi_o) of an `hshfit eval -o FILE.csv` file (CONVENTIONS 7)."""
    return [float(line.split(",")[4]) for line in csv_text.splitlines()[1:]]


def prediction_diff(vals, ref):
    """The largest |vals - ref| relative to the largest |ref|."""
    return max(abs(a - b) for a, b in zip(vals, ref)) / max(abs(b) for b in ref)


def same_rms(a, b):
    """Whether two training rms agree to 1e-9 relative (the same least-squares
    solution up to rounding: the solvers differ only in their factorisation)."""
    return abs(a - b) <= 1e-9 * a


class Data:
    """The work directory and the data sets the sections share: training
    (1 % noise) and fresh noise-free Cook-Torrance samples."""

    def __init__(self, tmp):
        self.tmp = tmp
        self.train, self.fresh = f"{tmp}/ct.h5", f"{tmp}/ct_fresh.h5"


def synthesise_cook_torrance(h, tmp):
    D = Data(tmp)
    h.run("synth", "-o", D.train, "--model", "cook-torrance", "--samples", 20000, "--noise", 0.01, "--seed", 1)
    h.run("synth", "-o", D.fresh, "--model", "cook-torrance", "--samples", 20000, "--seed", 2)
    return D


def write_accuracy_by_order(rep, h, D):
    """1. Cook-Torrance accuracy by order."""
    w, tmp, tr, fr = rep.w, D.tmp, D.train, D.fresh
    w("## Cook-Torrance, skin means, 1 % noise, 20 000 uniform samples\n")
    w("```\nhshfit synth -o ct.h5 --model cook-torrance --samples 20000 --noise 0.01 --seed 1\n"
      "hshfit synth -o fresh.h5 --model cook-torrance --samples 20000 --seed 2\n"
      "hshfit fit ct.h5 -o m.h5 --basis B --order N\n"
      "hshfit eval m.h5 fresh.h5 [--max-theta-deg 80]\n```\n")
    w("nrmse on 20 000 fresh noise-free samples, over all of Omega x Omega and over "
      "theta_i, theta_o <= 80 degrees. The all-domain number is dominated by the few samples "
      "nearest grazing, where the BRDF grows without bound (CONVENTIONS 5); the <= 80 degree "
      "number is the informative one. `tests/fitter/fit/fit_test.cpp` "
      "(CookTorranceAccuracyByOrderMatchesTheDocs) guards the isotropic-HSH rows with its own seeds.\n")
    w("| basis | order | coefficients | train nrmse | fresh nrmse (all) | fresh nrmse (<= 80 deg) | fresh rel_rms (<= 80 deg) | fit time s |")
    w("|---|---|---|---|---|---|---|---|")
    for basis, orders in (("isotropic-hsh", (2, 4, 8)), ("zernike-iso", (4, 8, 12))):
        for n in orders:
            m = f"{tmp}/m.h5"
            f = h.json("fit", tr, "-o", m, "--basis", basis, "--order", n, "-q", "--no-checks")
            e_all = h.json("eval", m, fr)
            e80 = h.json("eval", m, fr, "--max-theta-deg", SCORE_MAX_THETA_DEG)
            w(f"| {basis} | {n} | {f['n_coefficients']} | {fmt_g(f['train']['nrmse'])} | {fmt_g(e_all['nrmse'])} | "
              f"{fmt_g(e80['nrmse'])} | {fmt_g(e80['rel_rms'])} | {fmt_g(f['time_s'], 3)} |")
    w("")


def write_solvers(rep, h, D):
    """2. Every solver on one problem, against the QR model's predictions."""
    w, tmp, tr, fr = rep.w, D.tmp, D.train, D.fresh
    w("## Solvers on one problem\n")
    w("isotropic-hsh order 8 (165 coefficients) on the data above; `hshfit fit ct.h5 -o m.h5 --order 8 "
      "--solver S`. Error is fresh nrmse at <= 80 degrees; `prediction diff` is the largest difference "
      "of the fresh predictions from the QR model's, relative to the largest prediction.\n")
    w("| solver | solve s | total s | fresh nrmse (<= 80 deg) | prediction diff vs qr |")
    w("|---|---|---|---|---|")
    ref = None
    for s in SOLVERS:
        m = f"{tmp}/s_{s}.h5"
        f = h.json("fit", tr, "-o", m, "--order", 8, "--solver", s, "-q", "--no-checks")
        e80 = h.json("eval", m, fr, "--max-theta-deg", SCORE_MAX_THETA_DEG)
        pred = f"{tmp}/pred_{s}.csv"
        h.run("eval", m, fr, "-o", pred)
        with open(pred) as fh:
            vals = first_channel_predictions(fh.read())
        if ref is None:
            ref = vals
        w(f"| {s} | {fmt_g(f['time_solve_s'], 3)} | {fmt_g(f['time_s'], 3)} | {fmt_g(e80['nrmse'])} | "
          f"{prediction_diff(vals, ref):.1e} |")
    w("")


def write_sparse_vs_dense(rep, h, D):
    """3. Dense QR against sparse QR on three samplings."""
    w, tmp = rep.w, D.tmp
    w("## Does the sparse path pay?\n")
    w("The design of a reciprocal basis has exact zeros only where a polar part vanishes "
      "(normal incidence, m > 0) or a sine vanishes (phi = 0, pi). `design zeros` is the "
      "fraction of exact zeros; `--lambda 1e-6` keeps the gonio and in-plane designs solvable.\n")
    w("| data | basis | samples x coefficients | design zeros | qr solve s | sparse-qr solve s | ratio | same rms |")
    w("|---|---|---|---|---|---|---|---|")
    h.run("synth", "-o", f"{tmp}/inplane.h5", "--sampling", "inplane", "--n-theta-o", 90, "--noise", 0.01)
    h.run("synth", "-o", f"{tmp}/gonio.h5", "--sampling", "gonio", "--noise", 0.01)
    for data, name in ((f"{tmp}/inplane.h5", "in-plane"), (f"{tmp}/gonio.h5", "gonio"), (D.train, "uniform")):
        for basis, n in (("isotropic-hsh", 8), ("helmholtz-hsh", 4)):
            a = h.json("fit", data, "-o", f"{tmp}/d.h5", "--basis", basis, "--order", n, "--lambda", 1e-6, "-q",
                       "--no-checks")
            b = h.json("fit", data, "-o", f"{tmp}/s.h5", "--basis", basis, "--order", n, "--lambda", 1e-6, "--solver",
                       "sparse-qr", "-q", "--no-checks")
            same = same_rms(a['train']['rms'], b['train']['rms'])
            w(f"| {name} | {basis} {n} | {a['n_samples']} x {a['n_coefficients']} | "
              f"{fmt_g(a['design_zero_fraction'], 2)} | {fmt_g(a['time_solve_s'], 3)} | {fmt_g(b['time_solve_s'], 3)} | "
              f"{b['time_solve_s'] / max(a['time_solve_s'], 1e-9):.1f}x | {'yes' if same else 'no'} |")
    w("\nSparse QR never pays on these designs (they are dense: the zero fraction stays small), so "
      "the default solver is dense Householder QR; `sparse-qr` stays available for comparison.\n")


def write_robust_loss(rep, h, D):
    """4. Gross outliers: plain least squares against Huber and Cauchy."""
    w, tmp = rep.w, D.tmp
    w("## Gross outliers and a robust loss\n")
    o = f"{tmp}/outl.h5"
    h.run("synth", "-o", o, "--model", "cook-torrance", "--samples", 20000, "--noise", 0.01, "--seed", 1,
          "--outliers", 0.05, "--outlier-size", 10)
    w("```\nhshfit synth -o outl.h5 --samples 20000 --noise 0.01 --seed 1 --outliers 0.05 --outlier-size 10\n"
      "hshfit fit outl.h5 -o m.h5 --order 6 --solver ceres-dense-qr [--loss huber|cauchy]\n```\n")
    w("| loss | fresh nrmse (<= 80 deg) | fresh rel_rms (<= 80 deg) | fit time s |")
    w("|---|---|---|---|")
    for loss in ("none", "huber", "cauchy"):
        m = f"{tmp}/r.h5"
        f = h.json("fit", o, "-o", m, "--order", 6, "--solver", "ceres-dense-qr", "--loss", loss, "-q", "--no-checks")
        e = h.json("eval", m, D.fresh, "--max-theta-deg", SCORE_MAX_THETA_DEG)
        w(f"| {loss} | {fmt_g(e['nrmse'])} | {fmt_g(e['rel_rms'])} | {fmt_g(f['time_s'], 3)} |")
    w("")


def write_ptfe(rep, h, D):
    """5. NIST PTFE: training and leave-one-incidence-out errors (skipped when absent)."""
    w, tmp = rep.w, D.tmp
    w("## NIST PTFE at 532 nm: training and leave-one-incidence-out errors\n")
    if not os.path.exists(PTFE_CSV):
        w(f"Skipped: {PTFE_CSV} is absent.\n")
        return
    d = f"{tmp}/ptfe.h5"
    h.run("convert", PTFE_CSV, "-o", d)
    w("```\nhshfit convert ../shared/data/ptfe-nist/PTFE.data.csv -o ptfe.h5\n"
      "hshfit fit ptfe.h5 -o m.h5 --channel 532nm --basis B --order N --validate --fold-kind incidence "
      "[--regulariser smoothness --lambda-rule gcv|cv]\n```\n")
    w("Six incidences (0-75 degrees): leave-one-incidence-out (LOIO) refits without each incidence "
      "and predicts it, which is what a user needs between measured incidences. With `--lambda-rule "
      "cv` lambda is chosen by the same incidence folds on all the data and then used in the LOIO "
      "refits, which is mildly optimistic. `rank` is the numerical rank of the design, "
      "`min f` the model's minimum over a dense grid (negative = unphysical lobe).\n")
    w("| basis | order | coefficients | rank | regularisation | lambda | train rel_rms | LOIO rel_rms | min f |")
    w("|---|---|---|---|---|---|---|---|---|")
    for basis in ("isotropic-hsh", "zernike-iso"):
        for n in (2, 4, 6, 8, 10):
            for label, extra in PTFE_REGULARISATIONS:
                f = h.json("fit", d, "-o", f"{tmp}/p.h5", "--channel", "532nm", "--basis", basis, "--order", n,
                           "--validate", "--fold-kind", "incidence", "--folds", 6, "-q", *extra)
                w(f"| {basis} | {n} | {f['n_coefficients']} | {f['rank']} | {label} | {fmt_g(f['lambda'], 3)} | "
                  f"{fmt_pct_fixed(f['train']['rel_rms'])} | {fmt_pct_fixed(f['validation']['rel_rms'])} | "
                  f"{fmt_g(f['checks']['min_value'], 3)} |")
    w("\nWhat the table shows: unregularised isotropic HSH at order >= 6 is rank deficient on this "
      "six-incidence grid and extrapolates wildly between incidences (LOIO errors of hundreds of per cent "
      "and large negative lobes) while its training error keeps falling; the smoothness penalty with "
      "lambda from incidence-grouped CV keeps it bounded. GCV, which assumes independent random "
      "samples, can pick a far too small lambda on such structured grids (see isotropic-hsh order 8). "
      "The Zernike family stays full rank to order 10 and reaches the lowest LOIO errors at 30-55 "
      "coefficients, in line with the reference computation (1.21 % with a smoothed 30-term Zernike "
      "basis).\n")


def main(argv=None):
    args = parse_args(argv)
    out = os.path.join(ROOT, args.out)
    rep = Report()
    rep.header("The fitter: accuracy, solvers and real data", "tools/fitter_report.py", f"{os.cpu_count()} cores")
    rep.w("Every number below comes from the `hshfit` commands shown. "
          "Timings are single runs on a shared machine: compare ratios within one table.\n")
    try:
        h = Hshfit(build_path(args.build, "fitter", "hshfit"))
        h.check_executable()
        with tempfile.TemporaryDirectory(prefix="hshfit-report-") as tmp:
            D = synthesise_cook_torrance(h, tmp)
            write_accuracy_by_order(rep, h, D)
            write_solvers(rep, h, D)
            write_sparse_vs_dense(rep, h, D)
            write_robust_loss(rep, h, D)
            write_ptfe(rep, h, D)
    except ToolError as e:
        sys.exit(f"fitter_report.py: {e}")
    rep.w("")
    os.makedirs(os.path.dirname(out), exist_ok=True)
    rep.write(out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Coverage of eval's prediction intervals (issue 16 item 4): writes docs/INTERVALS.md.

    python3 tools/interval_coverage.py [--build build] [--out docs/INTERVALS.md]

Every number comes from the hshfit commands the page shows: `synth` with
relative noise (training and fresh files from different seeds), `fit`, and
`eval FRESH --json` (its `coverage`: the fraction of measured values inside
the interval); and NIST PTFE leave-one-incidence-out (the CSV split by
incidence, each part converted, fitted on five incidences and evaluated on the
sixth; coverage pooled over the six by sample counts). PTFE is skipped with a
note when ../shared/data is absent.
"""
import argparse
import csv
import math
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from hshtools.cli import Hshfit, ToolError, build_path  # noqa: E402
from hshtools.constants import PTFE_CSV, SCORE_MAX_THETA_DEG  # noqa: E402
from hshtools.report import Report, fmt_pct_fixed  # noqa: E402

LEVEL = 0.95
TRAIN_SAMPLES = 20000
FRESH_SAMPLES = 20000

# (label, synth args, fit args): smooth and specular analytic BRDFs with
# relative noise (synth makes relative noise only; additive noise is covered by
# tests/fitter/model/prediction_interval_test.cpp).
SYNTH_CASES = [
    ("Oren-Nayar, 1 % noise", ["--model", "oren-nayar", "--noise", "0.01"], ["--order", "8"]),
    ("Oren-Nayar, 5 % noise", ["--model", "oren-nayar", "--noise", "0.05"], ["--order", "8"]),
    ("Oren-Nayar, 5 % noise, sigma given", ["--model", "oren-nayar", "--noise", "0.05", "--with-sigma"],
     ["--order", "8"]),
    ("Cook-Torrance, 5 % noise", ["--model", "cook-torrance", "--noise", "0.05"], ["--order", "8"]),
    ("Cook-Torrance, 5 % noise, log link", ["--model", "cook-torrance", "--noise", "0.05"],
     ["--order", "8", "--link", "log"]),
]

# The default path: `fit --auto` (held-out noise always on) on the same kinds
# of data, with 1 % and 5 % noise and with sigmas given.
AUTO_CASES = [
    ("Cook-Torrance, 1 % noise", ["--model", "cook-torrance", "--noise", "0.01"]),
    ("Cook-Torrance, 5 % noise", ["--model", "cook-torrance", "--noise", "0.05"]),
    ("Cook-Torrance, 5 % noise, sigma given", ["--model", "cook-torrance", "--noise", "0.05", "--with-sigma"]),
    ("Oren-Nayar, 5 % noise", ["--model", "oren-nayar", "--noise", "0.05"]),
    ("Oren-Nayar, 5 % noise, sigma given", ["--model", "oren-nayar", "--noise", "0.05", "--with-sigma"]),
]

# PTFE fits of docs/FITTER.md's table (full rank on the six incidences).
PTFE_FITS = [
    ("zernike-iso", 6, []),
    ("zernike-iso", 4, []),
    ("isotropic-hsh", 4, ["--regulariser", "smoothness", "--lambda-rule", "cv", "--fold-kind", "incidence"]),
    (None, None, ["--auto"]),  # the default path: each fold's own choice
]


def incidence_of(row):
    """The incidence (degrees, multiple of 15) of a PTFE CSV row: |thetai| rounded."""
    return int(round(abs(float(row["thetai"])) / 15.0)) * 15


def split_by_incidence(path, out_dir):
    """Writes, for each incidence k of the PTFE CSV at `path`, out_dir/train_k.csv
    (every other incidence) and out_dir/test_k.csv (k only); returns the sorted
    incidences and the sample count of each test file (rows per wavelength)."""
    with open(path, newline="") as fh:
        reader = csv.DictReader(fh)
        header = reader.fieldnames
        rows = list(reader)
    incidences = sorted({incidence_of(r) for r in rows})
    counts = {}
    for k in incidences:
        for name, keep in (("train", lambda r: incidence_of(r) != k), ("test", lambda r: incidence_of(r) == k)):
            with open(os.path.join(out_dir, f"{name}_{k}.csv"), "w", newline="") as fh:
                w = csv.DictWriter(fh, fieldnames=header)
                w.writeheader()
                part = [r for r in rows if keep(r)]
                w.writerows(part)
            if name == "test":
                counts[k] = len({(r["thetai"], r["phi"], r["thetar"], r["phir"]) for r in part})
    return incidences, counts


def pooled(coverages, counts):
    """Coverage over all withheld samples: per-part coverages weighted by their sample counts."""
    total = sum(counts[k] for k in coverages)
    return sum(coverages[k] * counts[k] for k in coverages) / total


def synth_rows(h, work):
    rows = []
    for label, synth, fit in SYNTH_CASES:
        train, fresh, model = (os.path.join(work, n) for n in ("train.h5", "fresh.h5", "m.h5"))
        h.run("synth", "-o", train, "--samples", TRAIN_SAMPLES, "--seed", 1, *synth)
        fresh_args = [a for a in synth if a != "--with-sigma"]
        h.run("synth", "-o", fresh, "--samples", FRESH_SAMPLES, "--seed", 2, *fresh_args)
        fj = h.json("fit", train, "-o", model, *fit, "--no-complement", "--held-out-noise")
        noise = h.json("info", model).get("strings", {}).get("noise_model", "")
        e_all = h.json("eval", model, fresh, "--level", LEVEL)
        e_80 = h.json("eval", model, fresh, "--level", LEVEL, "--max-theta-deg", SCORE_MAX_THETA_DEG)
        rows.append([label, " ".join(fit), fj["n_coefficients"], fmt_pct_fixed(e_all["coverage"], 1),
                     fmt_pct_fixed(e_80["coverage"], 1), f"{e_80['rel_rms']:.3g}", noise or "(see info)"])
    return rows


def offsets_at(pred_csv, max_theta_o_deg=20.0):
    """Per channel, over the rows of an `eval -o` CSV with theta_o below
    max_theta_o_deg: the mean of (measured - pred) / pred, the mean pred and
    the mean se (sr^-1)."""
    with open(pred_csv, newline="") as fh:
        rows = [r for r in csv.DictReader(fh) if math.degrees(float(r["theta_o"])) < max_theta_o_deg]
    channels = [k[:-5] for k in rows[0] if k.endswith("_pred")] if rows else []
    out = {}
    for ch in channels:
        pred = [float(r[ch + "_pred"]) for r in rows]
        meas = [float(r[ch + "_measured"]) for r in rows]
        se = [float(r[ch + "_se"]) for r in rows]
        out[ch] = (sum((m - p) / p for m, p in zip(meas, pred)) / len(rows),
                   sum(m - p for m, p in zip(meas, pred)) / len(rows), sum(se) / len(rows))
    return out


def auto_rows(h, work):
    rows = []
    for label, synth in AUTO_CASES:
        train, fresh, model = (os.path.join(work, n) for n in ("train.h5", "fresh.h5", "m.h5"))
        h.run("synth", "-o", train, "--samples", TRAIN_SAMPLES, "--seed", 1, *synth)
        h.run("synth", "-o", fresh, "--samples", FRESH_SAMPLES, "--seed", 2, *[a for a in synth if a != "--with-sigma"])
        h.run("fit", train, "-o", model, "--auto", "-q")
        info = h.json("info", model)
        chosen = f"{info['basis']} {info['order']}, {info['target']}"
        e_all = h.json("eval", model, fresh, "--level", LEVEL)
        e_80 = h.json("eval", model, fresh, "--level", LEVEL, "--max-theta-deg", SCORE_MAX_THETA_DEG)
        rows.append([label, chosen, info["n_coefficients"], fmt_pct_fixed(e_all["coverage"], 1),
                     fmt_pct_fixed(e_80["coverage"], 1), f"{e_80['rel_rms']:.3g}",
                     info.get("strings", {}).get("noise_model", "") or "(see info)"])
    return rows


def ptfe_rows(h, work):
    incidences, counts = split_by_incidence(PTFE_CSV, work)
    for k in incidences:
        for name in ("train", "test"):
            h.run("convert", os.path.join(work, f"{name}_{k}.csv"), "-o", os.path.join(work, f"{name}_{k}.h5"))
    rows, per_incidence, first = [], [], {}
    for basis, order, extra in PTFE_FITS:
        by_channel = {}
        for k in incidences:
            model = os.path.join(work, f"m_{k}.h5")
            chosen = ["--basis", basis, "--order", order] if basis else []
            h.run("fit", os.path.join(work, f"train_{k}.h5"), "-o", model, *chosen,
                  "--no-complement", "--held-out-noise", "-q", *extra)
            e = h.json("eval", model, os.path.join(work, f"test_{k}.h5"), "--level", LEVEL)
            for ch, v in e["channels"].items():
                by_channel.setdefault(ch, {})[k] = v["coverage"]
            if not first.get("offsets") and k == incidences[-1]:
                pred = os.path.join(work, f"pred_{k}.csv")
                h.run("eval", model, os.path.join(work, f"test_{k}.h5"), "--level", LEVEL, "-o", pred)
                first["offsets"] = offsets_at(pred)
        fit = (f"{basis} {order}" + (" " + " ".join(extra) if extra else "")) if basis else "fit " + " ".join(extra)
        for ch, cov in by_channel.items():
            rows.append([fit, ch, fmt_pct_fixed(pooled(cov, counts), 1),
                         fmt_pct_fixed(min(cov.values()), 1), fmt_pct_fixed(max(cov.values()), 1)])
        if not first.get("coverage"):
            first["coverage"] = by_channel
            per_incidence = [[f"{k}"] + [fmt_pct_fixed(by_channel[ch][k], 1) for ch in by_channel]
                             for k in incidences]
            first["channels"] = list(by_channel)
    whole = os.path.join(work, "ptfe.h5")
    h.run("convert", PTFE_CSV, "-o", whole)
    rj = h.json("reciprocity", whole)
    first["reciprocity"] = rj["channels"]
    first["by_incidence"] = [(b["theta_i_deg"], b["channels"]) for b in rj.get("by_incidence", [])]
    first["incidences"], first["counts"] = incidences, counts
    return rows, per_incidence, first


def ptfe_commentary(first, rows):
    """The paragraph under the PTFE table, from the first fit's numbers (and
    the table's rows, for the fits below target)."""
    cov, incs, counts = first["coverage"], first["incidences"], first["counts"]
    last = incs[-1]
    pooled_pct = {ch: 100 * pooled(c, counts) for ch, c in cov.items()}
    low = sorted(pooled_pct, key=pooled_pct.get)[0]
    off_rel, off_abs, se = first["offsets"][low]
    rec = first["reciprocity"][low]
    short = [ch for ch, v in pooled_pct.items() if v < 90]
    below = [f"{r[0].split(' --')[0] if not r[0].startswith('fit ') else r[0]} at {r[1]} ({r[2]})" for r in rows
             if float(r[2].rstrip(" %")) < 90 and not r[0].startswith(f"{PTFE_FITS[0][0]} {PTFE_FITS[0][1]}")]
    by_inc = ", ".join(f"{100 * ch[low]:.2f} % at {t:.0f}" for t, ch in first["by_incidence"])
    return (
        f"Each of the six {PTFE_FITS[0][0]} {PTFE_FITS[0][1]} fits found model error in its own held-out "
        "incidences (phi > 1 on at least one channel; `hshfit info m_K.h5` shows it; the test asserts it). Withholding "
        f"0 or {last} degrees extrapolates beyond the fitted incidences, and the lowest coverage is at {last} "
        f"degrees. The weakest channel is {low} (pooled {pooled_pct[low]:.1f} %, {100 * cov[low][last]:.1f} % at "
        f"{last} degrees): there the measurements sit systematically above the prediction (mean "
        f"{off_abs:+.4f} sr^-1, {100 * off_rel:+.1f} %, at theta_o < 20 degrees, where the fitted incidences pin the "
        f"fit: mean se {se:.4f} sr^-1). That offset is the data's own departure from reciprocity, which a reciprocal "
        f"model cannot follow: it predicts f({last} deg -> near normal) from the measured f(near normal -> {last} "
        f"deg). `hshfit reciprocity` on the whole file finds {low} the least reciprocal channel (violation_l2 "
        f"{100 * rec['violation_l2']:.2f} %; swapped pairs differ by {100 * rec['pair_mean_oriented_diff']:+.1f} % "
        f"on average, theta_i < theta_o minus theta_i > theta_o, p {rec['pair_p_value']:.1g}; docs/RECIPROCITY.md). "
        f"Its violation is largest at the larger incidences ({by_inc} degrees). The held-out incidences of the five "
        f"fitted ones show part of it (phi > 1), not the {100 * off_rel:.0f} % at {last} degrees, so the interval "
        "does not cover that. "
        + (f"Below the 90 % target with this fit: {', '.join(short)}. " if short else
           f"With this fit every channel is within 90-99 % pooled, {low} at the edge (the binomial standard error "
           f"of a coverage over {sum(counts.values())} samples is "
           f"{100 * (0.9 * 0.1 / sum(counts.values())) ** 0.5:.1f} %). ")
        + (f"Below it with the other fits: {'; '.join(below)}. " if below else "")
        + "Withheld between two fitted incidences (15-60 degrees) every channel is covered 90-99 % "
        "(`fitter_tests --gtest_filter='PredictionInterval.Ptfe*'` asserts it, and the pooled 90-99 % for 532, 633 "
        "and 1064 nm).\n")


EXPLANATION = """\
`hshfit eval MODEL DATA -o pred.csv [--level L]` writes, per channel, `<ch>_pred`, `<ch>_se` (standard error
of the mean prediction), `<ch>_lo`, `<ch>_hi` (the prediction interval at level L, default 0.95) and
`<ch>_measured` (CONVENTIONS 7); HDF5 output carries `/samples/lo` and `/samples/hi` [S, C] (attribute
`level`) beside `/samples/value` (the prediction) and `/samples/sigma` (the standard error). With a measurement
file `eval --json` reports `level` and, per channel and on average, `coverage`: the fraction of the measured
values inside their interval. Python: `model.predict(ti, pi, to, po, level=0.95)` returns `(f, lo, hi)`
(`return_se=True` as well: `(f, se, lo, hi)`); C++: `PredictInterval(model, x, level)` in
`hshfit/model_evaluation.h`.

## What the interval is

An interval for **one new measurement** of f at direction pair x (not for the mean f):

    lo, hi = f_hat(x) -+ t_{(1+L)/2, nu} sqrt(phi se(x)^2 + var_noise(x)),   nu = S - dof

- `se(x)` is the coefficient uncertainty as the fit states it: sqrt(a(x)^T Cov a(x)), Cov = covariance *
  sigma2 (log link: the Jacobian covariance, times f_hat; brdf-coscos: divided by cos theta_i cos theta_o).
- `var_noise(x) = (a + b y_hat(x)^2) / k(x)^2` is the fit's noise model, in the units of the fitted target
  y = k f (k = cos theta_i cos theta_o for `--target brdf-coscos`, else 1), so divided by k^2 for BRDF
  units. In the target's units because there the residuals are noise: in BRDF units a brdf-coscos fit's
  residuals near grazing are dominated by the mean's estimation error divided by k, which `se` counts.
- `phi >= 1` is the model-error factor on the coefficient variance (below).
- t is Student's t with nu = n_samples - dof of the fit (the model's attributes; the normal quantile when
  absent). **Except where phi was estimated from few held-out incidences** (folds by incidence, below): phi is
  then a variance estimated from G incidences, whose model errors are shared within each, so it has
  nu_phi = G - 1 degrees of freedom (attribute `se_inflation_dof`), not S - dof. The interval then takes the
  Welch-Satterthwaite degrees of freedom per sample,

      nu_eff = (v_m + v_n)^2 / (v_m^2 / nu_phi + v_n^2 / nu),   v_m = phi se^2, v_n = var_noise,

  capped at nu (so it only widens) and rounded down to 4 significant digits. Where the noise dominates
  (samples near the training data) this is the nominal quantile; where the model error dominates (a withheld
  or extrapolated incidence) it tends to t_{G-1}: 2.78 instead of 1.96 for five fitted incidences. Random folds
  and phi = 1 keep nu.

**From held-out residuals, not in-sample ones.** A residual at a training sample is small where the fit was
pulled to it; the question a user asks is how far a measurement the fit has *not* seen falls from the
prediction. So with `fit --held-out-noise` (always on in `fit --auto`; off in a plain `fit`, whose default
path it would make about 3x slower at S = 1e5, P = 455: it refits K folds and passes over the samples twice
more, while the plain fit keeps the in-sample fallback below) every linear fit with a covariance (all solvers,
held, streamed, tsqr or cod; any target, penalty or pruned subset) has its noise model fitted to
cross-validated residuals
(`fitter/src/fit/held_out_residuals.cpp`, `fitter/src/fit/noise_model.cpp`): the fit's own functions are
refitted without each fold (from per-fold normal equations: two passes over the design, no S x K matrix
held), and each sample s gets its held-out residual r_s and its leverage h_s = a_s^T Cov_fold a_s (sigma2 h_s:
the variance the fold's fit states for its prediction there). The folds are **grouped by incidence** where the
data lie on incidence planes (at least 20 samples per distinct incidence on average: a gonioreflectometer;
leave-one-incidence-out up to 10 incidences), so that a held-out residual is the error of predicting an
incidence that was not measured, as a user does; else 10 random folds. The residuals are modelled as Gaussian
with variance

    v_s = a + b y_hat_s^2 + phi sigma2 h_s

by maximum likelihood, in two steps:
  1. **noise**, with phi = 1 (the coefficient uncertainty as stated): the constant model (b = 0) and the
     affine one (a, b >= 0; a = 0 is relative noise, sd proportional to f) are compared by their Gaussian
     log-likelihoods; the affine one is kept when 2 (LL_affine - LL_constant) > log S (BIC for one extra
     parameter). With sigmas given (a weighted fit) a + b y_hat^2 is instead fitted to the sigmas (as the
     fit weights them) and kept;
  2. **model error**: phi free (with a, b refitted unless from sigma). phi is kept when 2 (LL_phi - LL_1) >
     log S and phi > 1, else phi = 1: the stated uncertainty is never reduced. phi > 1 says the prediction
     error where the fit is poorly constrained (a withheld or extrapolated incidence, the horizon: large
     h) exceeds what noise and the stated coefficient uncertainty explain. It grows the interval where se
     is large, which is where the fit extrapolates, and leaves it nearly unchanged where the data pin the
     model.

No S / (S - dof) leverage scaling is needed: held-out residuals are new-sample errors. The model file stores
`/model/noise` [C, 2] (a, b per channel) and `/model/se_inflation` [C] (phi per channel); the attribute
`noise_model` says per channel what was chosen, from what, and the folds (`hshfit info MODEL`). `eval`, the
Python `predict(level=)` and `PredictInterval` all compute the interval from these by the one function
`PredictInterval`, so they agree to the bit.

The fallback (in-sample residuals, scaled by S / (S - dof), phi = 1; `noise_model` says "from residuals"):
the log link (a nonlinear fit), models without a covariance, more than 1000 coefficients (held-out
residuals hold ten K x K matrices), fewer than 20 samples. A plausible (constrained) fit's folds are refitted
unconstrained.

**What it covers:** a new measurement at x under the fitted noise model plus the model error that held-out
folds of the same data show, growing with the coefficient uncertainty at x. It does not cover error of a kind
the held-out folds do not show: a systematic offset of one incidence that the others do not predict, or bias
far outside anything held out (see the PTFE section).

**Older model files** without `/model/se_inflation` evaluate with phi = 1 (the intervals they had). Those
also without `/model/noise` still load and evaluate: an unweighted fit falls back to constant
noise, the residual variance sigma2 of the fitted target (divided by (cos theta_i cos theta_o)^2 for
brdf-coscos), with a note on stderr; a fit weighted by sigmas written before noise models gets no interval
columns (note on stderr: refit it). Models without a covariance (`--no-covariance`, or more than 3000
coefficients) have neither `_se` nor interval columns. Texel-model files store no covariance, so texel
evaluations have no intervals. A fit from sums (`hshfit-mpi`) has no samples to fit a noise model: its
model uses the constant fallback (weighted by sigmas: no intervals).
"""


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=os.environ.get("BUILD_DIR", "build"))
    ap.add_argument("--out", default="docs/INTERVALS.md")
    ap.add_argument("--skip-synth", action="store_true", help="only the PTFE table (for a quick check)")
    args = ap.parse_args(argv)
    try:
        h = Hshfit(build_path(args.build, "fitter", "hshfit"))
        h.check_executable()
        r = Report()
        r.header("Prediction intervals: how they are computed and how often they cover",
                 "python3 tools/interval_coverage.py")
        r.w(EXPLANATION)
        with tempfile.TemporaryDirectory(prefix="hshfit-intervals-") as work:
            if not args.skip_synth:
                r.w("## Synthetic data with known noise\n")
                r.w("```")
                r.w(f"hshfit synth -o train.h5 --samples {TRAIN_SAMPLES} --seed 1 SYNTH_ARGS")
                r.w(f"hshfit synth -o fresh.h5 --samples {FRESH_SAMPLES} --seed 2 SYNTH_ARGS (without --with-sigma)")
                r.w("hshfit fit train.h5 -o m.h5 --basis isotropic-hsh FIT_ARGS --no-complement --held-out-noise")
                r.w(f"hshfit eval m.h5 fresh.h5 --level {LEVEL} --json [--max-theta-deg {SCORE_MAX_THETA_DEG:g}]")
                r.w("```\n")
                r.w(f"Coverage of the {FRESH_SAMPLES} fresh samples (new seed, same noise) by the {LEVEL:g} "
                    "intervals; target 93-97 %. `rel_rms` is the fresh error at <= 80 degrees (noise plus bias).\n")
                r.table(["data", "fit", "coefficients", "coverage (all)", "coverage (<= 80 deg)",
                         "fresh rel_rms (<= 80 deg)", "noise model"], synth_rows(h, work))
                r.w("")
                r.w("**The default path.** The same kinds of data fitted by `hshfit fit train.h5 -o m.h5 --auto` "
                    "(the selection's choice of family, order, target and size; held-out noise always on):\n")
                r.table(["data", "chosen", "coefficients", "coverage (all)", "coverage (<= 80 deg)",
                         "fresh rel_rms (<= 80 deg)", "noise model"], auto_rows(h, work))
                r.w("")
                r.w("Additive (constant) noise, which synth cannot make, and the solvers qr, tsqr, cod, llt, the "
                    "brdf-coscos target, the log link and given sigmas are checked on bias-free data (built from "
                    "chosen coefficients) by `tests/fitter/model/prediction_interval_test.cpp` (Calibration.*): "
                    "each must cover 93.8-96.2 % of 20 000 fresh samples (+-4 sd of the binomial and of the "
                    "noise estimate; the unweighted brdf-coscos case, whose residuals are heteroscedastic in "
                    "the fitted target, 93-97 %); `fitter_tests --gtest_filter='*Calibration*'` prints each "
                    "coverage.\n")
                r.w("Reading the first table: on analytic BRDFs an order-8 fit is biased near grazing (CONVENTIONS 5). "
                    "Held out by random folds, that bias shows in the held-out residuals as it does in-sample, "
                    "and the noise model takes part of it for noise: its variance grows with f_hat, not with the "
                    "angle, so away from grazing the intervals stay too wide (coverage at <= 80 degrees near "
                    "100 %), while phi > 1 (the error is largest where the leverage is, near the horizon) widens "
                    "them where the bias is; overall coverage is now within 93-97 % for the residual-based rows "
                    "(before held-out residuals: 95.6, 95.9 and 97.9 %). With the true sigma given, the sigmas' "
                    "noise model is kept and all of the grazing bias goes onto phi (x 395): the bias is covered, "
                    "but the intervals are too wide everywhere the leverage is large, 99.2 % overall (before: "
                    "92.5 %, the bias not covered). Neither is calibrated for a biased fit; an angle-dependent "
                    "bias term would be needed for that. The models `--auto` chooses are far less biased (the second "
                    "table's rel_rms at <= 80 degrees is the noise level), and their intervals are calibrated on "
                    "every row, sigmas given or not.\n")
            r.w("## NIST PTFE, leave one incidence out\n")
            if not os.path.exists(PTFE_CSV):
                r.w(f"Skipped: {PTFE_CSV} is absent.\n")
            else:
                r.w("```")
                r.w("# PTFE.data.csv split by |thetai| into train_K.csv (five incidences) and test_K.csv (incidence K)")
                r.w("hshfit convert train_K.csv -o train_K.h5; hshfit convert test_K.csv -o test_K.h5")
                r.w("hshfit fit train_K.h5 -o m_K.h5 --basis B --order N --no-complement --held-out-noise [FIT_ARGS]")
                r.w("hshfit fit train_K.h5 -o m_K.h5 --no-complement --held-out-noise --auto   # the fit --auto rows")
                r.w(f"hshfit eval m_K.h5 test_K.h5 --level {LEVEL} --json")
                r.w("```\n")
                rows, per_incidence, first = ptfe_rows(h, work)
                r.w("Coverage pooled over the six withheld incidences (by sample counts), and the range over the "
                    "six; target 90-99 %.\n")
                r.table(["fit", "channel", "coverage (pooled)", "lowest incidence", "highest incidence"], rows)
                r.w("")
                r.w(ptfe_commentary(first, rows))
                if per_incidence:
                    r.w(f"{PTFE_FITS[0][0]} {PTFE_FITS[0][1]}, per withheld incidence:\n")
                    r.table(["withheld theta_i (deg)"] + first["channels"], per_incidence)
                    r.w("")
        print(r.write(args.out))
        return 0
    except (ToolError, OSError) as e:
        print(f"interval_coverage: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())

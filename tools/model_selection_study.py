#!/usr/bin/env python3
"""Regenerates docs/MODEL_SELECTION.md: what `hshfit fit --auto` chooses on
synthetic and real data, its cross-validated error, runner-ups, cost, and the
sensitivity to the score domain, the anisotropy test, the stability verdict
and the coefficient pruning. Every number comes from the hshfit commands
shown.

Usage: tools/model_selection_study.py [--build BUILD_DIR] [--out docs/MODEL_SELECTION.md]
Real data are read from ../shared/data and skipped with a note when absent.
"""
import argparse
import os
import sys
import tempfile
import time
from collections import namedtuple

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hshtools.cli import Hshfit, ToolError, build_path  # noqa: E402
from hshtools.constants import PTFE_CSV, ROOT, SHARED_DATA  # noqa: E402
from hshtools.report import Report, fmt_pct_fixed as pct  # noqa: E402

RETRO = os.path.join(SHARED_DATA, "alta-retro", "retro-3M-jaune.dat")
# The synthetic sets: name, description, `hshfit synth` options.
SYNTHETIC = (
    ("ct", "Cook-Torrance, skin means, 6000 uniform, 1 % noise",
     ("--model", "cook-torrance", "--samples", 6000, "--noise", 0.01, "--seed", 5)),
    ("ct-gonio", "Cook-Torrance, skin means, 6-incidence gonio grid, 1 % noise",
     ("--model", "cook-torrance", "--sampling", "gonio", "--noise", 0.01, "--seed", 5)),
    ("ct-aniso", "anisotropic Cook-Torrance (m_x 0.2, m_y 0.4), 6000 uniform, 1 % noise",
     ("--model", "cook-torrance-aniso", "--samples", 6000, "--noise", 0.01, "--seed", 5)),
    ("on0", "Oren-Nayar sigma = 0 (Lambert), 2000 uniform, 1 % noise",
     ("--model", "oren-nayar", "--sigma", 0, "--samples", 2000, "--noise", 0.01, "--seed", 5)),
    ("on5", "Oren-Nayar sigma = 0.5, 4000 uniform, 1 % noise",
     ("--model", "oren-nayar", "--sigma", 0.5, "--samples", 4000, "--noise", 0.01, "--seed", 5)),
)
SCORE_DOMAINS_DEG = (80, 85, 90)  # the sensitivity sweep of --score-max-theta-deg
SHOWN_CANDIDATES = 8
SHOWN_PRUNING_STEPS = 12

# One data set: its name, description, file, extra fit options and how it was made.
DataSet = namedtuple("DataSet", "name desc path extra how")


def parse_args(argv):
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=os.environ.get("BUILD_DIR", "build"))
    ap.add_argument("--out", default="docs/MODEL_SELECTION.md")
    return ap.parse_args(argv)


# ------------------------------------------------------------------ runs
def make_data_sets(h, tmp):
    """The synthetic sets and the real ones present: (sets, paths of the absent real files)."""
    sets, missing = [], []
    for name, desc, opts in SYNTHETIC:
        path = f"{tmp}/{name}.h5"
        h.run("synth", "-o", path, *opts)
        sets.append(DataSet(name, desc, path, [], "hshfit synth " + " ".join(map(str, opts))))
    for src, name, desc, extra, how in (
            (PTFE_CSV, "ptfe", "NIST PTFE, 532 nm (1824 samples, 6 incidences)", ["--channel", "532nm"],
             "hshfit convert ../shared/data/ptfe-nist/PTFE.data.csv -o ptfe.h5"),
            (RETRO, "retro", "3M retro-reflective tape (7311 samples, 3 incidences)", [],
             "hshfit convert ../shared/data/alta-retro/retro-3M-jaune.dat -o retro.h5")):
        if os.path.exists(src):
            h.run("convert", src, "-o", f"{tmp}/{name}.h5")
            sets.append(DataSet(name, desc, f"{tmp}/{name}.h5", extra, how))
        else:
            missing.append(src)
    return sets, missing


def run_selections(h, tmp, sets):
    """name -> (the `fit --auto` JSON, the JSON of one plain fit of the chosen model)."""
    runs = {}
    for s in sets:
        j = h.json("fit", s.path, "-o", f"{tmp}/{s.name}-auto.h5", "--auto", "-q", *s.extra)
        c = j["auto"]["chosen"]
        single = h.json("fit", s.path, "-o", f"{tmp}/{s.name}-one.h5", "--basis", c["basis"], "--order", c["order"],
                        "--target", c["target"], "--regulariser", "smoothness", "--lambda", c["lambda"], "--solver",
                        "cod", "-q", *s.extra)
        runs[s.name] = (j, single)
    return runs


def run_ptfe_pruning_tolerance(h, tmp, sets):
    """PTFE's `--auto` with a one-standard-error pruning tolerance (None without PTFE)."""
    if not any(s.name == "ptfe" for s in sets):
        return None
    return h.json("fit", f"{tmp}/ptfe.h5", "-o", f"{tmp}/ptfe-1se.h5", "--auto", "-q", "--channel", "532nm",
                  "--prune-tolerance-se", 1)


def run_score_domains(h, tmp, sets):
    """[(data set, T, the `fit --auto --score-max-theta-deg T` JSON)] for the uniform CT and PTFE sets."""
    out = []
    for s in sets:
        if s.name not in ("ct", "ptfe"):
            continue
        for t in SCORE_DOMAINS_DEG:
            out.append((s, t, h.json("fit", s.path, "-o", f"{tmp}/s.h5", "--auto", "-q", "--score-max-theta-deg", t,
                                     *s.extra)))
    return out


# ------------------------------------------------------------------ rendering
def anisotropy_verdict(an):
    """The anisotropy test's verdict for the table (the JSON `auto.anisotropy`)."""
    if not an.get("tested"):
        return "not tested"
    if not an["determined"]:
        return "undetermined"
    return (f"{'anisotropic' if an['anisotropic'] else 'isotropic'} (held-out gain {pct(an['cv_gain'])}, "
            f"p {an['cv_p_value']:.2g})")


def best_by_family(candidates):
    """family -> its first (best-ranked) candidate, in the order the families first appear."""
    best = {}
    for c in candidates:
        best.setdefault(c["basis"], c)
    return best


def is_chosen(c, chosen):
    return (c["basis"], c["order"], c["target"]) == (chosen["basis"], chosen["order"], chosen["target"])


def pruning_path_text(path, shown=SHOWN_PRUNING_STEPS):
    """The first `shown` pruning steps as "coefficients: score", with " ..." when there are more."""
    text = ", ".join(f"{p['n_coefficients']}: {pct(p['cv_rel_rms'])}" for p in path[:shown])
    return text + (" ..." if len(path) > shown else "")


def selection_row(desc, j, single):
    """The 'What it chooses' table row of one data set."""
    a, c = j["auto"], j["auto"]["chosen"]
    pr = a["pruning"]
    st = a.get("stability", {})
    return (f"| {desc} | {a['folds']['n']} {a['folds']['kind']} | {anisotropy_verdict(a['anisotropy'])} | "
            f"{c['basis']} {c['order']} | {c['target']} | "
            f"{c['lambda']:.3g} | {pct(c['cv_rel_rms'])} +- {pct(c['cv_rel_rms_se'])} | {pr['n_after']} / {pr['n_before']} | "
            f"{pct(pr['cv_rel_rms_after'])} +- {pct(pr['cv_rel_rms_se_after'])} | {'yes' if st.get('supported', True) else '**no**'} | "
            f"{pct(j['validation']['rel_rms'])} | {pct(j['validation']['nrmse'])} | {a['time_s'] + j['time_s']:.2f} | {single['time_s']:.2f} |")


def write_method(rep, missing, load_start, load_end, wall_s):
    w = rep.w
    rep.header("Model selection: `hshfit fit --auto`", "tools/model_selection_study.py", f"{os.cpu_count()} cores")
    w("The method is stated in `fitter/include/hshfit/model_selection.h`: every family "
      "and the fitted quantities brdf and brdf-coscos-soft, nested orders up to 600 coefficients (and S/4), the "
      "smoothness penalty at the best of 12 lambdas (0 included), scored by held-out rel_rms over samples "
      "with theta_i, theta_o <= 85 degrees; folds grouped by incidence when the data have <= 30 incidence "
      "directions; the smallest candidate within one standard error of the best wins. Before the scan the data "
      "are tested for anisotropy (halfdiff-hsh of order <= 5 with and without sin^k(theta_h) cos/sin(k phi_h), "
      "k <= 2, compared held out by a paired z test, `fitter/include/hshfit/anisotropy.h`): anisotropic data "
      "reject the isotropic families. After it, the stability checks "
      "(is the best score significantly better than f = 0; does the choice pass the physical checks) may replace "
      "the choice by the smallest stable model, and coefficient pruning (backward elimination by |c|/se in blocks "
      "of 10 %, scored by the same CV, `fitter/include/hshfit/coefficient_pruning.h`) drops the functions that do "
      f"not pay for themselves. Machine load during the run: load average {load_start:.2f} at the start, "
      f"{load_end:.2f} at the end (1-minute), {wall_s:.0f} s wall-clock: timings are "
      "comparable only as ratios within this run.\n")
    for m in missing:
        w(f"Skipped (absent): `{m}`.\n")


def write_choices(rep, sets, runs):
    w = rep.w
    w("## What it chooses\n")
    w("`hshfit fit DATA -o model.h5 --auto [--channel 532nm]`. `held-out` is the final fit's error over the "
      "same folds and *all* samples (`fit --validate`), grazing ones included: for the cosine targets on uniform "
      "data it is dominated by the few samples within a few degrees of the horizon, where the truth grows as "
      "1 / cos theta and a brdf-coscos-soft model's f stays bounded (the score, over theta <= 85 degrees, is the "
      "comparable number). `auto s` is selection plus the final fit (with its checks), `single fit` one fit of "
      "the chosen model with its checks.\n")
    w("| data | folds | anisotropy | chosen | target | lambda | CV rel_rms (+- se) | kept / of | CV after pruning | supported | held-out rel_rms | held-out nrmse | auto s | single fit s |")
    w("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for s in sets:
        w(selection_row(s.desc, *runs[s.name]))
    w("")


def write_details(rep, s, j):
    """One data set's section: folds, anisotropy, stability, pruning, the leading candidates."""
    w = rep.w
    a = j["auto"]
    w(f"### {s.desc}\n")
    w(f"`{s.how}`; {a['folds']['reason']}.")
    if "warning" in a:
        w(f"\n**{a['warning']}.**")
    w(f"\nAnisotropy: {a['anisotropy'].get('reason', '')}.")
    for rj in a.get("rejected", []):
        w(f"Rejected {rj['basis']}: {rj['reason']}.")
    st = a.get("stability", {})
    if st:
        w(f"\nStability: f = 0 scores {pct(st['zero_score'])}; the choice {'passes' if st['physics_pass'] else 'fails'} "
          f"the physical checks (min f {st['min_value']:.3g} sr^-1, albedo max {st['albedo_max']:.3g}).")
        if st.get("verdict"):
            w(f"**{st['verdict']}.**")
    pr = a["pruning"]
    if pr["ran"]:
        w(f"\nPruning kept {pr['n_after']} of {pr['n_before']} functions: CV rel_rms {pct(pr['cv_rel_rms_before'])} +- "
          f"{pct(pr['cv_rel_rms_se_before'])} -> {pct(pr['cv_rel_rms_after'])} +- {pct(pr['cv_rel_rms_se_after'])} "
          f"(path, coefficients: score: {pruning_path_text(pr['path'])}).")
    w("\n| rank | family | order | target | coefficients | CV rel_rms | se |")
    w("|---|---|---|---|---|---|---|")
    for k, c in enumerate(a["candidates"][:SHOWN_CANDIDATES]):
        mark = " (chosen)" if is_chosen(c, a["chosen"]) else ""
        w(f"| {k + 1} | {c['basis']}{mark} | {c['order']} | {c['target']} | {c['n_coefficients']} | {pct(c['cv_rel_rms'])} | {pct(c['cv_rel_rms_se'])} |")
    w("\nBest candidate of each family: " + "; ".join(
        f"{f} order {c['order']} {c['target']} ({c['n_coefficients']} coefficients) {pct(c['cv_rel_rms'])}"
        for f, c in best_by_family(a["candidates"]).items()) + ".\n")
    if a.get("screened"):
        w("Screened (`AutoOptions::screen_ratio`: a variant whose best score on its orders of <= 100 functions is "
          "over 3x the best such score is not scored beyond them, so its best candidate above is a small one): "
          + "; ".join(a["screened"]) + ".\n")


def write_verdicts(rep, ptfe_1se):
    w = rep.w
    w("## How to read the verdicts\n")
    w("- **Anisotropy**: the held-out gain is 1 - E_H / E_I, the held-out error energy of halfdiff-hsh with the "
      "phi_h harmonics relative to without (10 random folds), p the one-sided paired z test over samples; the "
      "verdict needs p < 0.01 and a gain >= 5 %. The in-sample F test is reported in the JSON but not used: the "
      "misfit of a sharp lobe sits on the few samples near it, where extra functions follow it in-sample "
      "(anisotropy.h gives the measured case). Gonioreflectometer data with every incidence at one azimuth "
      "cannot show anisotropy at all (no two samples differ by a rotation about the normal): undetermined, "
      "treated as isotropic.")
    w("- **supported**: the best CV score plus its standard error is below the score of f = 0 (100 % unless "
      "values are below the 1 % floor of the score). When it is not, no model predicts held-out incidences "
      "better than predicting nothing, and the smallest candidate that passes the physical checks is chosen "
      "(for the retro-reflective tape a constant: bounded and positive, but it cannot describe the peak; "
      "the data cannot support more).")
    w("- **physical checks** of the one-SE choice (no negative lobes beyond 1 % of the largest measured value, "
      "albedo <= 1.05 max(1, the albedo of the data's least-squares constant of f cos theta_i cos theta_o), no more than 10x the largest "
      "measured value far from every sample): a failing choice is replaced by the smallest passing candidate "
      "within one standard error; cosine-target models on uniform data usually fail (negative within a few "
      "degrees of the horizon) and then stand, with the verdict saying so.")
    w("- **Pruning** removes blocks of 10 % of the functions with the smallest |c| / se while the CV score does "
      "not rise (the kept set's score is never above the unpruned one's)" +
      (f"; a one-standard-error tolerance (`--prune-tolerance-se 1`) prunes PTFE to {ptfe_1se['auto']['pruning']['n_after']} "
       f"of {ptfe_1se['auto']['pruning']['n_before']} functions at LOIO rel_rms {pct(ptfe_1se['validation']['rel_rms'])} "
       "(the target is 1.25 %)" if ptfe_1se else "") + ".\n")


def write_score_domains(rep, domains):
    w = rep.w
    w("## Sensitivity to the score domain\n")
    w("`--score-max-theta-deg T`: which samples the CV score counts (training always uses all).\n")
    w("| data | T | chosen | coefficients | target | CV rel_rms | held-out rel_rms (all samples) |")
    w("|---|---|---|---|---|---|---|")
    for s, t, j in domains:
        c = j["auto"]["chosen"]
        w(f"| {s.desc} | {t} | {c['basis']} {c['order']} | {c['n_coefficients']} | {c['target']} | {pct(c['cv_rel_rms'])} | {pct(j['validation']['rel_rms'])} |")
    w("\nAt 90 degrees the uniform Cook-Torrance scores are set by the few samples nearest grazing, where the BRDF "
      "is unbounded and the cosine targets' fitted quantity vanishes; at 80 degrees PTFE's "
      "samples at 80-82 degrees are not scored and a model that extrapolates badly there can win. "
      "85 degrees is the default.\n")


def main(argv=None):
    args = parse_args(argv)
    try:
        h = Hshfit(build_path(args.build, "fitter", "hshfit"))
        h.check_executable()
        with tempfile.TemporaryDirectory(prefix="hshfit-auto-") as tmp:
            sets, missing = make_data_sets(h, tmp)
            load_start, t_start = os.getloadavg()[0], time.time()
            runs = run_selections(h, tmp, sets)
            ptfe_1se = run_ptfe_pruning_tolerance(h, tmp, sets)
            domains = run_score_domains(h, tmp, sets)
            load_end, wall_s = os.getloadavg()[0], time.time() - t_start
    except ToolError as e:
        sys.exit(f"model_selection_study.py: {e}")
    rep = Report()
    write_method(rep, missing, load_start, load_end, wall_s)
    write_choices(rep, sets, runs)
    for s in sets:
        write_details(rep, s, runs[s.name][0])
    write_verdicts(rep, ptfe_1se)
    write_score_domains(rep, domains)
    rep.w("")
    rep.write(os.path.join(ROOT, args.out))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""Self-test of hshfit-mpi (issue 8, item 5), a few seconds.

Synthesises small measurement files with hshfit, then
  1. fits each with `hshfit fit` (one process) and with
     `mpirun -np 2 --oversubscribe hshfit-mpi fit` (same options), for the
     llt and tsqr solvers, and requires the coefficients, covariance and
     training statistics to agree to 1e-12 relative;
  2. runs `hshfit-mpi batch` on 3 files, one malformed (truncated): the bad
     one is named on stderr with exit status 1, the other two are fitted (and
     equal single-process fits), and no output exists for the bad one;
  3. runs `hshfit-mpi texels` on a 12-texel set on 1 and 2 ranks (equal
     bitwise; texel 7 equals `hshfit fit` of its samples), and checks that a
     texel too small to fit, a NaN row, a plain file and an output over the
     input are refused with one message and no output; files joined by
     tools/join_texels.py fit as the files do.
Usage: hshfit_mpi_check.py HSHFIT HSHFIT_MPI MPIRUN WORKDIR
"""
import json
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

# The distributed fit differs from the single-process one only in the order
# of floating-point additions (per-rank partial sums, then their sum);
# coefficients inherit that as a few ulps times cond(G) ~ 1e2 here. The issue
# asks for 1e-12 relative.
REL = 1e-12

HSHFIT, HSHFIT_MPI, MPIRUN, WORK = (os.path.abspath(a) for a in sys.argv[1:5])
MPI = [MPIRUN, "--oversubscribe", "-np", "2"]
failures = []


def run(cmd, expect=0):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != expect:
        sys.exit(f"FAIL: {' '.join(cmd)} exited {p.returncode} (expected {expect})\n"
                 f"stdout: {p.stdout}\nstderr: {p.stderr}")
    return p


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def rel(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.linalg.norm(a - b) / max(np.linalg.norm(a), np.linalg.norm(b), 1e-300))


def gram_tol(condition):
    """Tolerance of what is computed from the Gram's eigen-decomposition
    (condition, covariance, the complement's energy): the smallest
    eigenvalues of G = A^T A, formed from partial sums (or from R factors of
    differently ordered rows), are accurate to ~eps lambda_max, i.e. relative
    eps cond(A)^2; 1e-12 when that is smaller. Coefficients and training
    statistics are held to REL whatever the condition."""
    return max(REL, 10 * 2.2e-16 * condition ** 2)


def compare_models(single, multi, label):
    with h5py.File(single, "r") as a, h5py.File(multi, "r") as b:
        tol = gram_tol(a.attrs["condition"])
        check(rel(a["/model/coefficients"][()], b["/model/coefficients"][()]) <= REL,
              f"{label}: coefficients equal to {REL:g} "
              f"({rel(a['/model/coefficients'][()], b['/model/coefficients'][()]):.2e})")
        if "/model/covariance" in a:
            check(rel(a["/model/covariance"][()], b["/model/covariance"][()]) <= tol, f"{label}: covariance to {tol:.1e}")
        check(np.array_equal(a["/model/index"][()], b["/model/index"][()]), f"{label}: same index")
        for key in ("train_rms", "train_nrmse", "train_rel_rms", "dof", "residual_energy_fraction", "n_samples",
                    "lambda"):
            if key in a.attrs:
                check(rel(a.attrs[key], b.attrs[key]) <= REL, f"{label}: attribute {key}")
        check(rel(a.attrs["condition"], b.attrs["condition"]) <= tol, f"{label}: attribute condition to {tol:.1e}")


def compare_json(js, jm, label):
    for c, ch in js["channels"].items():
        for k, v in ch["train"].items():
            check(rel(v, jm["channels"][c]["train"][k]) <= REL, f"{label}: {c} train.{k}")
        check(rel(ch["sigma2"], jm["channels"][c]["sigma2"]) <= REL, f"{label}: {c} sigma2")
    for k in ("dof", "lambda", "residual_energy_fraction"):
        check(rel(js[k], jm[k]) <= REL, f"{label}: {k}")
    tol = gram_tol(js["condition"])
    check(rel(js["condition"], jm["condition"]) <= tol, f"{label}: condition to {tol:.1e}")
    if "nonreciprocal_energy_fraction" in js:
        # a difference of two residual energies from the joint Gram's
        # eigen-decomposition: absolute, in units of ||y||^2
        check(abs(js["nonreciprocal_energy_fraction"] - jm["nonreciprocal_energy_fraction"]) <= tol,
              f"{label}: nonreciprocal_energy_fraction to {tol:.1e}")
    if "checks" in js:
        for k in ("min_value", "albedo_max", "far_fraction", "far_max_ratio"):
            check(rel(js["checks"][k], jm["checks"][k]) <= REL, f"{label}: checks.{k}")
    check(js["n_samples"] == jm["n_samples"], f"{label}: n_samples")


shutil.rmtree(WORK, ignore_errors=True)
os.makedirs(WORK)
os.chdir(WORK)
run([HSHFIT, "synth", "--model", "cook-torrance", "--samples", "6000", "--noise", "0.02", "--with-sigma",
     "--seed", "3", "-o", "ct.h5"])
run([HSHFIT, "synth", "--model", "oren-nayar", "--samples", "3000", "--seed", "4", "-o", "on.h5"])

# 1. one fit across 2 ranks == one process.
cases = [
    ("llt isotropic-hsh 6, sigma weights, checks + complement", "ct.h5",
     ["--basis", "isotropic-hsh", "--order", "6", "--solver", "llt"]),
    ("tsqr isotropic-hsh 6, lambda", "ct.h5",
     ["--basis", "isotropic-hsh", "--order", "6", "--solver", "tsqr", "--lambda", "1e-7"]),
    # 1/(sigma cos cos) weights: condition ~2e5, where tsqr is the solver to use
    ("tsqr isotropic-hsh 6, lambda, brdf-coscos", "ct.h5",
     ["--basis", "isotropic-hsh", "--order", "6", "--solver", "tsqr", "--lambda", "1e-7", "--target", "brdf-coscos"]),
    ("llt helmholtz-hsh 2, gcv", "on.h5",
     ["--basis", "helmholtz-hsh", "--order", "2", "--solver", "llt", "--lambda-rule", "gcv"]),
    ("tsqr helmholtz-hsh 2", "on.h5", ["--basis", "helmholtz-hsh", "--order", "2", "--solver", "tsqr"]),
]
for k, (label, data, opts) in enumerate(cases):
    js = json.loads(run([HSHFIT, "fit", data, "-o", f"single{k}.h5", "--json", "--quiet"] + opts).stdout)
    jm = json.loads(run(MPI + [HSHFIT_MPI, "fit", data, "-o", f"mpi{k}.h5", "--json", "--quiet"] + opts).stdout)
    check(jm["ranks"] == 2 and jm["threads_per_rank"] == 1, f"{label}: 2 ranks x 1 thread")
    compare_json(js, jm, label)
    compare_models(f"single{k}.h5", f"mpi{k}.h5", label)

# A bad row in rank 1's share is reported once, with its row in the file.
with h5py.File("on.h5", "r") as f, h5py.File("badrow.h5", "w") as g:
    for k, v in f.attrs.items():
        g.attrs[k] = v
    f.copy("samples", g)
    g["/samples/value"][2500, 0] = np.nan
p = run(MPI + [HSHFIT_MPI, "fit", "badrow.h5", "-o", "badrow.model.h5", "--order", "2"], expect=1)
check("row 2500" in p.stderr and p.stderr.count("error") == 1, f"bad row reported once with its row: {p.stderr.strip()}")
check(not os.path.exists("badrow.model.h5"), "no model file for a failed fit")
p = run(MPI + [HSHFIT_MPI, "fit", "on.h5", "-o", "x.h5", "--solver", "qr"], expect=1)
check("llt, ldlt or tsqr" in p.stderr, "a solver that holds the design is refused")

# 2. batch: 3 files, the middle one truncated.
run([HSHFIT, "synth", "--model", "oren-nayar", "--samples", "2000", "--seed", "5", "-o", "a.h5"])
run([HSHFIT, "synth", "--model", "cook-torrance", "--samples", "2000", "--seed", "6", "-o", "c.h5"])
with open("a.h5", "rb") as f, open("b.h5", "wb") as g:
    g.write(f.read()[:1500])
opts = ["--basis", "isotropic-hsh", "--order", "4"]
p = run(MPI + [HSHFIT_MPI, "batch", "a.h5", "b.h5", "c.h5", "--out-dir", "out"] + opts, expect=1)
lines = p.stdout.strip().splitlines()
check(len(lines) == 3 and lines[0].startswith("a.h5: ") and lines[1].startswith("b.h5: FAILED")
      and lines[2].startswith("c.h5: "), "batch: one summary line per file, in order")
check("1 of 3 files failed: b.h5" in p.stderr, f"batch: the failed file is named: {p.stderr.strip()}")
check(sorted(os.listdir("out")) == ["a.model.h5", "c.model.h5"], f"batch: outputs {sorted(os.listdir('out'))}")
for name in ("a", "c"):
    run([HSHFIT, "fit", f"{name}.h5", "-o", f"{name}.single.h5", "--quiet"] + opts)
    compare_models(f"{name}.single.h5", f"out/{name}.model.h5", f"batch {name}.h5")
p = run(MPI + [HSHFIT_MPI, "batch", "a.h5", "c.h5", "--out-dir", "out2", "--json"] + opts)
j = json.loads(p.stdout)
check(j["n_failed"] == 0 and j["n_files"] == 2 and [f["rank"] for f in j["files"]] == [0, 1],
      "batch: all good -> exit 0, files round-robin over ranks")

# 3. texels: a spatially varying set (12 texels, CT roughness 0.3 -> 0.5).
run([HSHFIT, "synth", "--texels", "12", "--width", "4", "--samples", "500", "--vary", "m=0.5", "--noise", "0.01",
     "--with-sigma", "--seed", "8", "-o", "set.h5"])
opts = ["--basis", "isotropic-hsh", "--order", "5", "--solver", "llt", "--quiet"]
js = json.loads(run([HSHFIT_MPI, "texels", "set.h5", "-o", "tex1.h5", "--json"] + opts).stdout)
jm = json.loads(run(MPI + [HSHFIT_MPI, "texels", "set.h5", "-o", "tex2.h5", "--json"] + opts).stdout)
check(js["ranks"] == 1 and jm["ranks"] == 2 and jm["n_texels"] == 12 and jm["n_failed"] == 0,
      "texels: 12 texels fitted on 1 and on 2 ranks")
with h5py.File("tex1.h5", "r") as a, h5py.File("tex2.h5", "r") as b, h5py.File("set.h5", "r") as d:
    # each texel is fitted by the same code on the same rows whatever the rank
    check(np.array_equal(a["/texels/coefficients"][()], b["/texels/coefficients"][()]),
          "texels: 2 ranks give bit-identical coefficients to 1 rank")
    check(list(b["/texels/n_samples"][()]) == [500] * 12 and b["/texels"].attrs["width"] == 4,
          "texels: n_samples and width kept")
    # texel 7 alone, fitted by `hshfit fit`, is texel 7 of the set
    off = d["/texels/offsets"][()]
    with h5py.File("texel7.h5", "w") as g:
        for k, v in d.attrs.items():
            g.attrs[k] = v
        for name in ("theta_i", "phi_i", "theta_o", "phi_o", "value", "sigma"):
            g[f"/samples/{name}"] = d[f"/samples/{name}"][off[7]:off[8]]
        g["/samples/value"].attrs["channels"] = d["/samples/value"].attrs["channels"]
    k = b["/model/index"].shape[0]
    seven = b["/texels/coefficients"][7].reshape(k, -1)
    check(np.all(np.isfinite(b["/texels/train_rel_rms"][()])), "texels: finite training errors")
    # the per-texel physical checks are stored and summarised
    mins, albedo = b["/texels/min_value"][()], b["/texels/albedo_max"][()]
    check(np.all(np.isfinite(mins)) and np.all(np.isfinite(albedo)), "texels: physical checks stored per texel")
    check(jm["checks"]["n_checked"] == 12 and jm["checks"]["n_negative"] == int((mins < 0).sum())
          and jm["checks"]["n_albedo_above_1"] == int((albedo > 1).sum())
          and jm["checks"]["min_value"] == mins.min(),
          f"texels: summary counts match the file ({jm['checks']})")
# Order 9 from 500 samples: some texels' models go negative; stderr says how many, and which is lowest.
p = run([HSHFIT_MPI, "texels", "set.h5", "-o", "order9.h5", "--order", "9", "--json"])
with h5py.File("order9.h5", "r") as f:
    mins = f["/texels/min_value"][()]
neg = int((mins < 0).sum())
check(neg > 0 and f"{neg} of 12 texels' models go negative" in p.stderr
      and f"texel {int(np.argmin(mins))})" in p.stderr and json.loads(p.stdout)["checks"]["n_negative"] == neg,
      f"texels: negative models counted and the lowest named ({neg} of 12)")
run([HSHFIT, "fit", "texel7.h5", "-o", "texel7.model.h5"] + opts)
with h5py.File("texel7.model.h5", "r") as f:
    check(rel(f["/model/coefficients"][()], seven) <= REL,
          f"texels: texel 7 equals `hshfit fit` of its samples ({rel(f['/model/coefficients'][()], seven):.1e})")
# `hshfit eval --texel 7`: texel 7's model at texel 7's samples reproduces its stored training errors.
je = json.loads(run([HSHFIT, "eval", "tex2.h5", "set.h5", "--texel", "7", "--json"]).stdout)
with h5py.File("tex2.h5", "r") as f:
    for key in ("rms", "rel_rms"):
        check(je["n_samples"] == 500 and rel(je[key], f[f"/texels/train_{key}"][7, 0]) <= REL,
              f"eval --texel 7: {key} equals the stored train_{key}")
p = run([HSHFIT, "eval", "tex2.h5", "set.h5"], expect=1)
check("choose one with --texel" in p.stderr, "eval of a texel-models file without --texel is refused")
# A texel with 2 samples (texel 3: offsets shifted) fails the command unless --allow-failed.
shutil.copy("set.h5", "holed.h5")
with h5py.File("holed.h5", "r+") as f:
    o = f["/texels/offsets"][()]
    o[3] = o[4] - 2
    f["/texels/offsets"][...] = o
p = run(MPI + [HSHFIT_MPI, "texels", "holed.h5", "-o", "holed.models.h5"] + opts, expect=1)
check("1 of 12 texels" in p.stderr and "texel 3 (rows" in p.stderr and p.stderr.count("hshfit-mpi: error") == 1,
      f"texels: the failed texel is named once: {p.stderr.strip()[:200]}")
check(not os.path.exists("holed.models.h5"), "texels: nothing written when a texel fails")
p = run(MPI + [HSHFIT_MPI, "texels", "holed.h5", "-o", "holed.models.h5", "--allow-failed"] + opts)
with h5py.File("holed.models.h5", "r") as f:
    ok = f["/texels/ok"][()]
    check(list(ok) == [1, 1, 1, 0] + [1] * 8 and np.all(np.isnan(f["/texels/coefficients"][3])),
          "texels --allow-failed: texel 3 marked failed (NaN), the others written")
check("warning: 1 texels not fitted" in p.stderr, "texels --allow-failed: stderr warns")
# A NaN value in rank 1's rows fails the whole command, naming file and row.
shutil.copy("set.h5", "nan.h5")
with h5py.File("nan.h5", "r+") as f:
    f["/samples/value"][5001, 0] = np.nan
p = run(MPI + [HSHFIT_MPI, "texels", "nan.h5", "-o", "nan.models.h5"] + opts, expect=1)
check("nan.h5" in p.stderr and "row 5001" in p.stderr and p.stderr.count("error") == 1,
      f"texels: a bad row is reported once with file and row: {p.stderr.strip()[:200]}")
check(not os.path.exists("nan.models.h5"), "texels: no output after a bad row")
# Per-texel files joined by tools/join_texels.py: texel t is file t's fit.
JOIN = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                    "tools", "join_texels.py")
run(["/usr/bin/python3", JOIN, "a.h5", "c.h5", "-o", "joined.h5", "--width", "2"])
run(MPI + [HSHFIT_MPI, "texels", "joined.h5", "-o", "joined.models.h5"] + opts)
for t, name in enumerate(("a", "c")):
    run([HSHFIT, "fit", f"{name}.h5", "-o", f"{name}.texel.h5"] + opts)
    with h5py.File(f"{name}.texel.h5", "r") as f, h5py.File("joined.models.h5", "r") as g:
        mine = g["/texels/coefficients"][t].reshape(g["/model/index"].shape[0], -1)
        check(rel(f["/model/coefficients"][()], mine) <= REL, f"join_texels: texel {t} equals `hshfit fit {name}.h5`")
p = run(["/usr/bin/python3", JOIN, "a.h5", "ct.h5", "-o", "mixed.h5"], expect=1)
check("sigma differ" in p.stderr and not os.path.exists("mixed.h5"),
      "join_texels: files without a common sigma layout are refused, nothing written")
p = run([HSHFIT_MPI, "texels", "ct.h5", "-o", "x.h5"], expect=1)
check("ct.h5" in p.stderr and "not a spatially varying set" in p.stderr, "texels: a plain file is refused")
p = run([HSHFIT_MPI, "texels", "set.h5", "-o", "set.h5"], expect=1)
check("refusing to overwrite" in p.stderr, "texels: the input is never overwritten")

if failures:
    sys.exit(f"{len(failures)} check(s) failed")
print("all hshfit-mpi checks passed")

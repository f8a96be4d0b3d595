#!/usr/bin/python3
"""Self-test of tools/plot_texels.py and of texel fits against the truth
(ctest tools.plot_texels_quick, a few seconds; everything under WORKDIR).

A 16-texel Cook-Torrance roughness ramp (m 0.2 -> 0.5, 2000 uniform samples
per texel, 1 % noise, sigma weights) is fitted by `hshfit-mpi texels` (one
process) at halfdiff-hsh order 8, then mapped by plot_texels.py:
  1. the specular f of the maps equals `hshfit eval --texel t` at the same
     pair (1e-10: the same model values through another path);
  2. the maps agree with the analytic truth (tools/plot_analytic_brdf.py):
     albedo at normal incidence within 2 % for every texel, specular f within
     3 % in the median;
  3. a valid PNG; bad input (a plain model file, an unknown channel): exit
     status 1, one line on stderr, nothing written.
Usage: plot_texels_check.py HSHFIT HSHFIT_MPI WORKDIR
"""
import json
import math
import os
import shutil
import subprocess
import sys

import numpy as np

TOOLS = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "tools")
sys.path.insert(0, TOOLS)
import plot_analytic_brdf as analytic  # noqa: E402

HSHFIT, HSHFIT_MPI, WORK = (os.path.abspath(a) for a in sys.argv[1:4])
PLOT = [sys.executable, os.path.join(TOOLS, "plot_texels.py")]
failures = []


def run(cmd, expect=0):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != expect:
        sys.exit(f"FAIL: {' '.join(cmd)} exited {p.returncode} (expected {expect})\n{p.stdout}\n{p.stderr}")
    return p


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


shutil.rmtree(WORK, ignore_errors=True)
os.makedirs(WORK)
os.chdir(WORK)
T, M0, M1 = 16, 0.2, 0.5
run([HSHFIT, "synth", "--texels", str(T), "--width", "4", "--samples", "2000", "--m", str(M0), "--vary", f"m={M1}",
     "--noise", "0.01", "--with-sigma", "--seed", "2", "-o", "ramp.h5"])
run([HSHFIT_MPI, "texels", "ramp.h5", "-o", "ramp.models.h5", "--basis", "halfdiff-hsh", "--order", "8", "--quiet"])
run(PLOT + ["ramp.models.h5", "-o", "maps", "--hshfit", HSHFIT])
j = json.load(open("maps/texels.json"))
check(j["n_texels"] == T and j["n_failed"] == 0 and j["width"] == 4, "16 texels mapped, width 4")

# 1. the maps' specular f = hshfit eval --texel at the same pair
a = math.radians(j["peak_deg"])
with open("pair.csv", "w") as f:
    f.write(f"theta_i,phi_i,theta_o,phi_o,value\n{a},0,{a},{math.pi},1\n")
for t in (0, 7, 15):
    e = json.loads(run([HSHFIT, "eval", "ramp.models.h5", "pair.csv", "--texel", str(t), "-o", f"p{t}.csv",
                        "--json"]).stdout)
    pred = np.loadtxt(f"p{t}.csv", delimiter=",", skiprows=1, ndmin=2)[0, 4]
    check(abs(pred - j["specular_f"][t]) <= 1e-10 * abs(pred), f"texel {t}: map value = hshfit eval ({pred:.6g})")

# 2. against the analytic truth: texel t has m = M0 + (M1 - M0) t / (T - 1) (synth --vary)
mu, w = np.polynomial.legendre.leggauss(64)
mu, w = 0.5 * (mu + 1), 0.5 * w
spec_err, albedo_err = [], []
for t in range(T):
    p = analytic.parameters("cook-torrance", {"m": M0 + (M1 - M0) * t / (T - 1)})
    truth = analytic.evaluate("cook-torrance", p, np.array([a]), np.zeros(1), np.array([a]), np.array([math.pi]))[0]
    spec_err.append(abs(j["specular_f"][t] - truth) / truth)
    # isotropic: at normal incidence f does not depend on phi_o
    f0 = analytic.evaluate("cook-torrance", p, np.zeros(64), np.zeros(64), np.arccos(mu), np.zeros(64))
    albedo = 2 * math.pi * np.sum(w * mu * f0)
    albedo_err.append(abs(j["albedo_normal"][t] - albedo) / albedo)
# An integral over the hemisphere averages the 1 % sample noise: measured
# max 0.63 % here (0.7 % with seed 1); 2 % is ~3x that. A single point does
# not: its error is the model's pointwise error, measured median 0.71 %, max
# 4.3 % here (seed 1: 1.2 %, 10 %); the median is held to 3 %.
check(max(albedo_err) <= 0.02, f"albedo at normal incidence within 2 % of the truth (max {max(albedo_err):.2%})")
check(float(np.median(spec_err)) <= 0.03,
      f"specular f within 3 % of the truth in the median (median {np.median(spec_err):.2%}, max {max(spec_err):.2%})")

# 3. the picture, and bad input
with open("maps/texels.png", "rb") as f:
    check(f.read(8) == b"\x89PNG\r\n\x1a\n", "texels.png is a PNG")
run([HSHFIT, "fit", "ramp.h5", "-o", "plain.model.h5", "--order", "2", "--quiet"])
for args, says in ((["plain.model.h5"], "expected 'hsh-texel-models'"),
                   (["ramp.models.h5", "--channel", "nope"], "no channel 'nope'")):
    p = run(PLOT + args + ["-o", "bad", "--hshfit", HSHFIT], expect=1)
    check(says in p.stderr and len(p.stderr.strip().splitlines()) == 1 and not os.path.exists("bad"),
          f"bad input {args}: one line, nothing written")

if failures:
    sys.exit(f"{len(failures)} check(s) failed")
print("all plot_texels checks passed")

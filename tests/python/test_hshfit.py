"""The Python module hshfit (python/hshfit_module.cpp) against the hshfit CLI.

Run by ctest (python.hshfit) with PYTHONPATH set to the module's build
directory and HSHFIT_BINARY to the CLI. Predictions of models fitted from
arrays equal the CLI's to 1e-12 (CONVENTIONS 8): both run the same library
code on the same float64 inputs, so they agree to rounding (the fit is
deterministic for a given thread count: in practice bit for bit).
"""
import csv
import json
import os
import subprocess

import numpy as np
import pytest

import hshfit

HSHFIT = os.environ.get("HSHFIT_BINARY", "hshfit")
# Same code, same inputs: agreement to rounding; 1e-12 is the contract.
TOL = 1e-12


def run_cli(*args):
    r = subprocess.run([HSHFIT, *map(str, args)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r.stdout


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    d = tmp_path_factory.mktemp("hshfit_py")
    path = d / "ct.h5"
    run_cli("synth", "-o", path, "--samples", "2000", "--noise", "0.01", "--seed", "9")
    return d, path


def read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def test_fit_from_arrays_predicts_as_the_cli(data):
    d, path = data
    m = hshfit.load_measurements(str(path))
    assert m["values"].shape == (2000,)
    model = hshfit.fit(m["theta_i"], m["phi_i"], m["theta_o"], m["phi_o"], m["values"],
                       basis="halfdiff-hsh", order=4, solver="llt")
    cli_json = json.loads(run_cli("fit", path, "-o", d / "cli.h5", "--basis", "halfdiff-hsh",
                                  "--order", "4", "--solver", "llt", "--json"))
    run_cli("eval", d / "cli.h5", path, "-o", d / "pred.csv")
    pred = read_csv(d / "pred.csv")
    f = model.predict(pred["theta_i"], pred["phi_i"], pred["theta_o"], pred["phi_o"])
    scale = np.abs(pred["value_pred"]).max()
    assert np.abs(f - pred["value_pred"]).max() <= TOL * scale
    cli_model = hshfit.load_model(str(d / "cli.h5"))
    assert np.abs(cli_model.coefficients - model.coefficients).max() <= TOL * np.abs(model.coefficients).max()
    # The report is the CLI's fit --json object.
    rep = model.report
    for key in ("basis", "order", "n_coefficients", "lambda", "solver", "train", "time_s"):
        assert key in rep, key
    assert rep["basis"] == cli_json["basis"] == "halfdiff-hsh"
    assert rep["n_coefficients"] == cli_json["n_coefficients"] == model.coefficients.shape[0]
    assert rep["train"]["rms"] == pytest.approx(cli_json["train"]["rms"], rel=TOL)


def test_save_load_and_standard_errors(data):
    d, path = data
    m = hshfit.load_measurements(str(path))
    model = hshfit.fit(m["theta_i"], m["phi_i"], m["theta_o"], m["phi_o"], m["values"], order=3)
    model.save(str(d / "py.h5"))
    back = hshfit.load_model(str(d / "py.h5"))
    assert np.array_equal(back.coefficients, model.coefficients)
    assert back.basis == "isotropic-hsh" and back.order == 3
    assert back.covariance.shape == (model.coefficients.shape[0],) * 2
    f, se = back.predict(m["theta_i"][:50], m["phi_i"][:50], m["theta_o"][:50], m["phi_o"][:50], return_se=True)
    assert f.shape == se.shape == (50,)
    assert np.all(se > 0)
    # eval's <ch>_se at the same samples.
    run_cli("eval", d / "py.h5", path, "-o", d / "py_pred.csv")
    pred = read_csv(d / "py_pred.csv")
    assert np.abs(se - pred["value_se"][:50]).max() <= TOL * np.abs(pred["value_se"]).max()


def test_predict_with_level_returns_the_cli_intervals(data):
    d, path = data
    m = hshfit.load_measurements(str(path))
    model = hshfit.fit(m["theta_i"], m["phi_i"], m["theta_o"], m["phi_o"], m["values"], order=3)
    model.save(str(d / "iv.h5"))
    run_cli("eval", d / "iv.h5", path, "-o", d / "iv.csv", "--level", "0.9")
    pred = read_csv(d / "iv.csv")
    args = (pred["theta_i"], pred["phi_i"], pred["theta_o"], pred["phi_o"])
    f, lo, hi = model.predict(*args, level=0.9)
    scale = np.abs(pred["value_hi"]).max()
    assert np.abs(lo - pred["value_lo"]).max() <= TOL * scale
    assert np.abs(hi - pred["value_hi"]).max() <= TOL * scale
    assert np.all(lo < f) and np.all(f < hi)
    f2, se, lo2, hi2 = model.predict(*args, return_se=True, level=0.9)
    assert np.array_equal(lo, lo2) and np.array_equal(hi, hi2)
    assert np.abs(se - pred["value_se"]).max() <= TOL * np.abs(pred["value_se"]).max()
    # A loaded model gives the same intervals; bad levels are refused.
    back = hshfit.load_model(str(d / "iv.h5"))
    assert np.array_equal(back.predict(*args, level=0.9)[1], lo)
    for bad in (0.0, 1.0, -1.0, 2.0, float("nan")):
        with pytest.raises(ValueError):
            model.predict(*args, level=bad)


def test_several_channels_float32_and_sigma():
    rng = np.random.default_rng(3)
    s = 600
    ti, to = np.arccos(rng.random(s)), np.arccos(rng.random(s))
    pi, po = 2 * np.pi * rng.random(s), 2 * np.pi * rng.random(s)
    b, names = hshfit.basis(ti, pi, to, po, basis="isotropic-hsh", order=2)
    assert b.shape == (s, 10) and names[0] == "0:0:0:0"
    coef = rng.normal(size=(10, 3))
    values = b @ coef
    model = hshfit.fit(ti.astype(np.float32), pi, to, po, values, order=2, solver="llt", no_checks=True,
                       sigma=np.full(s, 0.1), channels=["R", "G", "B"])
    assert model.channels == ["R", "G", "B"]
    assert model.coefficients.shape == (10, 3)
    f = model.predict(ti, pi, to, po)
    assert f.shape == (s, 3)
    # Known answer: exact data from chosen coefficients, fitted at float32
    # angles: residuals reflect the float32 rounding of theta_i only (~1e-7).
    assert np.abs(f - values).max() < 1e-5


def test_reciprocity_keys():
    rng = np.random.default_rng(4)
    s = 800
    ti, to = np.arccos(rng.random(s)), np.arccos(rng.random(s))
    pi, po = 2 * np.pi * rng.random(s), 2 * np.pi * rng.random(s)
    f = 1 / np.pi + 0.2 * np.cos(ti) * np.cos(to)
    r = hshfit.reciprocity(ti, pi, to, po, f, order=3)
    for key in ("violation_l2", "f_statistic", "p_value", "n_pairs", "pair_rel_diff_median", "pair_rel_diff_p95"):
        assert key in r
    # A reciprocal function: no violation beyond rounding.
    assert r["violation_l2"] < 1e-10


def test_bad_input_raises():
    x = np.zeros(5)
    with pytest.raises(ValueError, match="phi_i has 4 entries"):
        hshfit.fit(x, np.zeros(4), x, x, x)
    with pytest.raises(hshfit.Error, match="unknown"):
        hshfit.fit(x, x, x, x, x, basis="nope")
    with pytest.raises(hshfit.Error):
        hshfit.load_model("/nonexistent/model.h5")

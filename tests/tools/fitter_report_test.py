"""pytest of tools/fitter_report.py's pure parts (no hshfit run)."""
import os
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "tools"))
import fitter_report as fr  # noqa: E402
from hshtools.report import Report  # noqa: E402


def test_fmt_g():
    assert fr.fmt_g(None) == "n/a"
    assert fr.fmt_g(0.123456) == "0.1235"
    assert fr.fmt_g(1.23456, 3) == "1.23"


def test_first_channel_predictions_reads_the_pred_column():
    csv = ("theta_i,phi_i,theta_o,phi_o,value_pred,value_se,value_lo,value_hi,value_measured\n"
           "0.1,0,0.2,3.1,0.25,0.01,0.2,0.3,0.26\n"
           "0.3,1,0.4,2.0,-1.5e-3,0.01,0,0,0\n")
    assert fr.first_channel_predictions(csv) == [0.25, -1.5e-3]


def test_prediction_diff_is_relative_to_the_largest_reference():
    # Largest |difference| 6 (second entry); largest |ref| 4, a negative value counting by its
    # magnitude. Exact in binary floating point, so the tolerance is pytest's default (1e-6 relative).
    assert fr.prediction_diff([1.0, 2.0, 3.5], [1.0, -4.0, 3.0]) == pytest.approx(6.0 / 4.0)
    assert fr.prediction_diff([0.0, 2.0], [0.0, 2.0]) == 0.0


def test_same_rms_tolerance():
    assert fr.same_rms(1.0, 1.0 + 5e-10)
    assert not fr.same_rms(1.0, 1.0 + 2e-9)


class FakeHshfit:
    """Stands in for the CLI client: records the commands, answers canned JSON."""

    def __init__(self, answers):
        self.answers, self.calls = answers, []

    def run(self, *args):
        self.calls.append(args)
        return ""

    def json(self, *args):
        self.calls.append(args)
        return self.answers[args[0]]


def test_robust_loss_section_rows():
    h = FakeHshfit({"fit": {"time_s": 0.01234}, "eval": {"nrmse": 0.123456, "rel_rms": 0.5}})
    rep = Report()
    fr.write_robust_loss(rep, h, fr.Data("/w"))
    rows = [ln for ln in rep.lines if ln.startswith("| ") and "loss" not in ln]
    assert rows == [f"| {loss} | 0.1235 | 0.5 | 0.0123 |" for loss in ("none", "huber", "cauchy")]
    # The outlier data are made once, and each loss is scored on the fresh data at <= 80 degrees.
    assert h.calls[0][:3] == ("synth", "-o", "/w/outl.h5")
    evals = [c for c in h.calls if c[0] == "eval"]
    assert len(evals) == 3 and all(c[2] == "/w/ct_fresh.h5" and c[-2:] == ("--max-theta-deg", 80.0) for c in evals)

"""pytest of tools/interval_coverage.py's pure parts (no hshfit run)."""
import csv
import os
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "tools"))
import interval_coverage as ic  # noqa: E402

HEADER = "lambda,thetai,phi,thetar,phir,f_r11\n"


def test_incidence_rounds_the_magnitude_to_15_degrees():
    assert ic.incidence_of({"thetai": "-0.001"}) == 0
    assert ic.incidence_of({"thetai": "-15"}) == 15
    assert ic.incidence_of({"thetai": "74.9"}) == 75


def test_split_by_incidence_withholds_one_incidence_per_part(tmp_path):
    src = tmp_path / "p.csv"
    # Two wavelengths share each geometry: counts are geometries (samples), not rows.
    rows = [f"{lam},{ti},0,{tr},0,0.3" for ti in ("-0.001", "-15", "-30") for tr in (10, 20)
            for lam in (0.351, 0.532)]
    src.write_text(HEADER + "\n".join(rows) + "\n")
    incidences, counts = ic.split_by_incidence(str(src), str(tmp_path))
    assert incidences == [0, 15, 30]
    assert counts == {0: 2, 15: 2, 30: 2}
    for k in incidences:
        with open(tmp_path / f"test_{k}.csv") as fh:
            test = list(csv.DictReader(fh))
        with open(tmp_path / f"train_{k}.csv") as fh:
            train = list(csv.DictReader(fh))
        assert len(test) == 4 and len(train) == 8
        assert all(ic.incidence_of(r) == k for r in test)
        assert all(ic.incidence_of(r) != k for r in train)


def test_pooled_coverage_weights_by_sample_counts():
    # 90 of 100 and 100 of 300 inside: 0.9 * 100 + (1/3) * 300 = 190 of 400. Exact in binary
    # up to the division: pytest's default relative tolerance (1e-6).
    assert ic.pooled({0: 0.9, 15: 1 / 3}, {0: 100, 15: 300}) == pytest.approx(190 / 400)

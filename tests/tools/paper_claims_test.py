"""pytest of tools/paper_claims.py: every verdict rule is fed numbers where
its claim holds and numbers where it does not (a verdict must be able to
fail). Study data are small synthetic stand-ins for paper_study's JSON."""
import math
import os
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "tools"))
import paper_claims as pc  # noqa: E402


def fake_study(hsh_res, zer_res, E_hsh=None, E_zer=None, groups=("oren-nayar", "skin-means", "sharp"), NH=4, NZ=6):
    """A paper_study-shaped dict: every BRDF has slice residuals
    hsh_res(N) / zer_res(N) (both parts) and energies E_hsh(N) / E_zer(N)."""
    E_hsh = E_hsh or (lambda n: 1 + n)
    E_zer = E_zer or (lambda n: 1 + n)
    brdfs = []
    for g in groups:
        params = {"sigma": 0.5} if g == "oren-nayar" else {"rho_s": 0.458, "m": 0.125}
        b = {"name": g, "group": g, "params": params}
        for part in ("ng", "g"):
            b[f"e_hsh_{part}"] = [1 - hsh_res(n) for n in range(NH + 1)]
            b[f"e_zer_{part}"] = [1 - zer_res(n) for n in range(NZ + 1)]
        b["E_hsh"] = [E_hsh(n) for n in range(NH + 1)]
        b["E_zer"] = [E_zer(n) for n in range(NZ + 1)]
        brdfs.append(b)
    counts = {"slice_hsh": [(n + 1) ** 2 for n in range(NH + 1)],
              "slice_zer": [(n + 1) * (n + 2) // 2 for n in range(NZ + 1)],
              "iso_hsh": [(n + 1) * (n + 2) * (n + 3) // 6 for n in range(NH + 1)],
              "iso_zer": [(n + 2) * (n + 2) // 4 + 1 for n in range(NZ + 1)]}
    fig3 = {"e_hsh": [1 - hsh_res(n) for n in range(NH + 1)], "e_zer": [1 - zer_res(n) for n in range(NZ + 1)]}
    return {"brdfs": brdfs, "orders": {"hsh": NH, "zernike": NZ}, "counts": counts, "fig3": fig3}


def test_compare_tie_band():
    assert pc.compare(0.100, 0.200) == "hsh"
    assert pc.compare(0.200, 0.100) == "zernike"
    # Within 1 % of the larger: a tie; just outside: decided.
    assert pc.compare(0.1000, 0.1009) == "tie"
    assert pc.compare(0.1000, 0.1020) == "hsh"
    # Below the absolute band (quadrature accuracy): a tie however large the ratio.
    assert pc.compare(1e-7, 5e-6) == "tie"
    # Energies: larger is better.
    assert pc.compare(2.0, 1.0, smaller_better=False, tie_rel=pc.E_TIE_REL, tie_abs=0) == "hsh"


def tally(outcomes):
    t = pc.Tally()
    for g, case, n, o in outcomes:
        t.add(g, case, n, o)
    return t


def test_comparison_verdict_all_none_some():
    assert pc.comparison_verdict(tally([("A", "a", 1, "hsh"), ("B", "b", 2, "hsh")]))[0] == pc.SUPPORTED
    assert pc.comparison_verdict(tally([("A", "a", 1, "zernike"), ("B", "b", 2, "tie")]))[0] == pc.NOT_SUPPORTED
    v, cond = pc.comparison_verdict(tally([("A", "a", 1, "zernike"), ("B", "b1", 2, "hsh"), ("B", "b1", 3, "hsh")]))
    assert v == pc.PARTLY
    assert "B" in cond and "b1 (N 2-3)" in cond and "A" not in cond
    assert pc.comparison_verdict(pc.Tally())[0] == pc.NOT_TESTABLE


def test_comparison_verdict_hsh_not_better():
    # The grazing claim says HSH is NOT better: any HSH win weakens it.
    assert pc.comparison_verdict(tally([("A", "a", 1, "zernike"), ("A", "a", 2, "tie")]), False)[0] == pc.SUPPORTED
    v, cond = pc.comparison_verdict(tally([("A", "a", 1, "zernike"), ("B", "b", 2, "hsh")]), False)
    assert v == pc.PARTLY and "B" in cond
    assert pc.comparison_verdict(tally([("A", "a", 1, "hsh")]), False)[0] == pc.NOT_SUPPORTED


def test_ranges():
    assert pc.ranges([1, 2, 3, 5, 7, 8]) == "1-3, 5, 7-8"
    assert pc.ranges([4]) == "4"


def test_trend_verdict():
    assert pc.trend_verdict([("a", [3, 2, 1]), ("b", [5, 5, 1])], increasing=False)[0] == pc.SUPPORTED
    v, cond = pc.trend_verdict([("a", [3, 2, 1]), ("b", [1, 2, 1])], increasing=False)
    assert v == pc.PARTLY and "a" in cond and "b" not in cond
    assert pc.trend_verdict([("a", [1, 2, 3])], increasing=False)[0] == pc.NOT_SUPPORTED
    assert pc.trend_verdict([("a", [1, 2, 3])], increasing=True)[0] == pc.SUPPORTED


def test_threshold_verdict():
    assert pc.threshold_verdict([("a", 0.995), ("b", 0.999)], 0.99)[0] == pc.SUPPORTED
    assert pc.threshold_verdict([("a", 0.995), ("b", 0.9)], 0.99) == (pc.PARTLY, "holds for a")
    assert pc.threshold_verdict([("a", 0.5)], 0.99)[0] == pc.NOT_SUPPORTED
    assert pc.threshold_verdict([("a", 0.02)], 0.01, above=False)[0] == pc.NOT_SUPPORTED


def hd_rows(hd_ng, hd_g, std):
    rows = [{"family": "halfdiff-hsh", "order": 6, "k": 112, "ng": hd_ng, "g": hd_g}]
    rows += [{"family": f, "order": o, "k": k, "target": t, "ng": ng, "g": g} for f, o, k, t, ng, g in std]
    return {"case": rows}


def test_halfdiff_verdict():
    std = [("zernike-iso", 10, 91, "brdf-coscos", 0.026, 0.156), ("zernike-iso", 4, 14, "brdf", 0.05, 0.2)]
    v, _, num = pc.halfdiff_verdict(hd_rows(0.006, 0.013, std))
    assert v == pc.SUPPORTED and "zernike-iso 10" in num
    # A standard model fitted on the other target beats it at grazing incidence: partly.
    std2 = std + [("isotropic-hsh", 7, 112, "brdf", 0.03, 0.010)]
    v, cond, num = pc.halfdiff_verdict(hd_rows(0.006, 0.013, std2))
    assert v == pc.PARTLY and "non-grazing" in cond and "target brdf" in num
    # Larger standard models do not count against it.
    std3 = std + [("isotropic-hsh", 10, 286, "brdf", 0.001, 0.001)]
    assert pc.halfdiff_verdict(hd_rows(0.006, 0.013, std3))[0] == pc.SUPPORTED
    assert pc.halfdiff_verdict(hd_rows(0.9, 0.9, std))[0] == pc.NOT_SUPPORTED


def test_evaluation_cost_verdict():
    fast = [{"family": "isotropic-hsh", "order": 8, "size": 165, "rows_per_s": 6e6},
            {"family": "zernike-iso", "order": 8, "size": 55, "rows_per_s": 1e6}]
    assert pc.evaluation_cost_verdict(fast)[0] == pc.SUPPORTED
    # Slower per row, but faster per function value (HSH has 3x the functions): partly.
    mixed = [dict(fast[0], rows_per_s=5e5), fast[1]]
    v, cond, _ = pc.evaluation_cost_verdict(mixed)
    assert v == pc.PARTLY and "per function value" in cond and "per row" not in cond
    slow = [dict(fast[0], rows_per_s=1e5), fast[1]]
    assert pc.evaluation_cost_verdict(slow)[0] == pc.NOT_SUPPORTED


def recip_runs(removed_inject, removed_noise, rise=0.0):
    base = {"k": 84, "k_complement": 56, "samples": 20000}
    return [dict(base, noise=0, inject=0, nonrec_fraction=1e-5, fresh_rel_rms=0.10),
            dict(base, noise=0.05, inject=0, nonrec_fraction=1e-5 + removed_noise * 56 / 20000 * 0.05 ** 2,
                 fresh_rel_rms=0.10),
            dict(base, noise=0, inject=0.05, nonrec_fraction=removed_inject * 0.05 ** 2, fresh_rel_rms=0.10 + rise)]


def test_filtering_verdict():
    assert pc.filtering_verdict(recip_runs(0.95, 1.0))[0] == pc.SUPPORTED
    v, cond, _ = pc.filtering_verdict(recip_runs(0.95, 0.1))
    assert v == pc.PARTLY and "injected" in cond
    # The injected part left in the fit (fresh error rises by more than eps): fails.
    assert pc.filtering_verdict(recip_runs(0.95, 0.1, rise=0.06))[0] == pc.NOT_SUPPORTED
    assert pc.filtering_verdict(recip_runs(0.1, 0.1))[0] == pc.NOT_SUPPORTED


def test_build_claims_follow_the_numbers():
    # HSH's residual half of Zernike's at every order: HSH better everywhere.
    better = fake_study(lambda n: 0.1 * 0.5 ** n, lambda n: 0.2 * 0.5 ** (n / 2), E_hsh=lambda n: 2 + n,
                        E_zer=lambda n: 1 + 0.1 * n)
    c = {x.key: x for x in pc.build_claims(better, {})}
    assert c["compact"].verdict == pc.SUPPORTED
    assert c["grazing-hsh"].verdict == pc.NOT_SUPPORTED  # the paper says HSH is not better there
    assert c["fig2b"].verdict == pc.SUPPORTED
    assert c["fig3"].verdict == pc.SUPPORTED and c["fig4"].verdict == pc.SUPPORTED
    # The opposite numbers: Zernike better everywhere.
    worse = fake_study(lambda n: 0.2 * 0.9 ** n, lambda n: 0.1 * 0.5 ** n, E_zer=lambda n: 2 + 2 * n)
    c = {x.key: x for x in pc.build_claims(worse, {})}
    assert c["compact"].verdict == pc.NOT_SUPPORTED
    assert c["grazing-hsh"].verdict == pc.SUPPORTED
    assert c["fig2b"].verdict == pc.NOT_SUPPORTED
    assert c["fig3"].verdict == pc.NOT_SUPPORTED and c["fig4"].verdict == pc.NOT_SUPPORTED
    # Without sweeps, cost or reciprocity runs those claims are not testable, with a reason.
    for k in ("fig5", "fig6", "sensitivity", "cost", "filtering", "halfdiff", "energy-fraction"):
        assert c[k].verdict == pc.NOT_TESTABLE and c[k].conditions, k


def test_low_orders_and_oren_nayar_6():
    # e_4 = 1 - 0.1 * 0.5^4 = 0.99375 >= 0.99 for every BRDF: supported.
    c = {x.key: x for x in pc.build_claims(fake_study(lambda n: 0.1 * 0.5 ** n, lambda n: 0.1), {})}
    assert c["low-orders"].verdict == pc.SUPPORTED
    c = {x.key: x for x in pc.build_claims(fake_study(lambda n: 0.1 * 0.9 ** n, lambda n: 0.1), {})}
    assert c["low-orders"].verdict == pc.NOT_SUPPORTED


def test_table_lines():
    claims = pc.build_claims(fake_study(lambda n: 0.1 * 0.5 ** n, lambda n: 0.1), {})
    lines = pc.table_lines(claims)
    assert len(lines) == len(claims) + 2
    for ln in lines[2:]:
        assert ln.replace("\\|", "").count("|") == 7, ln  # six cells; pipes in the text are escaped
        assert any(f"**{v}**" in ln for v in pc.VERDICTS)


def test_claim_rejects_unknown_verdict():
    with pytest.raises(AssertionError):
        pc.Claim("x", "y", "z", "n", "mixed")

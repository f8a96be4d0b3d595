"""pytest of tools/model_selection_study.py's rendering (no hshfit run)."""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "tools"))
import model_selection_study as ms  # noqa: E402


def test_anisotropy_verdict():
    assert ms.anisotropy_verdict({}) == "not tested"
    assert ms.anisotropy_verdict({"tested": True, "determined": False}) == "undetermined"
    an = {"tested": True, "determined": True, "anisotropic": True, "cv_gain": 0.1234, "cv_p_value": 0.000123}
    assert ms.anisotropy_verdict(an) == "anisotropic (held-out gain 12.34 %, p 0.00012)"
    an.update(anisotropic=False, cv_gain=-0.01, cv_p_value=0.5)
    assert ms.anisotropy_verdict(an) == "isotropic (held-out gain -1.00 %, p 0.5)"


def cand(basis, order, target="brdf", n=10, score=0.1):
    return {"basis": basis, "order": order, "target": target, "n_coefficients": n, "cv_rel_rms": score,
            "cv_rel_rms_se": 0.01}


def test_best_by_family_keeps_the_first_ranked_of_each():
    cs = [cand("zernike-iso", 8), cand("isotropic-hsh", 4), cand("zernike-iso", 6), cand("isotropic-hsh", 2)]
    best = ms.best_by_family(cs)
    assert list(best) == ["zernike-iso", "isotropic-hsh"]
    assert best["zernike-iso"]["order"] == 8 and best["isotropic-hsh"]["order"] == 4


def test_is_chosen_compares_basis_order_and_target():
    assert ms.is_chosen(cand("zernike-iso", 8), cand("zernike-iso", 8, n=99))
    assert not ms.is_chosen(cand("zernike-iso", 8, "brdf-coscos"), cand("zernike-iso", 8))


def test_pruning_path_text_shows_twelve_steps():
    path = [{"n_coefficients": 100 - 10 * k, "cv_rel_rms": 0.01 * (k + 1)} for k in range(13)]
    text = ms.pruning_path_text(path)
    assert text.startswith("100: 1.00 %, 90: 2.00 %")
    assert text.endswith("-10: 12.00 % ...") and text.count(":") == 12
    assert not ms.pruning_path_text(path[:12]).endswith("...")
    assert ms.pruning_path_text(path[:2]) == "100: 1.00 %, 90: 2.00 %"


def test_selection_row():
    j = {"auto": {"folds": {"n": 6, "kind": "incidence"}, "anisotropy": {}, "time_s": 1.5,
                  "chosen": dict(cand("zernike-iso", 8), **{"lambda": 1.234e-5, "cv_rel_rms": 0.0123}),
                  "pruning": {"n_after": 30, "n_before": 55, "cv_rel_rms_after": 0.012, "cv_rel_rms_se_after": 0.001},
                  "stability": {"supported": False}},
         "validation": {"rel_rms": 0.02, "nrmse": 0.03}, "time_s": 0.25}
    row = ms.selection_row("PTFE", j, {"time_s": 0.125})
    assert row == ("| PTFE | 6 incidence | not tested | zernike-iso 8 | brdf | 1.23e-05 | 1.23 % +- 1.00 % | 30 / 55 | "
                   "1.20 % +- 0.10 % | **no** | 2.00 % | 3.00 % | 1.75 | 0.12 |")

"""pytest of tools/skin_bias_probe.py's family and tools/horizon_sigma.py (no hshfit run)."""
import os
import subprocess
import sys

import numpy as np
import pytest

TOOLS = os.path.join(os.path.dirname(__file__), "..", "..", "tools")
sys.path.insert(0, TOOLS)
import skin_bias_probe as sb  # noqa: E402


def swapped(g_args):
    ti, pi_, to, po = g_args
    return sb.geometry(to, po, ti, pi_)


def some_pairs(n=500, seed=3):
    rng = np.random.default_rng(seed)
    ti, pi_ = sb.uniform_dirs(rng, n)
    to, po = sb.uniform_dirs(rng, n)
    return ti, pi_, to, po


@pytest.mark.parametrize("shape", [(7, 6, 4, 0.35), (6, 6, 6, 0.5), (5, 3, 2, 1.0, 0.7)])
def test_basis_is_reciprocal_and_sized_as_the_cpp_family(shape):
    args = some_pairs()
    a = sb.basis(sb.geometry(*args), *shape)
    b = sb.basis(swapped(args), *shape)
    assert a.shape[1] == sb.n_functions(*shape[:3])
    # Swapping adds pi to phi_d (even q: cos(q phi_d) unchanged) and keeps theta_h,
    # theta_d; values are O(10), so 1e-9 is rounding of the angles, not a slack.
    assert np.max(np.abs(a - b)) < 1e-9


def test_sizes_match_basis_h():
    # halfdiff-hsh at order N uncapped: (N + 1) sum_{p <= N} (floor(p / 2) + 1) (CONVENTIONS 3).
    for n in range(8):
        assert sb.n_functions(n, n, n) == (n + 1) * sum(p // 2 + 1 for p in range(n + 1))
    assert sb.n_functions(7, 6, 4) == 120  # docs/HALFDIFF_AUTO.md: skin's choice, 120 coefficients


def test_halfdiff_angles_of_the_mirror_pair_and_of_u_i_equal_u_o():
    t = np.array([0.3, 0.9, 1.4])
    p = np.array([0.2, 2.0, 4.0])
    g = sb.geometry(t, p, t, p + np.pi)  # mirror pair: theta_h = 0, theta_d = theta_i
    assert np.allclose(g["th"], 0, atol=1e-7)  # arccos near 1: sqrt(eps) resolution
    assert np.allclose(g["td"], t, atol=1e-12)
    g = sb.geometry(t, p, t, p)  # u_i = u_o: theta_d = 0, theta_h = theta_i
    assert np.allclose(g["td"], 0, atol=1e-12)
    assert np.allclose(g["th"], t, atol=1e-7)


def test_cook_torrance_is_symmetric_and_the_shadowing_variants_differ_only_where_masked():
    args = some_pairs()
    g, h = sb.geometry(*args), swapped(args)
    f = sb.truth(g)
    # Same formula on swapped angles: only rounding (1e-12 relative).
    assert np.max(np.abs(f / sb.truth(h) - 1)) < 1e-12
    g_v = np.minimum(1.0, sb.gv_raw(g))
    f1 = sb.truth(g, shadow="one")
    assert np.all(f1[g_v >= 1] == f[g_v >= 1])
    # Masked pairs: G < 1 lowers the lobe (equal only where D underflows to 0).
    assert np.all(f1[g_v < 1] >= f[g_v < 1]) and np.mean(f1[g_v < 1] > f[g_v < 1]) > 0.5


def test_outside_weights_are_symmetric_and_split_at_t():
    args = some_pairs()
    g, h = sb.geometry(*args), swapped(args)
    w = sb.outside_weights(g, 80, 0.1)
    assert np.array_equal(w, sb.outside_weights(h, 80, 0.1))
    inside = np.maximum(g["ti"], g["to"]) <= np.radians(80)
    assert np.all(w[inside] == 1) and np.all(w[~inside] == 0.1)
    assert 0 < inside.mean() < 1


def test_exact_fit_recovers_a_function_of_the_span():
    # A model in the span is recovered to rounding: the least squares is unbiased there.
    g = sb.geometry(*some_pairs(2000))
    spec = dict(basis=(4, 3, 2, 0.5))
    rng = np.random.default_rng(1)
    c = rng.standard_normal(sb.n_functions(4, 3, 2))
    y = sb.basis(g, *spec["basis"]) @ c
    f = y / sb.soft(g)
    # 73 columns of O(10) values, QR on 2000 rows: 1e-8 is far above rounding
    # (~1e-12) and far below any fit error the study reports (1e-3).
    assert np.max(np.abs(sb.predict(g, sb.fit(g, f, spec), spec) / f - 1)) < 1e-8


def test_horizon_sigma_gives_the_row_weights(tmp_path):
    h5py = pytest.importorskip("h5py")
    src, dst = tmp_path / "in.h5", tmp_path / "out.h5"
    ti, pi_, to, po = some_pairs(400)
    with h5py.File(src, "w") as f:
        s = f.create_group("samples")
        for k, v in dict(theta_i=ti, phi_i=pi_, theta_o=to, phi_o=po).items():
            s.create_dataset(k, data=v)
        s.create_dataset("value", data=np.full((400, 1), 0.2))
    subprocess.run([sys.executable, os.path.join(TOOLS, "horizon_sigma.py"), str(src), str(dst), "0.3", "80"],
                   check=True)
    with h5py.File(dst) as f:
        sigma = f["samples/sigma"][:]
    mult = np.sqrt(np.cos(ti) ** 2 + 4e-4) * np.sqrt(np.cos(to) ** 2 + 4e-4)
    w = 1 / (sigma * mult)  # fit's row weight on y = f s s (fit_target.cpp), up to 1 / s0
    inside = np.maximum(ti, to) <= np.radians(80)
    assert inside.any() and (~inside).any()
    # Products and quotients of a few doubles: 1e-12 relative is rounding.
    assert np.allclose(w[inside], w[inside][0], rtol=1e-12)
    assert np.allclose(w[~inside] / w[inside][0], 0.3, rtol=1e-12)
    # A second run refuses a file that already has sigma and leaves nothing behind.
    r = subprocess.run([sys.executable, os.path.join(TOOLS, "horizon_sigma.py"), str(dst), str(tmp_path / "x.h5"),
                        "0.3", "80"], capture_output=True, text=True)
    assert r.returncode != 0 and "already has /samples/sigma" in r.stderr
    assert not (tmp_path / "x.h5").exists()

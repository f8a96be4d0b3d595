#!/usr/bin/python3
"""Issue 17, skin means: where the 120-coefficient halfdiff-hsh fit's error is
and which reciprocal variant lowers it (docs/HALFDIFF_SKIN.md).

An independent numpy re-implementation of the halfdiff-hsh family with the
theta_h warp and the degree caps (libhsh/include/hsh/basis.h, CONVENTIONS 3):
for n <= N, p <= P, even q <= min(p, Q) the functions
    T_n^0(u_h) T_p^q(theta_d) cos(q phi_d),   u_h = (pi/2) (theta_h / (pi/2))^gamma,
spanned here by L_n(2 cos u_h - 1) (1 - x^2)^(q/2) L_k(x) cos(q phi_d),
x = 2 cos w_d - 1, k <= P - q (the same space: P_p^q(x) = (1 - x^2)^(q/2) times a
polynomial of degree p - q), w_d = theta_d or a warped theta_d. Every
function depends on (theta_h, theta_d, phi_d) with even q only, so every
model is exactly reciprocal. Unregularised least squares (lambda 0), as the
size curves of docs/HALFDIFF_AUTO.md.

Fitted quantity y = f s(theta_i) s(theta_o), s(t) = sqrt(cos^2 t + 0.02^2)
(brdf-coscos-soft), or y = f (brdf). Score: rel_rms of f over fresh pairs with
theta_i, theta_o <= 80 degrees against the analytic truth (the issue's score).

  /usr/bin/python3 tools/skin_bias_probe.py [--quick] > out.md
  /usr/bin/python3 tools/skin_bias_probe.py --check TRAIN.h5 TEST.h5 N P Q GAMMA
      (rel_rms <= 80 deg of the numpy family fitted to a measurement file:
       the cross-check against hshfit in tools/halfdiff_skin_study.sh)

Needs numpy (and h5py for --check) only (Cook-Torrance, the sampler and the basis are written out
here; the synth sampler is uniform in solid angle per direction, as here).
One thread: OPENBLAS_NUM_THREADS=1 is set before numpy loads.
"""
import os
import sys

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
import numpy as np  # noqa: E402

PI = np.pi
RHO_S, M, N_IOR = 0.3753, 0.3032, 1.4433
RHO_D = 1 - RHO_S
EPS = 0.02


# ---------------------------------------------------------------- truth
def fresnel(c, n=N_IOR):
    """Exact unpolarised dielectric Fresnel reflectance (analytic_brdf.cpp)."""
    g = np.sqrt(n * n - 1 + c * c)
    r = (g - c) / (g + c)
    t = (c * (g + c) - 1) / (c * (g - c) + 1)
    return 0.5 * r * r * (1 + t * t)


def cook_torrance(ci, co, ch, cd, shadow="vcavity", fres="exact"):
    """f = rho_d/pi + rho_s F(cos t_d) D(t_h) G / (4 cos t_i cos t_o) (CONVENTIONS 4).
    shadow: "vcavity" G = min(1, 2 cos_h min(cos_i, cos_o) / cos_d); "one" G := 1;
    "smith" the smooth Beckmann-Smith G1(t_i) G1(t_o) (rational approximation)."""
    t2 = (1 - ch * ch) / (ch * ch)
    d = np.exp(-t2 / (M * M)) / (PI * M * M * ch ** 4)
    if shadow == "vcavity":
        g = np.minimum(1.0, 2 * ch * np.minimum(ci, co) / cd)
    elif shadow == "one":
        g = np.ones_like(ci)
    else:
        g = smith_g1(ci) * smith_g1(co)
    fr = fresnel(cd) if fres == "exact" else np.full_like(cd, fresnel(np.array(1.0)))
    return RHO_D / PI + RHO_S * fr * d * g / (4 * ci * co)


def smith_g1(c):
    """Beckmann-Smith G1 (Walter et al. 2007's rational approximation)."""
    a = c / (M * np.sqrt(np.maximum(1 - c * c, 1e-300)))
    return np.where(a < 1.6, (3.535 * a + 2.181 * a * a) / (1 + 2.276 * a + 2.577 * a * a), 1.0)


# ---------------------------------------------------------------- samples
def uniform_dirs(rng, n):
    c = rng.random(n)
    p = 2 * PI * rng.random(n)
    return np.arccos(c), p


def pairs(rng, n, max_theta=None):
    ti, pi_ = uniform_dirs(rng, n)
    to, po = uniform_dirs(rng, n)
    if max_theta is not None:
        k = (ti <= max_theta) & (to <= max_theta)
        ti, pi_, to, po = ti[k], pi_[k], to[k], po[k]
    return geometry(ti, pi_, to, po)


def geometry(ti, pi_, to, po):
    """Half/difference angles (halfdiff.h): h = normalised(u_i + u_o),
    d = R_y(-theta_h) R_z(-phi_h) u_i."""
    ui = np.stack([np.sin(ti) * np.cos(pi_), np.sin(ti) * np.sin(pi_), np.cos(ti)])
    uo = np.stack([np.sin(to) * np.cos(po), np.sin(to) * np.sin(po), np.cos(to)])
    s = ui + uo
    ln = np.linalg.norm(s, axis=0)
    h = s / ln
    ch = h[2]
    th = np.arccos(np.clip(ch, -1, 1))
    ph = np.arctan2(h[1], h[0])
    x1 = np.cos(ph) * ui[0] + np.sin(ph) * ui[1]
    y1 = -np.sin(ph) * ui[0] + np.cos(ph) * ui[1]
    z1 = ui[2]
    x2 = np.cos(th) * x1 - np.sin(th) * z1
    z2 = np.sin(th) * x1 + np.cos(th) * z1
    td = np.arctan2(np.linalg.norm(ui - uo, axis=0), ln)
    pd = np.arctan2(y1, x2)
    del z2
    return dict(ti=ti, to=to, ci=np.cos(ti), co=np.cos(to), th=th, td=td, pd=pd, ch=ch,
                cd=np.minimum(1.0, ln / 2))


# ---------------------------------------------------------------- basis
def legendre_cols(x, n):
    """L_0..L_n at x (three-term recurrence)."""
    out = [np.ones_like(x), x]
    for k in range(1, n):
        out.append(((2 * k + 1) * x * out[k] - k * out[k - 1]) / (k + 1))
    return out[: n + 1]


def warp(t, gamma):
    return t if gamma == 1 else (PI / 2) * (t / (PI / 2)) ** gamma


def basis(g, N, P, Q, gamma, gamma_d=1.0):
    """halfdiff-hsh with warp gamma on theta_h, caps P (theta_d) and Q (phi_d),
    and the optional warp gamma_d of theta_d (same form as theta_h's)."""
    xh = 2 * np.cos(warp(g["th"], gamma)) - 1
    xd = 2 * np.cos(warp(g["td"], gamma_d)) - 1
    lh = legendre_cols(xh, N)
    ld = legendre_cols(xd, P)
    cols = []
    for q in range(0, min(P, Q) + 1, 2):
        env = (1 - xd * xd) ** (q / 2) * np.cos(q * g["pd"])
        for k in range(P - q + 1):
            dk = env * ld[k]
            for n in range(N + 1):
                cols.append(lh[n] * dk)
    return np.stack(cols, axis=1)


def n_functions(N, P, Q):
    return (N + 1) * sum(P - q + 1 for q in range(0, min(P, Q) + 1, 2))


def soft(g, eps=EPS):
    return np.sqrt(g["ci"] ** 2 + eps * eps) * np.sqrt(g["co"] ** 2 + eps * eps)


def multiplier(g, target):
    """y = f times this: "soft" (brdf-coscos-soft), "brdf" (1), or a number e:
    the soft factor with epsilon e (0: brdf-coscos)."""
    if target == "soft":
        return soft(g)
    if target == "brdf":
        return np.ones_like(g["ci"])
    return soft(g, float(target))


# ---------------------------------------------------------------- fit, score
def lstsq(a, y, w=None):
    s = np.linalg.norm(a, axis=0)
    s[s == 0] = 1
    aw = a / s
    if w is not None:
        aw = aw * w[:, None]
        y = y * w
    c, *_ = np.linalg.lstsq(aw, y, rcond=1e-12)
    return c / s


def fit(g, f, spec, irls=0):
    """Least squares of the target on the basis; irls > 0 reweights by
    1 / max(|y_hat|, floor)^2 (relative error of y = relative error of f) that many times."""
    a = basis(g, *spec["basis"])
    y = f * multiplier(g, spec.get("target", "soft"))
    w = spec["weight"](g) if "weight" in spec else None
    c = lstsq(a, y, w)
    for _ in range(irls):
        yh = a @ c
        fl = 0.1 * np.median(np.abs(y))
        w = 1 / np.maximum(np.abs(yh), fl)
        if "weight" in spec:
            w = w * spec["weight"](g)
        c = lstsq(a, y, w)
    return c


def predict(g, c, spec):
    a = basis(g, *spec["basis"])
    return (a @ c) / multiplier(g, spec.get("target", "soft"))


def rel_rms(fh, f):
    return float(np.sqrt(np.mean(((fh - f) / f) ** 2)))


def pct(x):
    return "%.3g %%" % (100 * x)


# ---------------------------------------------------------------- study
def table(head, rows):
    print("| " + " | ".join(head) + " |")
    print("| " + " | ".join("---" for _ in head) + " |")
    for r in rows:
        print("| " + " | ".join(str(x) for x in r) + " |")
    print()


def truth(g, shadow="vcavity", fres="exact"):
    return cook_torrance(g["ci"], g["co"], g["ch"], g["cd"], shadow, fres)


def subset(g, k):
    return {a: b[k] for a, b in g.items()}


def name(b):
    n, p, q, gam = b[:4]
    gd = b[4] if len(b) > 4 else 1.0
    s = "N %d, P:Q %d:%d, warp %g" % (n, p, q, gam)
    return s + (", theta_d warp %g" % gd if gd != 1 else "")


def load(path):
    """Pairs and channel-0 values of a measurement file (CONVENTIONS 6)."""
    import h5py
    with h5py.File(path, "r") as f:
        s = f["samples"]
        g = geometry(s["theta_i"][:], s["phi_i"][:], s["theta_o"][:], s["phi_o"][:])
        return g, s["value"][:, 0]


def check(train, test, shape):
    """rel_rms (<= 80 deg) of this numpy family fitted to TRAIN, scored on TEST's values."""
    g, f = load(train)
    gt, ft = load(test)
    k = (gt["ti"] <= np.radians(80)) & (gt["to"] <= np.radians(80))
    spec = dict(basis=shape)
    c = fit(g, f, spec)
    print("%.6g" % rel_rms(predict(subset(gt, k), c, spec), ft[k]))


def main():
    if len(sys.argv) >= 2 and sys.argv[1] == "--check":
        # --check TRAIN TEST N P Q GAMMA
        check(sys.argv[2], sys.argv[3], tuple(int(x) for x in sys.argv[4:7]) + (float(sys.argv[7]),))
        return
    quick = "--quick" in sys.argv
    rng = np.random.default_rng(17)
    n_dense = 20000 if quick else 60000
    dense = pairs(rng, n_dense)                       # noise-free, for the bias floor
    noisy = pairs(rng, 30000)                         # the 30k pairs, 1 % noise
    score = pairs(rng, 30000, np.radians(80))         # fresh pairs, theta <= 80 deg
    f_dense, f_score = truth(dense), truth(score)
    f_noisy = truth(noisy) * (1 + 0.01 * rng.standard_normal(len(noisy["ti"])))
    chosen = (7, 6, 4, 0.35)

    def floor(b, gtr=dense, ftr=f_dense, **kw):
        spec = dict(basis=b, **{k: v for k, v in kw.items() if k != "irls"})
        c = fit(gtr, ftr, spec, irls=kw.get("irls", 0))
        return rel_rms(predict(score, c, spec), f_score), c, spec

    print("Generated by `/usr/bin/python3 tools/skin_bias_probe.py` (numpy, one thread; seed 17): "
          "%d noise-free uniform training pairs (the bias floor), %d with 1 %% noise (the issue's "
          "setting), %d fresh scoring pairs with theta_i, theta_o <= 80 degrees. Skin means "
          "(rho_s %.4g, m %.4g, n %.4g), target brdf-coscos-soft unless stated, lambda 0.\n"
          % (n_dense, len(noisy["ti"]), len(score["ti"]), RHO_S, M, N_IOR))

    # 1. Where the error is.
    r0, c0, s0 = floor(chosen)
    res = (predict(score, c0, s0) - f_score) / f_score
    gv = np.minimum(1.0, 2 * score["ch"] * np.minimum(score["ci"], score["co"]) / score["cd"])
    tot = np.sum(res ** 2)
    print("### 1. Where the error of today's choice is\n")
    print("Today's choice (%s, %d functions), fitted to the noise-free pairs: rel_rms %s. "
          "Share of the squared relative error and rel_rms per bin of the scoring pairs:\n"
          % (name(chosen), n_functions(*chosen[:3]), pct(r0)))
    rows = []
    deg = np.degrees
    for lab, v, edges in [("theta_h", deg(score["th"]), [0, 10, 20, 30, 45, 60, 90]),
                          ("theta_d", deg(score["td"]), [0, 15, 30, 45, 60, 75, 90]),
                          ("max(theta_i, theta_o)", deg(np.maximum(score["ti"], score["to"])),
                           [0, 40, 60, 70, 75, 80.01])]:
        for lo, hi in zip(edges[:-1], edges[1:]):
            k = (v >= lo) & (v < hi)
            if k.any():
                rows.append([lab, "%g-%g deg" % (lo, min(hi, 80) if hi > 80 else hi), "%.3g %%" % (100 * k.mean()),
                             "%.3g %%" % (100 * np.sum(res[k] ** 2) / tot), pct(np.sqrt(np.mean(res[k] ** 2)))])
    for lab, k in [("G < 1 (masked: the V-cavity kink's side)", gv < 1), ("G = 1", gv >= 1)]:
        rows.append(["V-cavity G", lab, "%.3g %%" % (100 * k.mean()),
                     "%.3g %%" % (100 * np.sum(res[k] ** 2) / tot), pct(np.sqrt(np.mean(res[k] ** 2)))])
    near = np.abs(gv_raw(score) - 1) < 0.1
    rows.append(["V-cavity G", "|2 cos_h min(cos_i, cos_o) / cos_d - 1| < 0.1 (at the kink)",
                 "%.3g %%" % (100 * near.mean()), "%.3g %%" % (100 * np.sum(res[near] ** 2) / tot),
                 pct(np.sqrt(np.mean(res[near] ** 2)))])
    table(["coordinate", "bin", "pairs", "share of error^2", "rel_rms in bin"], rows)

    # 2. The truth with a smooth shadowing (or no Fresnel): is the kink the limit?
    print("### 2. The same basis on variants of the truth (is the kink the limit?)\n")
    rows = []
    for lab, sh, fr in [("Cook-Torrance (V-cavity G, exact Fresnel): the target", "vcavity", "exact"),
                        ("smooth G: Beckmann-Smith G1(t_i) G1(t_o)", "smith", "exact"),
                        ("V-cavity G, Fresnel held at F(1)", "vcavity", "const"),
                        ("smooth G and Fresnel at F(1)", "smith", "const")]:
        ftr, fsc = truth(dense, sh, fr), truth(score, sh, fr)
        out = [lab]
        for b in [chosen, (9, 9, 9, 0.5)]:
            spec = dict(basis=b)
            c = fit(dense, ftr, spec)
            out.append(pct(rel_rms(predict(score, c, spec), fsc)))
        rows.append(out)
    table(["truth", "%s (%d)" % (name(chosen), n_functions(*chosen[:3])),
           "%s (%d)" % (name((9, 9, 9, 0.5)), n_functions(9, 9, 9))], rows)

    # 3. Variants at <= 120 functions (bias floor), then the best with noise.
    print("### 3. Reciprocal variants within 120 functions (noise-free: the bias floor)\n")
    cands = []
    for gam in [1.0, 0.7, 0.5, 0.35, 0.25]:
        for p_cap in range(2, 11):
            for q_cap in range(0, p_cap + 1, 2):
                nf1 = n_functions(0, p_cap, q_cap)
                n = 120 // nf1 - 1
                if n < 2 or n > 20:
                    continue
                cands.append((n, p_cap, q_cap, gam))
    scored = []
    for b in cands:
        scored.append((floor(b)[0], b))
    scored.sort()
    rows = [[name(b), n_functions(*b[:3]), pct(r)] for r, b in scored[:8]]
    best = scored[0][1]
    # theta_d warps on the best cap shape
    for gd in [0.5, 0.7, 1.5, 2.0]:
        b = best + (gd,)
        rows.append([name(b), n_functions(*b[:3]), pct(floor(b)[0])])
    # the fitted quantity and the weights
    rows.append([name(best) + ", target brdf", n_functions(*best[:3]), pct(floor(best, target="brdf")[0])])
    for e in [0.0, 0.1, 0.3]:
        rows.append([name(best) + ", target f sqrt(cos^2 + %g^2) sqrt(...)" % e + (" (brdf-coscos)" if e == 0 else ""),
                     n_functions(*best[:3]), pct(floor(best, target=e)[0])])
    rows.append([name(best) + ", relative weights (IRLS, 3 rounds)", n_functions(*best[:3]),
                 pct(floor(best, irls=3)[0])])
    k85 = (dense["ti"] <= np.radians(85)) & (dense["to"] <= np.radians(85))
    rows.append([name(best) + ", pairs with theta <= 85 deg only", n_functions(*best[:3]),
                 pct(floor(best, subset(dense, k85), f_dense[k85])[0])])
    for cut, w_out in [(85, 0.3), (80, 0.3), (80, 0.1)]:
        rows.append([name(best) + ", row factor %g past max(theta) = %g deg" % (w_out, cut),
                     n_functions(*best[:3]),
                     pct(floor(best, weight=lambda g, c=cut, w=w_out: outside_weights(g, c, w))[0])])
    print("%d cap shapes (N, P, Q, warp) of at most 120 functions scored; the 8 best, then "
          "variants of the best:\n" % len(cands))
    table(["variant", "functions", "rel_rms (<= 80 deg)"], rows)

    # 4. Size at which 0.4 % is reached.
    print("### 4. Size needed for 0.4 %\n")
    rows = []
    for lab, shape in [("uncapped, warp 0.5", lambda n: (n, n, n, 0.5)),
                       ("uncapped, warp 0.35", lambda n: (n, n, n, 0.35)),
                       ("best 120 shape's caps, N grows", lambda n: (n,) + best[1:]),
                       ("P = Q = N - 1, warp 0.5", lambda n: (n, n - 1, n - 1, 0.5))]:
        for n in range(5, 13):
            b = shape(n)
            nf = n_functions(*b[:3])
            if nf > 400:
                break
            r = floor(b)[0]
            rn = floor(b, noisy, f_noisy)[0]
            rows.append([lab, name(b), nf, pct(r), pct(rn)])
            if r <= 0.004 and rn <= 0.004:
                break
    table(["family", "variant", "functions", "noise-free rel_rms", "30k, 1 % noise"], rows)
    print("(noisy column: rel_rms of the fit to the %d noisy pairs, the issue's setting)\n" % len(noisy["ti"]))
    band = pairs(rng, 200000, np.radians(89))
    kb = np.maximum(band["ti"], band["to"]) > np.radians(80)
    band = subset(band, kb)
    domain_study(rng, score, f_score, band, truth(band), [chosen, best], 2 if quick else 3)
    print("today's choice with 30k noisy pairs: %s; best 120 shape with 30k noisy pairs: %s\n"
          % (pct(floor(chosen, noisy, f_noisy)[0]), pct(floor(best, noisy, f_noisy)[0])))


def outside_weights(g, cut_deg, w_out):
    """Row factor 1 for pairs with max(theta_i, theta_o) <= cut_deg, w_out
    beyond (a function of the pair symmetric in i and o: the fit stays exactly
    reciprocal). w_out = 0 drops those pairs (a fit domain)."""
    return np.where(np.maximum(g["ti"], g["to"]) <= np.radians(cut_deg), 1.0, w_out)


def domain_study(rng, score, f_score, band, f_band, shapes, realisations):
    print("### 5. Weights on the pairs near the horizon, with the issue's noise\n")
    print("Each row: %d realisations of 30 000 fresh uniform pairs with 1 %% relative noise "
          "(mean and standard deviation of the rel_rms over realisations). 'weights': "
          "least-squares row factor W for training pairs with max(theta_i, theta_o) > T "
          "(1 inside; W = 0 drops them, a fit domain; the selection's CV already scores only "
          "theta <= 85 deg, --score-max-theta-deg); 'relative' is least squares weighted by "
          "1 / max(|y_hat|, 0.1 median |y|) per row (3 rounds from the unweighted fit), the "
          "Gauss-Markov weights of relative noise. 'same pairs noise-free' fits the same pairs "
          "without the noise (mean): the bias part; the rest is the noise's. The last column is the rel_rms at fresh "
          "pairs with 80 < max(theta_i, theta_o) <= 89 degrees (outside the score: what the "
          "weights cost there; mean over realisations).\n" % realisations)
    rows = []
    sets = [pairs(rng, 30000) for _ in range(realisations)]
    noisy = [(g, truth(g) * (1 + 0.01 * rng.standard_normal(len(g["ti"])))) for g in sets]
    configs = [("none", None, 1, 0), ("relative", None, 1, 3),
               ("W = 0 past T = 88 deg", 88, 0, 0), ("W = 0 past T = 85 deg", 85, 0, 0),
               ("W = 0.3 past T = 85 deg", 85, 0.3, 0), ("W = 0.1 past T = 85 deg", 85, 0.1, 0),
               ("W = 0.3 past T = 80 deg", 80, 0.3, 0), ("W = 0.1 past T = 80 deg", 80, 0.1, 0),
               ("W = 0.03 past T = 80 deg", 80, 0.03, 0)]
    for b in shapes:
        for lab, cut, w_out, irls in configs:
            r, rb, r0 = [], [], []
            spec = dict(basis=b)
            if cut is not None:
                spec["weight"] = lambda g, cut=cut, w_out=w_out: outside_weights(g, cut, w_out)
            for g, f in noisy:
                c = fit(g, f, spec, irls=irls)
                r.append(rel_rms(predict(score, c, spec), f_score))
                rb.append(rel_rms(predict(band, c, spec), f_band))
                c = fit(g, truth(g), spec, irls=irls)  # the same pairs without noise: the bias part
                r0.append(rel_rms(predict(score, c, spec), f_score))
            rows.append([name(b), n_functions(*b[:3]), lab,
                         "%.3g %% +- %.2g" % (100 * np.mean(r), 100 * np.std(r)), pct(np.mean(r0)),
                         pct(np.mean(rb))])
    table(["variant", "functions", "weights", "rel_rms (<= 80 deg)", "same pairs noise-free",
           "rel_rms 80-89 deg"], rows)


def gv_raw(g):
    return 2 * g["ch"] * np.minimum(g["ci"], g["co"]) / g["cd"]


if __name__ == "__main__":
    main()

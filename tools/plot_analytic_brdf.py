"""Analytic BRDFs of CONVENTIONS.md section 4 in numpy, for the truth that
tools/plot_model.py draws beside a fitted model. A line-by-line port of
fitter/src/synth/analytic_brdf.cpp (same clamping, same canonical order of the
pair), checked against `hshfit synth` samples to 1e-12 by
`tools/plot_model.py --check`.

Directions (CONVENTIONS 1): theta from the normal in [0, pi/2], phi in the
tangent frame; u_i towards the light, u_o towards the viewer.

Cook-Torrance ("cook-torrance": rho_d, rho_s, m, n_ior; "cook-torrance-aniso":
m_x, m_y, phi_a instead of m):
  f = rho_d / pi + rho_s F(cos t_d) D(t_h) G / (4 cos t_i cos t_o),
  s = u_i + u_o, h = s / |s|, cos t_h = h_z, cos t_d = |s| / 2,
  D = exp(-tan^2 t_h / m^2) / (pi m^2 cos^4 t_h)   (anisotropic: exp(-(s_t^2 / m_x^2
      + s_b^2 / m_y^2) / s_z^2) / (pi m_x m_y cos^4 t_h), t at azimuth phi_a),
  F = exact unpolarised dielectric Fresnel reflectance (not divided by F(1)),
  G = min(1, 2 cos t_h min(cos t_i, cos t_o) / cos t_d).
Oren-Nayar ("oren-nayar": rho, sigma in radians), qualitative model:
  f = (rho / pi)(A + B max(0, cos dphi) sin alpha tan beta),
  A = 1 - 0.5 s^2 / (s^2 + 0.33), B = 0.45 s^2 / (s^2 + 0.09),
  alpha = max(t_i, t_o), beta = min(t_i, t_o).
Every cosine is clamped from below to 1e-9 and theta to [0, pi/2], as in the
C++ (analytic_brdf.h, "Horizon").
"""
import re

import numpy as np

MIN_COS = 1e-9  # kMinCos of analytic_brdf.h

SKIN = {"m": 0.3032, "rho_s": 0.3753, "rho_d": 1 - 0.3753, "n_ior": 1.4433}
DEFAULTS = {
    "cook-torrance": dict(SKIN),
    "oren-nayar": {"rho": 1.0, "sigma": 0.5},
    "cook-torrance-aniso": {"m_x": 0.2, "m_y": 0.4, "phi_a": 0.0, "rho_s": 0.3753,
                            "rho_d": 1 - 0.3753, "n_ior": 1.4433},
}


def parameters(model, given):
    """Defaults of `model` overridden by `given` (None values ignored); rho_d
    defaults to 1 - rho_s for the Cook-Torrance models, as MakeAnalyticBrdf."""
    if model not in DEFAULTS:
        raise ValueError(f"unknown analytic BRDF '{model}' (known: {', '.join(DEFAULTS)})")
    p = dict(DEFAULTS[model])
    given = {k: v for k, v in given.items() if v is not None}
    for k in given:
        if k not in p:
            raise ValueError(f"{model}: parameter '{k}' does not apply (parameters: {', '.join(p)})")
    p.update(given)
    if "rho_d" in p and "rho_d" not in given:
        p["rho_d"] = 1 - p["rho_s"]
    return p


def from_synth_source(source):
    """(model, parameters) from the source attribute that `hshfit synth`
    writes ("hshfit synth: cook-torrance(m=0.3032, ...); ..."), else None.
    The parameters are printed with 10 significant digits."""
    g = re.match(r"hshfit synth: ([a-z-]+)\(([^)]*)\)", source or "")
    if not g or g.group(1) not in DEFAULTS:
        return None
    p = {}
    for item in g.group(2).split(","):
        k, v = item.strip().split("=")
        p[k] = float(v)
    return g.group(1), parameters(g.group(1), p)


class _Clamped:
    """A batch of directions, clamped as ClampedDirection in analytic_brdf.cpp."""

    def __init__(self, theta, phi):
        self.theta = np.clip(theta, 0.0, np.pi / 2)
        self.cos_theta = np.maximum(np.cos(self.theta), MIN_COS)
        self.sin_theta = np.sin(self.theta)
        self.cos_phi = np.cos(phi)
        self.sin_phi = np.sin(phi)
        self.u = np.stack([self.sin_theta * self.cos_phi, self.sin_theta * self.sin_phi,
                           self.cos_theta])


def fresnel_dielectric(c, n_ior):
    """Exact unpolarised Fresnel reflectance, 1 under total internal reflection:
    F = (g - c)^2 / (2 (g + c)^2) (1 + ((c (g + c) - 1) / (c (g - c) + 1))^2),
    g = sqrt(n_ior^2 - 1 + c^2)."""
    g2 = n_ior * n_ior - 1 + c * c
    g = np.sqrt(np.maximum(g2, 0.0))
    r = (g - c) / (g + c)
    t = (c * (g + c) - 1) / (c * (g - c) + 1)
    return np.where(g2 < 0, 1.0, 0.5 * r * r * (1 + t * t))


def _cook_torrance(a, b, p, aniso):
    s = a.u + b.u
    length = np.sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2])
    cos_h = s[2] / length
    cos_d = np.minimum(1.0, length / 2)
    g = np.minimum(1.0, 2 * cos_h * np.minimum(a.cos_theta, b.cos_theta) / cos_d)
    c2 = cos_h * cos_h
    if aniso and p["m_x"] != p["m_y"]:
        ca, sa = np.cos(p["phi_a"]), np.sin(p["phi_a"])
        st = (ca * s[0] + sa * s[1]) / (s[2] * p["m_x"])
        sb = (ca * s[1] - sa * s[0]) / (s[2] * p["m_y"])
        q = st * st + sb * sb
        mx, my = p["m_x"], p["m_y"]
    else:
        mx = my = p["m_x"] if aniso else p["m"]
        q = (s[0] * s[0] + s[1] * s[1]) / (s[2] * s[2]) / (mx * mx)
    d = np.exp(-q) / (np.pi * mx * my * c2 * c2)
    lobe = fresnel_dielectric(cos_d, p["n_ior"]) * d * g / (4 * (a.cos_theta * b.cos_theta))
    return p["rho_d"] / np.pi + p["rho_s"] * lobe


def _oren_nayar(a, b, p):
    s2 = p["sigma"] * p["sigma"]
    A = 1 - 0.5 * s2 / (s2 + 0.33)
    B = 0.45 * s2 / (s2 + 0.09)
    a_hi = a.theta >= b.theta
    hi_sin = np.where(a_hi, a.sin_theta, b.sin_theta)
    lo_sin = np.where(a_hi, b.sin_theta, a.sin_theta)
    lo_cos = np.where(a_hi, b.cos_theta, a.cos_theta)
    cos_dphi = np.maximum(0.0, a.cos_phi * b.cos_phi + a.sin_phi * b.sin_phi)
    return p["rho"] / np.pi * (A + B * cos_dphi * hi_sin * (lo_sin / lo_cos))


def evaluate(model, p, theta_i, phi_i, theta_o, phi_o):
    """f(u_i, u_o) in sr^-1 at every pair (arrays of one shape), the pair put
    in the canonical order of AnalyticBrdf::Evaluate (lexicographic in
    (theta, phi)) first."""
    ti, pi_, to, po = (np.asarray(x, dtype=float) for x in (theta_i, phi_i, theta_o, phi_o))
    ordered = (ti < to) | ((ti == to) & (pi_ <= po))
    a = _Clamped(np.where(ordered, ti, to), np.where(ordered, pi_, po))
    b = _Clamped(np.where(ordered, to, ti), np.where(ordered, po, pi_))
    if model == "oren-nayar":
        return _oren_nayar(a, b, p)
    return _cook_torrance(a, b, p, model == "cook-torrance-aniso")


def describe(model, p):
    return model + "(" + ", ".join(f"{k}={v:.10g}" for k, v in sorted(p.items())) + ")"

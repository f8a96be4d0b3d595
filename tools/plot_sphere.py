"""A small software renderer for tools/plot_model.py: an orthographic view of
a unit sphere lit by a distant point light, radiance
    L = f(u_i, u_o) E cos theta_i   (E = 1: unit irradiance at normal incidence),
zero where the light is below the local horizon (cos theta_i <= 0); no
shadows or inter-reflection (a convex sphere has none).

Frames. Screen: x right, y up, z towards the viewer; the viewer direction is
V = (0, 0, 1) for every pixel (orthographic), the light direction
L = (sin a cos b, sin a sin b, cos a) for a light at angle a from the view
axis and screen azimuth b (0 = right, 90 degrees = up). At the sphere point
with normal N the local tangent frame is
    T = normalised(Y x N)  (Y = screen up: T runs along the sphere's circles of
                            latitude about the vertical axis, T = x at the centre),
    B = N x T,
and a direction w has local coordinates (w.T, w.B, w.N) -> (theta, phi) with
theta = acos(w.N), phi = atan2(w.B, w.T) (CONVENTIONS 1). Isotropic BRDFs see
only theta_i, theta_o and phi_o - phi_i, so the tangent choice does not matter
for them; an anisotropic BRDF's phi_a = 0 axis follows T (a sphere brushed
around its vertical axis).

Tone mapping: the same for every image of one figure: x = L / L_white,
display = clip(x, 0, 1)^(1/2.2), with L_white the 99.5th percentile of the
reference image's lit pixels (the truth where there is one).
"""
import numpy as np


def sphere_directions(size, light_theta, light_phi):
    """Per-pixel geometry of a size x size image: dict with mask (sphere
    pixels), lit (sphere pixels with cos theta_i > 0), and for the lit pixels
    (in row-major order) theta_i, phi_i, theta_o, phi_o and cos_i."""
    c = (np.arange(size) + 0.5) / size * 2 - 1
    x, y = np.meshgrid(c, -c)  # row 0 at the top: y = +1
    r2 = x * x + y * y
    mask = r2 < 1
    n = np.stack([x, y, np.sqrt(np.clip(1 - r2, 0, 1))], axis=-1)
    up = np.array([0.0, 1.0, 0.0])
    t = np.cross(up, n)
    tn = np.linalg.norm(t, axis=-1, keepdims=True)
    t = np.where(tn > 1e-12, t / np.maximum(tn, 1e-300), np.array([1.0, 0.0, 0.0]))
    b = np.cross(n, t)
    light = np.array([np.sin(light_theta) * np.cos(light_phi), np.sin(light_theta) * np.sin(light_phi),
                      np.cos(light_theta)])
    view = np.array([0.0, 0.0, 1.0])

    def local(w):
        wt, wb, wn = (m @ w for m in (t, b, n))
        return np.arccos(np.clip(wn, -1, 1)), np.mod(np.arctan2(wb, wt), 2 * np.pi), wn

    theta_i, phi_i, cos_i = local(light)
    theta_o, phi_o, _ = local(view)
    lit = mask & (cos_i > 0)
    return {"mask": mask, "lit": lit, "theta_i": theta_i[lit], "phi_i": phi_i[lit],
            "theta_o": np.minimum(theta_o[lit], np.pi / 2), "phi_o": phi_o[lit], "cos_i": cos_i[lit]}


def radiance_image(geometry, f):
    """L = f cos theta_i on the lit pixels, 0 on the rest of the sphere, NaN
    off the sphere."""
    img = np.full(geometry["mask"].shape, np.nan)
    img[geometry["mask"]] = 0.0
    img[geometry["lit"]] = f * geometry["cos_i"]
    return img


def white_level(reference_image):
    v = reference_image[np.isfinite(reference_image) & (reference_image > 0)]
    return float(np.percentile(v, 99.5)) if v.size else 1.0


def tone_map(img, white, background=0.12):
    """Grey-level RGB in [0, 1]: clip(L / white, 0, 1)^(1/2.2); background grey
    off the sphere."""
    out = np.clip(np.nan_to_num(img, nan=0.0) / white, 0, 1) ** (1 / 2.2)
    out = np.where(np.isnan(img), background, out)
    return np.repeat(out[..., None], 3, axis=-1)

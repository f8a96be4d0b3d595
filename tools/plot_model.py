#!/usr/bin/python3
"""Pictures of a fitted hshfit model against its data (issue 7, item 4).

  tools/plot_model.py MODEL.h5 DATA -o OUTDIR [--hshfit PATH] [--channel C]
      [--truth auto|none|data|cook-torrance|oren-nayar|cook-torrance-aniso]
      [--rho-s X --rho-d X --m X --n-ior X --m-x X --m-y X --phi-a X --rho X --sigma X]
      [--light-deg A,B ...] [--incidences-deg T,T,...] [--plane-tol-deg 5]
      [--prefix NAME_] [--quick] [--log]
  tools/plot_model.py --check -o OUTDIR [--hshfit PATH]   # self-test (ctest)
  tools/plot_model.py --docs [--hshfit PATH]              # docs/figures/pictures_*, docs/PICTURES.md

Writes into OUTDIR (all or nothing: rendered in a temporary directory first):
  PREFIXinplane.png   per incidence: f against signed theta_o in the plane of
                      incidence (theta_o > 0 forward, phi_o = phi_i + 180 deg;
                      theta_o < 0 backward, phi_o = phi_i), the samples within
                      --plane-tol-deg of that plane (angular distance of u_o
                      from the plane), the model, model +- 1 standard error
                      (the _se columns of `hshfit eval`, when the model has a
                      covariance), and the truth where known;
  PREFIXpolar.png     per incidence: data (dots) and model (map) over the
                      outgoing hemisphere, radius theta_o, angle phi_o - phi_i;
  PREFIXresiduals.png (f_hat - f) / f at the samples per incidence (polar), and
                      its rms over (theta_i, theta_o) cells;
  PREFIXsphere.png    a unit sphere under a point light (tools/plot_sphere.py:
                      orthographic, L = f cos theta_i, tangent frame T = Y x N):
                      model, truth, difference, one row per light direction;
  PREFIXsummary.json  the numbers behind the figures.

Model values come from `hshfit eval` (tools/plot_hshfit_io.py). The truth:
`auto` takes the analytic BRDF that `hshfit synth` recorded in the data file's
source attribute (evaluated in numpy, tools/plot_analytic_brdf.py), else the
measured samples themselves (the sphere shows each pixel's nearest sample);
`data` forces the latter, `none` omits it, a model name sets it explicitly.
Incidences: the data's distinct theta_i (clusters at least 1 degree apart and
at most 2 degrees wide; at most 6 shown, evenly picked), or 6 equal theta_i
bins when the data have no few distinct incidences. Bad input: one line on stderr, exit status 1, nothing
written.
"""
import argparse
import json
import math
import os
import shutil
import sys
import tempfile
import textwrap

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import Normalize  # noqa: E402

import plot_analytic_brdf as analytic  # noqa: E402
import plot_sphere as sphere  # noqa: E402
from plot_hshfit_io import Hshfit, ToolError, read_measurement_source, read_model_attributes  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEG = math.pi / 180
PARAMETER_FLAGS = ["rho_s", "rho_d", "m", "n_ior", "m_x", "m_y", "phi_a", "rho", "sigma"]

plt.rcParams.update({"font.size": 9, "axes.titlesize": 9.5, "axes.labelsize": 9, "legend.fontsize": 8,
                     "figure.dpi": 100, "savefig.dpi": 100, "axes.grid": False})

# Resolutions: (sphere pixels, polar theta_o x dphi cells, in-plane curve points, dpi).
FULL = {"sphere": 240, "polar": (45, 120), "curve": 181, "dpi": 100}
QUICK = {"sphere": 40, "polar": (8, 16), "curve": 37, "dpi": 50}


# --------------------------------------------------------------------------
# Incidences and planes


def incidence_groups(theta_i, phi_i, given_deg=None, max_panels=6):
    """[(label, theta_c, phi_c, member mask)]: the incidences to draw."""
    deg = theta_i / DEG
    groups = []
    if given_deg:
        for c in given_deg:  # +- 2.5 degrees around each requested incidence
            groups.append((f"θi = {c:g}°", c, np.abs(deg - c) <= 2.5))
    else:
        u = np.unique(np.round(deg, 3))
        clusters = np.split(u, np.where(np.diff(u) > 1.0)[0] + 1)
        narrow = all(cl[-1] - cl[0] <= 2.0 for cl in clusters)  # distinct incidences, not a continuum
        if narrow and len(clusters) <= 24:
            pick = np.unique(np.round(np.linspace(0, len(clusters) - 1, min(max_panels, len(clusters)))).astype(int))
            for k in pick:
                lo, hi = clusters[k][0], clusters[k][-1]
                members = (deg >= lo - 5e-4) & (deg <= hi + 5e-4)
                c = float(np.median(deg[members]))
                groups.append((f"θi = {round(c, 1):g}°", c, members))
        else:
            edges = np.linspace(0, max(deg.max(), 1e-9) * (1 + 1e-12), max_panels + 1)
            for a, b in zip(edges[:-1], edges[1:]):
                members = (deg >= a) & (deg < b)
                if members.any():
                    groups.append((f"θi ∈ [{a:.0f}°, {b:.0f}°)", 0.5 * (a + b), members))
    out = []
    for label, c, members in groups:
        if not members.any():
            raise ToolError(f"no samples near theta_i = {c:g} degrees")
        z = np.mean(np.exp(1j * phi_i[members]))
        phi_c = float(np.angle(z)) % (2 * math.pi) if abs(z) > 1e-6 else 0.0
        out.append((label, c * DEG, phi_c, members))
    return out


def signed_in_plane(theta_o, dphi, tol):
    """(mask of samples within angle `tol` of the plane of incidence, signed
    theta_o in degrees: > 0 forward (cos dphi < 0), < 0 backward)."""
    near = np.abs(np.sin(theta_o) * np.sin(dphi)) <= math.sin(tol)
    sign = np.where(np.cos(dphi) < 0, 1.0, -1.0)
    return near, sign * theta_o / DEG


# --------------------------------------------------------------------------
# The context: model, data, truth


class Plotter:
    def __init__(self, args, hshfit, workdir):
        self.args = args
        self.res = QUICK if args.quick else FULL
        self.h = hshfit
        self.model_path = args.model
        self.attrs = read_model_attributes(args.model)
        if not os.path.isfile(args.data):
            raise ToolError(f"{args.data}: no such file")
        if args.channel:
            if args.channel not in self.attrs["channels"]:
                raise ToolError(f"{args.model}: the model has no channel '{args.channel}' "
                                f"(channels: {', '.join(self.attrs['channels'])})")
            self.channel = args.channel
        else:
            self.channel = self.attrs["channels"][0]
        self.data = hshfit.eval_file(args.model, args.data, self.channel)
        d = self.data
        d["dphi"] = np.mod(d["phi_o"] - d["phi_i"], 2 * math.pi)
        self.groups = incidence_groups(d["theta_i"], d["phi_i"], args.incidences_deg)
        self.truth_model, self.truth_params, self.truth_kind = self._truth(args)
        self.summary = {"model": os.path.basename(args.model), "data": os.path.basename(args.data),
                        "basis": self.attrs["basis"], "order": self.attrs["order"],
                        "target": self.attrs["target"], "channel": self.channel,
                        "truth": self.truth_label(), "n_samples": int(len(d["pred"]))}

    def _truth(self, args):
        given = {k: getattr(args, k) for k in PARAMETER_FLAGS}
        if args.truth in analytic.DEFAULTS:
            return args.truth, analytic.parameters(args.truth, given), "analytic"
        if any(v is not None for v in given.values()):
            raise ToolError("BRDF parameters (--rho-s, --m, ...) need --truth MODEL")
        if args.truth == "none":
            return None, None, "none"
        if args.truth == "auto":
            found = analytic.from_synth_source(read_measurement_source(args.data))
            if found:
                return found[0], found[1], "analytic"
        return None, None, "data"

    def truth_label(self):
        if self.truth_kind == "analytic":
            return analytic.describe(self.truth_model, self.truth_params)
        return "nearest measured sample" if self.truth_kind == "data" else "none"

    def truth(self, ti, pi_, to, po):
        return analytic.evaluate(self.truth_model, self.truth_params, ti, pi_, to, po)

    def model(self, ti, pi_, to, po):
        return self.h.eval_pairs(self.model_path, self.channel, ti, pi_, to, po)

    def title(self):
        a = self.attrs
        t = f"{a['basis']} order {a['order']} (target {a['target']}"
        if a["lambda"] > 0:
            t += f", λ = {a['lambda']:.3g}"
        return t + f"), channel {self.channel}"

    def save(self, fig, path, quantise=True):
        save_png(fig, path, self.res["dpi"], quantise)


def save_png(fig, path, dpi, quantise=True):
    """Saves a figure as PNG. quantise=True: an adaptive 256-colour palette (a
    third to a half of the RGB size; right for plots, which have few distinct
    colours). quantise=False (rendered images, whose smooth shading would band
    under an adaptive palette): greys snapped to 128 levels, then an exact
    palette when at most 256 colours remain, else plain RGB."""
    import io

    from PIL import Image

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, facecolor="white")
    plt.close(fig)
    buf.seek(0)
    img = Image.open(buf).convert("RGB")
    if quantise:
        img.quantize(colors=256, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE).save(path, optimize=True)
        return
    a = np.asarray(img).astype(np.int32)
    grey = (a.max(axis=2) - a.min(axis=2)) <= 2
    level = np.round(a.mean(axis=2) / 255 * (GREY_LEVELS - 1)) * 255 / (GREY_LEVELS - 1)
    a[grey] = np.round(level[grey])[:, None]
    a = a.astype(np.uint8)
    flat = a.reshape(-1, 3)
    colours, index = np.unique(flat, axis=0, return_inverse=True)
    if len(colours) > 256:
        Image.fromarray(a).save(path, optimize=True)
        return
    out = Image.fromarray(index.reshape(a.shape[:2]).astype(np.uint8), mode="P")
    out.putpalette(colours.astype(np.uint8).ravel().tolist())
    out.save(path, optimize=True)


GREY_LEVELS = 112  # tone-mapped sphere and anti-aliased text: steps of 0.9 %, hardly visible
DIFF_LEVELS = 40   # colour steps of the sphere difference map (drawn as iso-bands)


def _grid(n, ncols_max=3):
    ncols = min(ncols_max, n)
    return (n + ncols - 1) // ncols, ncols


# --------------------------------------------------------------------------
# (a) in-plane plots


def figure_inplane(p, path):
    d, tol = p.data, p.args.plane_tol_deg * DEG
    n = len(p.groups)
    nrows, ncols = _grid(n)
    fig, axes = plt.subplots(nrows, ncols, figsize=(3.6 * ncols, 2.75 * nrows + 0.6), squeeze=False)
    x = np.linspace(-89.5, 89.5, p.res["curve"])
    counts = []
    for k, (label, tc, pc, members) in enumerate(p.groups):
        ax = axes[k // ncols][k % ncols]
        to = np.abs(x) * DEG
        po = np.where(x > 0, pc + math.pi, pc)
        ti = np.full_like(to, tc)
        pi_ = np.full_like(to, pc)
        pred, se = p.model(ti, pi_, to, po)
        if se is not None:
            rel_se = float(np.median(se / np.maximum(np.abs(pred), 1e-300)))
            ax.fill_between(x, pred - se, pred + se, color="tab:blue", alpha=0.3, lw=0,
                            label=f"model ± 1 s.e. (median {100 * rel_se:.2g} %)")
        ax.plot(x, pred, color="tab:blue", lw=1.6, label="model")
        top = [np.max(pred[np.abs(x) <= 80])]
        if p.truth_kind == "analytic":
            t = p.truth(ti, pi_, to, po)
            ax.plot(x, t, color="k", lw=1.0, ls="--", label="truth")
            top.append(np.max(t[np.abs(x) <= 80]))
        near, xs = signed_in_plane(d["theta_o"], d["dphi"], tol)
        sel = members & near
        counts.append(int(sel.sum()))
        if sel.any():
            ax.plot(xs[sel], d["measured"][sel], "o", ms=3.2, mfc="tab:orange", mec="0.25", mew=0.5,
                    label="data", zorder=5)
            top.append(np.max(d["measured"][sel]))
        ax.axvline(tc / DEG, color="0.6", lw=0.8, ls=":")
        right = tc / DEG > 55
        ax.text(tc / DEG, 0.98, "specular " if right else " specular", transform=ax.get_xaxis_transform(), va="top",
                ha="right" if right else "left", fontsize=7, color="0.45")
        ax.set_xlim(-90, 90)
        ax.set_xticks(range(-90, 91, 30))
        if p.args.log:
            ax.set_yscale("log")
        else:
            ax.set_ylim(min(0.0, float(np.min(pred[np.abs(x) <= 80]))), 1.12 * max(top))
        ax.set_title(f"{label}  ({counts[-1]} samples in plane)")
        ax.grid(alpha=0.25)
        if k // ncols == nrows - 1:
            ax.set_xlabel("θo (deg), < 0 backward · > 0 forward")
        if k % ncols == 0:
            ax.set_ylabel("BRDF (1/sr)")
        if k == 0:
            ax.legend(loc="lower left", frameon=False)
    for k in range(n, nrows * ncols):
        axes[k // ncols][k % ncols].axis("off")
    truth = f"truth: {p.truth_label()}; " if p.truth_kind == "analytic" else ""
    fig.suptitle(f"In-plane: {p.title()}\n{truth}data within {p.args.plane_tol_deg:g}° of the plane of incidence",
                 fontsize=9.5)
    fig.tight_layout()
    p.save(fig, path)
    p.summary["inplane_samples"] = counts


# --------------------------------------------------------------------------
# (b) polar plots


def _polar_axes(ax):
    ax.set_theta_zero_location("E")
    ax.set_ylim(0, 90)
    ax.set_yticks([30, 60, 90])
    ax.set_yticklabels(["30°", "60°", ""], fontsize=6, color="0.35")
    ax.set_xticks(np.arange(0, 2 * math.pi, math.pi / 2))
    ax.set_xticklabels(["0°", "", "180°", ""], fontsize=6.5)
    ax.tick_params(axis="x", pad=-1)
    ax.grid(alpha=0.35, lw=0.5)


def figure_polar(p, path):
    d = p.data
    n = len(p.groups)
    nt, nphi = p.res["polar"]
    te = np.linspace(0, 90, nt + 1) * DEG
    pe = np.linspace(0, 2 * math.pi, nphi + 1)
    tc, pcen = 0.5 * (te[1:] + te[:-1]), 0.5 * (pe[1:] + pe[:-1])
    T, P = np.meshgrid(tc, pcen, indexing="ij")
    fig = plt.figure(figsize=(2.1 * n + 0.4, 5.5))
    gs = fig.add_gridspec(3, n, height_ratios=[1, 1, 0.05], hspace=0.32, wspace=0.3,
                          left=0.04, right=0.98, top=0.85, bottom=0.07)
    for k, (label, tci, pci, members) in enumerate(p.groups):
        pred, _ = p.model(np.full(T.size, tci), np.full(T.size, pci), T.ravel(), (pci + P).ravel())
        pred = pred.reshape(T.shape)
        vals = d["measured"][members]
        both = np.concatenate([vals, pred[T <= 80 * DEG]])
        vmin, vmax = (float(v) for v in np.percentile(both, [1, 99]))
        norm = Normalize(vmin, max(vmax, vmin + 1e-12))
        ax = fig.add_subplot(gs[0, k], projection="polar")
        sc = ax.scatter(d["dphi"][members], d["theta_o"][members] / DEG, c=vals, s=9 if vals.size < 800 else 4,
                        cmap="magma", norm=norm, linewidths=0)
        _polar_axes(ax)
        ax.set_title(f"{label}: data", pad=9)
        ax = fig.add_subplot(gs[1, k], projection="polar")
        ax.grid(False)
        ax.pcolormesh(pe, te / DEG, pred, cmap="magma", norm=norm, shading="flat", rasterized=True)
        _polar_axes(ax)
        ax.set_title("model", pad=9)
        cb = fig.colorbar(sc, cax=fig.add_subplot(gs[2, k]), orientation="horizontal")
        cb.ax.tick_params(labelsize=6.5)
        cb.locator = matplotlib.ticker.MaxNLocator(3)
        cb.update_ticks()
        if k == 0:
            cb.set_label("BRDF (1/sr)", fontsize=7.5)
    fig.suptitle(f"Polar: {p.title()}\nradius θo, angle φo − φi (specular at 180°); one colour scale per incidence",
                 fontsize=9.5)
    p.save(fig, path)


# --------------------------------------------------------------------------
# (c) residual maps


def _nice(x):
    e = 10 ** math.floor(math.log10(x))
    for m in (1, 2, 2.5, 5, 10):
        if x <= m * e:
            return m * e
    return 10 * e


def figure_residuals(p, path):
    d = p.data
    ok = d["measured"] > 0
    r = np.full_like(d["pred"], np.nan)
    r[ok] = (d["pred"][ok] - d["measured"][ok]) / d["measured"][ok]
    lim = _nice(max(1e-4, float(np.percentile(np.abs(r[ok]), 98))))
    n = len(p.groups)
    fig = plt.figure(figsize=(2.05 * n + 2.6, 3.5))
    gs = fig.add_gridspec(2, n + 1, width_ratios=[1] * n + [1.2], height_ratios=[1, 0.06], hspace=0.45,
                          wspace=0.35, left=0.03, right=0.97, top=0.74, bottom=0.13)
    rel_by = []
    for k, (label, tc, pc, members) in enumerate(p.groups):
        ax = fig.add_subplot(gs[0, k], projection="polar")
        sel = members & ok
        sc = ax.scatter(d["dphi"][sel], d["theta_o"][sel] / DEG, c=r[sel], cmap="RdBu_r", vmin=-lim, vmax=lim,
                        s=9 if sel.sum() < 800 else 4, linewidths=0)
        _polar_axes(ax)
        rel = float(np.sqrt(np.mean(r[sel] ** 2))) if sel.any() else float("nan")
        rel_by.append(rel)
        ax.set_title(f"{label}\nrel_rms {100 * rel:.2g} %", pad=9)
    sub = gs[1, 0:n].subgridspec(1, 3, width_ratios=[1, 2, 1])
    cb = fig.colorbar(sc, cax=fig.add_subplot(sub[0, 1]), orientation="horizontal")
    cb.set_label(f"(f̂ − f) / f at the samples (radius θo, angle φo − φi), clipped at ±{lim:g}", fontsize=8)
    ax = fig.add_subplot(gs[0, n])
    edges = np.arange(0, 90.001, 5.0)
    edges_i = edges
    centres = np.array([g[1] for g in p.groups]) / DEG
    if len(centres) > 1 and np.logical_or.reduce([g[3] for g in p.groups]).all():
        # Every sample is in a drawn incidence: one column per incidence.
        mid = 0.5 * (centres[1:] + centres[:-1])
        edges_i = np.concatenate([[max(0.0, centres[0] - (mid[0] - centres[0]))], mid,
                                  [min(90.0, centres[-1] + (centres[-1] - mid[-1]))]])
    ti, to = d["theta_i"][ok] / DEG, d["theta_o"][ok] / DEG
    s2, _, _ = np.histogram2d(ti, to, bins=[edges_i, edges], weights=r[ok] ** 2)
    cnt, _, _ = np.histogram2d(ti, to, bins=[edges_i, edges])
    with np.errstate(invalid="ignore", divide="ignore"):
        cell = np.sqrt(s2 / cnt)
    im = ax.pcolormesh(edges_i, edges, (100 * cell).T, cmap="viridis", shading="flat",
                       vmin=0, vmax=100 * _nice(max(1e-4, float(np.nanpercentile(cell, 98)))))
    ax.set_xlabel("θi (deg)", labelpad=1)
    ax.set_ylabel("θo (deg)", labelpad=1)
    ax.set_xticks(range(0, 91, 30))
    ax.set_yticks(range(0, 91, 30))
    ax.set_aspect("equal")
    ax.set_facecolor("0.92")
    ax.set_xlim(0, 90)
    ax.set_title("rms of (f̂ − f)/f per cell\n(5° in θo" + (", one incidence wide)" if edges_i is not edges else ", 5° in θi)"))
    cb2 = fig.colorbar(im, cax=fig.add_subplot(gs[1, n]), orientation="horizontal")
    cb2.set_label("%", fontsize=8)
    cb2.locator = matplotlib.ticker.MaxNLocator(4)
    cb2.update_ticks()
    total = float(np.sqrt(np.nanmean(r[ok] ** 2)))
    fig.suptitle(f"Residuals: {p.title()}   (all {int(ok.sum())} samples: rel_rms {100 * total:.3g} %)",
                 fontsize=9.5)
    p.save(fig, path)
    p.summary["rel_rms"] = total
    p.summary["rel_rms_by_incidence"] = rel_by
    p.summary["incidences_deg"] = [g[1] / DEG for g in p.groups]


# --------------------------------------------------------------------------
# (d) rendered sphere


def _nearest_sample_values(d, ti, pi_, to, po):
    """Measured f at the nearest sample, in the isotropic embedding (u_i in
    the x-z plane, u_o at azimuth |phi_o - phi_i| folded to [0, pi]), both
    orders of each sample (reciprocity)."""
    from scipy.spatial import cKDTree

    def embed(a, b, dphi):
        dp = np.abs(np.angle(np.exp(1j * dphi)))
        return np.stack([np.sin(a), np.cos(a), np.sin(b) * np.cos(dp), np.sin(b) * np.sin(dp), np.cos(b)], axis=1)

    pts = np.concatenate([embed(d["theta_i"], d["theta_o"], d["dphi"]), embed(d["theta_o"], d["theta_i"], d["dphi"])])
    vals = np.concatenate([d["measured"], d["measured"]])
    _, idx = cKDTree(pts).query(embed(ti, to, po - pi_))
    return vals[idx]


def figure_sphere(p, path):
    lights = p.args.light_deg
    has_truth = p.truth_kind != "none"
    ncols = 3 if has_truth else 1
    size = p.res["sphere"]
    fig, axes = plt.subplots(len(lights), ncols, figsize=(8.4 if has_truth else 5.0, 3.0 * len(lights) + 0.6),
                             squeeze=False)
    rows = []
    for k, (a, b) in enumerate(lights):
        g = sphere.sphere_directions(size, a * DEG, b * DEG)
        args = (g["theta_i"], g["phi_i"], g["theta_o"], g["phi_o"])
        fm, _ = p.model(*args)
        Lm = sphere.radiance_image(g, fm)
        row = {"light_deg": [a, b]}
        if has_truth:
            ft = p.truth(*args) if p.truth_kind == "analytic" else _nearest_sample_values(p.data, *args)
            Lt = sphere.radiance_image(g, ft)
            white = sphere.white_level(Lt)
        else:
            white = sphere.white_level(Lm)
        ax = axes[k][0]
        ax.imshow(sphere.tone_map(Lm, white), interpolation="nearest")
        ax.set_title("model" if k == 0 else None)
        ax.set_ylabel(f"light {a:g}° from view\nazimuth {b:g}°", fontsize=8)
        if has_truth:
            axes[k][1].imshow(sphere.tone_map(Lt, white), interpolation="nearest")
            if k == 0:
                axes[k][1].set_title("truth" if p.truth_kind == "analytic" else "nearest measured sample")
            diff = (Lm - Lt) / white
            m = g["lit"] & np.isfinite(diff)  # unlit pixels are 0 in both: drawn as background
            dmax = float(np.max(np.abs(diff[m]))) if m.any() else 0.0
            # Colour limit from the 99th percentile, so that a few pixels at the
            # silhouette (grazing view or light) do not wash out the rest.
            lim = _nice(max(float(np.percentile(np.abs(diff[m]), 99)) if m.any() else 0.0, 1e-9))
            im = axes[k][2].imshow(np.where(m, diff, np.nan), cmap=plt.get_cmap("RdBu_r", DIFF_LEVELS), vmin=-lim, vmax=lim,
                                   interpolation="nearest")
            axes[k][2].set_facecolor("0.12")
            if k == 0:
                axes[k][2].set_title("(model − truth) / white")
            lbl = "‖Δ‖/‖L_truth‖ = {:.2g} ({:.2g} for θ ≤ 80°)\nmax |Δ|/white = " + f"{dmax:.2g}"
            cb = fig.colorbar(im, ax=axes[k][2], fraction=0.046, pad=0.03)
            cb.ax.tick_params(labelsize=6.5)
            cb.locator = matplotlib.ticker.MaxNLocator(4)
            cb.update_ticks()
            lt = Lt[np.isfinite(Lt)]
            rel_l2 = float(np.linalg.norm((Lm - Lt)[np.isfinite(Lt)]) / max(np.linalg.norm(lt), 1e-300))
            # The same away from grazing (theta_i, theta_o <= 80 degrees, as the
            # project's error tables): silhouette pixels dominate otherwise.
            inner = np.zeros(g["mask"].shape, bool)
            inner[g["lit"]] = (g["theta_i"] <= 80 * DEG) & (g["theta_o"] <= 80 * DEG)
            rel_l2_80 = float(np.linalg.norm((Lm - Lt)[inner]) / max(np.linalg.norm(Lt[inner]), 1e-300))
            row.update({"max_abs_diff_over_white": dmax, "rel_l2": rel_l2, "rel_l2_80": rel_l2_80, "white": white})
            axes[k][2].set_xlabel(lbl.format(rel_l2, rel_l2_80), fontsize=7.5)
        else:
            row["white"] = white
        rows.append(row)
        for ax in axes[k]:
            ax.set_xticks([])
            ax.set_yticks([])
            for s in ax.spines.values():
                s.set_visible(False)
    ref = "truth" if has_truth else "model"
    lines = [f"Sphere under a point light: {p.title()}",
             f"L = f cos θi, orthographic view; one tone map per row (white = 99.5th pct. of the {ref}, gamma 1/2.2)"]
    if has_truth:
        lines.append("difference colours clipped at its 99th pct.")
    width = int(fig.get_figwidth() * 15)  # characters per line at 8.5 pt
    fig.suptitle("\n".join(textwrap.fill(t, width) for t in lines), fontsize=8.5)
    fig.tight_layout()
    p.save(fig, path, quantise=False)
    p.summary["sphere"] = rows


# --------------------------------------------------------------------------
# Driver


FIGURES = [("inplane", figure_inplane), ("polar", figure_polar), ("residuals", figure_residuals),
           ("sphere", figure_sphere)]


def default_hshfit():
    for b in ("build", "build-pic"):
        path = os.path.join(ROOT, b, "fitter", "hshfit")
        if os.access(path, os.X_OK):
            return path
    return os.path.join(ROOT, "build", "fitter", "hshfit")


def plot(args):
    """Renders every figure into a temporary directory, then moves them into
    args.out. Returns the summary dict."""
    if not os.access(args.hshfit, os.X_OK):
        raise ToolError(f"{args.hshfit}: no hshfit binary there (build it, or pass --hshfit PATH)")
    if os.path.exists(args.out) and not os.path.isdir(args.out):
        raise ToolError(f"{args.out}: exists and is not a directory")
    work = tempfile.mkdtemp(prefix="plot_model-")
    try:
        p = Plotter(args, Hshfit(args.hshfit, work), work)
        names = []
        for name, fn in FIGURES:
            fname = f"{args.prefix}{name}.png"
            fn(p, os.path.join(work, fname))
            names.append(fname)
        sname = f"{args.prefix}summary.json"
        with open(os.path.join(work, sname), "w") as f:
            json.dump(p.summary, f, indent=1)
        names.append(sname)
        os.makedirs(args.out, exist_ok=True)
        for n in names:
            tmp = os.path.join(args.out, f".{n}.tmp")
            shutil.copyfile(os.path.join(work, n), tmp)
            os.replace(tmp, os.path.join(args.out, n))
        p.summary["files"] = [os.path.join(args.out, n) for n in names]
        return p.summary
    finally:
        shutil.rmtree(work, ignore_errors=True)


def light_pair(s):
    try:
        a, b = (float(v) for v in s.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{s}': expected ANGLE,AZIMUTH in degrees")
    if not 0 <= a < 90:
        raise argparse.ArgumentTypeError(f"'{s}': the light's angle from the view axis must be in [0, 90)")
    return a, b


def degree_list(s):
    try:
        return [float(v) for v in s.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{s}': expected comma-separated degrees")


def parser():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("model", nargs="?", help="model file (hshfit fit)")
    ap.add_argument("data", nargs="?", help="measurement file the model was fitted to (any format hshfit reads)")
    ap.add_argument("-o", "--out", help="output directory")
    ap.add_argument("--hshfit", default=os.environ.get("HSHFIT") or default_hshfit(), help="hshfit binary")
    ap.add_argument("--channel", help="channel to draw (default: the model's first)")
    ap.add_argument("--truth", default="auto", choices=["auto", "none", "data", *analytic.DEFAULTS])
    for k in PARAMETER_FLAGS:
        ap.add_argument("--" + k.replace("_", "-"), dest=k, type=float, help=f"truth parameter {k}")
    ap.add_argument("--light-deg", type=light_pair, action="append",
                    help="light angle from the view axis and screen azimuth, degrees (repeatable; "
                         "default 35,135 and 70,160)")
    ap.add_argument("--incidences-deg", type=degree_list, help="incidences to draw, degrees")
    ap.add_argument("--plane-tol-deg", type=float, default=5.0, help="in-plane tolerance (default 5)")
    ap.add_argument("--prefix", default="", help="prefix of the output file names")
    ap.add_argument("--quick", action="store_true", help="low resolution (tests)")
    ap.add_argument("--log", action="store_true", help="logarithmic BRDF axis in the in-plane plots")
    ap.add_argument("--check", action="store_true", help="self-test into OUTDIR (see tools/plot_model_check.py)")
    ap.add_argument("--docs", action="store_true", help="regenerate docs/figures/pictures_* and docs/PICTURES.md")
    return ap


def main(argv=None):
    ap = parser()
    args = ap.parse_args(argv)
    if not args.light_deg:
        args.light_deg = [(35.0, 135.0), (70.0, 160.0)]
    try:
        if args.check:
            if not args.out:
                ap.error("--check needs -o OUTDIR")
            import plot_model_check
            return plot_model_check.run(args)
        if args.docs:
            import plot_model_docs
            return plot_model_docs.run(args)
        if not args.model or not args.data or not args.out:
            ap.error("needs MODEL DATA -o OUTDIR (or --check / --docs)")
        s = plot(args)
        print(f"plot_model: {s['basis']} order {s['order']} vs {s['data']} (channel {s['channel']}): "
              f"rel_rms {100 * s['rel_rms']:.3g} %; wrote {', '.join(s['files'])}")
        return 0
    except ToolError as e:
        print(f"plot_model: {e}", file=sys.stderr)
        return 1
    except (OSError, ValueError, KeyError) as e:  # unreadable or malformed input files
        print(f"plot_model: {type(e).__name__}: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/python3
"""Maps of a texel-models file (docs/TEXELS.md): what each texel's model says.

  tools/plot_texels.py MODELS.h5 -o OUTDIR [--hshfit PATH] [--channel C] [--peak-deg A]

Writes into OUTDIR (all or nothing: rendered in a temporary directory first):
  texels.png   maps over the texels (image rows of the file's width, or one
               strip when it has none): samples per texel, training rel_rms,
               the model's f at the specular pair (theta_i = theta_o = A,
               phi_o = phi_i + 180 deg; default A = 30), its directional
               albedo at normal incidence (Gauss-Legendre 16 in cos theta_o x
               32 azimuths) and, when the texels were fitted with the
               physical checks, their lowest f and largest albedo; failed
               texels are blank;
  texels.json  the numbers behind the maps, per texel.
Model values are the basis functions from `hshfit basis` at the query pairs
times each texel's coefficients (all texels in one product); for target
brdf-coscos divided by cos theta_i cos theta_o (clamped at 1e-6, as hshfit
does). Bad input: one line on stderr, exit status 1, nothing written.
"""
import argparse
import json
import math
import os
import shutil
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import h5py  # noqa: E402
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from plot_hshfit_io import Hshfit, ToolError, _text, _texts  # noqa: E402

N_MU, N_PHI = 16, 32  # albedo quadrature: Gauss-Legendre in cos theta_o, uniform azimuths


def read_texel_models(path):
    if not os.path.isfile(path):
        raise ToolError(f"{path}: no such file")
    try:
        with h5py.File(path, "r") as f:
            if _text(f.attrs.get("format", "")) != "hsh-texel-models":
                raise ToolError(f"{path}: attribute format is '{_text(f.attrs.get('format', ''))}', expected "
                                "'hsh-texel-models' (from hshfit-mpi texels)")
            m = {"basis": _text(f.attrs["basis"]), "order": int(f.attrs["order"]),
                 "target": _text(f.attrs.get("target", "brdf")), "channels": _texts(f.attrs["channels"]),
                 "index": f["/model/index"][()], "coefficients": f["/texels/coefficients"][()],
                 "ok": f["/texels/ok"][()].astype(bool), "n_samples": f["/texels/n_samples"][()],
                 "train_rel_rms": f["/texels/train_rel_rms"][()],
                 "width": int(f["/texels"].attrs.get("width", 0))}
            for name in ("min_value", "albedo_max"):  # the physical checks, when fitted with them
                m[name] = f[f"/texels/{name}"][()] if f"/texels/{name}" in f else None
    except (OSError, KeyError) as e:
        raise ToolError(f"{path}: not a readable texel-models file ({e})")
    return m


def query_pairs(peak_deg):
    """Row 0: the specular pair; then the albedo quadrature at normal incidence
    (weights w with sum w f = int f cos theta_o d omega_o)."""
    mu, wmu = np.polynomial.legendre.leggauss(N_MU)
    mu, wmu = 0.5 * (mu + 1), 0.5 * wmu  # on [0, 1]
    phi = 2 * math.pi * (np.arange(N_PHI) + 0.5) / N_PHI
    mm, pp = np.meshgrid(mu, phi, indexing="ij")
    w = (wmu[:, None] * mm * (2 * math.pi / N_PHI)).ravel()
    a = math.radians(peak_deg)
    theta_i = np.concatenate([[a], np.zeros(mm.size)])
    phi_i = np.zeros(mm.size + 1)
    theta_o = np.concatenate([[a], np.arccos(mm.ravel())])
    phi_o = np.concatenate([[math.pi], pp.ravel()])
    return theta_i, phi_i, theta_o, phi_o, w


def evaluate(hshfit, m, channel, pairs, workdir):
    """f of every texel's model at the pairs: [n_pairs, T]."""
    theta_i, phi_i, theta_o, phi_o = pairs
    csv = os.path.join(workdir, "pairs.csv")
    np.savetxt(csv, np.column_stack(pairs), delimiter=",", header="theta_i,phi_i,theta_o,phi_o", comments="")
    out = os.path.join(workdir, "basis.csv")
    hshfit.run("basis", csv, "--basis", m["basis"], "--order", m["order"], "-o", out)
    with open(out) as f:
        header = f.readline().strip().split(",")
    values = np.loadtxt(out, delimiter=",", skiprows=1, ndmin=2)
    column = {h: k for k, h in enumerate(header)}
    try:
        cols = [column[f"{n}:{mm}:{p}:{q}"] for n, mm, p, q in m["index"]]
    except KeyError as e:
        raise ToolError(f"model function {e} is not in hshfit basis' output for {m['basis']} order {m['order']}")
    k, nc = len(m["index"]), len(m["channels"])
    c = m["channels"].index(channel)
    coef = m["coefficients"].reshape(-1, k, nc)[:, :, c]  # T x K
    f = values[:, cols] @ coef.T
    if m["target"] == "brdf-coscos":
        f /= np.maximum(np.cos(theta_i) * np.cos(theta_o), 1e-6)[:, None]
    return f


def as_image(v, width):
    if width <= 0:
        return v[None, :]
    return v.reshape(-1, width)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("models")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--hshfit", default=os.path.join(os.path.dirname(__file__), "..", "build", "fitter", "hshfit"))
    ap.add_argument("--channel")
    ap.add_argument("--peak-deg", type=float, default=30.0)
    a = ap.parse_args()
    try:
        m = read_texel_models(a.models)
        channel = a.channel or m["channels"][0]
        if channel not in m["channels"]:
            raise ToolError(f"{a.models}: no channel '{channel}' (channels: {', '.join(m['channels'])})")
        if not 0 <= a.peak_deg < 90:
            raise ToolError(f"--peak-deg {a.peak_deg}: must be in [0, 90)")
        parent = os.path.dirname(os.path.abspath(a.output))
        with tempfile.TemporaryDirectory(dir=parent) as tmp:
            work = os.path.join(tmp, "work")
            os.makedirs(work)
            *pairs, w = query_pairs(a.peak_deg)
            f = evaluate(Hshfit(a.hshfit, work), m, channel, pairs, work)
            ok = m["ok"]
            peak = np.where(ok, f[0], np.nan)
            albedo = np.where(ok, w @ f[1:], np.nan)
            c = m["channels"].index(channel)
            rel = np.where(ok, m["train_rel_rms"][:, c], np.nan)
            maps = [("samples per texel", m["n_samples"].astype(float), "viridis"),
                    (f"train rel_rms ({channel})", rel, "magma"),
                    (f"f at theta_i = theta_o = {a.peak_deg:g} deg, specular (sr^-1)", peak, "inferno"),
                    ("albedo at normal incidence", albedo, "cividis")]
            if m["min_value"] is not None and np.isfinite(m["min_value"][ok]).any():
                maps += [("lowest f over the check grid (sr^-1; < 0: negative lobe)",
                          np.where(ok, m["min_value"], np.nan), "coolwarm"),
                         ("largest directional albedo (> 1: not passive)", np.where(ok, m["albedo_max"], np.nan),
                          "cividis")]
            cols = len(maps) // 2
            fig, axes = plt.subplots(2, cols, figsize=(5 * cols, 8 if m["width"] > 0 else 4))
            for ax, (title, v, cmap) in zip(axes.ravel(), maps):
                im = ax.imshow(as_image(v, m["width"]), cmap=cmap, aspect="auto" if m["width"] <= 0 else "equal",
                               interpolation="nearest")
                ax.set_title(title, fontsize=9)
                ax.set_xlabel("texel x" if m["width"] > 0 else "texel")
                if m["width"] > 0:
                    ax.set_ylabel("texel y")
                fig.colorbar(im, ax=ax, shrink=0.8)
            fig.suptitle(f"{os.path.basename(a.models)}: {len(ok)} texels ({int((~ok).sum())} not fitted), "
                         f"{m['basis']} order {m['order']}", fontsize=10)
            fig.tight_layout()
            out_dir = os.path.join(tmp, "out")
            os.makedirs(out_dir)
            fig.savefig(os.path.join(out_dir, "texels.png"), dpi=100)
            plt.close(fig)
            summary = {"models": a.models, "channel": channel, "basis": m["basis"], "order": m["order"],
                       "n_texels": len(ok), "n_failed": int((~ok).sum()), "width": m["width"],
                       "peak_deg": a.peak_deg,
                       "specular_f": [None if math.isnan(x) else float(x) for x in peak],
                       "albedo_normal": [None if math.isnan(x) else float(x) for x in albedo],
                       "train_rel_rms": [None if math.isnan(x) else float(x) for x in rel],
                       "n_samples": [int(x) for x in m["n_samples"]]}
            with open(os.path.join(out_dir, "texels.json"), "w") as g:
                json.dump(summary, g, indent=1)
            os.makedirs(a.output, exist_ok=True)
            for name in ("texels.png", "texels.json"):
                shutil.move(os.path.join(out_dir, name), os.path.join(a.output, name))
        print(f"wrote {a.output}/texels.png and texels.json ({len(ok)} texels)")
    except ToolError as e:
        sys.exit(f"plot_texels: error: {e}")


if __name__ == "__main__":
    main()

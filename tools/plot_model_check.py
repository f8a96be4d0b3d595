"""Self-test of tools/plot_model.py (`tools/plot_model.py --check -o OUTDIR`,
run by ctest as tools.plot_model_quick): everything it makes goes under
OUTDIR (a build directory), never docs/.

1. The numpy analytic BRDFs (tools/plot_analytic_brdf.py) against
   `hshfit synth` samples (noise 0) of every model, uniform and gonio
   sampling: max relative difference <= 1e-12.
1b. The renderer's local frames (orthonormal, T = Y x N as documented).
2. An in-span model: Oren-Nayar sigma = 0 (Lambert) fitted at isotropic-hsh
   order 0 is the truth itself, so the rendered sphere of the model equals the
   truth's to 1e-6 and the residuals at the samples vanish.
3. A Cook-Torrance fit at low order (six incidences): every figure renders, the in-plane
   panels find samples, the errors are finite and moderate; the same with the
   nearest-sample truth.
4. Every PNG is a valid, non-blank image.
5. Bad input (missing file, non-HDF5 model, model given as data, unknown
   channel): exit status 1, one line on stderr, no output directory.
"""
import json
import os
import subprocess
import sys

import h5py
import numpy as np

import plot_analytic_brdf as analytic
import plot_model

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
# Both sides evaluate the same double-precision formulas; they differ only in
# libm rounding and operation order (a few ulp, amplified at most ~1e2 by
# exp(-tan^2 t_h / m^2) near grazing), far below 1e-12.
TRUTH_TOL = 1e-12
# The order-0 fit of a constant BRDF reproduces it to rounding (~1e-15
# relative); 1e-6 leaves room for the CSV round trip (17 digits) and the
# tone-map division and still catches any frame or cosine error (>= 1e-3).
IN_SPAN_TOL = 1e-6


class Checker:
    def __init__(self):
        self.passed = self.failed = 0

    def expect(self, ok, name, detail=""):
        print(f"check {name}: {'ok' if ok else 'FAILED'}{' (' + detail + ')' if detail else ''}")
        if ok:
            self.passed += 1
        else:
            self.failed += 1


def _run(cmd):
    r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(map(str, cmd))} failed: {r.stderr.strip()}")
    return r.stdout


def _valid_png(path):
    import matplotlib.image as mpimg

    with open(path, "rb") as f:
        if f.read(8) != PNG_SIGNATURE:
            return False, "no PNG signature"
    img = mpimg.imread(path)
    ok = img.ndim == 3 and img.shape[0] > 20 and img.shape[1] > 20 and float(img[..., :3].std()) > 0.01
    return ok, f"{img.shape[1]}x{img.shape[0]}, {os.path.getsize(path)} bytes"


def check_truth(c, h, out):
    cases = [
        ("cook-torrance", {}, ["--samples", 3000]),
        ("cook-torrance", {"m": 0.12, "rho_s": 0.8, "rho_d": 0.15, "n_ior": 1.7}, ["--samples", 3000]),
        ("cook-torrance", {}, ["--sampling", "gonio", "--n-theta-o", 9, "--n-phi-o", 12]),
        ("oren-nayar", {"sigma": 0.5, "rho": 0.9}, ["--samples", 3000]),
        ("oren-nayar", {"sigma": 0.0}, ["--sampling", "gonio", "--n-theta-o", 9, "--n-phi-o", 12]),
        ("cook-torrance-aniso", {"m_x": 0.15, "m_y": 0.45, "phi_a": 0.7}, ["--samples", 3000]),
    ]
    for k, (model, given, sampling) in enumerate(cases):
        path = os.path.join(out, f"truth-{k}.h5")
        flags = [x for name, v in given.items() for x in ("--" + name.replace("_", "-"), v)]
        _run([h, "synth", "-o", path, "--model", model, *flags, *sampling, "--seed", 7])
        with h5py.File(path, "r") as f:
            s = f["samples"]
            ti, pi_, to, po = (s[n][...] for n in ("theta_i", "phi_i", "theta_o", "phi_o"))
            ref = s["value"][:, 0]
        mine = analytic.evaluate(model, analytic.parameters(model, given), ti, pi_, to, po)
        rel = float(np.max(np.abs(mine - ref) / np.abs(ref)))
        c.expect(rel <= TRUTH_TOL, f"numpy {model} {given or 'defaults'} vs hshfit synth ({len(ref)} pairs)",
                 f"max rel diff {rel:.2e}")
        os.remove(path)


def check_renderer(c):
    """The sphere's local frames (tools/plot_sphere.py) are orthonormal and as
    documented: cos theta_i = N . L, cos theta_o = N . V, u_i . u_o = L . V in
    local coordinates, and T = screen right at the centre pixel."""
    import plot_sphere as sphere

    size = 33  # odd: one pixel centre at the middle of the image
    for a, b in [(35.0, 135.0), (70.0, 160.0), (10.0, -40.0)]:
        g = sphere.sphere_directions(size, np.radians(a), np.radians(b))
        cc = (np.arange(size) + 0.5) / size * 2 - 1
        x, y = np.meshgrid(cc, -cc)
        x, y = x[g["lit"]], y[g["lit"]]
        n = np.stack([x, y, np.sqrt(1 - x * x - y * y)], axis=1)
        light = np.array([np.sin(np.radians(a)) * np.cos(np.radians(b)),
                          np.sin(np.radians(a)) * np.sin(np.radians(b)), np.cos(np.radians(a))])
        ti, pi_, to, po = g["theta_i"], g["phi_i"], g["theta_o"], g["phi_o"]
        dot = np.sin(ti) * np.sin(to) * np.cos(po - pi_) + np.cos(ti) * np.cos(to)
        err = max(np.max(np.abs(np.cos(ti) - n @ light)), np.max(np.abs(np.cos(to) - n[:, 2])),
                  np.max(np.abs(dot - light[2])))
        # Each is a handful of double-precision operations on unit vectors:
        # 1e-12 is ~1e4 ulp, and a wrong frame would miss by O(1).
        c.expect(err <= 1e-12, f"renderer frames, light {a:g},{b:g}", f"max error {err:.1e}")
    for b, want in [(0.0, 0.0), (90.0, np.pi / 2)]:
        g = sphere.sphere_directions(size, np.radians(60), np.radians(b))
        centre = np.zeros((size, size), bool)
        centre[size // 2, size // 2] = True
        got = float(g["phi_i"][centre[g["lit"]]][0])
        c.expect(abs(got - want) <= 1e-12, f"tangent T = screen right at the centre (light azimuth {b:g})",
                 f"phi_i {got:.3g}")


def _plot(h, model, data, out, *extra):
    args = plot_model.parser().parse_args([model, data, "-o", out, "--hshfit", h, "--quick", *extra])
    args.light_deg = args.light_deg or [(35.0, 135.0), (70.0, 160.0)]
    return plot_model.plot(args)


def check_pngs(c, summary):
    for f in summary["files"]:
        if f.endswith(".png"):
            ok, detail = _valid_png(f)
            c.expect(ok, f"valid PNG {os.path.basename(f)}", detail)


def check_in_span(c, h, out):
    data, model = os.path.join(out, "lambert.h5"), os.path.join(out, "lambert-model.h5")
    _run([h, "synth", "-o", data, "--model", "oren-nayar", "--sigma", 0, "--rho", 0.8, "--sampling", "gonio",
          "--theta-i-deg", "0,30,60", "--n-theta-o", 6, "--n-phi-o", 12])
    _run([h, "fit", data, "-o", model, "--basis", "isotropic-hsh", "--order", 0, "--quiet"])
    s = _plot(h, model, data, os.path.join(out, "lambert"))
    c.expect(s["truth"].startswith("oren-nayar("), "truth read from the synth source attribute", s["truth"])
    c.expect(s["rel_rms"] <= IN_SPAN_TOL, "order-0 fit of Lambert: residuals vanish", f"rel_rms {s['rel_rms']:.2e}")
    for row in s["sphere"]:
        d = max(row["max_abs_diff_over_white"], row["rel_l2"])
        c.expect(d <= IN_SPAN_TOL, f"sphere model = truth, light {row['light_deg']}", f"max diff {d:.2e}")
    check_pngs(c, s)
    # The same truth given explicitly, and no truth at all.
    s = _plot(h, model, data, os.path.join(out, "lambert"), "--truth", "oren-nayar", "--sigma", "0", "--rho", "0.8",
              "--prefix", "explicit_")
    d = max(max(r["max_abs_diff_over_white"], r["rel_l2"]) for r in s["sphere"])
    c.expect(d <= IN_SPAN_TOL, "explicit --truth oren-nayar --sigma 0 --rho 0.8: sphere model = truth", f"{d:.2e}")
    s = _plot(h, model, data, os.path.join(out, "lambert"), "--truth", "none", "--prefix", "none_")
    c.expect(s["truth"] == "none" and all("rel_l2" not in r for r in s["sphere"]), "--truth none: model only",
             s["truth"])
    check_pngs(c, s)


def check_cook_torrance(c, h, out):
    data, model = os.path.join(out, "ct.h5"), os.path.join(out, "ct-model.h5")
    # Six incidences (0, 15, ..., 75 degrees): order 4 is then of full rank
    # (with three it is rank deficient and explodes between them).
    _run([h, "synth", "-o", data, "--model", "cook-torrance", "--sampling", "gonio", "--n-theta-o", 9,
          "--n-phi-o", 18, "--noise", 0.01, "--with-sigma", "--seed", 2])
    _run([h, "fit", data, "-o", model, "--basis", "isotropic-hsh", "--order", 4, "--quiet"])
    s = _plot(h, model, data, os.path.join(out, "ct"))
    c.expect(len(s["inplane_samples"]) == 6 and min(s["inplane_samples"]) > 0,
             "six incidences, samples in every plane", str(s["inplane_samples"]))
    # An order-4 fit of this lobe misses by a few to tens of percent; 0.5
    # catches a broken pipeline (wrong channel, frame or units) without
    # pinning the fit's accuracy, which docs/FITTER.md reports.
    c.expect(0 < s["rel_rms"] < 0.5, "order-4 Cook-Torrance rel_rms moderate", f"{s['rel_rms']:.3g}")
    for row in s["sphere"]:
        c.expect(0 < row["rel_l2"] < 0.5, f"sphere vs analytic truth, light {row['light_deg']}",
                 f"rel_l2 {row['rel_l2']:.3g}")
    check_pngs(c, s)
    s = _plot(h, model, data, os.path.join(out, "ct"), "--truth", "data", "--prefix", "nearest_")
    # Nearest samples of a 6-incidence, 9 x 18 grid are a coarse picture of the BRDF:
    # only require a finite, order-one difference.
    for row in s["sphere"]:
        c.expect(0 < row["rel_l2"] < 1, f"sphere vs nearest samples, light {row['light_deg']}",
                 f"rel_l2 {row['rel_l2']:.3g}")
    check_pngs(c, s)
    return data, model


def check_bad_input(c, h, out, data, model):
    tool = os.path.join(os.path.dirname(os.path.abspath(__file__)), "plot_model.py")
    text = os.path.join(out, "not-hdf5.txt")
    with open(text, "w") as f:
        f.write("theta_i,phi_i\n")
    cases = [("missing model", [os.path.join(out, "absent.h5"), data]),
             ("non-HDF5 model", [text, data]),
             ("model given as data", [model, model]),
             ("unknown channel", [model, data, "--channel", "nope"])]
    for k, (name, a) in enumerate(cases):
        dest = os.path.join(out, f"bad-{k}")
        r = subprocess.run([sys.executable, tool, *a, "-o", dest, "--hshfit", h, "--quick"], capture_output=True,
                           text=True)
        lines = r.stderr.strip().splitlines()
        ok = r.returncode == 1 and len(lines) == 1 and lines[0].startswith("plot_model: ") and not os.path.exists(dest)
        c.expect(ok, f"bad input: {name}", lines[0] if lines else f"exit {r.returncode}, no message")


def run(args):
    out = os.path.abspath(args.out)
    os.makedirs(out, exist_ok=True)
    h = args.hshfit
    if not os.access(h, os.X_OK):
        print(f"plot_model: {h}: no hshfit binary there", file=sys.stderr)
        return 1
    c = Checker()
    check_truth(c, h, out)
    check_renderer(c)
    check_in_span(c, h, out)
    data, model = check_cook_torrance(c, h, out)
    check_bad_input(c, h, out, data, model)
    with open(os.path.join(out, "check.json"), "w") as f:
        json.dump({"passed": c.passed, "failed": c.failed}, f)
    print(f"{c.passed} passed, {c.failed} failed")
    return 0 if c.failed == 0 else 1

"""The plotting tool's interface to `hshfit`: measurement files of query
directions (CONVENTIONS 6), `hshfit eval` runs and their CSV predictions, and
the attributes of model and measurement files.

Model values always come from `hshfit eval MODEL QUERY.h5 -o PRED.csv
--channel C` (fitter/cli/cmd_eval.cpp): the CSV holds theta_i, phi_i,
theta_o, phi_o, then per channel C_pred (BRDF values, whatever the fitted
target), C_se (standard error of the prediction, only when the model has a
covariance) and C_measured (the file's values converted to BRDF).
"""
import os
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hshtools import cli  # noqa: E402
from hshtools.cli import ToolError  # noqa: E402,F401  (re-exported for the plotting tools)


def _text(v):
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.ndarray) and v.shape == ():
        return _text(v[()])
    return str(v)


def _texts(v):
    return [_text(x) for x in np.atleast_1d(v)]


def read_model_attributes(path):
    """Root attributes of a model file (format hsh-model), as text/numbers."""
    if not os.path.isfile(path):
        raise ToolError(f"{path}: no such file")
    try:
        with h5py.File(path, "r") as f:
            a = dict(f.attrs)
            has_cov = "model/covariance" in f
    except OSError as e:
        raise ToolError(f"{path}: not a readable HDF5 file ({e})")
    if _text(a.get("format", "")) != "hsh-model":
        raise ToolError(f"{path}: attribute format is '{_text(a.get('format', ''))}', expected 'hsh-model' "
                        "(a model file from hshfit fit)")
    return {"basis": _text(a.get("basis", "?")), "order": int(a.get("order", -1)),
            "target": _text(a.get("target", "brdf")), "channels": _texts(a.get("channels", [])),
            "lambda": float(a.get("lambda", 0.0)), "has_covariance": has_cov}


def read_measurement_source(path):
    """The source attribute of an HDF5 measurement file ('' for other files)."""
    try:
        with h5py.File(path, "r") as f:
            return _text(f.attrs.get("source", ""))
    except OSError:
        return ""


def write_query(path, theta_i, phi_i, theta_o, phi_o, channel):
    """A measurement file with the query pairs and a dummy value column (1.0:
    eval reports errors against it, which the tool ignores)."""
    n = len(theta_i)
    with h5py.File(path, "w") as f:
        f.attrs["format"] = np.bytes_("hsh-measurements")
        f.attrs["format_version"] = np.int32(1)
        f.attrs["quantity"] = np.bytes_("brdf")
        f.attrs["source"] = np.bytes_("tools/plot_model.py query directions")
        g = f.create_group("samples")
        for name, v in (("theta_i", theta_i), ("phi_i", phi_i), ("theta_o", theta_o), ("phi_o", phi_o)):
            g.create_dataset(name, data=np.asarray(v, dtype=np.float64))
        d = g.create_dataset("value", data=np.ones((n, 1)))
        d.attrs["channels"] = np.array([channel.encode()], dtype=f"S{max(1, len(channel.encode()))}")


class Hshfit(cli.Hshfit):
    """hshtools' client with the plotting tools' queries."""

    def __init__(self, binary, workdir):
        super().__init__(binary, workdir)
        self.n_queries = 0

    def eval_file(self, model, data, channel):
        """Predictions at the samples of `data` (any format hshfit reads):
        dict of arrays theta_i, phi_i, theta_o, phi_o, pred, se (or None), measured."""
        out = os.path.join(self.workdir, f"pred-{self.n_queries}.csv")
        self.n_queries += 1
        self.run("eval", model, data, "-o", out, "--channel", channel)
        return read_predictions(out, channel)

    def eval_pairs(self, model, channel, theta_i, phi_i, theta_o, phi_o):
        """Predictions (pred, se or None) at arbitrary direction pairs."""
        q = os.path.join(self.workdir, f"query-{self.n_queries}.h5")
        write_query(q, theta_i, phi_i, theta_o, phi_o, channel)
        p = self.eval_file(model, q, channel)
        return p["pred"], p["se"]


def read_predictions(path, channel):
    with open(path) as f:
        header = f.readline().strip().split(",")
    table = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    col = {h: k for k, h in enumerate(header)}

    def get(name):
        return table[:, col[name]] if name in col else None

    if f"{channel}_pred" not in col:
        raise ToolError(f"{path}: no column {channel}_pred in hshfit eval's output")
    return {"theta_i": get("theta_i"), "phi_i": get("phi_i"), "theta_o": get("theta_o"),
            "phi_o": get("phi_o"), "pred": get(f"{channel}_pred"), "se": get(f"{channel}_se"),
            "measured": get(f"{channel}_measured")}

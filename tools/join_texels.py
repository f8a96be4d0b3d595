#!/usr/bin/python3
"""Join measurement files, one per texel, into one texel set (docs/TEXELS.md).

    tools/join_texels.py TEXEL0.h5 TEXEL1.h5 ... -o SET.h5 [--width W]

Texel t is the t-th input file. The inputs must share channels, quantity and
the presence and shape of /samples/sigma; the set's samples are the inputs'
rows in order, and /texels/offsets marks where each texel starts. The output
is written to a temporary name and renamed on success; an existing output
is never replaced by a partial file, and an input is never overwritten.
Reads and writes with h5py (Debian python3-h5py).
"""
import argparse
import os
import sys

import h5py
import numpy as np

ANGLES = ("theta_i", "phi_i", "theta_o", "phi_o")


def text(v):
    """An HDF5 string attribute (fixed-length bytes as hshfit writes them) as str."""
    return v.decode() if isinstance(v, bytes) else str(v)


def fixed(s):
    """str -> fixed-length bytes, the string type hshfit reads and writes."""
    return np.bytes_(s.encode())


def fail(msg):
    sys.exit(f"join_texels: error: {msg}")


def read(path):
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        fail(f"{path}: cannot open as HDF5 ({e})")
    with f:
        if text(f.attrs.get("format", b"")) != "hsh-measurements":
            fail(f"{path}: attribute format: not hsh-measurements")
        if "texels" in f:
            fail(f"{path}: already a texel set (has /texels)")
        try:
            d = {k: f[f"/samples/{k}"][()] for k in ANGLES + ("value",)}
            d["channels"] = [text(c) for c in f["/samples/value"].attrs["channels"]]
            d["sigma"] = f["/samples/sigma"][()] if "/samples/sigma" in f else None
            d["quantity"] = text(f.attrs["quantity"])
            d["source"] = text(f.attrs.get("source", b""))
        except KeyError as e:
            fail(f"{path}: missing {e}")
    return d


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("inputs", nargs="+")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--width", type=int, default=0, help="texels per image row (0: not an image)")
    a = ap.parse_args()
    if any(os.path.abspath(a.output) == os.path.abspath(i) for i in a.inputs):
        fail(f"{a.output}: refusing to overwrite an input file")
    if a.width < 0 or (a.width and len(a.inputs) % a.width):
        fail(f"--width {a.width} must divide the number of texels ({len(a.inputs)})")
    parts = [read(p) for p in a.inputs]
    first = parts[0]
    for p, d in zip(a.inputs, parts):
        sig = None if d["sigma"] is None else d["sigma"].shape[1:]
        sig0 = None if first["sigma"] is None else first["sigma"].shape[1:]
        if d["channels"] != first["channels"] or d["quantity"] != first["quantity"] or sig != sig0:
            fail(f"{p}: channels, quantity or sigma differ from {a.inputs[0]}'s")
    offsets = np.concatenate([[0], np.cumsum([len(d["theta_i"]) for d in parts])])
    if offsets[-1] > 2**31 - 1:
        fail("more than 2^31 - 1 samples: the int32 offsets cannot index them")
    tmp = f"{a.output}.tmp.{os.getpid()}"
    try:
        with h5py.File(tmp, "w") as g:
            g.attrs["format"] = fixed("hsh-measurements")
            g.attrs["format_version"] = np.int32(1)
            g.attrs["quantity"] = fixed(first["quantity"])
            g.attrs["source"] = fixed(f"tools/join_texels.py of {len(parts)} files; texel 0: {first['source']}")
            for k in ANGLES + ("value",):
                g[f"/samples/{k}"] = np.concatenate([d[k] for d in parts])
            g["/samples/value"].attrs["channels"] = np.array([c.encode() for c in first["channels"]])
            if first["sigma"] is not None:
                g["/samples/sigma"] = np.concatenate([d["sigma"] for d in parts])
            g["/texels/offsets"] = offsets.astype(np.int32)
            g["/texels"].attrs["width"] = np.int32(a.width)
        os.replace(tmp, a.output)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
    print(f"wrote {len(parts)} texels, {offsets[-1]} samples to {a.output}")


if __name__ == "__main__":
    main()

"""The tools' one client of the `hshfit` command line (CONVENTIONS 7)."""
import json
import os
import subprocess


class ToolError(Exception):
    """Bad input or a failed hshfit run: one line for the user, exit status 1."""


def build_path(build, *parts):
    """BUILD/parts..., BUILD relative to the repository root unless absolute."""
    from .constants import ROOT

    base = build if os.path.isabs(build) else os.path.join(ROOT, build)
    return os.path.join(base, *parts)


class Hshfit:
    """Runs one hshfit binary; a failure raises ToolError naming the
    subcommand, with hshfit's last stderr line (its one-line error message,
    which names the file and place, CONVENTIONS 7)."""

    def __init__(self, binary, workdir=None):
        self.binary = binary
        self.workdir = workdir

    def check_executable(self):
        if not os.access(self.binary, os.X_OK):
            raise ToolError(f"no {self.binary} (build the hshfit target, or pass --build / --hshfit)")

    def run(self, *args):
        """stdout of `hshfit ARGS...` (arguments converted with str)."""
        r = subprocess.run([self.binary, *map(str, args)], capture_output=True, text=True)
        if r.returncode != 0:
            lines = [ln for ln in r.stderr.strip().splitlines() if ln.strip()]
            msg = lines[-1] if lines else f"exit status {r.returncode}"
            raise ToolError(f"hshfit {args[0]} failed: {msg}")
        return r.stdout

    def json(self, *args):
        """`hshfit ARGS... --json` parsed."""
        return json.loads(self.run(*args, "--json"))

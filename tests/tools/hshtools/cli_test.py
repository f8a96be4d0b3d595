"""pytest of tools/hshtools/cli.py with stand-in executables."""
import os
import stat
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "..", "tools"))
from hshtools.cli import Hshfit, ToolError, build_path  # noqa: E402
from hshtools.constants import ROOT  # noqa: E402


def script(tmp_path, body):
    p = tmp_path / "fake-hshfit"
    p.write_text("#!/bin/sh\n" + body + "\n")
    p.chmod(p.stat().st_mode | stat.S_IEXEC)
    return str(p)


def test_run_and_json(tmp_path):
    h = Hshfit(script(tmp_path, 'echo "{\\"args\\": \\"$*\\"}"'))
    assert h.json("info", "x.h5", 3) == {"args": "info x.h5 3 --json"}


def test_failure_names_the_command_and_last_stderr_line(tmp_path):
    h = Hshfit(script(tmp_path, 'echo "progress" >&2; echo "hshfit: x.h5: row 3: NaN" >&2; exit 1'))
    with pytest.raises(ToolError) as e:
        h.run("fit", "x.h5")
    assert str(e.value) == "hshfit fit failed: hshfit: x.h5: row 3: NaN"


def test_missing_binary():
    with pytest.raises(ToolError):
        Hshfit("/nonexistent/hshfit").check_executable()


def test_build_path():
    assert build_path("build", "fitter", "hshfit") == os.path.join(ROOT, "build", "fitter", "hshfit")
    assert build_path("/b", "x") == "/b/x"

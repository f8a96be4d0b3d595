"""Constants the tools share; each is the value CONVENTIONS.md states."""
import math
import os

# The repository root (tools/hshtools/ is two levels below it).
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DOCS = os.path.join(ROOT, "docs")

# Real measurement data (a sibling of the repository, never copied into it;
# scripts skip what is absent with a note).
SHARED_DATA = os.path.normpath(os.path.join(ROOT, "..", "shared", "data"))
PTFE_CSV = os.path.join(SHARED_DATA, "ptfe-nist", "PTFE.data.csv")

# Grazing incidence: theta_i > 7 pi / 18 (70 degrees), CONVENTIONS 4.
GRAZING_THETA_I = 7 * math.pi / 18
GRAZING_DEG = 70.0

# The tools score fits at theta_i, theta_o <= 80 degrees: the analytic BRDFs
# are not square-integrable, so errors over the last 10 degrees are dominated
# by the few samples nearest the horizon (README, docs/FITTER.md).
SCORE_MAX_THETA_DEG = 80.0

# The interpreter the ctests and docs name (Debian's, which has numpy, scipy,
# matplotlib, h5py and pytest from tools/setup.sh).
PYTHON = "/usr/bin/python3"

"""Shared pieces of the Python tools in tools/ (STYLE 18): one client of the
hshfit command line (cli), one report writer (report) and one set of
constants (constants). Scripts import it as `from hshtools import ...` after
putting tools/ on sys.path (each script's own directory, so `python3
tools/X.py` works from anywhere)."""

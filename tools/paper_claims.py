"""The claims table of docs/PAPER.md (issue 20): one row per claim of the seed
paper, each a verdict computed from numbers tools/paper_study.py measured.

Every verdict is a function of numbers only (no I/O), so tests can feed it
numbers where the claim fails (tests/tools/paper_claims_test.py). Verdicts:
"supported", "partly" (with the conditions under which it holds), "not
supported", "not testable" (with the reason). A verdict is judged against
what the paper states; where the report adds a criterion of its own (a tie
band, a threshold, what "low orders" means) the row says so under "ours".

Residuals are slice residuals 1 - e_N (smaller is better) or captured
energies E_N (larger is better), as defined in CONVENTIONS 5 and on the page.
"""
import math
from dataclasses import dataclass, field

import numpy as np

SUPPORTED, PARTLY, NOT_SUPPORTED, NOT_TESTABLE = "supported", "partly", "not supported", "not testable"
VERDICTS = (SUPPORTED, PARTLY, NOT_SUPPORTED, NOT_TESTABLE)

# Ours: two slice residuals tie when they differ by less than 1 % of the
# larger, or by less than 1e-5 absolute (twice the largest change of an
# averaged e_N under quadrature doubling, 5e-6 on the full run): below that
# the comparison is decided by the quadrature, not by the bases.
TIE_REL = 0.01
TIE_ABS = 1e-5
# Ours: two captured energies tie within 2e-4 relative (twice the largest
# relative change of E_N under quadrature doubling, 1e-4 on the full run).
E_TIE_REL = 2e-4
# Ours: "low orders" are N <= 4 (25 HSH functions on the hemisphere).
LOW_ORDER = 4
# Ours: "most of the energy" = mean slice fraction e_4 >= 0.99.
MOST_ENERGY = 0.99
# Ours: "insignificant" = a spread over sigma of 1 - e_N below 1 % of the
# slice energy (absolute 0.01).
INSIGNIFICANT = 0.01


@dataclass
class Claim:
    where: str  # the paper's figure as issue 20 cites it, or "text" (the prose)
    claim: str  # the claim in a sentence
    test: str  # what was measured
    numbers: str  # what the measurement gave
    verdict: str  # one of VERDICTS
    conditions: str = ""  # for "partly": where it holds; "not testable": why
    ours: str = ""  # criteria the report adds (labelled as ours)
    key: str = ""  # short name for cross references

    def __post_init__(self):
        assert self.verdict in VERDICTS, self.verdict


# --------------------------------------------------------------- comparisons
def compare(h, z, smaller_better=True, tie_rel=TIE_REL, tie_abs=TIE_ABS):
    """'hsh', 'zernike' or 'tie' for one HSH value against one Zernike value."""
    if abs(h - z) <= max(tie_rel * max(abs(h), abs(z)), tie_abs):
        return "tie"
    return "hsh" if (h < z) == smaller_better else "zernike"


@dataclass
class Tally:
    """Outcomes of HSH-against-Zernike comparisons, by group and case."""
    rows: list = field(default_factory=list)  # (group, case, order, outcome)

    def add(self, group, case, order, outcome):
        self.rows.append((group, case, order, outcome))

    def count(self, outcome, group=None):
        return sum(1 for g, _, _, o in self.rows if o == outcome and (group is None or g == group))

    def total(self, group=None):
        return sum(1 for g, *_ in self.rows if group is None or g == group)

    def groups(self):
        return list(dict.fromkeys(g for g, *_ in self.rows))

    def where(self, outcome, group):
        """{case: [orders]} where `outcome` happened in `group`."""
        out = {}
        for g, c, n, o in self.rows:
            if g == group and o == outcome:
                out.setdefault(c, []).append(n)
        return out


def ranges(orders):
    """[1, 2, 3, 5, 7, 8] -> '1-3, 5, 7-8'."""
    s = sorted(set(orders))
    parts, start = [], None
    for k, v in enumerate(s):
        if start is None:
            start = v
        if k + 1 == len(s) or s[k + 1] != v + 1:
            parts.append(f"{start}" if start == v else f"{start}-{v}")
            start = None
    return ", ".join(parts)


def _cases(where, limit=4):
    items = [f"{c} (N {ranges(n)})" for c, n in where.items()]
    return ", ".join(items[:limit]) + (f" and {len(items) - limit} more" if len(items) > limit else "")


def tally_summary(t):
    """One clause per group: 'group: HSH better a/n, ties b (at ...)'."""
    parts = []
    for g in t.groups():
        w, ti, n = t.count("hsh", g), t.count("tie", g), t.total(g)
        s = f"{g}: HSH better {w}/{n}"
        if ti:
            s += f", tie {ti}"
        if 0 < w < n:
            s += f" (at {_cases(t.where('hsh', g))})"
        elif ti and w == 0:
            s += f" (ties at {_cases(t.where('tie', g))})"
        parts.append(s)
    return "; ".join(parts)


def comparison_verdict(t, hsh_claimed_better=True):
    """(verdict, conditions) of "HSH is better than Zernike" (or, with
    hsh_claimed_better=False, "HSH is not better"): supported when the
    claimed outcome holds in every comparison, not supported when in none,
    partly otherwise, with the groups where it holds."""
    n = t.total()
    if n == 0:
        return NOT_TESTABLE, "no comparisons in this run"
    if hsh_claimed_better:
        good = [g for g in t.groups() if t.count("hsh", g) > 0]
        k = t.count("hsh")
    else:
        good = [g for g in t.groups() if t.count("hsh", g) < t.total(g)]
        k = n - t.count("hsh")
    if k == n:
        return SUPPORTED, ""
    if k == 0:
        return NOT_SUPPORTED, ""
    if hsh_claimed_better:
        cond = "holds for " + "; ".join(f"{g}: {_cases(t.where('hsh', g))}" for g in good)
    else:
        cond = "fails for " + "; ".join(f"{g}: {_cases(t.where('hsh', g))}" for g in t.groups()
                                         if t.count("hsh", g) > 0)
    return PARTLY, cond


def trend_verdict(series, increasing):
    """Each series: (label, [values along the sweep]). Supported when every
    series moves the stated way at every step (no tie band: the paper's
    figures show a trend), not supported when none does, else partly."""
    ok = [lab for lab, v in series if all((b >= a) if increasing else (b <= a) for a, b in zip(v, v[1:]))]
    if len(ok) == len(series):
        return SUPPORTED, ""
    if not ok:
        return NOT_SUPPORTED, ""
    return PARTLY, "monotone only for " + ", ".join(ok)


def threshold_verdict(items, limit, above=True):
    """items: (label, value). Supported when every value is on the stated
    side of the limit, not supported when none is, else partly."""
    ok = [lab for lab, v in items if (v >= limit if above else v < limit)]
    if len(ok) == len(items):
        return SUPPORTED, ""
    if not ok:
        return NOT_SUPPORTED, ""
    return PARTLY, "holds for " + ", ".join(ok)


# -------------------------------------------------------- study-data helpers
class StudyData:
    """Access to paper_study's JSON (tools/study/paper_study.cpp)."""

    def __init__(self, S):
        self.S = S
        self.brdfs = S["brdfs"]
        self.NH, self.NZ = S["orders"]["hsh"], S["orders"]["zernike"]
        c = S["counts"]
        self.slice_h, self.slice_z = c["slice_hsh"], c["slice_zer"]
        self.iso_h, self.iso_z = c["iso_hsh"], c["iso_zer"]

    def group(self, g):
        return [b for b in self.brdfs if b["group"] == g]

    def zer_res_at_count(self, b, part, k):
        """Zernike slice residual interpolated (log-log) to k functions."""
        r = [max(1 - v, 1e-16) for v in b[f"e_zer_{part}"]]
        return float(np.exp(np.interp(math.log(k), np.log(self.slice_z), np.log(r))))

    def zer_E_at_count(self, b, k):
        return float(np.exp(np.interp(math.log(k), np.log(self.iso_z), np.log(b["E_zer"]))))

    def count_orders(self):
        """HSH orders N >= 1 whose (N+1)^2 lies within Zernike's counts."""
        return [n for n in range(1, self.NH + 1) if self.slice_h[n] <= self.slice_z[-1]]

    def iso_count_orders(self):
        return [n for n in range(1, self.NH + 1) if self.iso_z[0] <= self.iso_h[n] <= self.iso_z[-1]]


def family_of(b):
    """(group label, case label) of a BRDF for the split tallies; None for
    the cases every basis represents exactly (Lambert: sigma 0, rho_s 0)."""
    g, p = b["group"], b["params"]
    if g == "oren-nayar":
        return None if p["sigma"] == 0 else ("Oren-Nayar", f"sigma {p['sigma']:g}")
    if p.get("rho_s", 1) == 0:
        return None
    if g in ("skin", "skin-means"):
        return ("Cook-Torrance skin draws and means", b["name"])
    if g == "sharp":
        return ("the Fig. 3/4 lobe (m 0.125, rho_s 0.458)", "the lobe")
    if g == "sweep-m":
        return ("m sweep (rho_s 0.3753)", f"m {p['m']:g}")
    if g == "sweep-rho_s":
        return ("rho_s sweep (m 0.3032)", f"rho_s {p['rho_s']:g}")
    if g == "sweep-rho_s-sharp":
        return ("rho_s sweep (m 0.125)", f"rho_s {p['rho_s']:g}")
    return (g, b["name"])


def slice_tally(d, part, equal, groups=None, orders=None):
    """HSH against Zernike slice residuals at `part` ('ng'/'g') incidence,
    at equal order (equal='order') or equal numbers of functions ('count')."""
    t = Tally()
    for b in d.brdfs:
        fam = family_of(b)
        if fam is None or (groups is not None and b["group"] not in groups):
            continue
        if equal == "order":
            ns = orders or range(1, min(d.NH, d.NZ) + 1)
            for n in ns:
                t.add(*fam, n, compare(1 - b[f"e_hsh_{part}"][n], 1 - b[f"e_zer_{part}"][n]))
        else:
            for n in orders or d.count_orders():
                t.add(*fam, n, compare(1 - b[f"e_hsh_{part}"][n], d.zer_res_at_count(b, part, d.slice_h[n])))
    return t


def energy_tally(d, equal, groups=None):
    """E(HSH) against E(Zernike) (larger is better) at equal order or count."""
    t = Tally()
    for b in d.brdfs:
        fam = family_of(b)
        if fam is None or (groups is not None and b["group"] not in groups):
            continue
        if equal == "order":
            for n in range(1, min(d.NH, d.NZ) + 1):
                t.add(*fam, n, compare(b["E_hsh"][n], b["E_zer"][n], False, E_TIE_REL, 0))
        else:
            for n in d.iso_count_orders():
                t.add(*fam, n, compare(b["E_hsh"][n], d.zer_E_at_count(b, d.iso_h[n]), False, E_TIE_REL, 0))
    return t


def merge(*tallies):
    t = Tally()
    for x in tallies:
        t.rows += x.rows
    return t


def relabel(t, suffix):
    out = Tally()
    out.rows = [(f"{g}, {suffix}", c, n, o) for g, c, n, o in t.rows]
    return out


# ---------------------------------------------------------------- the claims
def claim_compact(d):
    t = merge(relabel(slice_tally(d, "ng", "count"), "slices"), relabel(energy_tally(d, "count"), "E_N"))
    v, cond = comparison_verdict(t)
    return Claim("text", "HSH represent BRDFs more compactly than Zernike: a better approximation "
                 "with the same number of coefficients (at non-grazing incidence).",
                 "Non-grazing slice residual 1 - e_N at HSH order N against Zernike interpolated to (N+1)^2 "
                 "functions; captured energy E at equal numbers K of 4D coefficients.",
                 tally_summary(t), v, cond, f"ties: within {100 * TIE_REL:g} % or {TIE_ABS:g} (slices), "
                 f"{E_TIE_REL:g} relative (E_N)", key="compact")


def claim_grazing_not_better(d):
    t = slice_tally(d, "g", "count")
    v, cond = comparison_verdict(t, hsh_claimed_better=False)
    return Claim("text", "HSH are not better than Zernike at grazing incidence.",
                 "Grazing (theta_i > 70 deg) slice residual at equal numbers of functions.",
                 tally_summary(t), v, cond, f"ties within {100 * TIE_REL:g} % or {TIE_ABS:g}", key="grazing-hsh")


def _energy_margin(d, groups):
    """Largest relative lead of Zernike's E_N over HSH's at equal order."""
    m = 0.0
    for b in d.brdfs:
        if family_of(b) is None or b["group"] not in groups:
            continue
        for n in range(1, min(d.NH, d.NZ) + 1):
            m = max(m, b["E_zer"][n] / b["E_hsh"][n] - 1)
    return m


def claim_fig2b(d):
    t_on = energy_tally(d, "order", groups=("oren-nayar",))
    t_ct = energy_tally(d, "order", groups=("skin", "skin-means", "sharp"))
    v, cond = comparison_verdict(t_on)
    num = (f"{tally_summary(t_on)}; Zernike's largest lead {100 * _energy_margin(d, ('oren-nayar',)):.2f} %. "
           f"Not pooled with Cook-Torrance, where {tally_summary(t_ct)}")
    return Claim("Fig. 2b", "At equal order HSH capture more of the Oren-Nayar BRDF's energy than Zernike.",
                 "Captured energy E_N(isotropic-hsh) against E_N(zernike-iso) at every order N >= 1, "
                 "Oren-Nayar sigma 0.25-1 (Cook-Torrance shown apart).",
                 num, v, cond, f"ties: within {E_TIE_REL:g} relative", key="fig2b")


def claim_low_orders(d):
    items = []
    for lab, groups in (("Oren-Nayar", ("oren-nayar",)), ("Cook-Torrance skin", ("skin",)), ("the lobe", ("sharp",))):
        bs = [b for b in d.brdfs if b["group"] in groups and family_of(b) is not None]
        if not bs:
            continue
        for part, pn in (("ng", "non-grazing"), ("g", "grazing")):
            items.append((f"{lab} {pn}", float(np.mean([b[f"e_hsh_{part}"][min(4, d.NH)] for b in bs]))))
    v, cond = threshold_verdict(items, MOST_ENERGY)
    return Claim("text", "Most of the energy is captured at low orders.",
                 "Mean HSH slice fraction e_4 (25 functions), non-grazing and grazing.",
                 ", ".join(f"{lab} {x:.4f}" for lab, x in items), v, cond,
                 f"the paper gives no threshold; ours: mean e_4 >= {MOST_ENERGY}", key="low-orders")


def _sweep(d, g, p, key, n):
    bs = sorted((b for b in d.group(g) if family_of(b) is not None), key=lambda b: b["params"][p])
    return [b["params"][p] for b in bs], [1 - b[key][n] for b in bs]


def _orders(d):
    return [o for o in (2, 4, 8) if o <= d.NH]


def claim_roughness(d):
    if not d.group("sweep-m"):
        return Claim("Fig. 5", "Smoother (less rough) surfaces need more coefficients.", "m sweep", "-",
                     NOT_TESTABLE, "the sweeps are not run in this configuration (--quick)", key="fig5")
    series, ends = [], []
    for part, pn in (("ng", "non-grazing"), ("g", "grazing")):
        for n in _orders(d):
            x, r = _sweep(d, "sweep-m", "m", f"e_hsh_{part}", n)
            series.append((f"HSH {n} {pn}", r))
            ends.append(f"HSH {n} {pn} {100 * r[0]:.3g} % (m {x[0]:g}) to {100 * r[-1]:.3g} % (m {x[-1]:g})")
    v, cond = trend_verdict(series, increasing=False)
    return Claim("Fig. 5", "Smoother (less rough) surfaces need more coefficients.",
                 "HSH slice residual at fixed order along m = 0.05-0.6 (rho_s 0.3753).",
                 "; ".join(ends), v, cond, "", key="fig5")


def claim_specular(d):
    if not d.group("sweep-rho_s"):
        return Claim("Fig. 6", "More specular surfaces need more coefficients.", "rho_s sweeps", "-",
                     NOT_TESTABLE, "the sweeps are not run in this configuration (--quick)", key="fig6")
    series, ends = [], []
    for g, lab in (("sweep-rho_s", "m 0.3032"), ("sweep-rho_s-sharp", "m 0.125")):
        for part, pn in (("ng", "non-grazing"), ("g", "grazing")):
            for n in _orders(d):
                x, r = _sweep(d, g, "rho_s", f"e_hsh_{part}", n)
                series.append((f"{lab} HSH {n} {pn}", r))
            ends.append(f"{lab} {pn}: HSH {_orders(d)[-1]} {100 * r[0]:.3g} % (rho_s {x[0]:g}) to "
                        f"{100 * r[-1]:.3g} % (rho_s {x[-1]:g})")
    v, cond = trend_verdict(series, increasing=True)
    return Claim("Fig. 6", "More specular surfaces need more coefficients.",
                 "HSH slice residual at fixed orders 2, 4, 8 along rho_s = 0.1-1 (m 0.3032 and m 0.125).",
                 "; ".join(ends), v, cond, "", key="fig6")


def claim_fig6_low_orders(d):
    groups = ("sweep-rho_s", "sweep-rho_s-sharp")
    if not d.group("sweep-rho_s"):
        return Claim("Fig. 6", "HSH capture more than Zernike at low orders.", "rho_s sweeps", "-",
                     NOT_TESTABLE, "the sweeps are not run in this configuration (--quick)", key="fig6-low")
    lo = list(range(1, min(LOW_ORDER, d.NH) + 1))
    t = merge(relabel(slice_tally(d, "ng", "order", groups, lo), "non-grazing"),
              relabel(slice_tally(d, "g", "order", groups, lo), "grazing"))
    tc = merge(relabel(slice_tally(d, "ng", "count", groups, [n for n in lo if n in d.count_orders()]),
                       "non-grazing"))
    v, cond = comparison_verdict(t)
    return Claim("Fig. 6", "HSH capture more than Zernike at low orders (the specular-reflectivity sweep).",
                 f"Slice fractions at equal order N = 1-{lo[-1]} along both rho_s sweeps, non-grazing and grazing "
                 "(equal numbers of functions shown for comparison).",
                 f"equal order: {tally_summary(t)}. Equal numbers of functions, non-grazing: {tally_summary(tc)}",
                 v, cond, f"low orders: N <= {LOW_ORDER}; ties within {100 * TIE_REL:g} % or {TIE_ABS:g}", key="fig6-low")


def _log_spread(v):
    v = [x for x in v if x > 0]
    return math.log10(max(v) / min(v))


def claim_sensitivity(d):
    if not d.group("sweep-m"):
        return Claim("Figs. 5-6", "Zernike is more sensitive to m and rho_s than HSH.", "sweeps", "-",
                     NOT_TESTABLE, "the sweeps are not run in this configuration (--quick)", key="sensitivity")
    t = Tally()
    nums = []
    for g, p, lab in (("sweep-m", "m", "m sweep"), ("sweep-rho_s", "rho_s", "rho_s sweep (m 0.3032)"),
                      ("sweep-rho_s-sharp", "rho_s", "rho_s sweep (m 0.125)")):
        bs = sorted((b for b in d.group(g) if family_of(b) is not None), key=lambda b: b["params"][p])
        for part, pn in (("ng", "non-grazing"), ("g", "grazing")):
            for n in _orders(d):
                sh = _log_spread([1 - b[f"e_hsh_{part}"][n] for b in bs])
                sz = _log_spread([d.zer_res_at_count(b, part, d.slice_h[n]) for b in bs])
                # "Zernike more sensitive" is the claim: record it as the
                # outcome 'hsh' (the claimed one) when Zernike's spread is larger.
                t.add(f"{lab} {pn}", f"HSH {n}", n, "hsh" if sz > sh else "zernike")
                if n == _orders(d)[-1]:
                    nums.append(f"{lab} {pn}, {d.slice_h[n]} functions: HSH {sh:.2f}, Zernike {sz:.2f} decades")
    v, cond = comparison_verdict(t)
    return Claim("Figs. 5-6", "Zernike is more sensitive to the roughness m and the specular reflectivity "
                 "rho_s than HSH.",
                 "Spread of the slice residual along each sweep, log10(max/min) (rho_s = 0 left out), HSH at "
                 "orders 2, 4, 8 against Zernike at the same numbers of functions.",
                 "; ".join(nums), v, cond.replace("holds for", "Zernike's spread larger for"),
                 "sensitivity measured as the decades spanned by the residual along the sweep", key="sensitivity")


def claim_fig3(S, d):
    f3 = S["fig3"]
    nmax = min(16, d.NH, d.NZ)
    t = Tally()
    for n in range(1, nmax + 1):
        t.add("the Fig. 3 slice, equal order", "the slice", n, compare(1 - f3["e_hsh"][n], 1 - f3["e_zer"][n]))
    tc = Tally()
    for n in range(1, nmax + 1):
        k = d.slice_h[n]
        if k <= d.slice_z[min(len(f3["e_zer"]) - 1, len(d.slice_z) - 1)]:
            rz = float(np.exp(np.interp(math.log(k), np.log(d.slice_z[:len(f3["e_zer"])]),
                                        np.log([max(1 - v, 1e-16) for v in f3["e_zer"]]))))
            tc.add("equal numbers of functions", "the slice", n, compare(1 - f3["e_hsh"][n], rz))
    v, cond = comparison_verdict(t)
    low = [n for n in range(1, min(LOW_ORDER, nmax) + 1)]
    return Claim("Fig. 3", "HSH fit the sharp lobe (theta_i 60 deg, rho_s 0.458, m 0.125) better than Zernike "
                 "at low orders.",
                 f"Slice fraction of the Fig. 3 slice at equal order N = 1-{nmax} (the paper compares orders); "
                 "equal numbers of functions shown for comparison.",
                 f"{tally_summary(t)} (e.g. N = {low[-1]}: HSH {f3['e_hsh'][low[-1]]:.4f}, Zernike "
                 f"{f3['e_zer'][low[-1]]:.4f}); {tally_summary(tc)}",
                 v, cond, f"ties within {100 * TIE_REL:g} % or {TIE_ABS:g}", key="fig3")


def claim_fig4(d):
    groups = ("sharp",)
    t = merge(relabel(slice_tally(d, "ng", "order", groups), "non-grazing"),
              relabel(slice_tally(d, "g", "order", groups), "grazing"))
    v, cond = comparison_verdict(t)
    return Claim("Fig. 4", "For the sharp lobe HSH approximate better than Zernike at equal order.",
                 "Incidence-averaged slice residual of the lobe (rho_s 0.458, m 0.125) at equal order N >= 1, "
                 "non-grazing and grazing.",
                 tally_summary(t), v, cond, f"ties within {100 * TIE_REL:g} % or {TIE_ABS:g}", key="fig4")


def claim_oren_nayar_6(d):
    bs = [b for b in d.group("oren-nayar") if b["params"]["sigma"] > 0]
    items, nums = [], []
    for part, pn in (("ng", "non-grazing"), ("g", "grazing")):
        spread = lambda n: max(1 - b[f"e_hsh_{part}"][n] for b in bs) - min(1 - b[f"e_hsh_{part}"][n] for b in bs)
        s6 = max(spread(n) for n in range(min(6, d.NH), d.NH + 1))
        items.append((pn, s6))
        nums.append(f"{pn}: spread over sigma of 1 - e_N, N = 0: {100 * spread(0):.3g} %, largest for N >= 6: "
                    f"{100 * s6:.3g} %")
    v, cond = threshold_verdict(items, INSIGNIFICANT, above=False)
    return Claim("text (Oren-Nayar)", "Beyond order N = 6 the roughness sigma no longer matters significantly "
                 "(read here: the HSH slice fraction no longer depends noticeably on sigma).",
                 f"Spread of the HSH slice residual over sigma = 0.25-1 at N = 0 and at N = 6-{d.NH}.",
                 "; ".join(nums), v, cond, f"insignificant: a spread below {100 * INSIGNIFICANT:g} % of the slice energy",
                 key="on6")


def claim_grazing_degrades(d):
    bs = [b for b in d.brdfs if family_of(b) is not None and b["group"] in ("oren-nayar", "skin", "skin-means", "sharp")]
    n = min(4, d.NH)
    ratio = [(b["name"], (1 - b["e_hsh_g"][n]) / max(1 - b["e_hsh_ng"][n], 1e-16)) for b in bs]
    rz = [(1 - b["e_zer_g"][n]) / max(1 - b["e_zer_ng"][n], 1e-16) for b in bs]
    v, cond = threshold_verdict([(lab, min(r, z)) for (lab, r), z in zip(ratio, rz)], 1.0)
    rs = [r for _, r in ratio]
    return Claim("limitations", "Both bases degrade at grazing incidence.",
                 f"Grazing / non-grazing slice residual at order {n}, HSH and Zernike, every Oren-Nayar and "
                 "Cook-Torrance BRDF.",
                 f"HSH ratio median {np.median(rs):.1f} (range {min(rs):.1f}-{max(rs):.1f}); Zernike median "
                 f"{np.median(rz):.1f} (range {min(rz):.1f}-{max(rz):.1f})", v, cond, "", key="grazing-degrades")


def halfdiff_verdict(rows, max_k=120):
    """(verdict, conditions, numbers) of "halfdiff-hsh is more accurate than the
    standard families at the same size", per case: the largest halfdiff-hsh
    model with <= max_k coefficients against the best standard model (any
    family, either target) with at most as many, at non-grazing and grazing
    incidence separately. rows: {case: [dict(family, order, k, target, ng, g)]}."""
    won, nums = [], []
    for case, rr in rows.items():
        hd = [r for r in rr if r["family"] == "halfdiff-hsh" and r["k"] <= max_k]
        if not hd:
            continue
        h = max(hd, key=lambda r: r["k"])
        std = [r for r in rr if r["family"] != "halfdiff-hsh" and r["k"] <= h["k"]]
        if not std:
            continue
        parts = []
        for part, pn in (("ng", "non-grazing"), ("g", "grazing")):
            best = min(std, key=lambda r: r[part])
            ok = h[part] < best[part]
            won.append((f"{case} {pn}", ok))
            parts.append(f"{pn} {100 * h[part]:.3g} % against {100 * best[part]:.3g} % ({best['family']} "
                         f"{best['order']}, {best['k']}, target {best.get('target', 'brdf-coscos')})")
        nums.append(f"{case}: halfdiff-hsh {h['order']} ({h['k']}) " + ", ".join(parts))
    if not won:
        return NOT_TESTABLE, "no half/difference fits in this run", ""
    ok = [lab for lab, w in won if w]
    v = SUPPORTED if len(ok) == len(won) else (NOT_SUPPORTED if not ok else PARTLY)
    return v, ("holds for " + ", ".join(ok)) if v == PARTLY else "", "; ".join(nums)


def claim_halfdiff(halfdiff):
    v, cond, num = halfdiff_verdict(halfdiff)
    return Claim("future work", "Half/difference coordinates would fix the specular and grazing cases.",
                 "Fit error (rel_rms of f, fresh samples, theta <= 80 deg) of halfdiff-hsh with <= 120 "
                 "coefficients against the best isotropic-hsh or zernike-iso model of at most its size, each "
                 "standard family fitted on both targets (f and f cos cos) so that it is scored on its better one.",
                 num, v, cond, "the size limit (120 coefficients) is ours", key="halfdiff")


def claim_cost(cost):
    if not cost:
        return Claim("text", "HSH are cheaper to evaluate than Zernike.", "basis_bench", "not measured in this run",
                     NOT_TESTABLE, "basis_bench was not run (no --basis-bench, or --quick without it)", key="cost")
    v, cond, num = evaluation_cost_verdict(cost)
    return Claim("text", "HSH are cheaper to evaluate than Zernike.",
                 "basis_bench (Google Benchmark, one thread, median of repetitions): design-matrix rows per second "
                 "of isotropic-hsh against zernike-iso and helmholtz-hsh against zernike-aniso at orders 4, 8, 16 "
                 "(equal order), and function values per second (rows/s x functions: equal numbers of functions).",
                 num, v, cond, "", key="cost")


def evaluation_cost_verdict(cost):
    """cost: list of dict(family, order, size, rows_per_s). Compares each HSH
    family with its Zernike counterpart at equal order by rows/s and by
    function values/s (rows/s x size). Returns (verdict, conditions, numbers)."""
    pairs = (("isotropic-hsh", "zernike-iso"), ("helmholtz-hsh", "zernike-aniso"))
    by = {(c["family"], c["order"]): c for c in cost}
    t = Tally()
    nums = []
    for h, z in pairs:
        for n in sorted({o for f, o in by if f == h}):
            if (z, n) not in by:
                continue
            a, b = by[(h, n)], by[(z, n)]
            t.add("per row (equal order)", f"{h} {n}", n, "hsh" if a["rows_per_s"] > b["rows_per_s"] else "zernike")
            va, vb = a["rows_per_s"] * a["size"], b["rows_per_s"] * b["size"]
            t.add("per function value", f"{h} {n}", n, "hsh" if va > vb else "zernike")
            nums.append(f"{h} / {z} order {n}: {a['rows_per_s']:.3g} / {b['rows_per_s']:.3g} rows/s "
                        f"({a['size']} / {b['size']} functions: {va:.3g} / {vb:.3g} values/s)")
    v, cond = comparison_verdict(t)
    return v, cond, "; ".join(nums)


def filtering_verdict(runs):
    """runs: list of dict(noise, inject, k, k_complement, samples,
    nonrec_fraction, fresh_rel_rms) from fits of a reciprocal basis with the
    complement check. The claim: the reciprocal basis filters non-reciprocal
    content out of measurements. Checked on two kinds of content (criteria
    ours):
    - an injected smooth non-reciprocal part with energy share eps^2: the
      projection should remove at least half of it, and the fresh error
      against the reciprocal truth should rise by less than eps;
    - white relative noise sigma: a reciprocal projection can only remove
      the noise in the complement's span, k_complement / S of sigma^2 in
      expectation; it filters when it removes at least half of that (the
      removed energy is chi-square with k_complement degrees of freedom,
      relative spread sqrt(2 / k_complement): 19 % at 56, the full run's).
    Returns (verdict, conditions, numbers)."""
    base = [r for r in runs if r["inject"] == 0 and r["noise"] == 0]
    if not base:
        return NOT_TESTABLE, "no noise-free reference fit", ""
    b0 = base[0]
    checks, nums = [], [f"noise-free: removed {b0['nonrec_fraction']:.2e} of sum y^2 (misfit)"]
    for r in runs:
        if r["inject"] > 0:
            removed = r["nonrec_fraction"] / r["inject"] ** 2
            rise = r["fresh_rel_rms"] - b0["fresh_rel_rms"]
            ok = removed >= 0.5 and rise < r["inject"]
            checks.append((f"an injected non-reciprocal part (eps {r['inject']:g})", ok))
            nums.append(f"injected eps {r['inject']:g}: removed {100 * removed:.0f} % of eps^2, fresh error "
                        f"{100 * r['fresh_rel_rms']:.3g} % (clean {100 * b0['fresh_rel_rms']:.3g} %)")
        elif r["noise"] > 0:
            expected = r["k_complement"] / r["samples"] * r["noise"] ** 2
            removed = r["nonrec_fraction"] - b0["nonrec_fraction"]
            checks.append((f"noise {r['noise']:g}", removed >= 0.5 * expected))
            nums.append(f"noise {r['noise']:g}: removed {removed:.2e} of sum y^2 = {100 * removed / r['noise'] ** 2:.2g} % "
                        f"of the noise energy (in-span expectation {100 * expected / r['noise'] ** 2:.2g} %), fresh "
                        f"error {100 * r['fresh_rel_rms']:.3g} %")
    ok = [lab for lab, w in checks if w]
    v = SUPPORTED if len(ok) == len(checks) else (NOT_SUPPORTED if not ok else PARTLY)
    return v, ("holds for " + ", ".join(ok)) if v == PARTLY else "", "; ".join(nums)


def claim_filtering(recip):
    if not recip:
        return Claim("text", "A reciprocal basis filters non-reciprocal noise out of measurements.", "hshfit fit",
                     "not measured in this run", NOT_TESTABLE, "the reciprocity fits were not run", key="filtering")
    v, cond, num = filtering_verdict(recip["runs"])
    return Claim("text", "A reciprocal basis filters non-reciprocal noise out of measurements.",
                 f"hshfit fit --basis {recip['basis']} --order {recip['order']} on {recip['samples']} uniform "
                 f"samples of {recip.get('brdf', 'Lambert')} with relative noise or an injected non-reciprocal part "
                 "(synth --noise / --nonreciprocal); nonreciprocal_energy_fraction (the energy the reciprocal "
                 "projection removed) and the fresh error against the noise-free truth.",
                 num, v, cond, "filtering = at least half of the injected energy, or of the noise energy in the "
                 "complement's span, removed; the fresh error may rise by less than eps", key="filtering")


def claim_energy_fraction():
    return Claim("eqs. 11-18", "The fraction of a BRDF's 4D energy captured at order N (the values the "
                 "paper plots).", "-", "-", NOT_TESTABLE,
                 "the 4D energy of Oren-Nayar (sigma > 0) and Cook-Torrance is infinite (CONVENTIONS 5), so the "
                 "fraction does not exist; any quadrature value reflects only how close its nodes come to "
                 "grazing. The slice fractions and E_N above are the well-defined forms.", key="energy-fraction")


def build_claims(S, halfdiff, cost=None, recip=None):
    """Every claim row, in the page's order."""
    d = StudyData(S)
    return [claim_compact(d), claim_grazing_not_better(d), claim_fig2b(d), claim_low_orders(d),
            claim_roughness(d), claim_specular(d), claim_fig6_low_orders(d), claim_sensitivity(d),
            claim_fig3(S, d), claim_fig4(d), claim_oren_nayar_6(d), claim_grazing_degrades(d),
            claim_halfdiff(halfdiff), claim_cost(cost), claim_filtering(recip), claim_energy_fraction()]


def _cell(s):
    return s.replace("|", "\\|").replace("\n", " ")


def table_lines(claims):
    """The Markdown claims table."""
    out = ["| # | where | claim | test | numbers | verdict |", "| --- | --- | --- | --- | --- | --- |"]
    for k, c in enumerate(claims, 1):
        v = f"**{c.verdict}**"
        if c.conditions:
            v += f": {c.conditions}"
        if c.ours:
            v += f" (criterion ours: {c.ours})"
        out.append(f"| {k} | {c.where} | {_cell(c.claim)} | {_cell(c.test)} | {_cell(c.numbers)} | {_cell(v)} |")
    return out

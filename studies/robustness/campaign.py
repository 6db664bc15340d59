#!/usr/bin/python3
"""The robustness campaign (issue 14): a seeded corpus of low-thrust transfers over LEO to GEO,
flown by `lotus batch` with each law (qlaw, dag, kluever) on the held and the adaptive scheme, and
an independent checker of the results.

    campaign.py generate --transfers 2000 --seed 14 --out DIR [--first K --count N | --slice N]
    campaign.py check DIR                       # after: lotus batch DIR/corpus.toml --out DIR/batch
    campaign.py run --lotus BUILD/studies/lotus --out DIR [--first K --count N | --slice N]
    campaign.py figure DIR                      # DIR/campaign.png from DIR/check.json
    campaign.py slice --lotus BUILD/studies/lotus --out DIR   # the test suite's 100 cases

Standard library only for generate/check (Debian's /usr/bin/python3); matplotlib for figure.
README.md (this folder) has the corpus's ranges, the time limit, the targets and tolerances, the
checker and the measured results.
"""

import argparse
import csv
import json
import math
import os
import subprocess
import sys

# GGM05S (the "two-body" and "j2" presets of studies/forces/presets.hpp): mu, Re, J2.
MU = 398600.4415
RE = 6378.1363
J2 = 1.082635819196703e-03
G0 = 9.80665
A_MIN, A_MAX = 6678.1363, 42164.0  # 300 km altitude .. GEO
LAWS = ("qlaw", "dag", "kluever")
SCHEMES = ("held", "adaptive")
MASS_KG, ISP_S = 100.0, 3000.0
HELD = {"hold_step_deg": 2.5, "hold_tol": 1e-6}
ADAPTIVE = {"rtol": 1e-10, "atol": 1e-10}
# The targets.
TARGET_CONVERGED = 0.99
TARGET_HELD_VS_ADAPTIVE = 1e-3


class SplitMix64:
    """splitmix64 (Steele, Lea & Flood 2014): the same stream on every platform and Python."""

    def __init__(self, seed):
        self.s = seed & 0xFFFFFFFFFFFFFFFF

    def next(self):
        self.s = (self.s + 0x9E3779B97F4A7C15) & 0xFFFFFFFFFFFFFFFF
        z = self.s
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & 0xFFFFFFFFFFFFFFFF
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & 0xFFFFFFFFFFFFFFFF
        return z ^ (z >> 31)

    def uniform(self, lo, hi):
        return lo + (hi - lo) * ((self.next() >> 11) * (1.0 / 9007199254740992.0))

    def log_uniform(self, lo, hi):
        return math.exp(self.uniform(math.log(lo), math.log(hi)))


def edelbaum_dv(a0, a1, plane_rad):
    """Edelbaum (1961), circular to circular with a plane change at constant acceleration:
    dv = sqrt(v0^2 + v1^2 - 2 v0 v1 cos(pi/2 theta)) (Edelbaum, ARS Journal 31(8), 1961; Kechichian,
    JGCD 20(3), 1997, eq. 31), v = sqrt(mu/a), km/s."""
    v0, v1 = math.sqrt(MU / a0), math.sqrt(MU / a1)
    return math.sqrt(max(0.0, v0 * v0 + v1 * v1 - 2.0 * v0 * v1 * math.cos(0.5 * math.pi * plane_rad)))


def eccentricity_dv(e0, e1, a0, a1):
    """The eccentric part of the estimate: at most de/dt = 2 F sqrt(p/mu) (Petropoulos 2004,
    AIAA 2004-5089, edot_xx), so |de| needs a delta-v of at least |de| sqrt(mu/p) / 2; taken at
    the smaller a (km/s)."""
    a = min(a0, a1)
    e = max(e0, e1)
    p = a * (1.0 - e * e)
    return abs(e1 - e0) * 0.5 * math.sqrt(MU / p)


def plane_angle(i0, i1, draan):
    """Angle between the orbit normals of (i0, raan0) and (i1, raan0 + draan) (spherical cosine)."""
    c = math.cos(i0) * math.cos(i1) + math.sin(i0) * math.sin(i1) * math.cos(draan)
    return math.acos(max(-1.0, min(1.0, c)))


def j2_widening(a, e, i):
    """First-order short-period amplitudes of the osculating a, e, i under J2 (Kozai 1959, AJ 64;
    bounded by their largest terms): da = 3 J2 Re^2 / a (1 + e)^3 / (1 - e^2)^1.5 ... taken as
    3 J2 Re^2 / a (1 + 3 e) (the circular value 3 J2 Re^2 / (2a) (3 sin^2 i / 2 + ...) doubled);
    de = 1.5 J2 (Re/p)^2 (1 + e) ... taken as 3 J2 (Re/p)^2; di = (3/8) J2 (Re/p)^2 sin 2i (1 + 4e/3).
    Twice these (the osculating value swings both ways) are added to the tolerances of J2 cases,
    whose stop is on osculating elements."""
    p = a * (1.0 - e * e)
    da = 3.0 * J2 * RE * RE / a * (1.0 + 3.0 * e)
    de = 3.0 * J2 * (RE / p) ** 2
    di = 0.375 * J2 * (RE / p) ** 2 * abs(math.sin(2.0 * i)) * (1.0 + 4.0 * e / 3.0)
    return 2.0 * da, 2.0 * de, 2.0 * di


def draw_transfer(rng, idx):
    """One transfer of the corpus (all ranges of issue 14)."""
    ratio = rng.log_uniform(0.5, 8.0)
    lo, hi = max(A_MIN, A_MIN / ratio), min(A_MAX, A_MAX / ratio)
    if lo >= hi:  # the ratio does not fit LEO..GEO: clamp it
        ratio = A_MAX / A_MIN if ratio > 1 else A_MIN / A_MAX
        lo = hi = A_MIN if ratio > 1 else A_MAX
    a0 = rng.log_uniform(lo, hi) if hi > lo else lo
    a1 = a0 * ratio

    def draw_e(a):
        e_max = min(0.8, 1.0 - A_MIN / a)
        return rng.uniform(0.0, max(0.0, e_max))

    e0, e1 = draw_e(a0), draw_e(a1)
    di = math.radians(rng.uniform(0.0, 120.0))
    i0 = math.radians(rng.uniform(0.0, 150.0))
    i1 = i0 + di if i0 + di <= math.radians(150.0) else i0 - di
    if i1 < 0.0:
        i1 = -i1
    j2 = rng.uniform(0.0, 1.0) < 0.5
    raan_mode = "free"
    draan = 0.0
    if not j2 and rng.uniform(0.0, 1.0) < 0.5:
        raan_mode = "fixed"
        draan = math.radians(rng.uniform(-60.0, 60.0))
    accel = rng.log_uniform(1e-5, 1e-2)  # m/s^2 at the start
    raan0 = rng.uniform(0.0, 2.0 * math.pi)
    argp0 = rng.uniform(0.0, 2.0 * math.pi)
    ta0 = rng.uniform(0.0, 2.0 * math.pi)
    theta = plane_angle(i0, i1, draan)
    dv = edelbaum_dv(a0, a1, theta) + eccentricity_dv(e0, e1, a0, a1)
    t_min = dv * 1e3 / accel  # s, at the start's acceleration (it only grows as mass is spent)
    t_limit = 3.0 * t_min
    # propellant for the whole time limit at the starting thrust: the tank never decides
    mdot = accel * MASS_KG / (ISP_S * G0)
    dry = max(0.05 * MASS_KG, MASS_KG - 1.05 * mdot * t_limit)
    a_tol, e_tol, i_tol = 1e-3 * a1, 5e-3, math.radians(0.1)
    if j2:
        wa, we, wi = j2_widening(a1, e1, i1)
        a_tol, e_tol, i_tol = a_tol + wa, e_tol + we, i_tol + wi
    return {
        "id": idx, "a0_km": a0, "e0": e0, "i0_deg": math.degrees(i0), "raan0_deg": math.degrees(raan0),
        "argp0_deg": math.degrees(argp0), "ta0_deg": math.degrees(ta0), "a1_km": a1, "e1": e1,
        "i1_deg": math.degrees(i1), "raan_mode": raan_mode,
        "raan1_deg": math.degrees(raan0 + draan) % 360.0, "plane_deg": math.degrees(theta), "j2": j2,
        "accel_m_s2": accel, "thrust_n": accel * MASS_KG, "dry_kg": dry, "edelbaum_dv_km_s": dv,
        "t_min_s": t_min, "t_limit_s": t_limit, "a_tol_km": a_tol, "e_tol": e_tol,
        "i_tol_deg": math.degrees(i_tol), "ratio": ratio,
    }


def corpus(n, seed):
    rng = SplitMix64(seed)
    return [draw_transfer(rng, k) for k in range(n)]


def pick(transfers, first, count, slice_n):
    """first/count: a contiguous part (to run the corpus in pieces); slice_n: the slice_n cheapest
    transfers (by t_limit x the orbit rate, a proxy of segments) in each of slice_n strata of the
    plane change, so the slice spans the ranges."""
    if slice_n:
        def cost(t):
            n0 = math.sqrt(MU / min(t["a0_km"], t["a1_km"]) ** 3)
            return t["t_limit_s"] * n0
        strata = {}
        for t in transfers:
            key = (int(min(t["plane_deg"], 119.999) // 30), t["j2"], t["raan_mode"])
            strata.setdefault(key, []).append(t)
        for v in strata.values():
            v.sort(key=cost)
        out, level = [], 0
        while len(out) < slice_n and level < len(transfers):
            for key in sorted(strata):
                if level < len(strata[key]) and len(out) < slice_n:
                    out.append(strata[key][level])
            level += 1
        return sorted(out, key=lambda t: t["id"])
    return transfers[first:first + count] if count else transfers[first:]


def law_table(t, law):
    i1 = math.radians(t["i1_deg"])
    raan1 = math.radians(t["raan1_deg"]) if t["raan_mode"] == "fixed" else math.radians(t["raan0_deg"])
    if law == "qlaw":
        # MEE target: f + i g = e exp(i (raan + argp)) with the start's argp, h + i k = tan(i/2)
        # exp(i raan); the plane is free (h, k weights 0) when neither i nor the node changes.
        lp = raan1 + math.radians(t["argp0_deg"])
        th = math.tan(0.5 * i1)
        plane = t["plane_deg"] > 1e-9
        tol_hk = 0.5 * math.radians(t["i_tol_deg"])
        return ("[case.qlaw]\n"
                f"target = {{ a_km = {t['a1_km']!r}, f = {t['e1'] * math.cos(lp)!r}, g = {t['e1'] * math.sin(lp)!r}, "
                f"h = {th * math.cos(raan1)!r}, k = {th * math.sin(raan1)!r} }}\n"
                f"weights = {{ a = 1.0, f = 1.0, g = 1.0, h = {1.0 if plane else 0.0}, k = {1.0 if plane else 0.0} }}\n"
                f"tolerances = {{ a_km = {t['a_tol_km']!r}, f = {t['e_tol']!r}, g = {t['e_tol']!r}, "
                f"h = {tol_hk!r}, k = {tol_hk!r} }}\n")
    if law == "dag":
        s = ("[case.dag]\n"
             f"a_km = {{ value = {t['a1_km']!r}, tol = {t['a_tol_km']!r} }}\n"
             f"e = {{ value = {t['e1']!r}, tol = {t['e_tol']!r} }}\n"
             f"i_deg = {{ value = {t['i1_deg']!r}, tol = {t['i_tol_deg']!r} }}\n")
        if t["raan_mode"] == "fixed":
            s += f"raan_deg = {{ value = {t['raan1_deg']!r}, tol = {t['i_tol_deg']!r} }}\n"
            s += 'blend = "efficiency_weighted"\n'
        return s
    return ("[case.kluever]\n"
            f"a_km = {{ value = {t['a1_km']!r}, tol = {t['a_tol_km']!r} }}\n"
            f"e = {{ value = {t['e1']!r}, tol = {t['e_tol']!r} }}\n"
            f"i_deg = {{ value = {t['i1_deg']!r}, tol = {t['i_tol_deg']!r} }}\n")


def case_name(t, law, scheme):
    return f"t{t['id']:05d}-{law}-{scheme}"


def write_corpus(transfers, out_dir, laws=LAWS, schemes=SCHEMES, max_steps=50000000):
    os.makedirs(out_dir, exist_ok=True)
    lines = ["# The robustness campaign's corpus (studies/robustness/campaign.py generate): "
             f"{len(transfers)} transfers x {len(laws)} laws x {len(schemes)} schemes.\n",
             "# Fly: lotus batch corpus.toml --out batch; check: campaign.py check <this folder>.\n\n",
             "[defaults]\n", f"spacecraft = {{ mass_kg = {MASS_KG}, dry_mass_kg = 50.0 }}\n",
             f"altitude_floor_km = 100.0\nmax_steps = {max_steps}\n\n"]
    for t in transfers:
        for law in laws:
            for scheme in schemes:
                lines.append("[[case]]\n")
                lines.append(f'name = "{case_name(t, law, scheme)}"\n')
                lines.append(f'law = "{law}"\nscheme = "{scheme}"\n')
                for k, v in (HELD if scheme == "held" else ADAPTIVE).items():
                    lines.append(f"{k} = {v!r}\n")
                lines.append(f'forces = {{ preset = "{"j2" if t["j2"] else "two-body"}" }}\n')
                lines.append(f"keplerian = {{ a_km = {t['a0_km']!r}, e = {t['e0']!r}, i_deg = {t['i0_deg']!r}, "
                             f"raan_deg = {t['raan0_deg']!r}, argp_deg = {t['argp0_deg']!r}, "
                             f"ta_deg = {t['ta0_deg']!r} }}\n")
                lines.append(f"spacecraft = {{ mass_kg = {MASS_KG}, dry_mass_kg = {t['dry_kg']!r} }}\n")
                lines.append(f"thruster = {{ thrust_n = {t['thrust_n']!r}, isp_s = {ISP_S} }}\n")
                lines.append(f"duration_s = {t['t_limit_s']!r}\n")
                lines.append(law_table(t, law))
                lines.append("\n")
    with open(os.path.join(out_dir, "corpus.toml"), "w") as f:
        f.writelines(lines)
    with open(os.path.join(out_dir, "corpus.json"), "w") as f:
        json.dump({"laws": list(laws), "schemes": list(schemes), "transfers": transfers}, f, indent=1)


# ---- the independent checker ------------------------------------------------------------------
# Elements from the final Cartesian state by this file's own conversion (Vallado, Fundamentals of
# Astrodynamics, 4th ed., Algorithm 9, written here from the vector formulas), not core's.

def rv_to_elements(r, v):
    rx, ry, rz = r
    vx, vy, vz = v
    rn = math.sqrt(rx * rx + ry * ry + rz * rz)
    v2 = vx * vx + vy * vy + vz * vz
    hx, hy, hz = ry * vz - rz * vy, rz * vx - rx * vz, rx * vy - ry * vx
    hn = math.sqrt(hx * hx + hy * hy + hz * hz)
    rv = rx * vx + ry * vy + rz * vz
    ex = ((v2 - MU / rn) * rx - rv * vx) / MU
    ey = ((v2 - MU / rn) * ry - rv * vy) / MU
    ez = ((v2 - MU / rn) * rz - rv * vz) / MU
    e = math.sqrt(ex * ex + ey * ey + ez * ez)
    energy = 0.5 * v2 - MU / rn
    a = -MU / (2.0 * energy) if energy < 0 else float("inf")
    i = math.acos(max(-1.0, min(1.0, hz / hn)))
    raan = math.atan2(hx, -hy) % (2.0 * math.pi)
    # argument of periapsis from the node vector n = z x h and the eccentricity vector
    nx, ny = -hy, hx
    nn = math.hypot(nx, ny)
    if nn > 1e-12 * hn and e > 1e-12:
        argp = math.acos(max(-1.0, min(1.0, (nx * ex + ny * ey) / (nn * e))))
        if ez < 0:
            argp = 2.0 * math.pi - argp
    else:
        argp = math.atan2(ey, ex) % (2.0 * math.pi) if e > 1e-12 else 0.0
    th = math.tan(0.5 * i)
    return {"a": a, "e": e, "i": i, "raan": raan, "argp": argp, "f": e * math.cos(argp + raan),
            "g": e * math.sin(argp + raan), "h": th * math.cos(raan), "k": th * math.sin(raan)}


def wrap_pi(x):
    return (x + math.pi) % (2.0 * math.pi) - math.pi


def inside(t, law, el):
    """Is the final state (elements el) inside the case's target box, by the law's own criterion?
    Returns (ok, the worst ratio |error| / tolerance)."""
    ratios = [abs(el["a"] - t["a1_km"]) / t["a_tol_km"]]
    i1 = math.radians(t["i1_deg"])
    i_tol = math.radians(t["i_tol_deg"])
    raan1 = math.radians(t["raan1_deg"]) if t["raan_mode"] == "fixed" else math.radians(t["raan0_deg"])
    if law == "qlaw":
        lp = raan1 + math.radians(t["argp0_deg"])
        th = math.tan(0.5 * i1)
        ratios += [abs(el["f"] - t["e1"] * math.cos(lp)) / t["e_tol"],
                   abs(el["g"] - t["e1"] * math.sin(lp)) / t["e_tol"]]
        if t["plane_deg"] > 1e-9:
            ratios += [abs(el["h"] - th * math.cos(raan1)) / (0.5 * i_tol),
                       abs(el["k"] - th * math.sin(raan1)) / (0.5 * i_tol)]
    else:
        ratios += [abs(el["e"] - t["e1"]) / t["e_tol"], abs(el["i"] - i1) / i_tol]
        if law == "dag" and t["raan_mode"] == "fixed":
            ratios.append(abs(wrap_pi(el["raan"] - raan1)) / i_tol)
    worst = max(ratios)
    # 1e-6 relative slack: the stop is located to rounding on the other side of the boundary
    return worst <= 1.0 + 1e-6, worst


def region(t):
    return {"a": "raise" if t["ratio"] >= 1 else "lower",
            "plane": f"{int(t['plane_deg'] // 30) * 30}-{int(t['plane_deg'] // 30) * 30 + 30} deg",
            "accel": f"1e{int(math.floor(math.log10(t['accel_m_s2'])))} m/s2",
            "j2": "J2" if t["j2"] else "two-body", "raan": t["raan_mode"],
            "e": "e<0.1" if max(t["e0"], t["e1"]) < 0.1 else "e>=0.1"}


def check(out_dir):
    with open(os.path.join(out_dir, "corpus.json")) as f:
        meta = json.load(f)
    by_id = {t["id"]: t for t in meta["transfers"]}
    rows = {}
    with open(os.path.join(out_dir, "batch", "cases.csv")) as f:
        for row in csv.DictReader(f):
            rows[row["name"]] = row
    per = {}
    false_converged, failures, pairs = [], [], []
    for t in meta["transfers"]:
        for law in meta["laws"]:
            flown = {}
            for scheme in meta["schemes"]:
                name = case_name(t, law, scheme)
                row = rows.get(name)
                key = f"{law}/{scheme}"
                s = per.setdefault(key, {"cases": 0, "converged": 0, "outcomes": {}, "dv_over_edelbaum": []})
                s["cases"] += 1
                status = row["status"] if row else "missing"
                s["outcomes"][status] = s["outcomes"].get(status, 0) + 1
                if status != "converged":
                    failures.append({"case": name, "status": status, "region": region(t)})
                    continue
                r = [float(row[c]) for c in ("x_km", "y_km", "z_km")]
                v = [float(row[c]) for c in ("vx_km_s", "vy_km_s", "vz_km_s")]
                ok, worst = inside(t, law, rv_to_elements(r, v))
                if not ok:
                    false_converged.append({"case": name, "worst_ratio": worst})
                    continue
                s["converged"] += 1
                dv = float(row["dv_m_s"]) * 1e-3
                s["dv_over_edelbaum"].append(dv / t["edelbaum_dv_km_s"])
                flown[scheme] = (float(row["tof_s"]), float(row["mass_kg"]), float(row["propellant_kg"]))
            if "held" in flown and "adaptive" in flown:
                (th, mh, ph), (ta, ma, pa) = flown["held"], flown["adaptive"]
                pairs.append({"transfer": t["id"], "law": law, "tof": th / ta - 1.0, "mass": mh / ma - 1.0,
                              "propellant": ph / pa - 1.0 if pa > 0 else 0.0})
    summary = {"transfers": len(meta["transfers"]), "per_law_scheme": {}, "false_converged": false_converged,
               "failures": failures}
    total = conv = 0
    for key, s in sorted(per.items()):
        d = sorted(s["dv_over_edelbaum"])
        summary["per_law_scheme"][key] = {
            "cases": s["cases"], "converged": s["converged"], "rate": s["converged"] / max(1, s["cases"]),
            "outcomes": s["outcomes"],
            "dv_over_edelbaum_median": d[len(d) // 2] if d else None,
            "dv_over_edelbaum_min": d[0] if d else None, "dv_over_edelbaum_max": d[-1] if d else None}
        total += s["cases"]
        conv += s["converged"]
    worst_tof = max((abs(p["tof"]) for p in pairs), default=0.0)
    worst_mass = max((abs(p["mass"]) for p in pairs), default=0.0)
    over = [p for p in pairs if abs(p["tof"]) > TARGET_HELD_VS_ADAPTIVE or abs(p["mass"]) > TARGET_HELD_VS_ADAPTIVE]
    summary["converged_rate"] = conv / max(1, total)
    summary["held_vs_adaptive"] = {"pairs": len(pairs), "worst_tof": worst_tof, "worst_mass": worst_mass,
                                   "over_0.1%": over}
    fail_regions = {}
    for fl in failures:
        for k, v in fl["region"].items():
            fail_regions.setdefault(k, {}).setdefault(v, 0)
            fail_regions[k][v] += 1
    summary["failures_by_region"] = fail_regions
    summary["targets_met"] = {
        "converged >= 99 %": summary["converged_rate"] >= TARGET_CONVERGED,
        "no false converged": not false_converged,
        "held vs adaptive within 0.1 %": not over,
        "every failure has an outcome": all(f["status"] not in ("missing", "") for f in failures)}
    with open(os.path.join(out_dir, "check.json"), "w") as f:
        json.dump({"summary": summary, "pairs": pairs}, f, indent=1)
    print(f"{total} cases, {conv} converged ({100.0 * conv / max(1, total):.1f} %), "
          f"{len(false_converged)} false converged, held vs adaptive: {len(pairs)} pairs, "
          f"worst tof {100 * worst_tof:.3f} %, worst mass {100 * worst_mass:.3f} %, {len(over)} over 0.1 %")
    for key, s in summary["per_law_scheme"].items():
        print(f"  {key}: {s['converged']}/{s['cases']} converged, outcomes {s['outcomes']}, "
              f"dv/Edelbaum median {s['dv_over_edelbaum_median']}")
    print("  failures by region:", json.dumps(fail_regions))
    print("  targets:", json.dumps(summary["targets_met"]))
    return summary


def figure(out_dir):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    with open(os.path.join(out_dir, "corpus.json")) as f:
        meta = json.load(f)
    with open(os.path.join(out_dir, "check.json")) as f:
        chk = json.load(f)
    rows = {}
    with open(os.path.join(out_dir, "batch", "cases.csv")) as f:
        for row in csv.DictReader(f):
            rows[row["name"]] = row
    false = {c["case"] for c in chk["summary"]["false_converged"]}
    fig, axes = plt.subplots(2, len(meta["laws"]), figsize=(5 * len(meta["laws"]), 9), squeeze=False)
    for j, law in enumerate(meta["laws"]):
        ax, bx = axes[0][j], axes[1][j]
        for t in meta["transfers"]:
            row = rows.get(case_name(t, law, "held"))
            ok = row is not None and row["status"] == "converged" and case_name(t, law, "held") not in false
            x, y = math.log2(t["ratio"]), t["plane_deg"]
            ax.scatter(x, y, c="tab:green" if ok else "tab:red", marker="o" if t["j2"] else "s", s=14)
            if ok:
                r = float(row["dv_m_s"]) * 1e-3 / t["edelbaum_dv_km_s"]
                sc = bx.scatter(x, y, c=[r], cmap="viridis", vmin=0.8, vmax=2.0, s=14,
                                marker="o" if t["j2"] else "s")
        ax.set_title(f"{law} (held): converged (green) / not (red)")
        ax.set_xlabel("log2(a1 / a0)")
        ax.set_ylabel("plane change (deg)")
        bx.set_xlim(ax.get_xlim())
        bx.set_ylim(ax.get_ylim())
        bx.set_title(f"{law} (held): delta-v / Edelbaum estimate")
        bx.set_xlabel("log2(a1 / a0)")
        bx.set_ylabel("plane change (deg)")
        try:
            fig.colorbar(sc, ax=bx)
        except NameError:
            pass
    fig.suptitle("Robustness campaign (circles: J2, squares: two-body)")
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "campaign.png"), dpi=90)
    print("wrote", os.path.join(out_dir, "campaign.png"))


def fly(lotus, out_dir, threads):
    cmd = [lotus, "batch", os.path.join(out_dir, "corpus.toml"), "--out", os.path.join(out_dir, "batch"),
           "--overwrite", "--threads", str(threads)]
    print(" ".join(cmd), flush=True)
    rc = subprocess.run(cmd).returncode
    if rc not in (0, 1):  # 1: some case did not converge (the checker reports which and why)
        sys.exit(f"lotus batch failed with exit code {rc}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("command", choices=["generate", "check", "run", "figure", "slice"])
    ap.add_argument("dir", nargs="?")
    ap.add_argument("--out")
    ap.add_argument("--transfers", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=14)
    ap.add_argument("--first", type=int, default=0)
    ap.add_argument("--count", type=int, default=0)
    ap.add_argument("--slice", type=int, default=0)
    ap.add_argument("--lotus")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--laws", default=",".join(LAWS))
    ap.add_argument("--max-steps", type=int, default=0,
                    help="held segments or adaptive step attempts per case (default 50,000,000; slice 1,000,000)")
    a = ap.parse_args()
    out = a.out or a.dir
    if not out:
        sys.exit("an output folder is needed (--out DIR)")
    laws = tuple(x for x in a.laws.split(",") if x)
    for x in laws:
        if x not in LAWS:
            sys.exit(f"--laws: '{x}' is not a law of the campaign ({', '.join(LAWS)})")
    if a.command in ("generate", "run", "slice"):
        n_slice = 100 // (len(laws) * len(SCHEMES)) + 1 if a.command == "slice" and not a.slice else a.slice
        ts = pick(corpus(a.transfers, a.seed), a.first, a.count, n_slice)
        max_steps = a.max_steps or (1000000 if a.command == "slice" else 50000000)
        write_corpus(ts, out, laws, max_steps=max_steps)
        print(f"{len(ts)} transfers x {len(laws)} laws x {len(SCHEMES)} schemes -> {out}/corpus.toml")
    if a.command in ("run", "slice"):
        if not a.lotus:
            sys.exit("--lotus BIN is needed to fly the corpus")
        fly(a.lotus, out, a.threads)
    if a.command in ("check", "run", "slice"):
        s = check(out)
        if a.command == "slice" and not all(s["targets_met"].values()):
            sys.exit(1)
    if a.command == "figure":
        figure(out)


if __name__ == "__main__":
    main()

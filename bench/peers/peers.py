#!/usr/bin/env python3
"""Helpers of the bench/peers scripts (standard library only).

  peers.py coeffs CONTACTS.json STATE.json OUTDIR        LAMMPS and LIGGGHTS coefficient includes
  peers.py caps R L PREFIX                                 STL end caps (LIGGGHTS)
  peers.py thermo LOG                                      "step value" of the last run's thermo table
  peers.py loop LOG                                        the last run's "Loop time" (s)
  peers.py stats KIND DIR SLICES L OMEGA RHO               bed statistics of a series of states
  peers.py scene STATE.json KEY                           a value of export-state --json (scene or top level)
  peers.py median                                          medians of "key value" lines on stdin
  peers.py perturb DATA OUT ATOM DX                        DATA with atom ATOM moved by DX (m) in x
  peers.py first-step DATA DUMP R L                        grain by grain, drumseg's state (export-state)
                                                           against a LAMMPS dump of the same step, by wall
  peers.py one-grain DATA ATOM OUT [cap]                   ATOM alone (and a large grain out of reach);
                                                           cap: moved onto the low cap, as deep as it was
                                                           into the cylinder

The coefficients are drumseg's own, from `drumseg contacts SCENE --json`: per pair k, gamma (the
dashpot in kg/s), mu and the tangential coefficient as applied (contact.tangential = "explicit":
gamma_t itself).
"""
import glob
import json
import math
import os
import statistics
import sys


def coeffs(contacts, state, outdir):
    """CONTACTS.json: `drumseg contacts SCENE --json`; STATE.json: `drumseg export-state --json`."""
    c = json.load(open(contacts))
    st = json.load(open(state))
    sc = st["scene"]
    R, L, rs, rl = sc["drum_radius"], sc["drum_length"], sc["small_radius"], sc["large_radius"]
    omega = 2 * math.pi * sc["rotation_rate"]
    # The scene as input variables: the inputs take nothing else from the scene.
    common = "".join(f"variable {k} string {v!r}\n" for k, v in (
        ("dt", st["dt"]), ("R", R), ("L", L), ("omega", omega), ("g", sc["gravity"]), ("skin", sc["skin"])))
    if c["tangential"] not in ("explicit", "spring"):
        sys.exit("peers.py: the peers' laws have no implicit tangential treatment; use contact.tangential = explicit")
    p = c["pairs"]

    # LAMMPS's tangential damping is x times the normal dashpot: x = gamma_t / gamma (for the spring
    # law, gamma_t^s / gamma, its contact.spring_damping_ratio); the spring law is linear_history k_t x mu.
    def tangential(q):
        x = q['gamma_t_applied'] / q['gamma']
        if c["tangential"] == "spring":
            return f"tangential linear_history {q['k_t']!r} {x!r} {q['mu']!r}"
        return f"tangential linear_nohistory {x!r} {q['mu']!r}"

    with open(os.path.join(outdir, "coeffs_lammps.in"), "w") as f:
        f.write("# drumseg pair table (drumseg contacts --json); LAMMPS granular, types 1 = small, 2 = large\n")
        f.write(common)
        for (i, j, name) in ((1, 1, "SS"), (1, 2, "SL"), (2, 2, "LL")):
            q = p[name]
            f.write(f"pair_coeff {i} {j} hooke {q['k']!r} {q['gamma']!r} {tangential(q)} damping velocity\n")
        for (name, var) in (("SW", "wall_small"), ("LW", "wall_large")):
            q = p[name]
            f.write(f"variable {var} string \"granular hooke {q['k']!r} {q['gamma']!r} {tangential(q)} "
                    f"damping velocity\"\n")
    with open(os.path.join(outdir, "coeffs_liggghts.in"), "w") as f:
        f.write("# drumseg pair table (drumseg contacts --json); LIGGGHTS, types 1 = small, 2 = large, 3 = wall\n")
        order = [["SS", "SL", "SW"], ["SL", "LL", "LW"], ["SW", "LW", "SW"]]  # (3,3) is never used

        def matrix(key):
            return " ".join(repr(p[order[a][b]][key]) for a in range(3) for b in range(3))
        f.write(common)
        f.write(f"fix m_kn all property/global kn peratomtypepair 3 {matrix('k')}\n")
        f.write(f"fix m_kt all property/global kt peratomtypepair 3 {matrix('k')}\n")
        f.write(f"fix m_gn all property/global gamman_abs peratomtypepair 3 {matrix('gamma')}\n")
        f.write(f"fix m_gt all property/global gammat_abs peratomtypepair 3 {matrix('gamma_t_applied')}\n")
        f.write(f"fix m_mu all property/global coefficientFriction peratomtypepair 3 {matrix('mu')}\n")
        f.write(f"variable omega_small equal {omega * R / (R - rs)!r}\n")
        f.write(f"variable omega_large equal {omega * R / (R - rl)!r}\n")
        f.write(f"variable Rbox equal {1.05 * R!r}\nvariable zpad equal {0.05 * R!r}\nvariable Lbox equal {L + 0.05 * R!r}\n")


def caps(R, L, prefix, n=96):
    r = 1.02 * R  # past the cylinder, so that no grain reaches the disc's rim
    for name, z in (("lo", 0.0), ("hi", L)):
        with open(f"{prefix}_{name}.stl", "w") as f:
            f.write(f"solid cap_{name}\n")
            for k in range(n):
                a, b = 2 * math.pi * k / n, 2 * math.pi * (k + 1) / n
                f.write(" facet normal 0 0 1\n  outer loop\n")
                for x, y in ((0.0, 0.0), (r * math.cos(a), r * math.sin(a)), (r * math.cos(b), r * math.sin(b))):
                    f.write(f"   vertex {x:.9g} {y:.9g} {z:.9g}\n")
                f.write("  endloop\n endfacet\n")
            f.write(f"endsolid cap_{name}\n")


def thermo(log):
    rows, inside = [], False
    for line in open(log):
        w = line.split()
        if w[:1] == ["Step"]:
            rows, inside = [], True
            continue
        if w[:2] == ["Loop", "time"]:
            inside = False
        elif inside and len(w) == 2:
            try:
                rows.append((int(w[0]), float(w[1])))
            except ValueError:
                pass
    for s, v in rows:
        print(s, repr(v))


def loop(log):
    t = [line.split()[3] for line in open(log) if line.startswith("Loop time")]
    print(t[-1])


def data_lines(lines):
    """(index, section, words) of every data line of a LAMMPS data file, after its title line."""
    section = None
    for k, l in enumerate(lines[1:], 1):
        s = l.split("#")[0].strip()
        if not s:
            continue
        if s[0].isalpha():
            section = s
            continue
        yield k, section, s.split()


def read_state(path):
    """Grains of a drumseg data file or a LIGGGHTS/LAMMPS dump (its last frame): (type, r, x, y, z, vx, vy, vz)."""
    lines = open(path).read().splitlines()
    out = []
    if lines[0].startswith("ITEM:"):
        i = max(k for k, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))  # a dump's last frame
        cols = lines[i].split()[2:]
        ix = {c: k for k, c in enumerate(cols)}
        for l in lines[i + 1:]:
            w = l.split()
            if len(w) != len(cols):
                continue
            out.append((int(w[ix["type"]]), float(w[ix["radius"]]), *(float(w[ix[c]]) for c in ("x", "y", "z", "vx", "vy", "vz"))))
        return out
    atoms, vel = {}, {}
    for _, section, w in data_lines(lines):
        if section == "Atoms":
            atoms[int(w[0])] = (int(w[1]), float(w[2]) / 2, float(w[4]), float(w[5]), float(w[6]))
        elif section == "Velocities":
            vel[int(w[0])] = tuple(float(v) for v in w[1:4])
    return [a + vel.get(k, (0.0, 0.0, 0.0)) for k, a in sorted(atoms.items())]


def measures(grains, slices, L, omega, rho):
    """drumseg's observers (dem/observe.cpp): the bed's centre-of-mass angle (volume weighted,
    from straight down), the mean over slices of the principal-axis inclination of each slice's
    cross-section (the dynamic angle of repose), and the translational kinetic energy."""
    vol = [g[1] ** 3 for g in grains]
    vt = sum(vol)
    cx = sum(v * g[2] for v, g in zip(vol, grains)) / vt
    cy = sum(v * g[3] for v, g in zip(vol, grains)) / vt
    com = math.atan2(cx, -cy)
    acc = [[0.0] * 6 + [0] for _ in range(slices)]
    for v, g in zip(vol, grains):
        z = g[4] - L * math.floor(g[4] / L)
        s = min(max(int(z / L * slices), 0), slices - 1)
        a = acc[s]
        a[0] += v; a[1] += v * g[2]; a[2] += v * g[3]
        a[3] += v * g[2] * g[2]; a[4] += v * g[3] * g[3]; a[5] += v * g[2] * g[3]; a[6] += 1
    direction = -1.0 if omega < 0 else 1.0
    angles = []
    for a in acc:
        if a[6] < 3:
            continue
        mx, my = a[1] / a[0], a[2] / a[0]
        cxx, cyy, cxy = a[3] / a[0] - mx * mx, a[4] / a[0] - my * my, a[5] / a[0] - mx * my
        angles.append(direction * 0.5 * math.atan2(2 * cxy, cxx - cyy))
    ke = sum(0.5 * rho * 4 / 3 * math.pi * g[1] ** 3 * (g[5] ** 2 + g[6] ** 2 + g[7] ** 2) for g in grains)
    return com, statistics.fmean(angles), ke


def stats(kind, directory, slices, L, omega, rho):
    files = sorted(glob.glob(os.path.join(directory, "*")))
    rows = [measures(read_state(f), slices, L, omega, rho) for f in files]
    names = ("com_angle_deg", "repose_angle_deg", "kinetic_translational_J")
    for k, name in enumerate(names):
        v = [r[k] * (180 / math.pi if k < 2 else 1) for r in rows]
        print(f"{kind},{name},{len(v)},{statistics.fmean(v):.6g},{statistics.stdev(v):.6g}")


def scene(state, key):
    st = json.load(open(state))
    v = st["scene"][key] if key in st["scene"] else st[key]
    print(repr(v) if isinstance(v, float) else v)


def perturb(data, out, atom, dx):
    """A copy of a data file with one grain moved: the seed of a chaos test. That grain's line is
    rewritten with the new x in full precision; every other line is kept as it was."""
    lines = open(data).read().split("\n")
    for k, section, w in data_lines(lines):
        if section == "Atoms" and int(w[0]) == atom:
            w[4] = repr(float(w[4]) + dx)
            lines[k] = " ".join(w)
            open(out, "w").write("\n".join(lines))
            return
    sys.exit("peers.py perturb: no atom %d in %s" % (atom, data))


def wall_of(g, R, L):
    """Which walls a grain (type, r, x, y, z, ...) touches: cyl, lo, hi, or bulk."""
    r, rho = g[1], math.hypot(g[2], g[3])
    w = ("cyl" if rho + r > R else "") + ("lo" if g[4] < r else "") + ("hi" if g[4] > L - r else "")
    return w or "bulk"


def first_step(data, dump, R, L):
    """|v_drumseg - v_LAMMPS| of each grain, grouped by the walls it touches; the worst grain of the
    cylinder alone last (its atom id)."""
    a, b = read_state(data), read_state(dump)
    if len(a) != len(b):
        sys.exit("peers.py first-step: %d grains against %d" % (len(a), len(b)))
    groups, worst = {}, (0.0, 0)
    for k, (g, h) in enumerate(zip(a, b), 1):
        d = math.dist(g[5:8], h[5:8])
        w = wall_of(g, R, L)
        groups.setdefault(w, []).append(d)
        if w == "cyl" and d > worst[0]:
            worst = (d, k)
    for w, d in sorted(groups.items()):
        d.sort()
        print("%-8s %6d grains  |dv| median %.2e  max %.2e m/s" % (w, len(d), d[len(d) // 2], d[-1]))
    print("worst cylinder grain: atom %d, |dv| %.2e m/s" % (worst[1], worst[0]))


def one_grain(data, atom, out, cap):
    """The data file of ATOM alone, with a grain of the other species at rest on the axis (a scene
    needs both): where it was, or moved onto the low cap at the depth it had in the cylinder."""
    lines = open(data).read().split("\n")
    st = {int(w[0]): w for _, section, w in data_lines(lines) if section == "Atoms"}
    vel = {int(w[0]): w for _, section, w in data_lines(lines) if section == "Velocities"}
    w = list(st[atom])
    R = -float(next(l.split()[0] for l in lines if l.endswith("xlo xhi")))
    if cap:
        r = float(w[2]) / 2
        depth = math.hypot(float(w[4]), float(w[5])) + r - R
        w[4], w[5], w[6] = "0.01", "0.02", repr(r - depth)
    other = 3 - int(w[1])
    o = next(v for _, v in sorted(st.items()) if int(v[1]) == other)
    L = float(next(l.split()[1] for l in lines if l.endswith("zlo zhi")))
    body = ["1 " + " ".join(w[1:]), "2 %d %s %s 0 0 %r" % (other, o[2], o[3], L / 2)]
    head = [lines[0], "", "2 atoms", "2 atom types", ""] + [l for l in lines if l.endswith(("xlo xhi", "ylo yhi", "zlo zhi"))]
    v = vel.get(atom, [str(atom), "0", "0", "0", "0", "0", "0"])
    text = head + ["", "Atoms # sphere", ""] + body + ["", "Velocities", "", "1 " + " ".join(v[1:]), "2 0 0 0 0 0 0", ""]
    open(out, "w").write("\n".join(text))


def median():
    groups = {}
    for line in sys.stdin:
        k, v = line.split()
        groups.setdefault(k, []).append(float(v))
    for k, v in groups.items():
        print(k, statistics.median(v))


if __name__ == "__main__":
    cmd, a = sys.argv[1], sys.argv[2:]
    if cmd == "coeffs":
        coeffs(a[0], a[1], a[2])
    elif cmd == "first-step":
        first_step(a[0], a[1], float(a[2]), float(a[3]))
    elif cmd == "one-grain":
        one_grain(a[0], int(a[1]), a[2], len(a) > 3 and a[3] == "cap")
    elif cmd == "caps":
        caps(float(a[0]), float(a[1]), a[2])
    elif cmd == "thermo":
        thermo(a[0])
    elif cmd == "loop":
        loop(a[0])
    elif cmd == "stats":
        stats(a[0], a[1], int(a[2]), float(a[3]), float(a[4]), float(a[5]))
    elif cmd == "scene":
        scene(a[0], a[1])
    elif cmd == "median":
        median()
    elif cmd == "perturb":
        perturb(a[0], a[1], int(a[2]), float(a[3]))
    else:
        sys.exit(__doc__)

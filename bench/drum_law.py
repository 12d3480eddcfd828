#!/usr/bin/env python3
"""The radial core and the dynamic angle of DEM run files over their first ROTATIONS, for comparing
tangential laws on one drum (bench/results/README.md, "Spring law in run B").

  bench/drum_law.py ROTATIONS CSV LABEL=RUN.h5 [LABEL=RUN.h5 ...]    (CSV.png: the figure, by gnuplot)

Per run and frame: the core's small-grain volume fraction over the whole drum (all slices' core counts,
weighted by R^3), the whole bed's small volume fraction (the core threshold of docs/analysis.md: a random
mixture's core holds it), their difference (the core excess), and the dynamic angle of repose (the mean
over slices of /fields/angle, in degrees). Writes one row per run and frame to CSV, and prints per run
the means over the second half of the window with the frames' standard deviation beside them.
Reads the files with h5dump (no HDF5 module needed)."""
import math
import os
import re
import subprocess
import sys
import tempfile


def dataset(path, name):
    text = subprocess.run(["h5dump", "-m", "%.17g", "-y", "-w", "0", "-d", name, path], check=True,
                          capture_output=True, text=True).stdout
    body = text.split("DATA {", 1)[1].split("}", 1)[0]
    return [float(v) for v in re.split(r"[,\s]+", body) if v]


def attribute(path, name):
    text = subprocess.run(["h5dump", "-m", "%.17g", "-a", f"/scene/{name}", path], check=True,
                          capture_output=True, text=True).stdout
    return float(re.search(r"\(0\): *([-+0-9.eE]+)", text).group(1))


def measures(path, rotations):
    rot = dataset(path, "/fields/rotations")
    z = dataset(path, "/fields/z")
    nz = len(z)
    fields = {k: dataset(path, f"/fields/{k}") for k in ("n_small", "n_large", "n_small_core", "n_large_core", "angle")}
    vs, vl = attribute(path, "grains.small_radius") ** 3, attribute(path, "grains.large_radius") ** 3
    rows = []
    for f, r in enumerate(rot):
        if r > rotations + 1e-9:
            break
        cut = slice(f * nz, (f + 1) * nz)
        sc, lc = sum(fields["n_small_core"][cut]), sum(fields["n_large_core"][cut])
        sa, la = sum(fields["n_small"][cut]), sum(fields["n_large"][cut])
        core = sc * vs / (sc * vs + lc * vl) if sc + lc > 0 else math.nan
        bed = sa * vs / (sa * vs + la * vl)
        angles = [a for a in fields["angle"][cut] if math.isfinite(a)]
        angle = math.degrees(sum(angles) / len(angles)) if angles else math.nan
        rows.append((r, core, bed, core - bed, angle))
    return rows


def mean_sd(values):
    v = [x for x in values if math.isfinite(x)]
    m = sum(v) / len(v)
    return m, math.sqrt(sum((x - m) ** 2 for x in v) / max(1, len(v) - 1))


def plot(csv, per_run, png):
    """Core excess and dynamic angle against rotations, one curve per run."""
    with tempfile.TemporaryDirectory() as tmp:
        files = []
        for label, rows in per_run:
            name = os.path.join(tmp, label + ".dat")
            with open(name, "w") as f:
                f.writelines(f"{r[0]} {r[3]} {r[4]}\n" for r in rows[1:])  # frame 0: the settled bed, no flow yet
            files.append((label, name))
        curves = lambda col: ", ".join(f'"{n}" using 1:{col} with lines lw 2 title "{l}"' for l, n in files)
        caption = open(csv).readline()[2:].strip().replace('"', "'")
        script = f"""set terminal pngcairo size 900,700 font ",10" noenhanced
set output "{png}"
set multiplot layout 2,1 title "{caption}" font ",9"
set ylabel "core excess (core small fraction - bed's)"
set key top left
plot {curves(2)}, 0 with lines lc rgb "gray" notitle
set xlabel "rotations"
set ylabel "dynamic angle (deg, mean over slices)"
plot {curves(3)}
unset multiplot
"""
        subprocess.run(["gnuplot"], input=script, text=True, check=True)


def main():
    rotations, out = float(sys.argv[1]), sys.argv[2]
    runs = [a.split("=", 1) for a in sys.argv[3:]]
    with open(out, "w") as f:
        f.write(f"# bench/drum_law.py {' '.join(sys.argv[1:])}\n")
        f.write("run,rotations,core_small_fraction,bed_small_fraction,core_excess,angle_deg\n")
        per_run = []
        for label, path in runs:
            rows = measures(path, rotations)
            per_run.append((label, rows))
            for r in rows:
                f.write(f"{label},{r[0]:.6g},{r[1]:.6g},{r[2]:.6g},{r[3]:.6g},{r[4]:.6g}\n")
            late = [r for r in rows if r[0] >= rotations / 2]
            ce, ce_sd = mean_sd([r[3] for r in late])
            an, an_sd = mean_sd([r[4] for r in late])
            print(f"{label}: rotations {rotations / 2:g}-{rotations:g} ({len(late)} frames): core excess "
                  f"{ce:.4f} (frames' sd {ce_sd:.4f}), dynamic angle {an:.2f} deg (sd {an_sd:.2f}); "
                  f"at {rows[-1][0]:.3g} rotations: core excess {rows[-1][3]:.4f}")
    plot(out, per_run, os.path.splitext(out)[0] + ".png")


if __name__ == "__main__":
    main()

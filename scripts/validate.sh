#!/usr/bin/env bash
# Particle against continuum over seeds (docs/reproduction.md, "Validation"): each model is fitted
# to each run's early window and predicts the rest with a prediction band (`drumseg predict
# --draws`); the table gives, per run and model, what the fit determined, the first merging after
# the window (the band's interval and side) against the DEM's, and the share of the later frames
# whose band count N and Delta_seg lie inside the band; then each model's coverage over the runs
# with its binomial interval.
#
#   scripts/validate.sh [options] RUN.h5...
#     --to ROT         the window's last rotation (default 60)
#     --lead ROT       end the window ROT rotations before the run's first merging where that comes
#                      before --to (default: off: every run's window ends at --to)
#     --models LIST    comma-separated (default cahn_hilliard,aranson_tsimring,core_mediated)
#     --draws N        prediction-band draws (default 200)
#     --intervals M    profile or curvature (default curvature: the table reads the covariance)
#     --out FILE       the markdown table (default: standard output); FILE.jsonl gets every row
#     --table ROWS     no fits: the tables again from an earlier FILE.jsonl
# The run files are not changed (each is fitted in a temporary copy). Needs python3.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
drumseg=${DRUMSEG:-$root/build/apps/drumseg}
die() { echo "validate: $*" >&2; exit 2; }

to=60 lead="" models=cahn_hilliard,aranson_tsimring,core_mediated draws=200 intervals=curvature out="" rows_in=""
runs=()
while [ $# -gt 0 ]; do
  case $1 in
    --to) to=${2:?--to needs a rotation}; shift ;;
    --lead) lead=${2:?--lead needs a rotation}; shift ;;
    --models) models=${2:?--models needs a list}; shift ;;
    --draws) draws=${2:?--draws needs a number}; shift ;;
    --intervals) intervals=${2:?--intervals needs profile or curvature}; shift ;;
    --out) out=${2:?--out needs a file}; shift ;;
    --table) rows_in=${2:?--table needs a rows file}; shift ;;
    -*) die "$1: unknown option" ;;
    *) runs+=("$1") ;;
  esac
  shift
done
table() {
  python3 - "$rows" <<'PY'
import json, math, sys
rows = [json.loads(l) for l in open(sys.argv[1])]

def fmt(v):
    return "beyond" if v is None else f"{v:.4g}"

def exact(k, n, level=0.9):
    # Clopper-Pearson interval of a binomial proportion, by bisection on the binomial tail.
    def tail(p, k_, upper):
        s = sum(math.comb(n, i) * p**i * (1 - p)**(n - i) for i in (range(k_, n + 1) if upper else range(0, k_ + 1)))
        return s
    a = (1 - level) / 2
    def solve(f):
        lo, hi = 0.0, 1.0
        for _ in range(60):
            mid = (lo + hi) / 2
            lo, hi = (mid, hi) if f(mid) else (lo, mid)
        return (lo + hi) / 2
    low = 0.0 if k == 0 else solve(lambda p: tail(p, k, True) < a)
    high = 1.0 if k == n else solve(lambda p: tail(p, k, False) > a)
    return low, high

print("| run | model | window end | determined | first merging after it: band (median) | draws merging, left | DEM | covered | side | N inside | Delta_seg inside |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for r in rows:
    if "refused" in r:
        # The reason alone: predict's "no forecast from /fits/M: " and its --force hint are on every such row.
        why = r["refused"]
        why = why.split(": ", 2)[-1] if why.startswith("drumseg predict: no forecast from") else why
        print(f"| {r['run']} | {r['model']} | {r['window_end']:.4g} | {r['determined']} | no forecast: {why.split(' (--force')[0]} | | | | | | |")
        continue
    dem = "none" if r["run_merging_rotations"] is None else f"{r['run_merging_rotations']:.4g} at z = {r['run_merging_position']:.3g} m"
    left = "" if r["left_fraction"] is None else f", {100 * r['left_fraction']:.0f} % left"
    n = r["run_frames_after"]
    side = "n/a" if r["run_merging_rotations"] is None or r["merging_fraction"] == 0 else ("yes" if r["side_agrees"] else "no")
    print(f"| {r['run']} | {r['model']} | {r['window_end']:.4g} | {r['determined']} | {fmt(r['merging_low'])} to {fmt(r['merging_high'])} ({fmt(r['merging_median'])}) "
          f"| {100 * r['merging_fraction']:.0f} %{left} | {dem} | {'yes' if r['merging_covered'] else 'no'} | {side} "
          f"| {r['count_inside']}/{n} | {r['delta_seg_inside']}/{n} |")
print()
print("| model | forecasts | merging covered (90 % interval) | side agrees | N inside (mean share) | Delta_seg inside (mean share) |")
print("|---|---|---|---|---|---|")
for m in dict.fromkeys(r["model"] for r in rows):
    rs = [r for r in rows if r["model"] == m and "refused" not in r]
    total = sum(1 for r in rows if r["model"] == m)
    if not rs:
        print(f"| {m} | 0 of {total} | | | | |")
        continue
    k = sum(r["merging_covered"] for r in rs)
    lo, hi = exact(k, len(rs))
    sided = [r for r in rs if r["run_merging_rotations"] is not None and r["merging_fraction"] > 0]
    share = lambda key: sum(r[key] / r["run_frames_after"] for r in rs if r["run_frames_after"]) / len(rs)
    print(f"| {m} | {len(rs)} of {total} | {k}/{len(rs)} ({lo:.2f}-{hi:.2f}) | {sum(r['side_agrees'] for r in sided)}/{len(sided)} "
          f"| {share('count_inside'):.2f} | {share('delta_seg_inside'):.2f} |")
print()
print("The other seeds of each scene against each run's band (every pair):")
print()
print("| model | pairs | merging covered (90 % interval) | N inside (mean share) | Delta_seg inside (mean share) |")
print("|---|---|---|---|---|")
for m in dict.fromkeys(r["model"] for r in rows):
    pairs = [a for r in rows if r["model"] == m and "refused" not in r for a in r.get("against", [])]
    if not pairs:
        print(f"| {m} | 0 | | | |")
        continue
    k = sum(a["merging_covered"] for a in pairs)
    lo, hi = exact(k, len(pairs))
    share = lambda key: sum(a[key] / a["run_frames_after"] for a in pairs if a["run_frames_after"]) / len(pairs)
    print(f"| {m} | {len(pairs)} | {k}/{len(pairs)} ({lo:.2f}-{hi:.2f}; pairs share runs, so not independent) | {share('count_inside'):.2f} | {share('delta_seg_inside'):.2f} |")
print()
print("Events over the runs (mean +- sd over the runs where the picture gives it; n/a: the runs where it does not, with the first reason):")
print()
print("| quantity | picture | value | given in |")
print("|---|---|---|---|")
def first_after(cell, after):
    v = [x for x in cell["values"] if x > after]
    return v[0] if v else None
for key in ("band birth", "merging times", "coarsening arrest", "radial-core loss", "final band count"):
    pictures = {}
    for r in rows:
        ev = r.get("events", {}).get(key)
        if not ev:
            continue
        for who, cell in (("particle (DEM)", ev["dem"]), (r["model"], ev["model"])):
            if who == "particle (DEM)" and any(x[0] == r["run"] for x in pictures.get(who, [])):
                continue
            if key == "merging times":
                v = first_after(cell, r["window_end"]) if cell["available"] else None
                why = "none after the window" if cell["available"] else cell["text"]
            else:
                v = cell["values"][0] if cell["available"] and cell["values"] else None
                why = cell["text"]
            pictures.setdefault(who, []).append((r["run"], v, why))
    for who, vals in pictures.items():
        got = [v for _, v, _ in vals if v is not None]
        if got:
            mean = sum(got) / len(got)
            sd = (sum((v - mean) ** 2 for v in got) / (len(got) - 1)) ** 0.5 if len(got) > 1 else float("nan")
            text = f"{mean:.4g} +- {sd:.2g}" if len(got) > 1 else f"{mean:.4g}"
        else:
            why = vals[0][2]
            text = why if why.startswith("n/a") else "n/a (" + why + ")"
        label = "first merging after the window" if key == "merging times" else key
        print(f"| {label} | {who} | {text} | {len(got)} of {len(vals)} |")
PY
}
if [ -n "$rows_in" ]; then
  [ -f "$rows_in" ] || die "$rows_in: no such rows file"
  rows=$rows_in
  table
  exit 0
fi
[ ${#runs[@]} -gt 0 ] || die "usage: scripts/validate.sh [--to ROT] [--lead ROT] [--models LIST] [--draws N] [--intervals M] [--out FILE] RUN.h5... | --table ROWS.jsonl"
[ -x "$drumseg" ] || die "$drumseg: not built (scripts/build.sh)"
command -v python3 >/dev/null || die "python3 is needed (scripts/setup.sh installs it)"
for r in "${runs[@]}"; do [ -f "$r" ] || die "$r: no such run file"; done

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
rows=$work/rows.jsonl
: >"$rows"
for r in "${runs[@]}"; do
  id=$(basename "$r" .h5)
  # The window: --to, or --lead rotations before the run's first merging where that is earlier.
  end=$to
  if [ -n "$lead" ]; then
    first=$("$drumseg" analyse "$r" 2>/dev/null | python3 -c '
import json, sys
ev = [e["rotations"] for e in json.load(sys.stdin)["events"] if e["type"] == "merging"]
print(min(ev) if ev else "")')
    if [ -n "$first" ]; then
      end=$(python3 -c "print(f\"{min($to, $first - $lead):.6g}\")")
    fi
  fi
  for m in ${models//,/ }; do
    copy=$work/$id.$m.h5
    cp "$r" "$copy"
    chmod u+w "$copy"
    echo "validate: $id $m: fit to rotation $end" >&2
    fit_json=$work/fit.json predict_json=$work/predict.json
    if ! "$drumseg" fit "$copy" --model "$m" --to "$end" --holdout-to "$end" --intervals "$intervals" --json >"$fit_json" 2>"$work/fit.err"; then
      echo "validate: $id $m: the fit failed: $(tail -1 "$work/fit.err")" >&2
      echo '{}' >"$fit_json"
    fi
    predicted=1
    until=$(python3 -c "import sys; print(max(float(sys.argv[1]) + 1, 120))" "$end")
    # The other seeds of the scene (NAME_sK beside NAME_sSEED) are checked against the band too.
    others=()
    for o in "${runs[@]}"; do
      oid=$(basename "$o" .h5)
      [ "$oid" != "$id" ] && [ "${oid%_s*}" = "${id%_s*}" ] && others+=(--against "$o")
    done
    "$drumseg" predict "$copy" --model "$m" --until "$until" --draws "$draws" "${others[@]}" --json >"$predict_json" 2>"$work/predict.err" || predicted=0
    compare_json=$work/compare.json
    if [ $predicted = 1 ]; then "$drumseg" compare "$copy" --json >"$compare_json" 2>/dev/null || echo '{}' >"$compare_json"; else echo '{}' >"$compare_json"; fi
    python3 - "$id" "$m" "$end" "$fit_json" "$predict_json" "$predicted" "$work/predict.err" "$compare_json" >>"$rows" <<'PY'
import json, sys
run, model, end, fit_path, predict_path, predicted, err, compare_path = sys.argv[1:]
fit = json.load(open(fit_path)) if open(fit_path).read().strip() else {}
row = {"run": run, "model": model, "window_end": float(end)}
row["converged"] = fit.get("converged")
row["determined"] = fit.get("dynamics_determined")
row["misfit"] = fit.get("misfit")
if predicted == "1":
    lines = [json.loads(l) for l in open(predict_path) if l.strip()]
    band = next(l["band"] for l in lines if "band" in l)
    row.update(band)
    row["against"] = [l["against"] for l in lines if "against" in l]
    # The comparison's event rows: the DEM's column and the model's (fitted field, then prediction).
    table = json.load(open(compare_path))
    row["events"] = {}
    for r in table.get("rows", []):
        key = next((k for k in ("band birth", "merging times", "coarsening arrest", "radial-core loss", "final band count")
                    if r["quantity"].startswith(k)), None)
        if key:
            row["events"][key] = {"dem": r["cells"][0], "model": r["cells"][1]}
else:
    why = open(err).read().strip().splitlines()
    row["refused"] = why[-1] if why else "no forecast"
print(json.dumps(row))
PY
    rm -f "$copy"
  done
done

if [ -n "$out" ]; then
  table >"$out"
  cp "$rows" "$out.jsonl"
  echo "validate: wrote $out and $out.jsonl" >&2
else
  table
fi

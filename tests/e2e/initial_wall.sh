# A run from a data file goes on turning from step 0: its first forces are the turning drum's. One
# small grain touching the cylinder (spinning, sliding, 3.6 um into the wall) and one large grain
# touching nothing, run C's drum and the spring law, one step; the grain's velocity after it is
# computed below from docs/physics.md's law and velocity Verlet, independently of the engine. With
# the drum at rest for the first forces (the engine's earlier behaviour) the velocity differs by
# 1.9e-4 m/s; the two computations, rounding in different orders (the overlap is the small
# difference of two lengths near 0.1 m), differ by 4e-14 m/s, so 1e-12 m/s separates a wrong
# first force from rounding by more than two orders of magnitude either way.
source "$(dirname "$0")/common.sh"
scene=$src/examples/run_c.toml
cat > "$work/one.data" <<'EOF'
one grain at the cylinder of run C's drum, one large grain in the middle

2 atoms
2 atom types

-0.096 0.096 xlo xhi
-0.096 0.096 ylo yhi
0 0.4 zlo zhi

Atoms # sphere

1 1 0.0047999999999999996 600 -0.01644383504831215 -0.092147793087297328 0.010604163981030401
2 2 0.0095999999999999992 600 0 0 0.2

Velocities

1 0.17246190166745604 -0.029803891960716276 -0.091119816583463048 -43.386888820340502 -7.2502242639620915 78.650187305063156
2 0 0 0 0 0 0
EOF
"$drumseg" contacts "$scene" --set contact.tangential=spring --json > "$work/contacts.json"
dt=$(python3 -c "import json,sys; print(repr(json.load(open(sys.argv[1]))['dt']))" "$work/contacts.json")
step=$(python3 -c "print(repr($dt * 0.5))")
"$drumseg" run "$scene" -o "$work/one.h5" --set contact.tangential=spring --set grains.n_small=1 --set grains.n_large=1 \
  --set initial.from="$work/one.data" --set time.rotations="$step" --set output.sample_interval="$step" \
  --set output.snapshot_interval="$step" --set output.checkpoint_interval="$step" 2>"$work/one.log"
grep -q "2 grains, 1 steps in" "$work/one.log" || fail "the run did not take exactly one step: $(tail -n 1 "$work/one.log")"
snapshot() { h5dump -m %.17g -y -w 0 -d "/snapshots/00001/$1" "$work/one.h5" | sed -n '/DATA {/,/}/p' | tr -d '\n{}DATA ' | cut -d, -f1; }
python3 - "$work/contacts.json" "$(snapshot vx)" "$(snapshot vy)" "$(snapshot vz)" <<'EOF' || fail "the grain's velocity after one step is not the turning drum's"
import json, math, sys
c = json.load(open(sys.argv[1]))
got = [float(v) for v in sys.argv[2:5]]
sw = c["pairs"]["SW"]
k, gam, mu, kt = sw["k"], sw["gamma"], sw["mu"], sw["k_t"]
gt = gam * 2 / 7                      # contact.spring_damping_ratio's default
dt = c["dt"]
r, R, Om, g = 0.0024, 0.096, 2 * math.pi * 0.5, 9.81
m = 600 * 4 / 3 * math.pi * r**3
I = 0.4 * m * r * r
x = [-0.01644383504831215, -0.092147793087297328, 0.010604163981030401]
v = [0.17246190166745604, -0.029803891960716276, -0.091119816583463048]
w = [-43.386888820340502, -7.2502242639620915, 78.650187305063156]
def cross(a, b): return [a[1]*b[2] - a[2]*b[1], a[2]*b[0] - a[0]*b[2], a[0]*b[1] - a[1]*b[0]]
def wall(x, v, w, xi, stretch):
    rho = math.hypot(x[0], x[1])
    n = [x[0] / rho, x[1] / rho, 0.0]                   # from the grain to the wall
    delta = rho + r - R
    moving = [-Om * R * n[1], Om * R * n[0], 0.0]        # the wall's surface at the contact
    arm = cross(w, [r * e for e in n])
    vc = [v[i] + arm[i] - moving[i] for i in range(3)]
    vn = sum(vc[i] * n[i] for i in range(3))
    fn = k * delta + gam * vn
    vt = [vc[i] - vn * n[i] for i in range(3)]
    xi = [xi[i] + vt[i] * stretch for i in range(3)]
    ft = [-kt * xi[i] - gt * vt[i] for i in range(3)]
    size = math.sqrt(sum(f * f for f in ft))
    if size > mu * max(fn, 0):
        ft = [f * mu * max(fn, 0) / size for f in ft]
        xi = [-(ft[i] + gt * vt[i]) / kt for i in range(3)]
    return [-fn * n[i] + ft[i] for i in range(3)], cross([r * e for e in n], ft), xi
f0, t0, xi = wall(x, v, w, [0, 0, 0], 0.0)             # the first forces: no spring yet
half = [v[i] + dt / (2 * m) * f0[i] - (g * dt / 2 if i == 1 else 0) for i in range(3)]
spin = [w[i] + dt / (2 * I) * t0[i] for i in range(3)]
x1 = [x[i] + dt * half[i] for i in range(3)]
f1, _, _ = wall(x1, half, spin, xi, dt)
want = [half[i] + dt / (2 * m) * f1[i] - (g * dt / 2 if i == 1 else 0) for i in range(3)]
err = max(abs(a - b) for a, b in zip(got, want))
print("initial_wall: velocity after one step", got, "expected", want, "difference", err)
sys.exit(0 if err < 1e-12 else 1)
EOF
echo "initial_wall: 1 passed, 0 failed"

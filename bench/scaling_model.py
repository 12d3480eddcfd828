#!/usr/bin/env python3
"""The slab backend beyond this machine, on paper (issue 33): time per step, parallel efficiency and the
time to 1e7 steps of run A and of a 5e5-grain, 250 cm drum on 8, 64 and 512 ranks, from the traffic
measured per rank here (bench/results/slab_traffic.csv, counted by the backend) and a stated network
model. One rank per core, one thread per rank; every message crosses the network (no shared-memory
shortcut), nothing overlaps (the backend exchanges, then computes).

Per rank and step, from dem/slab_backend.cpp:
  compute   t_g (N / P + g): its slab's grains, and about half a cell layer per face of ghost pairs;
  halo      4 alpha + b_halo g / beta: ghosts' motions to both neighbours and their block sums back;
  reduce    2 ceil(log2 P) alpha: the largest drift and the largest overlap (two allreduces);
  rebuild   f_rebuild (4 alpha + b_rebuild g / beta): grains that crossed a face and new ghosts;
  gather    (now) every 128 steps N (P - 1) / P x 184 B to every rank (an allgather of the whole drum,
            the first stage's replicated state); (planned) the same to one writer once a sample
            interval (0.1 rotation, ~5,000 steps), the rest of its time hidden from the others.
g is a cell layer's grains (the face's): the traffic measured on run B is per face, the same for any
rank count (57.3, 55.3, 59.6 kB a step at 2, 3, 4 ranks), and scales with the layer's grains.

  bench/scaling_model.py bench/results/slab_traffic.csv > bench/results/scaling_model.csv
"""
import csv
import math
import sys

# Run B, measured (slab_traffic.csv): 13,050 grains in 34 cell layers.
RUN_B_GRAINS, RUN_B_LAYERS = 13050, 34

# Compute: one core of the Zen 5 host runs run B at 2-5e7 p-steps/s on 1 thread (README reference
# numbers; the host swings); 3e7 is the middle, 2e7 and 5e7 the ends.
P_STEPS_PER_S = {"mid": 3e7, "slow": 2e7, "fast": 5e7}

# Networks (per message latency alpha, bandwidth beta): an InfiniBand HDR-class fabric and a 10 Gb
# Ethernet with TCP. Round figures of their class, not measured here.
NETWORKS = {"infiniband": (2e-6, 12.5e9), "ethernet10g": (30e-6, 1.2e9)}

GATHER_RECORD = 184      # bytes a grain record (slab_traffic: the rebuild's and the gather's)
GATHER_EVERY_NOW = 128   # steps: each advance() call ends with the gather
SAMPLE_STEPS = 5000      # ~0.1 rotation at dt = 40 us and 0.5 rev/s: the planned gather's period
STEPS = 1e7              # the paper's runs


def read_traffic(path):
    rows = list(csv.DictReader(open(path)))
    step = sum(float(r["kB_per_step_per_rank"]) for r in rows) / len(rows) * 1e3
    rebuild = sum(float(r["kB_per_rebuild_per_rank"]) for r in rows) / len(rows) * 1e3
    frequency = float(rows[0]["rebuilds"]) / float(rows[0]["steps"])
    per_layer = RUN_B_GRAINS / RUN_B_LAYERS
    return step / per_layer, rebuild / per_layer, frequency


def model(grains, layers, ranks, network, speed, traffic):
    b_halo, b_rebuild, f_rebuild = traffic
    alpha, beta = NETWORKS[network]
    t_g = 1 / P_STEPS_PER_S[speed]
    g = grains / layers
    if ranks > layers:
        return None  # a slab holds at least one cell layer: the run is refused
    compute = t_g * (grains / ranks + (g if ranks > 1 else 0))
    comm = 0.0
    if ranks > 1:
        halo = 4 * alpha + b_halo * g / beta
        reduce = 2 * math.ceil(math.log2(ranks)) * alpha
        rebuild = f_rebuild * (4 * alpha + b_rebuild * g / beta)
        comm = halo + reduce + rebuild
    whole = grains * (ranks - 1) / ranks * GATHER_RECORD
    # Allgather (ring): P - 1 messages, the whole drum's records through each rank's link.
    gather_now = ((ranks - 1) * alpha + whole / beta) / GATHER_EVERY_NOW if ranks > 1 else 0.0
    # To one writer once a sample: the writer's link carries the drum; the others wait for their part.
    gather_planned = ((ranks - 1) * alpha + whole / beta) / SAMPLE_STEPS if ranks > 1 else 0.0
    one = t_g * grains
    now = compute + comm + gather_now
    planned = compute + comm + gather_planned
    return {
        "compute_us": compute * 1e6,
        "comm_us": comm * 1e6,
        "gather_now_us": gather_now * 1e6,
        "gather_planned_us": gather_planned * 1e6,
        "step_now_us": now * 1e6,
        "step_planned_us": planned * 1e6,
        "efficiency_now": one / (ranks * now),
        "efficiency_planned": one / (ranks * planned),
        "hours_1e7_now": now * STEPS / 3600,
        "hours_1e7_planned": planned * STEPS / 3600,
    }


def main():
    traffic = read_traffic(sys.argv[1] if len(sys.argv) > 1 else "bench/results/slab_traffic.csv")
    # Run A: run B's cross-section over 1.60 m (4x the length, 50,040 grains); the big drum: 5e5 grains
    # of run B's sizes over 2.50 m, 215 cell layers of ~2,300 grains at run B's layer thickness.
    drums = {"run_a": (50040, 4 * RUN_B_LAYERS), "big_5e5_250cm": (500000, 215)}
    out = csv.writer(sys.stdout, lineterminator="\n")
    keys = ["compute_us", "comm_us", "gather_now_us", "gather_planned_us", "step_now_us", "step_planned_us",
            "efficiency_now", "efficiency_planned", "hours_1e7_now", "hours_1e7_planned"]
    out.writerow(["drum", "grains", "layers", "ranks", "network", "speed"] + keys)
    for drum, (grains, layers) in drums.items():
        for network in NETWORKS:
            for speed in P_STEPS_PER_S:
                for ranks in (1, 8, 64, layers, 512):
                    r = model(grains, layers, ranks, network, speed, traffic)
                    row = [drum, grains, layers, ranks, network, speed]
                    out.writerow(row + (["refused: fewer layers than ranks"] + [""] * (len(keys) - 1) if r is None
                                        else [f"{r[k]:.4g}" for k in keys]))


if __name__ == "__main__":
    main()

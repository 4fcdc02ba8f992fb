#!/usr/bin/env bash
# The cost model of docs/perf.md (issue 11) against measurement, as one table: a plain MPI
# ping-pong (alpha, beta; at each P, as the runs' link is) beside the alpha and beta measured at
# start-up in every run, the simulator (`brickray simulate --calibration` on the run's stats)
# beside the model, then
# for every compositor at P = 2, 3, 4 (ML 256^3, 1024x933, one thread a rank, spread bricks) the
# compositing measured against the model's prediction, and auto's pick against the fastest.
#
# Measured compositing work is composite_cpu_s_max_median: the busiest rank's CPU seconds in
# the composite stage (the wait for the slowest render excluded, and the seconds spun waiting),
# the median over the frames of two full turns (72; `brickray bench` turns once in 36): while
# the first views widen the working images' extents, a frame's clears first write pages of the
# room reserved for them (7 us a 4 KiB page on this VM: up to 15 ms a frame at P = 3, 4), a cost
# paid once that the model leaves out (PartialImage::reset counts it as a growth), and with 10
# frames those were half the frames of a P = 3 tree run; auto pays such first frames for every
# algorithm it comes to run (at P = 4 it moves between direct-send and reduce with the view): over
# one turn it measured 1.12-1.15x direct-send's own run, over two 1.03-1.07x. The model
# predicts a rank with a core of its own; where P exceeds the cores
# (P = 3, 4 on 2) wall time also holds the time a rank sat descheduled, which is the machine's
# sharing and not compositing, so the verdict is on CPU seconds for every P and the wall time
# (composite_s_max) is shown beside it. Met: predicted within 20% of measured; auto's choice
# within 10% of the fastest compositor's measured (bench/evaluate/autopick.py: the frames auto
# composited, each costed as the compositor it chose measured on that frame in its own runs;
# auto's own runs beside it); alpha and beta within 2x of the ping-pong.
# Every run is repeated REPS times, the compositors alternating within each repetition, and each
# figure is the median over the repetitions: from one job to the next the same compositor's
# median moved by 10% on this shared machine, as much as auto's margin.
# Usage: bench/cost_report.sh [BUILD_DIR] [FRAMES]   (default build/release, 72)
# Environment: PS (default "2 3 4"), CS (default every compositor and auto), REPS (default 3).
set -euo pipefail
cd "$(dirname "$0")/.."
bd=$(readlink -f "${1:-build/release}")
frames=${2:-72}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
export OMPI_MCA_rmaps_base_oversubscribe=1
# Ranks bound round-robin to cores (rank r on core r mod cores), the same in every job: unbound,
# whether ranks 0 and 1 of a 3- or 4-rank job shared a core changed from job to job, and with it
# their round trip (1 us or 5.5 us), so the ping-pong's job and a run's start-up measured
# different links (alpha within 2x of the ping-pong in 2 to 17 of 18 runs).
run=(mpirun --oversubscribe --allow-run-as-root --bind-to core:overload-allowed --map-by core -np)
cores=$(nproc)
echo "# $cores cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), load $(cut -d' ' -f1 /proc/loadavg) at the start, $(date -u +%F)"
for p in ${PS:-2 3 4}; do
  for rep in $(seq "${REPS:-3}"); do
    # The plain MPI ping-pong in a job of the same P and flags (ranks 0 and 1; the others wait):
    # Open MPI yields in its waits once ranks outnumber cores, which the link then costs. One a
    # repetition, as the runs are: one job's least round trip moved by 2x from one job to the
    # next (0.17 or 0.36 us at P = 2), so a single job's was not the runs' link.
    "${run[@]}" "$p" "$bd/bench/brickray_mpi_pingpong" 200 >"$out/pingpong-$p-$rep.txt"
    for c in ${CS:-direct-send binary-swap radix-k tree reduce auto}; do
      "${run[@]}" "$p" "$bd/brickray" bench builtin:marschner-lobb:256 --size 1024x933 --threads 1 \
        --frames "$frames" -q --force --compositor "$c" --stats "$out/$p-$c-$rep.json"
      # The simulator on the local model, replaying the run's calibration and last layout.
      if [ "$c" != auto ]; then
        "$bd/brickray" simulate --ranks "$p" --image 1024x933 --compositor "$c" --network \
          bench/networks/local.json --calibration "$out/$p-$c-$rep.json" --json >"$out/$p-$c-$rep.sim"
      fi
    done
  done
done
echo "load $(cut -d' ' -f1 /proc/loadavg) at the end"
python3 - "$out" "$cores" <<'PY'
import glob, json, os, statistics, sys
sys.path.insert(0, "bench/evaluate")
import autopick, pingpong
out, cores = sys.argv[1], int(sys.argv[2])
# By P: plain MPI's least one-way time at 8 B and bandwidth at 1 MiB of each repetition's job,
# then the median over the repetitions of each.
pings = {}
for path in glob.glob(os.path.join(out, "pingpong-*-*.txt")):
    p = int(os.path.basename(path)[:-4].split("-")[1])
    rows = pingpong.parse(open(path).read())
    pings.setdefault(p, []).append((rows[8]["mpi_least_s"], rows[1 << 20]["least_bytes_per_s"]))
ping = {p: (statistics.median(a for a, _ in v), statistics.median(b for _, b in v))
        for p, v in pings.items()}
# Per P and compositor, the median over the repetitions of each figure; auto's pick is the one
# most of its repetitions ended on.
reps = {}
for path in glob.glob(os.path.join(out, "*-*-*.json")):
    p, rest = os.path.basename(path)[:-5].split("-", 1)
    c, rep = rest.rsplit("-", 1)
    reps.setdefault((int(p), c), []).append((int(rep), json.load(open(path))))
reps = {k: [j for _, j in sorted(v, key=lambda x: x[0])] for k, v in reps.items()}
runs = {}
for key, js in reps.items():
    j = {k: statistics.median(x[k] for x in js) for k in
         ("composite_cpu_s_max_median", "composite_s_max", "composite_predicted_s_median",
          "cost_alpha_s", "cost_bytes_per_s")}
    picks = [x["compositor"] for x in js]
    j["compositor"] = max(set(picks), key=picks.count)
    runs[key] = j
sim_reps = {}
for path in glob.glob(os.path.join(out, "*-*-*.sim")):
    p, rest = os.path.basename(path)[:-4].split("-", 1)
    sim_reps.setdefault((int(p), rest.rsplit("-", 1)[0]), []).append(
        json.load(open(path))["seconds"])
sims = {k: statistics.median(v) for k, v in sim_reps.items()}
print("\nping-pong (plain MPI, ranks 0 and 1 of a P-rank job, least of 200 round trips, median of the repetitions' jobs): " +
      ", ".join(f"P = {p}: alpha {a * 1e6:.2f} us (8 B), beta {b / 1e9:.2f} GB/s (1 MiB)"
                for p, (a, b) in sorted(ping.items())) + "\n")
print("| P | cores | compositor | wall ms | CPU ms | predicted ms | predicted / CPU | within 20% "
      "| simulated ms | simulated / CPU | alpha us (x MPI) | beta GB/s (x MPI) |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
met = total = sim_met = sim_total = 0
ab_ok = ab_total = 0
for (p, c) in sorted(runs, key=lambda k: (k[0], k[1] == "auto", k[1])):
    j = runs[(p, c)]
    cpu, wall, pred = j["composite_cpu_s_max_median"], j["composite_s_max"], j["composite_predicted_s_median"]
    ratio = pred / cpu if cpu > 0 else 0
    ok = abs(ratio - 1) <= 0.2
    met, total = met + ok, total + 1
    a, b = j["cost_alpha_s"], j["cost_bytes_per_s"]
    alpha_mpi, beta_mpi = ping[p]
    ab = 0.5 <= a / alpha_mpi <= 2 and 0.5 <= b / beta_mpi <= 2
    ab_ok, ab_total = ab_ok + ab, ab_total + 1
    name = c if c != "auto" else "auto > " + j["compositor"]
    over = f"{cores} (over)" if p > cores else str(cores)
    sim = sims.get((p, c))
    sim_cell = ""
    if sim is not None and cpu > 0:
        sim_ok = abs(sim / cpu - 1) <= 0.2
        sim_met, sim_total = sim_met + sim_ok, sim_total + 1
        sim_cell = f"{sim * 1e3:.2f} | {sim / cpu:.2f} {'met' if sim_ok else 'NOT'}"
    else:
        sim_cell = " | "
    print(f"| {p} | {over} | {name} | {wall * 1e3:.2f} | {cpu * 1e3:.2f} | {pred * 1e3:.2f} | "
          f"{ratio:.2f} | {'met' if ok else 'NOT'} | {sim_cell} | {a * 1e6:.2f} ({a / alpha_mpi:.2f}x) | "
          f"{b / 1e9:.2f} ({b / beta_mpi:.2f}x) |")
print(f"\npredicted within 20% of measured CPU: {met} of {total}; simulated within 20%: "
      f"{sim_met} of {sim_total}; alpha and beta within 2x of the ping-pong: {ab_ok} of "
      f"{ab_total} runs (each the median of {max(len(v) for v in reps.values())} jobs)\n")
# auto against the fastest (bench/evaluate/autopick.py): its choice costed frame by frame from
# the other compositors' runs of the same views (the verdict), and its own runs beside it.
print("| P | auto ran (frames) | its choice, CPU ms | fastest | its CPU ms | choice / fastest | "
      "within 10% | auto's own runs, CPU ms | own / fastest | paired by repetition |")
print("|---|---|---|---|---|---|---|---|---|---|")
for p in sorted({k[0] for k in reps}):
    r = autopick.against_fastest({c: js for (q, c), js in reps.items() if q == p and c != "auto"},
                                 reps.get((p, "auto"), []))
    if not r:
        continue
    choice = (f"{r['choice_s'] * 1e3:.2f} | {r['choice_best']} | {r['choice_fastest_s'] * 1e3:.2f} | "
              f"{r['choice']:.2f} | {'met' if r['choice'] <= 1.1 else 'NOT'}"
              if r["choice"] is not None else f" | {r['fastest']} | {r['fastest_s'] * 1e3:.2f} | | ")
    print(f"| {p} | {autopick.picks_text(r['picks'])} | {choice} | {r['own_s'] * 1e3:.2f} | "
          f"{r['own']:.2f} | {r['paired']:.2f} |")
PY

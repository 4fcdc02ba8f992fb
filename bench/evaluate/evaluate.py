"""The paper's evaluation on this machine (issue 11): runs `brickray bench --stats` for every
configuration of the plan, `brickray simulate` on the network models and the MPI ping-pong, then
writes DIR/report.md with its PNG plots (report.py). Started by scripts/evaluate, which names the
options; progress goes to stderr. Every number of the report comes from a file under DIR/runs.
"""
import argparse
import json
import math
import os
import re
import statistics
import subprocess
import sys
import time

import pingpong
import report

COMPOSITORS = ["direct-send", "binary-swap", "radix-k", "tree", "reduce"]
BASELINES = ["sort-middle", "slivr"]


def plan(mode, cores):
    """What each mode runs. full: ML 256^3 at the paper's 1024x933, the protocol's 36 frames,
    weak scaling and compositors to P = 8, three runs of each measurement (the report takes the
    median run). quick (<= 10 minutes on 2 cores): the same images, fewer frames and runs (QUICK).
    smoke (for the test): a tiny volume and image, two frames, P <= 2."""
    big = dict(volume="builtin:marschner-lobb:256", image=(1024, 933), weak_base=1024,
               ranks=[1, 2, 4, 8], weak_ranks=[1, 2, 4, 8], comp_ranks=[2, 3, 4, 8],
               sim_ranks=[2, 4, 8, 16, 28, 32, 64, 128, 256, 1024, 4096, 32768])
    if mode == "quick":
        return dict(big, **QUICK)
    if mode == "full":
        return dict(big, frames=36, weak_frames=12, comp_frames=72, reps=3, pingpong=200)
    return dict(volume="builtin:marschner-lobb:32", image=(96, 88), weak_base=64, ranks=[1, 2],
                weak_ranks=[1, 2], comp_ranks=[2], sim_ranks=[2, 28, 64], frames=2, weak_frames=2,
                comp_frames=2, reps=1, pingpong=20)


# --quick's cuts, each where the figure still shows what it is for (the bench runs timed per group
# on the 2-core VM of docs/perf.md, before -> after: 309 s wall at load 6-8 -> 279 s at load 8-15,
# 186 -> 130 CPU seconds; ping-pong, simulations and report add about 30 s):
# - 4 rotating frames for brickray (strong, ert-off, renderers' brickray), 2 for weak scaling;
# - the baselines 1 timed frame after their first (sort-middle's frame is 12 s, its first 24 s);
# - weak scaling to P = 4 (2048^2): P = 8 at 2896^2 puts 8 ranks on 2 cores for 33 s and shows
#   the time-sharing, not the algorithm;
# - compositors at P <= 4 on ML 128^3 (comp_volume): compositing depends on the image and the
#   pixels the volume covers, the same as 256^3's (8 MB sent at P = 3 either way), and the smaller
#   volume cuts each run's set-up and render from 5.7 to 2.2 s; still two turns of 36 frames, as
#   bench/cost_report.sh runs and the full run does: the model predicts the steady frame, and
#   auto pays the first frames of each algorithm it comes to (10 frames, as this took before,
#   put auto at 1.14-1.20x the fastest at P = 3, 4 where two turns put it at 0.99-1.02x);
# - one run of each configuration, one ping-pong job a P.
QUICK = dict(frames=4, weak_frames=2, weak_ranks=[1, 2, 4], comp_ranks=[2, 3, 4], comp_frames=72,
             comp_volume="builtin:marschner-lobb:128", baseline_frames=1, reps=1, pingpong=200)


def configurations(p, cores):
    """Every bench run: (group, name, renderer, ranks, threads, image, frames, extra options)."""
    w, h = p["image"]
    runs = []
    # Figure 11/12/16: brickray one rank x every core against the baselines one rank a core.
    runs.append(("renderers", "brickray", "brickray", 1, cores, (w, h), p["frames"], []))
    for b in BASELINES:
        runs.append(("renderers", b, b, cores, 1, (w, h), p.get("baseline_frames", p["frames"]), []))
    # Strong scaling (figures 11, 13, 14): ranks x threads at the fixed image.
    for P in p["ranks"]:
        runs.append(("strong", f"{P}x1", "brickray", P, 1, (w, h), p["frames"], []))
    if cores > 1:
        runs.append(("strong", f"1x{cores}", "brickray", 1, cores, (w, h), p["frames"], []))
    # The strong-scaling targets with early termination off (--ert 1), P = 2 x 1 against 1 x 1.
    for P in (1, 2):
        runs.append(("ert-off", f"{P}x1", "brickray", P, 1, (w, h), p["frames"], ["--ert", "1"]))
    # Weak scaling (figure 15): 1024*sqrt(P) square.
    for P in p["weak_ranks"]:
        s = round(p["weak_base"] * math.sqrt(P))
        runs.append(("weak", f"{P}x1", "brickray", P, 1, (s, s), p["weak_frames"], []))
    # Compositors against P (figure 10, measured; the cost model's and the simulator's targets).
    for P in p["comp_ranks"]:
        for c in COMPOSITORS + ["auto"]:
            runs.append(("compositors", f"{P} {c}", "brickray", P, 1, (w, h), p["comp_frames"],
                         ["--compositor", c]))
    return runs


class Progress:
    def __init__(self, total):
        self.total, self.done, self.t0 = total, 0, time.monotonic()

    def say(self, what):
        self.done += 1
        m, s = divmod(int(time.monotonic() - self.t0), 60)
        print(f"evaluate [{self.done}/{self.total} {m}m{s:02d}s] {what}", file=sys.stderr, flush=True)


def mpirun(ranks, bound=False):
    """The launcher. bound: rank r on core r mod cores, the same in every job, for the compositor
    runs and their ping-pongs (one thread a rank), as bench/cost_report.sh runs them: unbound,
    whether ranks 0 and 1 shared a core changed from job to job, and with it their round trip
    (1 or 5.5 us), so a ping-pong and a run measured different links. Unbound for the others,
    whose ranks run several threads each."""
    bind = ["--bind-to", "core:overload-allowed", "--map-by", "core"] if bound else ["--bind-to", "none"]
    return ["mpirun", "--oversubscribe"] + bind + ["--allow-run-as-root", "-np", str(ranks)]


def volume_of(p, group):
    """The volume a group renders: the compositors may run on a smaller one (comp_volume)."""
    return p.get("comp_volume", p["volume"]) if group == "compositors" else p["volume"]


def bench(exe, p, cfg, rep, runs_dir):
    """One `brickray bench` run; returns its manifest entry (status ok, unavailable or failed)."""
    group, name, renderer, ranks, threads, (w, h), frames, extra = cfg
    slug = re.sub(r"[^a-z0-9]+", "-", f"{group}-{name}".lower()).strip("-")
    stats = os.path.join(runs_dir, f"{slug}.r{rep}.json")
    rel = os.path.relpath(stats, os.path.dirname(runs_dir))  # as the report names it
    volume = volume_of(p, group)
    launch = mpirun(ranks, bound=group == "compositors")
    cmd = launch + [exe, "bench", volume, "--size", f"{w}x{h}", "--threads", str(threads),
                           "--frames", str(frames), "--renderer", renderer, "-q", "--force",
                           "--stats", stats] + extra
    entry = dict(group=group, name=name, renderer=renderer, ranks=ranks, threads=threads,
                 volume=volume, image=[w, h], frames=frames, options=extra, rep=rep,
                 stats=rel, command=" ".join(["mpirun", "-np", str(ranks), "brickray"] +
                                             [rel if a == stats else a for a in cmd[len(launch) + 1:]]))
    r = subprocess.run(cmd, capture_output=True, text=True, env=mpi_env())
    lines = r.stderr.strip().splitlines()
    err = next((l for l in lines if l.startswith("brickray")), lines[-1] if lines else "")
    if r.returncode == 2 and renderer != "brickray" and "renderer" in r.stderr:
        entry.update(status="unavailable", error=err)  # this build has no such renderer yet
    elif r.returncode != 0 or not os.path.exists(stats):
        entry.update(status="failed", error=f"exit {r.returncode}: {err}")
    else:
        entry["status"] = "ok"
    return entry


def mpi_env():
    env = dict(os.environ, OMPI_MCA_rmaps_base_oversubscribe="1")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    return env


def pingpong_job(build, ranks, reps):
    """One job of the plain MPI ping-pong of bench/mpi between ranks 0 and 1 of `ranks` (the others
    wait), launched as the compositor runs are: (its table {bytes: one-way seconds, median and
    least}, the least one-way seconds of 8 B, the bandwidth of 1 MiB's least) -- the least round
    trip is what the link allows, one descheduled is only slower -- or None where it failed."""
    exe = os.path.join(build, "bench", "brickray_mpi_pingpong")
    if not os.access(exe, os.X_OK):
        return None
    r = subprocess.run(mpirun(ranks, bound=True) + [exe, str(reps)], capture_output=True, text=True,
                       env=mpi_env())
    job = pingpong.parse(r.stdout)
    if r.returncode != 0 or 8 not in job or (1 << 20) not in job:
        return None
    return job, job[8]["mpi_least_s"], job[1 << 20]["least_bytes_per_s"]


def pingpong_before(build, reps, ranks, jobs, out):
    """The ping-pong before the runs, `jobs` jobs at each P in `ranks`, as bench/cost_report.sh
    runs it: by P the median over the jobs of each job's least 8 B time and 1 MiB bandwidth (the
    local model's calibration takes the fewest ranks'); the first job's table for the report.
    Each compositor run also gets a job of its own just before it (the run's `link`): this VM's
    link between its two cores moved between 0.17 us / 20-25 GB/s and 0.37 us / 10 GB/s from one
    minute to the next, so a ping-pong minutes before a run can time another link."""
    if not os.access(os.path.join(build, "bench", "brickray_mpi_pingpong"), os.X_OK):
        return dict(status="missing", error="brickray_mpi_pingpong not built (BRICKRAY_BENCH=ON)")
    by_ranks, rows = {}, {}
    for P in ranks:
        least = []
        for _ in range(jobs):
            got = pingpong_job(build, P, reps)
            if got:
                rows = rows or got[0]
                least.append(got[1:])
        if least:
            by_ranks[P] = dict(alpha_s=statistics.median(a for a, _ in least),
                               bytes_per_s=statistics.median(b for _, b in least), jobs=len(least))
    ok = all(P in by_ranks for P in ranks)
    res = dict(status="ok" if ok else "failed", rows=rows, by_ranks=by_ranks)
    if not ok:
        res["error"] = "the ping-pong failed or printed no table"
    with open(out, "w") as f:
        json.dump(res, f, indent=1, sort_keys=True)
    return res


def simulate(exe, ranks, image, compositor, active, network, calibration=None):
    cmd = [exe, "simulate", "--ranks", str(ranks), "--image", image, "--compositor", compositor,
           "--active", f"{active:.6g}", "--network", network, "--json"]
    if calibration:  # a run's stats: the cost model's replay at its calibrated costs and layout
        cmd += ["--calibration", calibration]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: {r.stderr.strip()}")
    return json.loads(r.stdout)["seconds"]


def active_fractions(entries, out_dir):
    """The mean active fraction of a partial image at each P, as auto measured it (its reason)."""
    f = {}
    for e in entries:
        if e["group"] == "compositors" and e["status"] == "ok" and e["name"].endswith(" auto"):
            j = json.load(open(os.path.join(out_dir, e["stats"])))
            m = re.search(r"active ([0-9.]+)%", j.get("compositor_reason", ""))
            if m:
                f.setdefault(e["ranks"], []).append(float(m[1]) / 100)
    return {P: statistics.median(v) for P, v in f.items()}


def calibrate(base_net, pp, out):
    """The local network model with alpha and beta from the ping-pong (plain MPI, 8 B and 1 MiB);
    gamma and mu come from the compositor runs afterwards (measured_costs)."""
    net = json.load(open(base_net))
    by = {int(k): v for k, v in pp.get("by_ranks", {}).items()}
    if pp.get("status") == "ok" and by:
        two = by[min(by)]  # two ranks, a core each where there are two
        net["alpha_s"], net["bytes_per_s"] = two["alpha_s"], two["bytes_per_s"]
    with open(out, "w") as f:
        json.dump(net, f, indent=1)
    return net


def measured_costs(exe, image, entries, out_dir, path):
    """gamma and mu of the local model as brickray measured them on this machine at start-up:
    the median over the compositor runs of cost_s_per_pixel (blend) and of the mu that auto's
    reason names (a pixel encoded or copied). Nothing is fitted to the compositing times, so the
    report's comparison of simulated against measured compositing is a test of the model."""
    net = json.load(open(path))
    gammas, mus = [], []
    for e in entries:
        if e["group"] == "compositors" and e["status"] == "ok":
            j = json.load(open(os.path.join(out_dir, e["stats"])))
            gammas.append(j["cost_s_per_pixel"])
            m = re.search(r"mu ([0-9.e+-]+) Mpx/s", j.get("compositor_reason", ""))
            if m and float(m[1]) > 0:
                mus.append(1e-6 / float(m[1]))
    if gammas:
        net["seconds_per_pixel"] = statistics.median(gammas)
    if mus:
        net["seconds_per_pixel_copied"] = statistics.median(mus)
    net["about"] = (f"Calibrated by scripts/evaluate from this machine's runs: alpha "
                    f"{net['alpha_s'] * 1e6:.3g} us and beta {net['bytes_per_s'] / 1e9:.3g} GB/s from "
                    "the plain MPI ping-pong at the fewest ranks (8 B; 1 MiB; the least round trip of a job, "
                    "the median of the jobs), gamma "
                    f"({net['seconds_per_pixel'] * 1e9:.3g} ns a pixel blended) and mu "
                    f"({net.get('seconds_per_pixel_copied', 0) * 1e9:.3g} ns a pixel copied) the "
                    "medians of what the compositors measured at start-up; the memory system as in "
                    "bench/networks/local.json.")
    with open(path, "w") as fh:
        json.dump(net, fh, indent=1)
    return net


def simulations(exe, p, entries, out_dir, nets_dir, progress):
    image = "x".join(map(str, p["image"]))
    sims = {}
    for net in ("stampede2", "theta"):
        path = os.path.join(nets_dir, f"{net}.json")
        sims[net] = {c: {P: simulate(exe, P, image, c, 1.0, path) for P in p["sim_ranks"]}
                     for c in COMPOSITORS}
        progress.say(f"simulated {net}, P = {p['sim_ranks'][0]}..{p['sim_ranks'][-1]}")
    local = os.path.join(out_dir, "local-calibrated.json")
    measured_costs(exe, image, entries, out_dir, local)
    f = active_fractions(entries, out_dir)
    stats = {}
    for e in entries:
        if e["group"] == "compositors" and e["status"] == "ok":
            path = os.path.join(out_dir, e["stats"])
            if "cost_ops" in json.load(open(path)):
                stats[(e["ranks"], e["name"].split(" ", 1)[1])] = path
    sims["local"] = {c: {P: simulate(exe, P, image, c, f[P], local, stats.get((P, c)))
                         for P in sorted(f)} for c in COMPOSITORS}
    sims["local_active"] = f
    progress.say("simulated the local model at the measured P")
    with open(os.path.join(out_dir, "runs", "simulate.json"), "w") as fh:
        json.dump(sims, fh, indent=1, sort_keys=True)
    return sims


def main():
    ap = argparse.ArgumentParser(prog="scripts/evaluate", description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="few frames, one run each (<= 10 min)")
    ap.add_argument("--smoke", action="store_true", help=argparse.SUPPRESS)  # the test's size
    ap.add_argument("--out", default="eval", help="output folder (default eval)")
    ap.add_argument("--build", default="build/release", help="build folder (default build/release)")
    ap.add_argument("--report-only", action="store_true",
                    help="rewrite DIR/report.md and its plots from the runs already in DIR")
    ap.add_argument("--only", default="",
                    help="comma-separated groups (renderers, strong, ert-off, weak, compositors) to "
                         "run again into DIR's earlier run, keeping the other groups' runs")
    a = ap.parse_args()
    # The wall clock from scripts/evaluate's start (its set-up included), for the report.
    started = float(os.environ.get("BRICKRAY_EVALUATE_STARTED", time.time()))
    mode = "smoke" if a.smoke else "quick" if a.quick else "full"
    cores = os.cpu_count() or 1
    p = plan(mode, cores)
    out = os.path.abspath(a.out)
    runs_dir = os.path.join(out, "runs")
    os.makedirs(runs_dir, exist_ok=True)
    exe = os.path.abspath(os.path.join(a.build, "brickray"))
    here = os.path.dirname(os.path.abspath(__file__))
    nets = os.path.join(here, "..", "networks")
    manifest = os.path.join(runs_dir, "manifest.json")
    if not a.report_only:
        if not os.access(exe, os.X_OK):
            sys.exit(f"evaluate: {exe} is not built (scripts/build release)")
        mach = machine()  # the load average before the first run
        cfgs = configurations(p, cores)
        only = [g for g in a.only.split(",") if g]
        kept = []
        if only:
            unknown = sorted(set(only) - {c[0] for c in cfgs})
            if unknown or not os.path.exists(manifest):
                sys.exit(f"evaluate: --only needs an earlier run in {out} and groups of "
                         f"{sorted({c[0] for c in cfgs})} (got {', '.join(unknown) or 'no earlier run'})")
            old = json.load(open(manifest))
            if old["mode"] != mode:
                sys.exit(f"evaluate: the earlier run in {out} is a {old['mode']} run, not {mode}")
            kept = [e for e in old["runs"] if e["group"] not in only]
            cfgs = [c for c in cfgs if c[0] in only]
        progress = Progress(len(cfgs) * p["reps"] + 4)
        t0 = time.monotonic()
        pp = pingpong_before(os.path.abspath(a.build), p["pingpong"], p["comp_ranks"], p["reps"],
                      os.path.join(runs_dir, "pingpong.json"))
        progress.say(f"ping-pong: {pp['status']}")
        calibrate(os.path.join(nets, "local.json"), pp, os.path.join(out, "local-calibrated.json"))
        entries = list(kept)
        for rep in range(1, p["reps"] + 1):
            for cfg in cfgs:
                t_run = time.monotonic()
                link = pingpong_job(os.path.abspath(a.build), cfg[3], p["pingpong"]) \
                    if cfg[0] == "compositors" else None
                e = bench(exe, p, cfg, rep, runs_dir)
                if link:
                    e["link"] = dict(alpha_s=link[1], bytes_per_s=link[2])
                e["seconds"] = time.monotonic() - t_run
                entries.append(e)
                progress.say(f"{cfg[0]} {cfg[1]} ({cfg[3]} rank(s) x {cfg[4]} thread(s), "
                             f"{cfg[5][0]}x{cfg[5][1]}): {e['status']}"
                             + (f" ({e['error']})" if e["status"] != "ok" else ""))
        simulations(exe, p, entries, out, nets, progress)
        # With --only, the earlier run's time is that of the runs kept from it (each entry's own
        # seconds), not its whole wall time, which also held the groups run again here.
        kept_s = sum(e.get("seconds", 0) for e in kept)
        seconds = time.monotonic() - t0 + kept_s
        meta = dict(mode=mode, plan=p, cores=cores, machine=dict(mach, load_at_end=os.getloadavg()[0]),
                    seconds=seconds, wall_earlier_s=kept_s,
                    runs=entries, rerun=only)
        with open(manifest, "w") as f:
            json.dump(meta, f, indent=1)
        wall = report.write(out, started)
        meta["wall_s"] = wall  # for --report-only
        with open(manifest, "w") as f:
            json.dump(meta, f, indent=1)
    else:
        wall = report.write(out)
    m, s = divmod(int(round(time.time() - started)), 60)
    print(f"evaluate: wrote {os.path.join(out, 'report.md')}; wall time {m} min {s:02d} s"
          + (f" (the runs it reports: {wall / 60:.1f} min)" if a.report_only else "")
          + (f", with the earlier run's groups {wall / 60:.1f} min" if not a.report_only and only else ""),
          file=sys.stderr)


def machine():
    model = ""
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
        mem = next(int(l.split()[1]) for l in open("/proc/meminfo") if l.startswith("MemTotal"))
    except (OSError, StopIteration):
        mem = 0
    load = os.getloadavg()[0]
    mpi = subprocess.run(["mpirun", "--version"], capture_output=True, text=True).stdout.split("\n")[0]
    return dict(cpu=model, cores=os.cpu_count(), mem_gib=round(mem / 2**20, 1), load_at_start=load,
                mpi=mpi, date=time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()))


if __name__ == "__main__":
    main()

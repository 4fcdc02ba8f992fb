"""DIR/report.md and its plots from the runs evaluate.py left in DIR/runs (manifest.json, one
stats file a run, pingpong.json, simulate.json). Where a measurement was repeated, every row of
a configuration comes from its median run (by median frame time), named in the table of runs;
auto against the fastest compositor takes every repetition (autopick.py)."""
import json
import os
import statistics
import time

import autopick
import figures

COMPOSITORS = ["direct-send", "binary-swap", "radix-k", "tree", "reduce"]


def ms(s):
    return f"{1e3 * s:.2f}"


def mib(b):
    return f"{b / 2**20:.1f}"


class Runs:
    """The manifest's runs with their stats, the median repetition of each configuration."""

    def __init__(self, out):
        self.out = out
        self.meta = json.load(open(os.path.join(out, "runs", "manifest.json")))
        by = {}
        for e in self.meta["runs"]:
            if e["status"] == "ok":
                e["j"] = json.load(open(os.path.join(out, e["stats"])))
            by.setdefault((e["group"], e["name"]), []).append(e)
        self.by = {}
        for k, es in by.items():
            ok = sorted((e for e in es if e["status"] == "ok"), key=lambda e: e["j"]["median_frame_s"])
            self.by[k] = ok[(len(ok) - 1) // 2] if ok else es[0]

    def get(self, group, name):
        e = self.by.get((group, name))
        return e if e and e["status"] == "ok" else None

    def repetitions(self, group):
        """{name: [stats of every ok run of it, in the order they ran]}."""
        reps = {}
        for e in self.meta["runs"]:
            if e["group"] == group and e["status"] == "ok":
                reps.setdefault(e["name"], []).append(e["j"])
        return reps

    def group(self, group):
        return [e for (g, _), e in self.by.items() if g == group and e["status"] == "ok"]

    def status(self, group, name):
        e = self.by.get((group, name))
        return "not run" if e is None else e["status"] + (f": {e['error']}" if e.get("error") else "")


def label(e):
    return f"{e['ranks']}x{e['threads']}"


def verdict(ok):
    return "**met**" if ok else "**not met**"


def renderers_section(R, md, cap):
    bri = R.get("renderers", "brickray")
    rows, series = [], []
    md += ["## Frame rate while rotating: brickray against the baselines (figure 11)", "",
           "| renderer | ranks x threads | mean frame (s) | median frame (s) | frames/s | first frame (s) | "
           "peak RSS per rank (MiB) | summed (MiB) | stats |", "|---|---|---|---|---|---|---|---|---|"]
    for name in ["brickray", "sort-middle", "slivr"]:
        e = R.get("renderers", name)
        if not e:
            md.append(f"| {name} | | | | | | | | {R.status('renderers', name)} |")
            continue
        j = e["j"]
        md.append(f"| {name} | {label(e)} | {j['mean_frame_s']:.4f} | {j['median_frame_s']:.4f} | "
                  f"{j['fps']:.3f} | {j['first_frame_s']:.4f} | {mib(j['peak_rss_bytes_max'])} | "
                  f"{mib(j['peak_rss_bytes_sum'])} | `{e['stats']}` |")
        series.append((f"{name} ({label(e)})", name, j["frame_s"]))
        rows.append(e)
    if series:
        figures.rotation(series, os.path.join(R.out, "fig11_rotation.png"), cap)
        md += ["", "![frame rate while rotating](fig11_rotation.png)"]
    md += ["", "brickray runs one rank with every core as threads; the baselines one single-threaded "
           "rank a core (the paper's setting)."]
    # Figure 12: speed-ups.
    sp = []
    md += ["", "## Speed-up table (figure 12)", "",
           "Measured: the ratio of mean frame rates. Render + wait + composite: the ratio of the "
           "frame rates the stages alone would give (the paper's theoretical frame rate, everything "
           "else in the pipeline free).", "",
           "| brickray over | brickray frames/s | baseline frames/s | speed-up | render+wait+composite "
           "speed-up |", "|---|---|---|---|---|"]
    for b in ["sort-middle", "slivr"]:
        e = R.get("renderers", b)
        if not (bri and e):
            md.append(f"| {b} | | | | ({R.status('renderers', b)}) |")
            continue
        x = bri["j"]["fps"] / e["j"]["fps"]
        th = core_seconds(e["j"]) / core_seconds(bri["j"])
        sp.append((b, x, th))
        md.append(f"| {b} | {bri['j']['fps']:.3f} | {e['j']['fps']:.3f} | {x:.2f}x | {th:.2f}x |")
    if sp:
        figures.speedups(sp, os.path.join(R.out, "fig12_speedup.png"), cap)
        md += ["", "![speed-ups](fig12_speedup.png)"]
    return sp


def core_seconds(j):
    s = j["stages_mean_s"]
    return s["render"] + s["wait"] + s["composite"]


def scaling_section(R, md, cap, cores, weak_cap):
    md += ["", "## Strong scaling at the fixed image (figures 11, 13, 14)", "",
           f"Ranks x threads per rank; this machine has {cores} cores, so beyond {cores} the ranks "
           "time-share the cores (oversubscribed): there the frame time measures the time-sharing "
           "more than the algorithms.", "",
           "| ranks x threads | compositor | mean frame (s) | median (s) | render max (s) | wait (s) | "
           "composite (s) | other (s) | samples a rank min / max (M) | peak RSS per rank (MiB) | "
           "summed (MiB) |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    strong = sorted(R.group("strong"), key=lambda e: (e["ranks"] * e["threads"], -e["threads"]))
    pts, stage_rows = [], []
    for e in strong:
        j, s = e["j"], e["j"]["stages_mean_s"]
        md.append(f"| {label(e)} | {j['compositor']} | {j['mean_frame_s']:.4f} | {j['median_frame_s']:.4f} | "
                  f"{j['render_s_max']:.4f} | {s['wait']:.4f} | {s['composite']:.4f} | {s['other']:.5f} | "
                  f"{j['samples_per_rank_min'] / 1e6:.1f} / {j['samples_per_rank_max'] / 1e6:.1f} | "
                  f"{mib(j['peak_rss_bytes_max'])} | {mib(j['peak_rss_bytes_sum'])} |")
        pts.append((e["ranks"], e["threads"], j["mean_frame_s"], label(e)))
        stage_rows.append((label(e), s, j["mean_frame_s"]))
    one = R.get("strong", "1x1")
    if pts:
        w, h = strong[0]["image"]
        figures.scaling(pts, (1, one["j"]["mean_frame_s"]) if one else None, cores,
                        os.path.join(R.out, "strong.png"), f"Strong scaling, {w}x{h}",
                        "mean frame time (s)", cap)
        figures.stages(stage_rows, os.path.join(R.out, "fig13_stages_share.png"),
                       f"Share of the frame by stage, strong scaling {w}x{h} (figure 13)", cap, percent=True)
        figures.stages(stage_rows, os.path.join(R.out, "fig14_stages_strong.png"),
                       f"Seconds by stage, strong scaling {w}x{h} (figure 14)", cap)
        md += ["", "![strong scaling](strong.png)", "", "![stage shares](fig13_stages_share.png)",
               "", "![stages, strong scaling](fig14_stages_strong.png)"]
    weak = sorted(R.group("weak"), key=lambda e: e["ranks"])
    md += ["", "## Weak scaling: 1024·√P square (figure 15)", "",
           "| ranks x threads | image | compositor | mean frame (s) | render max (s) | wait (s) | composite (s) | "
           "sent by the busiest rank (MiB) | peak RSS per rank (MiB) |", "|---|---|---|---|---|---|---|---|---|"]
    wrows, wpts = [], []
    for e in weak:
        j, s = e["j"], e["j"]["stages_mean_s"]
        im = f"{e['image'][0]}x{e['image'][1]}"
        md.append(f"| {label(e)} | {im} | {j['compositor']} | {j['mean_frame_s']:.4f} | {j['render_s_max']:.4f} | "
                  f"{s['wait']:.4f} | {s['composite']:.4f} | {mib(j['composite_bytes_sent_max'])} | "
                  f"{mib(j['peak_rss_bytes_max'])} |")
        wrows.append((f"{label(e)}\n{im}", s, j["mean_frame_s"]))
        wpts.append((e["ranks"], e["threads"], j["mean_frame_s"], f"{label(e)}, {im}"))
    if weak:
        figures.scaling(wpts, None, cores, os.path.join(R.out, "weak.png"),
                        "Weak scaling (image 1024·√P square)", "mean frame time (s)", weak_cap)
        figures.stages(wrows, os.path.join(R.out, "fig15_stages_weak.png"),
                       "Seconds by stage, weak scaling (figure 15)", weak_cap)
        md += ["", "![weak scaling](weak.png)", "", "![stages, weak scaling](fig15_stages_weak.png)"]
    return one


def compositor_tables(R, sims):
    """{compositor or auto: {P: stats}} of the compositor runs."""
    t = {}
    for e in R.group("compositors"):
        P, c = e["name"].split(" ", 1)
        t.setdefault(c, {})[int(P)] = e["j"]
    return t


def compositors_section(R, md, cap, sims):
    t = compositor_tables(R, sims)
    local = {c: {int(P): v for P, v in by.items()} for c, by in sims.get("local", {}).items()}
    active = {int(P): v for P, v in sims.get("local_active", {}).items()}
    md += ["", "## Compositors against P: measured, cost model, simulator (figure 10, this machine)", "",
           "Measured: `composite_cpu_s_max_median` (the busiest rank's compositing work after the "
           "wait, its own bricks then the compositor, in CPU seconds less the seconds spun waiting; "
           "the median over frames), as bench/cost_report.sh compares; the wall time where ranks "
           "outnumber cores also holds the seconds a rank sat descheduled. Cost model: "
           "`composite_predicted_s_median` (the model on the costs calibrated on the run's frames "
           "before each, its median over frames). Simulated: `brickray simulate` on the local model "
           "calibrated here (`local-calibrated.json`: alpha and beta from the ping-pong, gamma and mu "
           "the compositors' start-up measurements; nothing fitted to these times), at the active "
           "fraction auto measured at that P.", "",
           "| P | compositor | measured (ms) | cost model (ms) | model / measured | simulated (ms) | "
           "simulated / measured | wait (ms) | sent, busiest rank (MiB) | alpha (us) | beta (GB/s) |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    meas, pred, checks = {}, {}, []
    ps = sorted({P for by in t.values() for P in by})
    for P in ps:
        for c in COMPOSITORS + ["auto"]:
            j = t.get(c, {}).get(P)
            if not j:
                continue
            m, pr = j["composite_cpu_s_max_median"], j["composite_predicted_s_median"]
            name = c if c != "auto" else f"auto → {j['compositor']}"
            sim = local.get(c, {}).get(P)
            if c != "auto":
                meas.setdefault(c, {})[P] = m
                pred.setdefault(c, {})[P] = pr
            checks.append((P, c, m, pr, sim))
            md.append(f"| {P} | {name} | {ms(m)} | {ms(pr)} | {pr / m:.2f} | "
                      f"{ms(sim) if sim is not None else ''} | {f'{sim / m:.2f}' if sim else ''} | "
                      f"{ms(j['stages_mean_s']['wait'])} | {mib(j['composite_bytes_sent_max'])} | "
                      f"{1e6 * j['cost_alpha_s']:.2f} | {j['cost_bytes_per_s'] / 1e9:.2f} |")
    if active:
        md += ["", "Active fraction of a partial image (auto's measurement): " +
               ", ".join(f"P = {P}: {100 * f:.1f}%" for P, f in sorted(active.items()))]
    if meas:
        figures.compositors_local(meas, local, pred, os.path.join(R.out, "fig10_local.png"), cap)
        md += ["", "![compositors on this machine](fig10_local.png)"]
    # Auto against the fastest measured at each P (bench/evaluate/autopick.py).
    reps, auto = R.repetitions("compositors"), []
    for P in ps:
        r = autopick.against_fastest({c: reps.get(f"{P} {c}", []) for c in COMPOSITORS},
                                     reps.get(f"{P} auto", []))
        if r:
            auto.append((P, r))
    return checks, auto


def simulated_section(R, md, sims):
    nets = [("Stampede2 model: fat tree, 28 nodes a leaf switch", "stampede2", 28, "28 nodes: one leaf"),
            ("Theta model: dragonfly, 384 nodes a group", "theta", 384, "384 nodes: one group")]
    have = [(title, {c: {int(P): v for P, v in sims[n][c].items()} for c in sims[n]}, k, kn)
            for title, n, k, kn in nets if n in sims]
    if not have:
        return
    w, h = R.meta["plan"]["image"]
    md += ["", f"## Compositors simulated to 32K ranks (figure 10): `brickray simulate`, {w}x{h}, every pixel active", ""]
    for (title, s, _, _), (_, n, _, _) in zip(have, nets):
        ps = sorted({P for by in s.values() for P in by})
        md += [f"{title} (`bench/networks/{n}.json`), ms a frame:", "",
               "| P | " + " | ".join(COMPOSITORS) + " |", "|---:|" + "---:|" * len(COMPOSITORS)]
        for P in ps:
            md.append(f"| {P} | " + " | ".join(ms(s[c][P]) for c in COMPOSITORS) + " |")
        md.append("")
    figures.compositors_simulated(have, os.path.join(R.out, "fig10_simulated.png"),
                                  f"one rank a node, {w}x{h}, every pixel active; parameters from bench/networks")
    md += ["![compositors simulated to 32K ranks](fig10_simulated.png)"]


def memory_section(R, md, cap):
    rows = []
    for name in ["brickray", "sort-middle", "slivr"]:
        e = R.get("renderers", name)
        if e:
            rows.append((f"{name} {label(e)}", name, e["j"]["peak_rss_bytes_max"], e["j"]["peak_rss_bytes_sum"]))
    for e in sorted(R.group("strong"), key=lambda e: (e["ranks"], e["threads"])):
        if e["ranks"] == 1 and e["threads"] > 1 and R.get("renderers", "brickray"):
            continue  # the same configuration as the renderers' brickray run, shown above
        rows.append((f"brickray {label(e)}", "brickray", e["j"]["peak_rss_bytes_max"], e["j"]["peak_rss_bytes_sum"]))
    if not rows:
        return
    figures.memory(rows, os.path.join(R.out, "fig16_memory.png"), cap)
    md += ["", "## Peak memory per rank and summed (figure 16)", "",
           "`peak_rss_bytes_max` and `peak_rss_bytes_sum` (getrusage on each rank).", "",
           "| configuration | per rank, largest (MiB) | summed over ranks (MiB) |", "|---|---|---|"]
    md += [f"| {r[0]} | {mib(r[2])} | {mib(r[3])} |" for r in rows]
    md += ["", "![memory](fig16_memory.png)"]


def pingpong_section(R, md):
    path = os.path.join(R.out, "runs", "pingpong.json")
    if not os.path.exists(path):
        return None
    pp = json.load(open(path))
    md += ["", "## Ping-pong and the calibrated local model", "",
           "`mpirun --bind-to core:overload-allowed --map-by core -np P "
           "build/release/bench/brickray_mpi_pingpong 200` (ranks 0 and 1 of a P-rank job, launched "
           "as the compositor runs are; the others wait): one-way seconds a message.", ""]
    if pp["status"] != "ok":
        md.append(f"Not run: {pp.get('error', pp['status'])}.")
        return pp
    md += ["| message (bytes) | plain MPI, median (us) | brickray's communicator, median (us) | "
           "plain MPI, least (us) |", "|---|---|---|---|"]
    for b, r in sorted(pp["rows"].items(), key=lambda kv: int(kv[0])):
        md.append(f"| {b} | {1e6 * r['mpi_s']:.2f} | {1e6 * r['comm_s']:.2f} | {1e6 * r['mpi_least_s']:.2f} |")
    md += ["", "Each compositor run is held against the ping-pong job run just before it (this "
           "VM's link between its cores changed from minute to minute), and these before the runs "
           "(the least round trip of a job, the median of the jobs) calibrate the local model: " + ", ".join(
               f"P = {P}: alpha {1e6 * v['alpha_s']:.2f} us (8 B), beta {v['bytes_per_s'] / 1e9:.2f} "
               f"GB/s (1 MiB), {v['jobs']} job(s)"
               for P, v in sorted(pp["by_ranks"].items(), key=lambda kv: int(kv[0]))) + "."]
    net = json.load(open(os.path.join(R.out, "local-calibrated.json")))
    md += ["", f"Calibrated local model (`local-calibrated.json`): alpha {1e6 * net['alpha_s']:.3g} us, "
           f"beta {net['bytes_per_s'] / 1e9:.3g} GB/s, gamma {1e9 * net['seconds_per_pixel']:.3g} ns a pixel blended, "
           f"mu {1e9 * net.get('seconds_per_pixel_copied', 0):.3g} ns a pixel copied, "
           f"memory system {net['shared_memory']['memory_bytes_per_s'] / 1e9:.3g} GB/s. {net.get('about', '')}"]
    return pp


def targets_section(R, md, sp, one, checks, auto, pp):
    md += ["## The issue's targets, as measured here", "", "| target | measured | verdict |", "|---|---|---|"]
    x = dict((b, (a, th)) for b, a, th in sp)
    if "sort-middle" in x:
        md.append(f"| brickray ≥ 10x sort-middle's frame rate | {x['sort-middle'][0]:.2f}x | {verdict(x['sort-middle'][0] >= 10)} |")
    if "slivr" in x:
        md.append(f"| brickray ≥ 1.5x slivr's frame rate | {x['slivr'][0]:.2f}x | {verdict(x['slivr'][0] >= 1.5)} |")
    bri, smid = R.get("renderers", "brickray"), R.get("renderers", "sort-middle")
    if bri and smid:
        r = smid["j"]["peak_rss_bytes_max"] / bri["j"]["peak_rss_bytes_max"]
        md.append(f"| sort-middle's peak memory per rank ≥ 10x brickray's | {r:.2f}x | {verdict(r >= 10)} |")
    for group, bound, what in [("strong", 0.7, "defaults"), ("ert-off", 0.6, "termination off (--ert 1)")]:
        a, b = R.get(group, "1x1"), R.get(group, "2x1")
        if a and b:
            r = b["j"]["mean_frame_s"] / a["j"]["mean_frame_s"]
            md.append(f"| frame at 2x1 ≤ {bound}x that of 1x1, {what} | {r:.2f}x "
                      f"({b['j']['mean_frame_s']:.3f} / {a['j']['mean_frame_s']:.3f} s) | {verdict(r <= bound)} |")
    cm = [(P, c, pr / m) for P, c, m, pr, _ in checks if P in (2, 3, 4) and c != "auto"]
    if cm:
        bad = [f"P={P} {c} {r:.2f}" for P, c, r in cm if abs(r - 1) > 0.2]
        md.append(f"| cost model within 20% of measured compositing, every compositor, P ∈ {{2, 3, 4}} | "
                  f"{len(cm) - len(bad)} of {len(cm)} within (predicted/measured "
                  f"{min(r for *_, r in cm):.2f}–{max(r for *_, r in cm):.2f}) | {verdict(not bad)} |")
    sm = [(P, c, s / m) for P, c, m, _, s in checks if s is not None and P <= 8 and c != "auto"]
    if sm:
        bad = [r for *_, r in sm if abs(r - 1) > 0.2]
        md.append(f"| simulator (local model calibrated here) within 20% of measured compositing, P ≤ 8 | "
                  f"{len(sm) - len(bad)} of {len(sm)} "
                  f"within (simulated/measured {min(r for *_, r in sm):.2f}–{max(r for *_, r in sm):.2f}) | "
                  f"{verdict(not bad)} |")
    for P, r in auto:
        own = (f"; auto's own runs {ms(r['own_s'])} ms, {r['own']:.2f}x {r['fastest']} "
               f"{ms(r['fastest_s'])} ms (paired by repetition {r['paired']:.2f}x)")
        if r["choice"] is not None:
            md.append(f"| auto's choice within 10% of the fastest, P = {P} | auto ran "
                      f"{autopick.picks_text(r['picks'])} (frames); those frames cost "
                      f"{ms(r['choice_s'])} ms with its choices, the fastest {r['choice_best']} "
                      f"{ms(r['choice_fastest_s'])} ms ({r['choice']:.2f}x){own} | "
                      f"{verdict(r['choice'] <= 1.1)} |")
        else:  # stats without per-frame figures: auto's own runs are all there is
            md.append(f"| auto within 10% of the fastest, P = {P} | auto → {r['picked']}{own} | "
                      f"{verdict(r['own'] <= 1.1)} |")
    if pp and pp.get("status") == "ok":
        # Each run's start-up alpha and beta against the ping-pong job just before it (its `link`),
        # else against the jobs of its P before the runs (Open MPI yields in its waits once ranks
        # outnumber cores, which the link then costs).
        by_p = {int(P): v for P, v in pp["by_ranks"].items()}
        runs = [(e["j"], e.get("link") or by_p.get(e["ranks"])) for e in R.group("compositors")]
        runs = [(j, l) for j, l in runs if l]
        if runs:
            ra = [j["cost_alpha_s"] / l["alpha_s"] for j, l in runs]
            rb = [j["cost_bytes_per_s"] / l["bytes_per_s"] for j, l in runs]
            ok_a = sum(1 for r in ra if 0.5 <= r <= 2)
            ok_b = sum(1 for r in rb if 0.5 <= r <= 2)
            md.append(f"| alpha and beta (each run's start-up measurement) within 2x of the ping-pong "
                      f"at its P | alpha {ok_a} of {len(runs)} runs ({min(ra):.2f}–{max(ra):.2f}x), "
                      f"beta {ok_b} of {len(runs)} ({min(rb):.2f}–{max(rb):.2f}x) | "
                      f"{verdict(ok_a == len(runs) and ok_b == len(runs))} |")
    md.append("")


def runs_section(R, md):
    md += ["", "## Every run", "", "The stats file of each run (under this folder) and its command; "
           "rows above come from the run marked *.", "",
           "| run | stats | status | mean frame (s) | frames/s | peak RSS per rank (MiB) | command |",
           "|---|---|---|---|---|---|---|"]
    chosen = {id(e) for e in R.by.values()}
    for e in R.meta["runs"]:
        mark = " *" if id(e) in chosen and R.meta["plan"]["reps"] > 1 else ""
        if e["status"] == "ok":
            j = e["j"]
            md.append(f"| {e['group']} {e['name']}{mark} | `{e['stats']}` | ok | {j['mean_frame_s']:.4f} | "
                      f"{j['fps']:.3f} | {mib(j['peak_rss_bytes_max'])} | `{e['command']}` |")
        else:
            md.append(f"| {e['group']} {e['name']} | | {e['status']}: {e.get('error', '')} | | | | `{e['command']}` |")


def write(out, started=None):
    """Writes DIR/report.md and its plots; `started` (time.time() when the command began) makes
    the report state the command's wall time, else it states the one the manifest recorded."""
    R = Runs(out)
    m, p = R.meta["machine"], R.meta["plan"]
    cores = R.meta["cores"]
    w, h = p["image"]
    cap = (f"{p['volume']}, {w}x{h}, {p['frames']} frames; {cores}-core {m['cpu']}, "
           f"load {m['load_at_start']:.1f}")
    sims = {}
    sp_path = os.path.join(out, "runs", "simulate.json")
    if os.path.exists(sp_path):
        sims = json.load(open(sp_path))
    body = []
    sp = renderers_section(R, body, cap)
    weak_cap = (f"{p['volume']}, 1024·√P square, {p['weak_frames']} frames; {cores}-core {m['cpu']}, "
                f"load {m['load_at_start']:.1f}")
    one = scaling_section(R, body, cap, cores, weak_cap)
    comp_volume = p.get("comp_volume", p["volume"])
    comp_cap = cap.replace(f"{p['volume']}, ", f"{comp_volume}, ", 1).replace(
        f"{p['frames']} frames", f"{p['comp_frames']} frames")
    checks, auto = compositors_section(R, body, comp_cap, sims)
    simulated_section(R, body, sims)
    memory_section(R, body, cap)
    pp = pingpong_section(R, body)
    runs_section(R, body)
    wall = (time.time() - started + R.meta.get("wall_earlier_s", 0) if started is not None
            else R.meta.get("wall_s", R.meta["seconds"]))
    md = [f"# brickray evaluation ({R.meta['mode']} run)", "",
          f"Made by `scripts/evaluate{' --quick' if R.meta['mode'] == 'quick' else ''}` on {m['date']}: "
          f"wall time {minutes(wall)} in all (set-up, runs and this report; the runs "
          f"{minutes(R.meta['seconds'])}), {cores} cores of {m['cpu']}, {m['mem_gib']} GiB, {m['mpi']}, "
          f"load average {m['load_at_start']:.1f} at the start and {m.get('load_at_end', float('nan')):.1f} at the end "
          "(other work shared the cores: timings at a load above the core count measure time-sharing)."
          f" Volume `{p['volume']}`, {w}x{h}, "
          f"{p['frames']} frames rotating (the baselines {p.get('baseline_frames', p['frames'])}, weak scaling "
          f"{p['weak_frames']} to P = {max(p.get('weak_ranks', p['ranks']))}, compositors {p['comp_frames']}"
          + (f" of `{comp_volume}`" if comp_volume != p["volume"] else "") + "), "
          f"{p['reps']} run(s) of each configuration. Every rank runs under `mpirun --oversubscribe "
          "--bind-to none`, but the compositor runs and their ping-pongs (one thread a rank) under "
          "`--bind-to core:overload-allowed --map-by core` (rank r on core r mod cores, the same in "
          "every job); configurations with more ranks x threads than cores time-share them."
          + (f" The groups {', '.join(R.meta['rerun'])} were run again into this folder later (`--only`)."
             if R.meta.get("rerun") else ""), ""]
    targets_section(R, md, sp, one, checks, auto, pp)
    with open(os.path.join(out, "report.md"), "w") as f:
        f.write("\n".join(md + body) + "\n")
    return wall


def minutes(s):
    m, s = divmod(int(round(s)), 60)
    return f"{m} min {s:02d} s"

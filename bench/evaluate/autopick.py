"""auto against the fastest compositor, from the repetitions of bench runs at one P, computed in one
place for scripts/evaluate and bench/cost_report.sh.

Frame i of every bench run of one configuration is the same view, and the stats carry each
frame's compositing work (composite_cpu_s_frames: the busiest rank's CPU seconds, waits and spin
excluded) and the compositor that ran it (compositor_frames: auto's choice of that frame). So:

- cost[c][i], compositor c's work on frame i: the median over c's repetitions;
- the fastest compositor: the least median over frames of cost[c];
- auto's choice: per repetition of auto, the median over frames of cost[pick_i][i] -- what the
  frames auto composited would have cost with the compositor it chose for each, measured in that
  compositor's own runs -- and its median over auto's repetitions. This is the issue's "auto's
  choice within 10% of the fastest measured": it judges the choice, with the same per-frame
  costs on both sides of the ratio;
- auto's own runs: the median over its repetitions of composite_cpu_s_max_median, against the
  fastest's, and paired: repetition r of auto against repetition r of the fastest (run minutes
  apart rather than a whole evaluation's repetition apart), the median of those ratios. These hold
  the machine's run-to-run spread (the same compositor's median moved by up to 25% between runs
  on the 2-core VM of docs/perf.md) and what auto's own frames cost beyond the choice (its
  predictions, the first frames of a compositor it switches to).
"""
import statistics


def frames(j):
    """(per-frame work, per-frame compositor) of a stats file, or None if it has none."""
    w, c = j.get("composite_cpu_s_frames"), j.get("compositor_frames")
    return (w, c) if w and c and len(w) == len(c) else None


def against_fastest(named, auto):
    """named: {compositor: [stats of its repetitions, in order]}, auto: [auto's stats, in order].
    None if either is empty; otherwise a dict: fastest, fastest_s (its median over repetitions of
    composite_cpu_s_max_median), own_s (auto's), own (own_s / fastest_s), paired (median of the
    per-repetition ratios), picks ({compositor: frames auto ran it, over its repetitions}), the
    last repetition's pick (picked), and where every run has per-frame figures choice_s /
    choice_fastest_s / choice (the per-frame costing above; else None)."""
    named = {c: js for c, js in named.items() if js}
    if not named or not auto:
        return None
    med = {c: statistics.median(j["composite_cpu_s_max_median"] for j in js) for c, js in named.items()}
    fastest = min(med, key=med.get)
    own_s = statistics.median(j["composite_cpu_s_max_median"] for j in auto)
    pairs = [a["composite_cpu_s_max_median"] / f["composite_cpu_s_max_median"]
             for a, f in zip(auto, named[fastest]) if f["composite_cpu_s_max_median"] > 0]
    r = dict(fastest=fastest, fastest_s=med[fastest], own_s=own_s, own=own_s / med[fastest],
             paired=statistics.median(pairs) if pairs else None, picked=auto[-1]["compositor"],
             picks={}, choice=None, choice_s=None, choice_fastest_s=None)
    per = {c: [frames(j) for j in js] for c, js in named.items()}
    mine = [frames(j) for j in auto]
    for f in mine:
        for c in (f[1] if f else []):
            r["picks"][c] = r["picks"].get(c, 0) + 1
    every = [f for fs in per.values() for f in fs] + mine
    if any(f is None for f in every) or len({len(f[0]) for f in every}) != 1:
        return r
    n = len(every[0][0])
    cost = {c: [statistics.median(f[0][i] for f in fs) for i in range(n)] for c, fs in per.items()}
    typical = {c: statistics.median(v) for c, v in cost.items()}
    best = min(typical, key=typical.get)
    chosen = []
    for f in mine:
        if any(c not in cost for c in f[1]):
            return r
        chosen.append(statistics.median(cost[c][i] for i, c in enumerate(f[1])))
    choice_s = statistics.median(chosen)
    r.update(choice_s=choice_s, choice_fastest_s=typical[best], choice=choice_s / typical[best],
             choice_best=best)
    return r


def picks_text(picks):
    """'reduce 52, direct-send 20' (most frames first)."""
    return ", ".join(f"{c} {k}" for c, k in sorted(picks.items(), key=lambda x: -x[1]))

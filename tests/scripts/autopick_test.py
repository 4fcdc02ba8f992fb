"""bench/evaluate/autopick.py on synthetic stats whose answers are worked out by hand: auto's
choice costed frame by frame from the other compositors' runs of the same frames, its own runs
against the fastest's (median and paired by repetition), and the fallback to its own runs where a
stats file has no per-frame figures. Usage: autopick_test.py SOURCE"""
import os
import sys

sys.path.insert(0, os.path.join(sys.argv[1], "bench", "evaluate"))
import autopick  # noqa: E402

fails = []


def check(ok, what):
    print(("ok    " if ok else "FAIL  ") + what)
    if not ok:
        fails.append(what)


def run(frames, picks, median=None):
    """A stats file: per-frame work (ms) and compositors, its median as the run's figure."""
    w = [f * 1e-3 for f in frames]
    m = sorted(w)[(len(w) - 1) // 2] if median is None else median * 1e-3
    return dict(composite_cpu_s_frames=w, compositor_frames=picks, compositor=picks[-1],
                composite_cpu_s_max_median=m)


# Four frames. reduce: 4, 4, 8, 8 ms; direct-send: 6, 6, 5, 5 (direct-send wins the last two).
# Two repetitions of each, the second 10% slower throughout (the machine's drift).
R = ["reduce"] * 4
D = ["direct-send"] * 4
named = {"reduce": [run([4, 4, 8, 8], R), run([4.4, 4.4, 8.8, 8.8], R)],
         "direct-send": [run([6, 6, 5, 5], D), run([6.6, 6.6, 5.5, 5.5], D)]}
# Per-frame medians over the repetitions: reduce 4.2, 4.2, 8.4, 8.4 (median 6.3), direct-send
# 6.3, 6.3, 5.25, 5.25 (median 5.775): direct-send is the fastest.
# An auto that picks the better of the two on every frame: its frames cost 4.2, 4.2, 5.25, 5.25,
# median 4.725 -> 4.725 / 5.775 = 0.818.
smart = [run([4.1, 4.1, 5.2, 5.2], R[:2] + D[:2])] * 2
r = autopick.against_fastest(named, smart)
check(r["choice_best"] == "direct-send" and abs(r["choice"] - 4.725 / 5.775) < 1e-9,
      f"a per-frame best choice costs 0.818x the fastest ({r['choice']:.4f}, {r['choice_best']})")
check(r["picks"] == {"reduce": 4, "direct-send": 4}, f"the picks counted over the repetitions ({r['picks']})")
# An auto that picks the worse on every frame: 6.3, 6.3, 8.4, 8.4 -> median 7.35 / 5.775 = 1.273.
# Its own runs are made fast (4 ms) so that only the per-frame costing can catch the bad choice.
bad = [run([6, 6, 8, 8], D[:2] + R[:2], median=4)] * 2
r = autopick.against_fastest(named, bad)
check(abs(r["choice"] - 7.35 / 5.775) < 1e-9 and r["choice"] > 1.1,
      f"a per-frame worst choice costs 1.27x, over 10% ({r['choice']:.4f})")
# Own runs: a run's figure is its median over frames (the lower middle here): direct-send 5 and
# 5.5 (median over repetitions 5.25), reduce 4 and 4.4 (4.2), so by the runs' figure reduce is
# the fastest. auto's own 4 and 4 -> 4 / 4.2; paired 4 / 4 and 4 / 4.4.
check(r["fastest"] == "reduce" and abs(r["own"] - 4.0 / 4.2) < 1e-9,
      f"own runs against the fastest's median ({r['fastest']} {r['own']:.4f})")
check(abs(r["paired"] - 0.5 * (1 + 4 / 4.4)) < 1e-9, f"paired by repetition ({r['paired']:.4f})")
# Without per-frame figures (stats from before they were written) there is no choice costing.
old = {c: [{k: v for k, v in j.items() if k != "composite_cpu_s_frames"} for j in js] for c, js in named.items()}
r = autopick.against_fastest(old, smart)
check(r["choice"] is None and r["own"] > 0, "no per-frame figures: the choice is not costed")
# A run of a different frame count cannot be paired frame by frame.
r = autopick.against_fastest(named, [run([4, 4], R[:2])])
check(r["choice"] is None, "different frame counts: the choice is not costed")
check(autopick.against_fastest({}, smart) is None and autopick.against_fastest(named, []) is None,
      "nothing to compare: None")
check(autopick.picks_text({"reduce": 3, "tree": 9}) == "tree 9, reduce 3", "picks, most frames first")
sys.exit(1 if fails else 0)

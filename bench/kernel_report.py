#!/usr/bin/env python3
"""The table of bench/kernel_report.sh: reads the folder of one run and prints issue 10's targets
as markdown, each with its goal, the figure measured and met / not met.

Usage: kernel_report.py DIR   (DIR as bench/kernel_report.sh leaves it)
"""

import glob
import json
import os
import re
import statistics
import sys

import numpy as np


def load(path):
    with open(path) as f:
        return json.load(f)


def microbench(path):
    """{case: entry} from Google Benchmark's JSON: the median aggregate, or the single run."""
    runs = {}
    for e in load(path)["benchmarks"]:
        name = e.get("run_name", e["name"]).split("/")[1]  # renderBench/CASE[/iterations:N]
        if e.get("aggregate_name") == "median" or (e.get("run_type") == "iteration" and name not in runs):
            runs[name] = e
    return runs


def read_png(path):
    """RGB uint8 array (rows top to bottom) through VTK's PNG reader (no Pillow needed)."""
    from vtkmodules.vtkIOImage import vtkPNGReader
    from vtkmodules.util import numpy_support
    r = vtkPNGReader()
    r.SetFileName(path)
    r.Update()
    img = r.GetOutput()
    w, h, _ = img.GetDimensions()
    a = numpy_support.vtk_to_numpy(img.GetPointData().GetScalars()).reshape(h, w, -1)
    return a[::-1, :, :3].astype(np.int32)


def picture_diff(a_path, b_path):
    """Mean and max |difference| (0..255, largest channel) over pixels non-black in either."""
    a, b = read_png(a_path), read_png(b_path)
    lit = (a.sum(axis=2) > 0) | (b.sum(axis=2) > 0)
    d = np.abs(a - b).max(axis=2)[lit]
    return float(d.mean()), int(d.max()), float((d > 8).mean()), int(lit.sum())


def cpu_s(path):
    """User + system seconds from GNU time's "%U %S" (its last line)."""
    u, s = open(path).read().split("\n")[-2].split()
    return float(u) + float(s)


def cpu_ratio(d, m, t, v):
    """VTK's CPU per frame / brickray's over the same views (all frames but the last): the work
    each does, which the machine's load does not change as it changes wall time."""
    n = v["frames"]
    if n < 2 or "frame_cpu_seconds" not in v:
        return float("nan"), float("nan")
    one = cpu_s(os.path.join(d, f"pair_br_one_t{t}.cpu"))
    br = statistics.mean(cpu_s(os.path.join(d, f"pair_br_{m}_t{t}_{s}.cpu")) - one for s in "ab") / (n - 1)
    vtk = sum(v["frame_cpu_seconds"][:-1]) / (n - 1)
    return vtk, br


def verdict(ok):
    return "**met**" if ok else "**not met**"


def kernel_rows(mb):
    """(a): classified samples per CPU second of the process, one thread unless named."""
    cpu = {k: v["Msamples_per_cpu_s"] for k, v in mb.items()}
    f32, dflt, sh = cpu["ml256_f32_raw"], cpu["ml256_f32_default"], cpu["ml256_f32_shade"]
    rows = [("ML 256³ f32, 1 thread, skipping + termination off", "≥ 200 M samples/s/core (goal 300 M)",
             f"{f32:.0f} M", verdict(f32 >= 200))]
    for k, label in (("ml256_u8_raw", "uint8"), ("ml256_i16_raw", "int16")):
        rows.append((f"ML 256³ {label}, same settings", "≥ f32 raw",
                     f"{cpu[k]:.0f} M ({cpu[k] / f32:.2f}× f32)", verdict(cpu[k] >= f32)))
    rows.append(("ML 256³ f32, default skipping + termination", "≥ 0.9× raw",
                 f"{dflt:.0f} M ({dflt / f32:.2f}×)", verdict(dflt >= 0.9 * f32)))
    rows.append(("ML 256³ f32 `--shade` (defaults)", "≥ 80 M samples/s/core", f"{sh:.0f} M", verdict(sh >= 80)))
    big = "ML 1024³ (4 GiB brick) f32 raw, same run"
    if "ml1024_f32_raw" in mb:
        r = cpu["ml1024_f32_raw"] / f32
        rows.append((big, "≥ 0.8× ML 256³", f"{cpu['ml1024_f32_raw']:.0f} M ({r:.2f}×)", verdict(r >= 0.8)))
        if "ml1024_f32_raw_noprefetch" in mb:  # the default prefetches in bricks this large
            n = cpu["ml1024_f32_raw_noprefetch"]
            rows.append(("ML 1024³ f32 raw without software prefetch, same run", "say it",
                         f"{n:.0f} M ({n / f32:.2f}×; prefetch {cpu['ml1024_f32_raw'] / n:.2f}×)", "reported"))
    else:
        rows.append((big, "≥ 0.8× ML 256³", "skipped (memory)", "not measured"))
    # The same frame with 1 and 2 threads: the ratio of wall times is the ratio of samples/s.
    two = mb["ml256_f32_raw"]["real_time"] / mb["ml256_f32_raw_2threads"]["real_time"]
    rows.append(("2 threads / 1 thread, f32 raw frame (wall)", "≥ 1.9×",
                 f"{two:.2f}× ({cpu['ml256_f32_raw_2threads']:.0f} M per busy core)", verdict(two >= 1.9)))
    return rows


def frame_rows(bj):
    """(b): first / steady frame and peak RSS of `brickray bench` at its defaults."""
    ff = bj["first_frame_s"] / bj["mean_frame_s"]
    w, h = bj["image"]
    ref = bj["read_bytes_max"] + 2 * w * h * 16  # the brick's data + two float RGBA framebuffers
    rss = bj["peak_rss_bytes_max"] / ref
    return [(f"first frame / steady (mean of {bj['frames']}), `brickray bench` defaults, "
             f"{bj['threads_per_rank']} threads", "≤ 2",
             f"{bj['first_frame_s']:.3f} / {bj['mean_frame_s']:.3f} s = {ff:.2f}", verdict(ff <= 2)),
            ("peak RSS / (data + 2 float framebuffers)", "≤ 1.3",
             f"{bj['peak_rss_bytes_max'] / 2**20:.1f} / {ref / 2**20:.1f} MiB = {rss:.2f}", verdict(rss <= 1.3))]


def vtk_pairs(d):
    """(c): each VTK run with the brickray runs around it: (mapper, threads, VTK stats, brickray mean
    and median frame and first frame, picture difference, (VTK, brickray) CPU per frame)."""
    pairs = []
    for p in sorted(glob.glob(os.path.join(d, "vtk_*_t*.json"))):
        m, t = re.match(r"vtk_(\w+)_t(\d+)\.json", os.path.basename(p)).groups()
        v = load(p)
        br = [load(os.path.join(d, f"pair_br_{m}_t{t}_{s}.json")) for s in "ab"]
        pic = picture_diff(os.path.join(d, "brickray.png"), os.path.join(d, f"vtk_{m}_t{t}.png"))
        pairs.append(dict(mapper=m, threads=int(t), vtk=v, pic=pic, cpu=cpu_ratio(d, m, t, v),
                          mean=statistics.mean(j["mean_frame_s"] for j in br),
                          median=statistics.median([x for j in br for x in j["frame_s"]]),
                          first=statistics.mean(j["first_frame_s"] for j in br)))
    return pairs


def vtk_rows(pairs):
    rows = []
    for p in pairs:
        v = p["vtk"]
        ratio = v["mean_frame_s"] / p["mean"]
        got = (f"{ratio:.1f}× (mean {v['mean_frame_s']:.3f} vs {p['mean']:.3f} s; "
               f"CPU per frame {p['cpu'][0] / p['cpu'][1]:.1f}×)")
        if p["mapper"] == "fixed":
            rows.append((f"frame vs VTK {v['mapper']} (CPU), {p['threads']} thread(s)", "≥ 10×", got,
                         verdict(ratio >= 10)))
        else:
            gl = v["gl_renderer"].split(" (")[0]
            rows.append((f"frame vs VTK {v['mapper']} on {gl}, {p['threads']} thread(s)", "say the ratio", got,
                         "reported"))
    worst = max(p["pic"][0] for p in pairs)
    rows.append(("pictures: brickray vs each VTK mapper, first view", "mean abs diff ≤ 3/255 over lit pixels",
                 f"worst mean {worst:.2f}/255", verdict(worst <= 3)))
    return rows


def print_header(meta):
    wall = float(meta["wall_s"])
    others = float(meta["busy_s"]) - float(meta["own_cpu_s"])
    print(f"# Issue 10 targets: bench/kernel_report.sh ({'--quick' if meta['quick'] == '1' else 'full'})")
    print()
    print(f"{meta['date']}, commit {meta['commit']}, {meta['machine']}; took {wall:.0f} s; load average "
          f"{meta['load_start'].split()[0]} at the start, {meta['load_end'].split()[0]} at the end; other "
          f"processes used {others:.0f} CPU-s during the run ({others / wall:.2f} cores on average).")
    if others / wall > 0.1:
        print()
        print(f"**Not a quiet run:** other processes kept {others / wall:.2f} of {meta['machine'].split()[0]} "
              "cores busy, so the wall-clock rows (2 threads, thread scaling, first frame, the VTK ratios) say "
              "more about the load than about the renderers; the per-core rows and the CPU per frame "
              "(CPU seconds) hold.")


def print_details(d, mb, scale, pairs, reps):
    print()
    print("Micro-benchmarks (`brickray_microbench`, 1024x933, orbit view, one thread unless named; "
          f"median of {reps}; M samples per CPU second of the process, and the frame's wall time):")
    print()
    print("| case | M samples/s/core | frame (wall) | frame (CPU of the main thread) |")
    print("|---|---|---|---|")
    for k, e in mb.items():
        u = e["time_unit"]
        print(f"| {k} | {e['Msamples_per_cpu_s']:.1f} | {e['real_time']:.0f} {u} | {e['cpu_time']:.0f} {u} |")
    rss = int(open(os.path.join(d, "microbench_rss_kib.txt")).read().split()[-1])
    print()
    print(f"The micro-benchmark process peaked at {rss / 2**20:.1f} GiB resident.")
    print()
    print("Thread scaling (`brickray bench builtin:marschner-lobb:256 --size 1024x933 --ert 1 --empty-skip 0 "
          "--threads T`, samples per second of the mean frame):")
    print()
    print("| threads | M samples/s | speed-up | per thread |")
    print("|---|---|---|---|")
    for t in sorted(scale):
        s = scale[t] / scale[1]
        print(f"| {t} | {scale[t] / 1e6:.0f} | {s:.2f}× | {s / t:.2f} |")
    print()
    print("VTK against brickray (`bench/paraview_baseline.py --mapper M --threads T`, VTK "
          f"{pairs[0]['vtk']['vtk_version']}, under xvfb-run; brickray `bench ... --opacity ramp:0.1,1,0.5 "
          "--threads T` with its default termination, the mean of the runs just before and just after; CPU per "
          "frame: the process's CPU over all frames but the last, for brickray its run's CPU minus that of a "
          "one-frame run, which the load changes far less than wall time):")
    print()
    print("| mapper | threads | frames | VTK mean / median frame | brickray mean / median | ratio mean (median) "
          "| CPU per frame VTK / brickray | VTK first render | brickray first frame "
          "| picture mean / max abs diff, % > 8/255 |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for p in pairs:
        v, (vc, bc), pic = p["vtk"], p["cpu"], p["pic"]
        print(f"| {v['mapper']} | {p['threads']} | {v['frames']} "
              f"| {v['mean_frame_s']:.3f} / {v['median_frame_s']:.3f} s | {p['mean']:.3f} / {p['median']:.3f} s "
              f"| {v['mean_frame_s'] / p['mean']:.1f}× ({v['median_frame_s'] / p['median']:.1f}×) "
              f"| {vc:.3f} / {bc:.3f} s = {vc / bc:.2f}× | {v['first_render_s']:.2f} s | {p['first']:.2f} s "
              f"| {pic[0]:.2f} / {pic[1]}, {100 * pic[2]:.1f} % |")
    print()
    ph = [line.split() for line in open(os.path.join(d, "phases.txt"))]
    print("Phases: " + ", ".join(f"{a[0]} {float(b[1]) - float(a[1]):.0f} s (load {a[2]})"
                                 for a, b in zip(ph, ph[1:])))


def main():
    d = sys.argv[1]
    meta = dict(line.rstrip("\n").split(" ", 1) for line in open(os.path.join(d, "meta.txt")))
    mb = microbench(os.path.join(d, "microbench.json"))
    scale = {}  # (d) threads -> samples/s of the mean frame
    for p in glob.glob(os.path.join(d, "scaling_t*.json")):
        j = load(p)
        scale[j["threads_per_rank"]] = j["samples_per_s"]
    top = max(scale)
    pairs = vtk_pairs(d)
    rows = kernel_rows(mb) + frame_rows(load(os.path.join(d, "bench_default.json")))
    rows.append((f"thread scaling 1 → {top} (raw, `brickray bench`)", f"curve to nproc = {top}",
                 f"{scale[top] / scale[1]:.2f}× at {top}", "see the curve"))
    rows += vtk_rows(pairs)

    print_header(meta)
    print()
    print("| target | goal | measured | |")
    print("|---|---|---|---|")
    for r in rows:
        print("| " + " | ".join(r) + " |")
    print_details(d, mb, scale, pairs, 1 if meta["quick"] == "1" else 3)
    return 0


if __name__ == "__main__":
    sys.exit(main())

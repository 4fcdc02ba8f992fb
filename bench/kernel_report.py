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


def verdict(ok):
    return "**met**" if ok else "**not met**"


def main():
    d = sys.argv[1]
    meta = dict(line.rstrip("\n").split(" ", 1) for line in open(os.path.join(d, "meta.txt")))
    wall = float(meta["wall_s"])
    others = float(meta["busy_s"]) - float(meta["own_cpu_s"])
    rows = []  # (target, goal, measured, verdict)

    # ---- (a) micro-benchmarks: classified samples per CPU second of the process, one thread ----
    mb = microbench(os.path.join(d, "microbench.json"))
    cpu = {k: v["Msamples_per_cpu_s"] for k, v in mb.items()}
    f32 = cpu["ml256_f32_raw"]
    rows.append(("ML 256³ f32, 1 thread, skipping + termination off", "≥ 200 M samples/s/core (goal 300 M)",
                 f"{f32:.0f} M", verdict(f32 >= 200)))
    for k, label in (("ml256_u8_raw", "uint8"), ("ml256_i16_raw", "int16")):
        rows.append((f"ML 256³ {label}, same settings", "≥ f32 raw", f"{cpu[k]:.0f} M ({cpu[k] / f32:.2f}× f32)",
                     verdict(cpu[k] >= f32)))
    dflt = cpu["ml256_f32_default"]
    rows.append(("ML 256³ f32, default skipping + termination", "≥ 0.9× raw",
                 f"{dflt:.0f} M ({dflt / f32:.2f}×)", verdict(dflt >= 0.9 * f32)))
    sh = cpu["ml256_f32_shade"]
    rows.append(("ML 256³ f32 `--shade` (defaults)", "≥ 80 M samples/s/core", f"{sh:.0f} M", verdict(sh >= 80)))
    if "ml1024_f32_raw" in mb:
        big = cpu["ml1024_f32_raw"]
        rows.append(("ML 1024³ (4 GiB brick) f32 raw, same run", "≥ 0.8× ML 256³",
                     f"{big:.0f} M ({big / f32:.2f}×)", verdict(big >= 0.8 * f32)))
    else:
        rows.append(("ML 1024³ (4 GiB brick) f32 raw, same run", "≥ 0.8× ML 256³", "skipped (memory)", "not measured"))
    # The same frame with 1 and 2 threads: the ratio of wall times is the ratio of samples/s.
    two = mb["ml256_f32_raw"]["real_time"] / mb["ml256_f32_raw_2threads"]["real_time"]
    rows.append(("2 threads / 1 thread, f32 raw frame (wall)", "≥ 1.9×",
                 f"{two:.2f}× ({cpu['ml256_f32_raw_2threads']:.0f} M per busy core)", verdict(two >= 1.9)))

    # ---- (b) brickray bench at its defaults ----
    bj = load(os.path.join(d, "bench_default.json"))
    ff = bj["first_frame_s"] / bj["mean_frame_s"]
    w, h = bj["image"]
    ref = bj["read_bytes_max"] + 2 * w * h * 16  # the brick's data + two float RGBA framebuffers
    rss = bj["peak_rss_bytes_max"] / ref
    rows.append((f"first frame / steady (mean of {bj['frames']}), `brickray bench` defaults, {bj['threads_per_rank']} threads",
                 "≤ 2", f"{bj['first_frame_s']:.3f} / {bj['mean_frame_s']:.3f} s = {ff:.2f}", verdict(ff <= 2)))
    rows.append(("peak RSS / (data + 2 float framebuffers)", "≤ 1.3",
                 f"{bj['peak_rss_bytes_max'] / 2**20:.1f} / {ref / 2**20:.1f} MiB = {rss:.2f}", verdict(rss <= 1.3)))

    # ---- (d) thread scaling ----
    scale = {}
    for p in glob.glob(os.path.join(d, "scaling_t*.json")):
        j = load(p)
        scale[j["threads_per_rank"]] = j["samples_per_s"]
    ts = sorted(scale)
    top = ts[-1]
    rows.append((f"thread scaling 1 → {top} (raw, `brickray bench`)", f"curve to nproc = {top}",
                 f"{scale[top] / scale[1]:.2f}× at {top}", "see the curve"))

    # ---- (c) VTK's mappers: frame time ratio VTK / brickray (> 1: brickray faster) ----
    pairs = []
    for p in sorted(glob.glob(os.path.join(d, "vtk_*_t*.json"))):
        m, t = re.match(r"vtk_(\w+)_t(\d+)\.json", os.path.basename(p)).groups()
        v = load(p)
        br = [load(os.path.join(d, f"pair_br_{m}_t{t}_{s}.json")) for s in "ab"]
        br_mean = statistics.mean(j["mean_frame_s"] for j in br)
        br_med = statistics.median([x for j in br for x in j["frame_s"]])
        pic = picture_diff(os.path.join(d, "brickray.png"), os.path.join(d, f"vtk_{m}_t{t}.png"))
        pairs.append((m, int(t), v, br_mean, br_med, pic))
        ratio = v["mean_frame_s"] / br_mean
        if m == "fixed":
            rows.append((f"frame vs VTK {v['mapper']} (CPU), {t} thread(s)", "≥ 10×",
                         f"{ratio:.1f}× (mean {v['mean_frame_s']:.3f} vs {br_mean:.3f} s)", verdict(ratio >= 10)))
        else:
            rows.append((f"frame vs VTK {v['mapper']} on {v['gl_renderer'].split(' (')[0]}, {t} thread(s)",
                         "say the ratio", f"{ratio:.1f}× (mean {v['mean_frame_s']:.3f} vs {br_mean:.3f} s)", "reported"))
    worst = max(p[5][0] for p in pairs)
    rows.append(("pictures: brickray vs each VTK mapper, first view", "mean |Δ| ≤ 3/255 over lit pixels",
                 f"worst mean {worst:.2f}/255", verdict(worst <= 3)))

    print(f"# Issue 10 targets: bench/kernel_report.sh ({'--quick' if meta['quick'] == '1' else 'full'})")
    print()
    print(f"{meta['date']}, commit {meta['commit']}, {meta['machine']}; took {wall:.0f} s; load average "
          f"{meta['load_start'].split()[0]} at the start, {meta['load_end'].split()[0]} at the end; other processes "
          f"used {others:.0f} CPU-s during the run ({others / wall:.2f} cores on average).")
    if others / wall > 0.1:
        print()
        print(f"**Not a quiet run:** other processes kept {others / wall:.2f} of {meta['machine'].split()[0]} cores busy, so "
              "the wall-clock rows (2 threads, thread scaling, first frame, the VTK ratios) say more about the "
              "load than about the renderers; the per-core rows (CPU seconds) hold.")
    print()
    print("| target | goal | measured | |")
    print("|---|---|---|---|")
    for r in rows:
        print("| " + " | ".join(r) + " |")
    print()
    print("Micro-benchmarks (`brickray_microbench`, 1024x933, orbit view, one thread unless named; "
          f"median of {meta['quick'] == '1' and 1 or 3}; M samples per CPU second of the process, and the frame's wall time):")
    print()
    print("| case | M samples/s/core | frame (wall) | frame (CPU of the main thread) |")
    print("|---|---|---|---|")
    for k, e in mb.items():
        print(f"| {k} | {e['Msamples_per_cpu_s']:.1f} | {e['real_time']:.0f} {e['time_unit']} | "
              f"{e['cpu_time']:.0f} {e['time_unit']} |")
    rss = int(open(os.path.join(d, "microbench_rss_kib.txt")).read().split()[-1])
    print()
    print(f"The micro-benchmark process peaked at {rss / 2**20:.1f} GiB resident.")
    print()
    print("Thread scaling (`brickray bench builtin:marschner-lobb:256 --size 1024x933 --ert 1 --empty-skip 0 "
          "--threads T`, samples per second of the mean frame):")
    print()
    print("| threads | M samples/s | speed-up | per thread |")
    print("|---|---|---|---|")
    for t in ts:
        print(f"| {t} | {scale[t] / 1e6:.0f} | {scale[t] / scale[1]:.2f}× | {scale[t] / scale[1] / t:.2f} |")
    print()
    print("VTK against brickray (`bench/paraview_baseline.py --mapper M --threads T`, VTK "
          f"{pairs[0][2]['vtk_version']}, under xvfb-run; brickray `bench ... --opacity ramp:0.1,1,0.5 --threads T` "
          "with its default termination, the mean of the runs just before and just after):")
    print()
    print("| mapper | threads | frames | VTK mean / median frame | brickray mean / median | ratio mean (median) "
          "| VTK first render | brickray first frame | picture mean / max abs diff, % > 8/255 |")
    print("|---|---|---|---|---|---|---|---|---|")
    for m, t, v, bm, bmed, pic in pairs:
        brf = statistics.mean(load(os.path.join(d, f"pair_br_{m}_t{t}_{s}.json"))["first_frame_s"] for s in "ab")
        print(f"| {v['mapper']} | {t} | {v['frames']} | {v['mean_frame_s']:.3f} / {v['median_frame_s']:.3f} s "
              f"| {bm:.3f} / {bmed:.3f} s | {v['mean_frame_s'] / bm:.1f}× ({v['median_frame_s'] / bmed:.1f}×) "
              f"| {v['first_render_s']:.2f} s | {brf:.2f} s | {pic[0]:.2f} / {pic[1]}, {100 * pic[2]:.1f} % |")
    print()
    ph = [line.split() for line in open(os.path.join(d, "phases.txt"))]
    print("Phases: " + ", ".join(f"{a[0]} {float(b[1]) - float(a[1]):.0f} s (load {a[2]})" for a, b in zip(ph, ph[1:])))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""scripts/evaluate end to end on a tiny volume (its hidden --smoke size: ML 32^3, 96x88, two
frames, P <= 2): it must exit 0 and leave report.md, every plot the report shows as a real PNG,
and numbers in the report that are the stats files' own (each run's mean frame, frame rate and
peak memory, the strong-scaling ratio, the compositors' measured and predicted times, the
simulated table, which must equal a fresh `brickray simulate`). The checker is run on a tampered
copy too, so that a check that cannot fail is caught. Usage: evaluate_smoke.py SOURCE BUILD"""
import json
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib

src, build = map(os.path.abspath, sys.argv[1:3])
fails = []


def check(ok, what):
    print(("ok    " if ok else "FAIL  ") + what)
    if not ok:
        fails.append(what)


def png_size(path):
    """(width, height) of a well-formed PNG (signature, IHDR, CRCs, IEND), else None."""
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        return None
    pos, size, end = 8, None, False
    while pos + 12 <= len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if zlib.crc32(kind + body) & 0xFFFFFFFF != struct.unpack(">I", data[pos + 8 + n:pos + 12 + n])[0]:
            return None
        if kind == b"IHDR":
            size = struct.unpack(">II", body[:8])
        end = end or kind == b"IEND"
        pos += 12 + n
    return size if end else None


def problems(out):
    """What is wrong with the evaluation in `out`: [] when the report holds the stats' numbers."""
    bad = []
    md = open(os.path.join(out, "report.md")).read()
    meta = json.load(open(os.path.join(out, "runs", "manifest.json")))
    plots = re.findall(r"!\[[^]]*\]\(([^)]+)\)", md)
    if len(plots) < 9:
        bad.append(f"the report shows {len(plots)} plots, expected at least 9")
    for p in plots:
        size = png_size(os.path.join(out, p)) if os.path.exists(os.path.join(out, p)) else None
        if not size or size[0] < 300 or size[1] < 200:
            bad.append(f"plot {p} is missing or not a PNG of at least 300x200 ({size})")
    rows = {l.split("|")[2].strip(" `"): l for l in md.splitlines() if l.startswith("| ") and "`runs/" in l}
    ok = [e for e in meta["runs"] if e["status"] == "ok"]
    if len(ok) != len(meta["runs"]) or len(ok) < 16:  # the baselines included
        bad.append(f"{len(ok)} of {len(meta['runs'])} runs succeeded: "
                   + ", ".join(f"{e['name']} {e['status']}" for e in meta["runs"] if e["status"] != "ok"))
    # The speed-up table is the ratio of the stats' frame rates.
    rs = {e["name"]: json.load(open(os.path.join(out, e["stats"]))) for e in ok if e["group"] == "renderers"}
    for b in ("sort-middle", "slivr"):
        if b in rs and "brickray" in rs:
            x = rs["brickray"]["fps"] / rs[b]["fps"]
            if not re.search(rf"^\| {b} \| [0-9.]+ \| [0-9.]+ \| {x:.2f}x \|", md, re.M):
                bad.append(f"the speed-up over {b} ({x:.2f}x) is not in the table")
    for e in ok:
        j = json.load(open(os.path.join(out, e["stats"])))
        row = rows.get(e["stats"], "")
        for v in (f"{j['mean_frame_s']:.4f}", f"{j['fps']:.3f}", f"{j['peak_rss_bytes_max'] / 2**20:.1f}"):
            if f" {v} " not in row:
                bad.append(f"{e['stats']}: {v} not in its row of the report ({row[:80]!r})")
    st = {e["name"]: json.load(open(os.path.join(out, e["stats"]))) for e in ok if e["group"] == "strong"}
    ratio = st["2x1"]["mean_frame_s"] / st["1x1"]["mean_frame_s"]
    if not re.search(rf"\| frame at 2x1 ≤ 0.7x that of 1x1, defaults \| {ratio:.2f}x ", md):
        bad.append(f"the strong-scaling target does not show the stats' ratio {ratio:.2f}")
    for e in ok:
        if e["group"] == "compositors" and not e["name"].endswith("auto"):
            j = json.load(open(os.path.join(out, e["stats"])))
            P, c = e["name"].split()
            want = (f"| {P} | {c} | {1e3 * j['composite_cpu_s_max_median']:.2f} | "
                    f"{1e3 * j['composite_predicted_s_median']:.2f} |")
            if want not in md:
                bad.append(f"compositor row {want} not in the report")
    # auto's choice, costed frame by frame from the other compositors' runs (one repetition in the
    # smoke run): the ratio the targets table states.
    comp = {e["name"].split()[1]: json.load(open(os.path.join(out, e["stats"])))
            for e in ok if e["group"] == "compositors" and e["name"].startswith("2 ")}
    if "auto" in comp:
        cost = {c: j["composite_cpu_s_frames"] for c, j in comp.items() if c != "auto"}
        mid = lambda v: sorted(v)[len(v) // 2] if len(v) % 2 else sum(sorted(v)[len(v) // 2 - 1:len(v) // 2 + 1]) / 2
        best = min(cost, key=lambda c: mid(cost[c]))
        chosen = mid([cost[c][i] for i, c in enumerate(comp["auto"]["compositor_frames"])])
        x = chosen / mid(cost[best])
        if not re.search(rf"^\| auto's choice within 10% of the fastest, P = 2 \| .* fastest {best} "
                         rf"[0-9.]+ ms \({x:.2f}x\)", md, re.M):
            bad.append(f"auto's choice at P = 2 ({x:.2f}x {best}) is not in the targets table")
    # The ping-pong ran and parsed (its table once gained columns and the report silently lost
    # the link it holds the runs' alpha and beta against), and the target row is there.
    pp = json.load(open(os.path.join(out, "runs", "pingpong.json")))
    if pp.get("status") != "ok" or "2" not in pp.get("by_ranks", {}):
        bad.append(f"the ping-pong did not give the P = 2 link ({pp.get('status')}: {pp.get('error', '')})")
    elif not re.search(r"^\| alpha and beta \(each run's start-up measurement\) within 2x of the "
                       r"ping-pong at its P \| alpha \d+ of \d+ runs", md, re.M):
        bad.append("the alpha and beta target is not in the targets table")
    sims = json.load(open(os.path.join(out, "runs", "simulate.json")))
    for P, s in sims["stampede2"]["binary-swap"].items():
        if not re.search(rf"^\| {P} \| [0-9.]+ \| {1e3 * s:.2f} \|", md, re.M):
            bad.append(f"simulated Stampede2 binary-swap at P = {P} ({1e3 * s:.2f} ms) not in the table")
    return bad


t = tempfile.mkdtemp(prefix="brickray-evaluate.")
try:
    out = os.path.join(t, "eval")
    r = subprocess.run([os.path.join(src, "scripts", "evaluate"), "--smoke", "--build", build, "--out", out],
                       capture_output=True, text=True, timeout=240)
    check(r.returncode == 0, "scripts/evaluate --smoke exits 0" +
          ("" if r.returncode == 0 else f" (got {r.returncode}: {r.stderr[-600:]})"))
    check(re.search(r"evaluate \[\d+/\d+ ", r.stderr) is not None, "progress lines on stderr")
    check(os.path.exists(os.path.join(out, "report.md")), "report.md written")
    m = re.search(r"wall time (\d+) min (\d\d) s\s*$", r.stderr)
    check(m is not None, "the wall time printed at the end")
    if m and os.path.exists(os.path.join(out, "report.md")):
        said = open(os.path.join(out, "report.md")).read()
        w = re.search(r"wall time (\d+) min (\d\d) s in all", said)
        # The report's figure is taken just before report.md is written, so within a second or two.
        check(w is not None and abs(60 * int(w[1]) + int(w[2]) - 60 * int(m[1]) - int(m[2])) <= 2,
              "report.md states the same wall time" + ("" if w else " (none found)"))
    if not fails:
        base = problems(out)
        p = base
        check(not p, "the report and its plots hold the stats files' numbers" + ("" if not p else ": " + "; ".join(p[:5])))
        # The simulated numbers are brickray simulate's own.
        sims = json.load(open(os.path.join(out, "runs", "simulate.json")))
        fresh = subprocess.run([os.path.join(build, "brickray"), "simulate", "--ranks", "28", "--image", "96x88",
                                "--compositor", "binary-swap", "--network",
                                os.path.join(src, "bench", "networks", "stampede2.json"), "--json"],
                               capture_output=True, text=True)
        check(abs(json.loads(fresh.stdout)["seconds"] - sims["stampede2"]["binary-swap"]["28"]) < 1e-12,
              "the simulated table equals a fresh brickray simulate")
        # The checker must catch a report that lies: one run's frame rate changed, one plot gone.
        tam = os.path.join(t, "tampered")
        shutil.copytree(out, tam)
        md = open(os.path.join(tam, "report.md")).read()
        j = json.load(open(os.path.join(out, "runs", "strong-1x1.r1.json")))
        open(os.path.join(tam, "report.md"), "w").write(md.replace(f" {j['fps']:.3f} ", f" {j['fps'] * 1.5:.3f} "))
        check(set(problems(tam)) - set(base), "the checker catches a changed frame rate")
        shutil.copytree(out, tam, dirs_exist_ok=True)
        os.remove(os.path.join(tam, "fig16_memory.png"))
        check(set(problems(tam)) - set(base), "the checker catches a missing plot")
        # ... and an auto row whose ratio is not the per-frame costing's.
        shutil.copytree(out, tam, dirs_exist_ok=True)
        open(os.path.join(tam, "report.md"), "w").write(
            re.sub(r"(auto's choice within 10% of the fastest, P = 2 \|.*? ms \()([0-9.]+)x",
                   lambda m: m[1] + f"{float(m[2]) + 0.5:.2f}x", md))
        check(set(problems(tam)) - set(base), "the checker catches a changed auto ratio")
finally:
    shutil.rmtree(t, ignore_errors=True)
print(f"evaluate_smoke: {'FAILED' if fails else 'passed'}")
sys.exit(1 if fails else 0)

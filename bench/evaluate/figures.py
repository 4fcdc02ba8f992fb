"""The report's plots (matplotlib, Agg): each function takes the data it draws and a PNG path.
Units on every axis; a caption line under each title says what was run."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402

STAGES = ["metadata", "overhead", "render", "wait", "composite", "other"]
STAGE_COLOURS = ["#8c564b", "#9467bd", "#2ca02c", "#bbbbbb", "#ff7f0e", "#d62728"]
COMP_COLOURS = {"direct-send": "#1f77b4", "binary-swap": "#ff7f0e", "radix-k": "#2ca02c",
                "tree": "#d62728", "reduce": "#9467bd", "auto": "#000000"}
RENDERER_COLOURS = {"brickray": "#2ca02c", "sort-middle": "#d62728", "slivr": "#1f77b4"}


def _save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _oversubscribed(ax, cores, xmax):
    """Shades the x range past the machine's cores (ranks x threads > cores)."""
    if xmax > cores:
        ax.axvspan(cores * 1.2, xmax * 1.25, color="#f2dede", zorder=0)
        ax.text(cores * 1.25, 0.97, f"oversubscribed: more ranks x threads\nthan this machine's "
                f"{cores} cores", transform=ax.get_xaxis_transform(), va="top", fontsize=7,
                color="#a94442")


def rotation(series, path, caption):
    """Figure 11: frames per second of each frame while the camera rotates, one line a renderer,
    the mean as a dashed line. series: [(label, renderer, [frame seconds])]."""
    fig, ax = plt.subplots(figsize=(7.5, 4))
    for label, renderer, frames in series:
        fps = [1 / t for t in frames if t > 0]
        c = RENDERER_COLOURS.get(renderer, None)
        ax.plot(range(1, len(fps) + 1), fps, marker="o", ms=3, label=label, color=c)
        mean = len(frames) / sum(frames)
        ax.axhline(mean, ls="--", lw=0.8, color=c)
    ax.set_xlabel("frame while rotating (about X, then Y)")
    ax.set_ylabel("frame rate (frames/s)")
    ax.set_yscale("log")
    ax.set_title(f"Frame rate while rotating (figure 11)\n{caption}", fontsize=9)
    ax.legend(fontsize=8, title="renderer (ranks x threads); dashed: mean", title_fontsize=7)
    ax.grid(alpha=0.3, which="both")
    _save(fig, path)


def scaling(points, ideal_from, cores, path, title, ylabel, caption):
    """Strong or weak scaling: mean frame time against the cores' worth of ranks x threads, one
    line for P ranks x 1 thread and one for 1 rank x T threads. points: [(ranks, threads,
    seconds, label)]; ideal_from: (cores used, seconds) or None."""
    fig, ax = plt.subplots(figsize=(7.5, 4))
    xs = sorted({r * t for r, t, _, _ in points})
    mpi = sorted((r * t, y) for r, t, y, _ in points if t == 1)
    hybrid = sorted((r * t, y) for r, t, y, _ in points if r == 1)
    if len(mpi) > 0:
        ax.plot(*zip(*mpi), marker="o", color="#1f77b4", label="P ranks x 1 thread (pure MPI)")
    if len(hybrid) > 1:
        ax.plot(*zip(*hybrid), marker="s", color="#2ca02c", label="1 rank x T threads (hybrid)")
    for r, t, y, lab in points:
        ax.annotate(lab, (r * t, y), textcoords="offset points", xytext=(5, 3), fontsize=7)
    if ideal_from:
        x0, y0 = ideal_from
        ax.plot(xs, [y0 * x0 / x for x in xs], ls="--", color="#888888",
                label="ideal strong scaling (1x1 time / cores)")
    ax.set_xscale("log", base=2)
    ax.set_xticks(xs)
    ax.set_xticklabels([str(x) for x in xs])
    ax.set_xlabel("ranks x threads (cores' worth of work in flight)")
    ax.set_ylabel(ylabel)
    ax.set_ylim(bottom=0, top=max(y for _, _, y, _ in points) * 1.15)
    ax.set_xlim(min(xs) * 0.8, max(xs) * 1.25)
    ax.set_title(f"{title}\n{caption}", fontsize=9)
    ax.grid(alpha=0.3)
    _oversubscribed(ax, cores, max(xs))
    ax.legend(fontsize=8, loc="best")
    _save(fig, path)


def stages(rows, path, title, caption, percent=False):
    """Figures 13-15: stacked per-stage seconds (or shares of the frame) per configuration.
    rows: [(label, {stage: seconds}, frame seconds)]."""
    fig, ax = plt.subplots(figsize=(7.5, 4))
    labels = [r[0] for r in rows]
    bottom = [0.0] * len(rows)
    for stage, colour in zip(STAGES, STAGE_COLOURS):
        vals = [r[1].get(stage, 0) * (100 / r[2] if percent and r[2] > 0 else 1) for r in rows]
        ax.bar(labels, vals, bottom=bottom, color=colour, label=stage, edgecolor="white", lw=0.5)
        bottom = [b + v for b, v in zip(bottom, vals)]
    ax.set_ylabel("share of the frame (%)" if percent else "seconds per frame (mean over ranks)")
    ax.set_xlabel("configuration (ranks x threads per rank, image)")
    ax.set_title(f"{title}\n{caption}", fontsize=9)
    ax.legend(fontsize=7, ncol=3, title="stage", title_fontsize=7)
    ax.tick_params(axis="x", labelsize=7)
    ax.grid(alpha=0.3, axis="y")
    _save(fig, path)


def compositors_local(measured, simulated, predicted, path, caption):
    """Figure 10 on this machine: compositing time against P, measured (solid), the simulator on
    the calibrated local model (dashed) and the cost model's prediction (dotted).
    Each argument: {compositor: {P: seconds}}."""
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for c, by_p in measured.items():
        ps = sorted(by_p)
        col = COMP_COLOURS.get(c)
        ax.plot(ps, [1e3 * by_p[p] for p in ps], marker="o", color=col, label=f"{c} measured")
        if c in simulated:
            sp = sorted(simulated[c])
            ax.plot(sp, [1e3 * simulated[c][p] for p in sp], ls="--", marker="x", color=col, lw=1)
        if c in predicted:
            pp = sorted(predicted[c])
            ax.plot(pp, [1e3 * predicted[c][p] for p in pp], ls=":", marker="+", color=col, lw=1)
    ax.plot([], [], ls="--", marker="x", color="#444", label="simulated (local model)")
    ax.plot([], [], ls=":", marker="+", color="#444", label="cost model (auto's prediction)")
    ax.set_xlabel("ranks P (one thread each)")
    ax.set_ylabel("compositing time per frame (ms, busiest rank)")
    ax.set_yscale("log")
    ax.set_title(f"Compositors against P on this machine, measured and modelled (figure 10)\n{caption}",
                 fontsize=9)
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3, which="both")
    _save(fig, path)


def compositors_simulated(nets, path, caption):
    """Figure 10 to 32K ranks: simulated compositing time against P on each network model.
    nets: [(title, {compositor: {P: seconds}}, leaf or group size, its name)]."""
    fig, axes = plt.subplots(1, len(nets), figsize=(11, 4.2), sharey=True)
    for ax, (title, sims, knee, knee_name) in zip(axes, nets):
        for c, by_p in sorted(sims.items(), key=lambda kv: list(COMP_COLOURS).index(kv[0])):
            ps = sorted(by_p)
            ax.plot(ps, [1e3 * by_p[p] for p in ps], marker=".", color=COMP_COLOURS.get(c), label=c)
        ax.axvline(knee, ls="--", color="#888", lw=0.8)
        ax.text(knee * 1.1, 0.03, knee_name, transform=ax.get_xaxis_transform(), fontsize=7,
                color="#555", rotation=90, va="bottom")
        ax.set_xscale("log", base=2)
        ax.set_yscale("log")
        ax.xaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(lambda v, _: f"{v:g}"))
        ax.set_xlabel("ranks P (one rank a node)")
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3, which="both")
    axes[0].set_ylabel("simulated compositing time per frame (ms)")
    axes[0].legend(fontsize=7)
    fig.suptitle(f"Compositors simulated to 32K ranks (figure 10)\n{caption}", fontsize=9)
    _save(fig, path)


def memory(rows, path, caption):
    """Figure 16: peak RSS per rank (the largest) and summed over ranks, per configuration.
    rows: [(label, renderer, max bytes, summed bytes)]."""
    fig, ax = plt.subplots(figsize=(7.5, 4))
    x = range(len(rows))
    w = 0.38
    ax.bar([i - w / 2 for i in x], [r[2] / 2**20 for r in rows], w, label="per rank (largest)",
           color=[RENDERER_COLOURS.get(r[1], "#888") for r in rows])
    ax.bar([i + w / 2 for i in x], [r[3] / 2**20 for r in rows], w, label="summed over ranks",
           color=[RENDERER_COLOURS.get(r[1], "#888") for r in rows], alpha=0.45, hatch="//")
    for i, r in enumerate(rows):
        ax.text(i - w / 2, r[2] / 2**20, f"{r[2] / 2**20:.0f}", ha="center", va="bottom", fontsize=7)
        ax.text(i + w / 2, r[3] / 2**20, f"{r[3] / 2**20:.0f}", ha="center", va="bottom", fontsize=7)
    ax.set_xticks(list(x))
    ax.set_xticklabels([r[0] for r in rows], fontsize=7, rotation=20, ha="right")
    ax.set_ylabel("peak resident memory (MiB, log scale)")
    ax.set_yscale("log")
    ax.set_title(f"Peak memory per rank and summed (figure 16)\n{caption}", fontsize=9)
    ax.legend(fontsize=8, title="solid: largest rank; hatched: sum", title_fontsize=7)
    ax.grid(alpha=0.3, axis="y")
    _save(fig, path)


def speedups(rows, path, caption):
    """Figure 12: brickray's speed-up over each baseline, measured frame rate and the frame rate
    of render + wait + composite alone. rows: [(baseline, measured x, theoretical x)]."""
    fig, ax = plt.subplots(figsize=(6, 3.6))
    x = range(len(rows))
    w = 0.38
    b1 = ax.bar([i - w / 2 for i in x], [r[1] for r in rows], w, color="#2ca02c",
                label="measured frame rate")
    b2 = ax.bar([i + w / 2 for i in x], [r[2] for r in rows], w, color="#e6c619",
                label="render + wait + composite only")
    ax.bar_label(b1, fmt="%.1fx", fontsize=8)
    ax.bar_label(b2, fmt="%.1fx", fontsize=8)
    ax.set_xticks(list(x))
    ax.set_xticklabels([f"over {r[0]}" for r in rows])
    ax.set_ylabel("brickray's speed-up (x)")
    ax.set_title(f"Speed-up of brickray over the baselines (figure 12)\n{caption}", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, axis="y")
    _save(fig, path)

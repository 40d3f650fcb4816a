#!/usr/bin/env python3
"""What the camera settings buy, measured on paired scenegen clips with ground truth.

For each scoring seed and class (eval.py's scenegen photo spoon and photo fork), fs_scenegen
makes the same clip with each camera setting (--camera-exposure, --camera-wb, --camera-focus;
tools/scenegen/README.md "Camera settings"): one seed is one table, camera path, tool and noise,
so the clips differ only in what the setting changes. Each is replayed with
`fingersight bench --truth --csv --summary` and compared:

  exposure auto vs lock, in the 30 frames after each of auto's exposure steps (lock: the same
  frames), with the runtime's default config and with --set tool.exposure=false: tool reported
  (frames with a reported tip / frames with a true tip), tip error median / mean, and the frames
  lost after the step (until the tip is reported within 30 px again) where it was so before.
  white balance auto vs lock: the target found rate and the wrong-cue rate over whole clips, and
  the target found rate in the 30 frames after each of auto's white-balance steps.
  focus mid (the default) / near / world / auto: tool reported, tip error median / mean / p90 and
  wrong tips (> 50 px) over whole clips.

  tools/eval/camera_settings.py --build build/host-release --out docs/eval/camera-settings.md
"""
import argparse
import csv
import json
import os
import statistics
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

SEEDS = [5001, 5002, 5003, 5004, 5005]
CLASSES = [("photo spoon", "photo_spoon"), ("photo fork", "photo_fork")]
# clip name -> the camera flags (the others at their defaults: exposure auto, wb lock, focus mid)
CLIPS = {
    "default": [],
    "exposure_lock": ["--camera-exposure", "lock"],
    "wb_auto": ["--camera-wb", "auto"],
    "focus_near": ["--camera-focus", "near"],
    "focus_world": ["--camera-focus", "world"],
    "focus_auto": ["--camera-focus", "auto"],
}
# bench runs: (clip, config name, --set values)
RUNS = [(clip, "default", []) for clip in CLIPS] + [
    ("default", "no_exposure", ["tool.exposure=false"]),
    ("exposure_lock", "no_exposure", ["tool.exposure=false"]),
]
WINDOW = 30        # frames after a step
# A tip this close to the truth is the tool found again: 30 px, and 50 px (the wrong-tip line)
# since the runtime's fork tips sit about 33 px off (eval.py's scoring table).
REGAINED_PX = (30.0, 50.0)
WRONG_TIP_PX = 50.0
WARMUP = 9          # the bench compares tips from frame tool.n - 1 on (the mean window full)


def clip_path(work, cls, seed, clip):
    return os.path.join(work, f"{cls}_{seed}_{clip}.avi")


def make_clip(scenegen, work, cls, seed, clip):
    avi = clip_path(work, cls, seed, clip)
    steps = avi[:-4] + ".steps.csv"
    if not all(os.path.exists(p) for p in (avi, avi[:-4] + ".csv", steps)):
        subprocess.run([scenegen, "--class", cls, "--seed", str(seed), *CLIPS[clip],
                        "--steps", steps, "--out", avi], check=True, stdout=subprocess.DEVNULL)
    return avi


def bench(fingersight, avi, config, sets):
    base = f"{avi[:-4]}.{config}"
    cmd = [fingersight, "bench", "--video", avi, "--truth", avi[:-4] + ".csv",
           "--summary", base + ".summary.json", "--csv", base + ".frames.csv", "--quiet"]
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with open(base + ".summary.json") as f:
        summary = json.load(f)["truth"]
    return summary, read_csv(base + ".frames.csv")


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def steps_of(avi, kind):
    return [int(r["frame"]) for r in read_csv(avi[:-4] + ".steps.csv") if r["kind"] == kind]


# --- one clip's figures --------------------------------------------------------------------------

def has_tip(t):
    return float(t["tip_x"]) >= 0 and float(t["tip_y"]) >= 0


def error(row):
    """The reported tip's error, px, or None (no tip reported, or no true one)."""
    e = float(row["err_px"])
    return e if e >= 0 else None


def window_frames(steps, n):
    """The frames in the 30 after each step (each once), after the bench's warm-up."""
    frames = set()
    for f in steps:
        frames.update(i for i in range(f, min(n, f + WINDOW)) if i >= WARMUP)
    return sorted(frames)


def frames_lost(rows, step, within):
    """Frames from the step until the tip is reported within `within` px again (WINDOW if
    never), or None if it was not so reported on the frame before the step."""
    if step - 1 < WARMUP or not close(rows[step - 1], within):
        return None
    for k in range(WINDOW):
        if step + k < len(rows) and close(rows[step + k], within):
            return k
    return WINDOW


def close(row, within):
    e = error(row)
    return e is not None and e <= within


def tip_figures(rows, truth, frames):
    """Frames with a true tip, those with a reported one, and the errors, over `frames`."""
    true = [i for i in frames if i < len(rows) and has_tip(truth[i])]
    errors = [error(rows[i]) for i in true if error(rows[i]) is not None]
    return len(true), errors


def target_found(rows, truth, frames):
    shown = [i for i in frames if i < len(rows) and float(truth[i]["target_area"]) > 0]
    return len(shown), sum(rows[i]["target"] == "1" for i in shown)


# --- pooling -------------------------------------------------------------------------------------

class Pool:
    def __init__(self):
        self.true = 0
        self.errors = []
        self.lost = {px: [] for px in REGAINED_PX}
        self.steps = 0
        self.shown = 0
        self.found = 0
        self.judged = 0
        self.wrong_cues = 0
        self.after_shown = 0  # frames showing the target in the 30 after a step
        self.after_found = 0  # and those it was found on
        self.wrong_seeds = set()  # the seeds whose clips have the wrong tips

    def add_tips(self, seed, true, errors):
        self.true += true
        self.errors += errors
        if any(e > WRONG_TIP_PX for e in errors):
            self.wrong_seeds.add(seed)

    def reported(self):
        return len(self.errors) / self.true if self.true else None

    def error_stats(self):
        e = sorted(self.errors)
        if not e:
            return None, None, None
        return statistics.median(e), statistics.fmean(e), e[min(len(e) - 1, len(e) * 9 // 10)]

    def wrong_tips(self):
        return sum(x > WRONG_TIP_PX for x in self.errors) / self.true if self.true else None


def measure(results, truths):
    """results[(cls, seed, clip, config)] = (summary, rows) -> pools by table row."""
    pools = {}

    def pool(*key):
        return pools.setdefault(key, Pool())

    for (cls, seed, clip, config), (summary, rows) in results.items():
        truth = truths[(cls, seed, clip)]
        n = len(rows)
        if clip in ("default", "exposure_lock"):
            add_exposure(pool(cls, "exposure", clip, config), seed, rows, truth,
                         truths[(cls, seed, "steps_exposure")], n)
        if config != "default":
            continue
        if clip in ("default", "wb_auto"):
            add_white_balance(pool(cls, "wb", clip), summary, rows, truth,
                              truths[(cls, seed, "steps_wb")], n)
        if clip == "default" or clip.startswith("focus_"):
            figures = tip_figures(rows, truth, range(WARMUP, n))
            pool(cls, "focus", clip).add_tips(seed, *figures)
            pool(cls, "focus", clip, seed).add_tips(seed, *figures)
    return pools


def add_exposure(p, seed, rows, truth, steps, n):
    p.add_tips(seed, *tip_figures(rows, truth, window_frames(steps, n)))
    p.steps += len(steps)
    for within in REGAINED_PX:
        p.lost[within] += [x for x in (frames_lost(rows, s, within) for s in steps) if x is not None]


def add_white_balance(p, summary, rows, truth, steps, n):
    p.judged += summary["cues_judged"]
    p.wrong_cues += summary["wrong_cues"]
    p.shown += summary["target_frames"]
    p.found += round(summary["target_detect_rate"] * summary["target_frames"])
    p.steps += len(steps)
    shown, found = target_found(rows, truth, window_frames(steps, n))
    p.after_shown += shown
    p.after_found += found


# --- the report ----------------------------------------------------------------------------------

def seeds_cell(p):
    return ", ".join(str(s) for s in sorted(p.wrong_seeds)) or "-"


def pct(v):
    return "-" if v is None else f"{100 * v:.1f} %"


def px(v):
    return "-" if v is None else f"{v:.1f}"


def lost_cell(lost):
    if not lost:
        return "0 / - / - / -"
    return (f"{len(lost)} / {statistics.fmean(lost):.1f} / {max(lost)} / "
            f"{sum(x >= WINDOW for x in lost)}")


def exposure_table(pools):
    lost_heads = " | ".join(f"frames lost, {w:.0f} px: steps / mean / max / not regained"
                            for w in REGAINED_PX)
    lines = ["| class | runtime config | exposure | steps | tool reported | tip median / mean px "
             f"| wrong tips (> 50 px) | from seeds | {lost_heads} |",
             "|---|---|---|---|---|---|---|---|" + "---|" * len(REGAINED_PX)]
    for name, cls in CLASSES:
        for config, label in (("default", "default (tool.exposure=true)"),
                              ("no_exposure", "tool.exposure=false")):
            for clip, setting in (("default", "auto"), ("exposure_lock", "lock")):
                p = pools.get((cls, "exposure", clip, config))
                if p is None:
                    continue
                med, mean, _ = p.error_stats()
                lost = " | ".join(lost_cell(p.lost[w]) for w in REGAINED_PX)
                lines.append(f"| {name} | {label} | {setting} | {p.steps} | {pct(p.reported())} "
                             f"({len(p.errors)} of {p.true}) | {px(med)} / {px(mean)} | "
                             f"{pct(p.wrong_tips())} | {seeds_cell(p)} | {lost} |")
    return lines


def wb_table(pools, auto_steps):
    lines = ["| class | white balance | target found (whole clips) | wrong cues | target found "
             "in the 30 frames after auto's steps |",
             "|---|---|---|---|---|"]
    for name, cls in CLASSES:
        for clip, setting in (("default", "lock"), ("wb_auto", "auto")):
            p = pools.get((cls, "wb", clip))
            if p is None:
                continue
            after = p.after_found
            lines.append(f"| {name} | {setting} | {pct(p.found / p.shown if p.shown else None)} "
                         f"({p.found} of {p.shown}) | "
                         f"{pct(p.wrong_cues / p.judged if p.judged else None)} "
                         f"({p.wrong_cues} of {p.judged}) | "
                         f"{pct(after / p.after_shown if p.after_shown else None)} ({after} of {p.after_shown}) |")
    lines += ["", "Auto white-balance steps: " + ", ".join(
        f"{name} {auto_steps.get(cls, 0)}" for name, cls in CLASSES) + " (over the seeds)."]
    return lines


def focus_table(pools):
    lines = ["| class | focus | tool reported | tip median / mean / p90 px | wrong tips (> 50 px) "
             "| from seeds |",
             "|---|---|---|---|---|---|"]
    for name, cls in CLASSES:
        for clip, setting in (("default", "mid (default)"), ("focus_near", "near"),
                              ("focus_world", "world"), ("focus_auto", "auto")):
            p = pools.get((cls, "focus", clip))
            if p is None:
                continue
            med, mean, p90 = p.error_stats()
            lines.append(f"| {name} | {setting} | {pct(p.reported())} ({len(p.errors)} of "
                         f"{p.true}) | {px(med)} / {px(mean)} / {px(p90)} | {pct(p.wrong_tips())} | "
                         f"{seeds_cell(p)} |")
    return lines


def focus_seed_table(pools, seeds):
    """Per seed, as the pooled figures hang on which seeds' tips are found."""
    lines = ["| class | focus | " + " | ".join(str(s) for s in seeds) + " |",
             "|---|---|" + "---|" * len(seeds)]
    for name, cls in CLASSES:
        for clip, setting in (("default", "mid"), ("focus_near", "near"),
                              ("focus_world", "world"), ("focus_auto", "auto")):
            cells = []
            for seed in seeds:
                p = pools.get((cls, "focus", clip, seed))
                med = p.error_stats()[0] if p else None
                cells.append(f"{pct(p.reported() if p else None)} / {px(med)}")
            lines.append(f"| {name} | {setting} | " + " | ".join(cells) + " |")
    return lines


def markdown(pools, auto_steps, seeds):
    head = [
        "# What the camera settings buy: exposure, white balance, focus",
        "",
        "`tools/eval/camera_settings.py --build build/host-release --out docs/eval/camera-settings.md`;"
        f" seeds {seeds}; classes scenegen `photo_spoon` and `photo_fork` (eval.py's). These are "
        "**scenegen clips** (tools/scenegen, a generator written independently of the runtime's "
        "tuning generator), not real footage: the camera settings are modelled there (README "
        "\"Camera settings\"). One seed with different settings is a paired clip (same table, "
        "path, tool, noise). Each clip is replayed with `fingersight bench --truth`; errors count "
        f"from frame {WARMUP} (the mean window full), over frames with a true tip. The runtime "
        "reports a tip on only a quarter of these clips' frames (as in docs/eval/scoring.md), and "
        "wrong tips come in runs (a held tip), so a few runs on one or two seeds (`from seeds`) "
        "make most of a wrong-tip figure: read differences of a few points as no difference.",
        "",
        "## Exposure: auto vs lock, the 30 frames after each of auto's exposure steps",
        "",
        "Lock uses auto's step frames (it has no steps). Frames lost: over the steps where the tip "
        "was reported within 30 (or 50) px on the frame before (`steps`), the frames from the step "
        f"until it is so again (`not regained`: not within {WINDOW}, counted as {WINDOW}).",
        "",
    ]
    body = exposure_table(pools) + [
        "", "## White balance: auto vs lock, whole clips", ""] + wb_table(pools, auto_steps) + [
        "", "## Focus: mid / near / world / auto, whole clips", ""] + focus_table(pools) + [
        "", "Per seed: tool reported / tip median px.", ""] + focus_seed_table(pools, seeds)
    return "\n".join(head + body) + "\n"


# --- running ---------------------------------------------------------------------------------------

def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--build", default="build/host-release")
    p.add_argument("--seeds", type=int, nargs="+", default=SEEDS)
    p.add_argument("--out", help="markdown table (default: stdout only)")
    p.add_argument("--jobs", type=int, default=2)
    a = p.parse_args()
    scenegen = os.path.join(a.build, "tools/scenegen/fs_scenegen")
    fingersight = os.path.join(a.build, "tools/fingersight/fingersight")
    for exe in (scenegen, fingersight):
        if not os.path.exists(exe):
            sys.exit(f"camera_settings: no {exe} (build fs_scenegen and fingersight first)")
    work = os.path.join(a.build, "eval", "camera")
    os.makedirs(work, exist_ok=True)
    keys = [(cls, seed, clip) for _, cls in CLASSES for seed in a.seeds for clip in CLIPS]
    with ThreadPoolExecutor(max_workers=a.jobs) as ex:
        avis = dict(zip(keys, ex.map(lambda k: make_clip(scenegen, work, *k), keys)))
        runs = [(cls, seed, clip, config, sets) for (cls, seed, _) in keys[::len(CLIPS)]
                for clip, config, sets in RUNS]
        out = ex.map(lambda r: bench(fingersight, avis[r[:3]], r[3], r[4]), runs)
        results = {r[:4]: o for r, o in zip(runs, out)}
    truths, auto_steps = {}, {}
    for (cls, seed, clip), avi in avis.items():
        truths[(cls, seed, clip)] = read_csv(avi[:-4] + ".csv")
        if clip == "default":
            truths[(cls, seed, "steps_exposure")] = steps_of(avi, "exposure")
        if clip == "wb_auto":
            truths[(cls, seed, "steps_wb")] = steps_of(avi, "white_balance")
            auto_steps[cls] = auto_steps.get(cls, 0) + len(truths[(cls, seed, "steps_wb")])
    text = markdown(measure(results, truths), auto_steps, a.seeds)
    sys.stdout.write(text)
    if a.out:
        os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
        with open(a.out, "w") as f:
            f.write(text)


if __name__ == "__main__":
    main()

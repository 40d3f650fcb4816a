#!/usr/bin/env python3
"""The perception evaluation: per clip class, what the ring reports against ground truth.

Makes the clips of every class for one seed set, replays each with `fingersight bench --truth`
at the default config (plus any --set), and pools the frames of a class:

  tip error median / mean / p90 (px), wrong tips (> 50 px off, share of frames with a true
  tip), tool reported (share of frames with a true tip), wrong cues (share of the judged
  direction cues, see the bench README), contact verdicts right.

Seed sets (tools/eval/README.md): `tuning` is what parameters were chosen on (clipgen seeds
1-999, the standard suite among them); `scoring` (5001-5999) is never looked at while tuning.
Report scoring figures; use tuning ones to tune.

  tools/eval/eval.py --build build/host-release --set scoring --out docs/eval/scoring.md
"""
import argparse
import csv
import json
import os
import statistics
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

SEEDS = {"tuning": [11, 12, 13, 14, 15], "scoring": [5001, 5002, 5003, 5004, 5005]}

# class name -> (maker, arguments). clipgen is the generator the runtime was tuned with;
# scenegen (when built) was written independently of it; realclip plays the real ADA frames.
CLASSES = [
    ("clipgen checker spoon", "clipgen", ["--type", "checker", "--target"]),
    ("clipgen photo spoon", "clipgen", ["--type", "photo", "--target"]),
    ("clipgen fork", "clipgen", ["--type", "checker", "--tool", "fork", "--target"]),
    ("clipgen photo fork", "clipgen", ["--type", "photo", "--tool", "fork", "--target"]),
    ("clipgen slowing", "clipgen", ["--type", "slowing", "--target"]),
    ("clipgen contact", "clipgen-contact", []),
    ("scenegen photo spoon", "scenegen", ["--class", "photo_spoon"]),
    ("scenegen photo fork", "scenegen", ["--class", "photo_fork"]),
    ("scenegen steel", "scenegen", ["--class", "photo_steel"]),
    ("scenegen dark", "scenegen", ["--class", "photo_dark"]),
    ("scenegen slow drift", "scenegen", ["--class", "photo_slow"]),
    ("scenegen contact", "scenegen-contact", []),  # the second contact-event model
    ("ADA real frames", "realclip", []),
    # The same frames with the settings for a steel tool entering from the bottom centre (the
    # ADA gripper's mount). Persistent edges were designed while looking at these frames, so
    # this row is not a blind score; scenegen steel is (run it with the same settings).
    ("ADA real frames, steel-tool mount", "realclip",
     ["tool.entry=bottom", "tool.edge_persist=true", "tool.min_tip_support=0.75",
      "tool.keep_surer=true", "tool.confirm_frames=1"]),
]
CONTACT_TYPES = ["contact_miss", "contact_bump", "contact_roll_left", "contact_roll_right"]
WRONG_TIP_PX = 50.0
NEAR_TIP_PX = 30.0  # issue 13's goal for the ADA fork: within 30 px on >= 80 % of its frames


def tool(build, rel):
    path = os.path.join(build, rel)
    return path if os.path.exists(path) else None


def make_jobs(build, seeds, work, repo, scoring):
    """(class, clip path, command to make it) for every clip of every available class. scenegen
    and the real frames are for scoring only: the tuning set leaves them out."""
    clipgen = tool(build, "tools/clipgen/fs_clipgen")
    scenegen = tool(build, "tools/scenegen/fs_scenegen")
    realclip = tool(build, "tools/realclip/fs_realclip")
    jobs, skipped = [], []
    for name, maker, args in CLASSES:
        sets = args if maker == "realclip" else []  # realclip's "arguments" are bench settings
        if maker.startswith("clipgen") and clipgen is None or \
           maker.startswith("scenegen") and scenegen is None or \
           maker == "realclip" and realclip is None:
            skipped.append(name)
            continue
        if not scoring and maker in ("scenegen", "scenegen-contact", "realclip"):
            continue
        slug = name.replace(" ", "_")
        if maker == "realclip":  # one clip: the frames are what they are, no seeds
            out = os.path.join(work, slug + ".avi")
            ada = os.path.join(repo, "tests/data/ada-wristcam")
            jobs.append((name, out, [realclip, "--frames", ada, "--labels",
                                     os.path.join(ada, "tips.csv"), "--loops", "6", "--out", out],
                         sets))
            continue
        for seed in seeds:
            if maker == "clipgen-contact":
                for t in CONTACT_TYPES:
                    out = os.path.join(work, f"{slug}_{t}_{seed}.avi")
                    jobs.append((name, out, [clipgen, "--type", t, "--seed", str(seed),
                                             "--frames", "240", "--out", out], []))
                continue
            if maker == "scenegen-contact":
                for t in CONTACT_TYPES:
                    out = os.path.join(work, f"{slug}_{t}_{seed}.avi")
                    jobs.append((name, out, [scenegen, "--class", t, "--seed", str(seed),
                                             "--out", out], []))
                continue
            out = os.path.join(work, f"{slug}_{seed}.avi")
            exe = clipgen if maker == "clipgen" else scenegen
            jobs.append((name, out, [exe, "--seed", str(seed), *args, "--out", out], []))
    return jobs, skipped


def calibration_frame(truth):
    """The frame the person fitting the ring would calibrate the colour on: the first on which
    the true target shows at least 60 % of the area it has at most in the clip, 30 px or more
    inside the frame. None when the clip has no target."""
    with open(truth) as f:
        rows = list(csv.DictReader(f))
    areas = [float(r["target_area"]) for r in rows]
    if not areas or max(areas) <= 0:
        return None
    for i, r in enumerate(rows):
        x, y = float(r["target_x"]), float(r["target_y"])
        if areas[i] >= 0.6 * max(areas) and 30 <= x <= 610 and 30 <= y <= 450:
            return i, round(x), round(y)
    return None


def calibrate_colour(fingersight, avi, truth, options):
    """`fingersight calibrate --colour` on the clip's calibration frame, at the true target:
    the profile path, or None (no target, or the calibration refused: the defaults are used)."""
    at = calibration_frame(truth)
    if at is None:
        return None
    profile = avi[:-4] + ".colour.toml"
    if os.path.exists(profile):
        os.remove(profile)
    frame, x, y = at
    r = subprocess.run([fingersight, "calibrate", "--colour", "--video", avi, "--frame",
                        str(frame), "--at", f"{x},{y}", "--profile", profile, *options],
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return profile if r.returncode == 0 else None


def run_one(job, fingersight, sets, colour=None):
    name, avi, make, class_sets = job
    truth = avi[:-4] + ".csv"
    if not (os.path.exists(avi) and os.path.exists(truth)):
        made = subprocess.run(make, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if made.returncode != 0:
            # A generator may refuse a seed (scenegen: a camera path off the table); the run
            # goes on without that clip and says so.
            sys.stderr.write(f"eval: {name}: no clip: {made.stderr.strip()}\n")
            return name, None, None
    summary, frames = avi[:-4] + ".summary.json", avi[:-4] + ".frames.csv"
    cmd = [fingersight, "bench", "--video", avi, "--truth", truth, "--summary", summary,
           "--csv", frames]
    calibrated = None
    if colour is not None:
        calibrated = calibrate_colour(fingersight, avi, truth, colour)
        if calibrated is not None:
            cmd += ["--set", f"wearer.profile={os.path.abspath(calibrated)}"]
    for s in [*class_sets, *sets]:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(summary) as f:
        t = json.load(f)["truth"]
    t["colour_calibrated"] = calibrated is not None
    with open(frames) as f:
        errors = [float(r["err_px"]) for r in csv.DictReader(f) if float(r["err_px"]) >= 0]
    return name, t, errors


def pool(results):
    classes = {}
    for name, t, errors in results:
        if t is None:  # its clip could not be made (run_one said why)
            continue
        c = classes.setdefault(name, {"clips": 0, "frames": 0, "errors": [], "cues": 0,
                                      "judged": 0, "wrong_cues": 0, "events": 0, "correct": 0,
                                      "unsure": 0, "wrong_sequences": 0, "calibrated": 0})
        c["clips"] += 1
        c["frames"] += t["frames"]
        c["errors"] += errors
        c["cues"] += t["direction_cues"]
        c["judged"] += t["cues_judged"]
        c["wrong_cues"] += t["wrong_cues"]
        c["events"] += t["motion_events"]
        c["correct"] += t["motion_correct"]
        c["unsure"] += t["motion_unsure"]
        c["wrong_sequences"] += t["wrong_sequences"]
        c["calibrated"] += t.get("colour_calibrated", False)
    rows = []
    for name, _, _ in CLASSES:
        if name not in classes:
            continue
        c = classes[name]
        e = sorted(c["errors"])
        row = {"class": name, "clips": c["clips"], "frames": c["frames"],
               "reported": len(e) / c["frames"] if c["frames"] else None,
               "median_px": statistics.median(e) if e else None,
               "mean_px": statistics.fmean(e) if e else None,
               "p90_px": e[min(len(e) - 1, len(e) * 9 // 10)] if e else None,
               "wrong_tips": sum(x > WRONG_TIP_PX for x in e) / c["frames"] if c["frames"] else None,
               "near_tips": sum(x <= NEAR_TIP_PX for x in e) / c["frames"] if c["frames"] else None,
               "cues": c["cues"],
               "wrong_cue_rate": c["wrong_cues"] / c["judged"] if c["judged"] else None,
               "events": c["events"],
               "contact_right": c["correct"] / c["events"] if c["events"] else None,
               "unsure": c["unsure"], "wrong_sequences": c["wrong_sequences"],
               "calibrated": c["calibrated"]}
        rows.append(row)
    return rows


def fmt(v, pct=False):
    if v is None:
        return "-"
    return f"{100 * v:.1f} %" if pct else f"{v:.1f}"


def markdown(rows, seed_set, seeds, sets, skipped, colour=None):
    lines = [f"# Perception evaluation: {seed_set} seeds", "",
             f"`tools/dev eval {seed_set}` (tools/eval/eval.py); seeds {seeds}; "
             f"settings: {' '.join(sets) if sets else 'the defaults'}. Frames pooled per class; "
             "errors over frames with a true tip and a reported one (after the mean window fills).",
             "",
             "| class | clips | frames | tool reported | tip median / mean / p90 px | tips within 30 px "
             "| wrong tips (> 50 px) | direction cues | wrong cues | contact verdicts right | unsure "
             "| wrong sequences |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(
            f"| {r['class']} | {r['clips']} | {r['frames']} | {fmt(r['reported'], True)} | "
            f"{fmt(r['median_px'])} / {fmt(r['mean_px'])} / {fmt(r['p90_px'])} | "
            f"{fmt(r['near_tips'], True)} | {fmt(r['wrong_tips'], True)} | {r['cues']} | {fmt(r['wrong_cue_rate'], True)} | "
            + (f"{fmt(r['contact_right'], True)} of {r['events']} | {r['unsure']} | "
               f"{r['wrong_sequences']}" if r['events'] else "- | - | -") + " |")
    if skipped:
        lines += ["", "Not built, so not evaluated: " + ", ".join(skipped) + "."]
    if colour is not None:
        lines += ["", "The target's colour calibrated on each clip (`fingersight calibrate --colour "
                  + " ".join(colour) + "` at the true target on the clip's calibration frame, "
                  "eval.py calibration_frame); clips calibrated per class: "
                  + ", ".join(f"{r['class']} {r['calibrated']} of {r['clips']}" for r in rows) + "."]
    lines += ["", "Wrong cues: `-` where the truth labels no target (the ADA frames)."]
    return "\n".join(lines) + "\n"


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--build", default="build/host-release")
    p.add_argument("--set", dest="seed_set", choices=sorted(SEEDS), default="scoring")
    p.add_argument("--config-set", action="append", default=[], metavar="KEY=VALUE",
                   help="passed to bench as --set")
    p.add_argument("--out", help="markdown table (default: stdout)")
    p.add_argument("--json", help="the rows as JSON")
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--only", metavar="TEXT", help="only the classes whose name contains TEXT")
    p.add_argument("--calibrate-colour", nargs="?", const="", default=None, metavar="OPTIONS",
                   help="calibrate the target's colour on each clip first (calibrate --colour "
                        "at the true target; OPTIONS: more calibrate options, one string)")
    p.add_argument("--seeds", metavar="A-B",
                   help="other seeds of the chosen set's range (tuning 1-999, scoring 5001-5999)")
    a = p.parse_args()
    seeds = SEEDS[a.seed_set]
    if a.seeds:
        first, _, last = a.seeds.partition("-")
        seeds = list(range(int(first), int(last or first) + 1))
        low, high = (1, 999) if a.seed_set == "tuning" else (5001, 5999)
        if seeds[0] < low or seeds[-1] > high:
            sys.exit(f"eval: --seeds {a.seeds} is outside the {a.seed_set} range {low}-{high}")
    repo = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    fingersight = tool(a.build, "tools/fingersight/fingersight")
    if fingersight is None:
        sys.exit(f"eval: no fingersight in {a.build} (build it first: tools/dev build)")
    work = os.path.join(a.build, "eval", a.seed_set)
    os.makedirs(work, exist_ok=True)
    jobs, skipped = make_jobs(a.build, seeds, work, repo, a.seed_set == "scoring")
    if a.only:
        jobs = [j for j in jobs if a.only in j[0]]
    with ThreadPoolExecutor(max_workers=a.jobs) as pool_:
        colour = None if a.calibrate_colour is None else a.calibrate_colour.split()
        results = list(pool_.map(lambda j: run_one(j, fingersight, a.config_set, colour), jobs))
    rows = pool(results)
    text = markdown(rows, a.seed_set, seeds, a.config_set, skipped, colour)
    if a.out:
        os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
        with open(a.out, "w") as f:
            f.write(text)
    else:
        sys.stdout.write(text)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=2)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""The contact classifier across the two contact-event models, in both directions.

clipgen's contact clips (the model the defaults were tuned on) and scenegen's (a spoon meeting a
sphere, derived afresh: tools/scenegen/README.md) are each split into tuning seeds and scoring
seeds. One direction is the defaults: tuned on clipgen's tuning seeds, scored on scenegen's
scoring seeds. The other is tuned here: a grid over the classifier's keys on scenegen's tuning
seeds only, the best setting (verdicts right, "unsure" counted wrong; then fewer wrong
sequences) scored on clipgen's scoring seeds, and for reference on scenegen's scoring seeds.

  tools/eval/contact_cross.py --build build/host-release --out docs/eval/contact-cross.md
"""
import argparse
import itertools
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import eval as ev  # tools/eval/eval.py: clips, replays, pooling

TUNING_SEEDS = [11, 12, 13, 14, 15]
SCORING_SEEDS = [5001, 5002, 5003, 5004, 5005]
GRID = {
    "contact.hand_moving": ["0.2", "0.35", "0.5", "0.7"],
    "contact.move_px": ["24", "32", "48"],
    "contact.unsure_score": ["0.4", "0.6"],
}


def jobs_for(build, maker, seeds, work):
    """The 4 x len(seeds) contact clips of one model, named as eval.py names them."""
    exe = ev.tool(build, "tools/clipgen/fs_clipgen" if maker == "clipgen" else
                  "tools/scenegen/fs_scenegen")
    if exe is None:
        sys.exit(f"contact_cross: no {maker} in {build} (build it first: tools/dev build)")
    name = f"{maker} contact"
    jobs = []
    for seed in seeds:
        for t in ev.CONTACT_TYPES:
            out = os.path.join(work, f"{maker}_contact_{t}_{seed}.avi")
            if maker == "clipgen":
                make = [exe, "--type", t, "--seed", str(seed), "--frames", "240", "--out", out]
            else:
                make = [exe, "--class", t, "--seed", str(seed), "--out", out]
            jobs.append((name, out, make, []))
    return jobs


def made(jobs, refused):
    """The jobs whose clip exists or the generator makes; the refused ones go to `refused` (the
    generator refuses a planned path that runs near the table's horizon: choose another seed)."""
    kept = []
    for job in jobs:
        avi = job[1]
        if not os.path.exists(avi):
            r = subprocess.run(job[2], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
            if r.returncode != 0:
                refused.append(os.path.basename(avi)[:-4])
                continue
        kept.append(job)
    return kept


def score(jobs, fingersight, sets, workers):
    with ThreadPoolExecutor(max_workers=workers) as pool_:
        results = list(pool_.map(lambda j: ev.run_one(j, fingersight, sets), jobs))
    row = ev.pool(results)[0] if results else None
    return row


def describe(row):
    right = row["contact_right"] or 0.0
    unsure = row["unsure"] / row["events"] if row["events"] else 0.0
    return (f"{round(right * row['events'])} of {row['events']} ({100 * right:.0f} %) | "
            f"{row['unsure']} ({100 * unsure:.0f} %) | {row['wrong_sequences']}")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--build", default="build/host-release")
    p.add_argument("--out", help="markdown (default: stdout)")
    p.add_argument("--jobs", type=int, default=2)
    a = p.parse_args()
    fingersight = ev.tool(a.build, "tools/fingersight/fingersight")
    if fingersight is None:
        sys.exit(f"contact_cross: no fingersight in {a.build} (build it first: tools/dev build)")
    work = os.path.join(a.build, "eval", "contact-cross")
    os.makedirs(work, exist_ok=True)
    refused = []
    scenegen_tuning = made(jobs_for(a.build, "scenegen", TUNING_SEEDS, work), refused)
    scenegen_scoring = made(jobs_for(a.build, "scenegen", SCORING_SEEDS, work), refused)
    clipgen_scoring = made(jobs_for(a.build, "clipgen", SCORING_SEEDS, work), refused)

    grid = []
    keys = list(GRID)
    for values in itertools.product(*(GRID[k] for k in keys)):
        sets = [f"{k}={v}" for k, v in zip(keys, values)]
        row = score(scenegen_tuning, fingersight, sets, a.jobs)
        grid.append((row["contact_right"] or 0.0, -row["wrong_sequences"], sets, row))
        print(" ".join(sets), "->", describe(row), file=sys.stderr)
    grid.sort(key=lambda g: (g[0], g[1]), reverse=True)
    best_sets, best_row = grid[0][2], grid[0][3]

    defaults_on_scenegen = score(scenegen_scoring, fingersight, [], a.jobs)
    defaults_on_clipgen = score(clipgen_scoring, fingersight, [], a.jobs)
    best_on_clipgen = score(clipgen_scoring, fingersight, best_sets, a.jobs)
    best_on_scenegen = score(scenegen_scoring, fingersight, best_sets, a.jobs)

    lines = [
        "# Contact verdicts across the two event models",
        "",
        "`tools/eval/contact_cross.py` (run by hand: about 15 minutes). Events: the four contact "
        f"events of each seed; tuning seeds {TUNING_SEEDS}, scoring seeds {SCORING_SEEDS}. "
        "\"Right\": the first verdict within 15 frames of the event is its label; \"unsure\" is "
        "not right. Wrong sequences: corrective sequences the wearer would have felt that were "
        "wrong.",
        "",
        "| tuned on | settings | scored on | verdicts right | unsure | wrong sequences |",
        "|---|---|---|---|---|---|",
        f"| clipgen (tuning seeds) | the defaults | clipgen scoring | {describe(defaults_on_clipgen)} |",
        f"| clipgen (tuning seeds) | the defaults | **scenegen scoring** | "
        f"{describe(defaults_on_scenegen)} |",
        f"| scenegen (tuning seeds) | `{' '.join(best_sets)}` | **clipgen scoring** | "
        f"{describe(best_on_clipgen)} |",
        f"| scenegen (tuning seeds) | `{' '.join(best_sets)}` | scenegen scoring | "
        f"{describe(best_on_scenegen)} |",
        "",
        f"The grid on scenegen's tuning seeds ({len(grid)} settings; best first, top 5):",
        "",
        "| settings | verdicts right | unsure | wrong sequences |",
        "|---|---|---|---|",
    ]
    for _, _, sets, row in grid[:5]:
        lines.append(f"| `{' '.join(sets)}` | {describe(row)} |")
    lines.append(f"| ... worst: `{' '.join(grid[-1][2])}` | {describe(grid[-1][3])} |")
    if refused:
        lines += ["", f"Clips the generator refused (a planned path near the table's horizon), "
                      f"left out: {', '.join(refused)}."]
    text = "\n".join(lines) + "\n"
    if a.out:
        with open(a.out, "w") as f:
            f.write(text)
    sys.stdout.write(text)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""The README's accuracy table ("Accuracy"), measured: each clip of the standard suite from
scoring seeds (fs_clipgen --suite DIR --seeds scoring; the build makes it in
build/host-release/suite-scoring) replayed with `fingersight bench --truth` three ways: the
defaults, without thin parts, support map, outline gate and confirmation, and the paper's method.

  tools/eval/accuracy_table.py --build build/host-release

Prints the markdown table; the README's copy is this output."""
import argparse
import json
import os
import subprocess
import tempfile

CLIPS = [  # (row, clip, settings every column adds)
    ("spoon, near", "checker_spoon_near", [], "23.4 (7 cm)"),
    ("spoon, far", "checker_spoon_far", [], "68.4 (10.5 cm)"),
    ("spoon, left hand", "checker_spoon_left_hand", ["tool.hand=left"], ""),
    ("spoon, dim room", "checker_spoon_dim", [], ""),
    ("spoon over real photos", "photo_spoon_near", [], ""),
    ("thin-necked spoon", "checker_thin_spoon_near", [], ""),
    ("fork, near (tines 3-4 px)", "checker_fork_near", [], ""),
    ("fork, far (tines ~2.5 px)", "checker_fork_far", [], ""),
    ("plain desk", "plain_spoon_near", [], '"vulnerable"'),
    ("still camera", "static_spoon_near", [], ""),
]
WITHOUT = ["tool.thin_k=0", "tool.support=false", "tool.min_edge_support=0",
           "tool.confirm_frames=1", "tool.min_tip_persist=0"]
# README, "How the tool is found": these keys off are the paper's method exactly.
PAPER = ["tool.anchored=false", "tool.merge_gap_px=0", "tool.thin_k=0", "tool.support=false",
         "tool.min_edge_support=0", "tool.exposure=false", "tool.confirm_frames=1",
         "tool.min_tip_persist=0"]


def replay(fingersight, suite, clip, sets):
    with tempfile.TemporaryDirectory() as tmp:
        summary = os.path.join(tmp, "s.json")
        cmd = [fingersight, "bench", "--quiet", "--video", os.path.join(suite, clip + ".avi"),
               "--truth", os.path.join(suite, clip + ".csv"), "--summary", summary]
        for s in sets:
            cmd += ["--set", s]
        subprocess.run(cmd, check=True)
        with open(summary) as f:
            t = json.load(f)["truth"]
    wrong = round(t["wrong_tip_rate"] * t["frames"])
    return t["detect_rate"], t["tip_err_px"], wrong


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--build", default="build/host-release")
    a = p.parse_args()
    fingersight = os.path.join(a.build, "tools/fingersight/fingersight")
    suite = os.path.join(a.build, "suite-scoring")
    print("| clip | tip reported | mean / median px | > 50 px off | without thin parts, support, "
          "gate, confirmation | the paper's method | paper (seed 001) |")
    print("|---|---|---|---|---|---|---|")
    for row, clip, sets, paper in CLIPS:
        # The defaults, then without the additions, then the paper's method.
        (rate, err, wrong), *others = [replay(fingersight, suite, clip, sets + extra)
                                       for extra in ([], WITHOUT, PAPER)]
        if rate == 0:
            rates = " | ".join(f"{r * 100:.0f} %" for r, _, _ in others)
            print(f"| {row} | 0 % (no tip made up) | | | {rates} | {paper} |")
            continue
        cols = " | ".join(f"{e['mean']:.1f} / {e['median']:.1f}, {w}" for _, e, w in others)
        print(f"| {row} | {rate * 100:.0f} % | {err['mean']:.1f} / {err['median']:.1f} | {wrong} | "
              f"{cols} | {paper} |")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Re-measures the README's figures, each by the command named beside it in the README, into one
folder (default build/host-release/figures) with an index.md saying which README section each
output feeds. `tools/dev figures` runs it after a build; then compare (or copy) by hand: the
README is prose around the figures, so this does not edit it.

Not here, because they need root or minutes of emulation, and are run by their own commands:
the emulated board (`tools/dev board-test`), the Debian 13 suite (`tools/dev trixie-test`), the
packages (`tools/dev package`, lintian), the aarch64 instruction counts (`tools/dev insn-count`),
the camera settings and the two contact models (tools/eval/camera_settings.py, contact_cross.py:
docs/eval/)."""
import argparse
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
SWEEP_CLIPS = ["checker_spoon_near", "checker_spoon_far", "checker_thin_spoon_near",
               "checker_fork_near", "photo_spoon_near"]  # docs/sweep: the tuning suite's


def steps(build, out):
    """(name, README section, command, output file): run in this order."""
    fs = os.path.join(build, "tools/fingersight/fingersight")
    py = sys.executable
    return [
        ("accuracy", "Accuracy: the table (suite from scoring seeds)",
         [py, os.path.join(HERE, "accuracy_table.py"), "--build", build], "accuracy.md"),
        ("many seeds", "Accuracy: 'today spoon near ... fork near' (scoring seeds 5201-5208)",
         [os.path.join(build, "tools/bench/fs_many_seeds_test")], "many_seeds.txt"),
        ("scoring", "Accuracy: per clip class, ADA; docs/eval/scoring.md's top table",
         [py, os.path.join(HERE, "eval.py"), "--build", build, "--set", "scoring",
          "--out", os.path.join(out, "scoring.md")], None),
        ("sweep", "Studies and calibration: sweep (table, docs/sweep/)",
         [fs, "sweep", "--clips",
          *[os.path.join(build, "suite", c + ".avi") for c in SWEEP_CLIPS],
          "--out", os.path.join(out, "sweep")], "sweep.log"),
        ("speed", "Speed: the table (ours vs OpenCV, one process)",
         [os.path.join(build, "tests/fs_vision_bench"), "--benchmark_min_time=0.5"],
         "speed.txt"),
        ("frame time", "The bench: --preload --repeat (whole loop per frame)",
         [fs, "bench", "--video", os.path.join(build, "clips/sample.avi"), "--preload",
          "--repeat", "20"], "frame_time.txt"),
    ]


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--build", default=os.path.join(REPO, "build/host-release"))
    p.add_argument("--out", default=None, help="folder (default BUILD/figures)")
    p.add_argument("--only", default=None, help="the steps whose name contains this")
    a = p.parse_args()
    out = a.out or os.path.join(a.build, "figures")
    os.makedirs(out, exist_ok=True)
    index = ["# README figures, re-measured", "",
             f"By `tools/eval/figures.py --build {a.build}` on "
             f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}.", "",
             "| README section | command | output | seconds |", "|---|---|---|---|"]
    failed = []
    for name, section, cmd, file in steps(a.build, out):
        if a.only and a.only not in name:
            continue
        target = os.path.join(out, file) if file else None
        print(f"figures: {name}: {' '.join(os.path.relpath(c) if os.path.exists(c) else c for c in cmd)}",
              flush=True)
        start = time.monotonic()
        with open(target, "w") if target else open(os.devnull, "w") as f:
            rc = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT).returncode
        took = time.monotonic() - start
        if rc != 0:
            failed.append(name)
        shown = os.path.relpath(target or os.path.join(out, "scoring.md"), out)
        index.append(f"| {section} | `{' '.join(os.path.basename(c) if c.startswith('/') else c for c in cmd)}` "
                     f"| {shown}{' (FAILED, rc ' + str(rc) + ')' if rc else ''} | {took:.0f} |")
    with open(os.path.join(out, "index.md"), "w") as f:
        f.write("\n".join(index) + "\n")
    print(f"figures: {out}/index.md")
    if failed:
        print(f"figures: failed: {', '.join(failed)} (see their outputs)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/bin/bash
# The loop frame time with and without the setup page streaming (README, "What it costs the
# loop"), alternated: 3 pairs of 10 s runs. tools/eval/page_cost.sh [BUILD]
B=${1:-build/host-release}
FS=$B/tools/fingersight/fingersight
CLIP=$B/clips/sample.avi
T=$(mktemp -d)
export T
for i in 1 2 3; do
  $FS run --video $CLIP --loop --for 10 --set tactors.backend=recording --quiet --summary $T/pt_off_$i.json
  $FS run --video $CLIP --loop --for 10 --set tactors.backend=recording --quiet --summary $T/pt_on_$i.json --web 127.0.0.1:18088 --set web.token_file=$T/pt_token &
  pid=$!
  sleep 1
  timeout 9 curl -s -N http://127.0.0.1:18088/stream -o $T/pt_stream_$i.bin &
  wait $pid
  wait
  echo "stream bytes $(stat -c %s $T/pt_stream_$i.bin)"
done
python3 - <<'PY'
import json, os
for kind in ("off","on"):
    for i in (1,2,3):
        j=json.load(open(os.environ["T"] + f"/pt_{kind}_{i}.json"))
        t=j["timing_ms"]
        print(kind, i, {k: (v.get("median"), v.get("p99")) for k,v in t.items() if isinstance(v,dict)})
PY
rm -rf "$T"

// The setup page: plain HTML and a little JavaScript, no framework, sized for a phone. The live
// view is /stream (MJPEG) where the browser shows it, else /frame.jpg refreshed; the state is
// /state.json once a second; the buttons POST /action with the token typed once (kept in the
// tab's sessionStorage, never in a cookie) or given as ?token= in the address.
#include "web_page.h"

namespace fs::firmware {

const char kSetupPage[] = R"html(<!doctype html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>FingerSight setup</title>
<style>
body{font-family:sans-serif;margin:0.5em;max-width:40em}
img{width:100%;max-width:640px;background:#222;image-rendering:pixelated}
button{font-size:1.1em;padding:0.6em 0.9em;margin:0.2em;min-width:5em}
.pad{display:grid;grid-template-columns:repeat(3,6em);gap:0.2em}
.pad button{margin:0}
pre{background:#f4f4f4;padding:0.5em;overflow-x:auto;font-size:0.85em}
#msg{min-height:1.3em;font-weight:bold}
</style></head><body>
<h1>FingerSight setup</h1>
<img id="view" alt="live view: the camera's picture with the tip (green cross), the target (red circle) and the cue (yellow arrow)">
<p id="summary">waiting for the ring...</p>
<h2>Tactor test</h2>
<div class="pad">
<span></span><button data-action="pulse" data-tactor="up">Up</button><span></span>
<button data-action="pulse" data-tactor="left">Left</button><span></span><button data-action="pulse" data-tactor="right">Right</button>
<span></span><button data-action="pulse" data-tactor="down">Down</button><span></span>
</div>
<h2>Guidance</h2>
<button data-action="pause">Pause</button><button data-action="resume">Resume</button>
<button data-action="mode" data-mode="tool">Tool mode</button><button data-action="mode" data-mode="reach">Reach mode</button>
<p><label>Token <input id="token" size="34" autocomplete="off"></label></p>
<p id="msg"></p>
<details><summary>State</summary><pre id="state"></pre></details>
<script>
"use strict";
const q = new URLSearchParams(location.search);
const tokenBox = document.getElementById("token");
tokenBox.value = q.get("token") || sessionStorage.getItem("fs-token") || "";
tokenBox.onchange = () => sessionStorage.setItem("fs-token", tokenBox.value.trim());
const viewSuffix = () => q.get("token") ? "token=" + encodeURIComponent(q.get("token")) : "";
const img = document.getElementById("view");
let still = false;
function nextStill() {
  img.src = "/frame.jpg?" + viewSuffix() + "&t=" + Date.now();
}
img.onerror = () => { still = true; setTimeout(nextStill, 500); };
img.onload = () => { if (still) setTimeout(nextStill, 300); };
img.src = "/stream?" + viewSuffix();
const msg = document.getElementById("msg");
async function state() {
  try {
    const r = await fetch("/state.json?" + viewSuffix());
    if (!r.ok) { msg.textContent = "state: " + r.status + " " + (await r.text()); return; }
    const s = await r.json();
    document.getElementById("state").textContent = JSON.stringify(s, null, 1);
    const f = s.frame;
    document.getElementById("summary").textContent =
      "loop " + s.state + ", " + s.mode + " mode" + (s.paused ? ", PAUSED" : "") +
      (s.camera_lost ? ", camera lost" : "") + "; frames " + s.counters.frames +
      ", cues " + s.counters.cues + "; last cue " + s.last_cue.cue +
      (f ? "; tool " + f.tool + (f.target ? ", target seen" : ", no target") : "");
  } catch (e) { msg.textContent = "no answer from the ring"; }
}
setInterval(state, 1000); state();
for (const b of document.querySelectorAll("button[data-action]")) {
  b.onclick = async () => {
    const body = new URLSearchParams({action: b.dataset.action});
    if (b.dataset.tactor) body.set("tactor", b.dataset.tactor);
    if (b.dataset.mode) body.set("mode", b.dataset.mode);
    const r = await fetch("/action", {method: "POST", body: body,
      headers: {"X-FingerSight-Token": tokenBox.value.trim()}});
    msg.textContent = r.ok ? "sent: " + (await r.json()).command : r.status + ": " + (await r.text());
    state();
  };
}
</script></body></html>
)html";

}  // namespace fs::firmware

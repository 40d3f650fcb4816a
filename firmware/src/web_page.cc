// The setup page: plain HTML and a little JavaScript, no framework, sized for a phone. The live
// view is /stream (MJPEG) where the browser shows it, else /frame.jpg refreshed; the state is
// /state.json once a second; the buttons POST /action with the token typed once (kept in the
// tab's sessionStorage, never in a cookie) or given as ?token= in the address. A tap on the
// view learns the target's colour there (action=learn at the tap, in view pixels); Measure runs
// the aim calibration on the running loop (action=aim, about 3 s).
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
#view{cursor:crosshair}
select{font-size:1.1em}
</style></head><body>
<h1>FingerSight setup</h1>
<img id="view" alt="live view: the camera's picture with what passes the target's colour test tinted red, the tip (green cross), the target (red circle), the cue (yellow arrow) and the tactors (bottom right, orange while on)">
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
<h2>State patterns</h2>
<div id="states"></div>
<h2>Target colour</h2>
<p>Hold the wearer's food in view and tap it on the picture.</p>
<p id="colour">no colour learnt yet</p>
<button data-action="colour_use">Use now</button><button data-action="colour_save">Save to profile</button>
<h2>Aim (reach mode)</h2>
<p>The wearer points the ring at the red target straight ahead and holds still for 3 s.</p>
<p id="aim">no aim measured yet</p>
<button data-action="aim">Measure</button><button data-action="aim_save">Save to profile</button>
<h2>Camera mounting</h2>
<label>Rotation <select id="rotation"><option>0</option><option>90</option><option>180</option><option>270</option></select></label>
<label><input type="checkbox" id="mirror"> mirrored</label>
<button data-action="mounting">Save to profile</button>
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
const states = ["ready", "camera_lost", "camera_back", "tool_found", "tool_lost", "paused",
                "resumed", "mode_tool", "mode_reach", "fault"];
for (const name of states) {
  const b = document.createElement("button");
  b.dataset.action = "state"; b.dataset.state = name; b.textContent = name.replace("_", " ");
  document.getElementById("states").appendChild(b);
}
async function act(fields) {
  const r = await fetch("/action", {method: "POST", body: new URLSearchParams(fields),
    headers: {"X-FingerSight-Token": tokenBox.value.trim()}});
  const text = await r.text();
  msg.textContent = r.ok ? "done: " + JSON.parse(text).command : r.status + ": " + text;
  state();
  return r.ok ? JSON.parse(text) : null;
}
for (const b of document.querySelectorAll("button[data-action]")) {
  b.onclick = () => {
    const f = {action: b.dataset.action};
    for (const k of ["tactor", "mode", "state"]) if (b.dataset[k]) f[k] = b.dataset[k];
    if (f.action === "mounting") {
      f.rotation = document.getElementById("rotation").value;
      f.mirror = document.getElementById("mirror").checked ? "true" : "false";
    }
    act(f).then((r) => {
      if (r && f.action === "aim") document.getElementById("aim").textContent =
        "offset (" + r.dx + ", " + r.dy + ") px, spread " + r.spread_px + " px, target in " +
        r.used + " of " + r.frames + " frames: aim_dx " + r.aim_dx + ", aim_dy " + r.aim_dy +
        (r.zeroed ? " (within the deadband: zero)" : "") + (r.clamped ? " (clamped)" : "");
    });
  };
}
img.onclick = async (e) => {
  // The tap in the view's own pixels (the picture is scaled to the screen).
  const x = Math.floor(e.offsetX * img.naturalWidth / img.clientWidth);
  const y = Math.floor(e.offsetY * img.naturalHeight / img.clientHeight);
  const c = await act({action: "learn", x: x, y: y});
  if (c) document.getElementById("colour").textContent =
    "learnt at (" + x + ", " + y + "): y " + c.y.join("..") + ", u " + c.u.join("..") +
    ", v " + c.v.join("..") + "; the food " + c.area_px + " px, of its colour elsewhere " +
    c.elsewhere_px + " px" + (c.warning ? " - " + c.warning : "");
};
</script></body></html>
)html";

}  // namespace fs::firmware

// Writes the self-contained dance page (see dance_page.h). The motion is embedded as integer
// millimetres to keep the file small; the script reads audio.currentTime on every animation frame,
// so picture and music stay in sync through pauses and seeks.
#include "apps/dance_page.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/io.h"

namespace choreo::app {
namespace {

const char* kPageHead = R"HTML(<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>choreo — __TITLE__</title>
<style>
 body{margin:0;background:#14161b;color:#dde;font:14px system-ui,sans-serif}
 header{padding:10px 16px;display:flex;gap:16px;align-items:center}
 h1{font-size:16px;margin:0;font-weight:600}
 #stage{display:block;margin:0 auto;background:radial-gradient(#2a2f3a,#14161b);cursor:grab}
 #timeline{position:relative;height:46px;margin:8px 16px;background:#1d2028;border-radius:4px;overflow:hidden;cursor:pointer}
 .cau{position:absolute;top:0;height:30px;border-right:1px solid #14161b;font-size:11px;line-height:30px;
      overflow:hidden;white-space:nowrap;text-indent:3px;color:#111}
 .beat{position:absolute;top:32px;width:1px;height:12px;background:#667}
 #cursor{position:absolute;top:0;width:2px;height:46px;background:#fff}
 #now{font-variant-numeric:tabular-nums;min-width:160px}
 audio{height:32px}
</style></head><body>
<header><h1>__TITLE__</h1><audio id="audio" controls src="__AUDIO__"></audio><span id="now"></span></header>
<canvas id="stage" width="960" height="540"></canvas>
<div id="timeline"><div id="cursor"></div></div>
<script>
const DATA = )HTML";

const char* kPageTail = R"HTML(;
const audio = document.getElementById('audio'), cv = document.getElementById('stage'), g = cv.getContext('2d');
const M = DATA.motion, J = M.parents.length, nF = M.frames.length / (3 * J);
const dur = Math.max(DATA.timeline.length ? DATA.timeline[DATA.timeline.length - 1].end : 0, M.start + nF / M.fps);
let yaw = 0.6, pitch = -0.3, dragging = null;
cv.onmousedown = e => dragging = [e.clientX, e.clientY, yaw, pitch];
window.onmouseup = () => dragging = null;
window.onmousemove = e => { if (dragging) { yaw = dragging[2] + (e.clientX - dragging[0]) / 200;
  pitch = Math.max(-1.2, Math.min(1.2, dragging[3] + (e.clientY - dragging[1]) / 200)); } };
// timeline
const tl = document.getElementById('timeline');
const hue = s => { let h = 0; for (const c of s) h = (h * 31 + c.charCodeAt(0)) % 360; return h; };
for (const u of DATA.timeline) {
  const d = document.createElement('div'); d.className = 'cau'; d.textContent = u.tag;
  d.title = u.tag + '  ' + u.start.toFixed(2) + '–' + u.end.toFixed(2) + ' s, ' + u.beats + ' beats';
  d.style.left = (100 * u.start / dur) + '%'; d.style.width = (100 * (u.end - u.start) / dur) + '%';
  d.style.background = 'hsl(' + hue(u.tag.split('-').slice(0, 2).join('-')) + ',55%,62%)'; tl.appendChild(d);
}
for (const b of DATA.beats) { const d = document.createElement('div'); d.className = 'beat';
  d.style.left = (100 * b / dur) + '%'; tl.appendChild(d); }
tl.onclick = e => { const r = tl.getBoundingClientRect(); audio.currentTime = dur * (e.clientX - r.left) / r.width; };
const cursor = document.getElementById('cursor'), now = document.getElementById('now');
function joint(f, j) { const o = 3 * (f * J + j); return [M.frames[o] / 1000, M.frames[o + 1] / 1000, M.frames[o + 2] / 1000]; }
function project(p, c) {
  let x = p[0] - c[0], y = p[1], z = p[2] - c[2];
  const cy = Math.cos(yaw), sy = Math.sin(yaw); [x, z] = [cy * x - sy * z, sy * x + cy * z];
  const cp = Math.cos(pitch), sp = Math.sin(pitch); [y, z] = [cp * (y - 1) - sp * z, sp * (y - 1) + cp * z];
  const s = 560 / (z + 4); return [cv.width / 2 + s * x, cv.height * 0.5 - s * y, z + 4];
}
function draw() {
  const t = audio.currentTime; let f = Math.round((t - M.start) * M.fps); f = Math.max(0, Math.min(nF - 1, f));
  const root = joint(f, 0); g.clearRect(0, 0, cv.width, cv.height);
  g.strokeStyle = '#3a4050'; g.lineWidth = 1;  // floor grid around the dancer
  for (let i = -3; i <= 3; i++) for (const [a, b] of [[[i, 0, -3], [i, 0, 3]], [[-3, 0, i], [3, 0, i]]]) {
    const p = project([a[0] + Math.round(root[0]), 0, a[2] + Math.round(root[2])], root),
          q = project([b[0] + Math.round(root[0]), 0, b[2] + Math.round(root[2])], root);
    if (p[2] < 0.5 || q[2] < 0.5) continue;  // behind or too close to the camera: skip, don't wrap
    g.beginPath(); g.moveTo(p[0], p[1]); g.lineTo(q[0], q[1]); g.stroke(); }
  g.lineCap = 'round'; g.lineWidth = 6; g.strokeStyle = '#f0c36a';
  for (let j = 1; j < J; j++) { const pj = M.parents[j]; if (pj < 0) continue;
    const a = project(joint(f, pj), root), b = project(joint(f, j), root);
    g.beginPath(); g.moveTo(a[0], a[1]); g.lineTo(b[0], b[1]); g.stroke(); }
  const head = project(joint(f, M.head), root);
  g.fillStyle = '#f0c36a'; g.beginPath(); g.arc(head[0], head[1], 12, 0, 7); g.fill();
  let cur = ''; for (const u of DATA.timeline) if (t >= u.start && t < u.end) cur = u.tag;
  now.textContent = t.toFixed(2) + ' s  ' + cur; cursor.style.left = (100 * t / dur) + '%';
  requestAnimationFrame(draw);
}
requestAnimationFrame(draw);
</script></body></html>
)HTML";

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size())) s.replace(p, from.size(), to);
  return s;
}

std::string html_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '&': o += "&amp;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

}  // namespace

void write_dance_page(const std::string& path, const PageData& d) {
  const size_t J = d.motion.parents.size();
  if (J == 0 || d.motion.joint_names.size() != J) throw std::runtime_error(path + ": dance page needs a skeleton");
  nlohmann::json j;
  j["title"] = d.title;
  nlohmann::json tl = nlohmann::json::array();
  for (const PageCAU& u : d.timeline) tl.push_back({{"tag", u.tag}, {"start", u.start_s}, {"end", u.end_s}, {"beats", u.beats}});
  j["timeline"] = tl;
  j["beats"] = d.beats;
  nlohmann::json m;
  m["names"] = d.motion.joint_names;
  m["parents"] = d.motion.parents;
  m["fps"] = d.motion.fps;
  m["start"] = d.motion.start_s;
  int head = 0;
  for (size_t i = 0; i < J; ++i)
    if (d.motion.joint_names[i].find("ead") != std::string::npos) head = static_cast<int>(i);
  m["head"] = head;
  std::vector<int> flat;
  flat.reserve(d.motion.positions.size() * J * 3);
  for (const auto& frame : d.motion.positions) {
    if (frame.size() != J) throw std::runtime_error(path + ": a motion frame has the wrong joint count");
    for (const auto& p : frame)
      for (float v : p) {
        if (!std::isfinite(v)) throw std::runtime_error(path + ": motion contains a NaN or infinite position");
        flat.push_back(static_cast<int>(std::lround(v * 1000.0f)));
      }
  }
  m["frames"] = flat;
  j["motion"] = m;
  // "</" inside a <script> would end it early; JSON escapes it harmlessly as "<\/".
  const std::string data = replace_all(j.dump(), "</", "<\\/");
  std::string page = replace_all(replace_all(kPageHead, "__TITLE__", html_escape(d.title)), "__AUDIO__", html_escape(d.audio_file));
  write_file_atomic(path, page + data + kPageTail);
}

PageMotion page_motion(const motion::Motion& m) {
  PageMotion pm;
  pm.joint_names = m.skeleton.names;
  pm.parents = m.skeleton.parents;
  const int step = std::max(1, static_cast<int>(std::lround(m.fps / 30.0)));
  pm.fps = m.fps / step;
  for (int f = 0; f < m.frames(); f += step) {
    std::vector<std::array<float, 3>> frame;
    for (const Eigen::Vector3d& p : motion::forward_kinematics(m, f))
      frame.push_back({static_cast<float>(p.x() / 1000), static_cast<float>(p.z() / 1000), static_cast<float>(-p.y() / 1000)});
    pm.positions.push_back(std::move(frame));
  }
  return pm;
}

}  // namespace choreo::app

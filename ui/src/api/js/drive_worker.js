// The manual drive's sender in the browser, a Web Worker: the
// page's main thread blocks for a whole frame (~0.1-0.3 s under software
// WebGL), longer than the server's 150 ms lease, so the timer that sends
// the held target at 25 Hz runs here, on a thread of its own, as the
// native console's runs on one. The page posts the target every frame
// ({"url"} once, then {"target": [vx, vy, wz]} or {"target": null}); the
// worker sends it every 40 ms, a release once when let go or when the
// page stops renewing for 0.6 s (model/hold.rs has the same rules), and
// posts back what the socket says ({"socket"}, {"text"}, {"closed"},
// {"sent"}).
"use strict";
const PERIOD_MS = 40, RENEW_MS = 600, IDLE_MS = 3000, RETRY_MS = 1000;
let url = null, ws = null, open = false, seq = 0;
let target = null, renewed = 0, lastSent = -1, releaseOwed = false;
let lastActive = 0, retryAt = 0;

function post(o) { postMessage(JSON.stringify(o)); }

function connect(now) {
  if (ws || !url || now < retryAt) return;
  retryAt = now + RETRY_MS;
  try {
    ws = new WebSocket(url);
  } catch (err) {
    ws = null;
    post({ closed: "cannot open the drive socket: " + err });
    return;
  }
  post({ socket: "connecting" });
  const me = ws;
  ws.onopen = () => { if (ws === me) { open = true; post({ socket: "open" }); tick(); } };
  ws.onmessage = (ev) => { if (typeof ev.data === "string") post({ text: ev.data }); };
  ws.onclose = (ev) => {
    if (ws !== me) return;
    ws = null; open = false;
    post({ closed: ev.reason ? "closed by the server (" + ev.code + "): " + ev.reason : "" });
  };
}

function tick() {
  const now = performance.now();
  if (target && now - renewed > RENEW_MS) { target = null; releaseOwed = true; }
  if (releaseOwed) {
    releaseOwed = false; lastSent = -1; lastActive = now;
    if (open) ws.send(JSON.stringify({ released: true }));
    return;
  }
  if (target) {
    lastActive = now;
    if (lastSent >= 0 && now - lastSent < PERIOD_MS - 0.001) return;
    if (!open) { connect(now); return; }
    seq += 1;
    ws.send(JSON.stringify({ vx: target[0], vy: target[1], wz: target[2], seq: seq }));
    lastSent = now;
    post({ sent: 1 });
  } else if (ws && now - lastActive > IDLE_MS) {
    const old = ws; ws = null; open = false; old.close();
    post({ closed: "closed after 3 s without the deadman" });
  }
}

onmessage = (e) => {
  const m = JSON.parse(e.data);
  if (m.url) url = m.url;
  if ("target" in m) {
    const t = m.target;
    if (Array.isArray(t) && t.length === 3 && t.every(Number.isFinite)) {
      target = t; renewed = performance.now(); tick();
    } else if (target) {
      target = null; releaseOwed = true; tick();
    }
  }
};

setInterval(tick, 5);

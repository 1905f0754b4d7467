// The page of `compliance-display serve`: shows the frames the server
// streams and sends pointer, wheel and key input back. All UI is the app's
// own, drawn on the server; this script only displays and forwards.
"use strict";
(() => {
  const canvas = document.getElementById("view");
  const ctx = canvas.getContext("2d");
  const $ = (id) => document.getElementById(id);
  const token = new URLSearchParams(location.search).get("token");
  const query = token ? "?token=" + encodeURIComponent(token) : "";
  const ws = new WebSocket((location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/ws" + query);
  ws.binaryType = "arraybuffer";
  let you = null, n = 0, frames = 0, rateFrames = 0, rateStart = performance.now();
  // For tests and curious users: the last frame's header numbers.
  const shown = window.complianceDisplay = { frames: 0, frame: 0, input: 0, t_s: 0, you: null, driver: null, drivers: [] };

  function send(msg) { if (ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify(msg)); }
  function showError(text) { $("error").textContent = text; }

  ws.onopen = () => { $("conn").textContent = "connected"; };
  ws.onclose = (e) => { $("conn").textContent = "disconnected" + (e.reason ? ": " + e.reason : ""); };
  ws.onerror = () => showError("the connection failed");
  ws.onmessage = (e) => {
    if (typeof e.data === "string") {
      const m = JSON.parse(e.data);
      if (m.type === "hello") { you = shown.you = m.you; }
      else if (m.type === "driver") { showDriver(m.driver); }
      else if (m.type === "error") { showError(m.message); }
      else if (m.type === "bye") { $("conn").textContent = "the server ended the session"; }
      return;
    }
    const dv = new DataView(e.data);
    const magic = String.fromCharCode(dv.getUint8(0), dv.getUint8(1), dv.getUint8(2), dv.getUint8(3));
    if (magic !== "CDF1") { showError("not a frame"); return; }
    const kind = dv.getUint8(4) === 1 ? "image/png" : "image/jpeg";
    const frame = Number(dv.getBigUint64(8, true));
    const input = Number(dv.getBigUint64(16, true));
    const t_s = dv.getFloat64(24, true);
    createImageBitmap(new Blob([new Uint8Array(e.data, 32)], { type: kind })).then((bmp) => {
      if (canvas.width !== bmp.width || canvas.height !== bmp.height) {
        canvas.width = bmp.width; canvas.height = bmp.height;
      }
      ctx.drawImage(bmp, 0, 0);
      bmp.close();
      frames++; rateFrames++;
      Object.assign(shown, { frames, frame, input, t_s });
      document.body.dataset.frames = String(frames);
      // Shown: the server may send the next one.
      send({ type: "ack", frame });
      const now = performance.now();
      if (now - rateStart >= 1000) {
        $("rate").textContent = (rateFrames * 1000 / (now - rateStart)).toFixed(1) + " fps, t = " + t_s.toFixed(1) + " s";
        rateFrames = 0; rateStart = now;
      }
    }, () => { showError("a frame did not decode"); send({ type: "ack", frame }); });
  };

  function showDriver(driver) {
    shown.driver = driver;
    if (driver !== null && !shown.drivers.includes(driver)) shown.drivers.push(driver);
    const el = $("drive");
    if (driver === null) { el.textContent = "nobody drives: press on the view to drive"; el.className = ""; }
    else if (driver === you) { el.textContent = "you drive"; el.className = "drive-you"; }
    else { el.textContent = "client " + driver + " drives (you watch)"; el.className = "drive-other"; }
  }

  function mods(e) { return { shift: e.shiftKey, ctrl: e.ctrlKey, alt: e.altKey, meta: e.metaKey }; }
  // Canvas pixels (= the app's points) of a pointer event.
  function at(e) {
    const r = canvas.getBoundingClientRect();
    return { x: (e.clientX - r.left) * canvas.width / r.width, y: (e.clientY - r.top) * canvas.height / r.height };
  }
  function pointer(kind, e) {
    const p = at(e);
    send({ type: "pointer", n: ++n, kind, x: p.x, y: p.y, button: Math.min(e.button < 0 ? 0 : e.button, 2), mods: mods(e) });
  }
  canvas.addEventListener("pointerdown", (e) => { canvas.focus(); canvas.setPointerCapture(e.pointerId); pointer("down", e); e.preventDefault(); });
  canvas.addEventListener("pointermove", (e) => pointer("move", e));
  canvas.addEventListener("pointerup", (e) => { pointer("up", e); e.preventDefault(); });
  canvas.addEventListener("contextmenu", (e) => e.preventDefault());
  canvas.addEventListener("wheel", (e) => {
    const p = at(e);
    const scale = e.deltaMode === 1 ? 40 : e.deltaMode === 2 ? canvas.height : 1;
    send({ type: "wheel", n: ++n, x: p.x, y: p.y, dx: e.deltaX * scale, dy: e.deltaY * scale, mods: mods(e) });
    e.preventDefault();
  }, { passive: false });
  function key(down, e) {
    if (e.key.length > 16) return;
    send({ type: "key", n: ++n, key: e.key, down, mods: mods(e) });
    if (e.key === "Tab" || e.key === " " || e.key.startsWith("Arrow")) e.preventDefault();
  }
  canvas.addEventListener("keydown", (e) => key(true, e));
  canvas.addEventListener("keyup", (e) => key(false, e));
})();

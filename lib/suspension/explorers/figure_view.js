// The browser side of suspension.explorers._view.FigureView (an anywidget).
//
// Three stacked layers of one fixed CSS size: the static background (a PNG at
// twice the CSS size, sent only when axes, ticks or labels change), a canvas
// with the moving lines, markers and texts drawn from their data (sent at every
// slider move as one binary Float32 buffer plus a small JSON list of shapes), and
// nothing else: legends sit outside the axes, so no moving curve covers them.
// Coordinates arrive in figure pixels (origin top left) of the background PNG.
// A frame also carries the new values of the explorer's other widgets (status
// line, value boxes: "mirror"), set here on their models as if each had come in
// its own message from the kernel: one message per slider move.

function floats(view) {
  if (!view || view.byteLength === 0) return new Float32Array(0);
  const bytes = new Uint8Array(view.buffer, view.byteOffset, view.byteLength).slice();
  return new Float32Array(bytes.buffer);
}

function dashes(ctx, dash) {
  ctx.setLineDash(dash && dash.length ? dash : []);
}

function marker(ctx, kind, x, y, r) {
  ctx.beginPath();
  switch (kind) {
    case "|": ctx.moveTo(x, y - r); ctx.lineTo(x, y + r); ctx.stroke(); return;
    case "_": ctx.moveTo(x - r, y); ctx.lineTo(x + r, y); ctx.stroke(); return;
    case "x": case "X": case "+":
      if (kind === "+") { ctx.moveTo(x - r, y); ctx.lineTo(x + r, y); ctx.moveTo(x, y - r); ctx.lineTo(x, y + r); }
      else { ctx.moveTo(x - r, y - r); ctx.lineTo(x + r, y + r); ctx.moveTo(x - r, y + r); ctx.lineTo(x + r, y - r); }
      ctx.stroke(); return;
    case "^": ctx.moveTo(x, y - r); ctx.lineTo(x + r * 0.87, y + r * 0.5); ctx.lineTo(x - r * 0.87, y + r * 0.5); break;
    case "v": ctx.moveTo(x, y + r); ctx.lineTo(x + r * 0.87, y - r * 0.5); ctx.lineTo(x - r * 0.87, y - r * 0.5); break;
    case "s": ctx.rect(x - r * 0.8, y - r * 0.8, 1.6 * r, 1.6 * r); break;
    case "D": ctx.moveTo(x, y - r); ctx.lineTo(x + r, y); ctx.lineTo(x, y + r); ctx.lineTo(x - r, y); break;
    default: ctx.arc(x, y, r, 0, 2 * Math.PI);
  }
  ctx.closePath();
  ctx.fill();
  ctx.stroke();
}

function roundRect(ctx, x, y, w, h, r) {
  ctx.beginPath();
  ctx.moveTo(x + r, y);
  ctx.arcTo(x + w, y, x + w, y + h, r);
  ctx.arcTo(x + w, y + h, x, y + h, r);
  ctx.arcTo(x, y + h, x, y, r);
  ctx.arcTo(x, y, x + w, y, r);
  ctx.closePath();
}

// A small subset of matplotlib's mathtext for moving texts ("$I_{yy}$ = 12 kg m²"):
// inside $...$ letters are italic, _x / _{xy} subscripts, ^x / ^{xy} superscripts,
// \name a Greek letter or sign, \, a thin space. Returns runs {t, italic, shift}.
const SYMBOLS = { theta: "θ", zeta: "ζ", lambda: "λ", omega: "ω", delta: "δ", sigma: "σ",
  tau: "τ", pm: "±", times: "×", cdot: "·", Delta: "Δ", ",": "\u2009" };

function runs(str) {
  const out = [];
  const push = (t, italic, shift) => {
    const last = out[out.length - 1];
    if (last && last.italic === italic && last.shift === shift) last.t += t;
    else out.push({ t, italic, shift });
  };
  str.split("$").forEach((part, i) => {
    if (i % 2 === 0) { if (part) push(part, false, 0); return; }
    let k = 0;
    const group = () => {  // one character, a \name or a {...} group
      if (part[k] === "{") { const end = part.indexOf("}", k); const g = part.slice(k + 1, end); k = end + 1; return g; }
      if (part[k] === "\\") { const m = /^\\([A-Za-z]+|.)/.exec(part.slice(k)); k += m[0].length; return m[0]; }
      return part[k++];
    };
    const emit = (g, shift) => {
      for (let j = 0; j < g.length;) {
        if (g[j] === "\\") {
          const m = /^\\([A-Za-z]+|.)/.exec(g.slice(j)); j += m[0].length;
          push(SYMBOLS[m[1]] || m[1], false, shift);
        } else { const c = g[j++]; push(c, /[A-Za-z]/.test(c), shift); }
      }
    };
    while (k < part.length) {
      const c = part[k];
      if (c === "_" || c === "^") { k++; emit(group(), c === "_" ? -1 : 1); }
      else emit(group(), 0);
    }
  });
  return out;
}

function font(s, run) {
  const size = run.shift ? 0.7 * s.size : s.size;
  return `${run.italic ? "italic " : ""}${s.weight || "normal"} ${size}px ${s.family}`;
}

function lineWidth(ctx, s, line) {
  return line.reduce((w, run) => { ctx.font = font(s, run); return w + ctx.measureText(run.t).width; }, 0);
}

function text(ctx, s) {
  const lines = s.text.split("\n").map(runs);
  const lh = 1.2 * s.size;
  const widths = lines.map((l) => lineWidth(ctx, s, l));
  const w = Math.max(...widths), h = lh * lines.length;
  let x0 = s.x - (s.ha === "center" ? w / 2 : s.ha === "right" ? w : 0);
  let y0 = s.y - (s.va === "center" || s.va === "center_baseline" ? h / 2 : s.va === "bottom" || s.va === "baseline" ? h : 0);
  if (s.box) {
    const pad = s.box.pad;
    ctx.save();
    roundRect(ctx, x0 - pad, y0 - pad, w + 2 * pad, h + 2 * pad, s.box.round ? pad : 0);
    ctx.fillStyle = s.box.fc;
    ctx.fill();
    if (s.box.lw > 0) { ctx.strokeStyle = s.box.ec; ctx.lineWidth = s.box.lw; ctx.stroke(); }
    ctx.restore();
  }
  ctx.fillStyle = s.color;
  ctx.textBaseline = "middle";
  lines.forEach((line, i) => {
    let x = x0 + (s.ha === "center" ? (w - widths[i]) / 2 : s.ha === "right" ? w - widths[i] : 0);
    const y = y0 + lh * (i + 0.5);
    for (const run of line) {
      ctx.font = font(s, run);
      ctx.fillText(run.t, x, y - run.shift * 0.3 * s.size);
      x += ctx.measureText(run.t).width;
    }
  });
}

const CHUNK = 16;

function draw(ctx, shapes, xy) {
  for (const s of shapes) {
    ctx.save();
    if (s.clip) {
      ctx.beginPath();
      ctx.rect(s.clip[0], s.clip[1], s.clip[2] - s.clip[0], s.clip[3] - s.clip[1]);
      ctx.clip();
    }
    ctx.globalAlpha = s.alpha === undefined ? 1 : s.alpha;
    if (s.kind === "text") {
      text(ctx, s);
    } else {
      const a = s.start, n = s.count;
      if (s.lw > 0 && s.color) {
        ctx.strokeStyle = s.color;
        ctx.lineWidth = s.lw;
        ctx.lineJoin = "round";
        ctx.lineCap = s.cap || "butt";
        dashes(ctx, s.dash);
        // An opaque solid line is stroked in pieces of CHUNK segments: without a
        // GPU, one long wide stroke costs about twice as much to rasterize. Round
        // caps where two pieces meet look exactly like the round join there (and
        // at the line's own ends, a cap of 1-2 px, they are not told apart). Only
        // opaque: a translucent line would be darker where two caps overlap.
        const opaque = ctx.globalAlpha === 1 && /^#[0-9a-f]{6}(ff)?$/i.test(s.color);
        const chunked = !(s.dash && s.dash.length) && opaque && n > CHUNK;
        if (chunked) ctx.lineCap = "round";
        ctx.beginPath();
        let pen = false, segments = 0;
        for (let i = a; i < a + n; i++) {
          const x = xy[2 * i], y = xy[2 * i + 1];
          if (!Number.isFinite(x) || !Number.isFinite(y)) { pen = false; continue; }
          if (pen) ctx.lineTo(x, y); else { ctx.moveTo(x, y); pen = true; }
          if (chunked && ++segments === CHUNK) {
            ctx.stroke(); ctx.beginPath(); ctx.moveTo(x, y); segments = 0;
          }
        }
        ctx.stroke();
      }
      if (s.marker) {
        ctx.setLineDash([]);
        ctx.fillStyle = s.mfc || "rgba(0,0,0,0)";
        ctx.strokeStyle = s.mec || s.mfc || "#000";
        ctx.lineWidth = s.mew;
        for (let i = a; i < a + n; i++) {
          const x = xy[2 * i], y = xy[2 * i + 1];
          if (Number.isFinite(x) && Number.isFinite(y)) marker(ctx, s.marker, x, y, s.ms / 2);
        }
      }
    }
    ctx.restore();
  }
}

// The explorer's start picture for renderers without a kernel is its own output,
// right after the widget's (Explorer._ipython_display_). Where the widget renders
// live, that picture would show twice: mark this output as live, and a style rule
// hides the image output that follows a live explorer (JupyterLab, Notebook 7).
const LIVE_STYLE = ".jp-OutputArea-child.suspension-live + .jp-OutputArea-child" +
  ":has(> .jp-OutputArea-output[data-mime-type='image/png']) { display: none; }";

function markLive(el, tries = 300) {
  const child = el.closest(".jp-OutputArea-child");
  if (!child) {  // not attached yet: try again at the next frames (about 5 s)
    if (tries > 0) requestAnimationFrame(() => markLive(el, tries - 1));
    return;
  }
  if (!document.getElementById("suspension-live-style")) {
    const style = document.createElement("style");
    style.id = "suspension-live-style";
    style.textContent = LIVE_STYLE;
    document.head.append(style);
  }
  child.classList.add("suspension-live");
}

function render({ model, el }) {
  markLive(el);
  const box = document.createElement("div");
  box.className = "suspension-figure";
  box.style.position = "relative";
  const img = document.createElement("img");
  img.className = "suspension-background";
  img.alt = "plot";
  const canvas = document.createElement("canvas");
  canvas.className = "suspension-overlay";
  for (const e of [img, canvas]) {
    e.style.position = "absolute";
    e.style.left = "0";
    e.style.top = "0";
  }
  box.append(img, canvas);
  el.append(box);
  // Decoded backgrounds by id (the kernel gives the same picture the same id):
  // going back to an earlier one (07's road classes) shows it at once, with no
  // new decode. At most CACHE pictures are kept.
  const cache = new Map();
  const CACHE = 6;
  let pending = null;

  function size() {
    const w = model.get("width"), h = model.get("height");
    const ratio = Math.max(1, window.devicePixelRatio || 1);
    box.style.width = `${w}px`;
    box.style.height = `${h}px`;
    img.style.width = canvas.style.width = `${w}px`;
    img.style.height = canvas.style.height = `${h}px`;
    if (canvas.width !== Math.round(w * ratio)) canvas.width = Math.round(w * ratio);
    if (canvas.height !== Math.round(h * ratio)) canvas.height = Math.round(h * ratio);
  }

  function paint() {
    const t0 = performance.now();
    size();
    const ctx = canvas.getContext("2d");
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    const k = canvas.width / model.get("figure_width");
    ctx.setTransform(k, 0, 0, k, 0, 0);
    draw(ctx, model.get("shapes"), floats(model.get("points")));
    const frame = model.get("frame");
    box.dataset.frame = String(frame);
    box.dataset.drawMs = (performance.now() - t0).toFixed(2);
    box.dataset.timing = JSON.stringify(model.get("timing"));
    el.dispatchEvent(new CustomEvent("suspension-frame", { bubbles: true, detail: { frame } }));
  }

  function show(id, src, decodeMs) {
    img.src = src;
    box.dataset.decodeMs = decodeMs.toFixed(2);
    box.dataset.background = String(id);
    paint();
  }

  function remember(id, loader) {
    cache.delete(id);
    cache.set(id, loader);  // the newest last
    while (cache.size > CACHE) {
      const [oldest, old] = cache.entries().next().value;
      cache.delete(oldest);
      if (img.src !== old.src) URL.revokeObjectURL(old.src);
    }
  }

  function background() {
    const png = model.get("background");
    if (!png || png.byteLength === 0) return;
    const id = model.get("background_id");
    const known = cache.get(id);
    if (known) { pending = null; remember(id, known); show(id, known.src, 0); return; }
    const blob = new Blob([new Uint8Array(png.buffer, png.byteOffset, png.byteLength)], { type: "image/png" });
    const next = URL.createObjectURL(blob);
    const t0 = performance.now();
    pending = next;
    const loader = new Image();
    loader.onload = () => {
      remember(id, loader);
      if (pending === next) show(id, next, performance.now() - t0);
    };
    loader.src = next;
  }

  // One message carries a frame (shapes, points, frame number and, when the
  // axes changed, the background): paint once per frame, after the background
  // has decoded if a new one came with it.
  model.on("change:frame", () => {
    box.dataset.received = String(performance.timeOrigin + performance.now());
    // A frame that needs a background still decoding is painted when it has loaded.
    if (String(model.get("background_id")) !== box.dataset.background) return;
    paint();
  });
  model.on("change:background", background);
  model.on("change:width change:height", paint);
  // A window moved to a screen of another pixel ratio (or zoomed): redraw the
  // canvas at the new ratio now, not at the next slider move.
  let ratioQuery = null;
  const onRatio = () => { watchRatio(); paint(); };
  function watchRatio() {
    if (ratioQuery) ratioQuery.removeEventListener("change", onRatio);
    ratioQuery = window.matchMedia(`(resolution: ${window.devicePixelRatio || 1}dppx)`);
    ratioQuery.addEventListener("change", onRatio);
  }
  watchRatio();
  background();
  paint();
  return () => {
    for (const loader of cache.values()) URL.revokeObjectURL(loader.src);
    ratioQuery.removeEventListener("change", onRatio);
  };
}

// Per model (not per view: it works while no view is rendered, and once).
function initialize({ model }) {
  const targets = new Map();  // model id -> its widget model, once resolved
  let applied = null;
  const apply = (target, state) => {
    const diff = {};
    for (const [k, v] of Object.entries(state)) if (target.get(k) !== v) diff[k] = v;
    // set_state: what a kernel update does (views update; nothing is sent back)
    if (Object.keys(diff).length) target.set_state(diff);
  };
  const mirror = () => {
    const all = model.get("mirror");
    if (!all || all === applied) return;
    applied = all;
    for (const [id, state] of Object.entries(all)) {
      const target = targets.get(id);
      if (target) { apply(target, state); continue; }
      model.widget_manager.get_model(id).then((t) => {
        targets.set(id, t);
        const latest = model.get("mirror")[id];
        if (latest) apply(t, latest);
      });
    }
  };
  model.on("change:mirror", mirror);
  mirror();
}

export default { initialize, render };

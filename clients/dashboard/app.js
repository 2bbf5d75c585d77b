// pdrd live dashboard: every user's track (REST history, then WebSocket pushes), their
// movement state and pose, steps and distance, and a calibration upload form. Where pdrd has
// sites (GET /v1/sites), the map is a site's: its floor plan under the tracks, one floor at a
// time (?site=ID&floor=N, or the floor most of its users are on).
// No build step and no dependencies: the daemon serves this file as it is.
// Events are described in protocol/WIRE_PROTOCOL.md, section 5.
"use strict";

const params = new URLSearchParams(location.search);
// Seconds without an event before a user is marked stale (?stale=N).
const STALE_S = Math.max(1, Number(params.get("stale")) || 10);
// Sensor-clock seconds of movement history shown in each user's strip.
const HISTORY_S = 120;
const STATES = ["Still", "Walking", "Running", "Upstairs", "Downstairs"];
const POSES = ["Holding", "Calling", "Swinging", "Pocket"];
const STATE_COLORS = { Still: "#9aa5b1", Walking: "#2f9e44", Running: "#e8590c", Upstairs: "#7048e8", Downstairs: "#1c7ed6" };
const POSE_COLORS = { Holding: "#15aabf", Calling: "#f59f00", Swinging: "#d6336c", Pocket: "#5c940d" };
const USER_COLORS = ["#1971c2", "#e03131", "#2f9e44", "#f08c00", "#9c36b5", "#0c8599", "#c2255c", "#5f3dc4", "#66a80f", "#862e9c"];

const $ = (id) => document.getElementById(id);
const users = new Map();  // name -> user record (see makeUser)
let token = params.get("token") || "";
let socket = null;
let generation = 0;       // bumped on each (re)connect: late answers of an older one are ignored
let reconnectDelayMs = 1000;

// ---------------------------------------------------------------- server access

function authHeaders(t) { return t ? { Authorization: "Bearer " + t } : {}; }

async function getJson(path) {
  const res = await fetch(path, { headers: authHeaders(token), cache: "no-store" });
  const body = await res.json().catch(() => ({}));
  if (!res.ok) throw new Error(`${res.status} ${body.error || ""}: ${body.detail || res.statusText}`);
  return body;
}

function setStatus(text, kind) {
  const pill = $("status");
  pill.textContent = text;
  pill.className = "pill " + kind;
  document.body.dataset.status = kind;
}

// ---------------------------------------------------------------- users

// The first ten users take the palette's colours, in the order they appear; later ones hues a
// golden angle apart, so that no two users of a page share a colour.
let colorsGiven = 0;
function nextColor() {
  const i = colorsGiven++;
  if (i < USER_COLORS.length) return USER_COLORS[i];
  return `hsl(${Math.round((i * 137.508) % 360)}, 70%, 38%)`;
}

function makeUser(name) {
  return {
    name, color: nextColor(),
    points: [],          // [east_m, north_m]
    steps: 0, distance_m: 0,
    state: null, pose: null, heading_deg: null, sigma_m: null,
    floor: null,         // the floor number of the newest position (a daemon before floors: none)
    site: null,          // the site of the newest position or of the session, where it walks in one
    sessionMode: null,   // {state, pose} from /v1/sessions: newer than the stored track's last step
    lastT: -Infinity,    // sensor time of the newest event applied
    lastSeenMs: 0,       // wall clock of the newest event (browser's clock)
    history: [],         // {t, state, pose}: mode over the last HISTORY_S seconds of sensor time
    notice: null,
    loading: true, queued: [],  // pushes received while the stored track loads
    row: null,
  };
}

function userFor(name, gen) {
  let u = users.get(name);
  if (!u) {
    u = makeUser(name);
    users.set(name, u);
    loadTrack(u, gen);
  }
  return u;
}

function addHistory(u, t, state, pose) {
  const last = u.history[u.history.length - 1];
  if (!last || last.state !== state || last.pose !== pose || t < last.t) u.history.push({ t, state, pose });
  while (u.history.length > 1 && u.history[1].t < t - HISTORY_S) u.history.shift();
}

function applyPosition(u, e) {
  u.points.push([e.east_m, e.north_m]);
  u.steps += e.steps;
  u.distance_m += e.length_m;
  u.state = e.state;
  u.pose = e.pose;
  u.heading_deg = e.heading_deg;
  u.sigma_m = e.position_sigma_m;
  if (Number.isInteger(e.floor)) u.floor = e.floor;
  if (typeof e.site === "string") u.site = e.site;
  u.lastT = e.t_s;
  addHistory(u, e.t_s, e.state, e.pose);
}

function applyEvent(u, e) {
  if (e.type === "position") {
    if (Number.isFinite(e.east_m) && Number.isFinite(e.north_m)) applyPosition(u, e);
  } else if (e.type === "mode" && e.to) {
    u.state = e.to.state;
    u.pose = e.to.pose;
    u.lastT = e.t_s;
    addHistory(u, e.t_s, e.to.state, e.to.pose);
  } else if (e.type === "notice") {
    u.notice = e.text || e.code;  // in words; the code stays in the row's data-notice
    u.noticeCode = e.code;
  }
}

// The stored track, page by page, then the pushes that arrived meanwhile (those not
// already in the stored track: newer sensor time).
async function loadTrack(u, gen) {
  try {
    let since = 0;
    for (;;) {
      const page = await getJson(`/v1/users/${encodeURIComponent(u.name)}/track?since=${since}`);
      if (gen !== generation) return;
      for (const p of page.points) applyPosition(u, p);
      since = page.next_since;
      if (page.complete) break;
    }
  } catch (err) {
    u.notice = "history unavailable: " + err.message;
  }
  if (u.sessionMode) {
    u.state = u.sessionMode.state;
    u.pose = u.sessionMode.pose;
    if (Number.isFinite(u.lastT)) addHistory(u, u.lastT, u.state, u.pose);
  }
  const storedUntil = u.lastT;
  for (const e of u.queued) if (e.t_s > storedUntil) applyEvent(u, e);
  u.queued = [];
  u.loading = false;
  if (gen === generation) changed();
}

// A push message is an array of events (the subscription asks for array=1).
function onPush(gen, text) {
  let events;
  try { events = JSON.parse(text); } catch { return; }
  if (!Array.isArray(events)) return;
  for (const e of events) {
    if (!e || typeof e.user !== "string" || typeof e.t_s !== "number") continue;
    const u = userFor(e.user, gen);
    u.lastSeenMs = Date.now();
    if (u.loading) u.queued.push(e);
    else applyEvent(u, e);
  }
  changed();
}

// ---------------------------------------------------------------- connection

// What the page shows stays while the daemon is away ("unreachable since ..."); it is replaced
// once the daemon answers again, its history included.
let unreachableSince = null;

function setUnreachable(why) {
  unreachableSince = unreachableSince || new Date();
  setStatus(`daemon unreachable since ${unreachableSince.toLocaleTimeString("en-GB")} (${why}), retrying`, "error");
}

async function connect() {
  const gen = ++generation;
  if (socket) socket.close();
  socket = null;
  if (!unreachableSince) setStatus("loading", "loading");
  let sessions;
  try {
    sessions = (await getJson("/v1/sessions")).sessions;
  } catch (err) {
    if (gen !== generation) return;
    const forbidden = err.message.startsWith("403");  // a token without the right, e.g. a phone's
    const unauthorized = forbidden || err.message.startsWith("401");
    if (unauthorized) {
      setStatus(forbidden ? "this token may not read" : "token required", "error");
      $("token").focus();
    } else {
      setUnreachable(err.message);
      retry(gen);
    }
    return;
  }
  if (gen !== generation) return;
  unreachableSince = null;
  users.clear();
  colorsGiven = 0;
  $("users").tBodies[0].replaceChildren();
  changed();
  const only = params.get("users");  // ?users=alice,bob: those only
  const wanted = only ? new Set(only.split(",")) : null;
  for (const s of sessions) {
    if (wanted && !wanted.has(s.user)) continue;
    const u = userFor(s.user, gen);
    u.lastSeenMs = s.last_seen_unix_s * 1000;
    u.sessionMode = s.mode;
    if (typeof s.site === "string") u.site = s.site;
  }
  loadSites(gen);
  subscribe(gen, only);
}

function subscribe(gen, only) {
  const q = new URLSearchParams({ array: "1" });
  if (only) q.set("users", only);
  if (token) q.set("token", token);
  const scheme = location.protocol === "https:" ? "wss:" : "ws:";
  const ws = new WebSocket(`${scheme}//${location.host}/v1/subscribe?${q}`);
  socket = ws;
  ws.onopen = () => { if (gen === generation) { setStatus("live", "live"); reconnectDelayMs = 1000; } };
  ws.onmessage = (m) => { if (gen === generation) onPush(gen, m.data); };
  ws.onclose = () => {
    if (gen !== generation) return;
    setUnreachable("connection closed");
    retry(gen);
  };
}

// Reconnects from scratch (history again): pushes missed while away are in the stored track.
function retry(gen) {
  setTimeout(() => { if (gen === generation) connect(); }, reconnectDelayMs);
  reconnectDelayMs = Math.min(reconnectDelayMs * 2, 30000);
}

// ---------------------------------------------------------------- sites

// The site shown ({id, name, floors: [{number, name, plan}]}, GET /v1/sites's summary), the floor
// shown, and each floor's drawing once fetched (GET /v1/sites/{id}/floors/{n}: rings in metres).
let sites = [];
let site = null;
let shownFloor = null;    // null: every floor (no site)
let floorChosen = params.has("floor");
const plans = new Map();  // "site/floor" -> {outline, rooms}

async function loadSites(gen) {
  try {
    sites = (await getJson("/v1/sites")).sites;
  } catch {
    sites = [];  // a daemon before sites, or none readable: the map is metres as before
  }
  if (gen !== generation) return;
  const wanted = params.get("site");
  const inUse = (s) => [...users.values()].filter((u) => u.site === s.id).length;
  site = sites.find((s) => s.id === wanted) || [...sites].sort((a, b) => inUse(b) - inUse(a))[0] || null;
  shownFloor = null;
  if (site) shownFloor = floorChosen ? Number(params.get("floor")) : busiestFloor();
  syncFloors();
  await loadPlan(gen);
  changed();
}

// The floor most of the site's users are on; the site's default floor when none is.
function busiestFloor() {
  const count = new Map();
  for (const u of users.values()) if (u.site === site.id && u.floor !== null) count.set(u.floor, (count.get(u.floor) || 0) + 1);
  let best = site.default_floor, most = 0;
  for (const [floor, n] of count) if (n > most || (n === most && floor === site.default_floor)) { best = floor; most = n; }
  return best;
}

async function loadPlan(gen) {
  if (!site || shownFloor === null) return;
  const key = `${site.id}/${shownFloor}`;
  if (plans.has(key) || !site.floors.some((f) => f.number === shownFloor && f.plan)) return;
  try {
    const drawn = await getJson(`/v1/sites/${encodeURIComponent(site.id)}/floors/${shownFloor}`);
    plans.set(key, { outline: drawn.outline, rooms: drawn.rooms });
  } catch {
    plans.set(key, { outline: [], rooms: [] });
  }
  if (gen === generation) changed();
}

// The floor selector: each floor of the site with how many of its users are on it now. Until
// someone picks a floor, the map follows the busiest one, as the users' tracks come in.
function syncFloors() {
  const select = $("floor");
  $("floor-tool").hidden = !site;
  if (!site) return;
  if (!floorChosen && busiestFloor() !== shownFloor) {
    shownFloor = busiestFloor();
    loadPlan(generation);
  }
  const onFloor = (n) => [...users.values()].filter((u) => u.site === site.id && u.floor === n).length;
  const labels = site.floors.map((f) => `${f.name || "floor " + f.number} (${onFloor(f.number)})`);
  const have = [...select.options].map((o) => o.textContent);
  if (have.join("|") !== labels.join("|")) {
    select.replaceChildren(...site.floors.map((f, i) => {
      const o = el("option", "", labels[i]);
      o.value = f.number;
      o.dataset.users = onFloor(f.number);
      return o;
    }));
  }
  select.value = String(shownFloor);
}

$("floor").addEventListener("change", (ev) => {
  shownFloor = Number(ev.target.value);
  floorChosen = true;
  view.auto = true;
  loadPlan(generation);
  changed();
});

// On the map shown: every user when no site is, else the site's users on the floor shown.
function onShownFloor(u) { return !site || (u.site === site.id && u.floor === shownFloor); }

// ---------------------------------------------------------------- the map

const canvas = $("map");
const ctx = canvas.getContext("2d");
const view = { east: 0, north: 0, scale: 20 /* px per metre */, auto: true };
let follow = "";
let drawPending = false;

function changed() {
  if (drawPending) return;
  drawPending = true;
  requestAnimationFrame(() => { drawPending = false; render(); });
}

function fitAll() {
  let minE = Infinity, maxE = -Infinity, minN = Infinity, maxN = -Infinity;
  const take = ([e, n]) => {
    minE = Math.min(minE, e); maxE = Math.max(maxE, e);
    minN = Math.min(minN, n); maxN = Math.max(maxN, n);
  };
  const plan = shownPlan();
  if (plan) for (const ring of plan.outline) ring.forEach(take);
  for (const u of users.values()) if (onShownFloor(u)) u.points.forEach(take);
  if (minE > maxE) { view.east = 0; view.north = 0; view.scale = 20; return; }
  const w = canvas.clientWidth, h = canvas.clientHeight;
  view.east = (minE + maxE) / 2;
  view.north = (minN + maxN) / 2;
  view.scale = Math.min(200, 0.85 * Math.min(w / Math.max(maxE - minE, 1), h / Math.max(maxN - minN, 1)));
}

const toScreen = (e, n) => [canvas.clientWidth / 2 + (e - view.east) * view.scale,
                            canvas.clientHeight / 2 - (n - view.north) * view.scale];

// 1, 2 or 5 times a power of ten, at least `min`.
function niceStep(min) {
  const p = Math.pow(10, Math.floor(Math.log10(min)));
  for (const m of [1, 2, 5, 10]) if (m * p >= min) return m * p;
  return 10 * p;
}

function drawGrid(w, h) {
  const step = niceStep(70 / view.scale);
  const e0 = view.east - w / 2 / view.scale, e1 = view.east + w / 2 / view.scale;
  const n0 = view.north - h / 2 / view.scale, n1 = view.north + h / 2 / view.scale;
  ctx.lineWidth = 1;
  ctx.font = "11px system-ui, sans-serif";
  ctx.fillStyle = "#8a94a0";
  for (let e = Math.ceil(e0 / step) * step; e <= e1; e += step) {
    const [x] = toScreen(e, 0);
    ctx.strokeStyle = Math.abs(e) < step / 2 ? "#c3cad3" : "#e9edf1";
    ctx.beginPath(); ctx.moveTo(Math.round(x) + 0.5, 0); ctx.lineTo(Math.round(x) + 0.5, h); ctx.stroke();
    ctx.fillText(`${+e.toFixed(3)} m`, x + 3, h - 6);
  }
  for (let n = Math.ceil(n0 / step) * step; n <= n1; n += step) {
    const [, y] = toScreen(0, n);
    ctx.strokeStyle = Math.abs(n) < step / 2 ? "#c3cad3" : "#e9edf1";
    ctx.beginPath(); ctx.moveTo(0, Math.round(y) + 0.5); ctx.lineTo(w, Math.round(y) + 0.5); ctx.stroke();
    ctx.fillText(`${+n.toFixed(3)} m`, 4, y - 3);
  }
}

// Drawn last, over the plan and the tracks: the scale bar and the north arrow.
function drawScaleAndNorth(w, h) {
  ctx.font = "11px system-ui, sans-serif";
  // Scale bar: a round length of about a hundred pixels.
  const bar = niceStep(100 / view.scale), px = bar * view.scale;
  ctx.strokeStyle = "#343a40";
  ctx.lineWidth = 2;
  ctx.beginPath(); ctx.moveTo(14, h - 40); ctx.lineTo(14, h - 34); ctx.lineTo(14 + px, h - 34); ctx.lineTo(14 + px, h - 40);
  ctx.stroke();
  ctx.fillStyle = "#343a40";
  ctx.fillText(bar >= 1000 ? `${bar / 1000} km` : `${+bar.toFixed(3)} m`, 18, h - 44);
  canvas.dataset.scaleBar = `${+bar.toFixed(3)} m`;
  // North arrow.
  ctx.fillStyle = "#495057";
  ctx.beginPath(); ctx.moveTo(w - 24, 14); ctx.lineTo(w - 30, 32); ctx.lineTo(w - 18, 32); ctx.fill();
  ctx.font = "bold 12px system-ui, sans-serif";
  ctx.fillText("N", w - 28, 46);
}

function shownPlan() { return site && shownFloor !== null ? plans.get(`${site.id}/${shownFloor}`) : null; }

// The floor's outline (its holes left open) and its rooms, under the tracks; the rings drawn
// are counted on the canvas for the browser test.
function drawPlan() {
  const plan = shownPlan();
  let rings = 0;
  const path = (ringList) => {
    ctx.beginPath();
    for (const ring of ringList) {
      ring.forEach(([e, n], i) => (i ? ctx.lineTo : ctx.moveTo).call(ctx, ...toScreen(e, n)));
      ctx.closePath();
      ++rings;
    }
  };
  if (plan) {
    ctx.lineWidth = 1;
    path(plan.outline);
    ctx.fillStyle = "#fbfcfd";
    ctx.fill("evenodd");
    ctx.strokeStyle = "#868e96";
    ctx.stroke();
    for (const room of plan.rooms) {
      path(room);
      ctx.fillStyle = "#e9ecef";
      ctx.fill("evenodd");
      ctx.strokeStyle = "#adb5bd";
      ctx.stroke();
    }
  }
  canvas.dataset.site = site ? site.id : "";
  canvas.dataset.floor = shownFloor === null ? "" : shownFloor;
  canvas.dataset.planRings = rings;
}

// Someone elsewhere (another floor, another site) is drawn faintly where they last were; a
// stale user half as strong.
function alphaOf(u) { return !onShownFloor(u) ? 0.15 : isStale(u) ? 0.45 : 1; }

function drawUser(u) {
  if (u.points.length === 0) return 0;
  ctx.strokeStyle = u.color;
  ctx.lineWidth = 2;
  ctx.lineJoin = "round";
  ctx.globalAlpha = alphaOf(u);
  ctx.beginPath();
  const [sx, sy] = toScreen(u.points[0][0], u.points[0][1]);
  ctx.moveTo(sx, sy);
  for (const [e, n] of u.points) ctx.lineTo(...toScreen(e, n));
  ctx.stroke();
  // Start: a ring; now: a dot with the heading and the 1-sigma circle.
  ctx.lineWidth = 1.5;
  ctx.beginPath(); ctx.arc(sx, sy, 4, 0, 2 * Math.PI); ctx.stroke();
  const [e, n] = u.points[u.points.length - 1];
  const [x, y] = toScreen(e, n);
  if (u.sigma_m > 0) {
    ctx.globalAlpha *= 0.15;
    ctx.fillStyle = u.color;
    ctx.beginPath(); ctx.arc(x, y, Math.max(u.sigma_m * view.scale, 6), 0, 2 * Math.PI); ctx.fill();
    ctx.globalAlpha /= 0.15;
  }
  ctx.fillStyle = u.color;
  ctx.beginPath(); ctx.arc(x, y, 5, 0, 2 * Math.PI); ctx.fill();
  if (u.heading_deg !== null) {
    const a = u.heading_deg * Math.PI / 180;
    ctx.beginPath(); ctx.moveTo(x, y); ctx.lineTo(x + 16 * Math.sin(a), y - 16 * Math.cos(a)); ctx.stroke();
  }
  ctx.globalAlpha = 1;
  return u.points.length;
}

// Every user's name beside its dot, each where it overprints no name placed before it (right
// above, right below, left above, left below); overprints left are counted on the canvas.
function drawLabels() {
  ctx.font = "600 12px system-ui, sans-serif";
  const placed = [];
  const overlaps = (a) => placed.some((b) => a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h);
  let overprints = 0;
  for (const u of users.values()) {
    if (u.points.length === 0) continue;
    const [x, y] = toScreen(...u.points[u.points.length - 1]);
    const w = ctx.measureText(u.name).width, h = 14;
    const spots = [[x + 8, y - 8 - h], [x + 8, y + 6], [x - 8 - w, y - 8 - h], [x - 8 - w, y + 6]];
    let box = null;
    for (const [bx, by] of spots) {
      const candidate = { x: bx, y: by, w, h };
      if (!overlaps(candidate)) { box = candidate; break; }
    }
    if (!box) { box = { x: spots[0][0], y: spots[0][1], w, h }; ++overprints; }
    placed.push(box);
    ctx.globalAlpha = alphaOf(u);
    ctx.fillStyle = u.color;
    ctx.fillText(u.name, box.x, box.y + h - 3);
  }
  ctx.globalAlpha = 1;
  canvas.dataset.labelOverprints = overprints;
}

function drawMap() {
  const dpr = window.devicePixelRatio || 1;
  const w = canvas.clientWidth, h = canvas.clientHeight;
  canvas.dataset.size = `${w}x${h}`;  // CSS pixels, for the browser test
  if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
    canvas.width = Math.round(w * dpr);
    canvas.height = Math.round(h * dpr);
  }
  const f = follow && users.get(follow);
  if (f && f.points.length) [view.east, view.north] = f.points[f.points.length - 1];
  else if (view.auto) fitAll();
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.clearRect(0, 0, w, h);
  drawGrid(w, h);
  drawPlan();
  let drawn = 0;
  for (const u of users.values()) drawn += drawUser(u);
  drawLabels();
  drawScaleAndNorth(w, h);
  const counter = $("points-drawn");
  counter.textContent = drawn;
  counter.dataset.count = drawn;
}

canvas.addEventListener("pointerdown", (ev) => {
  canvas.setPointerCapture(ev.pointerId);
  let lastX = ev.clientX, lastY = ev.clientY;
  const move = (m) => {
    view.east -= (m.clientX - lastX) / view.scale;
    view.north += (m.clientY - lastY) / view.scale;
    lastX = m.clientX; lastY = m.clientY;
    view.auto = false;
    setFollow("");
    changed();
  };
  const up = () => { canvas.removeEventListener("pointermove", move); canvas.removeEventListener("pointerup", up); };
  canvas.addEventListener("pointermove", move);
  canvas.addEventListener("pointerup", up);
});

// Zoom about the point under the cursor: it stays where it is on screen.
canvas.addEventListener("wheel", (ev) => {
  ev.preventDefault();
  const r = canvas.getBoundingClientRect();
  const px = ev.clientX - r.left - canvas.clientWidth / 2, py = ev.clientY - r.top - canvas.clientHeight / 2;
  const e = view.east + px / view.scale, n = view.north - py / view.scale;
  view.scale = Math.min(2000, Math.max(0.01, view.scale * Math.exp(-ev.deltaY * 0.0015)));
  if (!follow) { view.east = e - px / view.scale; view.north = n + py / view.scale; }
  view.auto = false;
  changed();
}, { passive: false });

function setFollow(name) {
  follow = name;
  $("follow").value = name;
}

$("follow").addEventListener("change", (ev) => { follow = ev.target.value; view.auto = !follow; changed(); });
$("fit").addEventListener("click", () => { setFollow(""); view.auto = true; changed(); });
window.addEventListener("resize", changed);

// ---------------------------------------------------------------- the users table

function isStale(u) { return Date.now() - u.lastSeenMs > STALE_S * 1000; }

function formatAge(ms) {
  const s = Math.max(0, Math.round(ms / 1000));
  if (s < 60) return `${s} s ago`;
  if (s < 3600) return `${Math.floor(s / 60)} min ago`;
  return `${Math.floor(s / 3600)} h ago`;
}

function el(tag, className, text) {
  const e = document.createElement(tag);
  if (className) e.className = className;
  if (text !== undefined) e.textContent = text;
  return e;
}

function makeRow(u) {
  const tr = el("tr");
  tr.dataset.user = u.name;
  const who = el("td", "who");
  const swatch = el("span", "swatch");
  swatch.style.background = u.color;
  who.append(swatch, el("span", "name", u.name), el("div", "notice"));
  const mode = el("td", "mode");
  mode.append(el("span", "badge state"), el("span", "badge pose"), el("canvas", "strip"));
  tr.append(who, mode, el("td", "num floor"), el("td", "num steps"), el("td", "num distance"), el("td", "seen"));
  tr.addEventListener("click", () => { setFollow(u.name); changed(); });
  tr.title = "click to follow";
  return tr;
}

function drawStrip(strip, u) {
  const last = u.history[u.history.length - 1];
  const key = `${u.history.length} ${last && last.t} ${u.lastT}`;
  if (strip.dataset.key === key) return;  // unchanged since the last draw
  strip.dataset.key = key;
  const w = 120, h = 12, dpr = window.devicePixelRatio || 1;
  strip.width = w * dpr; strip.height = h * dpr;
  const c = strip.getContext("2d");
  c.setTransform(dpr, 0, 0, dpr, 0, 0);
  c.fillStyle = "#f1f3f5";
  c.fillRect(0, 0, w, h);
  if (u.history.length === 0) return;
  const t1 = u.lastT, t0 = t1 - HISTORY_S;
  const x = (t) => Math.max(0, (t - t0) / HISTORY_S * w);
  u.history.forEach((seg, i) => {
    const end = i + 1 < u.history.length ? u.history[i + 1].t : t1;
    const x0 = x(seg.t), x1 = Math.max(x(end), x0 + 1);
    c.fillStyle = STATE_COLORS[seg.state] || "#ced4da";
    c.fillRect(x0, 0, x1 - x0, h / 2);
    c.fillStyle = POSE_COLORS[seg.pose] || "#ced4da";
    c.fillRect(x0, h / 2, x1 - x0, h / 2);
  });
}

function setBadge(span, value, colors) {
  span.textContent = value || "–";
  span.style.background = colors[value] || "#ced4da";
}

function renderTable() {
  const body = $("users").tBodies[0];
  const names = [...users.keys()].sort();
  for (const name of names) {
    const u = users.get(name);
    if (!u.row) { u.row = makeRow(u); }
    body.append(u.row);  // keeps rows in name order
    const r = u.row, stale = isStale(u);
    r.dataset.state = u.state || "";
    r.dataset.pose = u.pose || "";
    r.dataset.steps = u.steps;
    r.dataset.floor = u.floor === null ? "" : u.floor;
    r.dataset.points = u.points.length;
    r.dataset.stale = stale;
    r.classList.toggle("stale", stale);
    r.classList.toggle("followed", follow === name);
    setBadge(r.querySelector(".state"), u.state, STATE_COLORS);
    setBadge(r.querySelector(".pose"), u.pose, POSE_COLORS);
    drawStrip(r.querySelector(".strip"), u);
    r.querySelector(".floor").textContent = u.floor === null ? "–" : String(u.floor);
    r.querySelector(".steps").textContent = u.steps.toLocaleString("en");
    r.querySelector(".distance").textContent = u.distance_m >= 1000 ? `${(u.distance_m / 1000).toFixed(2)} km`
                                                                     : `${u.distance_m.toFixed(1)} m`;
    const seen = r.querySelector(".seen");
    seen.textContent = u.lastSeenMs ? formatAge(Date.now() - u.lastSeenMs) : "–";
    if (stale) seen.append(el("div", "stale-mark", "stale"));
    r.querySelector(".notice").textContent = u.notice || "";
    r.dataset.notice = u.noticeCode || "";
  }
  $("user-count").textContent = names.length;
  $("no-users").hidden = names.length > 0;
  syncOptions($("follow"), names, true);
  syncOptions($("user-list"), names, false);
}

function syncOptions(list, names, keepFirst) {
  const have = [...list.options].slice(keepFirst ? 1 : 0).map((o) => o.value);
  if (have.join(",") === names.join(",")) return;
  const first = keepFirst ? [list.options[0]] : [];
  list.replaceChildren(...first, ...names.map((n) => { const o = el("option", "", n); o.value = n; return o; }));
  if (keepFirst) list.value = follow;
}

function renderLegend() {
  const legend = $("legend");
  const row = (title, keys, colors) => {
    const p = el("div", "legend-row");
    p.append(el("span", "muted", title));
    for (const k of keys) {
      const b = el("span", "badge", k);
      b.style.background = colors[k];
      p.append(b);
    }
    return p;
  };
  legend.replaceChildren(row("state (strip, top)", STATES, STATE_COLORS), row("pose (strip, bottom)", POSES, POSE_COLORS));
}

function render() {
  drawMap();
  renderTable();
  syncFloors();
}

// ---------------------------------------------------------------- calibration upload

function calibrationUrl() {
  const user = $("cal-user").value.trim();
  if (!/^[A-Za-z0-9._-]{1,64}$/.test(user)) throw new Error("user: 1 to 64 characters from A-Z a-z 0-9 . _ -");
  return `/v1/users/${user}/calibration`;
}

function showResult(text, ok) {
  const out = $("cal-result");
  out.textContent = text;
  out.className = ok ? "ok" : "fail";
}

$("calibration-form").addEventListener("submit", async (ev) => {
  ev.preventDefault();
  try {
    const res = await fetch(calibrationUrl(), {
      method: "PUT", body: $("cal-json").value,
      headers: { "Content-Type": "application/json", ...authHeaders($("cal-token").value) },
    });
    const body = await res.json().catch(() => ({}));
    if (res.ok) showResult(`stored revision ${body.revision} for ${body.user}, applied to the live session`, true);
    else showResult(`${res.status} ${body.error || res.statusText}: ${body.detail || ""}`, false);
  } catch (err) {
    showResult(err.message, false);
  }
});

// A calibration turn: pdrd keeps the phone's raw field between start and finish, then fits it.
async function calibrationTurn(step) {
  try {
    const res = await fetch(`${calibrationUrl()}/magnetometer:${step}`, {
      method: "POST", headers: authHeaders($("cal-token").value),
    });
    const body = await res.json().catch(() => ({}));
    if (!res.ok) {
      const seen = body.readings === undefined ? "" : ` (${body.readings} readings, ${Math.round(100 * body.coverage)} % of directions)`;
      return showResult(`${res.status} ${body.error || res.statusText}: ${body.detail || ""}${seen}`, false);
    }
    if (step === "start") return showResult(body.detail, true);
    $("cal-json").value = JSON.stringify(body.calibration, null, 2);
    const fit = body.calibration.magnetometer, cv = body.calibration.fitted_from.magnitude_cv;
    showResult(`revision ${body.revision}: ${fit.model} fit of ${fit.samples} readings, ` +
               `${Math.round(100 * fit.coverage)} % of directions, field CV ${(100 * cv.raw).toFixed(1)} -> ` +
               `${(100 * cv.calibrated).toFixed(1)} %; applied to the live session`, true);
  } catch (err) {
    showResult(err.message, false);
  }
}
$("cal-turn-start").addEventListener("click", () => calibrationTurn("start"));
$("cal-turn-finish").addEventListener("click", () => calibrationTurn("finish"));

$("cal-load").addEventListener("click", async () => {
  try {
    const body = await getJson(calibrationUrl());
    $("cal-json").value = JSON.stringify(body.calibration, null, 2);
    showResult(`revision ${body.revision} loaded`, true);
  } catch (err) {
    showResult(err.message, false);
  }
});

// ---------------------------------------------------------------- start

$("token").value = token;
$("token-form").addEventListener("submit", (ev) => {
  ev.preventDefault();
  token = $("token").value.trim();
  reconnectDelayMs = 1000;
  connect();
});
renderLegend();
setInterval(render, 1000);  // ages and stale markers move with the clock; also where no frames come (hidden tab)
connect();

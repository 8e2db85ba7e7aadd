// The page: sign in with a token, choose a world and whose words to speak in, start a session
// with a goal, talk (any operation, or the buttons for the common ones), and see the map with
// the current plan and the rejected symbols.

import { ApiError, call, keepToken, q, token } from "./api.js";
import { MapView } from "./map.js";

const $ = (id) => document.getElementById(id);
const map = new MapView($("map"), $("legend"));
const page = { worlds: [], session: null, busy: false };

// -- what the person sees -------------------------------------------------------------------

function status(text, error = false) {
  const line = $("status");
  line.textContent = text;
  line.className = error ? "error" : "";
}

function fail(error) {
  const text = error instanceof ApiError ? error.message : `error: ${error.message || error}`;
  status(text, true);
  if (page.session) addLine(text, "error");
  if (error instanceof ApiError && error.status === 401) signedOut();
}

function addLine(text, cls) {
  const p = document.createElement("p");
  p.className = cls;
  p.textContent = text;
  $("transcript").appendChild(p);
  p.scrollIntoView({ block: "end" });
}

function addTurn(words, reply) {
  const turn = document.createElement("div");
  turn.className = "turn";
  const you = document.createElement("p");
  you.className = "you";
  you.textContent = words;
  const answer = document.createElement("pre");
  answer.className = reply.ok ? "answer" : "answer refused";
  answer.textContent = reply.message;
  turn.append(you, answer);
  $("transcript").appendChild(turn);
  turn.scrollIntoView({ block: "start" });
}

function setBusy(busy) {
  page.busy = busy;
  const talking = Boolean(page.session) && !busy;
  for (const b of document.querySelectorAll("#quick button")) b.disabled = !talking;
  $("op").disabled = !talking;
  $("send").disabled = !talking;
  $("start").disabled = busy || !$("world").value;
  if (busy) status("planning…");
}

function fill(select, options, keep = true) {
  const before = select.value;
  select.replaceChildren();
  for (const [value, text] of options) select.append(new Option(text, value));
  if (keep && options.some(([v]) => v === before)) select.value = before;
  select.disabled = options.length === 0;
}

// -- signing in -----------------------------------------------------------------------------

async function signIn(value) {
  keepToken(value);
  try {
    const me = await call("/people/me");
    $("who-name").textContent = me.name;
    $("who").hidden = false;
    $("signin").hidden = true;
    status(`Welcome, ${me.name}.`);
    await loadWorlds();
    await loadSessions();
  } catch (error) {
    fail(error);
  }
}

function signedOut() {
  keepToken(null);
  page.session = null;
  $("who").hidden = true;
  $("signin").hidden = false;
  for (const id of ["world", "person", "sessions"]) fill($(id), []);
  $("goal").disabled = true;
  $("transcript").replaceChildren();
  map.data = null;
  map.render();
  setBusy(false);
}

// -- worlds, people, sessions -----------------------------------------------------------------

async function loadWorlds() {
  page.worlds = await call("/worlds");
  fill($("world"), page.worlds.map((w) => [w.name, `${w.name} (${w.vertices} vertices)`]));
  $("goal").disabled = page.worlds.length === 0;
  if (page.worlds.length === 0) status("No world yet: an admin uploads one (POST /worlds).");
  else await chooseWorld();
}

async function chooseWorld() {
  const world = page.worlds.find((w) => w.name === $("world").value);
  if (!world) return;
  const people = Object.entries(world.hierarchies)
    .filter(([, kind]) => kind === "communication")
    .map(([name]) => [`p:${name}`, `${name} (of the world file)`]);
  const own = (await call("/hierarchies")).filter((h) => h.world === world.name);
  fill($("person"), [...people, ...own.map((h) => [`h:${h.id}`, `${h.name} (yours)`])]);
  await choosePerson();
}

function speaker() {
  const value = $("person").value || "";
  return value.startsWith("h:") ? { hierarchy: Number(value.slice(2)) } : value ? { person: value.slice(2) } : {};
}

async function choosePerson() {
  const world = $("world").value;
  const who = speaker();
  const query = who.hierarchy ? `?hierarchy=${who.hierarchy}` : who.person ? `?person=${q(who.person)}` : "";
  try {
    showMap(await call(`/worlds/${q(world)}/map${query}`));
    leaveSession();
  } catch (error) {
    fail(error);
  }
}

async function loadSessions() {
  const sessions = await call("/sessions");
  const options = sessions.map((s) => [String(s.id),
    `#${s.id} ${s.world}, ${s.person}: ${s.steps} steps${s.finished ? ", final" : ""}`]);
  fill($("sessions"), [["", "(a session of yours)"], ...options.reverse()], false);
  if (page.session) $("sessions").value = String(page.session.id);
}

function leaveSession() {
  page.session = null;
  map.plan = null;
  map.view = null;
  $("transcript").replaceChildren();
  $("sessions").value = "";
  map.render();
  setBusy(false);
}

// -- the map ----------------------------------------------------------------------------------

function showMap(data) {
  map.setMap(data);
  const words = data.hierarchies.find((h) => h.kind === "communication");
  const planning = data.hierarchies.find((h) => h.kind === "planning");
  const level = (h) => (l) => [`${h.name}:${l.level}`, `${l.name} (level ${l.level})`];
  fill($("comm-level"), [...(words ? words.levels.map(level(words)) : []), ["none", "none"]]);
  fill($("plan-level"), [["auto", "the plan's level"],
    ...(planning ? planning.levels.map(level(planning)) : []), ["none", "none"]]);
  page.planning = planning ? planning.name : null;
  drawLevels();
}

function drawLevels() {
  const pick = (value) => {
    if (!value || value === "none") return null;
    const at = value.lastIndexOf(":");
    return { hierarchy: value.slice(0, at), level: Number(value.slice(at + 1)) };
  };
  map.comm = pick($("comm-level").value);
  const plan = $("plan-level").value;
  if (plan === "auto") {
    const level = map.plan ? map.plan.level : 0;
    map.planning = level > 0 && page.planning ? { hierarchy: map.plan.hierarchy, level } : null;
  } else {
    map.planning = pick(plan);
  }
  map.names = $("show-names").checked;
  map.relations = $("show-relations").checked;
  map.render();
}

// -- the conversation -------------------------------------------------------------------------

async function follow(reply) {
  if (reply.plan) map.plan = reply.plan;
  map.view = await call(`/sessions/${page.session.id}/view`);
  const words = map.data.hierarchies.find((h) => h.kind === "communication");
  if (words && map.view.shown > 0) $("comm-level").value = `${words.name}:${map.view.shown}`;
  drawLevels();
}

async function openSession(id, turns) {
  page.session = { id };
  $("transcript").replaceChildren();
  for (const [words, reply] of turns) addTurn(words, reply);
  showMap(await call(`/sessions/${id}/map`));
  const last = [...turns].reverse().find(([, r]) => r.plan);
  map.plan = last ? last[1].plan : null;
  await follow(last ? last[1] : { plan: null });
  await loadSessions();
}

async function start(event) {
  event.preventDefault();
  const goal = $("goal").value.trim();
  if (!goal) return status("Say where to go (a place in your words).", true);
  setBusy(true);
  try {
    const body = { world: $("world").value, goal, ...speaker() };
    const session = await call("/sessions", { method: "POST", body });
    await openSession(session.id, [[`go to ${goal}`, session.reply]]);
    status(`Session #${session.id}: say another, avoid …, choose …, detail, accept, finish.`);
  } catch (error) {
    fail(error);
  } finally {
    setBusy(false);
  }
}

async function operate(text) {
  if (!page.session || page.busy || !text.trim()) return;
  setBusy(true);
  try {
    const reply = await call(`/sessions/${page.session.id}/operations`, {
      method: "POST", body: { text: text.trim() },
    });
    addTurn(text.trim(), reply);
    await follow(reply);
    status(reply.ok ? `Step ${reply.step}: done.` : `Step ${reply.step}: not done (see the answer).`,
      !reply.ok);
    loadSessions().catch(fail);
  } catch (error) {
    fail(error);
  } finally {
    setBusy(false);
  }
}

async function reopen() {
  const id = $("sessions").value;
  if (!id) return;
  setBusy(true);
  try {
    const history = await call(`/sessions/${id}/history`);
    await openSession(Number(id), history.steps.map((s) => [s.command, s]));
    status(`Session #${id} reopened.`);
  } catch (error) {
    fail(error);
  } finally {
    setBusy(false);
  }
}

// -- wiring -----------------------------------------------------------------------------------

$("signin").addEventListener("submit", (event) => {
  event.preventDefault();
  signIn($("token").value.trim());
  $("token").value = "";
});
$("signout").addEventListener("click", () => {
  signedOut();
  status("Signed out.");
});
$("world").addEventListener("change", () => chooseWorld().catch(fail));
$("person").addEventListener("change", () => choosePerson());
$("sessions").addEventListener("change", () => reopen());
$("setup").addEventListener("submit", start);
$("command").addEventListener("submit", (event) => {
  event.preventDefault();
  const text = $("op").value;
  $("op").value = "";
  operate(text);
});
for (const button of document.querySelectorAll("#quick button")) {
  button.addEventListener("click", () => operate(button.dataset.op));
}
for (const id of ["comm-level", "plan-level", "show-names", "show-relations"]) {
  $(id).addEventListener("change", drawLevels);
}

if (token()) signIn(token());
else status("Sign in with your token (multihier user add NAME prints one).");
setBusy(false);

// The map: a world's ground drawn from its coordinates (places, doors, objects and people),
// the regions of a hierarchy's level, the current plan's route and the rejected symbols.
// Plain SVG, drawn from the data of GET /worlds/{w}/map (or /sessions/{id}/map).

const SVG = "http://www.w3.org/2000/svg";
const WIDTH = 1000; // the drawing's width in SVG units; the height follows the world
const PAD = 60;
const NAV = new Set(["nav"]);
const REGION_PAD = 11;

function el(tag, attrs = {}, parent = null, text = null) {
  const node = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (v !== null && v !== undefined) node.setAttribute(k, String(v));
  }
  if (text !== null) node.textContent = text;
  if (parent) parent.appendChild(node);
  return node;
}

function title(node, text) {
  el("title", {}, node, text);
  return node;
}

// Positions for every vertex: its own coordinates, else next to a neighbour that has some,
// else on a circle (a world without coordinates).
function layout(vertices, edges) {
  const at = new Map();
  for (const v of vertices) if (v.x !== null && v.y !== null) at.set(v.id, [v.x, v.y]);
  if (at.size === 0) {
    vertices.forEach((v, k) => {
      const a = (2 * Math.PI * k) / vertices.length;
      at.set(v.id, [Math.cos(a) * 10, Math.sin(a) * 10]);
    });
    return at;
  }
  for (let round = 0; round < 3; round++) {
    for (const e of edges) {
      for (const [a, b] of [[e.ini, e.ter], [e.ter, e.ini]]) {
        if (!at.has(a) && at.has(b)) at.set(a, [at.get(b)[0] + 0.8, at.get(b)[1] + 0.8]);
      }
    }
  }
  const xs = [...at.values()].map((p) => p[0]);
  const low = Math.min(...[...at.values()].map((p) => p[1])) - 3;
  let x = Math.min(...xs);
  for (const v of vertices) if (!at.has(v.id)) at.set(v.id, [(x += 2), low]);
  return at;
}

function isObject(v) {
  return v.type !== "place" && v.type !== "door";
}

export class MapView {
  constructor(svg, legend) {
    this.svg = svg;
    this.legend = legend;
    this.data = null;
    this.plan = null;
    this.view = null;
    this.comm = null; // {hierarchy, level} or null
    this.planning = null; // {hierarchy, level} or null
    this.names = false;
    this.relations = false;
  }

  setMap(data) {
    this.data = data;
    this.byId = new Map(data.vertices.map((v) => [v.id, v]));
    const world = layout(data.vertices, data.edges);
    const pts = [...world.values()];
    const [x0, x1] = [Math.min(...pts.map((p) => p[0])), Math.max(...pts.map((p) => p[0]))];
    const [y0, y1] = [Math.min(...pts.map((p) => p[1])), Math.max(...pts.map((p) => p[1]))];
    const s = (WIDTH - 2 * PAD) / Math.max(x1 - x0, 1e-9);
    this.height = Math.max((y1 - y0) * s + 2 * PAD, 200);
    this.pos = new Map();
    for (const [id, [x, y]] of world) this.pos.set(id, [PAD + (x - x0) * s, PAD + (y1 - y) * s]);
    this.spread();
  }

  // Objects and people that share a place are drawn one under the other.
  spread() {
    const seen = new Map();
    for (const v of this.data.vertices) {
      if (!isObject(v)) continue;
      const [x, y] = this.pos.get(v.id);
      const key = `${Math.round(x)},${Math.round(y)}`;
      const k = seen.get(key) || 0;
      seen.set(key, k + 1);
      this.pos.set(v.id, [x, y + 15 * k]);
    }
  }

  hierarchy(name) {
    return this.data ? this.data.hierarchies.find((h) => h.name === name) || null : null;
  }

  // Where a symbol of `level` of hierarchy `name` is drawn: the member nearest their centre.
  symbolAt(name, level, id) {
    if (level === 0 || !this.hierarchy(name)) return this.pos.get(id) || null;
    const lv = this.hierarchy(name).levels.find((l) => l.level === level);
    const sym = lv && lv.symbols.find((s) => s.id === id);
    return sym ? this.anchor(sym.members_ground) : null;
  }

  anchor(members) {
    let pts = members.filter((m) => !isObject(this.byId.get(m))).map((m) => this.pos.get(m));
    if (pts.length === 0) pts = members.map((m) => this.pos.get(m));
    pts = pts.filter(Boolean);
    if (pts.length === 0) return null;
    const cx = pts.reduce((a, p) => a + p[0], 0) / pts.length;
    const cy = pts.reduce((a, p) => a + p[1], 0) / pts.length;
    return pts.reduce((best, p) =>
      Math.hypot(p[0] - cx, p[1] - cy) < Math.hypot(best[0] - cx, best[1] - cy) ? p : best);
  }

  render() {
    const svg = this.svg;
    svg.replaceChildren();
    if (!this.data) return;
    svg.setAttribute("viewBox", `0 0 ${WIDTH} ${Math.round(this.height)}`);
    this.defs(svg);
    const forbidden = new Set((this.view && this.view.avoiding.ground) || []);
    this.requests = [];
    this.obstacles = [];
    if (this.comm) this.regions(el("g", { id: "regions-words" }, svg), this.comm, "words", forbidden);
    if (this.planning) this.regions(el("g", { id: "regions-planning" }, svg), this.planning, "planning", forbidden);
    this.ground(el("g", { id: "ground" }, svg));
    this.route(el("g", { id: "plan-route" }, svg));
    this.marks(el("g", { id: "marks" }, svg), forbidden);
    this.placeLabels(el("g", { id: "labels" }, svg));
    this.writeLegend();
  }

  defs(svg) {
    const defs = el("defs", {}, svg);
    const arrow = el("marker", {
      id: "arrow", viewBox: "0 0 10 10", refX: 9, refY: 5, markerWidth: 3, markerHeight: 3,
      orient: "auto-start-reverse",
    }, defs);
    el("path", { d: "M0 0 L10 5 L0 10 z", class: "arrowhead" }, arrow);
    const hatch = el("pattern", {
      id: "hatch", width: 8, height: 8, patternUnits: "userSpaceOnUse",
      patternTransform: "rotate(45)",
    }, defs);
    el("rect", { width: 3, height: 8, class: "hatch" }, hatch);
  }

  // The regions of a level: each symbol a padded shape over its ground members and the
  // passages between them, coloured, labelled where its members are.
  regions(g, which, kind, forbidden) {
    const h = this.hierarchy(which.hierarchy);
    const lv = h && h.levels.find((l) => l.level === which.level);
    if (!lv) return;
    lv.symbols.forEach((sym, k) => {
      const hue = (k * 137.508 + (kind === "planning" ? 40 : 200)) % 360;
      const rejected = sym.members_ground.length > 0
        && sym.members_ground.every((m) => forbidden.has(m));
      const cls = `region ${kind}${rejected ? " rejected" : ""}`;
      const colour = `hsl(${hue.toFixed(0)} 65% ${kind === "planning" ? 38 : 55}%)`;
      let shape;
      if (kind === "planning") {
        // An outline: the shape padded a little more, less the shape itself.
        const id = `ring-${sym.id.replace(/[^\w-]/g, "_")}`;
        const mask = el("mask", { id }, g);
        this.blob(mask, sym.members_ground, REGION_PAD + 5, "#fff");
        this.blob(mask, sym.members_ground, REGION_PAD + 2, "#000");
        shape = el("rect", {
          x: 0, y: 0, width: WIDTH, height: this.height, fill: colour, mask: `url(#${id})`,
          class: cls, "data-symbol": sym.id,
        }, g);
      } else {
        shape = el("g", { class: cls, "data-symbol": sym.id }, g);
        this.blob(shape, sym.members_ground, REGION_PAD, colour);
      }
      title(shape, `${sym.label} (${h.name}, ${lv.name})`);
      const objects = sym.members_ground.every((m) => isObject(this.byId.get(m)));
      const p = this.anchor(sym.members_ground);
      if (p && !objects) {
        const size = kind === "planning" ? 12 : 14;
        const label = `region-label ${kind}${rejected ? " rejected" : ""}`;
        this.label(sym.label, p[0], p[1], label, size, kind === "planning" ? 2 : 1);
      }
    });
  }

  // The ground `members` padded by `pad`: a disc on each, a band along each passage between
  // two of them (one colour, so that they read as one shape).
  blob(parent, members, pad, colour) {
    const inside = new Set(members);
    const paint = { fill: colour, stroke: colour };
    for (const e of this.data.edges) {
      if (!NAV.has(e.type) || !inside.has(e.ini) || !inside.has(e.ter)) continue;
      const [a, b] = [this.pos.get(e.ini), this.pos.get(e.ter)];
      el("line", { x1: a[0], y1: a[1], x2: b[0], y2: b[1], "stroke-width": 2 * pad, ...paint }, parent);
    }
    for (const m of inside) {
      const p = this.pos.get(m);
      if (p) el("circle", { cx: p[0], cy: p[1], r: pad, ...paint }, parent);
    }
  }

  // A label to place once everything is drawn: at (x, y), or at the first of the places
  // around it where it does not overlap a label placed before it.
  // Labels of a lower rank are placed first (objects, then regions, then place names).
  label(text, x, y, cls, size, rank, around = true) {
    this.requests.push({ text, x, y, cls, size, rank, around });
  }

  // Something labels keep clear of: a box of half-size r around (x, y).
  obstacle(x, y, r) {
    this.obstacles.push({ x0: x - r, x1: x + r, y0: y - r, y1: y + r });
  }

  // Each label at the first spot around its point that overlaps nothing placed before it
  // (labels, markers), else at the spot that overlaps least.
  placeLabels(g) {
    const boxes = [...this.obstacles];
    const overlap = (b) => boxes.reduce((sum, o) =>
      sum + Math.max(0, Math.min(b.x1, o.x1) - Math.max(b.x0, o.x0))
        * Math.max(0, Math.min(b.y1, o.y1) - Math.max(b.y0, o.y0)), 0);
    const order = this.requests.map((r, k) => [r.rank, k, r]).sort((a, b) => a[0] - b[0] || a[1] - b[1]);
    for (const [, , r] of order) {
      const w = r.text.length * r.size * 0.58;
      const h = r.size;
      const spots = r.around
        ? [[0, -h], [0, h + 6], [w / 2 + 10, 4], [-w / 2 - 10, 4], [0, -2 * h - 2],
          [0, 2 * h + 8], [w / 2 + 10, -h], [-w / 2 - 10, -h], [w / 2 + 10, h + 6],
          [-w / 2 - 10, h + 6]]
        : [[w / 2, 0], [w / 2, h], [w / 2, -h]];
      let best = null;
      for (const [dx, dy] of spots) {
        const x = Math.min(Math.max(r.x + dx, w / 2 + 4), WIDTH - w / 2 - 4);
        const y = r.y + dy;
        const box = { x0: x - w / 2 - 2, x1: x + w / 2 + 2, y0: y - h, y1: y + 3 };
        const cost = overlap(box);
        if (!best || cost < best.cost) best = { x, y, box, cost };
        if (cost === 0) break;
      }
      boxes.push(best.box);
      el("text", { x: best.x, y: best.y, class: r.cls }, g, r.text);
    }
  }

  ground(g) {
    const drawn = new Set();
    for (const e of this.data.edges) {
      const nav = NAV.has(e.type);
      if (!nav && !this.relations) continue;
      const key = [e.ini, e.ter].sort().join(" ") + " " + e.type;
      if (drawn.has(key)) continue;
      drawn.add(key);
      const [a, b] = [this.pos.get(e.ini), this.pos.get(e.ter)];
      title(el("line", { x1: a[0], y1: a[1], x2: b[0], y2: b[1], class: nav ? "edge" : "edge relation" }, g),
        `${e.type}: ${this.name(e.ini)} - ${this.name(e.ter)}`);
    }
    for (const v of this.data.vertices) {
      const [x, y] = this.pos.get(v.id);
      const tip = `${this.name(v.id)} (${v.id}, ${v.type})`;
      let node;
      if (v.type === "place") {
        node = el("circle", { cx: x, cy: y, r: 4, class: "vertex place" }, g);
      } else if (v.type === "door") {
        const state = (v.annotations && v.annotations.state) || "open";
        node = el("rect", { x: x - 5, y: y - 5, width: 10, height: 10, class: `vertex door ${state}` }, g);
        title(node, `${tip}, ${state}`);
        continue;
      } else if (v.type === "person") {
        node = el("circle", { cx: x, cy: y, r: 7, class: "vertex person" }, g);
      } else {
        node = el("path", { d: `M${x} ${y - 7} L${x + 6} ${y} L${x} ${y + 7} L${x - 6} ${y} Z`, class: `vertex object ${v.type}` }, g);
      }
      title(node, tip);
      if (isObject(v)) {
        this.label(this.name(v.id), x + 10, y + 4, `object-label ${v.type}`, 12, 0, false);
      } else if (this.names) {
        this.label(this.name(v.id), x, y, "place-label", 10, 3);
      }
    }
  }

  name(id) {
    const words = this.comm && this.hierarchy(this.comm.hierarchy);
    if (words && words.ground_labels[id]) return words.ground_labels[id];
    const v = this.byId.get(id);
    return v ? v.label : id;
  }

  // The current plan: one segment per GO, in order (the colour goes from the first to the
  // last), drawn a little to the right of the way so that going and coming back both show;
  // the other actions numbered where the robot is when they are done.
  route(g) {
    if (!this.plan || !this.plan.plan) return;
    const hname = this.plan.hierarchy;
    const level = this.plan.level;
    const steps = this.plan.plan;
    const gos = steps.filter((s) => s.action.toLowerCase() === "go").length;
    let here = this.symbolAt(hname, 0, this.data.robot);
    let k = 0;
    const stops = new Map();
    steps.forEach((step, n) => {
      if (step.action.toLowerCase() === "go" && step.args.length >= 2) {
        const a = this.symbolAt(hname, level, step.args[0]) || here;
        const b = this.symbolAt(hname, level, step.args[step.args.length - 1]) || a;
        const len = Math.hypot(b[0] - a[0], b[1] - a[1]) || 1;
        const [ox, oy] = [(-(b[1] - a[1]) / len) * 3, ((b[0] - a[0]) / len) * 3];
        const hue = 200 + (120 * k) / Math.max(gos - 1, 1);
        const seg = el("line", {
          x1: a[0] + ox, y1: a[1] + oy, x2: b[0] + ox, y2: b[1] + oy,
          class: "route-seg", stroke: `hsl(${hue.toFixed(0)} 80% 42%)`,
          "marker-end": "url(#arrow)", "data-step": n + 1,
        }, g);
        title(seg, `${n + 1}. ${step.action.toUpperCase()} ${step.labels.join(" to ")}`);
        here = b;
        k += 1;
      } else if (here) {
        const key = `${Math.round(here[0])},${Math.round(here[1])}`;
        const j = stops.get(key) || 0;
        stops.set(key, j + 1);
        const [x, y] = [here[0] - 16 - 20 * j, here[1] - 16];
        const stop = el("g", { class: `plan-stop ${step.performer}`, "data-step": n + 1 }, g);
        el("circle", { cx: x, cy: y, r: 9 }, stop);
        this.obstacle(x, y, 9);
        el("text", { x, y: y + 4 }, stop, String(n + 1));
        title(stop, `${n + 1}. ${step.action.toUpperCase()} ${step.labels.join(", ")} (${step.performer})`);
      }
    });
  }

  marks(g, forbidden) {
    const robot = this.pos.get(this.data.robot);
    if (robot) {
      const m = el("g", { class: "robot", id: "robot" }, g);
      el("circle", { cx: robot[0], cy: robot[1], r: 9 }, m);
      this.obstacle(robot[0], robot[1], 9);
      el("text", { x: robot[0], y: robot[1] + 4 }, m, "R");
      title(m, `the robot, at ${this.name(this.data.robot)}`);
    }
    const goal = this.view && this.view.goal && this.pos.get(this.view.goal);
    if (goal) {
      const m = el("g", { class: "goal", id: "goal" }, g);
      el("path", { d: `M${goal[0]} ${goal[1]} v-22 l14 6 l-14 6` }, m);
      this.obstacle(goal[0] + 6, goal[1] - 14, 9);
      title(m, `the goal: ${this.view.goal_words} (${this.name(this.view.goal)})`);
    }
    for (const id of forbidden) {
      const p = this.pos.get(id);
      if (!p) continue;
      const m = el("g", { class: "rejected-mark", "data-vertex": id }, g);
      el("circle", { cx: p[0], cy: p[1], r: 10 }, m);
      this.obstacle(p[0], p[1], 10);
      el("path", { d: `M${p[0] - 6} ${p[1] - 6} L${p[0] + 6} ${p[1] + 6} M${p[0] + 6} ${p[1] - 6} L${p[0] - 6} ${p[1] + 6}` }, m);
      title(m, `rejected: ${this.name(id)}`);
    }
  }

  writeLegend() {
    const parts = [];
    if (this.plan) {
      const where = this.plan.level === 0 ? "the ground" : `level ${this.plan.level}`;
      parts.push(`Plan at ${where} of ${this.plan.hierarchy}: ${this.plan.plan.length} actions`);
    }
    const v = this.view;
    if (v) {
      if (v.avoiding.words.length) parts.push(`Rejected: ${v.avoiding.words.join(", ")}`);
      if (v.via.words.length) parts.push(`Via: ${v.via.words.join(", ")}`);
      if (v.chosen.words.length) parts.push(`Chosen: ${v.chosen.words.join(", ")}`);
      if (v.finished) parts.push("final plan");
    }
    this.legend.replaceChildren();
    const keys = [["key robot", "robot"], ["key goal", "goal"], ["key route", "route, first to last"],
      ["key rejected", "rejected"], ["key door-locked", "locked door"]];
    for (const [cls, text] of keys) {
      const span = document.createElement("span");
      span.className = cls;
      span.textContent = text;
      this.legend.appendChild(span);
    }
    for (const text of parts) {
      const span = document.createElement("span");
      span.className = "fact";
      span.textContent = text;
      this.legend.appendChild(span);
    }
  }
}

// What every view shares: the scene (a FORMAT.md document), running its
// queries through the core on every change, the numbers table, save / load,
// sliders, and (for the 2D views) a canvas with draggable handles.
import { core, Doc, Output, Result, Vec } from './core';

/** A draggable thing: where it is (model units) and how to move it. */
export interface Handle {
  name: string;
  get(): Vec;
  set(p: Vec): void;
}

/** One row of the numbers table. */
export type Row = [string, string];

export interface ViewInfo {
  id: string;
  title: string;
  note: string;
}

/** What the test harness and the shell see of a view. */
export interface View extends ViewInfo {
  mount(stage: HTMLElement, controls: HTMLElement): void;
  unmount(): void;
  scene(): Doc;
  load(doc: Doc): void;
  /** The last FORMAT.md output shown. */
  output(): Output | null;
  /** The query work of one frame (the view's queries through the core), in ms, and its output. */
  queryFrame(): { ms: number; out: Output };
  /** Draggable handles in page (CSS pixel) coordinates. */
  handleScreen(): { name: string; x: number; y: number }[];
  /** Extra actions a view offers (figure 1's step), by name. */
  actions: Record<string, () => void>;
  /** Extra state a view reports (figure 1's step index), for tests. */
  state(): Record<string, unknown>;
}

export const fmt = (x: number | undefined, digits = 6): string =>
  x === undefined || x === null ? '—' : Number.isInteger(x) ? String(x) : x.toPrecision(digits);
export const fmtPt = (p: Vec | undefined): string => (p ? `(${p.map((c) => fmt(c, 5)).join(', ')})` : '—');
/** The count of an answer's intersection curves and, if any, each one's points and closedness. */
export const fmtCurves = (curves: { xyz: unknown[]; closed: boolean }[] | undefined): string => {
  const cs = curves ?? [];
  return `${cs.length}${cs.length ? ` (${cs.map((k) => `${k.xyz.length} pts${k.closed ? ', closed' : ''}`).join('; ')})` : ''}`;
};

/** The base of every view: a scene document, its queries, the panel. */
export abstract class BaseView implements View {
  abstract id: string;
  abstract title: string;
  abstract note: string;
  protected doc!: Doc;
  protected out: Output | null = null;
  protected frameMs = 0;
  protected controlsEl: HTMLElement | null = null;
  protected stageEl: HTMLElement | null = null;
  actions: Record<string, () => void> = {};

  /** The view's starting scene. */
  protected abstract initialScene(): Doc;
  /** Builds the view's DOM inside the stage. */
  protected abstract build(stage: HTMLElement): void;
  /** Draws the scene and the answer. */
  protected abstract draw(): void;
  /** The view's numbers, from the output. */
  protected abstract rows(out: Output): Row[];
  abstract handleScreen(): { name: string; x: number; y: number }[];
  /** Controls (sliders) under the panel; rebuilt on load. */
  protected buildControls(_el: HTMLElement): void {}

  mount(stage: HTMLElement, controls: HTMLElement): void {
    this.stageEl = stage;
    this.controlsEl = controls;
    if (!this.doc) this.doc = this.initialScene();
    this.build(stage);
    this.rebuildControls();
    this.update();
  }

  unmount(): void {
    this.stageEl = null;
    this.controlsEl = null;
  }

  scene(): Doc {
    return structuredClone(this.doc);
  }

  load(doc: Doc): void {
    const problems = core.check(doc);
    if (problems.length) throw new Error(problems.join('\n'));
    this.doc = structuredClone(doc);
    this.onLoad();
    this.rebuildControls();
    this.update();
  }

  /** A view's own reaction to a loaded scene (check its shapes are there). */
  protected onLoad(): void {}

  output(): Output | null {
    return this.out;
  }

  state(): Record<string, unknown> {
    return {};
  }

  queryFrame(): { ms: number; out: Output } {
    const t0 = performance.now();
    const out = core.run(this.doc);
    return { ms: performance.now() - t0, out };
  }

  protected rebuildControls(): void {
    if (!this.controlsEl) return;
    this.controlsEl.replaceChildren();
    this.buildControls(this.controlsEl);
  }

  /** Runs the queries, shows the numbers, draws. */
  update(): void {
    const errors = document.getElementById('errors');
    try {
      const { ms, out } = this.queryFrame();
      this.frameMs = ms;
      this.out = out;
      if (errors) errors.textContent = '';
    } catch (e) {
      this.out = null;
      if (errors) errors.textContent = String((e as Error).message ?? e);
    }
    this.showNumbers();
    this.draw();
  }

  protected result(id: string): Result | undefined {
    return this.out?.results.find((r) => r.id === id);
  }

  protected showNumbers(): void {
    const table = document.getElementById('numbers');
    const pre = document.getElementById('result');
    if (pre) pre.textContent = this.out ? JSON.stringify(this.out, null, 1) : '';
    if (!table) return;
    const rows: Row[] = [];
    if (this.out) {
      rows.push(...this.rows(this.out));
      for (const r of this.out.results) {
        if (r.error) rows.push([r.id, `error: ${r.error}`]);
        rows.push([`${r.id} stats`, `${r.stats.subdivisions} subdiv · ${r.stats.clips} clips · ${fmt(r.stats.micros, 4)} µs`]);
      }
      rows.push(['frame query time', `${this.frameMs.toFixed(3)} ms (this frame's queries, through wasm)`]);
    }
    table.replaceChildren(
      ...rows.map(([k, v]) => {
        const tr = document.createElement('tr');
        const th = document.createElement('th');
        th.textContent = k;
        const td = document.createElement('td');
        td.textContent = v;
        tr.append(th, td);
        return tr;
      }),
    );
  }

  /** A labelled range input. */
  protected slider(el: HTMLElement, label: string, min: number, max: number, step: number, value: number, onInput: (v: number) => void): HTMLInputElement {
    const wrap = document.createElement('label');
    wrap.className = 'slider';
    const span = document.createElement('span');
    span.textContent = `${label} ${fmt(value, 3)}`;
    const input = document.createElement('input');
    input.type = 'range';
    input.min = String(min);
    input.max = String(max);
    input.step = String(step);
    input.value = String(value);
    input.dataset.label = label;
    input.addEventListener('input', () => {
      const v = Number(input.value);
      span.textContent = `${label} ${fmt(v, 3)}`;
      onInput(v);
      this.update();
    });
    wrap.append(span, input);
    el.append(wrap);
    return input;
  }

  /** A radius slider per ball of metaballs `name` (R0, R1, …, from 0.2 to maxRadius), then its threshold. */
  protected metaballSliders(el: HTMLElement, name: string, maxRadius: number): void {
    const m = () => this.doc.shapes[name] as unknown as { balls: { radius: number }[]; threshold?: number };
    m().balls.forEach((b, i) =>
      this.slider(el, `R${i}`, 0.2, maxRadius, 0.01, b.radius, (v) => {
        m().balls[i].radius = v;
      }),
    );
    this.slider(el, 'threshold', 0.05, 1.5, 0.01, m().threshold ?? 0.5, (v) => {
      m().threshold = v;
    });
  }

  /** One slider per weight of curve `name` (weights default to 1). */
  protected weightSliders(el: HTMLElement, name: string): void {
    const c = this.doc.shapes[name] as unknown as { points: Vec[]; weights?: number[] };
    if (!c.weights) c.weights = c.points.map(() => 1);
    const h = document.createElement('div');
    h.className = 'group';
    h.textContent = `weights of ${name}`;
    el.append(h);
    c.weights.forEach((w, i) =>
      this.slider(el, `w${i}`, 0.1, 4, 0.01, w, (v) => {
        (this.doc.shapes[name] as unknown as { weights: number[] }).weights[i] = v;
      }),
    );
  }
}

/** Handles for the control points of curve `name`. */
export function controlHandles(doc: () => Doc, name: string): Handle[] {
  const pts = () => (doc().shapes[name] as unknown as { points: Vec[] }).points;
  return pts().map((_, i) => ({
    name: `${name}.points[${i}]`,
    get: () => pts()[i],
    set: (p: Vec) => {
      pts()[i] = p;
    },
  }));
}

/** A handle for a field of a shape holding a point (`center`, `at`). */
export function pointHandle(doc: () => Doc, name: string, field: string): Handle {
  return {
    name: `${name}.${field}`,
    get: () => (doc().shapes[name] as unknown as Record<string, Vec>)[field],
    set: (p: Vec) => {
      (doc().shapes[name] as unknown as Record<string, Vec>)[field] = p;
    },
  };
}

/** A 2D canvas in model coordinates (y up) with draggable handles. */
export class Plane2D {
  readonly canvas: HTMLCanvasElement;
  readonly ctx: CanvasRenderingContext2D;
  private drag: Handle | null = null;

  constructor(
    host: HTMLElement,
    public width: number,
    public height: number,
    public bounds: { x0: number; y0: number; x1: number; y1: number },
    private handles: () => Handle[],
    private onChange: () => void,
  ) {
    this.canvas = document.createElement('canvas');
    this.canvas.width = width;
    this.canvas.height = height;
    this.canvas.className = 'plane';
    host.append(this.canvas);
    this.ctx = this.canvas.getContext('2d')!;
    this.canvas.addEventListener('pointerdown', (e) => this.down(e));
    this.canvas.addEventListener('pointermove', (e) => this.move(e));
    const up = () => {
      this.drag = null;
    };
    this.canvas.addEventListener('pointerup', up);
    this.canvas.addEventListener('pointerleave', up);
  }

  /** Model units per pixel (uniform). */
  get scale(): number {
    const b = this.bounds;
    return Math.max((b.x1 - b.x0) / this.width, (b.y1 - b.y0) / this.height);
  }

  toScreen(p: Vec): [number, number] {
    const b = this.bounds;
    const s = this.scale;
    const cx = (b.x0 + b.x1) / 2;
    const cy = (b.y0 + b.y1) / 2;
    return [this.width / 2 + (p[0] - cx) / s, this.height / 2 - (p[1] - cy) / s];
  }

  toModel(x: number, y: number): Vec {
    const b = this.bounds;
    const s = this.scale;
    const cx = (b.x0 + b.x1) / 2;
    const cy = (b.y0 + b.y1) / 2;
    return [cx + (x - this.width / 2) * s, cy - (y - this.height / 2) * s];
  }

  private local(e: PointerEvent): [number, number] {
    const r = this.canvas.getBoundingClientRect();
    return [((e.clientX - r.left) * this.width) / r.width, ((e.clientY - r.top) * this.height) / r.height];
  }

  private down(e: PointerEvent): void {
    const [x, y] = this.local(e);
    let best: Handle | null = null;
    let bestD = 12;
    for (const h of this.handles()) {
      const [hx, hy] = this.toScreen(h.get());
      const d = Math.hypot(hx - x, hy - y);
      if (d < bestD) {
        bestD = d;
        best = h;
      }
    }
    this.drag = best;
    if (best) this.canvas.setPointerCapture?.(e.pointerId);
  }

  private move(e: PointerEvent): void {
    if (!this.drag) return;
    const [x, y] = this.local(e);
    const p = this.toModel(x, y);
    // Keep a few significant digits so saved scenes read well.
    this.drag.set(p.map((c) => Math.round(c * 1e4) / 1e4));
    this.onChange();
  }

  /** Page coordinates of each handle. */
  handleScreen(): { name: string; x: number; y: number }[] {
    const r = this.canvas.getBoundingClientRect();
    return this.handles().map((h) => {
      const [x, y] = this.toScreen(h.get());
      return { name: h.name, x: r.left + (x * r.width) / this.width, y: r.top + (y * r.height) / this.height };
    });
  }

  clear(): void {
    const c = this.ctx;
    c.fillStyle = '#fbfbf8';
    c.fillRect(0, 0, this.width, this.height);
    // Axes through the origin.
    c.strokeStyle = '#e2e2dc';
    c.lineWidth = 1;
    const [ox, oy] = this.toScreen([0, 0]);
    c.beginPath();
    c.moveTo(0, oy);
    c.lineTo(this.width, oy);
    c.moveTo(ox, 0);
    c.lineTo(ox, this.height);
    c.stroke();
  }

  polyline(pts: Vec[] | Float64Array, color: string, width = 2, dash: number[] = [], stride = 3): void {
    const c = this.ctx;
    c.strokeStyle = color;
    c.lineWidth = width;
    c.setLineDash(dash);
    c.beginPath();
    const n = pts instanceof Float64Array ? pts.length / stride : pts.length;
    for (let i = 0; i < n; i++) {
      const p = pts instanceof Float64Array ? [pts[i * stride], pts[i * stride + 1]] : pts[i];
      const [x, y] = this.toScreen(p);
      if (i === 0) c.moveTo(x, y);
      else c.lineTo(x, y);
    }
    c.stroke();
    c.setLineDash([]);
  }

  dot(p: Vec, color: string, r = 5, fill = true): void {
    const c = this.ctx;
    const [x, y] = this.toScreen(p);
    c.beginPath();
    c.arc(x, y, r, 0, 2 * Math.PI);
    if (fill) {
      c.fillStyle = color;
      c.fill();
    } else {
      c.strokeStyle = color;
      c.lineWidth = 2;
      c.stroke();
    }
  }

  /** A disk of radius r (model units). */
  circle(center: Vec, r: number, stroke: string, fill: string | null): void {
    const c = this.ctx;
    const [x, y] = this.toScreen(center);
    c.beginPath();
    c.arc(x, y, r / this.scale, 0, 2 * Math.PI);
    if (fill) {
      c.fillStyle = fill;
      c.fill();
    }
    c.strokeStyle = stroke;
    c.lineWidth = 2;
    c.stroke();
  }

  /** An ellipse: semi-axes radii along the unit row vectors axes. */
  ellipse(center: Vec, radii: number[], axes: Vec[], stroke: string, fill: string | null): void {
    const c = this.ctx;
    const [x, y] = this.toScreen(center);
    const rot = -Math.atan2(axes[0][1], axes[0][0]);
    c.beginPath();
    c.ellipse(x, y, radii[0] / this.scale, radii[1] / this.scale, rot, 0, 2 * Math.PI);
    if (fill) {
      c.fillStyle = fill;
      c.fill();
    }
    c.strokeStyle = stroke;
    c.lineWidth = 2;
    c.stroke();
  }

  label(p: Vec, text: string, color = '#333'): void {
    const [x, y] = this.toScreen(p);
    this.ctx.fillStyle = color;
    this.ctx.font = '12px sans-serif';
    this.ctx.fillText(text, x + 7, y - 7);
  }

  /** Control polygon and its handles. */
  controlPolygon(pts: Vec[]): void {
    this.polyline(pts, '#9aa', 1, [4, 4]);
    pts.forEach((p) => this.dot(p, '#456', 5));
  }
}

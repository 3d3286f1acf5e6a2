// Figure 1: a circle and a rational curve, and the clipping of
// e(t) = |P(t) - c|² - R² step by step (the numerator N_e = W²·e, whose
// Bernstein control polygon is what clipping works on).
import { core, Doc, Output, Trace } from '../core';
import { BaseView, controlHandles, fmt, Handle, Plane2D, pointHandle, Row } from '../framework';

export class Fig1View extends BaseView {
  id = 'fig1';
  title = 'Figure 1: clipping e(t) for a circle and a rational curve';
  note = 'Left: the curve and the circle (drag control points and the center). Right: N_e(t) = W(t)²·(|P(t) - c|² - R²) with the control polygon of the piece being clipped; Step runs one step of Bézier clipping.';
  private geo!: Plane2D;
  private plot!: Plane2D;
  private trace: Trace | null = null;
  private step = 0;
  private stepLabel: HTMLElement | null = null;

  protected initialScene(): Doc {
    return {
      version: 1,
      tolerance: 1e-10,
      shapes: {
        curve: { type: 'bezier_curve', points: [[-2.2, -0.6], [-1, 2.6], [1.2, -2.2], [2.4, 1.2]], weights: [1, 1.5, 0.8, 1] },
        circle: { type: 'sphere', center: [0.1, 0.2], radius: 1.2 },
      },
      queries: [{ id: 'crossings', op: 'intersect', a: 'curve', b: 'circle' }],
    };
  }

  private handles(): Handle[] {
    return [...controlHandles(() => this.doc, 'curve'), pointHandle(() => this.doc, 'circle', 'center')];
  }

  protected build(stage: HTMLElement): void {
    const row = document.createElement('div');
    row.className = 'row';
    stage.append(row);
    this.geo = new Plane2D(row, 440, 440, { x0: -3, y0: -3, x1: 3, y1: 3 }, () => this.handles(), () => {
      this.step = 0;
      this.update();
    });
    this.plot = new Plane2D(row, 440, 440, { x0: -0.05, y0: -1, x1: 1.05, y1: 1 }, () => [], () => {});
    const bar = document.createElement('div');
    bar.className = 'stepbar';
    const mk = (label: string, id: string, f: () => void) => {
      const b = document.createElement('button');
      b.textContent = label;
      b.id = id;
      b.addEventListener('click', () => {
        f();
        this.showNumbers();
        this.draw();
      });
      bar.append(b);
    };
    mk('Step', 'step', () => this.actions.step());
    mk('Run to the end', 'run-all', () => {
      this.step = this.steps().length;
    });
    mk('Reset', 'reset', () => {
      this.step = 0;
    });
    this.stepLabel = document.createElement('span');
    this.stepLabel.id = 'step-label';
    bar.append(this.stepLabel);
    stage.append(bar);
    this.actions.step = () => {
      this.step = Math.min(this.step + 1, this.steps().length);
    };
  }

  protected buildControls(el: HTMLElement): void {
    this.slider(el, 'radius', 0.1, 3, 0.01, (this.doc.shapes.circle as unknown as { radius: number }).radius, (v) => {
      (this.doc.shapes.circle as unknown as { radius: number }).radius = v;
      this.step = 0;
    });
    this.weightSliders(el, 'curve');
  }

  protected onLoad(): void {
    this.step = 0;
  }

  private steps() {
    return this.trace?.pieces[0]?.steps ?? [];
  }

  state(): Record<string, unknown> {
    const s = this.steps();
    const cur = this.step > 0 ? s[this.step - 1] : null;
    return { step: this.step, steps: s.length, current: cur, roots: this.rootsSoFar(), traceRoots: this.trace?.pieces[0]?.roots ?? [] };
  }

  /** The roots reached by the steps so far (pieces of one root's band count once). */
  private rootsSoFar(): number[] {
    const roots = this.trace?.pieces[0]?.roots ?? [];
    const seen = new Set<number>();
    for (const s of this.steps().slice(0, this.step)) if (s.action === 'root' && s.root !== undefined) seen.add(s.root);
    return [...seen].sort((a, b) => a - b).map((i) => roots[i]);
  }

  queryFrame(): { ms: number; out: Output } {
    const t0 = performance.now();
    const out = core.run(this.doc);
    const ms = performance.now() - t0;
    this.trace = core.clipTrace(this.doc, 'curve', 'circle', 200);
    return { ms, out };
  }

  handleScreen() {
    return this.geo.handleScreen();
  }

  protected draw(): void {
    const g = this.geo;
    g.clear();
    const circle = this.doc.shapes.circle as unknown as { center: number[]; radius: number };
    g.circle(circle.center, circle.radius, '#2a7', 'rgba(40,170,120,0.12)');
    g.controlPolygon((this.doc.shapes.curve as unknown as { points: number[][] }).points);
    g.polyline(core.sampleCurve(this.doc, 'curve', 300), '#1d4e89', 2);
    const cur = this.step > 0 ? this.steps()[this.step - 1] : null;
    if (cur) g.polyline(core.sampleCurveBetween(this.doc, 'curve', cur.t0, cur.t1, 80), '#e07000', 6);
    for (const pt of this.result('crossings')?.points ?? []) g.dot(pt.point, '#c22', 5, !pt.tangent);

    // The plot of N_e.
    const p = this.plot;
    const piece = this.trace?.pieces[0];
    if (!piece) return;
    let lo = Math.min(...piece.samples.map((s) => s[1]), ...piece.steps[0].coeffs);
    let hi = Math.max(...piece.samples.map((s) => s[1]), ...piece.steps[0].coeffs);
    const pad = 0.08 * (hi - lo || 1);
    lo -= pad;
    hi += pad;
    p.bounds = { x0: -0.05, y0: lo, x1: 1.05, y1: hi };
    // Non-uniform scale: x in [0,1] across, y across its range.
    const sx = p.width / 1.1;
    const sy = p.height / (hi - lo);
    const X = (t: number) => (t + 0.05) * sx;
    const Y = (v: number) => p.height - (v - lo) * sy;
    const c = p.ctx;
    c.fillStyle = '#fbfbf8';
    c.fillRect(0, 0, p.width, p.height);
    c.strokeStyle = '#bbb';
    c.lineWidth = 1;
    c.beginPath();
    c.moveTo(0, Y(0));
    c.lineTo(p.width, Y(0));
    c.stroke();
    // Pieces already thrown away (discarded or clipped off) up to this step.
    const done = this.steps().slice(0, this.step);
    c.fillStyle = 'rgba(0,0,0,0.06)';
    for (const s of done) {
      if (s.action === 'discard') c.fillRect(X(s.t0), 0, X(s.t1) - X(s.t0), p.height);
      if (s.action === 'clip' && s.to) {
        c.fillRect(X(s.t0), 0, X(s.to[0]) - X(s.t0), p.height);
        c.fillRect(X(s.to[1]), 0, X(s.t1) - X(s.to[1]), p.height);
      }
    }
    // N_e itself.
    c.strokeStyle = '#1d4e89';
    c.lineWidth = 2;
    c.beginPath();
    piece.samples.forEach(([t, v], i) => (i ? c.lineTo(X(t), Y(v)) : c.moveTo(X(t), Y(v))));
    c.stroke();
    // The control polygon of the whole function (light) and of the current piece.
    const polygon = (t0: number, t1: number, coeffs: number[], color: string, w: number) => {
      const n = coeffs.length - 1;
      c.strokeStyle = color;
      c.fillStyle = color;
      c.lineWidth = w;
      c.beginPath();
      coeffs.forEach((v, k) => {
        const t = t0 + ((t1 - t0) * k) / n;
        if (k) c.lineTo(X(t), Y(v));
        else c.moveTo(X(t), Y(v));
      });
      c.stroke();
      coeffs.forEach((v, k) => {
        const t = t0 + ((t1 - t0) * k) / n;
        c.fillRect(X(t) - 2.5, Y(v) - 2.5, 5, 5);
      });
    };
    polygon(0, 1, piece.steps[0].coeffs, 'rgba(80,80,80,0.45)', 1);
    if (cur) {
      polygon(cur.t0, cur.t1, cur.coeffs, '#e07000', 2);
      c.fillStyle = 'rgba(224,112,0,0.12)';
      c.fillRect(X(cur.t0), 0, Math.max(1, X(cur.t1) - X(cur.t0)), p.height);
      if (cur.action === 'clip' && cur.to) {
        c.fillStyle = 'rgba(40,170,80,0.35)';
        c.fillRect(X(cur.to[0]), Y(0) - 6, Math.max(2, X(cur.to[1]) - X(cur.to[0])), 12);
      }
      if (cur.action === 'split' && cur.at !== undefined) {
        c.strokeStyle = '#a0a';
        c.beginPath();
        c.moveTo(X(cur.at), 0);
        c.lineTo(X(cur.at), p.height);
        c.stroke();
      }
    }
    c.fillStyle = '#c22';
    for (const r of this.rootsSoFar()) {
      c.beginPath();
      c.arc(X(r), Y(0), 5, 0, 2 * Math.PI);
      c.fill();
    }
    c.fillStyle = '#333';
    c.font = '12px sans-serif';
    c.fillText('N_e(t) = W² (|P - c|² - R²),  t in [0, 1]', 8, 16);
    if (this.stepLabel) this.stepLabel.textContent = `step ${this.step} / ${this.steps().length}${cur ? `: ${cur.action}` : ''}`;
  }

  protected rows(_out: Output): Row[] {
    const r = this.result('crossings');
    const s = this.steps();
    const cur = this.step > 0 ? s[this.step - 1] : null;
    const rows: Row[] = [
      ['crossings (query)', (r?.points ?? []).map((p) => fmt(p.param?.[0], 10)).join(', ') || 'none'],
      ['inside (query)', (r?.inside ?? []).map((iv) => `[${fmt(iv[0], 6)}, ${fmt(iv[1], 6)}]`).join(' ') || 'none'],
      ['replay step', `${this.step} of ${s.length}`],
      ['current piece', cur ? `[${fmt(cur.t0, 10)}, ${fmt(cur.t1, 10)}]` : '—'],
      ['action', cur ? cur.action + (cur.to ? ` to [${fmt(cur.to[0], 10)}, ${fmt(cur.to[1], 10)}]` : cur.at !== undefined ? ` at ${fmt(cur.at, 6)}` : '') : '—'],
      ['roots so far', this.rootsSoFar().map((t) => fmt(t, 10)).join(', ') || 'none'],
      ['replay: clips / splits', `${s.filter((x) => x.action === 'clip').length} / ${s.filter((x) => x.action === 'split').length}`],
    ];
    return rows;
  }
}

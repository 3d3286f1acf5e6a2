// Figure 5, middle: a circle and an ellipse against a rational cubic:
// crossings, inside intervals, gaps.
import { core, Doc, Output } from '../core';
import { BaseView, controlHandles, fmt, fmtPt, Handle, Plane2D, pointHandle, Row } from '../framework';
import example from '../../../examples/fig5_circle_ellipse_cubic.json';

type Ellipse = { center: number[]; radii: number[]; axes: number[][] };

export class Fig5CirclesView extends BaseView {
  id = 'fig5-circles';
  title = 'Figure 5: circle and ellipse against a rational cubic';
  note = 'Drag the control points and the centers; radii and weights are sliders. Thick: the parameter intervals inside each solid; dots: crossings (hollow: touchings).';
  private plane!: Plane2D;

  protected initialScene(): Doc {
    const d = structuredClone(example) as Doc;
    // The far circle only shows the quick test; keep the scene to what is drawn.
    delete d.shapes.far_circle;
    d.queries = d.queries.filter((q) => q.b !== 'far_circle');
    return d;
  }

  private handles(): Handle[] {
    return [...controlHandles(() => this.doc, 'cubic'), pointHandle(() => this.doc, 'circle', 'center'), pointHandle(() => this.doc, 'ellipse', 'center')];
  }

  protected build(stage: HTMLElement): void {
    this.plane = new Plane2D(stage, 760, 560, { x0: -3, y0: -3.2, x1: 3.5, y1: 3.2 }, () => this.handles(), () => this.update());
  }

  protected buildControls(el: HTMLElement): void {
    const circle = this.doc.shapes.circle as unknown as { radius: number };
    this.slider(el, 'circle radius', 0.1, 3, 0.01, circle.radius, (v) => {
      (this.doc.shapes.circle as unknown as { radius: number }).radius = v;
    });
    const e = this.doc.shapes.ellipse as unknown as Ellipse;
    this.slider(el, 'ellipse a', 0.1, 3, 0.01, e.radii[0], (v) => {
      (this.doc.shapes.ellipse as unknown as Ellipse).radii[0] = v;
    });
    this.slider(el, 'ellipse b', 0.1, 3, 0.01, e.radii[1], (v) => {
      (this.doc.shapes.ellipse as unknown as Ellipse).radii[1] = v;
    });
    this.weightSliders(el, 'cubic');
  }

  handleScreen() {
    return this.plane.handleScreen();
  }

  protected draw(): void {
    const p = this.plane;
    p.clear();
    const circle = this.doc.shapes.circle as unknown as { center: number[]; radius: number };
    const e = this.doc.shapes.ellipse as unknown as Ellipse;
    p.circle(circle.center, circle.radius, '#2a7', 'rgba(40,170,120,0.12)');
    p.ellipse(e.center, e.radii, e.axes ?? [[1, 0], [0, 1]], '#a5c', 'rgba(160,80,200,0.10)');
    p.controlPolygon((this.doc.shapes.cubic as unknown as { points: number[][] }).points);
    p.polyline(core.sampleCurve(this.doc, 'cubic', 300), '#1d4e89', 2);
    for (const [id, color] of [['circle-crossings', '#2a7'], ['ellipse-crossings', '#a5c']] as const) {
      const r = this.result(id);
      for (const iv of r?.inside ?? []) p.polyline(core.sampleCurveBetween(this.doc, 'cubic', iv[0], iv[1], 120), color, 6);
      for (const pt of r?.points ?? []) p.dot(pt.point, color, 6, !pt.tangent);
    }
    for (const id of ['ellipse-gap']) {
      const r = this.result(id);
      if (r?.closest) p.polyline([r.closest.a.point, r.closest.b.point], '#111', 1, [3, 3]);
    }
  }

  protected rows(_out: Output): Row[] {
    const rows: Row[] = [];
    for (const [id, name] of [['circle-crossings', 'circle'], ['ellipse-crossings', 'ellipse']]) {
      const r = this.result(id);
      rows.push([`${name} crossings`, String(r?.points?.length ?? 0)]);
      (r?.points ?? []).forEach((pt, i) => rows.push([`  t${i}`, `${fmt(pt.param?.[0], 10)} ${pt.tangent ? '(touching)' : ''}`]));
      rows.push([`${name} inside`, (r?.inside ?? []).map((iv) => `[${fmt(iv[0], 6)}, ${fmt(iv[1], 6)}]`).join(' ') || 'none']);
    }
    const q = this.result('circle-quick');
    rows.push(['circle quick test', q ? String(q.maybe) : '—']);
    const g = this.result('ellipse-gap');
    rows.push(['ellipse distance', fmt(g?.distance, 10)]);
    if (g?.closest && (g.distance ?? 0) > 0) rows.push(['ellipse closest', `t = ${fmt(g.closest.a.param?.[0], 8)} ${fmtPt(g.closest.a.point)}`]);
    return rows;
  }
}

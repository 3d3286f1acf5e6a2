// Figure 5, left: a point against a quintic rational curve: the closest
// point and every extremum of the distance.
import { core, Doc, Output } from '../core';
import { BaseView, controlHandles, fmt, fmtPt, Handle, Plane2D, pointHandle, Row } from '../framework';
import scene from '../../../examples/fig5_point_quintic.json';

export class Fig5PointView extends BaseView {
  id = 'fig5-point';
  title = 'Figure 5: point and a quintic rational curve';
  note = 'Drag the control points or the point q; the weights are the sliders. Shown: the closest point and every extremum of the distance (green min, red max).';
  private plane!: Plane2D;

  protected initialScene(): Doc {
    return structuredClone(scene) as Doc;
  }

  private handles(): Handle[] {
    return [...controlHandles(() => this.doc, 'quintic'), pointHandle(() => this.doc, 'q', 'at')];
  }

  protected build(stage: HTMLElement): void {
    this.plane = new Plane2D(stage, 760, 560, { x0: -0.8, y0: -1.8, x1: 6.3, y1: 3.8 }, () => this.handles(), () => this.update());
  }

  protected buildControls(el: HTMLElement): void {
    this.weightSliders(el, 'quintic');
  }

  handleScreen() {
    return this.plane.handleScreen();
  }

  protected draw(): void {
    const p = this.plane;
    p.clear();
    const c = this.doc.shapes.quintic as unknown as { points: number[][] };
    p.controlPolygon(c.points);
    p.polyline(core.sampleCurve(this.doc, 'quintic', 400), '#1d4e89', 3);
    const q = (this.doc.shapes.q as unknown as { at: number[] }).at;
    const ex = this.result('all-extrema');
    for (const e of ex?.extrema ?? []) {
      p.polyline([q, e.point], e.kind === 'min' ? '#7c7' : '#e99', 1, [3, 3]);
      p.dot(e.point, e.kind === 'min' ? '#2a2' : e.kind === 'max' ? '#c22' : '#c90', 5);
    }
    const d = this.result('closest');
    if (d?.closest) {
      p.polyline([q, d.closest.a.point], '#111', 2);
      p.dot(d.closest.a.point, '#111', 4);
    }
    p.dot(q, '#e07000', 7);
    p.label(q, 'q');
  }

  protected rows(_out: Output): Row[] {
    const d = this.result('closest');
    const ex = this.result('all-extrema');
    const rows: Row[] = [
      ['distance', fmt(d?.distance, 10)],
      ['closest t', fmt(d?.closest?.a.param?.[0], 10)],
      ['closest point', fmtPt(d?.closest?.a.point)],
      ['extrema', String(ex?.extrema?.length ?? 0)],
    ];
    (ex?.extrema ?? []).forEach((e, i) => rows.push([`  ${e.kind} ${i}`, `t = ${fmt(e.param?.[0], 8)} at ${fmtPt(e.point)}`]));
    rows.push(['global max t', fmt(ex?.max?.param?.[0], 8)]);
    return rows;
  }
}

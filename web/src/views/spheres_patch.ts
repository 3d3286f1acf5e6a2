// Spheres and a point against a rational bicubic patch (3D, three.js):
// the intersection curves of the patch with a ball (traced on the exact
// surface), the closest points and the signed distances.
import * as THREE from 'three';
import { core, Doc, Output } from '../core';
import { fmt, fmtCurves, fmtPt, Row } from '../framework';
import { ballHandle, dot, Handle3, line, pointHandle3, points, polygonHandles } from '../stage3d';
import { Base3DView } from './base3d';

type Ball = { center: number[]; radius: number };

export class SpheresPatchView extends Base3DView {
  id = 'spheres-patch';
  title = 'Figures 6 and 7: spheres against a rational bicubic patch and a space curve';
  note = 'Drag a ball, the point (orange) or a control point of the space curve (dark) in the view plane; drag elsewhere to orbit. Red: the intersection curves of the patch with both balls and the crossings of the curve with the big ball; purple: where the curve pierces the patch; black lines: closest points.';
  protected eye = [3.2, -4.2, 3.6];
  protected target = [0, 0, 0.3];

  protected initialScene(): Doc {
    const h = [
      [0, 0.3, 0.2, 0],
      [0.4, 1.4, -0.6, 0.3],
      [0.1, -0.8, 1.2, 0.2],
      [0, 0.2, 0.4, 0.1],
    ];
    const points = h.map((row, i) => row.map((z, j) => [-1.5 + i, -1.5 + j, z]));
    const weights = [
      [1, 1, 1, 1],
      [1, 2, 0.7, 1],
      [1, 0.6, 1.5, 1],
      [1, 1, 1, 1],
    ];
    // The intersection curves come back refined to the tolerance (about 1e5
    // points at 1e-9 on this patch, 0.3 s); 1e-4 of a size-3 scene keeps a
    // drag fluid and is still far below a pixel.
    return {
      version: 1,
      tolerance: 1e-4,
      shapes: {
        patch: { type: 'bezier_surface', points, weights },
        ball: { type: 'sphere', center: [0.2, 0.1, 0.4], radius: 0.8 },
        probe: { type: 'sphere', center: [-0.9, 0.8, 1.5], radius: 0.3 },
        q: { type: 'point', at: [0.8, -0.7, 1.2] },
        wire: { type: 'bezier_curve', points: [[-1.4, -1.0, 1.3], [-0.5, 0.3, 1.9], [0.5, -0.4, -1.5], [1.4, 0.9, 1.2]], weights: [1, 1.3, 0.8, 1] },
      },
      queries: [
        { id: 'ball-curves', op: 'intersect', a: 'patch', b: 'ball' },
        { id: 'ball-depth', op: 'distance', a: 'patch', b: 'ball' },
        { id: 'probe-gap', op: 'distance', a: 'patch', b: 'probe' },
        { id: 'point-gap', op: 'distance', a: 'patch', b: 'q' },
        { id: 'wire-crossings', op: 'intersect', a: 'wire', b: 'ball' },
        { id: 'wire-probe', op: 'distance', a: 'wire', b: 'probe' },
        { id: 'probe-curves', op: 'intersect', a: 'patch', b: 'probe' },
        { id: 'wire-pierces', op: 'intersect', a: 'wire', b: 'patch' },
      ],
    };
  }

  protected buildControls(el: HTMLElement): void {
    for (const name of ['ball', 'probe']) {
      this.slider(el, `${name} radius`, 0.05, 2, 0.01, (this.doc.shapes[name] as unknown as Ball).radius, (v) => {
        (this.doc.shapes[name] as unknown as Ball).radius = v;
      });
    }
  }

  protected draw(): void {
    const s = this.stage3;
    this.drawSurface('patch');
    s.syncHandles();
    s.clearDynamic();
    const wire = (this.doc.shapes.wire as unknown as { points: number[][] }).points;
    s.dynamic.add(line(points(core.sampleCurve(this.doc, 'wire', 200)), 0x1d4e89));
    s.dynamic.add(line(wire, 0x99aaaa));
    for (const pt of this.result('wire-crossings')?.points ?? []) s.dynamic.add(dot(pt.point, 0.05, 0xcc2222));
    for (const pt of this.result('wire-pierces')?.points ?? []) {
      // Drawn over everything, after the transparent balls (a marker).
      const m = dot(pt.point, 0.05, 0x7a1fa2);
      const mat = m.material as THREE.MeshBasicMaterial;
      mat.depthTest = false;
      mat.transparent = true;
      m.renderOrder = 10;
      s.dynamic.add(m);
    }
    this.drawCurves('ball-curves');
    this.drawCurves('probe-curves');
    for (const id of ['ball-depth', 'probe-gap', 'point-gap', 'wire-probe']) {
      const r = this.result(id);
      if (r?.closest) {
        s.dynamic.add(line([r.closest.a.point, r.closest.b.point], 0x111111));
        s.dynamic.add(dot(r.closest.a.point, 0.03, 0x111111));
      }
    }
    s.render();
  }

  /** Everything draggable: the balls, the point, the space curve's control points. */
  protected handles(): Handle3[] {
    const doc = () => this.doc;
    return [
      ballHandle(doc, 'ball', 0x3a9a6a, 0.45),
      ballHandle(doc, 'probe', 0x5577cc, 0.45),
      pointHandle3(doc, 'q', 0.06),
      ...polygonHandles('wire', () => (this.doc.shapes.wire as unknown as { points: number[][] }).points, 0x334455),
    ];
  }

  protected rows(_out: Output): Row[] {
    const c = this.result('ball-curves');
    const rows: Row[] = [['ball: intersection curves', fmtCurves(c?.curves)]];
    const d = this.result('ball-depth');
    rows.push(['ball: signed distance', fmt(d?.signed_distance, 10)]);
    const p = this.result('probe-gap');
    rows.push(['probe: distance', fmt(p?.distance, 10)]);
    rows.push(['probe: signed distance', fmt(p?.signed_distance, 10)]);
    if (p?.closest) rows.push(['probe: closest (u, v)', `${fmtPt(p.closest.a.param)} ${fmtPt(p.closest.a.point)}`]);
    const q = this.result('point-gap');
    rows.push(['point: distance', fmt(q?.distance, 10)]);
    if (q?.closest) rows.push(['point: closest (u, v)', `${fmtPt(q.closest.a.param)} ${fmtPt(q.closest.a.point)}`]);
    const w = this.result('wire-crossings');
    rows.push(['curve × ball: crossings', (w?.points ?? []).map((p) => fmt(p.param?.[0], 8)).join(', ') || 'none']);
    rows.push(['curve × ball: inside', (w?.inside ?? []).map((iv) => `[${fmt(iv[0], 6)}, ${fmt(iv[1], 6)}]`).join(' ') || 'none']);
    const pc = this.result('probe-curves');
    rows.push(['probe: intersection curves', fmtCurves(pc?.curves)]);
    const wi = this.result('wire-pierces');
    rows.push(['curve × patch: pierces at t', (wi?.points ?? []).map((p) => `${fmt(p.param?.[0], 8)} (u, v) ${fmtPt(p.param_b)}`).join('; ') || 'none']);
    const wp = this.result('wire-probe');
    rows.push(['curve × probe: distance', fmt(wp?.distance, 10)]);
    if (wp?.closest && (wp.distance ?? 0) > 0) rows.push(['curve × probe: closest t', fmt(wp.closest.a.param?.[0], 8)]);
    return rows;
  }
}

// Figure 6: a triangle's bounding sphere moving along a rational cubic
// against a rational bicubic patch: the first contact of the swept ball
// (`first_contact` of a `swept_sphere`), the ball and the triangle drawn
// where they first touch; and the ball at a chosen time s of the path (a
// `sphere` placed at the core's P(s)) with its intersection curves on the patch.
import * as THREE from 'three';
import { core, Doc, Output } from '../core';
import { fmt, fmtCurves, fmtPt, Row } from '../framework';
import { dot, Handle3, line, netHandles, points, polygonHandles } from '../stage3d';
import { Base3DView } from './base3d';
import scene from '../scenes/fig6_swept.json';

type Sweep = { radius: number; path: { type: string; points: number[][]; weights?: number[] } };
type Ball = { center: number[]; radius: number };

export class Fig6SweptView extends Base3DView {
  id = 'fig6-swept';
  title = "Figure 6: a triangle's bounding sphere moving along a rational curve against a patch";
  note = 'The ball (the bounding sphere of the triangle) travels along the rational cubic; red: where it first touches the patch, and the triangle there. Purple: the ball at time s (slider) and its intersection curves with the patch. Drag the path control points (blue) or the patch control points (dark); radius, s and weights are sliders.';
  protected eye = [3.4, -4.6, 3.8];
  protected target = [0, 0, 0.5];

  protected initialScene(): Doc {
    return structuredClone(scene) as Doc;
  }

  private sweep(): Sweep {
    return this.doc.shapes.sweep as unknown as Sweep;
  }

  protected handles(): Handle3[] {
    return [
      ...polygonHandles('sweep.path', () => this.sweep().path.points),
      ...netHandles('patch', () => (this.doc.shapes.patch as unknown as { points: number[][][] }).points),
    ];
  }

  /** The time s at which the ball is shown with its intersection curves (saved with the scene). */
  private time(): number {
    return (this.doc.playground as { time?: number } | undefined)?.time ?? 0.5;
  }

  /** The ball at time s: the sweep's radius, centered at the core's P(s); then the queries. */
  queryFrame(): { ms: number; out: Output } {
    const ball = this.doc.shapes.ball as unknown as Ball | undefined;
    if (ball) {
      const s = this.time();
      ball.center = Array.from(core.sampleCurveBetween(this.pathDoc(), 'path', s, s, 1).slice(0, 3));
      ball.radius = this.sweep().radius;
    }
    return super.queryFrame();
  }

  protected buildControls(el: HTMLElement): void {
    this.slider(el, 'radius', 0.05, 0.8, 0.01, this.sweep().radius, (v) => {
      this.sweep().radius = v;
    });
    if (this.doc.shapes.ball) {
      this.slider(el, 'time s', 0, 1, 0.005, this.time(), (v) => {
        this.doc.playground = { ...(this.doc.playground as object), time: v };
      });
    }
    const path = this.sweep().path;
    if (!path.weights) path.weights = path.points.map(() => 1);
    path.weights.forEach((w, i) =>
      this.slider(el, `w${i}`, 0.1, 4, 0.01, w, (v) => {
        this.sweep().path.weights![i] = v;
      }),
    );
  }

  /** The path as a document of its own (the core samples it). */
  private pathDoc(): Doc {
    return { version: 1, shapes: { path: this.sweep().path }, queries: [] };
  }

  /** The triangle inscribed in the ball (for the eye: the ball is what the core sweeps). */
  private triangle(center: number[], r: number, color: number, opacity = 1): THREE.Mesh {
    const g = new THREE.BufferGeometry();
    const v: number[] = [];
    for (let k = 0; k < 3; k++) {
      const a = (2 * Math.PI * k) / 3;
      v.push(center[0] + r * Math.cos(a), center[1] + r * Math.sin(a) * 0.8, center[2] + r * Math.sin(a) * 0.6);
    }
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(v), 3));
    g.computeVertexNormals();
    return new THREE.Mesh(g, new THREE.MeshBasicMaterial({ color, side: THREE.DoubleSide, transparent: opacity < 1, opacity }));
  }

  protected draw(): void {
    const s = this.stage3;
    this.drawSurface('patch');
    s.syncHandles();
    s.clearDynamic();
    const r = this.sweep().radius;
    const path = points(core.sampleCurve(this.pathDoc(), 'path', 200));
    s.dynamic.add(line(path, 0x1d4e89));
    s.dynamic.add(line(this.sweep().path.points, 0x99aaaa));
    // Ghost balls along the path, before the contact.
    const hit = this.result('contact');
    const tEnd = hit?.hit ? (hit.time as number) : 1;
    for (const p of points(core.sampleCurveBetween(this.pathDoc(), 'path', 0, tEnd, 6)).slice(0, -1)) {
      s.dynamic.add(dot(p, r, 0x3a9a6a, 0.15));
      s.dynamic.add(this.triangle(p, r, 0x77aa88, 0.5));
    }
    const ball = this.doc.shapes.ball as unknown as Ball | undefined;
    if (ball) {
      s.dynamic.add(dot(ball.center, ball.radius, 0x7a4fc2, 0.25));
      this.drawCurves('ball-curves', 0x7a1fa2);
    }
    if (hit?.hit) {
      const c = hit.center as number[];
      const at = (hit.at as { point: number[] }).point;
      s.dynamic.add(dot(c, r, 0xcc2222, 0.35));
      s.dynamic.add(this.triangle(c, r, 0xcc2222));
      s.dynamic.add(dot(at, 0.04, 0x111111));
      s.dynamic.add(line([c, at], 0x111111));
    }
    s.render();
  }

  protected rows(_out: Output): Row[] {
    const h = this.result('contact');
    const rows: Row[] = [['first contact', h ? (h.hit ? 'hit' : 'no hit') : '—']];
    if (h?.hit) {
      rows.push(['time (path t)', fmt(h.time as number, 10)]);
      rows.push(['ball center', fmtPt(h.center as number[])]);
      const at = h.at as { param?: number[]; point: number[] };
      rows.push(['contact (u, v)', fmtPt(at.param)]);
      rows.push(['contact point', fmtPt(at.point)]);
    } else if (h) {
      rows.push(['clearance', fmt(h.clearance as number, 10)]);
    }
    rows.push(['ball radius', fmt(this.sweep().radius, 4)]);
    const bc = this.result('ball-curves');
    if (bc) {
      const curves = bc.curves ?? [];
      rows.push([`ball at s = ${fmt(this.time(), 4)}`, fmtPt((this.doc.shapes.ball as unknown as Ball).center)]);
      rows.push(['  its intersection curves', fmtCurves(curves)]);
    }
    return rows;
  }

}

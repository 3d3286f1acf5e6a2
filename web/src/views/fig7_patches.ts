// Figure 7, left: four rational biquadratic patches (sphere octants)
// against a rational bicubic patch: the minimum distance of each and its
// closest points (`distance` of two surfaces, by the core's branch and bound).
import { core, Doc, Output } from '../core';
import { fmt, fmtPt, Row } from '../framework';
import { dot, Handle3, netHandles, surfaceMesh, tube } from '../stage3d';
import { Base3DView } from './base3d';
import scene from '../scenes/fig7_patches.json';

type Net = { points: number[][][] };
const QUADS = ['q0', 'q1', 'q2', 'q3'];
const COLORS = [0xd9a05b, 0x73b36b, 0xc77a99, 0x9d8ad6];

export class Fig7PatchesView extends Base3DView {
  id = 'fig7-patches';
  title = 'Figure 7: four rational quadratic patches against a patch (minimum distance)';
  note = 'Each coloured patch is a rational biquadratic (a sphere octant); black segments join the closest points the core finds on it and on the bicubic patch. Drag a coloured handle to move its patch, or the dark control points of the bicubic patch.';
  protected eye = [3.6, -4.8, 4.2];
  protected target = [0, 0, 0.7];

  protected initialScene(): Doc {
    return structuredClone(scene) as Doc;
  }

  private net(name: string): number[][][] {
    return (this.doc.shapes[name] as unknown as Net).points;
  }

  /** Where a quadratic patch's move handle sits: its first corner. */
  private anchor(name: string): number[] {
    return this.net(name)[0][0];
  }

  protected handles(): Handle3[] {
    const move = (name: string, color: number): Handle3 => ({
      name: `${name}.move`,
      get: () => this.anchor(name),
      set: (p) => {
        const a = this.anchor(name).slice();
        const net = this.net(name);
        (this.doc.shapes[name] as unknown as Net).points = net.map((row) => row.map((q) => q.map((c, k) => Math.round((c + p[k] - a[k]) * 1e4) / 1e4)));
      },
      size: () => 0.08,
      color,
      opacity: 1,
    });
    return [...QUADS.map((q, i) => move(q, COLORS[i])), ...netHandles('patch', () => this.net('patch'))];
  }

  protected draw(): void {
    const s = this.stage3;
    this.drawSurface('patch');
    QUADS.forEach((q, i) => s.cache(q, JSON.stringify(this.doc.shapes[q]), () => surfaceMesh(core.sampleSurface(this.doc, q, 16), 16, COLORS[i])));
    s.syncHandles();
    s.clearDynamic();
    QUADS.forEach((_, i) => {
      const r = this.result(`gap${i}`);
      if (!r?.closest) return;
      s.dynamic.add(tube([r.closest.a.point, r.closest.b.point], false, 0x111111, 0.012));
      s.dynamic.add(dot(r.closest.a.point, 0.03, 0x111111));
      s.dynamic.add(dot(r.closest.b.point, 0.03, 0x111111));
    });
    s.render();
  }

  protected rows(_out: Output): Row[] {
    const rows: Row[] = [];
    QUADS.forEach((q, i) => {
      const r = this.result(`gap${i}`);
      rows.push([`${q}: distance`, fmt(r?.distance, 10)]);
      if (r?.closest) rows.push([`${q}: (u, v) on ${q} / on patch`, `${fmtPt(r.closest.a.param)} / ${fmtPt(r.closest.b.param)}`]);
    });
    return rows;
  }
}

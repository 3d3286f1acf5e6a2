// Figure 7, right: a triangle-mesh hemisphere against a rational bicubic
// patch: the intersection (`intersect` of a surface and a mesh) traced on
// the exact patch, the quick test and the gap.
import { Doc, Output } from '../core';
import { fmt, fmtPt, Row } from '../framework';
import { Handle3, netHandles, triangleMesh } from '../stage3d';
import { Base3DView } from './base3d';
import scene from '../scenes/fig7_mesh.json';

type Mesh = { vertices: number[][]; triangles: number[][] };

export class Fig7MeshView extends Base3DView {
  id = 'fig7-mesh';
  title = 'Figure 7: a triangle-mesh hemisphere against a patch (intersection)';
  note = 'Red: where the patch meets the triangles of the hemisphere, traced on the exact patch by the core. Drag the orange handle to move the hemisphere, or the dark control points of the patch.';
  protected eye = [3.4, -4.4, 3.4];
  protected target = [0, 0, 0.3];

  protected initialScene(): Doc {
    return structuredClone(scene) as Doc;
  }

  private mesh(): Mesh {
    return this.doc.shapes.hemisphere as unknown as Mesh;
  }

  /** The move handle sits on the highest vertex (the pole, above the patch). */
  private apex(): number {
    const v = this.mesh().vertices;
    return v.reduce((best, p, i) => (p[2] > v[best][2] ? i : best), 0);
  }

  protected handles(): Handle3[] {
    return [
      {
        name: 'hemisphere.move',
        get: () => this.mesh().vertices[this.apex()],
        set: (p) => {
          const a = this.mesh().vertices[this.apex()].slice();
          this.mesh().vertices = this.mesh().vertices.map((q) => q.map((c, k) => Math.round((c + p[k] - a[k]) * 1e6) / 1e6));
        },
        size: () => 0.08,
        color: 0xe07000,
        opacity: 1,
      },
      ...netHandles('patch', () => (this.doc.shapes.patch as unknown as { points: number[][][] }).points),
    ];
  }

  protected draw(): void {
    const s = this.stage3;
    this.drawSurface('patch');
    s.cache('mesh', JSON.stringify(this.mesh()), () => triangleMesh(this.mesh().vertices, this.mesh().triangles, 0xd9c27a, 0.55));
    s.syncHandles();
    s.clearDynamic();
    this.drawCurves('cut');
    s.render();
  }

  protected rows(_out: Output): Row[] {
    const curves = this.result('cut')?.curves ?? [];
    const rows: Row[] = this.intersectionRows('cut');
    if (curves[0]?.uv.length) rows.push(['first curve starts at (u, v)', fmtPt(curves[0].uv[0])]);
    rows.push(['quick test', String(this.result('quick')?.maybe ?? '—')]);
    const g = this.result('gap');
    rows.push(['distance', fmt(g?.distance, 10)]);
    if (g?.closest) rows.push(['closest on patch (u, v)', fmtPt(g.closest.a.param)]);
    return rows;
  }
}

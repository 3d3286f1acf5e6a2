// The Utah teapot (Newell's 32 bicubic patches, fixtures/teapot) with a
// draggable point and ball: the closest point over all patches (`distance`
// per patch, the least shown) and the intersection curves of the ball with
// every patch.
import { core, Doc, Output, Result } from '../core';
import { fmt, fmtPt, Row } from '../framework';
import { ballHandle, dot, Handle3, line, pointHandle3, surfaceMesh } from '../stage3d';
import { Base3DView } from './base3d';
import teapot from '../../../fixtures/teapot/teapot.json';

type Ball = { center: number[]; radius: number };

export class TeapotView extends Base3DView {
  id = 'teapot';
  title = 'The Utah teapot with a draggable ball and point';
  note = "Newell's teapot: 32 bicubic Bézier patches. Drag the point (orange): the black segment is its closest point over all patches. Drag the ball (green): red curves are where it cuts the patches. The radius is a slider.";
  protected eye = [5.2, -6.4, 4.6];
  protected target = [0, 0, 1.3];

  /** The teapot's patch names, in order. */
  private patches(): string[] {
    return Object.keys(this.doc.shapes)
      .filter((k) => this.doc.shapes[k].type === 'bezier_surface')
      .sort();
  }

  protected initialScene(): Doc {
    const shapes = structuredClone((teapot as unknown as Doc).shapes);
    const names = Object.keys(shapes).sort();
    shapes.ball = { type: 'sphere', center: [1.2, -1.0, 1.6], radius: 0.6 };
    shapes.q = { type: 'point', at: [-2.4, -1.2, 2.2] };
    return {
      version: 1,
      // The ball's intersection curves are refined to the tolerance; 1e-4 of
      // a size-6 teapot is far below a pixel and keeps a drag fluid.
      tolerance: 1e-4,
      shapes,
      queries: [
        ...names.map((n) => ({ id: `near-${n}`, op: 'distance', a: n, b: 'q' })),
        ...names.map((n) => ({ id: `cut-${n}`, op: 'intersect', a: n, b: 'ball' })),
      ],
    };
  }

  protected handles(): Handle3[] {
    return [ballHandle(() => this.doc, 'ball', 0x3a9a6a, 0.4), pointHandle3(() => this.doc, 'q', 0.08)];
  }

  protected buildControls(el: HTMLElement): void {
    this.slider(el, 'ball radius', 0.1, 2, 0.01, (this.doc.shapes.ball as unknown as Ball).radius, (v) => {
      (this.doc.shapes.ball as unknown as Ball).radius = v;
    });
  }

  /** The patch nearest the point, from the per-patch answers. */
  private nearest(): Result | undefined {
    let best: Result | undefined;
    for (const n of this.patches()) {
      const r = this.result(`near-${n}`);
      if (r?.distance !== undefined && (!best || r.distance < (best.distance as number))) best = r;
    }
    return best;
  }

  protected draw(): void {
    const s = this.stage3;
    const names = this.patches();
    s.cache('teapot', JSON.stringify(names.map((n) => this.doc.shapes[n])), () => {
      const doc: Doc = { version: 1, shapes: {}, queries: [] };
      const all: number[] = [];
      for (const n of names) {
        doc.shapes = { [n]: this.doc.shapes[n] };
        all.push(...core.sampleSurface(doc, n, 12));
      }
      return surfaceMesh(new Float64Array(all), 12, 0xc9b48f);
    });
    s.syncHandles();
    s.clearDynamic();
    for (const n of names) this.drawCurves(`cut-${n}`, 0xcc2222, 0.02);
    const best = this.nearest();
    if (best?.closest) {
      s.dynamic.add(line([best.closest.a.point, best.closest.b.point], 0x111111));
      s.dynamic.add(dot(best.closest.a.point, 0.04, 0x111111));
    }
    s.render();
  }

  protected rows(_out: Output): Row[] {
    const best = this.nearest();
    const names = this.patches();
    const curves = names.flatMap((n) => this.result(`cut-${n}`)?.curves ?? []);
    const cutBy = names.filter((n) => this.result(`cut-${n}`)?.intersects);
    const rows: Row[] = [
      ['point: nearest patch', best ? best.id.replace('near-', '') : '—'],
      ['point: distance', fmt(best?.distance, 10)],
    ];
    if (best?.closest) rows.push(['point: closest (u, v), point', `${fmtPt(best.closest.a.param)} ${fmtPt(best.closest.a.point)}`]);
    rows.push(['ball: patches cut', cutBy.join(', ') || 'none']);
    rows.push(['ball: intersection curves', `${curves.length} (${curves.reduce((s, c) => s + c.xyz.length, 0)} points)`]);
    rows.push(['point: distance per patch', names.map((n) => fmt(this.result(`near-${n}`)?.distance, 10)).join(' ')]);
    const micros = (this.out?.results ?? []).reduce((s, r) => s + r.stats.micros, 0);
    rows.push([`all ${this.out?.results.length ?? 0} queries`, `${fmt(micros, 5)} µs in the core`]);
    return rows;
  }
}

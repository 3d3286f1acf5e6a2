// Figure 5, right: metaballs against a rational cubic: crossings of the
// iso-contour, inside intervals, the gap. The field picture is the core's
// field sampled on a grid (for the eye only); the answers are exact.
import { core, Doc, Output } from '../core';
import { BaseView, controlHandles, fmt, fmtPt, Handle, Plane2D, Row } from '../framework';
import example from '../../../examples/fig5_metaballs_cubic.json';

type Balls = { balls: { center: number[]; radius: number; strength?: number }[]; threshold?: number };

export class Fig5MetaballsView extends BaseView {
  id = 'fig5-metaballs';
  title = 'Figure 5: metaballs against a rational cubic';
  note = 'Drag the ball centers and control points; radii, threshold and weights are sliders. The shading is the field F >= threshold; dots are crossings of F = threshold.';
  private plane!: Plane2D;
  private image: ImageData | null = null;

  protected initialScene(): Doc {
    return structuredClone(example) as Doc;
  }

  private balls(): Balls {
    return this.doc.shapes.blobs as unknown as Balls;
  }

  private handles(): Handle[] {
    const ballHandles: Handle[] = this.balls().balls.map((_, i) => ({
      name: `blobs.balls[${i}].center`,
      get: () => this.balls().balls[i].center,
      set: (p) => {
        this.balls().balls[i].center = p;
      },
    }));
    return [...controlHandles(() => this.doc, 'cubic'), ...ballHandles];
  }

  protected build(stage: HTMLElement): void {
    this.plane = new Plane2D(stage, 760, 560, { x0: -3.6, y0: -2.6, x1: 3.8, y1: 3.2 }, () => this.handles(), () => this.update());
  }

  protected buildControls(el: HTMLElement): void {
    this.metaballSliders(el, 'blobs', 3);
    this.weightSliders(el, 'cubic');
  }

  handleScreen() {
    return this.plane.handleScreen();
  }

  /** The field image at half resolution, from the core; the edge F = threshold is smoothed over a pixel. */
  private fieldImage(): ImageData {
    const p = this.plane;
    const nx = p.width / 2;
    const ny = p.height / 2;
    const [x0, y1] = p.toModel(0, 0);
    const [x1, y0] = p.toModel(p.width, p.height);
    const f = core.sampleField(this.doc, 'blobs', x0, y0, x1, y1, nx, ny);
    const t = this.balls().threshold ?? 0.5;
    const img = new ImageData(nx, ny);
    for (let j = 0; j < ny; j++) {
      for (let i = 0; i < nx; i++) {
        const v = f[j * nx + i];
        // Local field step between neighbours sets the width of the edge blend.
        const dv = Math.max(1e-9, Math.abs(v - f[j * nx + Math.min(nx - 1, i + 1)]), Math.abs(v - f[Math.min(ny - 1, j + 1) * nx + i]));
        const inside = Math.min(1, Math.max(0, 0.5 + (v - t) / (2 * dv)));
        const glow = Math.min(1, v / (2 * t));
        const k = ((ny - 1 - j) * nx + i) * 4;
        const outR = 250, outG = 250 - 40 * glow, outB = 245 - 80 * glow;
        img.data[k] = outR + (240 - outR) * inside;
        img.data[k + 1] = outG + (160 - outG) * inside;
        img.data[k + 2] = outB + (60 - outB) * inside;
        img.data[k + 3] = 255;
      }
    }
    return img;
  }

  protected draw(): void {
    const p = this.plane;
    p.clear();
    this.image = this.fieldImage();
    const small = document.createElement('canvas');
    small.width = this.image.width;
    small.height = this.image.height;
    small.getContext('2d')!.putImageData(this.image, 0, 0);
    p.ctx.imageSmoothingEnabled = true;
    p.ctx.drawImage(small, 0, 0, p.width, p.height);
    for (const b of this.balls().balls) {
      p.circle(b.center, b.radius, 'rgba(120,80,40,0.35)', null);
      p.dot(b.center, '#a50', 6);
    }
    p.controlPolygon((this.doc.shapes.cubic as unknown as { points: number[][] }).points);
    p.polyline(core.sampleCurve(this.doc, 'cubic', 300), '#1d4e89', 2);
    const r = this.result('iso-crossings');
    for (const iv of r?.inside ?? []) p.polyline(core.sampleCurveBetween(this.doc, 'cubic', iv[0], iv[1], 120), '#c40', 6);
    for (const pt of r?.points ?? []) p.dot(pt.point, '#700', 6, !pt.tangent);
    const g = this.result('iso-gap');
    if (g?.closest) {
      p.polyline([g.closest.a.point, g.closest.b.point], '#111', 2, [3, 3]);
      p.dot(g.closest.a.point, '#111', 4);
    }
  }

  protected rows(_out: Output): Row[] {
    const r = this.result('iso-crossings');
    const rows: Row[] = [['crossings', String(r?.points?.length ?? 0)]];
    (r?.points ?? []).forEach((pt, i) => rows.push([`  t${i}`, `${fmt(pt.param?.[0], 10)} ${pt.tangent ? '(touching)' : ''}`]));
    rows.push(['inside', (r?.inside ?? []).map((iv) => `[${fmt(iv[0], 6)}, ${fmt(iv[1], 6)}]`).join(' ') || 'none']);
    const g = this.result('iso-gap');
    rows.push(['distance', fmt(g?.distance, 10)]);
    if (g?.closest && (g.distance ?? 0) > 0) rows.push(['nearest', `t = ${fmt(g.closest.a.param?.[0], 8)} ${fmtPt(g.closest.a.point)}`]);
    const q = this.result('iso-quick');
    rows.push(['quick test', q ? String(q.maybe) : '—']);
    return rows;
  }
}

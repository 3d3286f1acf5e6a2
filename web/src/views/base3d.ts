// The base of the 3D views: a Stage3D in the stage, handles from the view,
// every drag re-running the view's queries through the core.
import { core } from '../core';
import { BaseView, fmtCurves, Row } from '../framework';
import { Handle3, Stage3D, surfaceMesh, tube } from '../stage3d';

export abstract class Base3DView extends BaseView {
  protected stage3!: Stage3D;
  protected width = 760;
  protected height = 560;
  protected abstract eye: number[];
  protected abstract target: number[];
  /** Everything draggable. */
  protected abstract handles(): Handle3[];

  protected build(stage: HTMLElement): void {
    this.stage3 = new Stage3D(stage, this.width, this.height, () => this.handles(), () => this.update(), { eye: this.eye, target: this.target }, () => this.dragEnded());
  }

  /** The shaded surface `name` (sampled n × n per patch), rebuilt only when the shape changes. */
  protected drawSurface(name: string, n = 32, color = 0x8fb3d9): void {
    this.stage3.cache(name, JSON.stringify(this.doc.shapes[name]), () => surfaceMesh(core.sampleSurface(this.doc, name, n), n, color));
  }

  /** Tubes along the intersection curves of result `id` (into the per-update group). */
  protected drawCurves(id: string, color = 0xcc2222, radius?: number): void {
    for (const c of this.result(id)?.curves ?? []) this.stage3.dynamic.add(tube(c.xyz, c.closed, color, radius));
  }

  /** The rows of intersection result `id`: whether the shapes meet, and its curves. */
  protected intersectionRows(id: string): Row[] {
    const c = this.result(id);
    return [
      ['intersects', c ? String(c.intersects) : '—'],
      ['intersection curves', fmtCurves(c?.curves)],
    ];
  }

  /** Called when a drag ends (a view may then do its slow work once). */
  protected dragEnded(): void {}

  protected onLoad(): void {
    this.stage3?.syncHandles();
  }

  handleScreen() {
    return this.stage3.handleScreen();
  }

  /** Page coordinates of a model point in the 3D view (for the tests' pixel checks). */
  toPage(p: number[]): { x: number; y: number } {
    return this.stage3.toPage(p);
  }
}

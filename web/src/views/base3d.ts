// The base of the 3D views: a Stage3D in the stage, handles from the view,
// every drag re-running the view's queries through the core.
import { BaseView } from '../framework';
import { Handle3, Stage3D } from '../stage3d';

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

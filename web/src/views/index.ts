// The views, one per figure. A new view: a class extending BaseView in its
// own file, and one line here.
import type { View } from '../framework';
import { Fig1View } from './fig1';
import { Fig5PointView } from './fig5_point';
import { Fig5CirclesView } from './fig5_circles';
import { Fig5MetaballsView } from './fig5_metaballs';
import { SpheresPatchView } from './spheres_patch';
import { Fig6SweptView } from './fig6_swept';
import { Fig7PatchesView } from './fig7_patches';
import { Fig7MeshView } from './fig7_mesh';
import { Fig8MetaballsView } from './fig8_metaballs';
import { Fig9BounceView } from './fig9_bounce';
import { TeapotView } from './teapot';

export const VIEWS: (() => View)[] = [
  () => new Fig1View(),
  () => new Fig5PointView(),
  () => new Fig5CirclesView(),
  () => new Fig5MetaballsView(),
  () => new SpheresPatchView(),
  () => new Fig6SweptView(),
  () => new Fig7PatchesView(),
  () => new Fig7MeshView(),
  () => new Fig8MetaballsView(),
  () => new Fig9BounceView(),
  () => new TeapotView(),
];

/** Figures whose queries the core does not answer yet (shown greyed out): none left. */
export const PLANNED: { title: string; needs: string }[] = [];

// The views, one per figure. A new view: a class extending BaseView in its
// own file, and one line here.
import type { View } from '../framework';
import { Fig1View } from './fig1';
import { Fig5PointView } from './fig5_point';
import { Fig5CirclesView } from './fig5_circles';
import { Fig5MetaballsView } from './fig5_metaballs';
import { SpheresPatchView } from './spheres_patch';

export const VIEWS: (() => View)[] = [
  () => new Fig1View(),
  () => new Fig5PointView(),
  () => new Fig5CirclesView(),
  () => new Fig5MetaballsView(),
  () => new SpheresPatchView(),
];

/** Figures whose queries the core does not answer yet (shown greyed out). */
export const PLANNED: { title: string; needs: string }[] = [
  { title: 'Fig. 6: swept triangle sphere vs patch', needs: 'first_contact of a swept_sphere' },
  { title: 'Fig. 7: patches vs patch, mesh vs patch', needs: 'surface-surface distance, mesh-surface intersect' },
  { title: 'Fig. 8: metaballs vs patch', needs: 'metaballs-surface intersect' },
  { title: 'Fig. 9: falling ball', needs: 'first_contact against a surface' },
  { title: 'Utah teapot', needs: 'NURBS teapot data and the queries above' },
];

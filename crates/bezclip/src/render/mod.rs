//! Pictures of a FORMAT.md document: a ray-traced image of its patches,
//! spheres, metaballs, meshes and planes, with the answers of its queries
//! drawn over it (intersection curves, closest points, hits), as in figure 8
//! (left) of the paper. No I/O: the image is an RGB buffer; the command line
//! writes it as PNG.
//!
//! # The scene
//! A scene is a FORMAT.md document with one more top-level field,
//!
//! ```json
//! "camera": { "eye": [x, y, z], "look_at": [x, y, z], "up": [0, 0, 1],
//!             "fov_deg": 40, "width": 640, "height": 480 }
//! ```
//!
//! (`up` defaults to \[0, 0, 1\], `fov_deg`, the vertical field of view, to
//! 40, `width` and `height` to 640 × 480, each from 1 to [`MAX_SIDE`]).
//! Every problem of the document and of the camera is one line naming its
//! place (`camera.fov_deg: ...`).
//!
//! # The picture
//! One primary ray per pixel through its center ([`crate::query::raycast`]:
//! clipping for patches, Möller–Trumbore for meshes, the degree-6
//! polynomials for metaballs, closed forms for spheres and planes); the
//! nearest hit is shaded with Lambert's law (two-sided, a light over the
//! viewer's shoulder, some ambient), each shape in its own colour. Then the
//! queries' answers are drawn where they are not hidden (depth-tested with a
//! slack of [`DEPTH_SLACK`] of the distance): surface–ball intersection
//! curves as red polylines, closest points as blue dots joined by a line,
//! intersection and extremum points and ray hits as dots. 3D curves are
//! drawn as dark polylines. Rows are shared among threads
//! (`std::thread::scope`).

use std::collections::BTreeMap;

use serde_json::Value;

use crate::document::{self, Document, InputErrors, Problem};
use crate::math::{self, Vec3};
use crate::query::dispatch::{self, Answer};
use crate::query::raycast::raycast_mesh::PreparedMesh;
use crate::query::raycast::raycast_metaballs::raycast_metaballs_hits;
use crate::query::raycast::raycast_plane::raycast_plane_hits;
use crate::query::raycast::raycast_sphere::raycast_sphere_hits;
use crate::query::raycast::raycast_surface::PreparedSurface;
use crate::query::raycast::{RayHit, UnitRay};
use crate::query::{QueryOptions, QueryStats};
use crate::shape::Shape;

/// Largest image side accepted.
pub const MAX_SIDE: usize = 8192;

/// An overlay point is drawn when it is no farther than the visible surface
/// plus this share of its distance (curves lie on the surfaces they are
/// drawn on; rounding of the two depths must not hide them).
pub const DEPTH_SLACK: f64 = 5e-3;

/// The background colour.
pub const BACKGROUND: [u8; 3] = [236, 239, 243];

/// Shape colours, in the order of the shapes' names.
pub const PALETTE: [[f64; 3]; 6] =
    [[0.85, 0.65, 0.35], [0.45, 0.65, 0.85], [0.55, 0.8, 0.5], [0.85, 0.5, 0.6], [0.7, 0.6, 0.85], [0.8, 0.8, 0.55]];

/// A pinhole camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Where the eye is.
    pub eye: Vec3,
    /// The point seen at the center of the image.
    pub look_at: Vec3,
    /// The direction that is up in the image (not parallel to the view).
    pub up: Vec3,
    /// Vertical field of view in degrees, in (0, 180).
    pub fov_deg: f64,
    /// Image width in pixels.
    pub width: usize,
    /// Image height in pixels.
    pub height: usize,
}

impl Camera {
    /// The orthonormal view frame (right, up, forward) and tan(fov/2).
    fn frame(&self) -> (Vec3, Vec3, Vec3, f64) {
        let f = math::normalize(&math::sub(&self.look_at, &self.eye));
        let r = math::normalize(&math::cross(&f, &self.up));
        let u = math::cross(&r, &f);
        (r, u, f, (self.fov_deg.to_radians() * 0.5).tan())
    }

    /// The primary ray through the center of pixel (i, j) (i to the right,
    /// j down).
    pub fn ray(&self, i: usize, j: usize) -> UnitRay {
        self.rays().ray(i, j)
    }

    /// The primary rays, with the view frame computed once.
    pub fn rays(&self) -> PixelRays {
        let (right, up, forward, t) = self.frame();
        let aspect = self.width as f64 / self.height as f64;
        PixelRays {
            eye: self.eye,
            right: math::scale(&right, t * aspect * 2.0 / self.width as f64),
            up: math::scale(&up, -t * 2.0 / self.height as f64),
            corner: math::add_scaled(&math::add_scaled(&forward, &right, -t * aspect), &up, t),
            forward,
        }
    }

    /// Where `p` appears: (column, row, depth along the view), or `None`
    /// behind the eye.
    pub fn project(&self, p: &Vec3) -> Option<(f64, f64, f64)> {
        let (r, u, f, t) = self.frame();
        let d = math::sub(p, &self.eye);
        let z = math::dot(&d, &f);
        if z <= 0.0 {
            return None;
        }
        let aspect = self.width as f64 / self.height as f64;
        let x = math::dot(&d, &r) / (z * t * aspect);
        let y = math::dot(&d, &u) / (z * t);
        Some(((x + 1.0) * 0.5 * self.width as f64, (1.0 - y) * 0.5 * self.height as f64, z))
    }
}

/// The primary rays of a camera: pixel (i, j)'s ray points along
/// corner + (i + ½)·right + (j + ½)·up (right and up scaled to one pixel).
#[derive(Clone, Copy, Debug)]
pub struct PixelRays {
    eye: Vec3,
    corner: Vec3,
    right: Vec3,
    up: Vec3,
    /// The view direction (depth is measured along it).
    pub forward: Vec3,
}

impl PixelRays {
    /// The ray through the center of pixel (i, j).
    pub fn ray(&self, i: usize, j: usize) -> UnitRay {
        let d = math::add_scaled(&math::add_scaled(&self.corner, &self.right, i as f64 + 0.5), &self.up, j as f64 + 0.5);
        UnitRay { origin: self.eye, direction: math::normalize(&d) }
    }
}

/// A checked scene: the document and its camera.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The FORMAT.md document.
    pub document: Document,
    /// The camera.
    pub camera: Camera,
}

/// An RGB image, row by row from the top, 3 bytes a pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// width · height · 3 bytes.
    pub rgb: Vec<u8>,
}

impl Image {
    /// The colour of pixel (i, j).
    pub fn pixel(&self, i: usize, j: usize) -> [u8; 3] {
        let k = 3 * (j * self.width + i);
        [self.rgb[k], self.rgb[k + 1], self.rgb[k + 2]]
    }
}

/// What a render did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RenderStats {
    /// Primary rays cast.
    pub rays: u64,
    /// Pixels whose ray hit something.
    pub hits: u64,
    /// Rays whose kernel gave up (an iteration cap): drawn as background.
    pub failed: u64,
    /// Queries whose answers were drawn.
    pub overlays: u64,
}

fn problem(place: &str, message: String) -> Problem {
    Problem { place: place.into(), message }
}

/// Parses and checks a scene (JSON text): the document (see
/// [`document::parse_value`]) and its `camera`.
///
/// # Errors
/// Every problem of both, one line each.
pub fn parse_scene(text: &str) -> Result<Scene, InputErrors> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let value: Value = match serde_json::from_str(text) {
        Ok(v) => v,
        // Not JSON: the document reader words the syntax error.
        Err(_) => return Err(document::parse(text).err().unwrap_or_default()),
    };
    let mut problems = Vec::new();
    let camera = check_camera(&value, &mut problems);
    let doc = document::parse_value(&value);
    match (doc, camera) {
        (Ok(document), Some(camera)) if problems.is_empty() => Ok(Scene { document, camera }),
        (doc, _) => {
            let mut all = doc.err().map(|e| e.problems).unwrap_or_default();
            all.extend(problems);
            Err(InputErrors { syntax: None, problems: all })
        }
    }
}

fn vec3(v: Option<&Value>, place: &str, default: Option<Vec3>, problems: &mut Vec<Problem>) -> Option<Vec3> {
    let Some(v) = v.filter(|v| !v.is_null()) else {
        if default.is_none() {
            problems.push(problem(place, "missing (expected a point [x, y, z])".into()));
        }
        return default;
    };
    let a = v.as_array().filter(|a| a.len() == 3).map(|a| a.iter().map(Value::as_f64).collect::<Option<Vec<f64>>>());
    match a {
        Some(Some(x)) if x.iter().all(|c| c.is_finite() && c.abs() <= 1e150) => Some([x[0], x[1], x[2]]),
        _ => {
            problems.push(problem(place, format!("must be 3 finite numbers [x, y, z] (got {v})")));
            None
        }
    }
}

fn side(v: Option<&Value>, place: &str, default: usize, problems: &mut Vec<Problem>) -> Option<usize> {
    let Some(v) = v.filter(|v| !v.is_null()) else { return Some(default) };
    match v.as_u64() {
        Some(n) if (1..=MAX_SIDE as u64).contains(&n) => Some(n as usize),
        _ => {
            problems.push(problem(place, format!("must be an integer from 1 to {MAX_SIDE} (got {v})")));
            None
        }
    }
}

/// The camera of a scene, or `None` with its problems recorded.
fn check_camera(root: &Value, problems: &mut Vec<Problem>) -> Option<Camera> {
    let Some(cam) = root.get("camera") else {
        problems.push(problem("camera", "missing (expected {\"eye\": [x, y, z], \"look_at\": [x, y, z], ...})".into()));
        return None;
    };
    let Some(c) = cam.as_object() else {
        problems.push(problem(
            "camera",
            format!("must be an object {{\"eye\", \"look_at\", \"up\", \"fov_deg\", \"width\", \"height\"}} (got {cam})"),
        ));
        return None;
    };
    let eye = vec3(c.get("eye"), "camera.eye", None, problems);
    let look_at = vec3(c.get("look_at"), "camera.look_at", None, problems);
    let up = vec3(c.get("up"), "camera.up", Some([0.0, 0.0, 1.0]), problems);
    let fov = match c.get("fov_deg").filter(|v| !v.is_null()) {
        None => Some(40.0),
        Some(v) => match v.as_f64() {
            Some(x) if x > 0.0 && x < 180.0 => Some(x),
            _ => {
                problems.push(problem("camera.fov_deg", format!("must be a number of degrees in (0, 180) (got {v})")));
                None
            }
        },
    };
    let width = side(c.get("width"), "camera.width", 640, problems);
    let height = side(c.get("height"), "camera.height", 480, problems);
    let (eye, look_at, up, fov_deg, width, height) = (eye?, look_at?, up?, fov?, width?, height?);
    let view = math::sub(&look_at, &eye);
    let vn = math::norm(&view);
    if vn == 0.0 || !vn.is_finite() {
        problems.push(problem("camera.look_at", "must differ from camera.eye".into()));
        return None;
    }
    let un = math::norm(&up);
    if un == 0.0 || math::norm(&math::cross(&view, &up)) <= 1e-9 * vn * un {
        problems.push(problem("camera.up", "must be non-zero and not parallel to the view direction (look_at - eye)".into()));
        return None;
    }
    Some(Camera { eye, look_at, up, fov_deg, width, height })
}

/// A shape ready for primary rays.
enum Target<'a> {
    Surface(PreparedSurface),
    Mesh(PreparedMesh),
    Other(&'a Shape),
}

impl<'a> Target<'a> {
    /// A shape ready for primary rays (a surface cut into ray pieces).
    fn new(shape: &'a Shape) -> Self {
        match shape {
            Shape::Surface(s) => Target::Surface(PreparedSurface::for_many_rays(s)),
            Shape::TriangleMesh(m) => Target::Mesh(PreparedMesh::new(m)),
            _ => Target::Other(shape),
        }
    }

    /// The first hit, which may be missing when it lies beyond `nearer`
    /// (the distance of a hit already found on another shape).
    fn first_hit(
        &self,
        ray: &UnitRay,
        nearer: f64,
        opts: &QueryOptions,
        stats: &mut QueryStats,
    ) -> Result<Option<RayHit>, crate::query::QueryError> {
        let hits = match self {
            Target::Surface(s) => s.hits_before(ray, false, nearer, opts, stats)?,
            Target::Mesh(m) => m.hits(ray, false, opts),
            Target::Other(Shape::Metaballs(m)) => raycast_metaballs_hits(ray, m, opts, stats)?,
            Target::Other(Shape::Sphere(s)) => raycast_sphere_hits(ray, s, opts),
            Target::Other(Shape::Plane(p)) => raycast_plane_hits(ray, p, opts),
            Target::Other(_) => Vec::new(),
        };
        Ok(hits.into_iter().next())
    }
}

/// One image row handed to a thread: its index, pixels and depths.
type RowSlot<'a> = (usize, &'a mut [u8], &'a mut [f64]);

/// Rows are dealt out in bands of this many, round robin (to threads, and
/// to the parts of a [`RowShare`]), so that each gets some of the
/// expensive middle of the image.
pub const BAND: usize = 4;

/// The rows one of several renders of the same scene draws, so that
/// separate workers (the browser's, each with its own module) share a
/// picture: the bands of [`BAND`] rows whose index is `part` modulo `parts`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RowShare {
    /// Which share, from 0 to `parts - 1`.
    pub part: usize,
    /// How many shares the picture is cut into (at least 1).
    pub parts: usize,
}

impl RowShare {
    /// The whole picture.
    pub const ALL: RowShare = RowShare { part: 0, parts: 1 };

    /// Whether row `j` is in this share.
    pub fn owns(&self, j: usize) -> bool {
        (j / BAND) % self.parts.max(1) == self.part
    }
}

/// Renders the scene with `threads` threads (0: all cores).
pub fn render(scene: &Scene, threads: usize) -> (Image, RenderStats) {
    render_share(scene, threads, RowShare::ALL)
}

/// Renders the rows of `share` only (the others stay black, 0 0 0), the
/// answers drawn over them as in [`render`]: the shares of one scene put
/// together row by row are [`render`]'s picture.
pub fn render_share(scene: &Scene, threads: usize, share: RowShare) -> (Image, RenderStats) {
    let doc = &scene.document;
    let cam = &scene.camera;
    let opts = QueryOptions::with_tolerance(doc.tolerance);
    let targets: Vec<(Target, [f64; 3])> = targets_of(doc).into_iter().map(|(_, shape, colour)| (Target::new(shape), colour)).collect();
    let (w, h) = (cam.width, cam.height);
    let mut rgb = vec![0u8; w * h * 3];
    let mut depth = vec![f64::INFINITY; w * h];
    let slots: Vec<RowSlot> =
        rgb.chunks_mut(3 * w).zip(depth.chunks_mut(w)).enumerate().filter(|(j, _)| share.owns(*j)).map(|(j, (r, d))| (j, r, d)).collect();
    let mut stats = cast(slots, threads, cam, &targets, &opts);
    let mut img = Image { width: w, height: h, rgb };
    stats.overlays = draw_overlays(scene, &mut img, &depth, share, &opts);
    (img, stats)
}

/// The 3D shapes a picture shows, with their names and colours (by their
/// place among the document's shapes), surfaces last: the nearest hit of
/// the other shapes (closed forms, meshes, metaballs: cheaper a ray) lets
/// them skip patches behind it.
fn targets_of(doc: &Document) -> Vec<(&String, &Shape, [f64; 3])> {
    let mut targets = Vec::new();
    let mut surfaces = Vec::new();
    for (k, (name, shape)) in doc.shapes.iter().enumerate() {
        if doc.dim_of.get(name) != Some(&3) {
            continue;
        }
        let colour = PALETTE[k % PALETTE.len()];
        match shape {
            Shape::Surface(s) if !s.patches.is_empty() => surfaces.push((name, shape, colour)),
            Shape::TriangleMesh(_) | Shape::Metaballs(_) | Shape::Sphere(_) | Shape::Plane(_) => targets.push((name, shape, colour)),
            _ => {}
        }
    }
    targets.append(&mut surfaces);
    targets
}

/// The light's direction: over the viewer's shoulder.
fn light_of(cam: &Camera) -> Vec3 {
    let (r, u, f, _) = cam.frame();
    math::normalize(&math::add_scaled(&math::add_scaled(&math::scale(&f, -1.0), &u, 0.6), &r, -0.4))
}

/// Casts the primary rays of the rows in `slots` against `targets` with
/// `threads` threads (0: all cores; bands of [`BAND`] rows dealt out round
/// robin), writing each pixel's shaded nearest hit and depth.
fn cast(slots: Vec<RowSlot>, threads: usize, cam: &Camera, targets: &[(Target, [f64; 3])], opts: &QueryOptions) -> RenderStats {
    let threads = if threads == 0 { std::thread::available_parallelism().map_or(1, |n| n.get()) } else { threads }.clamp(1, cam.height);
    let light = light_of(cam);
    let mut per_thread: Vec<Vec<RowSlot>> = (0..threads).map(|_| Vec::new()).collect();
    for (k, slot) in slots.into_iter().enumerate() {
        per_thread[(k / BAND) % threads].push(slot);
    }
    let w = cam.width;
    // One thread renders inline: no thread is spawned (WebAssembly has none).
    let results: Vec<RenderStats> = if threads == 1 {
        per_thread.into_iter().map(|rows| render_rows(rows, w, cam, targets, opts, &light)).collect()
    } else {
        std::thread::scope(|s| {
            let handles: Vec<_> = per_thread
                .into_iter()
                .map(|rows| {
                    let light = &light;
                    s.spawn(move || render_rows(rows, w, cam, targets, opts, light))
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap_or_default()).collect()
        })
    };
    let mut stats = RenderStats::default();
    for r in results {
        stats.rays += r.rays;
        stats.hits += r.hits;
        stats.failed += r.failed;
    }
    stats
}

/// One shape's first hits on the rows of a share, kept by a [`Renderer`]:
/// the shape as it was cast, its colour, and per pixel the shaded hit and
/// its depth (+inf where the ray misses it). A surface's rays stop at the
/// other shapes' nearest hit (`limit`, a depth; +inf: not stopped): where
/// it found no hit before its limit it may have one behind.
struct Layer {
    shape: Shape,
    colour: [f64; 3],
    rgb: Vec<u8>,
    depth: Vec<f64>,
    limit: Vec<f64>,
    failed: u64,
}

impl Layer {
    /// Whether the pixel's entry must be cast again now that the other
    /// shapes' nearest hit there is at depth `nearer`: its ray stopped
    /// short of that without a hit.
    fn stale(&self, px: usize, nearer: f64) -> bool {
        let limit = self.limit[px];
        limit < nearer && self.depth[px] > limit
    }
}

/// A renderer that keeps each shape's hits between pictures of a changing
/// scene (each worker of the playground's pool has one): a picture casts
/// rays only against the shapes that changed since the last one (all of
/// them when the camera, the size, the tolerance or the share changed),
/// and puts every shape's kept hits together, nearest first. Surfaces are
/// cast last, their rays stopping at the other shapes' nearest hit (a
/// moved ball then uncovers pixels of a patch that are cast again). Its
/// pictures are [`render_share`]'s. One thread.
#[derive(Default)]
pub struct Renderer {
    setting: Option<(Camera, f64, RowShare)>,
    layers: BTreeMap<String, Layer>,
}

impl Renderer {
    /// A renderer with nothing kept.
    pub fn new() -> Self {
        Self::default()
    }

    /// The rows of `share` of the scene's picture (see [`render_share`]).
    /// `stats.rays` counts the rays cast for this picture (one per pixel
    /// and shape cast again).
    pub fn render_share(&mut self, scene: &Scene, share: RowShare) -> (Image, RenderStats) {
        let doc = &scene.document;
        let cam = &scene.camera;
        let opts = QueryOptions::with_tolerance(doc.tolerance);
        let setting = Some((*cam, doc.tolerance, share));
        if self.setting != setting {
            self.layers.clear();
            self.setting = setting;
        }
        let (w, h) = (cam.width, cam.height);
        let rows: Vec<usize> = (0..h).filter(|&j| share.owns(j)).collect();
        let pixels = rows.len() * w;
        let targets = targets_of(doc);
        self.layers.retain(|name, _| targets.iter().any(|(n, _, _)| *n == name));
        let (rays, light) = (cam.rays(), light_of(cam));
        let mut stats = RenderStats::default();
        let mut qs = QueryStats::default();
        // The nearest depth of the shapes that are not surfaces, per pixel.
        let mut nearer = vec![f64::INFINITY; pixels];
        for (name, shape, colour) in &targets {
            let surface = matches!(shape, Shape::Surface(_));
            let kept = self.layers.get(*name).is_some_and(|l| l.shape == **shape && l.colour == *colour);
            if !kept {
                let layer = Layer {
                    shape: (*shape).clone(),
                    colour: *colour,
                    rgb: vec![0u8; 3 * pixels],
                    depth: vec![f64::INFINITY; pixels],
                    limit: vec![f64::INFINITY; pixels],
                    failed: 0,
                };
                self.layers.insert((*name).clone(), layer);
            }
            let layer = self.layers.get_mut(*name).expect("inserted above");
            // Prepared (a surface cut into ray pieces) at its first ray only.
            let mut target: Option<Target> = None;
            for (k, &j) in rows.iter().enumerate() {
                for i in 0..w {
                    let px = k * w + i;
                    if !kept || (surface && layer.stale(px, nearer[px])) {
                        let t = target.get_or_insert_with(|| Target::new(shape));
                        let ray = rays.ray(i, j);
                        let cos = math::dot(&ray.direction, &rays.forward);
                        let limit = if surface { nearer[px] } else { f64::INFINITY };
                        stats.rays += 1;
                        let (depth, rgb) = match t.first_hit(&ray, limit / cos, &opts, &mut qs) {
                            Ok(Some(hit)) => (hit.distance * cos, shade(&hit, colour, &light)),
                            Ok(None) => (f64::INFINITY, BACKGROUND),
                            Err(_) => {
                                layer.failed += 1;
                                (f64::INFINITY, BACKGROUND)
                            }
                        };
                        layer.depth[px] = depth;
                        layer.limit[px] = limit;
                        layer.rgb[3 * px..3 * px + 3].copy_from_slice(&rgb);
                    }
                    if !surface {
                        nearer[px] = nearer[px].min(layer.depth[px]);
                    }
                }
            }
        }
        // Nearest first, in the targets' order (as one cast of them all).
        let layers: Vec<&Layer> = targets.iter().filter_map(|(name, _, _)| self.layers.get(*name)).collect();
        let mut rgb = vec![0u8; w * h * 3];
        let mut depth = vec![f64::INFINITY; w * h];
        for (k, &j) in rows.iter().enumerate() {
            for i in 0..w {
                let (mut best, mut px) = (f64::INFINITY, BACKGROUND);
                for l in &layers {
                    let d = l.depth[k * w + i];
                    if d < best {
                        best = d;
                        px.copy_from_slice(&l.rgb[3 * (k * w + i)..3 * (k * w + i) + 3]);
                    }
                }
                if best < f64::INFINITY {
                    stats.hits += 1;
                }
                depth[j * w + i] = best;
                rgb[3 * (j * w + i)..3 * (j * w + i) + 3].copy_from_slice(&px);
            }
        }
        stats.failed = layers.iter().map(|l| l.failed).sum();
        let mut img = Image { width: w, height: h, rgb };
        stats.overlays = draw_overlays(scene, &mut img, &depth, share, &opts);
        (img, stats)
    }
}

/// Primary rays of one thread's rows: each pixel's nearest hit, shaded, and its depth.
fn render_rows(
    rows: Vec<RowSlot>,
    w: usize,
    cam: &Camera,
    targets: &[(Target, [f64; 3])],
    opts: &QueryOptions,
    light: &Vec3,
) -> RenderStats {
    let mut st = RenderStats::default();
    let mut qs = QueryStats::default();
    let rays = cam.rays();
    for (j, row, drow) in rows {
        for i in 0..w {
            let ray = rays.ray(i, j);
            st.rays += 1;
            let mut best: Option<(RayHit, [f64; 3])> = None;
            for (t, colour) in targets.iter() {
                let nearer = best.as_ref().map_or(f64::INFINITY, |b| b.0.distance);
                match t.first_hit(&ray, nearer, opts, &mut qs) {
                    Ok(Some(hit)) if best.as_ref().is_none_or(|b| hit.distance < b.0.distance) => best = Some((hit, *colour)),
                    Ok(_) => {}
                    Err(_) => st.failed += 1,
                }
            }
            let px = match best {
                Some((hit, colour)) => {
                    st.hits += 1;
                    drow[i] = hit.distance * math::dot(&ray.direction, &rays.forward);
                    shade(&hit, &colour, light)
                }
                None => BACKGROUND,
            };
            row[3 * i..3 * i + 3].copy_from_slice(&px);
        }
    }
    st
}

/// Lambert shading, two-sided, with ambient light.
fn shade(hit: &RayHit, colour: &[f64; 3], light: &Vec3) -> [u8; 3] {
    let lambert = math::dot(&hit.normal, light).abs();
    let k = 0.18 + 0.82 * lambert;
    [(colour[0] * k * 255.0) as u8, (colour[1] * k * 255.0) as u8, (colour[2] * k * 255.0) as u8]
}

/// Draws the answers of the queries and the 3D curves; returns how many
/// queries were drawn.
fn draw_overlays(scene: &Scene, img: &mut Image, depth: &[f64], share: RowShare, opts: &QueryOptions) -> u64 {
    let doc = &scene.document;
    let mut pen = Pen { img, depth, share, cam: &scene.camera };
    for (name, shape) in &doc.shapes {
        if let (Shape::Curve(c), Some(3)) = (shape, doc.dim_of.get(name)) {
            let (t0, t1) = c.domain();
            let pts: Vec<Vec3> = (0..=256).map(|k| c.eval(t0 + (t1 - t0) * k as f64 / 256.0)).collect();
            pen.polyline(&pts, [40, 40, 48]);
        }
    }
    let mut drawn = 0;
    let by_name: BTreeMap<&String, &Shape> = doc.shapes.iter().collect();
    for q in &doc.queries {
        let (Some(a), Some(b)) = (by_name.get(&q.a), by_name.get(&q.b)) else { continue };
        if doc.dim_of.get(&q.a) != Some(&3) {
            continue;
        }
        let o = opts.with_all_hits(q.all);
        let Ok(answer) = dispatch::run(q.op, a, b, &o, &mut QueryStats::default()) else { continue };
        drawn += 1;
        match answer {
            Answer::SurfaceIntersect(r) => {
                for c in &r.curves {
                    let mut pts = c.xyz.clone();
                    if c.closed && !pts.is_empty() {
                        pts.push(pts[0]);
                    }
                    pen.polyline(&pts, [200, 30, 30]);
                }
                for p in &r.points {
                    pen.dot(&p.point, 3, [200, 30, 30]);
                }
            }
            Answer::Intersect(r) => {
                for p in &r.points {
                    pen.dot(&p.point, 3, [200, 30, 30]);
                }
            }
            Answer::Distance(r) => {
                if let Some((pa, pb)) = &r.closest {
                    pen.polyline(&[pa.point, pb.point], [30, 60, 200]);
                    pen.dot(&pa.point, 3, [30, 60, 200]);
                    pen.dot(&pb.point, 3, [30, 60, 200]);
                }
            }
            Answer::Extrema(r) => {
                pen.dot(&r.min.point, 3, [30, 60, 200]);
                pen.dot(&r.max.point, 3, [200, 120, 30]);
            }
            Answer::Raycast(r) => {
                let hits = r.all.clone().unwrap_or_else(|| r.first.iter().cloned().collect());
                if let (Shape::Ray(ray), Some(last)) = (a, hits.last()) {
                    pen.polyline(&[ray.origin, last.at.point], [90, 90, 90]);
                }
                for h in &hits {
                    pen.dot(&h.at.point, 3, [20, 140, 60]);
                }
            }
            _ => {}
        }
    }
    drawn
}

/// Draws depth-tested lines and dots on the rows of its share.
struct Pen<'a> {
    img: &'a mut Image,
    depth: &'a [f64],
    share: RowShare,
    cam: &'a Camera,
}

impl Pen<'_> {
    fn plot(&mut self, x: f64, y: f64, z: f64, colour: [u8; 3]) {
        if !(x >= 0.0 && y >= 0.0) {
            return;
        }
        let (i, j) = (x as usize, y as usize);
        if i >= self.img.width || j >= self.img.height || !self.share.owns(j) {
            return;
        }
        let k = j * self.img.width + i;
        if z <= self.depth[k] * (1.0 + DEPTH_SLACK) {
            self.img.rgb[3 * k..3 * k + 3].copy_from_slice(&colour);
        }
    }

    fn dot(&mut self, p: &Vec3, radius: i64, colour: [u8; 3]) {
        let Some((x, y, z)) = self.cam.project(p) else { return };
        for dy in -radius..=radius {
            for dx in -radius..=radius {
                if dx * dx + dy * dy <= radius * radius {
                    self.plot(x + dx as f64, y + dy as f64, z, colour);
                }
            }
        }
    }

    fn polyline(&mut self, pts: &[Vec3], colour: [u8; 3]) {
        for w in pts.windows(2) {
            let (Some(a), Some(b)) = (self.cam.project(&w[0]), self.cam.project(&w[1])) else { continue };
            let steps = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as usize).clamp(1, 4 * (self.img.width + self.img.height));
            for s in 0..=steps {
                let f = s as f64 / steps as f64;
                let (x, y, z) = (a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1), a.2 + f * (b.2 - a.2));
                // Two pixels wide.
                self.plot(x, y, z, colour);
                self.plot(x + 1.0, y, z, colour);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A bilinear patch, a metaball over it and a sphere beside it, with
    /// the patch–ball intersection and gap drawn over them.
    const SCENE: &str = r#"{"version": 1, "tolerance": 1e-6,
        "shapes": {
          "patch": {"type": "bezier_surface", "points": [[[-1, -1, 0], [-1, 1, 0.3]], [[1, -1, 0.2], [1, 1, 0]]]},
          "blob": {"type": "metaballs", "balls": [{"center": [0, 0, 0.2], "radius": 0.9}]},
          "zball": {"type": "sphere", "center": [0.8, -0.6, 0.4], "radius": 0.25}},
        "queries": [{"id": "cut", "op": "intersect", "a": "patch", "b": "blob"},
                    {"id": "gap", "op": "distance", "a": "patch", "b": "zball"}],
        "camera": {"eye": [2.5, -3, 2.5], "look_at": [0, 0, 0.1], "width": 61, "height": 43}}"#;

    #[test]
    fn shares_put_together_are_the_whole_picture() {
        let scene = parse_scene(SCENE).unwrap();
        let (whole, stats) = render(&scene, 1);
        assert!(stats.hits > 200 && stats.hits < stats.rays && stats.overlays == 2, "{stats:?}");
        // The answers are drawn: red intersection pixels in the picture.
        assert!(whole.rgb.chunks(3).any(|p| p == [200, 30, 30]));
        for parts in [2, 3, 5] {
            let mut joined = vec![0u8; whole.rgb.len()];
            for part in 0..parts {
                let share = RowShare { part, parts };
                let (img, _) = render_share(&scene, 2, share);
                for j in 0..whole.height {
                    let row = 3 * whole.width * j..3 * whole.width * (j + 1);
                    if share.owns(j) {
                        joined[row.clone()].copy_from_slice(&img.rgb[row]);
                    } else {
                        assert!(img.rgb[row].iter().all(|&b| b == 0), "row {j} of part {part}/{parts} drawn");
                    }
                }
            }
            assert_eq!(joined, whole.rgb, "{parts} parts");
        }
    }

    #[test]
    fn a_renderer_recasts_only_what_changed_and_draws_render_share_s_picture() {
        let mut renderer = Renderer::new();
        let share = RowShare { part: 1, parts: 2 };
        // Each change made to the scene before it.
        let changes: [&dyn Fn(&str) -> String; 6] = [
            &|s| s.to_string(),
            // The ball moved: only the metaballs are cast again.
            &|s| s.replace("[0, 0, 0.2], \"radius\": 0.9", "[0.2, -0.1, 0.3], \"radius\": 0.9"),
            // Its radius too.
            &|s| s.replace("\"radius\": 0.9", "\"radius\": 1.2"),
            // A control point of the patch: the patch is cast again.
            &|s| s.replace("[1, -1, 0.2]", "[1, -1, 0.6]"),
            // The camera: everything.
            &|s| s.replace("\"eye\": [2.5, -3, 2.5]", "\"eye\": [2.4, -3.1, 2.6]"),
            // The sphere gone (and its query; the last shape by name, so
            // that the others keep their colours).
            &|s| {
                s.replace(",\n          \"zball\": {\"type\": \"sphere\", \"center\": [0.8, -0.6, 0.4], \"radius\": 0.25}}", "}")
                    .replace(",\n                    {\"id\": \"gap\", \"op\": \"distance\", \"a\": \"patch\", \"b\": \"zball\"}", "")
            },
        ];
        let mut scenes = Vec::new();
        for change in changes {
            let next = change(scenes.last().map_or(SCENE, |s: &String| s.as_str()));
            assert!(scenes.last() != Some(&next) || scenes.is_empty(), "a change that changes nothing: {next}");
            scenes.push(next);
        }
        let mut rays = Vec::new();
        for (k, text) in scenes.iter().enumerate() {
            let scene = parse_scene(text).unwrap_or_else(|e| panic!("scene {k}: {e:?}"));
            if k == 5 {
                assert!(!scene.document.shapes.contains_key("zball"));
            }
            let (kept, st) = renderer.render_share(&scene, share);
            let (fresh, full) = render_share(&scene, 2, share);
            assert_eq!(kept, fresh, "scene {k}");
            assert_eq!((st.hits, st.failed, st.overlays), (full.hits, full.failed, full.overlays), "scene {k}");
            rays.push(st.rays);
        }
        // Pixels of the share: every shape cast for the first picture and
        // after the camera moved; one of the three when one changed, and
        // the patch's pixels that the moved ball or the removed sphere
        // uncovered (the patch's rays had stopped at them): a few, not none.
        let pixels = 61 * (0..43).filter(|&j| share.owns(j)).count() as u64;
        let uncovered = |r: u64, cast: u64| r > cast && r < cast + pixels / 20;
        assert_eq!((rays[0], rays[4]), (3 * pixels, 3 * pixels), "{rays:?}");
        assert!(uncovered(rays[1], pixels) && uncovered(rays[5], 0), "{rays:?}");
        // The larger ball covers more of the patch: nothing uncovered; the patch alone.
        assert_eq!((rays[2], rays[3]), (pixels, pixels), "{rays:?}");
    }

    #[test]
    fn pixel_rays_are_the_camera_rays() {
        let cam = parse_scene(SCENE).unwrap().camera;
        let rays = cam.rays();
        for (i, j) in [(0, 0), (30, 21), (60, 42), (7, 40)] {
            // The pixel's center seen through the view frame.
            let (r, u, f, t) = cam.frame();
            let x = (2.0 * (i as f64 + 0.5) / 61.0 - 1.0) * t * 61.0 / 43.0;
            let y = (1.0 - 2.0 * (j as f64 + 0.5) / 43.0) * t;
            let d = math::normalize(&math::add_scaled(&math::add_scaled(&f, &r, x), &u, y));
            let ray = rays.ray(i, j);
            assert!(math::dist(&ray.direction, &d) < 1e-14 && ray.origin == cam.eye);
            // And the projection of a point along it is that pixel's center.
            let (px, py, _) = cam.project(&ray.at(2.0)).unwrap();
            assert!((px - (i as f64 + 0.5)).abs() < 1e-9 && (py - (j as f64 + 0.5)).abs() < 1e-9);
        }
    }
}

//! bezclip: exact contact questions between rational Bézier / NURBS geometry
//! and round things, by Nishita's Bézier clipping.
//!
//! Layers, bottom up:
//! - [`bernstein`]: the Bernstein toolkit (univariate, bivariate, rational);
//! - [`clip`]: the clipping root solver built on it;
//! - [`curve`]: rational Bézier and NURBS curves;
//! - [`shape`]: the round things (spheres, ellipsoids, metaballs, planes, lines);
//! - [`query`]: every FORMAT.md question, each built from the three above;
//! - [`motion`]: projectiles as exact quadratic Bézier paths, bouncing balls;
//! - [`document`]: FORMAT.md documents in and out (validation included);
//! - [`render`]: ray-traced pictures of a document (an RGB buffer; no I/O).

pub mod batch;
pub mod bernstein;
pub mod clip;
pub mod curve;
pub mod document;
pub mod math;
pub mod motion;
pub mod query;
pub mod render;
pub mod shape;
pub mod surface;

//! The teapot workload shared by the `raycast` bench and the `ray_stats`
//! and `teapot_points` examples: Newell's 32 bicubic patches
//! (`fixtures/teapot/teapot.json`) and the camera of the primary-ray image.

use bezclip::render::Camera;
use bezclip::shape::Shape;
use bezclip::surface::Surface;

/// The teapot's patches as one surface.
pub fn teapot() -> Surface {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/teapot/teapot.json")).expect("teapot fixture");
    let doc = bezclip::document::parse(&text).expect("a valid document");
    let patches = doc
        .shapes
        .values()
        .flat_map(|s| match s {
            Shape::Surface(s) => s.patches.clone(),
            _ => Vec::new(),
        })
        .collect();
    Surface::new(patches)
}

/// The 256 × 192 camera of the primary-ray image.
#[allow(dead_code)] // not every user casts rays
pub fn teapot_camera() -> Camera {
    Camera { eye: [6.5, -8.0, 5.5], look_at: [0.2, 0.0, 1.4], up: [0.0, 0.0, 1.0], fov_deg: 32.0, width: 256, height: 192 }
}

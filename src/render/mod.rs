//! The wgpu renderer: the model's geoms at `data.geom_xpos` / `data.geom_xmat`, lit, on a ground grid.
//!
//! - [`camera`]: the orbit camera and its presets (pure math).
//! - [`tessellate`]: unit meshes of MuJoCo's primitives, scaled per instance by the geom `size`.
//! - [`overlay`]: targets, springs, frames, paths and limit tints drawn over the robot, sized in pixels.
//! - [`target`]: the colour / MSAA / depth textures of one frame size and the pass into them.
//! - [`scene`]: GPU buffers and pipelines of one model; per frame only the instance transforms change.
//! - `offscreen` (native only): a headless device, `render_to_rgba` and PNG files.
//!
//! Shaders live in `shaders/*.wgsl`. Camera, tessellation and scene build for wasm32 too (for the browser app
//! on eframe's device); the off-screen path blocks on futures, so it is native only. Meshes come from the caller as
//! [`crate::meshes::TriangleMesh`]es indexed like [`crate::Model::meshes`] (the meshes module never names the
//! renderer); without them the primitive geoms are drawn and the mesh geoms skipped. With them, the visual geoms are
//! drawn and the collision geoms give way to them ([`scene::GeomVisibility`] switches groups and collision geoms),
//! each in its rgba or its material's (with the material's specular and shininess; textures are not drawn).

pub mod camera;
#[cfg(not(target_arch = "wasm32"))]
pub mod offscreen;
pub mod overlay;
pub mod scene;
pub mod target;
pub mod tessellate;

pub use camera::{CameraPreset, OrbitCamera};
#[cfg(not(target_arch = "wasm32"))]
pub use offscreen::{Frame, Offscreen, read_png, render_to_rgba, write_png};
pub use overlay::{OverlayState, Overlays, Trail, simulation_overlays};
pub use scene::SceneRenderer;

/// The most pixels one frame may have (4096×4096, 64 MiB of RGBA before multisampling): beyond it the render
/// targets alone would take gigabytes.
pub const MAX_PIXELS: u64 = 4096 * 4096;

#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error("no graphics adapter: {0}")]
    NoAdapter(String),
    #[error("requesting a device: {0}")]
    Device(String),
    #[error("GPU error: {0}")]
    Gpu(String),
    #[error("image size {width}×{height}: each side must be between 1 and {max}")]
    Size { width: u32, height: u32, max: u32 },
    #[error("image size {width}×{height}: more than {} pixels (4096×4096)", MAX_PIXELS)]
    TooManyPixels { width: u32, height: u32 },
    #[error("{0}: {1}")]
    Io(String, std::io::Error),
    #[error("PNG: {0}")]
    Png(String),
}

//! The 3-D view: the project's [`SceneRenderer`] draws into the app's own off-screen target ([`FrameTargets`]:
//! 4× MSAA colour and depth, resolved into a texture of sRGB bytes), which egui shows as an image in the central
//! panel.
//!
//! Why not draw inside egui's render pass through an `egui_wgpu::CallbackTrait`: the pipelines must match that
//! pass exactly, and the pass differs between hosts — eframe's native pass has the `NativeOptions` depth buffer
//! and MSAA, egui_kittest's snapshot pass (egui_kittest 0.37 `wgpu.rs`) has neither (1 sample, no depth) — and a
//! callback must own a copy of the model's poses ('static). Our own target keeps one code path for the window,
//! the browser and the tests, with the same picture as `impedance-lab render`.

use crate::Model;
use crate::dynamics::Data;
use crate::meshes::TriangleMesh;
use crate::render::target::FrameTargets;
use crate::render::{OrbitCamera, Overlays, RenderError, SceneRenderer};

/// The view's colour format: plain `Rgba8Unorm` holding sRGB-encoded bytes (the scene shaders encode them
/// themselves for a non-sRGB target, `encode_srgb` in shaders/globals.wgsl). egui samples a native texture as
/// gamma-encoded colour, so an `Rgba8UnormSrgb` texture would be decoded once too often and shown too dark; the
/// bytes here are the same as in the off-screen renderer's PNGs.
pub const SCENE_COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
pub const SCENE_MSAA_SAMPLES: u32 = 4;

/// What one frame of the view shows: a model's state (after kinematics) and, optionally, a ghost's state of the
/// same model.
#[derive(Clone, Copy)]
pub struct Shown<'a> {
    pub model: &'a Model,
    pub data: &'a Data,
    pub ghost: Option<&'a Data>,
}

/// GPU state of the view: the scene's pipelines and buffers, the target, its egui texture id.
pub struct SceneView {
    scene: SceneRenderer,
    /// Tint links whose joint nears a limit.
    pub tint_limits: bool,
    target: Option<FrameTargets>,
    texture: Option<egui::TextureId>,
}

impl SceneView {
    pub fn new(
        rs: &egui_wgpu::RenderState,
        model: &Model,
        meshes: Option<&[TriangleMesh]>,
    ) -> Result<Self, RenderError> {
        let scene = SceneRenderer::new(&rs.device, model, meshes, SCENE_COLOR_FORMAT, SCENE_MSAA_SAMPLES)?;
        Ok(SceneView {
            scene,
            tint_limits: true,
            target: None,
            texture: None,
        })
    }

    pub fn primitive_fallback(&self) -> bool {
        self.scene.primitive_fallback()
    }

    /// The texture egui shows (after at least one [`Self::render`]).
    pub fn texture(&self) -> Option<egui::TextureId> {
        self.texture
    }

    fn ensure_target(&mut self, rs: &egui_wgpu::RenderState, size: (u32, u32)) {
        if self.target.as_ref().is_some_and(|t| t.size == size) {
            return;
        }
        let target = FrameTargets::new(
            &rs.device,
            size,
            SCENE_MSAA_SAMPLES,
            SCENE_COLOR_FORMAT,
            wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let mut renderer = rs.renderer.write();
        match self.texture {
            Some(id) => renderer.update_egui_texture_from_wgpu_texture(
                &rs.device,
                &target.resolved_view,
                wgpu::FilterMode::Linear,
                id,
            ),
            None => {
                self.texture =
                    Some(renderer.register_native_texture(&rs.device, &target.resolved_view, wgpu::FilterMode::Linear))
            }
        }
        self.target = Some(target);
    }

    /// Draw the state's geoms (after kinematics), a comparison run's as a translucent ghost (after its
    /// kinematics), and `overlays` into a `size_px` target. Non-finite poses (a diverged run) are not drawn: the
    /// last good picture stays (a diverged ghost alone is hidden).
    pub fn render(
        &mut self,
        rs: &egui_wgpu::RenderState,
        shown: Shown<'_>,
        camera: &OrbitCamera,
        size_px: (u32, u32),
        overlays: &Overlays,
    ) {
        let Shown { model, data, ghost } = shown;
        let max = rs.device.limits().max_texture_dimension_2d;
        let size = (size_px.0.clamp(1, max), size_px.1.clamp(1, max));
        let finite = data.geom_xpos.iter().all(|p| p.iter().all(|x| x.is_finite()))
            && data.geom_xmat.iter().all(|m| m.iter().all(|x| x.is_finite()));
        if !finite && self.target.is_some() {
            return;
        }
        self.ensure_target(rs, size);
        let Some(target) = &self.target else { return };
        if finite {
            self.scene.tint_limits = self.tint_limits;
            self.scene.update(&rs.queue, model, data, camera, size);
            self.scene.set_overlays(&rs.device, &rs.queue, overlays);
            self.scene.update_ghost(&rs.queue, model, ghost);
        }
        let mut encoder = rs.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("3-D view"),
        });
        target.encode(&self.scene, &mut encoder, finite);
        rs.queue.submit(Some(encoder.finish()));
    }
}

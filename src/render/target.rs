//! The textures one frame size needs, shared by the off-screen renderer and the app's view: a multisampled colour
//! target (when sampling), the single-sample colour it resolves into, and depth; plus the pass that draws a scene
//! into them.

use super::scene::{DEPTH_FORMAT, SceneRenderer};

pub struct FrameTargets {
    pub size: (u32, u32),
    pub samples: u32,
    pub msaa: Option<wgpu::TextureView>,
    pub resolved: wgpu::Texture,
    pub resolved_view: wgpu::TextureView,
    pub depth: wgpu::TextureView,
}

impl FrameTargets {
    /// `format` for both colour textures; `resolved_usage` is added to the resolved one's RENDER_ATTACHMENT (e.g.
    /// COPY_SRC for a readback, TEXTURE_BINDING to show it in egui).
    pub fn new(
        device: &wgpu::Device,
        (width, height): (u32, u32),
        samples: u32,
        format: wgpu::TextureFormat,
        resolved_usage: wgpu::TextureUsages,
    ) -> Self {
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let texture = |label, format, samples, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size,
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let attachment = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let resolved = texture("frame", format, 1, attachment | resolved_usage);
        let msaa =
            (samples > 1).then(|| texture("frame msaa", format, samples, attachment).create_view(&Default::default()));
        let depth = texture("depth", DEPTH_FORMAT, samples, attachment).create_view(&Default::default());
        Self {
            size: (width, height),
            samples,
            msaa,
            resolved_view: resolved.create_view(&Default::default()),
            resolved,
            depth,
        }
    }

    /// Draw `scene` (or, with `draw_geoms` false, only clear) into these targets, resolved into `resolved`.
    pub fn encode(&self, scene: &SceneRenderer, encoder: &mut wgpu::CommandEncoder, draw_geoms: bool) {
        match &self.msaa {
            Some(msaa) => scene.encode_pass(encoder, msaa, Some(&self.resolved_view), &self.depth, draw_geoms),
            None => scene.encode_pass(encoder, &self.resolved_view, None, &self.depth, draw_geoms),
        }
    }
}

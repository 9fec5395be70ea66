//! Headless rendering: a device without a surface, a frame rendered into an MSAA texture, resolved, copied to a
//! buffer with rows padded to wgpu's 256-byte alignment, and read back tightly packed.

use super::RenderError;
use super::camera::OrbitCamera;
use super::scene::GeomVisibility;
use super::scene::SceneRenderer;
use super::target::FrameTargets;
use crate::Model;
use crate::dynamics::Data;
use crate::meshes::TriangleMesh;
use std::path::Path;

/// The colour format of every off-screen frame: 8-bit sRGB, so the PNG holds what a screen would show.
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
pub const MSAA_SAMPLES: u32 = 4;

/// A rendered frame: `width`×`height` RGBA8 (sRGB), rows top to bottom, no padding.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
    /// True when the model's mesh geoms were skipped and its primitive (collision) geoms drawn instead.
    pub primitive_fallback: bool,
}

impl Frame {
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = 4 * (y as usize * self.width as usize + x as usize);
        [self.rgba[i], self.rgba[i + 1], self.rgba[i + 2], self.rgba[i + 3]]
    }

    pub fn save_png(&self, path: &Path) -> Result<(), RenderError> {
        write_png(path, self.width, self.height, &self.rgba)
    }
}

/// An 8-bit sRGB RGBA PNG, encoded in memory and written whole or not at all ([`crate::files::write_atomic`]).
pub fn write_png(path: &Path, width: u32, height: u32, rgba: &[u8]) -> Result<(), RenderError> {
    let mut bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut bytes, width, height);
        encoder.set_color(png::ColorType::Rgba);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        let mut writer = encoder.write_header().map_err(|e| RenderError::Png(e.to_string()))?;
        writer
            .write_image_data(rgba)
            .map_err(|e| RenderError::Png(e.to_string()))?;
    }
    crate::files::write_atomic(path, &bytes).map_err(|e| RenderError::Io(path.display().to_string(), e))
}

/// Read an 8-bit RGBA (or RGB) PNG: (width, height, rgba).
pub fn read_png(path: &Path) -> Result<(u32, u32, Vec<u8>), RenderError> {
    let file = std::fs::File::open(path).map_err(|e| RenderError::Io(path.display().to_string(), e))?;
    let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder.read_info().map_err(|e| RenderError::Png(e.to_string()))?;
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader
        .next_frame(&mut buf)
        .map_err(|e| RenderError::Png(e.to_string()))?;
    buf.truncate(info.buffer_size());
    let rgba = match (info.color_type, info.bit_depth) {
        (png::ColorType::Rgba, png::BitDepth::Eight) => buf,
        (png::ColorType::Rgb, png::BitDepth::Eight) => {
            buf.chunks_exact(3).flat_map(|p| [p[0], p[1], p[2], 255]).collect()
        }
        other => {
            return Err(RenderError::Png(format!(
                "{}: unsupported PNG layout {other:?}",
                path.display()
            )));
        }
    };
    Ok((info.width, info.height, rgba))
}

/// A headless device, reusable across frames and models.
pub struct Offscreen {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub adapter_info: wgpu::AdapterInfo,
    /// [`MSAA_SAMPLES`] where the adapter supports it for [`COLOR_FORMAT`], else 1.
    pub sample_count: u32,
    /// The last frame size's textures, reused while the size stays.
    targets: std::sync::Mutex<Option<Targets>>,
}

impl Offscreen {
    /// The first adapter that needs no surface (honouring `WGPU_BACKEND` etc.); failing that, a fallback
    /// (software) adapter.
    pub fn new() -> Result<Self, RenderError> {
        pollster::block_on(Self::new_async(
            wgpu::InstanceDescriptor::new_without_display_handle_from_env(),
        ))
    }

    /// As [`Offscreen::new`], on the given backends only (ignoring `WGPU_BACKEND`), e.g. to compare GL with Vulkan.
    pub fn with_backends(backends: wgpu::Backends) -> Result<Self, RenderError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = backends;
        pollster::block_on(Self::new_async(desc))
    }

    async fn new_async(desc: wgpu::InstanceDescriptor) -> Result<Self, RenderError> {
        let instance = wgpu::Instance::new(desc);
        let mut options = wgpu::RequestAdapterOptions {
            compatible_surface: None,
            force_fallback_adapter: false,
            ..Default::default()
        };
        let adapter = match instance.request_adapter(&options).await {
            Ok(a) => a,
            Err(first) => {
                options.force_fallback_adapter = true;
                instance
                    .request_adapter(&options)
                    .await
                    .map_err(|second| RenderError::NoAdapter(format!("{first}; with fallback adapter: {second}")))?
            }
        };
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("impedance-lab offscreen"),
                required_limits: wgpu::Limits::downlevel_webgl2_defaults().using_resolution(adapter.limits()),
                ..Default::default()
            })
            .await
            .map_err(|e| RenderError::Device(e.to_string()))?;
        let flags = adapter.get_texture_format_features(COLOR_FORMAT).flags;
        let sample_count = if flags.sample_count_supported(MSAA_SAMPLES) {
            MSAA_SAMPLES
        } else {
            1
        };
        Ok(Self {
            device,
            queue,
            adapter_info: adapter.get_info(),
            sample_count,
            targets: std::sync::Mutex::new(None),
        })
    }

    /// "name (backend)" of the adapter in use, e.g. "llvmpipe (LLVM 19.1.1, 256 bits) (Gl)".
    pub fn adapter_name(&self) -> String {
        format!("{} ({:?})", self.adapter_info.name, self.adapter_info.backend)
    }

    pub fn scene(&self, model: &Model, meshes: Option<&[TriangleMesh]>) -> Result<SceneRenderer, RenderError> {
        self.scene_with(model, meshes, &GeomVisibility::default())
    }

    /// [`Offscreen::scene`] with a choice of geom groups and collision geoms ([`GeomVisibility`]).
    pub fn scene_with(
        &self,
        model: &Model,
        meshes: Option<&[TriangleMesh]>,
        visibility: &GeomVisibility,
    ) -> Result<SceneRenderer, RenderError> {
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let scene =
            SceneRenderer::with_visibility(&self.device, model, meshes, COLOR_FORMAT, self.sample_count, visibility);
        match pollster::block_on(scope.pop()) {
            Some(e) => Err(RenderError::Gpu(e.to_string())),
            None => scene,
        }
    }

    /// Render `data`'s geom poses (call `geom_kinematics` first) and the scene's overlays as seen by `camera`,
    /// and read the frame back.
    pub fn render(
        &self,
        scene: &mut SceneRenderer,
        model: &Model,
        data: &Data,
        camera: &OrbitCamera,
        size: (u32, u32),
    ) -> Result<Frame, RenderError> {
        let mut frame = Frame {
            width: size.0,
            height: size.1,
            rgba: Vec::new(),
            primitive_fallback: scene.primitive_fallback(),
        };
        self.render_into(scene, model, data, camera, size, Some(&mut frame.rgba))?;
        Ok(frame)
    }

    /// As [`Offscreen::render`], writing the pixels into `rgba` (resized, its capacity reused), or, with `None`, only
    /// drawing and waiting for the GPU (what a window pays per frame, without the readback). Textures and the
    /// readback buffer are kept for the next frame of the same size: a steady sequence allocates nothing new.
    pub fn render_into(
        &self,
        scene: &mut SceneRenderer,
        model: &Model,
        data: &Data,
        camera: &OrbitCamera,
        (width, height): (u32, u32),
        rgba: Option<&mut Vec<u8>>,
    ) -> Result<(), RenderError> {
        let max = self.device.limits().max_texture_dimension_2d;
        if width == 0 || height == 0 || width > max || height > max {
            return Err(RenderError::Size { width, height, max });
        }
        if u64::from(width) * u64::from(height) > super::MAX_PIXELS {
            return Err(RenderError::TooManyPixels { width, height });
        }
        let mut cache = self.targets.lock().map_err(|e| RenderError::Gpu(e.to_string()))?;
        let samples = scene.sample_count;
        if cache
            .as_ref()
            .is_none_or(|t| t.frame.size != (width, height) || t.frame.samples != samples)
        {
            // an adapter out of memory is an error, not an abort
            let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
            let targets = Targets::new(&self.device, (width, height), samples);
            if let Some(e) = pollster::block_on(oom.pop()) {
                *cache = None;
                return Err(RenderError::Gpu(format!(
                    "the adapter has no memory for {width}×{height} render targets: {e}"
                )));
            }
            *cache = Some(targets);
        }
        let Some(targets) = cache.as_ref() else {
            return Err(RenderError::Gpu("render targets missing".into()));
        };
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        scene.update(&self.queue, model, data, camera, (width, height));
        let mut encoder = self.device.create_command_encoder(&Default::default());
        targets.frame.encode(scene, &mut encoder, true);
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        if rgba.is_some() {
            encoder.copy_texture_to_buffer(
                wgpu::TexelCopyTextureInfo {
                    texture: &targets.frame.resolved,
                    mip_level: 0,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::TexelCopyBufferInfo {
                    buffer: &targets.readback,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(targets.padded_row),
                        rows_per_image: Some(height),
                    },
                },
                size,
            );
        }
        self.queue.submit([encoder.finish()]);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(RenderError::Gpu(e.to_string()));
        }
        let Some(rgba) = rgba else {
            self.device
                .poll(wgpu::PollType::wait_indefinitely())
                .map_err(|e| RenderError::Gpu(e.to_string()))?;
            return Ok(());
        };
        let (tx, rx) = std::sync::mpsc::channel();
        targets.readback.slice(..).map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| RenderError::Gpu(e.to_string()))?;
        rx.recv()
            .map_err(|e| RenderError::Gpu(e.to_string()))?
            .map_err(|e| RenderError::Gpu(e.to_string()))?;
        let unpadded = 4 * width as usize;
        rgba.clear();
        rgba.reserve(unpadded * height as usize);
        {
            let view = targets
                .readback
                .get_mapped_range(..)
                .map_err(|e| RenderError::Gpu(e.to_string()))?;
            for row in view.chunks_exact(targets.padded_row as usize) {
                rgba.extend_from_slice(&row[..unpadded]);
            }
        }
        targets.readback.unmap();
        Ok(())
    }
}

/// One frame size's textures ([`FrameTargets`]) and a readback buffer with rows padded to wgpu's 256-byte
/// alignment.
struct Targets {
    frame: FrameTargets,
    readback: wgpu::Buffer,
    padded_row: u32,
}

impl Targets {
    fn new(device: &wgpu::Device, (width, height): (u32, u32), samples: u32) -> Self {
        let frame = FrameTargets::new(
            device,
            (width, height),
            samples,
            COLOR_FORMAT,
            wgpu::TextureUsages::COPY_SRC,
        );
        let padded_row = (4 * width).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: padded_row as u64 * height as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Self {
            frame,
            readback,
            padded_row,
        }
    }
}

/// One frame on a fresh headless device: `model` at `data`'s geom poses (call `geom_kinematics` first). Without
/// `meshes` (indexed like `model.meshes`), mesh geoms are skipped and primitives drawn
/// ([`Frame::primitive_fallback`]).
pub fn render_to_rgba(
    model: &Model,
    data: &Data,
    camera: &OrbitCamera,
    size: (u32, u32),
    meshes: Option<&[TriangleMesh]>,
) -> Result<Frame, RenderError> {
    let gpu = Offscreen::new()?;
    let mut scene = gpu.scene(model, meshes)?;
    gpu.render(&mut scene, model, data, camera, size)
}

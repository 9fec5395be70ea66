//! The GPU side of a model: unit primitives (and caller meshes) uploaded once, one instance per drawn geom whose
//! transform is rewritten each frame from `data.geom_xpos` / `data.geom_xmat`, and the pipelines that draw them
//! into any render pass with the renderer's colour format, [`DEPTH_FORMAT`] depth and sample count.

use super::RenderError;
use super::camera::OrbitCamera;
use super::overlay::{self, OverlayPipelines, Overlays};
use super::tessellate::{Primitive, UnitMesh, Vertex, unit_mesh};
use crate::Model;
use crate::dynamics::Data;
use crate::meshes::TriangleMesh;
use crate::model::GeomKind;
use wgpu::util::DeviceExt;

pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// MuJoCo's geom rgba when none is given; a geom with this colour takes its material's.
pub const MUJOCO_DEFAULT_RGBA: [f32; 4] = [0.5, 0.5, 0.5, 1.0];
/// Ground grid: minor line spacing (m) and a major line every this many minor ones.
pub const GRID_SPACING_M: f32 = 0.1;
pub const GRID_MAJOR_EVERY: f32 = 5.0;
/// Background (linear rgb).
pub const CLEAR_COLOR: wgpu::Color = wgpu::Color {
    r: 0.045,
    g: 0.055,
    b: 0.07,
    a: 1.0,
};

/// The `encode_srgb` pipeline constant of shaders/globals.wgsl: 1 for a colour target that does not encode sRGB
/// itself, so the shader does.
pub fn encode_srgb(format: wgpu::TextureFormat) -> f64 {
    if format.is_srgb() { 0.0 } else { 1.0 }
}

/// [`CLEAR_COLOR`] as a render pass into `format` must be told: as it is for an sRGB target (the hardware
/// encodes), sRGB-encoded for a plain one (as the shaders do, see [`encode_srgb`]).
pub fn clear_color(format: wgpu::TextureFormat) -> wgpu::Color {
    if format.is_srgb() {
        return CLEAR_COLOR;
    }
    let encode = |c: f64| {
        if c <= 0.0031308 {
            12.92 * c
        } else {
            1.055 * c.powf(1.0 / 2.4) - 0.055
        }
    };
    wgpu::Color {
        r: encode(CLEAR_COLOR.r),
        g: encode(CLEAR_COLOR.g),
        b: encode(CLEAR_COLOR.b),
        a: CLEAR_COLOR.a,
    }
}

/// `shaders/globals.wgsl` (the [`Globals`] uniform every shader reads) followed by a shader's own source.
pub fn shader_source(body: &str) -> String {
    format!("{}\n{body}", include_str!("../../shaders/globals.wgsl"))
}

/// Per-instance data, as `InstanceIn` in shaders/scene.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Instance {
    /// Column-major rigid transform (geom frame → world), no scale.
    pub model: [[f32; 4]; 4],
    /// Per-axis scale of the unit mesh; w: capsule half-length.
    pub scale: [f32; 4],
    pub color: [f32; 4],
    /// x: 1 draws the ground grid; y: 1 shades flat from screen-space derivatives (welded meshes).
    pub params: [f32; 4],
}

/// Uniforms, as `Globals` in shaders/globals.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Globals {
    pub view_proj: [[f32; 4]; 4],
    pub eye: [f32; 4],
    pub key_light: [f32; 4],
    pub fill_light: [f32; 4],
    pub ambient: [f32; 4],
    pub grid: [f32; 4],
    /// xy: viewport size in pixels (overlays are sized in pixels).
    pub viewport: [f32; 4],
}

impl Globals {
    /// Lights move with the camera (a studio rig): the key from the viewer's upper left, the fill from the right,
    /// so every view of the robot is lit from the front.
    pub fn new(camera: &OrbitCamera, (width_px, height_px): (u32, u32)) -> Self {
        let (w, h) = (width_px.max(1) as f32, height_px.max(1) as f32);
        let back = camera.eye_direction();
        let (right, up) = camera.right_up();
        let key = (-0.45 * right + 0.75 * up + 0.6 * back).normalize();
        let fill = (0.7 * right - 0.1 * up + 0.5 * back).normalize();
        let eye = camera.eye();
        Self {
            view_proj: camera.view_proj(w / h).into(),
            eye: [eye.x, eye.y, eye.z, 1.0],
            key_light: [key.x, key.y, key.z, 0.85],
            fill_light: [fill.x, fill.y, fill.z, 0.3],
            ambient: [0.2, 0.21, 0.23, 0.35],
            grid: [GRID_SPACING_M, GRID_MAJOR_EVERY, 4.0, 10.0],
            viewport: [w, h, 0.0, 0.0],
        }
    }
}

/// What a drawn geom is tessellated from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Shape {
    Primitive(Primitive),
    /// Index into [`Model::meshes`] (and the caller's `TriangleMesh` slice).
    Mesh(usize),
}

/// Which geoms are drawn, and how: fixed for a model and a set of meshes.
#[derive(Debug, Clone, PartialEq)]
pub struct DrawList {
    /// (geom index, shape), sorted opaque first then by shape, so each (transparency, shape) run is one draw call.
    pub geoms: Vec<(usize, Shape)>,
    /// True when mesh geoms are skipped and the primitive (collision) geoms stand in for them.
    pub primitive_fallback: bool,
}

/// Which geoms a [`DrawList`] with meshes shows (switchable in the caller). MuJoCo's convention, which Menagerie
/// follows: a visual geom has `contype="0" conaffinity="0"` (group 1 or 2), a collision geom collides (group 0 or
/// 3). MuJoCo's viewer shows groups 0–2 by default and hides 3–5; here every group is shown by default and the
/// collision geoms are hidden on bodies that have a visual geom to draw instead.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GeomVisibility {
    /// Per geom group 0..=5 (MuJoCo's `mjNGROUP` is 6; a group outside 0..=5 counts as 5): shown or not.
    pub groups: [bool; 6],
    /// Draw collision geoms even on bodies that have a visual geom (default false).
    pub collision: bool,
}

impl Default for GeomVisibility {
    fn default() -> Self {
        Self {
            groups: [true; 6],
            collision: false,
        }
    }
}

impl GeomVisibility {
    /// Whether geom group `group` is shown.
    pub fn group_shown(&self, group: i32) -> bool {
        self.groups[group.clamp(0, 5) as usize]
    }
}

/// Each body's rigid group for [`DrawList`]'s collision rule: the nearest body at or above it that has a joint,
/// or the world (MuJoCo's `body_weldid`: a jointless body moves with its parent). So Baxter's head collision
/// spheres (jointless children of the static torso) give way to the torso's meshes; a static collision-only geom
/// of a scene that has static visual geoms is hidden too (shown with [`GeomVisibility::collision`]).
pub fn weld_roots(model: &Model) -> Vec<usize> {
    let mut root: Vec<usize> = (0..model.bodies.len()).collect();
    for b in 1..model.bodies.len() {
        let parent = model.bodies[b].parent;
        // bodies are topologically ordered: the parent's root is known
        if model.bodies[b].joints.is_empty() && parent < b {
            root[b] = root[parent];
        }
    }
    root
}

/// Whether a geom is visual only (MuJoCo convention): it collides with nothing (`contype = conaffinity = 0`).
pub fn is_visual(geom: &crate::model::Geom) -> bool {
    geom.contype == 0 && geom.conaffinity == 0
}

impl DrawList {
    /// Without meshes every non-mesh geom is drawn (for Baxter: the collision primitives) and mesh geoms are
    /// skipped. With meshes, [`DrawList::with_visibility`] at [`GeomVisibility::default`].
    pub fn new(model: &Model, meshes: Option<&[TriangleMesh]>) -> Self {
        Self::with_visibility(model, meshes, &GeomVisibility::default())
    }

    /// The drawn geoms. Without meshes every non-mesh geom (the collision primitives stand in) and `visibility` is
    /// not consulted. With meshes: mesh geoms that have data and primitives, each in a shown group, a collision
    /// geom only where `visibility.collision` or its rigid group ([`weld_roots`]) has no visual geom to draw (so
    /// Baxter's collision cylinders and head spheres and Menagerie's group-3 collision meshes give way to the
    /// visual meshes, while xArm7's links, each one geom that collides and is seen, stay), and planes (the
    /// floor) always. Geoms with alpha 0 are never drawn.
    pub fn with_visibility(model: &Model, meshes: Option<&[TriangleMesh]>, visibility: &GeomVisibility) -> Self {
        let has_mesh = |m: usize| meshes.and_then(|ms| ms.get(m)).is_some_and(|d| !d.indices.is_empty());
        let shape_of = |geom: &crate::model::Geom| -> Option<Shape> {
            Some(match geom.kind {
                GeomKind::Plane => Shape::Primitive(Primitive::Plane),
                GeomKind::Sphere | GeomKind::Ellipsoid => Shape::Primitive(Primitive::Sphere),
                GeomKind::Capsule => Shape::Primitive(Primitive::Capsule),
                GeomKind::Cylinder => Shape::Primitive(Primitive::Cylinder),
                GeomKind::Box => Shape::Primitive(Primitive::Box),
                GeomKind::Mesh => Shape::Mesh(geom.mesh?),
            })
        };
        let drawable = |g: usize, shape: Shape| match shape {
            Shape::Mesh(m) => has_mesh(m),
            Shape::Primitive(_) => geom_color(model, g)[3] > 0.0,
        };
        // rigid groups (weld roots) with a visual geom that will be drawn
        let root = weld_roots(model);
        let mut body_has_visual = vec![false; model.bodies.len()];
        if meshes.is_some() {
            for (g, geom) in model.geoms.iter().enumerate() {
                if let Some(shape) = shape_of(geom)
                    && is_visual(geom)
                    && shape != Shape::Primitive(Primitive::Plane)
                    && visibility.group_shown(geom.group)
                    && drawable(g, shape)
                    && let Some(b) = root.get(geom.body).and_then(|&r| body_has_visual.get_mut(r))
                {
                    *b = true;
                }
            }
        }
        let mut geoms: Vec<(usize, Shape)> = model
            .geoms
            .iter()
            .enumerate()
            .filter_map(|(g, geom)| {
                let shape = shape_of(geom)?;
                let keep = match (meshes.is_some(), shape) {
                    (false, Shape::Mesh(_)) => false,
                    (false, Shape::Primitive(_)) => true,
                    (true, Shape::Primitive(Primitive::Plane)) => true,
                    (true, _) => {
                        drawable(g, shape)
                            && visibility.group_shown(geom.group)
                            && (is_visual(geom)
                                || visibility.collision
                                || !root
                                    .get(geom.body)
                                    .and_then(|&r| body_has_visual.get(r))
                                    .copied()
                                    .unwrap_or(false))
                    }
                };
                keep.then_some((g, shape))
            })
            .filter(|&(g, _)| geom_color(model, g)[3] > 0.0)
            .collect();
        geoms.sort_by_key(|&(g, shape)| (geom_color(model, g)[3] < 1.0, shape, g));
        let primitive_fallback = meshes.is_none() && model.geoms.iter().any(|g| g.kind == GeomKind::Mesh);
        Self {
            geoms,
            primitive_fallback,
        }
    }

    /// Points of the drawn geoms in the world at `data`'s poses, planes left out (a floor is not the model): mesh
    /// geoms' vertices (`meshes`, as given to [`DrawList::new`]), primitives' bounding-box corners.
    pub fn world_points(&self, model: &Model, data: &Data, meshes: Option<&[TriangleMesh]>) -> Vec<[f32; 3]> {
        let mut out = Vec::new();
        for &(g, shape) in &self.geoms {
            let (p, r) = (&data.geom_xpos[g], &data.geom_xmat[g]);
            let mut add = |v: [f32; 3]| {
                let mut w = [0.0f32; 3];
                for (row, w) in w.iter_mut().enumerate() {
                    *w = p[row] as f32 + (0..3).map(|c| r[(row, c)] as f32 * v[c]).sum::<f32>();
                }
                out.push(w);
            };
            match shape {
                Shape::Primitive(Primitive::Plane) => {}
                Shape::Mesh(m) => {
                    if let Some(mesh) = meshes.and_then(|ms| ms.get(m)) {
                        mesh.positions.iter().for_each(|v| add(*v));
                    }
                }
                Shape::Primitive(_) => {
                    let s = geom_scale(model, g);
                    let (hx, hy, hz) = match model.geoms[g].kind {
                        GeomKind::Capsule => (s[0], s[1], s[2] + s[3]),
                        _ => (s[0], s[1], s[2]),
                    };
                    for corner in 0..8 {
                        let sx = if corner & 1 == 0 { -hx } else { hx };
                        let sy = if corner & 2 == 0 { -hy } else { hy };
                        let sz = if corner & 4 == 0 { -hz } else { hz };
                        add([sx, sy, sz]);
                    }
                }
            }
        }
        out
    }

    /// The drawn points of `model` at `data`'s `qpos` (the geom poses recomputed on a copy, so any state will do):
    /// what a camera that frames the model ([`OrbitCamera::framing`]) looks at, for `render --robot`, `render
    /// SCENARIO` and the app alike.
    pub fn model_points(model: &Model, data: &Data, meshes: Option<&[TriangleMesh]>) -> Vec<[f32; 3]> {
        let mut posed = data.clone();
        crate::dynamics::forward_kinematics(model, &mut posed);
        DrawList::new(model, meshes).world_points(model, &posed, meshes)
    }

    /// Axis-aligned world bounds `(min, max)` of [`DrawList::world_points`]; `None` when nothing but planes is
    /// drawn or a pose is not finite.
    pub fn world_bounds(
        &self,
        model: &Model,
        data: &Data,
        meshes: Option<&[TriangleMesh]>,
    ) -> Option<([f32; 3], [f32; 3])> {
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        let points = self.world_points(model, data, meshes);
        for w in &points {
            for k in 0..3 {
                lo[k] = lo[k].min(w[k]);
                hi[k] = hi[k].max(w[k]);
            }
        }
        let any = !points.is_empty();
        let finite = lo.iter().chain(&hi).all(|v| v.is_finite());
        (any && finite).then_some((lo, hi))
    }
}

/// The colour of a floor plane whose material is a texture with MuJoCo's white rgba (Menagerie's `groundplane`:
/// a builtin checker of rgb1 `0.2 0.3 0.4` and rgb2 `0.1 0.2 0.3`): the two checker colours' mean, since
/// textures are not drawn (the renderer's grid lines are drawn over it).
pub const TEXTURED_FLOOR_RGBA: [f32; 4] = [0.15, 0.25, 0.35, 1.0];

/// The colour of any other geom whose material is a texture with MuJoCo's white rgba (ALOHA's table): a
/// neutral mid grey, since textures are not drawn.
pub const TEXTURED_RGBA: [f32; 4] = [0.42, 0.4, 0.38, 1.0];

/// MuJoCo's material rgba when none is given.
pub const MUJOCO_DEFAULT_MATERIAL_RGBA: [f32; 4] = [1.0, 1.0, 1.0, 1.0];

/// A geom's colour: its rgba, or its material's when the geom's is MuJoCo's default (MuJoCo's rule: an rgba
/// other than the default overrides the material's); where that material is a texture left at the default
/// white, [`TEXTURED_FLOOR_RGBA`] for a plane (a floor) and [`TEXTURED_RGBA`] otherwise.
pub fn geom_color(model: &Model, g: usize) -> [f32; 4] {
    let geom = &model.geoms[g];
    match geom.material.and_then(|m| model.materials.get(m)) {
        Some(material) if geom.rgba == MUJOCO_DEFAULT_RGBA => {
            match (
                material.texture.is_some() && material.rgba == MUJOCO_DEFAULT_MATERIAL_RGBA,
                geom.kind,
            ) {
                (true, GeomKind::Plane) => TEXTURED_FLOOR_RGBA,
                (true, _) => TEXTURED_RGBA,
                (false, _) => material.rgba,
            }
        }
        _ => geom.rgba,
    }
}

/// The unit-mesh scale of a geom from its MuJoCo `size` (see [`super::tessellate`]); 1 for meshes (scaled when read).
pub fn geom_scale(model: &Model, g: usize) -> [f32; 4] {
    let geom = &model.geoms[g];
    let s = geom.size.map(|v| v as f32);
    match geom.kind {
        GeomKind::Sphere => [s[0], s[0], s[0], 0.0],
        GeomKind::Capsule => [s[0], s[0], s[0], s[1]],
        GeomKind::Cylinder => [s[0], s[0], s[1], 0.0],
        GeomKind::Box | GeomKind::Ellipsoid => [s[0], s[1], s[2], 0.0],
        // MuJoCo: a plane's size 0 means infinite; draw it large.
        GeomKind::Plane => {
            let half = |v: f32| if v > 0.0 { v } else { 20.0 };
            [half(s[0]), half(s[1]), 1.0, 0.0]
        }
        // The mesh's vertices are scaled when it is read (`<mesh scale>`, see `crate::meshes`), in the geom frame:
        // the instance does not scale them again.
        GeomKind::Mesh => [1.0, 1.0, 1.0, 0.0],
    }
}

/// The renderer's highlight without a material: strength 0.35 (the ambient's w), Blinn-Phong exponent 48.
pub const DEFAULT_SPECULAR: (f32, f32) = (0.35, 48.0);

/// A geom's highlight `(strength, Blinn-Phong exponent)`: [`DEFAULT_SPECULAR`] without a material, else its
/// material's MuJoCo `specular` × 0.7 (so MuJoCo's default 0.5 is the renderer's 0.35) and `shininess` × 128
/// (MuJoCo's OpenGL exponent, `engine_vis`/`render_gl3`: `shininess * 128`), at least 1. Roughly MuJoCo's look.
pub fn geom_specular(model: &Model, g: usize) -> (f32, f32) {
    match model.geoms[g].material.and_then(|m| model.materials.get(m)) {
        None => DEFAULT_SPECULAR,
        Some(m) => (0.7 * m.specular, (128.0 * m.shininess).max(1.0)),
    }
}

/// Instances of the draw list at the current geom poses (`data.geom_xpos`, `data.geom_xmat`), each geom's colour
/// tinted by its body's entry in `limit_tint` (0..1, see [`overlay::limit_proximity`]; empty: no tint).
pub fn instances(model: &Model, data: &Data, list: &DrawList, limit_tint: &[f32], out: &mut Vec<Instance>) {
    out.clear();
    for &(g, shape) in &list.geoms {
        let (p, r) = (&data.geom_xpos[g], &data.geom_xmat[g]);
        let mut m = [[0.0f32; 4]; 4];
        for c in 0..3 {
            for row in 0..3 {
                m[c][row] = r[(row, c)] as f32;
            }
        }
        m[3] = [p.x as f32, p.y as f32, p.z as f32, 1.0];
        let grid = matches!(shape, Shape::Primitive(Primitive::Plane));
        // A diverged state may hold NaN or infinite poses: such a geom collapses to nothing instead of smearing.
        let finite = m.iter().flatten().all(|v| v.is_finite());
        out.push(Instance {
            model: if finite { m } else { [[0.0; 4]; 4] },
            scale: if finite { geom_scale(model, g) } else { [0.0; 4] },
            color: overlay::tint(
                geom_color(model, g),
                limit_tint.get(model.geoms[g].body).copied().unwrap_or(0.0),
            ),
            params: {
                let (strength, exponent) = geom_specular(model, g);
                [
                    if grid { 1.0 } else { 0.0 },
                    if matches!(shape, Shape::Mesh(_)) { 1.0 } else { 0.0 },
                    strength,
                    exponent,
                ]
            },
        });
    }
}

struct GpuMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    count: u32,
}

/// The ghost's colour (a second, comparison run drawn over the first): pale blue, translucent.
pub const GHOST_RGBA: [f32; 4] = [0.3, 0.62, 1.0, 0.5];

/// One draw call: a run of instances sharing a shape and a transparency.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Batch {
    shape: Shape,
    transparent: bool,
    instances: std::ops::Range<u32>,
}

/// Everything on the GPU needed to draw one model.
pub struct SceneRenderer {
    opaque: wgpu::RenderPipeline,
    transparent: wgpu::RenderPipeline,
    globals: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    primitives: Vec<(Primitive, GpuMesh)>,
    meshes: Vec<(usize, GpuMesh)>,
    instance_buffer: wgpu::Buffer,
    /// The ghost's instances (same draw list, [`GHOST_RGBA`], solid geoms only), drawn when `ghost_shown`.
    ghost_buffer: wgpu::Buffer,
    ghost_scratch: Vec<Instance>,
    ghost_shown: bool,
    list: DrawList,
    batches: Vec<Batch>,
    scratch: Vec<Instance>,
    overlays: OverlayPipelines,
    limit_tint: Vec<f32>,
    /// Tint links whose joint is near a limit (on by default).
    pub tint_limits: bool,
    pub color_format: wgpu::TextureFormat,
    pub sample_count: u32,
}

fn upload(device: &wgpu::Device, mesh: &UnitMesh, label: &str) -> GpuMesh {
    GpuMesh {
        vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: bytemuck::cast_slice(&mesh.vertices),
            usage: wgpu::BufferUsages::VERTEX,
        }),
        indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: bytemuck::cast_slice(&mesh.indices),
            usage: wgpu::BufferUsages::INDEX,
        }),
        count: mesh.indices.len() as u32,
    }
}

impl SceneRenderer {
    pub fn new(
        device: &wgpu::Device,
        model: &Model,
        meshes: Option<&[TriangleMesh]>,
        color_format: wgpu::TextureFormat,
        sample_count: u32,
    ) -> Result<Self, RenderError> {
        Self::with_visibility(
            device,
            model,
            meshes,
            color_format,
            sample_count,
            &GeomVisibility::default(),
        )
    }

    /// [`SceneRenderer::new`] drawing [`DrawList::with_visibility`]'s geoms (geom groups, collision geoms).
    pub fn with_visibility(
        device: &wgpu::Device,
        model: &Model,
        meshes: Option<&[TriangleMesh]>,
        color_format: wgpu::TextureFormat,
        sample_count: u32,
        visibility: &GeomVisibility,
    ) -> Result<Self, RenderError> {
        let list = DrawList::with_visibility(model, meshes, visibility);
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("scene.wgsl"),
            source: wgpu::ShaderSource::Wgsl(shader_source(include_str!("../../shaders/scene.wgsl")).into()),
        });
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("globals"),
            size: std::mem::size_of::<Globals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("globals"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("globals"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: globals.as_entire_binding(),
            }],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("scene"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let vertex_attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32];
        let instance_attrs = wgpu::vertex_attr_array![
            3 => Float32x4, 4 => Float32x4, 5 => Float32x4, 6 => Float32x4, 7 => Float32x4, 8 => Float32x4, 9 => Float32x4
        ];
        let buffers = [
            Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<Vertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &vertex_attrs,
            }),
            Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<Instance>() as u64,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &instance_attrs,
            }),
        ];
        let encode_constants = [("encode_srgb", encode_srgb(color_format))];
        let pipeline = |transparent: bool| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(if transparent {
                    "scene transparent"
                } else {
                    "scene opaque"
                }),
                layout: Some(&pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &shader,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &buffers,
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    front_face: wgpu::FrontFace::Ccw,
                    // Opaque geoms are closed, counter-clockwise from outside (the STL loader and the tessellation make
                    // sure), so back faces are culled: on a CPU rasteriser with 4× MSAA that halves the frame (141 →
                    // 80 ms for Baxter's meshes at 1280×720 on lavapipe). The ground plane is one-sided, as seen from
                    // above. Translucent geoms keep both sides; the shader lights both sides either way.
                    cull_mode: if transparent { None } else { Some(wgpu::Face::Back) },
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(!transparent),
                    depth_compare: Some(wgpu::CompareFunction::Less),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: wgpu::MultisampleState {
                    count: sample_count,
                    ..Default::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some("fs_main"),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants: &encode_constants,
                        ..Default::default()
                    },
                    targets: &[Some(wgpu::ColorTargetState {
                        format: color_format,
                        blend: transparent.then_some(wgpu::BlendState::ALPHA_BLENDING),
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let (opaque, transparent) = (pipeline(false), pipeline(true));
        let overlays = OverlayPipelines::new(device, &layout, color_format, DEPTH_FORMAT, sample_count);

        let mut shapes: Vec<Shape> = list.geoms.iter().map(|&(_, s)| s).collect();
        shapes.sort();
        shapes.dedup();
        let mut primitives = Vec::new();
        let mut gpu_meshes = Vec::new();
        for shape in shapes {
            match shape {
                Shape::Primitive(p) => primitives.push((p, upload(device, &unit_mesh(p), "primitive"))),
                Shape::Mesh(m) => {
                    if let Some(data) = meshes.and_then(|ms| ms.get(m)) {
                        gpu_meshes.push((m, upload(device, &UnitMesh::welded_from_mesh_data(data), "mesh")));
                    }
                }
            }
        }
        let mut batches: Vec<Batch> = Vec::new();
        for (i, &(g, shape)) in list.geoms.iter().enumerate() {
            let transparent = geom_color(model, g)[3] < 1.0;
            match batches.last_mut() {
                Some(b) if b.shape == shape && b.transparent == transparent => b.instances.end = i as u32 + 1,
                _ => batches.push(Batch {
                    shape,
                    transparent,
                    instances: i as u32..i as u32 + 1,
                }),
            }
        }
        let instance_buffer_of = |label| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: (list.geoms.len().max(1) * std::mem::size_of::<Instance>()) as u64,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let (instance_buffer, ghost_buffer) = (instance_buffer_of("instances"), instance_buffer_of("ghost instances"));
        Ok(Self {
            opaque,
            transparent,
            globals,
            bind_group,
            primitives,
            meshes: gpu_meshes,
            instance_buffer,
            ghost_buffer,
            ghost_scratch: Vec::with_capacity(list.geoms.len()),
            ghost_shown: false,
            scratch: Vec::with_capacity(list.geoms.len()),
            overlays,
            limit_tint: Vec::with_capacity(model.bodies.len()),
            tint_limits: true,
            list,
            batches,
            color_format,
            sample_count,
        })
    }

    pub fn draw_list(&self) -> &DrawList {
        &self.list
    }

    /// True when the model's mesh geoms are skipped and its primitive geoms drawn instead.
    pub fn primitive_fallback(&self) -> bool {
        self.list.primitive_fallback
    }

    /// Upload this frame's camera and geom poses (call after `geom_kinematics`) for a viewport of `viewport_px`.
    pub fn update(
        &mut self,
        queue: &wgpu::Queue,
        model: &Model,
        data: &Data,
        camera: &OrbitCamera,
        viewport_px: (u32, u32),
    ) {
        queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&Globals::new(camera, viewport_px)));
        if self.tint_limits {
            overlay::limit_proximity(model, &data.qpos, &mut self.limit_tint);
        } else {
            self.limit_tint.clear();
        }
        instances(model, data, &self.list, &self.limit_tint, &mut self.scratch);
        if !self.scratch.is_empty() {
            queue.write_buffer(&self.instance_buffer, 0, bytemuck::cast_slice(&self.scratch));
        }
    }

    /// Upload a ghost's geom poses (a second run of the same model, after its kinematics), or hide the ghost
    /// (`None`). It is drawn after the scene in [`GHOST_RGBA`], depth-tested against it without writing depth, so
    /// it shows where it differs from the scene and vanishes where the two coincide. A non-finite ghost is hidden.
    pub fn update_ghost(&mut self, queue: &wgpu::Queue, model: &Model, data: Option<&Data>) {
        self.ghost_shown = false;
        let Some(data) = data else { return };
        instances(model, data, &self.list, &[], &mut self.ghost_scratch);
        for (instance, &(g, shape)) in self.ghost_scratch.iter_mut().zip(&self.list.geoms) {
            // the solid parts only: not the ground, not the scene's own translucent geoms (they write no depth,
            // so a coincident ghost copy would show over them)
            if shape == Shape::Primitive(Primitive::Plane) || geom_color(model, g)[3] < 1.0 {
                instance.scale = [0.0; 4];
            }
            instance.color = GHOST_RGBA;
        }
        let finite = data.geom_xpos.iter().all(|p| p.iter().all(|x| x.is_finite()))
            && data.geom_xmat.iter().all(|m| m.iter().all(|x| x.is_finite()));
        if finite && !self.ghost_scratch.is_empty() {
            queue.write_buffer(&self.ghost_buffer, 0, bytemuck::cast_slice(&self.ghost_scratch));
            self.ghost_shown = true;
        }
    }

    /// Upload this frame's overlays (an empty set draws none); buffers grow only when a frame needs more.
    pub fn set_overlays(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, overlays: &Overlays) {
        self.overlays.upload(device, queue, overlays);
    }

    /// One render pass of the scene into `color` (resolved into `resolve` when multisampled) with `depth`, cleared to
    /// [`clear_color`] of the renderer's format; `draw_geoms` false only clears (a frame with nothing valid to show).
    pub fn encode_pass(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        color: &wgpu::TextureView,
        resolve: Option<&wgpu::TextureView>,
        depth: &wgpu::TextureView,
        draw_geoms: bool,
    ) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("scene"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: color,
                depth_slice: None,
                resolve_target: resolve,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(clear_color(self.color_format)),
                    store: if resolve.is_some() {
                        wgpu::StoreOp::Discard
                    } else {
                        wgpu::StoreOp::Store
                    },
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        if draw_geoms {
            self.draw(&mut pass);
        }
    }

    /// Draw every geom: opaque runs first, then the translucent ones without depth writes, then the ghost (all
    /// translucent), then the overlays.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_bind_group(0, &self.bind_group, &[]);
        self.draw_batches(pass, &self.instance_buffer, false);
        if self.ghost_shown {
            self.draw_batches(pass, &self.ghost_buffer, true);
        }
        self.overlays.draw(pass);
    }

    /// Every batch with `instances`; `all_transparent` draws them all with the translucent pipeline.
    fn draw_batches(&self, pass: &mut wgpu::RenderPass<'_>, instances: &wgpu::Buffer, all_transparent: bool) {
        pass.set_vertex_buffer(1, instances.slice(..));
        for batch in &self.batches {
            let mesh = match batch.shape {
                Shape::Primitive(p) => self.primitives.iter().find(|(k, _)| *k == p).map(|(_, m)| m),
                Shape::Mesh(i) => self.meshes.iter().find(|(k, _)| *k == i).map(|(_, m)| m),
            };
            let Some(mesh) = mesh else { continue };
            pass.set_pipeline(if batch.transparent || all_transparent {
                &self.transparent
            } else {
                &self.opaque
            });
            pass.set_vertex_buffer(0, mesh.vertices.slice(..));
            pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..mesh.count, 0, batch.instances.clone());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mjcf::{LoadOptions, load_str};
    use crate::scenario::BAXTER_XML;

    fn baxter() -> Model {
        load_str(
            BAXTER_XML,
            "baxter.xml",
            std::path::Path::new("assets/baxter"),
            &LoadOptions::default(),
        )
        .unwrap()
        .model
    }

    #[test]
    fn without_meshes_the_primitives_stand_in_and_mesh_geoms_are_skipped() {
        let model = baxter();
        let list = DrawList::new(&model, None);
        assert!(list.primitive_fallback);
        assert!(
            list.geoms
                .iter()
                .all(|&(g, s)| model.geoms[g].kind != GeomKind::Mesh && matches!(s, Shape::Primitive(_)))
        );
        let ground = model
            .geoms
            .iter()
            .position(|g| g.name.as_deref() == Some("ground"))
            .unwrap();
        assert!(list.geoms.contains(&(ground, Shape::Primitive(Primitive::Plane))));
        // Opaque runs first: the translucent head spheres come last.
        let first_translucent = list
            .geoms
            .iter()
            .position(|&(g, _)| geom_color(&model, g)[3] < 1.0)
            .unwrap();
        assert!(
            list.geoms[first_translucent..]
                .iter()
                .all(|&(g, _)| geom_color(&model, g)[3] < 1.0)
        );
        let drawn = model.geoms.iter().filter(|g| g.kind != GeomKind::Mesh).count();
        assert_eq!(list.geoms.len(), drawn);
    }

    #[test]
    fn with_meshes_the_visual_set_is_drawn() {
        let model = baxter();
        let cube = TriangleMesh {
            positions: vec![[0.0; 3]; 3],
            normals: vec![[0.0, 0.0, 1.0]; 3],
            indices: vec![0, 1, 2],
        };
        let meshes = vec![cube; model.meshes.len()];
        let list = DrawList::new(&model, Some(&meshes));
        assert!(!list.primitive_fallback);
        let visual_bodies: Vec<usize> = list
            .geoms
            .iter()
            .map(|&(g, _)| &model.geoms[g])
            .filter(|g| is_visual(g))
            .map(|g| g.body)
            .collect();
        for &(g, shape) in &list.geoms {
            let geom = &model.geoms[g];
            // visual geoms, the floor, and collision geoms only on bodies without a visual one
            assert!(
                is_visual(geom) || geom.kind == GeomKind::Plane || !visual_bodies.contains(&geom.body),
                "{geom:?}"
            );
            assert_eq!(matches!(shape, Shape::Mesh(_)), geom.kind == GeomKind::Mesh);
        }
        // Baxter's collision cylinders on the arm links give way to the link meshes
        let upper_elbow = model
            .geoms
            .iter()
            .position(|g| g.name.as_deref() == Some("right_upper_elbow_visual"))
            .unwrap();
        assert!(list.geoms.iter().all(|&(g, _)| g != upper_elbow));
        let shown = DrawList::with_visibility(
            &model,
            Some(&meshes),
            &GeomVisibility {
                collision: true,
                ..GeomVisibility::default()
            },
        );
        assert!(shown.geoms.iter().any(|&(g, _)| g == upper_elbow), "switchable");
        let no_group_1 = DrawList::with_visibility(
            &model,
            Some(&meshes),
            &GeomVisibility {
                groups: [true, false, true, true, true, true],
                ..GeomVisibility::default()
            },
        );
        assert!(
            no_group_1
                .geoms
                .iter()
                .all(|&(g, _)| model.geoms[g].group != 1 || model.geoms[g].kind == GeomKind::Plane)
        );
        // the head's collision spheres (a jointless child of the head) and the hand cylinders give way too
        for &(g, _) in &list.geoms {
            let geom = &model.geoms[g];
            assert!(is_visual(geom) || geom.kind == GeomKind::Plane, "{g}: {geom:?}");
        }
    }

    #[test]
    fn a_plain_target_gets_the_clear_colour_srgb_encoded() {
        assert_eq!(clear_color(wgpu::TextureFormat::Rgba8UnormSrgb), CLEAR_COLOR);
        let c = clear_color(wgpu::TextureFormat::Rgba8Unorm);
        // 0.045, 0.055, 0.07 linear are the bytes 60, 66, 75 of the off-screen PNGs' background
        for (v, byte) in [(c.r, 60.0), (c.g, 66.0), (c.b, 75.0)] {
            assert!((v * 255.0 - byte).abs() < 0.6, "{v} vs {byte}/255");
        }
        assert_eq!(encode_srgb(wgpu::TextureFormat::Rgba8Unorm), 1.0);
        assert_eq!(encode_srgb(wgpu::TextureFormat::Bgra8UnormSrgb), 0.0);
    }

    #[test]
    fn non_finite_poses_collapse_and_limit_tints_apply_per_body() {
        let model = baxter();
        let mut data = Data::new(&model);
        crate::dynamics::forward_kinematics(&model, &mut data);
        let list = DrawList::new(&model, None);
        let (g, _) = list.geoms[0];
        data.geom_xpos[g].x = f64::NAN;
        let mut tints = vec![0.0; model.bodies.len()];
        let (g1, _) = list.geoms[1];
        tints[model.geoms[g1].body] = 1.0;
        let mut out = Vec::new();
        instances(&model, &data, &list, &tints, &mut out);
        assert_eq!(out.len(), list.geoms.len());
        assert_eq!(out[0].scale, [0.0; 4], "a NaN pose draws nothing");
        assert!(out.iter().all(|i| i.model.iter().flatten().all(|v| v.is_finite())));
        assert_eq!(out[1].color, overlay::tint(geom_color(&model, g1), 1.0));
    }

    #[test]
    fn scale_follows_mujoco_size_and_material_colours_replace_the_default() {
        let mut model = baxter();
        let kinds = |k: GeomKind| model.geoms.iter().position(|g| g.kind == k).unwrap();
        let capsule = kinds(GeomKind::Capsule);
        let s = model.geoms[capsule].size.map(|v| v as f32);
        assert_eq!(geom_scale(&model, capsule), [s[0], s[0], s[0], s[1]]);
        let cylinder = kinds(GeomKind::Cylinder);
        let s = model.geoms[cylinder].size.map(|v| v as f32);
        assert_eq!(geom_scale(&model, cylinder), [s[0], s[0], s[1], 0.0]);
        let bx = kinds(GeomKind::Box);
        let s = model.geoms[bx].size.map(|v| v as f32);
        assert_eq!(geom_scale(&model, bx), [s[0], s[1], s[2], 0.0]);
        let plane = kinds(GeomKind::Plane);
        assert_eq!(geom_scale(&model, plane), [4.0, 4.0, 1.0, 0.0]);

        model.materials.push(crate::model::Material {
            name: "blue".into(),
            rgba: [0.0, 0.0, 1.0, 1.0],
            specular: 0.5,
            shininess: 0.5,
            texture: None,
        });
        let m = model.materials.len() - 1;
        model.geoms[bx].material = Some(m);
        let own = model.geoms[bx].rgba;
        assert_eq!(geom_color(&model, bx), own, "an explicit rgba wins over the material");
        model.geoms[bx].rgba = MUJOCO_DEFAULT_RGBA;
        assert_eq!(geom_color(&model, bx), [0.0, 0.0, 1.0, 1.0]);
    }
}

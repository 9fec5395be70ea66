// The uniforms every Impedance Lab shader reads, as `Globals` in src/render/scene.rs; prepended to each shader's
// source by `render::scene::shader_source`.

struct Globals {
    view_proj: mat4x4<f32>,
    eye: vec4<f32>,
    // xyz: unit direction towards the light; w: intensity.
    key_light: vec4<f32>,
    fill_light: vec4<f32>,
    // rgb: ambient colour (linear); w: specular strength.
    ambient: vec4<f32>,
    // x: minor spacing (m), y: major every N minor lines, z: fade start (m from the eye), w: fade end.
    grid: vec4<f32>,
    // xy: viewport size (pixels).
    viewport: vec4<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;

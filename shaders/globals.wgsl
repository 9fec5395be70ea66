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

// 1 when the colour target is not sRGB (e.g. the app's view texture, which egui samples as gamma-encoded
// bytes): the fragment shaders then encode their linear result themselves. Set per pipeline from its format.
override encode_srgb: f32 = 0.0;

fn output_color(linear: vec4<f32>) -> vec4<f32> {
    if (encode_srgb > 0.5) {
        let c = clamp(linear.rgb, vec3<f32>(0.0), vec3<f32>(1.0));
        let lo = c * 12.92;
        let hi = 1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055;
        return vec4<f32>(select(hi, lo, c <= vec3<f32>(0.0031308)), linear.a);
    }
    return linear;
}

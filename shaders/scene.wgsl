// Impedance Lab scene shader: instanced unit primitives (and caller meshes), Blinn-Phong with a key and a fill
// directional light plus ambient, and an anti-aliased grid on planes. Colours arrive as authored (sRGB-like
// rgba); lighting is done in linear space and the sRGB target encodes the result.


struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) cap: f32,
};

struct InstanceIn {
    @location(3) model_0: vec4<f32>,
    @location(4) model_1: vec4<f32>,
    @location(5) model_2: vec4<f32>,
    @location(6) model_3: vec4<f32>,
    // xyz: per-axis scale; w: capsule half-length.
    @location(7) scale: vec4<f32>,
    @location(8) color: vec4<f32>,
    // x: 1 draws the ground grid; y: 1 shades flat, each triangle's normal from screen-space derivatives
    // (meshes, whose corners are welded so shared vertices carry no single normal); z: highlight strength,
    // w: Blinn-Phong exponent (the material's specular and shininess, see scene.rs `geom_specular`).
    @location(9) params: vec4<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
    // x: grid, y: flat shading, z: highlight strength, w: highlight exponent.
    @location(3) flags: vec4<f32>,
};

@vertex
fn vs_main(v: VertexIn, inst: InstanceIn) -> VertexOut {
    let model = mat4x4<f32>(inst.model_0, inst.model_1, inst.model_2, inst.model_3);
    let local = v.position * inst.scale.xyz + vec3<f32>(0.0, 0.0, v.cap * inst.scale.w);
    let world = model * vec4<f32>(local, 1.0);
    // Inverse transpose of diag(scale) then the rotation (model has no shear).
    let n_local = v.normal / inst.scale.xyz;
    let n_world = (model * vec4<f32>(n_local, 0.0)).xyz;
    var out: VertexOut;
    out.clip = globals.view_proj * world;
    out.world = world.xyz;
    out.normal = normalize(n_world);
    out.color = vec4<f32>(pow(inst.color.rgb, vec3<f32>(2.2)), inst.color.a);
    out.flags = inst.params;
    return out;
}

// Coverage of grid lines one pixel wide at integer `coord`; faded out where cells shrink below ~3 pixels
// (grazing angles, far away), which would otherwise alias into moiré.
fn grid_lines(coord: vec2<f32>) -> f32 {
    let w = max(fwidth(coord), vec2<f32>(1e-6));
    let d = abs(fract(coord - 0.5) - 0.5) / w;
    let line = 1.0 - min(min(d.x, d.y), 1.0);
    return line * (1.0 - smoothstep(0.15, 0.45, max(w.x, w.y)));
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    // Derivatives in uniform control flow: computed for every fragment, used only on the ground / meshes.
    let minor = grid_lines(in.world.xy / globals.grid.x);
    let major = grid_lines(in.world.xy / (globals.grid.x * globals.grid.y));

    let flat_n = cross(dpdx(in.world), dpdy(in.world));
    var n = normalize(in.normal);
    if (in.flags.y > 0.5 && dot(flat_n, flat_n) > 1e-20) {
        n = normalize(flat_n);
    }
    let to_eye = normalize(globals.eye.xyz - in.world);
    if (dot(n, to_eye) < 0.0) {
        n = -n; // two-sided: the inside of a cut-away or a plane seen from below
    }
    var base = in.color.rgb;
    if (in.flags.x > 0.5) {
        let dist = length(globals.eye.xyz - in.world);
        let fade = 1.0 - smoothstep(globals.grid.z, globals.grid.w, dist);
        let line = max(0.45 * minor, 0.9 * major) * fade;
        base = mix(base, base * 0.35, line);
    }
    var light = globals.ambient.rgb;
    var spec = 0.0;
    for (var i = 0; i < 2; i++) {
        var l = globals.key_light;
        if (i == 1) {
            l = globals.fill_light;
        }
        let diffuse = max(dot(n, l.xyz), 0.0);
        light += vec3<f32>(diffuse * l.w);
        let h = normalize(l.xyz + to_eye);
        spec += pow(max(dot(n, h), 0.0), in.flags.w) * l.w * select(0.0, 1.0, diffuse > 0.0);
    }
    let rgb = base * light + vec3<f32>(in.flags.z * spec);
    return output_color(vec4<f32>(rgb, in.color.a));
}

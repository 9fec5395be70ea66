// Impedance Lab overlays: points (screen-facing discs shaded as spheres) and line segments of constant pixel
// width, expanded from one instance each into a six-vertex quad. Each is drawn twice: where visible
// (depth LessEqual) at full opacity, and where hidden behind geometry (depth Greater) at `hidden_alpha`.


override hidden_alpha: f32 = 1.0;

// Quad corners: x along the segment (0 = start, 1 = end) or the disc, y across it (−1..1).
fn corner(i: u32) -> vec2<f32> {
    var c = array<vec2<f32>, 6>(
        vec2<f32>(0.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(0.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(0.0, 1.0),
    );
    return c[i];
}

fn srgb_to_linear(c: vec4<f32>) -> vec4<f32> {
    return vec4<f32>(pow(c.rgb, vec3<f32>(2.2)), c.a);
}

struct PointIn {
    // xyz: centre (world); w: radius (pixels).
    @location(0) center: vec4<f32>,
    @location(1) color: vec4<f32>,
};

struct PointOut {
    @builtin(position) clip: vec4<f32>,
    // Offset from the centre in pixels.
    @location(0) offset_px: vec2<f32>,
    @location(1) radius_px: f32,
    @location(2) color: vec4<f32>,
};

@vertex
fn vs_point(@builtin(vertex_index) vi: u32, p: PointIn) -> PointOut {
    let c = corner(vi);
    let half = p.center.w + 1.0; // one pixel of room for the anti-aliased rim
    let offset_px = vec2<f32>(c.x * 2.0 - 1.0, c.y) * half;
    var clip = globals.view_proj * vec4<f32>(p.center.xyz, 1.0);
    var out: PointOut;
    if (clip.w <= 1e-4) {
        clip = vec4<f32>(2.0, 2.0, 2.0, 1.0); // behind the eye: outside the clip volume
    }
    out.clip = clip + vec4<f32>(offset_px / (0.5 * globals.viewport.xy) * clip.w, 0.0, 0.0);
    out.offset_px = offset_px;
    out.radius_px = p.center.w;
    out.color = srgb_to_linear(p.color);
    return out;
}

@fragment
fn fs_point(in: PointOut) -> @location(0) vec4<f32> {
    let d = length(in.offset_px);
    let coverage = clamp(in.radius_px + 0.5 - d, 0.0, 1.0);
    if (coverage <= 0.0) {
        discard;
    }
    // A sphere lit from the upper left, with a dark rim so it reads on light and dark links alike.
    let uv = in.offset_px / max(in.radius_px, 1.0);
    let nz = sqrt(max(1.0 - dot(uv, uv), 0.0));
    let n = vec3<f32>(uv.x, -uv.y, nz);
    let shade = 0.45 + 0.55 * max(dot(n, normalize(vec3<f32>(-0.4, 0.5, 0.8))), 0.0);
    let rim = smoothstep(in.radius_px - 1.8, in.radius_px - 0.6, d);
    let rgb = mix(in.color.rgb * shade, vec3<f32>(0.02), rim * 0.85);
    return output_color(vec4<f32>(rgb, in.color.a * coverage * hidden_alpha));
}

struct SegmentIn {
    // xyz: start (world); w: width (pixels).
    @location(0) a: vec4<f32>,
    @location(1) b: vec4<f32>,
    @location(2) color_a: vec4<f32>,
    @location(3) color_b: vec4<f32>,
};

struct SegmentOut {
    @builtin(position) clip: vec4<f32>,
    // Signed distance from the centre line (pixels), and the half width.
    @location(0) across_px: f32,
    @location(1) half_width_px: f32,
    @location(2) color: vec4<f32>,
};

@vertex
fn vs_segment(@builtin(vertex_index) vi: u32, s: SegmentIn) -> SegmentOut {
    let c = corner(vi);
    var pa = globals.view_proj * vec4<f32>(s.a.xyz, 1.0);
    var pb = globals.view_proj * vec4<f32>(s.b.xyz, 1.0);
    // Clip against a plane just in front of the eye so an end behind the camera does not flip the line.
    let eps = 1e-4;
    var out: SegmentOut;
    if (pa.w < eps && pb.w < eps) {
        out.clip = vec4<f32>(2.0, 2.0, 2.0, 1.0);
        return out;
    }
    if (pa.w < eps) {
        pa = mix(pa, pb, (eps - pa.w) / (pb.w - pa.w));
    }
    if (pb.w < eps) {
        pb = mix(pb, pa, (eps - pb.w) / (pa.w - pb.w));
    }
    let half_px = 0.5 * globals.viewport.xy;
    let sa = pa.xy / pa.w * half_px;
    let sb = pb.xy / pb.w * half_px;
    var dir = sb - sa;
    if (length(dir) < 1e-6) {
        dir = vec2<f32>(1.0, 0.0);
    }
    dir = normalize(dir);
    let normal = vec2<f32>(-dir.y, dir.x);
    let half_width = 0.5 * s.a.w;
    let reach = half_width + 1.0; // room for the anti-aliased edge
    let p = mix(pa, pb, c.x);
    // Extend both ends by half a width so joined segments of a polyline leave no gaps.
    let offset_px = normal * c.y * reach + dir * (c.x * 2.0 - 1.0) * half_width;
    out.clip = p + vec4<f32>(offset_px / half_px * p.w, 0.0, 0.0);
    out.across_px = c.y * reach;
    out.half_width_px = half_width;
    out.color = srgb_to_linear(mix(s.color_a, s.color_b, c.x));
    return out;
}

@fragment
fn fs_segment(in: SegmentOut) -> @location(0) vec4<f32> {
    let coverage = clamp(in.half_width_px + 0.5 - abs(in.across_px), 0.0, 1.0);
    return output_color(vec4<f32>(in.color.rgb, in.color.a * coverage * hidden_alpha));
}

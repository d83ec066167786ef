// tetherquad scene shader: instanced lit meshes and coloured lines.
// Colours arrive in sRGB; lighting is done in linear space, and the result
// is encoded back to sRGB when the target is a non-sRGB (egui-friendly)
// format (globals.params.x = 1).

struct Globals {
    view_proj: mat4x4<f32>,
    inv_view_proj: mat4x4<f32>,
    // xyz: direction *towards* the light (world), w unused.
    light_dir: vec4<f32>,
    // xyz: the eye; w: the focal length in pixels.
    camera_pos: vec4<f32>,
    // x: encode to sRGB in the shader; y: ambient level; zw: viewport, px.
    params: vec4<f32>,
    // xyz: world up; w: the ground's half size (0: no ground).
    up: vec4<f32>,
    // xyz: the ground's first axis; w: the grid spacing.
    ground_u: vec4<f32>,
    // xyz: its second axis; w: the shadow factor (linear light).
    ground_w: vec4<f32>,
    // xy: the grid's shift along the two axes (a moving ground station).
    shift: vec4<f32>,
    // Colours in linear light (converted once, on the CPU).
    sky_top: vec4<f32>,
    horizon: vec4<f32>,
    ground: vec4<f32>,
    grid: vec4<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;

fn to_linear(c: vec3<f32>) -> vec3<f32> {
    let lo = c / 12.92;
    let hi = pow((c + vec3(0.055)) / 1.055, vec3(2.4));
    return select(hi, lo, c <= vec3(0.04045));
}

fn to_srgb(c: vec3<f32>) -> vec3<f32> {
    let x = clamp(c, vec3(0.0), vec3(1.0));
    let lo = x * 12.92;
    let hi = 1.055 * pow(x, vec3(1.0 / 2.4)) - vec3(0.055);
    return select(hi, lo, x <= vec3(0.0031308));
}

fn encode(c: vec3<f32>) -> vec3<f32> {
    if (globals.params.x > 0.5) {
        return to_srgb(c);
    }
    return c;
}

struct MeshIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

struct Instance {
    @location(2) m0: vec4<f32>,
    @location(3) m1: vec4<f32>,
    @location(4) m2: vec4<f32>,
    @location(5) m3: vec4<f32>,
    @location(6) color: vec4<f32>,
};

struct MeshOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
    @location(1) color: vec4<f32>,
    @location(2) world: vec3<f32>,
};

@vertex
fn vs_mesh(v: MeshIn, i: Instance) -> MeshOut {
    let m = mat4x4<f32>(i.m0, i.m1, i.m2, i.m3);
    let world = m * vec4<f32>(v.position, 1.0);
    // The cofactor matrix maps normals correctly under non-uniform scale.
    let a = i.m0.xyz;
    let b = i.m1.xyz;
    let c = i.m2.xyz;
    let cof = mat3x3<f32>(cross(b, c), cross(c, a), cross(a, b));
    var out: MeshOut;
    out.clip = globals.view_proj * world;
    out.normal = cof * v.normal;
    // Linear light from here on: once per vertex, not per pixel.
    out.color = vec4<f32>(to_linear(i.color.rgb), i.color.a);
    out.world = world.xyz;
    return out;
}

@fragment
fn fs_mesh(in: MeshOut) -> @location(0) vec4<f32> {
    var n = normalize(in.normal);
    let to_eye = normalize(globals.camera_pos.xyz - in.world);
    // Two-sided: thin discs are seen from both sides.
    if (dot(n, to_eye) < 0.0) {
        n = -n;
    }
    let l = normalize(globals.light_dir.xyz);
    let base = in.color.rgb;
    let diffuse = max(dot(n, l), 0.0);
    let h = normalize(l + to_eye);
    let spec = pow(max(dot(n, h), 0.0), 40.0) * 0.25;
    let ambient = globals.params.y;
    let lit = base * (ambient + (1.0 - ambient) * diffuse) + vec3(spec);
    return vec4<f32>(encode(lit), in.color.a);
}

// ---- The ground, the sky and the shadows --------------------------------

// The ground's colour (linear) at a point `p` of its plane: its own colour,
// darker away from the origin, fading into the horizon's. The same formula
// as `draw_data::ground_color`, which colours the ground's mesh.
fn ground_color(p: vec3<f32>) -> vec3<f32> {
    let half = globals.up.w;
    let r = length(p - globals.up.xyz * dot(p, globals.up.xyz));
    let base = globals.ground.rgb * (1.0 - 0.35 * smoothstep(0.0, 2.0 * half, r));
    return mix(base, globals.horizon.rgb, smoothstep(1.2 * half, 4.0 * half, r));
}

// The ground at `p` in shadow, encoded for the target.
fn shadow_color(p: vec3<f32>) -> vec4<f32> {
    return vec4<f32>(encode(ground_color(p) * globals.ground_w.w), 1.0);
}

struct ColorIn {
    @location(0) position: vec3<f32>,
    // Linear light.
    @location(1) color: vec4<f32>,
};

struct ColorOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
};

// The sky dome and the ground's mesh: colours per vertex, encoded here,
// so that a pixel costs an interpolation (most of the frame is background,
// and a software rasterizer pays per pixel).
@vertex
fn vs_background(v: ColorIn) -> ColorOut {
    var out: ColorOut;
    out.clip = globals.view_proj * vec4<f32>(v.position, 1.0);
    out.color = vec4<f32>(encode(v.color.rgb), v.color.a);
    return out;
}

@fragment
fn fs_color(in: ColorOut) -> @location(0) vec4<f32> {
    return in.color;
}

// Shadows of the meshes: flattened straight down onto the ground, the
// ground's colour darkened (per vertex: shadows are small).
@vertex
fn vs_shadow_mesh(v: MeshIn, i: Instance) -> ColorOut {
    let m = mat4x4<f32>(i.m0, i.m1, i.m2, i.m3);
    let world = (m * vec4<f32>(v.position, 1.0)).xyz;
    let up = globals.up.xyz;
    let flat = world - up * dot(world, up);
    var out: ColorOut;
    out.clip = globals.view_proj * vec4<f32>(flat, 1.0);
    out.color = shadow_color(flat);
    return out;
}

// ---- Rods and lines: quads in screen space, anti-aliased edges ------------

struct WideIn {
    // xyz: an end; w: the width (px) or the radius (m).
    @location(0) a: vec4<f32>,
    // xyz: the other end; w: 0 a flat line, 1 a rod, 2 a rod's shadow.
    @location(1) b: vec4<f32>,
    @location(2) color_a: vec4<f32>,
    @location(3) color_b: vec4<f32>,
};

struct WideOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
    // Signed distance from the centre line, px, and the half width, px:
    // linear in the screen, not perspective-corrected.
    @location(1) @interpolate(linear) across: f32,
    @location(2) @interpolate(linear) half_width: f32,
    @location(3) @interpolate(flat) kind: f32,
};

// The narrowest a rod is drawn, px (WideLine::MIN_TUBE_PX).
const MIN_TUBE_PX: f32 = 1.6;

@vertex
fn vs_wide(@builtin(vertex_index) vi: u32, l: WideIn) -> WideOut {
    var out: WideOut;
    // b.w = kind + 4 (a cap past a) + 8 (a cap past b).
    let kind = l.b.w % 4.0;
    let caps = floor(l.b.w / 4.0);
    let cap_a = caps % 2.0;
    let cap_b = floor(caps / 2.0);
    let up = globals.up.xyz;
    var a = l.a.xyz;
    var b = l.b.xyz;
    if (kind > 1.5) {
        a = a - up * dot(a, up);
        b = b - up * dot(b, up);
    }
    var ca = globals.view_proj * vec4<f32>(a, 1.0);
    var cb = globals.view_proj * vec4<f32>(b, 1.0);
    out.kind = kind;
    out.color = l.color_a;
    out.across = 0.0;
    out.half_width = 0.0;
    // Behind the near plane (z < 0) at both ends: nothing; at one end: cut there.
    if (ca.z < 0.0 && cb.z < 0.0) {
        out.clip = vec4<f32>(0.0, 0.0, -1.0, 1.0);
        return out;
    }
    if (ca.z < 0.0) {
        ca = mix(ca, cb, ca.z / (ca.z - cb.z));
    } else if (cb.z < 0.0) {
        cb = mix(cb, ca, cb.z / (cb.z - ca.z));
    }
    let vp = globals.params.zw;
    let sa = ca.xy / ca.w * 0.5 * vp;
    let sb = cb.xy / cb.w * 0.5 * vp;
    let d = sb - sa;
    let len = length(d);
    let dir = select(vec2<f32>(1.0, 0.0), d / max(len, 1e-6), len > 1e-4);
    let nrm = vec2<f32>(-dir.y, dir.x);
    // The quad's corners: 0 (a, −), 1 (a, +), 2 (b, −) | 3 (b, −), 4 (a, +),
    // 5 (b, +), by arithmetic (a local array indexed at run time is slow on
    // a software rasterizer's vertex path).
    let on_b = vi == 2u || vi == 3u || vi == 5u;
    let plus = vi == 1u || vi == 4u || vi == 5u;
    let c = vec2<f32>(select(0.0, 1.0, on_b), select(-1.0, 1.0, plus));
    let at_b = c.x > 0.5;
    let clip = select(ca, cb, at_b);
    var hw = 0.5 * l.a.w;
    if (kind > 0.5) {
        hw = max(l.a.w * globals.camera_pos.w / max(clip.w, 1e-6), 0.5 * MIN_TUBE_PX);
    }
    // Half a pixel beyond the edge, where the coverage ramp ends (no
    // wider: a software rasterizer pays for every fragment); rods overlap
    // at their joints by their half width, lines by half a pixel.
    let ext = hw + 0.5;
    let cap = select(0.5, hw, kind > 0.5) * select(cap_a, cap_b, at_b);
    let s = select(sa, sb, at_b) + nrm * (c.y * ext) + dir * (select(-1.0, 1.0, at_b) * cap);
    out.clip = vec4<f32>(s / (0.5 * vp) * clip.w, clip.z, clip.w);
    out.across = c.y * ext;
    out.half_width = hw;
    let c_end = select(l.color_a, l.color_b, at_b);
    if (kind > 1.5) {
        out.color = shadow_color(select(a, b, at_b));
    } else if (kind > 0.5) {
        out.color = vec4<f32>(to_linear(c_end.rgb), c_end.a);
    } else {
        // Flat: encoded once per vertex.
        out.color = vec4<f32>(encode(to_linear(c_end.rgb)), c_end.a);
    }
    return out;
}

@fragment
fn fs_wide(in: WideOut) -> @location(0) vec4<f32> {
    let cover = clamp(in.half_width + 0.5 - abs(in.across), 0.0, 1.0);
    if (in.kind < 0.5 || in.kind > 1.5) {
        // A flat line or a shadow: its colour is final.
        let alpha = in.color.a * cover;
        if (alpha < 0.004) {
            discard;
        }
        return vec4<f32>(in.color.rgb, alpha);
    }
    // A rod seen from the side: the surface faces the eye by √(1 − s²) at
    // a fraction s of the half width from the centre.
    let s = clamp(in.across / max(in.half_width, 1e-3), -1.0, 1.0);
    let facing = sqrt(1.0 - s * s);
    let ambient = globals.params.y;
    let rgb = in.color.rgb * (ambient + (1.0 - ambient) * (0.35 + 0.65 * facing));
    let alpha = in.color.a * cover;
    if (alpha < 0.004) {
        discard;
    }
    return vec4<f32>(encode(rgb), alpha);
}

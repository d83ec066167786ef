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
    out.color = i.color;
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
    let base = to_linear(in.color.rgb);
    let diffuse = max(dot(n, l), 0.0);
    let h = normalize(l + to_eye);
    let spec = pow(max(dot(n, h), 0.0), 40.0) * 0.25;
    let ambient = globals.params.y;
    let lit = base * (ambient + (1.0 - ambient) * diffuse) + vec3(spec);
    return vec4<f32>(encode(lit), in.color.a);
}

// ---- The ground ---------------------------------------------------------

// The ground's colour (linear) at a point `p` of its plane: its own colour,
// darker away from the origin, with grid lines one pixel wide whose edge is
// anti-aliased with the screen-space derivative of the grid coordinate, and
// which fade out where a cell gets smaller than a few pixels (no moire).
// Derivatives: call in uniform control flow only.
fn ground_at(p: vec3<f32>) -> vec3<f32> {
    let half = globals.up.w;
    let spacing = globals.ground_u.w;
    let a = dot(p, globals.ground_u.xyz);
    let b = dot(p, globals.ground_w.xyz);
    let g = vec2<f32>(a + globals.shift.x, b + globals.shift.y) / spacing;
    let fw = max(fwidth(g), vec2<f32>(1e-6));
    let d = abs(fract(g + vec2<f32>(0.5)) - vec2<f32>(0.5)) / fw;
    let line = clamp(vec2<f32>(1.0) - d, vec2<f32>(0.0), vec2<f32>(1.0));
    let fade = vec2<f32>(1.0) - smoothstep(vec2<f32>(0.12), vec2<f32>(0.35), fw);
    let inside = select(0.0, 1.0, max(abs(a), abs(b)) <= half);
    var cover = max(line.x * fade.x, line.y * fade.y) * inside * globals.grid.a;
    // The axes through the anchor are brighter when the ground stands still.
    let still = globals.shift.x == 0.0 && globals.shift.y == 0.0;
    let axis = min(abs(a) / fw.x / spacing, abs(b) / fw.y / spacing);
    cover = select(cover, max(cover, clamp(1.5 - axis, 0.0, 1.0) * inside * min(1.0, globals.grid.a * 1.8)), still);
    let r = length(vec2<f32>(a, b));
    let base = to_linear(globals.ground.rgb) * (1.0 - 0.35 * smoothstep(0.0, 2.0 * half, r));
    return mix(base, to_linear(globals.grid.rgb), cover);
}

// How much of the horizon's colour the ground at `p` has taken on.
fn ground_fade(p: vec3<f32>) -> f32 {
    let half = globals.up.w;
    let r = length(p - globals.up.xyz * dot(p, globals.up.xyz));
    return smoothstep(1.2 * half, 4.0 * half, r);
}

// The ground at `p` in shadow: the same fade into the horizon.
fn shadowed(p: vec3<f32>) -> vec3<f32> {
    let g = ground_at(p) * globals.ground_w.w;
    return mix(g, to_linear(globals.horizon.rgb), ground_fade(p));
}

// ---- The sky and the ground: one full-screen triangle ---------------------

struct BgOut {
    @builtin(position) clip: vec4<f32>,
    // The pixel's ray as two homogeneous points (near and far plane):
    // linear in the screen, divided per pixel.
    @location(0) near: vec4<f32>,
    @location(1) far: vec4<f32>,
};

@vertex
fn vs_background(@builtin(vertex_index) i: u32) -> BgOut {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    let ndc = uv * 2.0 - vec2<f32>(1.0);
    var out: BgOut;
    out.clip = vec4<f32>(ndc, 1.0, 1.0);
    out.near = globals.inv_view_proj * vec4<f32>(ndc, 0.0, 1.0);
    out.far = globals.inv_view_proj * vec4<f32>(ndc, 1.0, 1.0);
    return out;
}

@fragment
fn fs_background(in: BgOut) -> @location(0) vec4<f32> {
    let o = globals.camera_pos.xyz;
    let dir = normalize(in.far.xyz / in.far.w - in.near.xyz / in.near.w);
    let up = globals.up.xyz;
    let elev = dot(dir, up);
    let height = dot(o, up);
    let horizon = to_linear(globals.horizon.rgb);
    let sky = mix(horizon, to_linear(globals.sky_top.rgb), sqrt(clamp(elev, 0.0, 1.0)));
    // Where the ray meets the ground (garbage above the horizon, unused).
    let t = clamp(height / max(-elev, 1e-6), 0.0, 1e6);
    let p = o + dir * t;
    let g = mix(ground_at(p), horizon, ground_fade(p));
    let on_ground = globals.up.w > 0.0 && elev < 0.0 && height > 0.0;
    return vec4<f32>(encode(select(sky, g, on_ground)), 1.0);
}

// ---- Shadows of the meshes: flattened straight down onto the ground -------

struct ShadowOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
};

@vertex
fn vs_shadow_mesh(v: MeshIn, i: Instance) -> ShadowOut {
    let m = mat4x4<f32>(i.m0, i.m1, i.m2, i.m3);
    let world = (m * vec4<f32>(v.position, 1.0)).xyz;
    let up = globals.up.xyz;
    let flat = world - up * dot(world, up);
    var out: ShadowOut;
    out.clip = globals.view_proj * vec4<f32>(flat, 1.0);
    out.world = flat;
    return out;
}

@fragment
fn fs_shadow_mesh(in: ShadowOut) -> @location(0) vec4<f32> {
    return vec4<f32>(encode(shadowed(in.world)), 1.0);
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
    @location(3) world: vec3<f32>,
    @location(4) @interpolate(flat) kind: f32,
};

// The narrowest a rod is drawn, px (WideLine::MIN_TUBE_PX).
const MIN_TUBE_PX: f32 = 1.6;

@vertex
fn vs_wide(@builtin(vertex_index) vi: u32, l: WideIn) -> WideOut {
    var out: WideOut;
    let kind = l.b.w;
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
    out.world = a;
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
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(0.0, -1.0), vec2<f32>(0.0, 1.0), vec2<f32>(1.0, -1.0),
        vec2<f32>(1.0, -1.0), vec2<f32>(0.0, 1.0), vec2<f32>(1.0, 1.0),
    );
    let c = corners[vi];
    let at_b = c.x > 0.5;
    let clip = select(ca, cb, at_b);
    var hw = 0.5 * l.a.w;
    if (kind > 0.5) {
        hw = max(l.a.w * globals.camera_pos.w / max(clip.w, 1e-6), 0.5 * MIN_TUBE_PX);
    }
    // One pixel beyond the edge for the coverage ramp; rods overlap at
    // their joints by their half width, lines by half a pixel.
    let ext = hw + 1.0;
    let cap = select(0.5, hw, kind > 0.5);
    let s = select(sa, sb, at_b) + nrm * (c.y * ext) + dir * (select(-1.0, 1.0, at_b) * cap);
    out.clip = vec4<f32>(s / (0.5 * vp) * clip.w, clip.z, clip.w);
    out.across = c.y * ext;
    out.half_width = hw;
    out.color = select(l.color_a, l.color_b, at_b);
    out.world = select(a, b, at_b);
    return out;
}

@fragment
fn fs_wide(in: WideOut) -> @location(0) vec4<f32> {
    // In uniform control flow: the ground's colour needs derivatives.
    let shade = shadowed(in.world);
    let cover = clamp(in.half_width + 0.5 - abs(in.across), 0.0, 1.0);
    if (in.kind > 1.5) {
        return vec4<f32>(encode(shade), cover);
    }
    var rgb = to_linear(in.color.rgb);
    if (in.kind > 0.5) {
        // A cylinder seen from the side: the surface faces the eye by
        // √(1 − s²) at a fraction s of the half width from the centre.
        let s = clamp(in.across / max(in.half_width, 1e-3), -1.0, 1.0);
        let facing = sqrt(1.0 - s * s);
        let ambient = globals.params.y;
        rgb = rgb * (ambient + (1.0 - ambient) * (0.35 + 0.65 * facing));
    }
    let alpha = in.color.a * cover;
    if (alpha < 0.004) {
        discard;
    }
    return vec4<f32>(encode(rgb), alpha);
}

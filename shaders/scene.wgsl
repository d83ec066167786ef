// tetherquad scene shader: instanced lit meshes and coloured lines.
// Colours arrive in sRGB; lighting is done in linear space, and the result
// is encoded back to sRGB when the target is a non-sRGB (egui-friendly)
// format (globals.params.x = 1).

struct Globals {
    view_proj: mat4x4<f32>,
    // xyz: direction *towards* the light (world), w unused.
    light_dir: vec4<f32>,
    camera_pos: vec4<f32>,
    // x: encode to sRGB in the shader; y: ambient level.
    params: vec4<f32>,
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

struct LineIn {
    @location(0) position: vec3<f32>,
    @location(1) color: vec4<f32>,
};

struct LineOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
};

@vertex
fn vs_line(v: LineIn) -> LineOut {
    var out: LineOut;
    out.clip = globals.view_proj * vec4<f32>(v.position, 1.0);
    out.color = v.color;
    return out;
}

@fragment
fn fs_line(in: LineOut) -> @location(0) vec4<f32> {
    return vec4<f32>(encode(to_linear(in.color.rgb)), in.color.a);
}

// The stage: lit meshes of the humanoid (and unlit calibration markers), their planar
// shadows, and the floor with its grid (the strongest depth cue in stereo). Lighting is
// computed in the screen frame and does not depend on the eye, so both eyes see the same
// shading and only parallax differs.

struct Camera {
    // Screen frame -> clip space of this eye.
    view_proj: mat4x4<f32>,
    // World (stage) -> screen frame.
    screen_from_world: mat4x4<f32>,
    // World -> world: flattens a point onto the floor along the key light.
    shadow: mat4x4<f32>,
    // Direction toward the key light (screen frame), w = intensity.
    key: vec4<f32>,
    // Direction toward the fill light, w = intensity.
    fill: vec4<f32>,
    // Sky and ground ambient colours (hemisphere light), w unused.
    sky: vec4<f32>,
    ground: vec4<f32>,
    // Floor: world centre x, y; half size; grid spacing.
    floor: vec4<f32>,
    // Background colour (linear), w = shadow opacity.
    background: vec4<f32>,
};

struct Object {
    model: mat4x4<f32>,
    // Columns of the normal matrix (object -> world).
    n0: vec4<f32>,
    n1: vec4<f32>,
    n2: vec4<f32>,
    colour: vec4<f32>,
    // x: 1 when unlit.
    flags: vec4<u32>,
};

@group(0) @binding(0) var<uniform> cam: Camera;
@group(0) @binding(1) var<storage, read> objects: array<Object>;

struct VsIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @builtin(instance_index) instance: u32,
};

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
    @location(1) colour: vec4<f32>,
    @location(2) @interpolate(flat) unlit: u32,
};

@vertex
fn vs_main(v: VsIn) -> VsOut {
    let o = objects[v.instance];
    let world = o.model * vec4<f32>(v.position, 1.0);
    let screen = cam.screen_from_world * world;
    let n_world = mat3x3<f32>(o.n0.xyz, o.n1.xyz, o.n2.xyz) * v.normal;
    let s = cam.screen_from_world;
    let n_screen = mat3x3<f32>(s[0].xyz, s[1].xyz, s[2].xyz) * n_world;
    var out: VsOut;
    out.clip = cam.view_proj * screen;
    out.normal = n_screen;
    out.colour = o.colour;
    out.unlit = o.flags.x;
    return out;
}

@fragment
fn fs_main(f: VsOut) -> @location(0) vec4<f32> {
    if (f.unlit == 1u) {
        return vec4<f32>(f.colour.rgb, 1.0);
    }
    let n = normalize(f.normal);
    let key = max(dot(n, normalize(cam.key.xyz)), 0.0) * cam.key.w;
    let fill = max(dot(n, normalize(cam.fill.xyz)), 0.0) * cam.fill.w;
    let hemi = mix(cam.ground.rgb, cam.sky.rgb, 0.5 + 0.5 * n.y);
    let light = vec3<f32>(key + fill) + hemi;
    return vec4<f32>(f.colour.rgb * light, 1.0);
}

@vertex
fn vs_shadow(v: VsIn) -> @builtin(position) vec4<f32> {
    let o = objects[v.instance];
    let world = cam.shadow * (o.model * vec4<f32>(v.position, 1.0));
    return cam.view_proj * (cam.screen_from_world * world);
}

@fragment
fn fs_shadow() -> @location(0) vec4<f32> {
    return vec4<f32>(0.0, 0.0, 0.0, cam.background.w);
}

struct FloorOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec2<f32>,
};

@vertex
fn vs_floor(@builtin(vertex_index) i: u32) -> FloorOut {
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0),
    );
    let xy = cam.floor.xy + corners[i] * cam.floor.z;
    var out: FloorOut;
    out.clip = cam.view_proj * (cam.screen_from_world * vec4<f32>(xy, 0.0, 1.0));
    out.world = xy;
    return out;
}

fn grid_line(p: vec2<f32>, spacing: f32, width_px: f32) -> f32 {
    let g = p / spacing;
    let d = abs(fract(g - 0.5) - 0.5) / max(fwidth(g), vec2<f32>(1e-6));
    return 1.0 - min(min(d.x, d.y) / width_px, 1.0);
}

@fragment
fn fs_floor(f: FloorOut) -> @location(0) vec4<f32> {
    let spacing = cam.floor.w;
    let base = vec3<f32>(0.045, 0.05, 0.06);
    let minor = grid_line(f.world, spacing, 1.0);
    let major = grid_line(f.world, spacing * 4.0, 1.6);
    var c = mix(base, vec3<f32>(0.16, 0.18, 0.21), minor);
    c = mix(c, vec3<f32>(0.32, 0.36, 0.42), major);
    let r = length(f.world - cam.floor.xy) / cam.floor.z;
    let edge = smoothstep(0.7, 1.0, r);
    return vec4<f32>(mix(c, cam.background.rgb, edge), 1.0);
}

// The benchmark's floor: the least a wgpu program can do to draw the same triangles, one
// flat colour, no lighting, no per-object data. `odori bench render` compares against it.

@group(0) @binding(0) var<uniform> view_proj: mat4x4<f32>;

@vertex
fn vs(@location(0) p: vec3<f32>) -> @builtin(position) vec4<f32> {
    return view_proj * vec4<f32>(p, 1.0);
}

@fragment
fn fs() -> @location(0) vec4<f32> {
    return vec4<f32>(0.8, 0.8, 0.8, 1.0);
}

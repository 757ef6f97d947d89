// Red-cyan anaglyph from a scratch image holding the left eye in its left half and the
// right eye in its right half. Half-colour anaglyph: the red channel carries the left
// eye's luminance (less retinal rivalry than full colour), green and blue the right eye.

@group(0) @binding(0) var scratch: texture_2d<f32>;

@vertex
fn vs_full(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

@fragment
fn fs_anaglyph(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let w = textureDimensions(scratch).x / 2u;
    let xy = vec2<u32>(p.xy);
    let l = textureLoad(scratch, xy, 0).rgb;
    let r = textureLoad(scratch, xy + vec2<u32>(w, 0u), 0).rgb;
    let lum = dot(l, vec3<f32>(0.299, 0.587, 0.114));
    return vec4<f32>(lum, r.g, r.b, 1.0);
}

// The kart's only shader: vertices carry their colour; the uniform is the camera's
// view-projection matrix (see camera.rs).
struct Uniforms { view_proj: mat4x4<f32> };
@group(0) @binding(0) var<uniform> u: Uniforms;
struct Out { @builtin(position) position: vec4<f32>, @location(0) colour: vec3<f32> };
@vertex fn vs(@location(0) p: vec3<f32>, @location(1) c: vec3<f32>) -> Out {
    var o: Out;
    o.position = u.view_proj * vec4<f32>(p, 1.0);
    o.colour = c;
    return o;
}
@fragment fn fs(i: Out) -> @location(0) vec4<f32> { return vec4<f32>(i.colour, 1.0); }

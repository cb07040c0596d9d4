#version 460
// The prepass's colour outputs. Always each pixel's linear view depth (R32F, which the AO
// chain reads as it is: vkao's own frame records no linearisation pass), from the depth the
// pixel stores (gl_FragCoord.z, what the D32 attachment keeps) by the linearisation's own
// formula (depth.glsl), so that it equals the linearised D32 value bit for bit; background
// stays at the clear value 0. With VKAO_NORMALS also the geometric normal: the plane of the
// triangle under the pixel, from the screen-space derivatives of its view-space position
// (both lie in the triangle's plane, so their cross product is its normal exactly, up to
// rounding), turned to face the camera, in vkao's view space (x right, y up, z towards the
// viewer).
#include "depth.glsl"

// The depth convention (src/view/projection.rs's DepthMapping), fixed for the pipeline.
layout(constant_id = SPEC_PREPASS_C0) const float C0 = 0.0;
layout(constant_id = SPEC_PREPASS_C1) const float C1 = 1.0;
layout(constant_id = SPEC_PREPASS_BACKGROUND) const float BACKGROUND = 1.0;
layout(constant_id = SPEC_PREPASS_ORTHOGRAPHIC) const bool ORTHOGRAPHIC = false;

layout(location = 0) out float linear_out;

#ifdef VKAO_NORMALS
layout(location = 0) in vec3 view_position;
layout(location = 1) out vec4 normal_out;
#endif

void main() {
    DepthConvention conv = DepthConvention(C0, C1, BACKGROUND, ORTHOGRAPHIC);
    linear_out = linear_depth(conv, gl_FragCoord.z);
#ifdef VKAO_NORMALS
    vec3 towards_eye = -view_position;
    vec3 n = cross(dFdx(view_position), dFdy(view_position));
    float len = length(n);
    // A triangle seen exactly edge-on has no usable derivative: face the camera.
    n = len > 0.0 ? n / len : towards_eye / max(length(towards_eye), 1e-30);
    normal_out = vec4(dot(n, towards_eye) < 0.0 ? -n : n, 0.0);
#endif
}

#version 460
// The prepass's geometric normals: the plane of the triangle under each pixel, from the
// screen-space derivatives of its view-space position (both lie in the triangle's plane, so
// their cross product is its normal exactly, up to rounding), turned to face the camera, in
// vkao's view space (x right, y up, z towards the viewer).

layout(location = 0) in vec3 view_position;
layout(location = 0) out vec4 normal_out;

void main() {
    vec3 towards_eye = -view_position;
    vec3 n = cross(dFdx(view_position), dFdy(view_position));
    float len = length(n);
    // A triangle seen exactly edge-on has no usable derivative: face the camera.
    n = len > 0.0 ? n / len : towards_eye / max(length(towards_eye), 1e-30);
    normal_out = vec4(dot(n, towards_eye) < 0.0 ? -n : n, 0.0);
}

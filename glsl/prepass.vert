#version 460
// Depth prepass: camera-relative positions (the eye was subtracted in f64 on the CPU)
// times the view-projection of a camera at the origin.

layout(push_constant) uniform PrepassConstants {
    mat4 view_projection;
} pc;

layout(location = 0) in vec3 position;

void main() {
    gl_Position = pc.view_projection * vec4(position, 1.0);
}

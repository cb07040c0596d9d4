#version 460
// Depth prepass: camera-relative positions (the eye was subtracted in f64 on the CPU)
// times the view-projection of a camera at the origin. Compiled with VKAO_NORMALS too
// (build.rs's variants): then it also hands the view-space position to prepass.frag.

layout(push_constant) uniform PrepassConstants {
    mat4 view_projection;
#ifdef VKAO_NORMALS
    // World to view space without the translation (the positions are eye-relative).
    mat4 view_rotation;
#endif
} pc;

layout(location = 0) in vec3 position;

#ifdef VKAO_NORMALS
layout(location = 0) out vec3 view_position;
#endif

void main() {
    gl_Position = pc.view_projection * vec4(position, 1.0);
#ifdef VKAO_NORMALS
    view_position = (pc.view_rotation * vec4(position, 1.0)).xyz;
#endif
}

#version 460
// Linearises the prepass depth (D32, read as a sampled image) into an R32F storage image.
#include "depth.glsl"

layout(local_size_x = LINEAR_DEPTH_GROUP, local_size_y = LINEAR_DEPTH_GROUP) in;

layout(set = 0, binding = 0) uniform sampler2D depth_buffer;
layout(set = 0, binding = 1, r32f) uniform writeonly image2D linear_out;

layout(push_constant) uniform LinearDepthConstants {
    uvec2 extent;
    float c0;
    float c1;
    float background;
    // 1: d = c0 + c1 L (orthographic) instead of d = c0 + c1 / L.
    uint orthographic;
} pc;

void main() {
    uvec2 pixel = gl_GlobalInvocationID.xy;
    if (any(greaterThanEqual(pixel, pc.extent))) {
        return;
    }
    float d = texelFetch(depth_buffer, ivec2(pixel), 0).r;
    DepthConvention conv = DepthConvention(pc.c0, pc.c1, pc.background, pc.orthographic != 0u);
    imageStore(linear_out, ivec2(pixel), vec4(linear_depth(conv, d)));
}

// Bindings and push constants shared by the point-sampling AO kernels (ssao, hemi).

#ifndef VKAO_AO_INPUTS_GLSL
#define VKAO_AO_INPUTS_GLSL

layout(set = 0, binding = 0) uniform sampler2D linear_depth;
layout(set = 0, binding = 1, r32f) uniform writeonly image2D ao_out;

layout(push_constant) uniform AoConstants {
    uvec2 extent;
    vec2 proj_scale;
    float radius;
    uint samples;
} pc;

#endif

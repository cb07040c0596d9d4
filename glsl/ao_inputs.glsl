// Bindings and push constants shared by every AO kernel (ssao, hemi, hbao, gtao).

#ifndef VKAO_AO_INPUTS_GLSL
#define VKAO_AO_INPUTS_GLSL

#include "ao_format.glsl"
#include "view.glsl"

// The binding numbers (AO_BINDING_*, for this variant) and format qualifiers
// (AO_IMAGE_FORMAT, WEIGHT_IMAGE_FORMAT) are macros build.rs defines from
// src/shader_constants.rs, which the host's binding list reads too.
layout(set = 0, binding = AO_BINDING_LINEAR_DEPTH, r32f) uniform readonly image2D linear_depth;
layout(set = 0, binding = AO_BINDING_OUTPUT, AO_IMAGE_FORMAT) uniform writeonly image2D ao_out;

#ifdef KERNEL_WEIGHT
// A kernel that defines KERNEL_WEIGHT (gtao; its description's writes_weight says so) also
// writes each pixel's k_A with its weight (what its estimate's denominator was, gtao.comp;
// 1 where it takes no samples) into one RG16F texel (ao_format.glsl's weighted_texel). Its
// binding follows the normal image's and the bent normals' (if any).
layout(set = 0, binding = AO_BINDING_WEIGHT, WEIGHT_IMAGE_FORMAT) uniform writeonly image2D
    weight_out;
// The smallest weight stored: a weighted average then always has some weight.
const float MIN_KERNEL_WEIGHT = 1.0 / 1024.0;
// Set by the kernel's visibility; 1 for pixels that take no samples.
float kernel_weight = 1.0;
#endif

layout(push_constant) uniform AoConstants {
    uvec2 extent;
    Frustum frustum;
    // Occlusion radius, world units.
    float radius;
    // ssao and hemi: samples per pixel.
    uint samples;
    // hbao and gtao: directions (slices) and steps per direction (per side for gtao).
    uint directions;
    uint steps;
    // hbao and gtao: the most pixels the radius may project to.
    float max_radius_px;
    // hbao and gtao: occluder thickness behind each depth sample, world units; 0 = infinite.
    float thickness;
    // hbao and gtao: sine of the tangent bias angle.
    float sin_bias;
    // The frame's noise (src/settings/noise.rs), both in [0, 1): added to every pixel's
    // rotation, in whole turns, and to the step jitter and sample distances. 0 and 0 (frame
    // index 0) is the fixed pattern.
    float rotation_noise;
    float jitter_noise;
    // The largest error of a linear depth L read from the host's depth buffer is
    // L (L depth_error_sq + depth_error_lin) + depth_error_const: its format's rounding
    // (src/view/depth_error.rs).
    float depth_error_sq;
    float depth_error_lin;
    float depth_error_const;
    // The top-left pixel of the region the kernel is dispatched over: the pixels whose AO
    // is read afterwards (src/passes/ao_kernel.rs's KernelParams::region).
    ivec2 origin;
#ifdef VKAO_NORMALS
    // The columns of the matrix from the normal image's space to view space
    // (normal_input.glsl); w unused.
    vec4 normal_to_view[3];
#endif
} pc;

// The image a kernel's samples are placed in, read from the push constants once per pixel
// and handed down: inside a loop a push constant read costs a per-lane load on CPU devices.
struct Screen {
    uvec2 extent;
    // The extent as floats.
    vec2 size;
    Frustum frustum;
};

Screen kernel_screen() {
    return Screen(pc.extent, vec2(pc.extent), pc.frustum);
}

#endif

#version 460
// The accumulation pass: each pixel's AO of this frame, as the kernel wrote it, accumulated
// in place with its reprojected history (accumulate.glsl has the rules). It runs where the
// accumulation is not part of the denoise: before the separable blur, at half resolution,
// and without a blur. (The weight image, gtao's, is only read: the separable blur after it
// does not weight.)
#include "ao_format.glsl"

layout(local_size_x = TEMPORAL_GROUP, local_size_y = TEMPORAL_GROUP) in;

layout(set = 0, binding = 0, r32f) uniform readonly image2D linear_depth;
layout(set = 0, binding = 1, AO_IMAGE_FORMAT) uniform image2D ao;

// The images, then the weight image, the history and the motion vectors, in the order of the
// accumulating denoise's (denoise.comp).
#ifdef VKAO_WEIGHTED
// This frame's k_A and weight (ao_format.glsl).
layout(set = 0, binding = 2, WEIGHT_IMAGE_FORMAT) uniform readonly image2D weight_image;
#define HISTORY_BINDING 3
#else
#define HISTORY_BINDING 2
#endif
#define MOTION_VECTOR_BINDING (HISTORY_BINDING + 2)
#include "accumulate.glsl"

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(pixel, ivec2(pc.extent)))) {
        return;
    }
    uint index = uint(pixel.y) * pc.extent.x + uint(pixel.x);
    float depth = imageLoad(linear_depth, pixel).r;
    if (!(depth > 0.0)) {
        // Background: nothing to accumulate.
        forget_pixel(index);
        return;
    }
    float current = imageLoad(ao, pixel).r;
#ifdef VKAO_WEIGHTED
    float current_weight = weighted_value(imageLoad(weight_image, pixel)).y;
#else
    float current_weight = 1.0;
#endif
    History history = reprojected_history(pixel, depth);
    imageStore(ao, pixel, ao_texel(accumulate(history, index, depth, current, current_weight)));
}

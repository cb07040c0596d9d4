#version 460
#include "ao_format.glsl"
// Writes k_A into the host's output image: the view's rectangle of vkao's AO image onto the
// whole output, stored as it is or multiplied into the value already there (all channels
// but alpha, so that an RGBA light buffer keeps its alpha). Compiled once per output format
// (OUTPUT_FORMAT, a format qualifier: build.rs's variants), as a storage image must be
// declared with its format to be read.

layout(local_size_x = OUTPUT_GROUP, local_size_y = OUTPUT_GROUP) in;

layout(set = 0, binding = 0, AO_IMAGE_FORMAT) uniform readonly image2D ao;
layout(set = 0, binding = 1, OUTPUT_FORMAT) uniform image2D target;

layout(constant_id = SPEC_MULTIPLY) const bool MULTIPLY = false;

layout(push_constant) uniform OutputConstants {
    // The view's corner in vkao's image.
    ivec2 offset;
    // The output's size (the view's).
    uvec2 extent;
} pc;

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(pixel, ivec2(pc.extent)))) {
        return;
    }
    float visibility = imageLoad(ao, pixel + pc.offset).r;
    vec4 value = vec4(visibility);
    if (MULTIPLY) {
        vec4 existing = imageLoad(target, pixel);
        value = vec4(existing.rgb * visibility, existing.a);
    }
    imageStore(target, pixel, value);
}

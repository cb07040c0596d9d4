#version 460
// The memory floor of the AO kernels: each pixel reads its linear depth once and writes one
// value, the fewest bytes any AO pass must move (4 read and 2 written per pixel: R32F depth,
// the R16F AO). It has the kernels' bindings, push constants and workgroups, so a kernel's
// time over this one's says how far above its memory traffic it runs (`vkao timing`).
#include "ao_inputs.glsl"

layout(constant_id = SPEC_TILE_GROUP) const uint TILE_GROUP = 8;
layout(local_size_x_id = SPEC_TILE_GROUP, local_size_y_id = SPEC_TILE_GROUP) in;

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy) + pc.origin;
    if (any(greaterThanEqual(pixel, ivec2(pc.extent)))) {
        return;
    }
    imageStore(ao_out, pixel, vec4(imageLoad(linear_depth, pixel).r));
}

#version 460
// The device's arithmetic rate, for the arithmetic floor of the AO kernels (`vkao timing`):
// each pixel reads its depth, runs `pc.samples` rounds of independent dependency chains
// (16 multiply-adds, or the transcendentals the kernels use: sqrt, cos and acos, 4 of each),
// and writes one value. The chains are independent so that latency does not hide the rate;
// the counts come from the same SPIR-V instrumentation as the kernels' (op_count.rs).
#include "ao_inputs.glsl"

layout(constant_id = SPEC_TILE_GROUP) const uint TILE_GROUP = 8;
layout(constant_id = SPEC_PROBE_CLASS) const bool TRANSCENDENTAL = false;
layout(local_size_x_id = SPEC_TILE_GROUP, local_size_y_id = SPEC_TILE_GROUP) in;

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy) + pc.origin;
    if (any(greaterThanEqual(pixel, ivec2(pc.extent)))) {
        return;
    }
    float depth = imageLoad(linear_depth, pixel).r;
    vec4 a = vec4(depth, depth + 0.25, depth + 0.5, depth + 0.75);
    vec4 b = a * 0.5 + 0.125;
    vec4 c = fract(a * 0.37);
    vec4 e = a * 0.25 + 0.0625;
    for (uint i = 0u; i < pc.samples; ++i) {
        if (TRANSCENDENTAL) {
            // Each stays in its function's domain: a + 1 > 0, and c * 0.5 in [-1, 1] since
            // acos lies in [0, pi].
            a = sqrt(a + 1.0);
            b = cos(b);
            c = acos(c * 0.5);
        } else {
            a = a * 0.99902344 + 0.00097656;
            b = b * 0.99902344 + 0.00195313;
            c = c * 0.99902344 + 0.00048828;
            e = e * 0.99902344 + 0.00024414;
        }
    }
    imageStore(ao_out, pixel, vec4(dot(a, b) + dot(c, e)));
}

#version 460
#include "ao_format.glsl"
// The artistic controls (src/controls.rs): power, intensity and a fade with distance,
// applied in place to a method's final AO. Recorded only when one of them is not its
// default, so the default frame does none of this work. 1 stays exactly 1 (1^p = 1,
// 1 - s * 0 = 1, 1 + 0 * t = 1), and background pixels are left as they are.

layout(local_size_x = CONTROLS_GROUP, local_size_y = CONTROLS_GROUP) in;

layout(set = 0, binding = 0, r32f) uniform readonly image2D linear_depth;
layout(set = 0, binding = 1, AO_IMAGE_FORMAT) uniform image2D ao;

layout(push_constant) uniform ControlConstants {
    uvec2 extent;
    float power;
    float intensity;
    // Linear depths where the fade starts and ends; a fade that never starts without one.
    float fade_near;
    float fade_far;
} pc;

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(pixel, ivec2(pc.extent)))) {
        return;
    }
    float depth = imageLoad(linear_depth, pixel).r;
    if (!(depth > 0.0)) {
        return;
    }
    float k = imageLoad(ao, pixel).r;
    // pow(0, p) is 0 for the p > 0 that settings allow.
    float a = clamp(1.0 - pc.intensity * (1.0 - pow(k, pc.power)), 0.0, 1.0);
    float t = clamp((depth - pc.fade_near) / (pc.fade_far - pc.fade_near), 0.0, 1.0);
    imageStore(ao, pixel, ao_texel(a + (1.0 - a) * t));
}

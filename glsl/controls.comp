#version 460
#include "ao_format.glsl"
#include "controls.glsl"
// The artistic controls (src/settings/controls.rs) applied in place to a method's final AO, for
// settings where neither the blur nor the upsample runs to apply them (a blur radius of 0
// at full resolution). Background pixels are left as they are.

layout(local_size_x = CONTROLS_GROUP, local_size_y = CONTROLS_GROUP) in;

layout(set = 0, binding = 0, r32f) uniform readonly image2D linear_depth;
layout(set = 0, binding = 1, AO_IMAGE_FORMAT) uniform image2D ao;

layout(push_constant) uniform ControlConstants {
    uvec2 extent;
    // Power, intensity, fade near and far (controls.glsl).
    float power;
    float intensity;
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
    vec4 controls = vec4(pc.power, pc.intensity, pc.fade_near, pc.fade_far);
    imageStore(ao, pixel, ao_texel(apply_controls(k, depth, controls)));
}

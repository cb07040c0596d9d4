#version 460
#include "ao_format.glsl"
#include "controls.glsl"
// Half-resolution AO back to full resolution without crossing depth steps. Each full pixel
// blends the four half pixels around its centre (bilinear weights) times a depth weight
// that falls to 0 where a half pixel's depth differs from the full pixel's own by
// DEPTH_TOLERANCE of it (or R / 4, whichever is smaller, so that steps large against R but
// small against the distance stay apart, as in the blur). Where none of the four is on the
// pixel's surface (a thin feature the downsample passed over), it takes the one nearest in
// depth. Background gives nothing and stays exactly 1; four values of 1 give exactly 1
// (each weight times 1 is the weight itself). With CONTROLS, the artistic controls are
// applied to the result (controls.glsl).

layout(local_size_x = RESAMPLE_GROUP, local_size_y = RESAMPLE_GROUP) in;

const float DEPTH_TOLERANCE = 0.05;
const float RADIUS_TOLERANCE = 0.25;

layout(set = 0, binding = 0, r32f) uniform readonly image2D full_depth;
layout(set = 0, binding = 1, r32f) uniform readonly image2D half_depth;
layout(set = 0, binding = 2, AO_IMAGE_FORMAT) uniform readonly image2D half_ao;
layout(set = 0, binding = 3, AO_IMAGE_FORMAT) uniform writeonly image2D full_ao;

layout(push_constant) uniform UpsampleConstants {
    uvec2 full_extent;
    uvec2 half_extent;
    // The AO radius, world units.
    float world_radius;
    // The artistic controls, read with CONTROLS: power, intensity, fade near and far.
    float power;
    float intensity;
    float fade_near;
    float fade_far;
} pc;

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(pixel, ivec2(pc.full_extent)))) {
        return;
    }
    float depth = imageLoad(full_depth, pixel).r;
    float result = 1.0;
    if (depth > 0.0) {
        // The pixel centre in the half image's pixels: the kernels see the half image as
        // the same view at half the size, so centres map by the ratio of the sizes.
        vec2 at = (vec2(pixel) + 0.5) * (vec2(pc.half_extent) / vec2(pc.full_extent)) - 0.5;
        ivec2 base = ivec2(floor(at));
        vec2 f = at - vec2(base);
        float inv_tolerance =
            1.0 / min(DEPTH_TOLERANCE * depth, RADIUS_TOLERANCE * pc.world_radius);
        float sum = 0.0;
        float weights = 0.0;
        float nearest = 3.4e38;
        float nearest_ao = 1.0;
        for (int i = 0; i < 4; ++i) {
            ivec2 offset = ivec2(i & 1, i >> 1);
            ivec2 tap = clamp(base + offset, ivec2(0), ivec2(pc.half_extent) - 1);
            float d = imageLoad(half_depth, tap).r;
            float ao = imageLoad(half_ao, tap).r;
            vec2 bilinear = mix(1.0 - f, f, vec2(offset));
            float deviation = abs(d - depth);
            float w = d > 0.0
                ? bilinear.x * bilinear.y * max(0.0, 1.0 - deviation * inv_tolerance)
                : 0.0;
            sum += w * ao;
            weights += w;
            if (d > 0.0 && deviation < nearest) {
                nearest = deviation;
                nearest_ao = ao;
            }
        }
        result = weights > 0.0 ? clamp(sum / weights, 0.0, 1.0) : nearest_ao;
        if (CONTROLS) {
            vec4 controls = vec4(pc.power, pc.intensity, pc.fade_near, pc.fade_far);
            result = apply_controls(result, depth, controls);
        }
    }
    imageStore(full_ao, pixel, ao_texel(result));
}

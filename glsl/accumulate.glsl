// Temporal accumulation of one pixel, shared by the accumulation pass (temporal.comp, which
// accumulates the kernel's AO in place) and the accumulating denoise (denoise.comp built with
// VKAO_TEMPORAL, which accumulates its own spatially filtered AO in the same dispatch).
//
// Each pixel's AO of this frame is averaged with its history, found by reprojecting the
// pixel's view point into the previous frame's view. A pixel whose reprojection leaves the
// screen, lands on background, or finds a depth there that does not match its own
// (disocclusion) starts again from this frame alone; otherwise its count grows by one up to
// max_frames and the new value weighs 1 / count, so a new pixel converges as fast as a first
// frame and a settled one averages the last max_frames frames' worth.
//
// The history (a vec4 a pixel in a buffer, ping-ponged between two buffers by the chain)
// holds per pixel the accumulated k_A, its count, the pixel's linear depth, which the
// next frame's disocclusion test compares with, and (weighted) the mean weight. Buffers
// rather than RGBA32F images: on lavapipe one RGBA32F image store costs more than the rest
// of the pass.
//
// With VKAO_WEIGHTED (gtao, whose kernel writes each pixel's k_A with its weight) the frames
// are weighted: numerator (k_A times weight) and denominator are averaged apart and k_A is
// their ratio, so that the average over frames of a slice each is the ratio of the sums over
// all those slices, not the mean of per-slice ratios. A pixel of k_A 1 stays exactly 1 (the
// numerator is then the denominator, operation for operation).
//
// The includer defines HISTORY_BINDING (the history read; the one written follows it) and,
// with VKAO_MOTION_VECTORS, MOTION_VECTOR_BINDING.

#ifndef VKAO_ACCUMULATE_GLSL
#define VKAO_ACCUMULATE_GLSL

#include "view.glsl"

// The history read, as a uniform texel buffer: texelFetch gathers a vector of lanes at a
// time on CPU devices, where a storage buffer's reads at per-lane addresses become a loop
// over the lanes (on lavapipe three quarters of the pass). The one written is a storage
// buffer, one store a pixel.
layout(set = 0, binding = HISTORY_BINDING) uniform samplerBuffer history_in;
layout(std430, set = 0, binding = HISTORY_BINDING + 1) writeonly buffer HistoryOut {
    vec4 history_out[];
};

#ifdef VKAO_MOTION_VECTORS
// The host's motion vectors: where each pixel's surface was in the previous frame, as an
// offset that motion_scale turns into pixels (previous = pixel centre + offset * scale).
layout(set = 0, binding = MOTION_VECTOR_BINDING) uniform sampler2D motion_vectors;
#endif

// The accumulation's constants, with the denoise's after them (src/passes/temporal.rs's
// TemporalConstants; the accumulation pass alone reads only the first part).
layout(push_constant) uniform AccumulationConstants {
    // From this frame's view space to the previous frame's: the rows of its affine part (a
    // camera's motion is rigid).
    vec4 previous_from_current[3];
    uvec2 extent;
    Frustum frustum;
    Frustum previous_frustum;
    // With motion vectors: what turns a texel's xy into pixels.
    vec2 motion_scale;
    // The most frames a pixel averages.
    float max_frames;
    // 0: the history is not used (the first frame, or after a reset).
    uint history_valid;
    // The denoise's: the AO radius (world units), the depth term's sharpness, and the
    // artistic controls (power, intensity, fade near and far).
    float world_radius;
    float sharpness;
    float power;
    float intensity;
    float fade_near;
    float fade_far;
} pc;

// The largest relative difference between the reprojected depth and the depth the history
// holds there for which it is the same surface: 2%.
const float HISTORY_DEPTH_TOLERANCE = 0.02;

// A pixel that holds no surface (background) writes only its texel's depth, 0, which no
// surface's depth matches: the rest of the texel is never used (a quarter of the store).
void forget_pixel(uint index) {
    history_out[index].z = 0.0;
}

// A pixel's reprojected history: whether it holds the pixel's surface, and if so the
// count of frames it holds, their mean k_A (with weights: the mean of k_A times weight)
// and (with weights) their mean weight.
struct History {
    bool valid;
    float count;
    float ao;
    float weight;
};

// The history of the pixel at linear depth `depth` > 0.
History reprojected_history(ivec2 pixel, float depth) {
    vec2 extent = vec2(pc.extent);
#ifdef VKAO_MOTION_VECTORS
    // Where the host says the surface was; its depth then is taken as now (the tolerance
    // covers what a frame's motion changes it by).
    vec2 at = vec2(pixel) + 0.5 + texelFetch(motion_vectors, pixel, 0).xy * pc.motion_scale;
    float previous_depth = depth;
#else
    vec4 view = vec4(view_position(vec2(pixel) + 0.5, depth, extent, pc.frustum), 1.0);
    vec3 previous = vec3(dot(pc.previous_from_current[0], view),
                         dot(pc.previous_from_current[1], view),
                         dot(pc.previous_from_current[2], view));
    float previous_depth = -previous.z;
    vec2 at = project_to_pixel(previous, extent, pc.previous_frustum);
#endif
    bool on_screen = previous_depth > 0.0 && all(greaterThanEqual(at, vec2(0.0)))
                  && all(lessThan(at, extent));
    // Bilinear over the four history pixels around the point, each kept only if it holds
    // the same surface (its depth matches where this pixel's point was, within the relative
    // tolerance): nearest-pixel reads would shift the history by up to half a pixel every
    // frame of a moving camera, a random walk that smears contact shadows.
    vec2 corner = at - 0.5;
    ivec2 base = ivec2(floor(corner));
    vec2 f = corner - vec2(base);
    float weight = 0.0;
    float history_ao = 0.0;
    float history_count = 1e9;
    float history_weight = 0.0;
    for (int t = 0; t < 4; ++t) {
        ivec2 offset = ivec2(t & 1, t >> 1);
        ivec2 tap = clamp(base + offset, ivec2(0), ivec2(pc.extent) - 1);
        vec4 h = texelFetch(history_in, tap.y * int(pc.extent.x) + tap.x);
        bool same = h.y >= 1.0 && h.z > 0.0
                 && abs(h.z - previous_depth) <= HISTORY_DEPTH_TOLERANCE * previous_depth;
        float w = (offset.x == 1 ? f.x : 1.0 - f.x) * (offset.y == 1 ? f.y : 1.0 - f.y);
        w = same ? w : 0.0;
        weight += w;
        // Selected: a background texel's k_A and weight were never written.
        vec2 value = same ? h.xw : vec2(0.0);
#ifdef VKAO_WEIGHTED
        float ww = w * value.y;
        history_weight += ww;
        history_ao += ww * value.x;
#else
        history_ao += w * value.x;
#endif
        history_count = same ? min(history_count, h.y) : history_count;
    }
    History history;
    // Half the footprint must be the same surface, or the pixel starts again.
    history.valid = pc.history_valid != 0u && on_screen && weight >= 0.5;
    // Each frame's bilinear read blurs the history a little where the camera moves: a pixel
    // that moved by v pixels keeps at most max_frames / (1 + |v|) frames, so a still pixel
    // averages all of them and a fast-moving one stays sharp.
    float moved = length(at - (vec2(pixel) + 0.5));
    float most = max(2.0, pc.max_frames / (1.0 + moved));
    history.count = history.valid ? min(history_count + 1.0, most) : 1.0;
    history.ao = history_ao / max(weight, 0.5);
    history.weight = history_weight / max(weight, 0.5);
    return history;
}

// `current` (this frame's k_A of the pixel at linear depth `depth` > 0, and with weights its
// weight `current_weight`) averaged with the pixel's `history`; writes the pixel's new
// history texel at `index`.
float accumulate(History history, uint index, float depth, float current, float current_weight) {
    float a = 1.0 / history.count;
#ifdef VKAO_WEIGHTED
    // Numerator and denominator, each averaged over the frames as k_A is without weights.
    // A pixel starting again is this frame exactly, as without weights.
    float accumulated = current;
    float denominator = current_weight;
    if (history.valid) {
        denominator = mix(history.weight, current_weight, a);
        float numerator = mix(history.ao, current * current_weight, a);
        accumulated = denominator > 0.0 ? numerator / denominator : current;
    }
    history_out[index] = vec4(accumulated, history.count, depth, denominator);
#else
    float accumulated = history.valid ? mix(history.ao, current, a) : current;
    history_out[index] = vec4(accumulated, history.count, depth, 0.0);
#endif
    return accumulated;
}

#endif

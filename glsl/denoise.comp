#version 460
#include "ao_format.glsl"
#include "bilateral.glsl"
#include "controls.glsl"
// The one-pass depth-aware denoise: each pixel the weighted mean of the 5 x 5 pixels around
// it, in one dispatch (the separable blur takes two, with an image between them).
//
// Spatial weights: the tent (1/2, 1, 1, 1, 1/2) along each axis, whose taps fall on each of
// the four residues of a 4-pixel period with the same total weight. The kernels' noise
// repeats every 4 x 4 pixels, so on a plane the 16 directions of one pattern count equally
// and the pattern's own grain cancels exactly. Depth weights are those of the blur
// (bilateral.glsl), in two dimensions: the neighbour's depth is compared with the centre's
// depth carried along the centre's own surface slope in x and in y. So no weight
// crosses a depth step larger than that, and a plane of 1 stays exactly 1 (each weight
// times 1 is the weight). Background pixels neither give nor take AO (they stay exactly 1)
// and skip the loop. With CONTROLS the artistic controls are applied to the result.
//
// Built with VKAO_WEIGHTED (for gtao), each tap's weight is also multiplied by the pixel's
// own weight (the kernel's, gtao.comp): the mean is then the ratio
// of the pixels' visible sums over their unoccluded sums, as one pixel's slices are
// combined, instead of the mean of their ratios. A plane of 1 still stays exactly 1. It
// reads k_A and weight from one texel of the weight image (ao_format.glsl), not the AO
// image: one load a tap, as without weights.
//
// Built with VKAO_TEMPORAL it is also the accumulation (accumulate.glsl), in the same
// dispatch: each pixel's filtered value of this frame is averaged with its reprojected
// history, and the artistic controls apply to that average, so a frame of accumulation
// costs the history's reads and write, not a dispatch of its own. A pixel whose history
// holds its surface adds this frame under the 3 x 3 box, 9 taps instead of 25: the frames
// already average the pattern's directions, so the 5 x 5 tent on top of them smooths
// twice, and the box settles within 0.0008 of the 5 x 5 Gaussian it replaced on all but
// one bench scene, while what accumulation adds to the denoise on lavapipe falls from
// 14-21% of the kernel to 3-13% on the built-in scenes (docs/optimisation-log.md, "The
// 3 x 3 box for pixels with history"). A pixel starting again (a first frame, a
// disocclusion) takes the tent, as a frame alone: it has only this frame's samples. With
// weights, numerator and denominator are accumulated apart: this frame's k_A is the taps'
// weighted mean and its weight their mean weight.
//
// Each invocation denoises DENOISE_ROWS pixels, one above the other: their 5 x 5 windows
// overlap, so the invocation reads the 5 x (4 + DENOISE_ROWS) window around them once (for
// two pixels 62 reads: their centres' depths, and the window's 30 depths and 30 values,
// where a pixel alone read 55 with its centre and slopes), and each pixel weighs its own 25
// taps of it in the order a pixel alone would: the results are the same to the bit. The
// denoise took 25% less time on lavapipe for it; three or four rows took more (registers).
//
// With SHARED_TILE the group first loads its 8 x 16 pixels (8 x 8 DENOISE_ROWS) and two on
// each side, 12 x 20, into shared memory (for GPUs); without, every window reads the images
// (faster on CPU devices, as for the blur and the kernels). Both give identical results.
//
// Without VKAO_TEMPORAL it denoises only the region of pixels whose result is used (the
// view inside a guard band: pc.origin, pc.size), dispatched over that region alone; its taps
// still read the kernels' output around it. The accumulation denoises the whole image: its
// reprojection reads history anywhere in it.

layout(local_size_x = DENOISE_GROUP, local_size_y = DENOISE_GROUP) in;

layout(constant_id = SPEC_SHARED_SPAN) const bool SHARED_TILE = true;

const int GROUP = int(DENOISE_GROUP);
const int REACH = int(DENOISE_REACH);
const int ROWS = int(DENOISE_ROWS);
// The shared tile: the group's pixels and the reach around them.
const int TILE_WIDTH = GROUP + 2 * REACH;
const int TILE_HEIGHT = GROUP * ROWS + 2 * REACH;
// One invocation's window: its pixels and the reach around them.
const int WINDOW_WIDTH = 2 * REACH + 1;
const int WINDOW_HEIGHT = 2 * REACH + ROWS;

layout(set = 0, binding = 0, r32f) uniform readonly image2D linear_depth;
layout(set = 0, binding = 1, AO_IMAGE_FORMAT) uniform readonly image2D ao_in;
layout(set = 0, binding = 2, AO_IMAGE_FORMAT) uniform writeonly image2D ao_out;
#ifdef VKAO_WEIGHTED
layout(set = 0, binding = 3, WEIGHT_IMAGE_FORMAT) uniform readonly image2D weighted_in;
#define HISTORY_BINDING 4
#else
#define HISTORY_BINDING 3
#endif

#ifdef VKAO_TEMPORAL
#define MOTION_VECTOR_BINDING (HISTORY_BINDING + 2)
#include "accumulate.glsl"
#else
layout(push_constant) uniform DenoiseConstants {
    uvec2 extent;
    // The AO radius, world units.
    float world_radius;
    // The depth term's sharpness: the deviation tolerated is the above over this.
    float sharpness;
    // The artistic controls, read with CONTROLS: power, intensity, fade near and far.
    float power;
    float intensity;
    float fade_near;
    float fade_far;
    // The region denoised: its first pixel and its size.
    ivec2 origin;
    uvec2 size;
} pc;
#endif

// The first pixel of the region the dispatch covers, and the pixel after its last.
#ifdef VKAO_TEMPORAL
ivec2 region_origin() {
    return ivec2(0);
}
ivec2 region_end() {
    return ivec2(pc.extent);
}
#else
ivec2 region_origin() {
    return pc.origin;
}
ivec2 region_end() {
    return pc.origin + ivec2(pc.size);
}
#endif

#ifdef VKAO_WEIGHTED
#define Value vec2
const vec2 NO_VALUE = vec2(1.0);
#else
#define Value float
const float NO_VALUE = 1.0;
#endif

// A pixel's k_A (with weights: k_A and weight) inside the image.
Value load_value(ivec2 pixel) {
#ifdef VKAO_WEIGHTED
    return weighted_value(imageLoad(weighted_in, pixel));
#else
    return imageLoad(ao_in, pixel).r;
#endif
}

shared float tile_depth[TILE_WIDTH * TILE_HEIGHT];
// k_A, or with weights k_A and weight.
shared Value tile_ao[TILE_WIDTH * TILE_HEIGHT];

// The group's first pixel minus the reach: where its tile starts.
ivec2 tile_origin() {
    return region_origin() + ivec2(gl_WorkGroupID.xy) * ivec2(GROUP, GROUP * ROWS) - REACH;
}

bool inside(ivec2 pixel) {
    return all(greaterThanEqual(pixel, ivec2(0))) && all(lessThan(pixel, ivec2(pc.extent)));
}

// Called by every thread of the group, before any return.
void load_tile() {
    if (!SHARED_TILE) {
        return;
    }
    for (int i = int(gl_LocalInvocationIndex); i < TILE_WIDTH * TILE_HEIGHT;
         i += GROUP * GROUP) {
        ivec2 pixel = tile_origin() + ivec2(i % TILE_WIDTH, i / TILE_WIDTH);
        bool in_image = inside(pixel);
        tile_depth[i] = in_image ? imageLoad(linear_depth, pixel).r : 0.0;
        tile_ao[i] = in_image ? load_value(pixel) : NO_VALUE;
    }
    barrier();
}

int tile_index(ivec2 pixel) {
    ivec2 at = pixel - tile_origin();
    return at.y * TILE_WIDTH + at.x;
}

// Linear depth within the reach of the group's pixels (0 outside the image).
float depth_at(ivec2 pixel) {
    if (SHARED_TILE) {
        return tile_depth[tile_index(pixel)];
    }
    return inside(pixel) ? imageLoad(linear_depth, pixel).r : 0.0;
}

// The noisy AO (with weights: and its weight) within the reach; outside the image any
// value (its weight is 0).
Value value_at(ivec2 pixel) {
    if (SHARED_TILE) {
        return tile_ao[tile_index(pixel)];
    }
    return load_value(clamp(pixel, ivec2(0), ivec2(pc.extent) - 1));
}

// The tent's weight at an offset of -2 to 2.
float tent(int offset) {
    return abs(offset) == REACH ? 0.5 : 1.0;
}

// Taps summed under one set of spatial weights.
struct Taps {
    // Of each tap's value times its weight, and of the weights (with the kernel's weights
    // multiplied in).
    float sum;
    float weights;
    // Of the spatial weights alone.
    float spatial;
};

void add_tap(inout Taps taps, float w, Value value) {
    taps.spatial += w;
#ifdef VKAO_WEIGHTED
    w *= value.y;
    taps.sum += w * value.x;
#else
    taps.sum += w * value;
#endif
    taps.weights += w;
}

// The taps' mean value; the centre weighs 1 (times its weight, never 0), so weights > 0.
float mean_of(Taps taps) {
    return clamp(taps.sum / taps.weights, 0.0, 1.0);
}

// The invocation's window: depth (0 off the image) and value of each of its pixels, row by
// row from its first pixel minus the reach.
float window_depth[WINDOW_WIDTH * WINDOW_HEIGHT];
Value window_value[WINDOW_WIDTH * WINDOW_HEIGHT];

// The window's entry at `offset` from the invocation's `row`-th pixel.
int window_index(int row, ivec2 offset) {
    return (row + REACH + offset.y) * WINDOW_WIDTH + REACH + offset.x;
}

// The denoised value of the invocation's `row`-th pixel, `pixel`, on geometry (`depth` > 0).
float denoise_pixel(ivec2 pixel, int row, float depth) {
    float right = window_depth[window_index(row, ivec2(1, 0))];
    float left = window_depth[window_index(row, ivec2(-1, 0))];
    float below = window_depth[window_index(row, ivec2(0, 1))];
    float above = window_depth[window_index(row, ivec2(0, -1))];
    vec2 centre_slope = vec2(surface_slope(depth, right, left),
                             surface_slope(depth, below, above));
    float inv_tolerance = inverse_tolerance(depth, pc.world_radius, pc.sharpness);
#ifdef VKAO_TEMPORAL
    // A pixel starting again is the frame alone's denoise; one whose history holds it adds
    // this frame under the 3 x 3 box.
    uint index = uint(pixel.y) * pc.extent.x + uint(pixel.x);
    History history = reprojected_history(pixel, depth);
    bool settled = history.valid;
#else
    bool settled = false;
#endif
    Taps taps = Taps(0.0, 0.0, 0.0);
    // No branch in the loop: a background neighbour (depth 0) gets weight 0 by a select. A
    // settled pixel's box is the tent's inner 3 x 3, whose weights are all 1.
    int reach = settled ? 1 : REACH;
    for (int dy = -reach; dy <= reach; ++dy) {
        for (int dx = -reach; dx <= reach; ++dx) {
            ivec2 offset = ivec2(dx, dy);
            int at = window_index(row, offset);
            float d = window_depth[at];
            float deviation = abs(d - (depth + dot(centre_slope, vec2(offset))));
            float spatial = tent(dx) * tent(dy);
            float w = d > 0.0 ? spatial * max(0.0, 1.0 - deviation * inv_tolerance) : 0.0;
            add_tap(taps, w, window_value[at]);
        }
    }
#ifdef VKAO_TEMPORAL
    // With weights, the frame's weight is the taps' mean weight.
    float mean_weight = taps.weights / taps.spatial;
    float result = accumulate(history, index, depth, mean_of(taps), mean_weight);
#else
    float result = mean_of(taps);
#endif
    if (CONTROLS) {
        vec4 controls = vec4(pc.power, pc.intensity, pc.fade_near, pc.fade_far);
        result = apply_controls(result, depth, controls);
    }
    return result;
}

// Whether `pixel` is one this dispatch writes.
bool denoised_here(ivec2 pixel) {
    return inside(pixel) && all(lessThan(pixel, region_end()));
}

void main() {
    load_tile();
    ivec2 first = region_origin() + ivec2(gl_GlobalInvocationID.xy) * ivec2(1, ROWS);
    // Background pixels (and those outside the region) need no window: with none of the
    // invocation's pixels on geometry it is not read.
    float centre_depth[ROWS];
    bool any_geometry = false;
    for (int row = 0; row < ROWS; ++row) {
        ivec2 pixel = first + ivec2(0, row);
        centre_depth[row] = denoised_here(pixel) ? depth_at(pixel) : 0.0;
        any_geometry = any_geometry || centre_depth[row] > 0.0;
    }
    if (any_geometry) {
        for (int i = 0; i < WINDOW_WIDTH * WINDOW_HEIGHT; ++i) {
            ivec2 pixel = first + ivec2(i % WINDOW_WIDTH, i / WINDOW_WIDTH) - REACH;
            window_depth[i] = depth_at(pixel);
            window_value[i] = value_at(pixel);
        }
    }
    for (int row = 0; row < ROWS; ++row) {
        ivec2 pixel = first + ivec2(0, row);
        if (!denoised_here(pixel)) {
            continue;
        }
        float depth = centre_depth[row];
        float result = 1.0;
#ifdef VKAO_TEMPORAL
        if (!(depth > 0.0)) {
            forget_pixel(uint(pixel.y) * pc.extent.x + uint(pixel.x));
        }
#endif
        if (depth > 0.0) {
            result = denoise_pixel(pixel, row, depth);
        }
        imageStore(ao_out, pixel, ao_texel(result));
    }
}

// Horizon search shared by hbao and gtao: the projected radius with its clamp, per-pixel
// direction rotation and step jitter, and depth samples with the thickness model.
// Includes the headers it uses (each has an include guard).
//
// Thickness: a depth buffer is a heightfield; each sample here is instead a slab from its
// front surface to `pc.thickness` behind it along the view ray. A slab blocks exactly the
// directions between its front and back points, so light passes under a thin occluder.
// Each direction keeps a 32-sector occlusion mask (Therrien et al. 2023, "Screen Space
// Indirect Lighting with Visibility Bitmask") instead of a single horizon, so slabs that
// do not touch are each counted once. With pc.thickness = 0 (infinitely thick) every slab
// reaches down to the tangent plane and the mask is the classic horizon.

#ifndef VKAO_HORIZON_GLSL
#define VKAO_HORIZON_GLSL

#include "ao_inputs.glsl"
#include "depth_tile.glsl"
#include "sampling.glsl"
#include "view.glsl"

// The radius in pixels at a linear depth, clamped to the maximum.
float horizon_radius_px(float depth) {
    float px = world_to_pixels(pc.radius, depth, vec2(pc.extent), pc.frustum);
    return min(px, pc.max_radius_px);
}

// The start offset of the steps, in [0, 1): a permutation of the rotation pattern, so that
// jitter and rotation are decorrelated, shifted by the frame's jitter noise.
float step_jitter(ivec2 pixel) {
    // The pattern's entry at index (4 y + x) * 7 + 5 mod 16 instead of 4 y + x.
    uint index = (uint(pixel.y & 3) * 4u + uint(pixel.x & 3)) * 7u + 5u;
    float fixed_jitter = (float(bayer4(ivec2(index & 3u, (index >> 2u) & 3u))) + 0.5) / 16.0;
    return shifted(fixed_jitter, pc.jitter_noise);
}

// A depth sample along a screen direction: its front view point, and whether it counts
// (false for the centre pixel itself, off screen, or background).
struct HorizonSample {
    vec3 front;
    bool valid;
};

// Without branches: CPU devices run every branch of a loop body for all the lanes of a
// vector anyway, and pay for each branch in masks and blends; an invalid sample reads a
// clamped pixel and its result is dropped by the caller's final select.
// `screen` is kernel_screen(), read once per pixel.
HorizonSample horizon_sample(ivec2 centre, vec2 direction, float distance_px, Screen screen) {
    ivec2 pixel = ivec2(floor(vec2(centre) + 0.5 + direction * distance_px));
    ivec2 inside = clamp(pixel, ivec2(0), ivec2(screen.extent) - 1);
    float depth = tile_depth_inside(inside);
    HorizonSample result;
    result.front = view_position(vec2(inside) + 0.5, depth, screen.size, screen.frustum);
    result.valid = pixel == inside && pixel != centre && depth > 0.0;
    return result;
}

// The back of a sample's slab, the point `thickness` (pc.thickness, which kernels read once
// before their loops: inside a loop a push constant read costs a per-lane load on CPU
// devices) behind the sample's front along its view ray, seen from the shaded point: the
// height of b = back - point above the plane of `normal`, and |b|^2, so that
// height / sqrt(r2) is the sine of its elevation. `h` is the front minus the shaded point
// and `height` = normal . h. With u the unit view ray through the front, normal . b and
// |b|^2 = |h|^2 + T (2 h . u + T) follow from values the caller has.
struct SlabBack {
    float height;
    float r2;
};

SlabBack slab_back(vec3 normal, vec3 front, vec3 h, float height, float thickness) {
    vec3 ray = ORTHOGRAPHIC ? vec3(0.0, 0.0, -1.0) : front * inversesqrt(dot(front, front));
    SlabBack finite = SlabBack(height + thickness * dot(normal, ray),
                               dot(h, h) + thickness * (2.0 * dot(h, ray) + thickness));
    // Infinitely thick: the back is at infinity along the view ray, in the direction of the
    // front itself (of the view axis for an orthographic projection).
    vec3 far_direction = ORTHOGRAPHIC ? vec3(0.0, 0.0, -1.0) : front;
    SlabBack infinite = SlabBack(dot(normal, far_direction), dot(far_direction, far_direction));
    return thickness > 0.0 ? finite : infinite;
}

const uint SECTORS = 32u;

// The sectors whose centres lie in [lo, hi], positions measured in sector widths from the
// start of the mask (sector i has its centre at i + 0.5).
uint sector_span(float lo, float hi) {
    float first = max(ceil(lo - 0.5), 0.0);
    float last = min(floor(hi - 0.5), float(SECTORS) - 1.0);
    // No branch for an empty span: its count is 0, and the shift stays under 32 (a shift by
    // 32 or more has no defined result).
    uint count = uint(max(last - first + 1.0, 0.0));
    uint bits = count >= 32u ? 0xFFFFFFFFu : ((1u << count) - 1u);
    return bits << uint(min(first, float(SECTORS) - 1.0));
}

// The sectors of a mask of SECTORS sectors of width 1 / `inv_width`, starting at `start`,
// whose centres lie in [lo, hi] (the reciprocal, once per pixel, saves two divisions a
// sample).
uint sector_bits(float lo, float hi, float start, float inv_width) {
    return sector_span((lo - start) * inv_width, (hi - start) * inv_width);
}

// acos(x) for x in [-1, 1] within 6.8e-5 radians (Abramowitz and Stegun 4.4.45): a sqrt and
// three multiply-adds where the library acos costs several times that; the error is about a
// thousandth of gtao's narrowest sector (1/16 rad wide, at the normal).
float fast_acos(float x) {
    float a = abs(x);
    float r = sqrt(1.0 - a) * (1.5707288 + a * (-0.2121144 + a * (0.0742610 - 0.0187293 * a)));
    return x >= 0.0 ? r : PI - r;
}

// Unit vector, or zero for a zero vector (never NaN).
vec3 safe_normalize(vec3 v) {
    float len = length(v);
    return len > 0.0 ? v / len : vec3(0.0);
}

#endif

// Horizon search shared by hbao and gtao: the projected radius with its clamp, per-pixel
// direction rotation and step jitter, and depth samples with the thickness model.
// Requires ao_inputs.glsl, depth_tile.glsl, view.glsl and sampling.glsl.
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

// The radius in pixels at a linear depth, clamped to the maximum.
float horizon_radius_px(float depth) {
    float px = world_to_pixels(pc.radius, depth, vec2(pc.extent), pc.proj_scale);
    return min(px, pc.max_radius_px);
}

// The start offset of the steps, in [0, 1): a permutation of the rotation pattern, so that
// jitter and rotation are decorrelated.
float step_jitter(ivec2 pixel) {
    uint index = uint(pixel.y & 3) * 4u + uint(pixel.x & 3);
    return (ROTATION_PATTERN[(index * 7u + 5u) & 15u] + 0.5) / 16.0;
}

// A depth sample along a screen direction: its front view point. False when the sample is
// the centre pixel itself, off screen, or background.
bool horizon_sample(ivec2 centre, vec2 direction, float distance_px, out vec3 front) {
    ivec2 pixel = ivec2(floor(vec2(centre) + 0.5 + direction * distance_px));
    if (pixel == centre) {
        return false;
    }
    if (any(lessThan(pixel, ivec2(0))) || any(greaterThanEqual(pixel, ivec2(pc.extent)))) {
        return false;
    }
    float depth = tile_depth_inside(pixel);
    if (!(depth > 0.0)) {
        return false;
    }
    front = view_position(vec2(pixel) + 0.5, depth, vec2(pc.extent), pc.proj_scale);
    return true;
}

// The back of a sample's slab, `pc.thickness` behind its front along the view ray. Kernels
// compute it only for samples that pass their cheaper tests.
vec3 slab_back(vec3 front) {
    // Infinitely thick: the back is at infinity along the view ray.
    return pc.thickness > 0.0 ? front * (1.0 + pc.thickness / length(front)) : front * 1e30;
}

const uint SECTORS = 32u;

// The sectors whose centres lie in [lo, hi], positions measured in sector widths from the
// start of the mask (sector i has its centre at i + 0.5).
uint sector_span(float lo, float hi) {
    float first = max(ceil(lo - 0.5), 0.0);
    float last = min(floor(hi - 0.5), float(SECTORS) - 1.0);
    if (!(last >= first)) {
        return 0u;
    }
    uint count = uint(last - first) + 1u;
    uint bits = count >= 32u ? 0xFFFFFFFFu : ((1u << count) - 1u);
    return bits << uint(first);
}

// The sectors of a mask of SECTORS sectors of `width`, starting at `start`, whose centres
// lie in [lo, hi].
uint sector_bits(float lo, float hi, float start, float width) {
    return sector_span((lo - start) / width, (hi - start) / width);
}

// acos(x) for x in [-1, 1] within 6.8e-5 radians (Abramowitz and Stegun 4.4.45): a sqrt and
// three multiply-adds where the library acos costs several times that; the error is under a
// thousandth of a sector.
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

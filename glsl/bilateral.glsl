// The depth term the blur (blur.comp) and the one-pass denoise (denoise.comp) share: a
// neighbour's weight falls to zero at a deviation from the centre's own plane of the smaller
// of 2% of the centre depth and a tenth of the AO radius, over the sharpness. Both scale
// with the scene, so the filters behave the same at any scale, and the radius term keeps
// steps that are small against the distance but large against R (a kerb seen from afar)
// apart.

#ifndef VKAO_BILATERAL_GLSL
#define VKAO_BILATERAL_GLSL

const float DEPTH_TOLERANCE = 0.02;
const float RADIUS_TOLERANCE = 0.1;

// 1 / the deviation at which a weight reaches zero, at centre depth `depth`.
float inverse_tolerance(float depth, float world_radius, float sharpness) {
    return (1.0 / min(DEPTH_TOLERANCE * depth, RADIUS_TOLERANCE * world_radius)) * sharpness;
}

// The centre's slope along one axis from its neighbours' depths `ahead` and `behind` (0 off
// geometry): the smaller step, so that it comes from its own surface; 0 with neither on
// geometry.
float surface_slope(float depth, float ahead, float behind) {
    float df = ahead > 0.0 ? ahead - depth : 3.4e38;
    float db = behind > 0.0 ? depth - behind : 3.4e38;
    return min(abs(df), abs(db)) >= 3.4e38 ? 0.0 : (abs(df) <= abs(db) ? df : db);
}

#endif

// How far depth quantisation alone can lift a sample above a pixel's tangent plane, so that
// the occlusion tests of every kernel ignore what the depth format cannot resolve: an open
// plane stays exactly 1 in D16 as in D32 (src/view/depth_error.rs computes the push constants).
// Includes the headers it uses (each has an include guard).

#ifndef VKAO_DEPTH_ERROR_GLSL
#define VKAO_DEPTH_ERROR_GLSL

#include "ao_inputs.glsl"
#include "view.glsl"

// The coefficients of the depth buffer's error (push constants, read once per pixel where
// samples use them).
struct DepthErrorModel {
    float sq;
    float lin;
    float constant;
};

DepthErrorModel depth_error_model() {
    return DepthErrorModel(pc.depth_error_sq, pc.depth_error_lin, pc.depth_error_const);
}

// The largest error of a linear depth `depth` read from the depth buffer of `model`.
float depth_error_of(DepthErrorModel model, float depth) {
    return depth * (depth * model.sq + model.lin) + model.constant;
}

// The same for the kernel's own depth buffer, once per pixel.
float depth_error(float depth) {
    return depth_error_of(depth_error_model(), depth);
}

// The most quantisation can move a sample point of a pixel at linear depth `depth` against
// the depth buffer behind it, before the buffer's own error there (which the test adds per
// sample): the error of the pixel's own depth, which places the point, and again for the
// depth slope its bias is made from. For ssao and hemi.
float point_tolerance(float depth) {
    return 2.0 * depth_error(depth);
}

// The most a point `radius_px` pixels from a pixel at linear depth `depth` can appear above
// (or below) the pixel's tangent plane through quantisation: the errors of both depths (the
// point's at most that reach deeper) and the tilt of the normal reconstructed from neighbours
// one pixel away (two errors across a pixel) over that many pixels. Once per pixel; a few
// ten-thousandths of R in D32 under standard Z at a thousand times the near plane, and what
// D16 cannot resolve in D16.
float plane_tolerance(float depth, float radius_px) {
    float pixel_width = (ORTHOGRAPHIC ? 2.0 : 2.0 * depth) / (pc.frustum.scale.y * float(pc.extent.y));
    float own = depth_error(depth);
    return own + depth_error(depth + radius_px * pixel_width) + 2.0 * own * radius_px;
}

#endif

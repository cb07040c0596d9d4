// View-space reconstruction and projection for kernels that read linear depth.
//
// A perspective projection (src/view/projection.rs, Frustum) maps view space (x, y, z),
// z < 0, to ndc = (sx * x, -sy * y) / -z + offset with scale = (sx, sy) = (focal / aspect,
// focal); an orthographic one (ORTHOGRAPHIC, a specialization constant) to
// ndc = (sx * x, -sy * y) + offset, so that view rays are parallel and a world length
// covers the same pixels at every depth. The offset is where the view axis lands: 0 for a
// centred frustum, a TAA jitter or an asymmetric frustum otherwise. Vulkan's ndc y points
// down, so row 0 is the top. Linear depth is L = -z. Everything here is in world units, so
// kernels that compare against the radius stay scale-invariant.

#ifndef VKAO_VIEW_GLSL
#define VKAO_VIEW_GLSL

layout(constant_id = SPEC_ORTHOGRAPHIC) const bool ORTHOGRAPHIC = false;

// The push constants' layout of src/view/projection.rs's Frustum.
struct Frustum {
    vec2 scale;
    vec2 offset;
};

// The view point seen through a continuous pixel position (pixel centres at +0.5).
// The reciprocals depend only on the push constants, so the compiler computes them once
// per invocation instead of two divisions per call.
vec3 view_position(vec2 pixel, float depth, vec2 extent, Frustum frustum) {
    vec2 ndc = pixel * (2.0 / extent) - (1.0 + frustum.offset);
    vec2 xy = ndc * (ORTHOGRAPHIC ? 1.0 : depth) * (1.0 / frustum.scale);
    return vec3(xy.x, -xy.y, -depth);
}

// The continuous pixel position of a view point in front of the camera (-v.z > 0).
vec2 project_to_pixel(vec3 v, vec2 extent, Frustum frustum) {
    vec2 ndc = vec2(v.x * frustum.scale.x, -v.y * frustum.scale.y) / (ORTHOGRAPHIC ? 1.0 : -v.z);
    return ((ndc + frustum.offset) * 0.5 + 0.5) * extent;
}

// Pixels covered by a world length at a linear depth (vertically).
float world_to_pixels(float length, float depth, vec2 extent, Frustum frustum) {
    return length * frustum.scale.y * 0.5 * extent.y / (ORTHOGRAPHIC ? 1.0 : depth);
}

// The unit direction from a view point `v` towards the eye: along the view axis for an
// orthographic projection.
vec3 towards_eye(vec3 v) {
    return ORTHOGRAPHIC ? vec3(0.0, 0.0, 1.0) : -v / max(length(v), 1e-30);
}

// How much larger a pixel is at linear depth `sample_depth` than at `depth`: 1 for an
// orthographic projection.
float depth_magnification(float sample_depth, float depth) {
    return ORTHOGRAPHIC ? 1.0 : sample_depth / depth;
}

#endif

#version 460
// GTAO (Jimenez et al. 2016, "Practical Realtime Strategies for Accurate Indirect
// Occlusion"): D slices through the view vector, rotated per pixel; in each, samples on both
// sides from S jittered steps within the projected radius, the normal projected into the
// slice, and the cosine-weighted visible arc integrated in closed form, so the result
// estimates k_A of the ground-truth definition. What occludes is the part of each sample's
// slab inside the R-sphere (clip_slab), as the ground truth counts occluders within R: a
// sample whose front lies beyond R may still occlude, and a slab leaving the sphere shrinks
// to nothing, so no sample pops in or out.
//
// The slice's visible half-disk, angles t in [n - pi/2, n + pi/2] from the view vector
// (n: the projected normal's angle), is split into 32 sectors, uniform in the squared cosine
// of the angle from the projected normal on each side (sector_position); each sample
// occludes the sectors between its slab's front and back (horizon.glsl), and the visible
// arc is the closed-form integral over the sectors left open (the whole arc less that over
// the occluded runs). With infinite thickness this is the classic two-horizon GTAO, clipped to R.
//
// The slices' sum is divided by what it would be with nothing occluded (which is 1 only in
// expectation over slice angles): a ratio estimator of the same k_A that is exactly 1 on an
// open surface whatever the slice count, where the plain sum over a few slices scatters
// between about 0.94 and 1.1 (peers clamp the excess, which hides real occlusion).
// Off the view axis each slice reaches as far as the R-sphere's projection does along it,
// and weighs what its share of the turn about the view ray is (slice_stretch2).
//
// With HALF_SLICES (under temporal accumulation) each slice is a half: its samples lie on
// one side only, as many as both sides' steps together (the host doubles the steps), the
// slices spread over a whole turn instead of half of one, and each integrates its own
// half-arc, from the projected normal to the tangent on that side. Successive frames turn
// the slices, so their halves still cover every direction on both sides; what a frame's
// samples gain is twice the density along their side, against the bias that averaging over
// frames cannot remove: a slice's occlusion is the union of its steps' slabs, and what
// falls between steps is missed in every frame (docs/optimisation-log.md, "gtao's half
// slices under accumulation"). The weight below makes the halves' average over frames the
// ratio of their sums, as whole slices are.
//
// That denominator, per slice (KERNEL_WEIGHT, binding after the others), is the pixel's
// weight: the accumulation and the one-pass denoise average k_A weighted by it, so that
// their average over pixels and frames of a slice each is the ratio of the sums over all
// those slices, as one pixel's many slices are, not the mean of per-slice ratios (which a
// slice's unoccluded arc, varying with its direction on a tilted surface, biases:
// docs/optimisation-log.md, "gtao's weights").
#define KERNEL_WEIGHT
#include "ao_inputs.glsl"
#include "depth_tile.glsl"
#include "view.glsl"
#include "sampling.glsl"
#include "normal_input.glsl"
#include "horizon.glsl"
#include "depth_error.glsl"
#include "bent_normals.glsl"

const float HALF_PI = 1.5707963267949;

layout(constant_id = SPEC_HALF_SLICES) const bool HALF_SLICES = false;

// The signed integral from 0 to t of |sin u| cos(u - n) du: the cosine-weighted visible arc
// of Jimenez et al. eq. 10, extended to negative angles. Increasing on [n - pi/2, n + pi/2].
// `cos_n` and `sin_n` are cos(n) and sin(n), the same for a whole slice.
float arc_integral(float t, float n, float cos_n, float sin_n) {
    float a = 0.25 * (-cos(2.0 * t - n) + cos_n + 2.0 * t * sin_n);
    return t < 0.0 ? -a : a;
}

// The signed integrals from 0 to t of |sin u| cos(u - n) times cos u and times sin u: the
// components, along the view vector and along the slice's direction across it, of the
// cosine-weighted directions of the arc (for the bent normal; same sign rule as
// arc_integral).
vec2 arc_moments(float t, float cos_n, float sin_n) {
    float c = cos(t);
    float s = sin(t);
    float c3 = c * c * c;
    float s3 = s * s * s;
    vec2 m = vec2(cos_n * (1.0 - c3) + sin_n * s3,
                  cos_n * s3 + sin_n * (2.0 - 3.0 * c + c3)) / 3.0;
    return t < 0.0 ? -m : m;
}

// Sectors are uniform in the squared cosine of the angle from the projected normal, c^2, on
// each side: position 16 (1 + side (1 - c^2)) from the slice's start, the normal at 16, the
// tangents at 0 and 32. For a normal facing the camera each sector then holds the same
// share of the cosine-weighted arc (the integrand sin(u) cos(u) is d(c^2) / 2), and a
// sample's position needs no root or arc cosine: c^2 = (N . h)^2 / (|h|^2 |projected N|^2).
// Directions below the tangent plane (c <= 0) sit at the tangent.
// `height` is N . h of the direction, `inv_r2_plen2` 1 / (|h|^2 |projected N|^2).
float sector_position(float height, float inv_r2_plen2, float side) {
    float c2 = height > 0.0 ? clamp(height * height * inv_r2_plen2, 0.0, 1.0) : 0.0;
    return 0.5 * float(SECTORS) * (1.0 + side * (1.0 - c2));
}

// The slice angle (from the view vector) of the boundary at `position` sectors: the inverse
// of sector_position, n + side asin(sqrt(q)) with q = |position - 16| / 16 = 1 - c^2.
float boundary_angle(float position, float n) {
    float half_mask = 0.5 * float(SECTORS);
    float side = position >= half_mask ? 1.0 : -1.0;
    float sine = sqrt(abs(position - half_mask) / half_mask);
    return n + side * (HALF_PI - fast_acos(sine));
}

// How a slice through the unit screen direction `slice_dir` (view space, z = 0) sits
// around the unit direction `view_dir` from the shaded point to the eye: the factor
// 1 / (1 - (v . d)^2) that both the slice's reach and its weight take. Off the view axis
//  - the R-sphere projects to an ellipse, stretched along the radial direction by 1 / cos
//    of the ray's angle off the axis: from its centre it reaches radius_px / sqrt(1 -
//    (v . d)^2) along d. Steps spread over radius_px alone miss occluders within R towards
//    the edges of the image (up to 1.55 times as far out in the corners of a 16:9 view 60
//    degrees high). radius_px is clamped to max_radius_px before the stretch;
//  - slices spaced evenly in screen angle are not spaced evenly in their angle psi about
//    v, which the slice integral of Jimenez et al. assumes: dpsi / dphi = |v_z| / (1 -
//    (v . d)^2), so a slice is weighted by that. Unweighted, the slices along the radial
//    direction count for too little (by cos of the angle off the axis: 0.77 at 40 degrees)
//    and those across it for too much, and a floor seen in the lower part of the view
//    reads too bright under the wall behind it.
// For an orthographic projection v . d = 0 and v_z = 1: no stretch, every weight 1. The
// factor is capped at 16 (a ray 75 degrees off the axis), so that an extreme field of view
// cannot spread the steps without bound. hbao keeps radius_px and even directions: with
// its few steps a direction and its falloff, the stretch and the weights each made its
// medium preset worse over the real set (docs/methods.md).
const float MAX_SLICE_STRETCH2 = 16.0;

float slice_stretch2(vec3 view_dir, vec3 slice_dir) {
    float along = dot(view_dir, slice_dir);
    return 1.0 / max(1.0 - along * along, 1.0 / MAX_SLICE_STRETCH2);
}

// What a sample is tested against, read from the push constants once per pixel (inside a
// loop, a push constant read costs a per-lane load on CPU devices).
struct SampleLimits {
    float r2_max;
    float sin_bias_sq;
    float thickness;
    // How high above the tangent plane depth quantisation alone can lift a sample.
    float tolerance;
    // Steps per side of a slice.
    uint steps;
    Screen screen;
};

SampleLimits sample_limits(float depth, float radius_px) {
    float r2_max = pc.radius * pc.radius;
    return SampleLimits(r2_max, pc.sin_bias * pc.sin_bias, pc.thickness,
                        plane_tolerance(depth, radius_px), pc.steps, kernel_screen());
}

// The part of a sample's slab inside the R-sphere around the shaded point: the slab runs
// from its front (h from the shaded point) along the unit view ray u for `thickness` (0:
// without end); the points h + s u with |h + s u| < R have s between the roots of
// s^2 + 2 (h . u) s + |h|^2 - R^2. Returns the clipped ends' heights above the tangent plane
// and squared distances (as SlabBack), and whether any part is inside.
struct ClippedSlab {
    SlabBack near_end;
    SlabBack far_end;
    bool inside;
};

ClippedSlab clip_slab(vec3 normal, vec3 front, vec3 h, float height, float r2, float thickness,
                      float r2_max) {
    vec3 ray = ORTHOGRAPHIC ? vec3(0.0, 0.0, -1.0) : front * inversesqrt(dot(front, front));
    float hu = dot(h, ray);
    float nu = dot(normal, ray);
    float discriminant = hu * hu - r2 + r2_max;
    float root = sqrt(max(discriminant, 0.0));
    float s0 = max(-hu - root, 0.0);
    float s1 = thickness > 0.0 ? min(-hu + root, thickness) : -hu + root;
    ClippedSlab clipped;
    clipped.near_end = SlabBack(height + s0 * nu, r2 + s0 * (2.0 * hu + s0));
    clipped.far_end = SlabBack(height + s1 * nu, r2 + s1 * (2.0 * hu + s1));
    clipped.inside = discriminant > 0.0 && s1 > s0;
    return clipped;
}

// The sectors the sample `distance_px` pixels along `direction` occludes on `side` (+1 or
// -1) of the slice; 0 when it does not occlude.
uint sample_sectors(ivec2 pixel, vec3 position, vec3 normal, float inv_plen2,
                    vec2 direction, float side, float distance_px, SampleLimits limits) {
    HorizonSample sample_point = horizon_sample(pixel, direction, distance_px, limits.screen);
    vec3 front = sample_point.front;
    vec3 h = front - position;
    float height = dot(normal, h);
    float r2 = dot(h, h);
    // What of the sample's slab lies within R occludes: a slab whose front lies beyond R
    // may still pass through the sphere (a wall seen edge-on, a table top seen from below
    // its rim), and one that leaves the sphere occludes less and less as it goes, with no
    // step to pop (the distance falloff peers need when they drop a sample beyond R).
    ClippedSlab slab = clip_slab(normal, front, h, height, r2, limits.thickness, limits.r2_max);
    // Samples at or below the bias angle above the tangent plane do not occlude (nor the
    // shaded point itself, whose values are not numbers), nor those no higher than depth
    // quantisation can lift a point of the plane: selected, not branched around
    // (horizon_sample). With a bias of 0 or more, height > bias |h| is height > 0 and
    // height^2 > bias^2 |h|^2.
    bool occludes = sample_point.valid && r2 > 0.0 && slab.inside
                 && height > limits.tolerance && height * height > limits.sin_bias_sq * r2;
    // A point's angle in the slice from its elevation above the tangent plane: within the
    // slice, sin(elevation above the slice's tangent) = N . h / (|h| |projected N|), the
    // cosine of the angle from the projected normal. Samples sit at pixel centres, up to
    // half a pixel off the slice plane; measured this way an open plane's own samples lie
    // exactly on the tangent (angles measured from the view vector would tilt them above
    // it). An end on the shaded point itself (or rounded past it) is taken at the tangent.
    SlabBack a = slab.near_end;
    SlabBack b = slab.far_end;
    float a_at = sector_position(a.height, a.r2 > 0.0 ? inv_plen2 / a.r2 : 0.0, side);
    float b_at = sector_position(b.height, b.r2 > 0.0 ? inv_plen2 / b.r2 : 0.0, side);
    uint span = sector_span(min(a_at, b_at), max(a_at, b_at));
    return occludes ? span : 0u;
}

// The sectors a slice's samples occlude, both sides in one loop (they share each step's
// distance). Step s lies at 1 + (R - 1) t^1.5 pixels, t = (s + jitter) / steps: at least a
// pixel out, so that no step lands on the pixel itself (as XeGTAO's minimum offset), and
// denser near the pixel, where a nearby occluder's elevation changes fastest with distance,
// but less so than XeGTAO's t^2, which leaves the outer part of R (the tops of walls) to a
// single step. Against the reference, t^1.5 beats t^2 on every bench scene; t and sqrt(t)
// do better on walls and boxes but worse on organic models (docs/optimisation-log.md).
// A half slice (HALF_SLICES) takes its steps on the `direction` side alone.
uint occlude_slice(ivec2 pixel, vec3 position, vec3 normal, float inv_plen2,
                   vec2 direction, float radius_px, float jitter, SampleLimits limits) {
    uint mask = 0u;
    float inv_steps = 1.0 / float(limits.steps);
    for (uint s = 0u; s < limits.steps; ++s) {
        float t = (float(s) + jitter) * inv_steps;
        float distance_px = mix(1.0, radius_px, t * sqrt(t));
        mask |= sample_sectors(pixel, position, normal, inv_plen2, direction, 1.0,
                               distance_px, limits);
        if (!HALF_SLICES) {
            mask |= sample_sectors(pixel, position, normal, inv_plen2, -direction, -1.0,
                                   distance_px, limits);
        }
    }
    return mask;
}

// k_A of the pixel, and in `bent` the cosine-weighted mean of the directions of the arcs
// its slices left open. The slices estimate the integral of the cosine-weighted directions
// over the hemisphere (each slice's arc weighted by |sin t|, the slices spread over half a
// turn, pi / D apart, or half slices over a whole turn, 2 pi / D apart); of the open ones
// it takes the whole hemisphere's, exactly (2 pi / 3) n, less the slices' estimate of the
// occluded ones. A slice's arc lies in its own plane, so from one slice the open
// directions alone would give a vector in that plane, tens of degrees off; the occluded
// part is what the samples measure, and an open surface gets its normal exactly.
float gtao_visibility(ivec2 pixel, float depth, float radius_px, out vec3 bent) {
    vec2 extent = vec2(pc.extent);
    vec3 position = view_position(vec2(pixel) + 0.5, depth, extent, pc.frustum);
    vec3 normal = shading_normal(pixel, position);
    vec3 view_dir = towards_eye(position);
    // Slices cover half a turn (each has two sides), half slices a whole turn.
    float span = HALF_SLICES ? 2.0 * PI : PI;
    float rotation = pixel_rotation(pixel, pc.rotation_noise) * (span / (2.0 * PI));
    float jitter = step_jitter(pixel);
    SampleLimits limits = sample_limits(depth, radius_px);
    float visible = 0.0;
    float unoccluded = 0.0;
    vec3 occluded_directions = vec3(0.0);
    // From the pixel's rotation in steps of span / D: the slice direction turns by a fixed
    // rotation each slice, with no per-slice trigonometry.
    vec2 slice_cs = rotation_by(rotation) * vec2(1.0, 0.0);
    uint slices = pc.directions;
    mat2 next_slice = rotation_by(span / float(slices));
    for (uint d = 0u; d < slices; ++d, slice_cs = next_slice * slice_cs) {
        // Screen y points down, view y up.
        vec2 screen_dir = vec2(slice_cs.x, -slice_cs.y);
        vec3 slice_dir = vec3(slice_cs, 0.0);
        float stretch2 = slice_stretch2(view_dir, slice_dir);
        vec3 ortho = slice_dir - dot(slice_dir, view_dir) * view_dir;
        vec3 axis = safe_normalize(cross(ortho, view_dir));
        vec3 projected = normal - axis * dot(normal, axis);
        float projected_len = length(projected);
        // A normal along the slice's axis leaves the slice's arc no weight (selected, not
        // branched around, as the samples are; the clamp keeps the reciprocal finite).
        float weight = projected_len > 1e-6 ? projected_len * abs(view_dir.z) * stretch2 : 0.0;
        float inv_projected_len = 1.0 / max(projected_len, 1e-6);
        float cos_view = clamp(dot(projected, view_dir) * inv_projected_len, -1.0, 1.0);
        // n = +-acos(cos_view), so cos(n) and sin(n) need no trigonometry of their own.
        float n_sign = dot(ortho, projected) < 0.0 ? -1.0 : 1.0;
        float n = n_sign * fast_acos(cos_view);
        float cos_n = cos_view;
        float sin_n = n_sign * sqrt(1.0 - cos_view * cos_view);
        uint mask = occlude_slice(pixel, position, normal,
                                  inv_projected_len * inv_projected_len, screen_dir,
                                  radius_px * sqrt(stretch2), jitter, limits);
        // The whole half-disk: arc_integral from n - pi/2 to n + pi/2, where cos(2 t - n) is
        // -cos(n) at both ends, in closed form; for a half slice, from n to n + pi/2.
        float whole = HALF_SLICES
            ? arc_integral(n + HALF_PI, n, cos_n, sin_n) - arc_integral(n, n, cos_n, sin_n)
            : cos_n + n * sin_n;
        // The occluded sectors come in a few runs: integrate each run once, at its two ends,
        // and subtract, so that an open slice is exactly its whole (and costs no run).
        float occluded = 0.0;
        // The same for the arc's directions (the bent normal).
        vec2 occluded_moments = vec2(0.0);
        uint rest = mask;
        while (rest != 0u) {
            int first = findLSB(rest);
            int run_length = findLSB(~(rest >> uint(first)));
            run_length = run_length < 0 ? 32 - first : run_length;
            float first_angle = boundary_angle(float(first), n);
            float last_angle = boundary_angle(float(first + run_length), n);
            occluded += arc_integral(last_angle, n, cos_n, sin_n)
                      - arc_integral(first_angle, n, cos_n, sin_n);
            occluded_moments += arc_moments(last_angle, cos_n, sin_n)
                              - arc_moments(first_angle, cos_n, sin_n);
            uint run = run_length >= 32 ? 0xFFFFFFFFu : ((1u << uint(run_length)) - 1u);
            rest &= ~(run << uint(first));
        }
        visible += weight * (whole - occluded);
        unoccluded += weight * whole;
        occluded_directions += weight * (occluded_moments.x * view_dir
                                       + occluded_moments.y * safe_normalize(ortho));
    }
    vec3 open = (2.0 * PI / 3.0) * normal - (span / float(slices)) * occluded_directions;
    bent = bent_from_sum(open, normal);
    // Never 0, so that a weighted average always has weight.
    kernel_weight = max(unoccluded / float(slices), MIN_KERNEL_WEIGHT);
    return unoccluded > 0.0 ? clamp(visible / unoccluded, 0.0, 1.0) : 1.0;
}

float kernel_radius_px(float shaded) {
    return horizon_radius_px(shaded);
}

float kernel_visibility(ivec2 pixel, float shaded, float radius_px) {
    vec3 unused;
    return gtao_visibility(pixel, shaded, radius_px, unused);
}

float kernel_visibility_bent(ivec2 pixel, float shaded, float radius_px, out vec3 bent) {
    return gtao_visibility(pixel, shaded, radius_px, bent);
}

vec3 kernel_normal(ivec2 pixel, float shaded) {
    vec3 position = view_position(vec2(pixel) + 0.5, shaded, vec2(pc.extent), pc.frustum);
    return shading_normal(pixel, position);
}

#include "ao_main.glsl"

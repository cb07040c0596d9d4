// The surface normal a kernel shades with: the host's (or the prepass's) normal image when
// the kernel is compiled with VKAO_NORMALS (build.rs's variants), otherwise the normal
// reconstructed from depth (normal.glsl). Includes the headers it uses (each has an include
// guard).
//
// The normal image is read with texelFetch through a combined image sampler at binding
// AO_BINDING_NORMALS (2, src/shader_constants.rs), so any colour format works;
// NORMAL_ENCODING says how its texels hold a normal, and pc.normal_to_view (columns of a
// 3 x 3 matrix) turns it into vkao's view space (x right, y up, z towards the viewer): the
// identity for view-space normals, the view rotation for world-space ones.

#ifndef VKAO_NORMAL_INPUT_GLSL
#define VKAO_NORMAL_INPUT_GLSL

#include "ao_inputs.glsl"
#include "normal.glsl"
#include "view.glsl"

#ifdef VKAO_NORMALS

layout(set = 0, binding = AO_BINDING_NORMALS) uniform sampler2D normals_in;

// 0: xyz as stored (float or SNORM formats); 1: xyz * 2 - 1 (UNORM formats, RGB10A2);
// 2: octahedral xy as stored (SNORM or float RG); 3: octahedral xy * 2 - 1 (UNORM RG).
layout(constant_id = SPEC_NORMAL_ENCODING) const uint NORMAL_ENCODING = 0u;

// The unit vector an octahedral encoding in [-1, 1]^2 stands for (Cigolle et al. 2014).
vec3 octahedral_decode(vec2 e) {
    vec3 v = vec3(e, 1.0 - abs(e.x) - abs(e.y));
    if (v.z < 0.0) {
        vec2 folded = (1.0 - abs(v.yx)) * vec2(v.x >= 0.0 ? 1.0 : -1.0, v.y >= 0.0 ? 1.0 : -1.0);
        v.xy = folded;
    }
    return v;
}

// The given normal at `pixel` in view space; a texel that holds no direction (zero or not a
// number) faces the camera.
vec3 shading_normal(ivec2 pixel, vec3 position) {
    vec4 texel = texelFetch(normals_in, pixel, 0);
    vec3 stored;
    if (NORMAL_ENCODING == 0u) {
        stored = texel.xyz;
    } else if (NORMAL_ENCODING == 1u) {
        stored = texel.xyz * 2.0 - 1.0;
    } else if (NORMAL_ENCODING == 2u) {
        stored = octahedral_decode(texel.xy);
    } else {
        stored = octahedral_decode(texel.xy * 2.0 - 1.0);
    }
    mat3 to_view = mat3(pc.normal_to_view[0].xyz, pc.normal_to_view[1].xyz,
                        pc.normal_to_view[2].xyz);
    vec3 n = to_view * stored;
    float len = length(n);
    if (!(len > 0.0) || isinf(len)) {
        return towards_eye(position);
    }
    return n / len;
}

#else

// The normal reconstructed from the depth of the pixel's neighbours.
vec3 shading_normal(ivec2 pixel, vec3 position) {
    float depth = -position.z;
    SurfaceSlope surface = depth_slope(pixel, depth, pc.extent);
    return reconstruct_normal(pixel, depth, surface, position, vec2(pc.extent), pc.frustum);
}

#endif

#endif

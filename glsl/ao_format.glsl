// The format of vkao's AO images (the kernels' result and the blur's temporary): R16F, half
// the memory and bandwidth of R32F. Each value is rounded to the nearest half float before it
// is stored, so that the result does not depend on how a device converts on store (lavapipe
// truncates, which would darken every pixel by up to a unit in the last place and, over the
// kernel, blur and output stores, move the output by more than 1/1024). Rounded, the output
// stays within 3/4 of 1/1024 of R32F intermediates (docs/optimisation-log.md). The format
// qualifiers, AO_IMAGE_FORMAT (r16f) and the weight image's WEIGHT_IMAGE_FORMAT (rg16f), are
// macros build.rs defines from src/shader_constants.rs; tests/kernel_bindings.rs checks the
// kernels' SPIR-V against src/chain/mod.rs's AO_FORMAT and WEIGHT_FORMAT.

#ifndef VKAO_AO_FORMAT_GLSL
#define VKAO_AO_FORMAT_GLSL

// `v` rounded to the nearest half float (packHalf2x16 rounds to nearest), which the store
// then keeps exactly.
vec4 ao_texel(float v) {
    return vec4(unpackHalf2x16(packHalf2x16(vec2(v, 0.0))).x);
}

// gtao's k_A and weight in one RG16F texel (the weight image, gtao.comp), both rounded to
// half floats as `ao_texel` rounds, so that the store keeps them exactly.
vec4 weighted_texel(float k, float weight) {
    return vec4(unpackHalf2x16(packHalf2x16(vec2(k, weight))), 0.0, 0.0);
}

// The k_A (x) and weight (y) of a weighted texel.
vec2 weighted_value(vec4 texel) {
    return texel.xy;
}

#endif

// The artistic controls' formula (src/settings/controls.rs), for whichever pass applies them last:
// the blur's vertical pass, the half-resolution upsample, or glsl/controls.comp when
// neither runs. CONTROLS (a specialization constant) is off unless a control changes k_A,
// so the default pipelines compile the formula out. 1 stays exactly 1 (1^p = 1,
// 1 - s * 0 = 1, 1 + 0 * t = 1).

#ifndef VKAO_CONTROLS_GLSL
#define VKAO_CONTROLS_GLSL

layout(constant_id = SPEC_CONTROLS) const bool CONTROLS = false;

// `k` at linear depth `depth` under (power, intensity, fade near, fade far); without a fade
// the host gives one that starts beyond any finite depth.
float apply_controls(float k, float depth, vec4 controls) {
    // pow(0, p) is 0 for the p > 0 that settings allow.
    float a = clamp(1.0 - controls.y * (1.0 - pow(k, controls.x)), 0.0, 1.0);
    float t = clamp((depth - controls.z) / (controls.w - controls.z), 0.0, 1.0);
    return a + (1.0 - a) * t;
}

#endif

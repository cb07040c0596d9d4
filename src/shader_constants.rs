//! Constants the host and the shaders share. build.rs includes this file too and hands each
//! entry of [`MACROS`] to shaderc as a macro of the same name, so that the GLSL and the Rust
//! side read one definition. Plain constants only: build.rs compiles it on its own.

/// Threads (pixels along a row or column) of a blur workgroup.
pub const BLUR_GROUP: u32 = 64;
/// The largest blur radius the blur's shared span holds.
pub const MAX_BLUR_RADIUS: u32 = 32;
/// Side of the linearisation pass's square workgroup.
pub const LINEAR_DEPTH_GROUP: u32 = 8;
/// Side of the output pass's square workgroup.
pub const OUTPUT_GROUP: u32 = 8;
/// Side of the temporal accumulation's square workgroup.
pub const TEMPORAL_GROUP: u32 = 8;
/// Side of the artistic controls' square workgroup.
pub const CONTROLS_GROUP: u32 = 8;
/// Side of the half-resolution downsample's and upsample's square workgroups.
pub const RESAMPLE_GROUP: u32 = 8;
/// Side of the one-pass denoise's square workgroup.
pub const DENOISE_GROUP: u32 = 8;

/// Specialization constant: the AO kernels' workgroup side.
pub const SPEC_TILE_GROUP: u32 = 0;
/// Specialization constant: the depth tile's apron.
pub const SPEC_TILE_APRON: u32 = 1;
/// Specialization constant: whether the AO kernels read depth through the tile.
pub const SPEC_USE_TILE: u32 = 2;
/// Specialization constant: whether background returns 1 at once.
pub const SPEC_SKIP_EMPTY: u32 = 3;
/// Specialization constant: the arithmetic probe's operation class.
pub const SPEC_PROBE_CLASS: u32 = 4;
/// Specialization constant: whether the blur loads a shared span (the one-pass denoise a
/// shared tile).
pub const SPEC_SHARED_SPAN: u32 = 0;
/// Specialization constant: whether the output pass multiplies the value already there.
pub const SPEC_MULTIPLY: u32 = 0;
/// Specialization constant: how the normal image encodes a normal (kernels with normals).
pub const SPEC_NORMAL_ENCODING: u32 = 5;
/// Specialization constant: whether the kernels' projection is orthographic.
pub const SPEC_ORTHOGRAPHIC: u32 = 6;
/// Specialization constant: whether the blur's vertical pass or the upsample applies the
/// artistic controls.
pub const SPEC_CONTROLS: u32 = 7;
/// Specialization constant: whether gtao's slices are halves, each sampled on one side
/// ([`crate::settings::AoSettings::half_slices`]).
pub const SPEC_HALF_SLICES: u32 = 8;
/// Specialization constants of the prepass's fragment shader: the depth convention it
/// linearises with ([`crate::view::DepthMapping`]'s c0, c1, background and orthographic).
pub const SPEC_PREPASS_C0: u32 = 0;
/// See [`SPEC_PREPASS_C0`].
pub const SPEC_PREPASS_C1: u32 = 1;
/// See [`SPEC_PREPASS_C0`].
pub const SPEC_PREPASS_BACKGROUND: u32 = 2;
/// See [`SPEC_PREPASS_C0`].
pub const SPEC_PREPASS_ORTHOGRAPHIC: u32 = 3;

/// Every constant above, by the macro name the shaders see.
pub const MACROS: &[(&str, u32)] = &[
    ("BLUR_GROUP", BLUR_GROUP),
    ("MAX_BLUR_RADIUS", MAX_BLUR_RADIUS),
    ("LINEAR_DEPTH_GROUP", LINEAR_DEPTH_GROUP),
    ("SPEC_TILE_GROUP", SPEC_TILE_GROUP),
    ("SPEC_TILE_APRON", SPEC_TILE_APRON),
    ("SPEC_USE_TILE", SPEC_USE_TILE),
    ("SPEC_SKIP_EMPTY", SPEC_SKIP_EMPTY),
    ("SPEC_PROBE_CLASS", SPEC_PROBE_CLASS),
    ("SPEC_SHARED_SPAN", SPEC_SHARED_SPAN),
    ("OUTPUT_GROUP", OUTPUT_GROUP),
    ("TEMPORAL_GROUP", TEMPORAL_GROUP),
    ("CONTROLS_GROUP", CONTROLS_GROUP),
    ("RESAMPLE_GROUP", RESAMPLE_GROUP),
    ("DENOISE_GROUP", DENOISE_GROUP),
    ("SPEC_MULTIPLY", SPEC_MULTIPLY),
    ("SPEC_NORMAL_ENCODING", SPEC_NORMAL_ENCODING),
    ("SPEC_ORTHOGRAPHIC", SPEC_ORTHOGRAPHIC),
    ("SPEC_CONTROLS", SPEC_CONTROLS),
    ("SPEC_HALF_SLICES", SPEC_HALF_SLICES),
    ("SPEC_PREPASS_C0", SPEC_PREPASS_C0),
    ("SPEC_PREPASS_C1", SPEC_PREPASS_C1),
    ("SPEC_PREPASS_BACKGROUND", SPEC_PREPASS_BACKGROUND),
    ("SPEC_PREPASS_ORTHOGRAPHIC", SPEC_PREPASS_ORTHOGRAPHIC),
];

/// Macro definitions of one variant: `(name, value)`.
pub type VariantMacros = &'static [(&'static str, &'static str)];

/// One entry point's variants: `(suffix, macros)` each.
pub type Variants = &'static [(&'static str, VariantMacros)];

/// Entry points compiled more than once, each time with extra macros: `(file, variants)`.
/// The variant of `output.comp` with suffix `R8` is the constant `OUTPUT_COMP_R8`. Files not
/// listed compile once, under their own name.
pub const VARIANTS: &[(&str, Variants)] = &[
    (
        "output.comp",
        &[
            ("R8", &[("OUTPUT_FORMAT", "r8")]),
            ("R16F", &[("OUTPUT_FORMAT", "r16f")]),
            ("R32F", &[("OUTPUT_FORMAT", "r32f")]),
            ("RGBA16F", &[("OUTPUT_FORMAT", "rgba16f")]),
        ],
    ),
    // The kernels that use a normal, also reading it from a normal image, and each also
    // writing its bent normals.
    ("hemi.comp", KERNEL_WITH_NORMALS),
    // The prepass, also handing view positions to the fragment shader, which then also
    // writes normals.
    ("prepass.vert", WITH_AND_WITHOUT_NORMALS),
    ("prepass.frag", WITH_AND_WITHOUT_NORMALS),
    // The accumulation, also reprojecting through the host's motion vectors, and each
    // also weighting frames by the kernel's weights (gtao).
    (
        "temporal.comp",
        &[
            ("", &[]),
            ("MOTION_VECTORS", &[("VKAO_MOTION_VECTORS", "1")]),
            ("WEIGHTED", &[("VKAO_WEIGHTED", "1")]),
            (
                "MOTION_VECTORS_WEIGHTED",
                &[("VKAO_MOTION_VECTORS", "1"), ("VKAO_WEIGHTED", "1")],
            ),
        ],
    ),
    // The one-pass denoise, also weighting taps by the kernel's weights (gtao), and each
    // also accumulating (reprojecting through the camera or the host's motion vectors).
    (
        "denoise.comp",
        &[
            ("", &[]),
            ("WEIGHTED", &[("VKAO_WEIGHTED", "1")]),
            ("TEMPORAL", &[("VKAO_TEMPORAL", "1")]),
            (
                "TEMPORAL_WEIGHTED",
                &[("VKAO_TEMPORAL", "1"), ("VKAO_WEIGHTED", "1")],
            ),
            (
                "TEMPORAL_MOTION_VECTORS",
                &[("VKAO_TEMPORAL", "1"), ("VKAO_MOTION_VECTORS", "1")],
            ),
            (
                "TEMPORAL_MOTION_VECTORS_WEIGHTED",
                &[
                    ("VKAO_TEMPORAL", "1"),
                    ("VKAO_MOTION_VECTORS", "1"),
                    ("VKAO_WEIGHTED", "1"),
                ],
            ),
        ],
    ),
    ("hbao.comp", KERNEL_WITH_NORMALS),
    ("gtao.comp", KERNEL_WITH_NORMALS),
    // The blur, also of vectors (the bent normals).
    (
        "blur.comp",
        &[("", &[]), ("VECTORS", &[("VKAO_BLUR_VECTORS", "1")])],
    ),
];

/// A kernel that uses a normal: plain, `_NORMALS` reading it from an image,
/// `_BENT_NORMALS` writing bent normals too, and `_NORMALS_BENT_NORMALS` both.
const KERNEL_WITH_NORMALS: Variants = &[
    ("", &[]),
    ("NORMALS", &[("VKAO_NORMALS", "1")]),
    ("BENT_NORMALS", &[("VKAO_BENT_NORMALS", "1")]),
    (
        "NORMALS_BENT_NORMALS",
        &[("VKAO_NORMALS", "1"), ("VKAO_BENT_NORMALS", "1")],
    ),
];

/// The plain shader, and `_NORMALS` with normals (read from an image by the kernels,
/// written by the prepass).
const WITH_AND_WITHOUT_NORMALS: Variants = &[("", &[]), ("NORMALS", &[("VKAO_NORMALS", "1")])];

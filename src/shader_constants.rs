//! Constants the host and the shaders share. build.rs includes this file too and hands each
//! entry of [`MACROS`] and [`FORMAT_MACROS`] to shaderc as a macro of the same name, and to
//! each variant of an AO kernel its bindings ([`AoBindings::macros`]), so that the GLSL and
//! the Rust side read one definition. Plain constants and functions of std only: build.rs
//! compiles it on its own
//! (`tests/kernel_bindings.rs` checks the kernels' SPIR-V against the Rust side).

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
/// Pixels each invocation of the one-pass denoise denoises, one above the other (they read
/// one window around them all).
pub const DENOISE_ROWS: u32 = 2;
/// Pixels the one-pass denoise's taps reach on each side of the pixel they denoise.
pub const DENOISE_REACH: u32 = 2;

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

/// Descriptor binding (set 0) of the AO kernels' linear depth, R32F storage
/// (`glsl/ao_inputs.glsl`; [`AoBindings`] has every binding of a kernel).
pub const AO_BINDING_LINEAR_DEPTH: u32 = 0;
/// Descriptor binding of the AO kernels' output ([`AO_IMAGE_FORMAT`] storage).
pub const AO_BINDING_OUTPUT: u32 = 1;
/// Descriptor binding of the normal image (sampled) of a kernel built with `VKAO_NORMALS`
/// (`glsl/normal_input.glsl`); the optional bindings after it follow in [`AoBindings`]'s
/// order, each taking the next number.
pub const AO_BINDING_NORMALS: u32 = 2;

/// The storage format qualifier of the AO images (the kernels' result, the blur's temporary
/// and the passes after them): R16F, `crate::chain::AO_FORMAT` on the host.
pub const AO_IMAGE_FORMAT: &str = "r16f";
/// The storage format qualifier of the weight image (k_A and its weight as two half floats,
/// `glsl/ao_format.glsl`'s `weighted_texel`): RG16F, `crate::chain::WEIGHT_FORMAT` on the
/// host.
pub const WEIGHT_IMAGE_FORMAT: &str = "rg16f";

/// The format qualifiers above, by the macro name the shaders see.
pub const FORMAT_MACROS: &[(&str, &str)] = &[
    ("AO_IMAGE_FORMAT", AO_IMAGE_FORMAT),
    ("WEIGHT_IMAGE_FORMAT", WEIGHT_IMAGE_FORMAT),
];

/// The descriptor bindings (set 0) of one variant of an AO kernel: linear depth and the
/// output, then, each taking the next number, the normal image (a kernel reading one), the
/// bent normals and the normals they bend from (a kernel writing them) and the weight image
/// (a kernel writing weights). A number is given for each, where it would go; the kernel
/// declares only those it has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AoBindings {
    /// Linear depth ([`AO_BINDING_LINEAR_DEPTH`]).
    pub linear_depth: u32,
    /// The output ([`AO_BINDING_OUTPUT`]).
    pub output: u32,
    /// The normal image ([`AO_BINDING_NORMALS`]).
    pub normals: u32,
    /// The bent normals.
    pub bent_normals: u32,
    /// The normals the bent normals bend from.
    pub bent_base: u32,
    /// The weight image.
    pub weight: u32,
}

impl AoBindings {
    /// The bindings of a kernel that reads a normal image if `normals` and writes bent
    /// normals if `bent_normals`.
    pub const fn of(normals: bool, bent_normals: bool) -> AoBindings {
        let bent_normals_at = AO_BINDING_NORMALS + normals as u32;
        AoBindings {
            linear_depth: AO_BINDING_LINEAR_DEPTH,
            output: AO_BINDING_OUTPUT,
            normals: AO_BINDING_NORMALS,
            bent_normals: bent_normals_at,
            bent_base: bent_normals_at + 1,
            weight: bent_normals_at + 2 * bent_normals as u32,
        }
    }

    /// The bindings of the variant built with `macros` (the `VKAO_NORMALS` and
    /// `VKAO_BENT_NORMALS` of [`VARIANTS`]).
    pub fn of_variant(macros: &[(&str, &str)]) -> AoBindings {
        let has = |name: &str| macros.iter().any(|(macro_name, _)| *macro_name == name);
        AoBindings::of(has("VKAO_NORMALS"), has("VKAO_BENT_NORMALS"))
    }

    /// The macros the shaders see.
    pub const fn macros(self) -> [(&'static str, u32); 6] {
        [
            ("AO_BINDING_LINEAR_DEPTH", self.linear_depth),
            ("AO_BINDING_OUTPUT", self.output),
            ("AO_BINDING_NORMALS", self.normals),
            ("AO_BINDING_BENT_NORMALS", self.bent_normals),
            ("AO_BINDING_BENT_BASE", self.bent_base),
            ("AO_BINDING_WEIGHT", self.weight),
        ]
    }
}

/// Every constant above, by the macro name the shaders see.
pub const MACROS: &[(&str, u32)] = &[
    ("DENOISE_REACH", DENOISE_REACH),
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
    ("DENOISE_ROWS", DENOISE_ROWS),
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
/// listed compile in the variants of the header they include ([`HEADER_VARIANTS`]), or
/// else once, under their own name ([`variants_of`]).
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
    // The blur, also of vectors (the bent normals).
    (
        "blur.comp",
        &[("", &[]), ("VECTORS", &[("VKAO_BLUR_VECTORS", "1")])],
    ),
];

/// Headers that give the entry points including them (directly) their variants:
/// `(header, variants)`.
pub const HEADER_VARIANTS: &[(&str, Variants)] = &[
    // The AO kernels that use a normal (hemi, hbao, gtao) and write bent normals: also
    // reading the normal from a normal image, and each also writing its bent normals.
    ("bent_normals.glsl", KERNEL_WITH_NORMALS),
];

/// The variants the entry point `file` of GLSL `source` compiles in: its [`VARIANTS`], else
/// those of the first header of [`HEADER_VARIANTS`] it includes, else none (one build
/// under its own name, the empty slice).
pub fn variants_of(file: &str, source: &str) -> Variants {
    if let Some((_, variants)) = VARIANTS.iter().find(|(name, _)| *name == file) {
        return variants;
    }
    let includes = |header: &str| {
        source.lines().any(|line| {
            let line = line.trim_start();
            line.strip_prefix("#include")
                .is_some_and(|rest| rest.trim() == format!("\"{header}\""))
        })
    };
    HEADER_VARIANTS
        .iter()
        .find(|(header, _)| includes(header))
        .map_or(&[], |(_, variants)| variants)
}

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_kernel_including_bent_normals_compiles_in_every_normal_variant() {
        let kernel =
            "#version 460\n#include \"ao_inputs.glsl\"\n  #include \"bent_normals.glsl\"\n";
        assert_eq!(variants_of("new.comp", kernel).len(), 4);
        assert_eq!(variants_of("new.comp", kernel), KERNEL_WITH_NORMALS);
        // Named in VARIANTS: its own list wins.
        assert_eq!(variants_of("output.comp", kernel).len(), 4);
        assert_eq!(variants_of("output.comp", kernel)[0].0, "R8");
        // Another header, or the name only in a comment: one build.
        assert!(variants_of("new.comp", "#include \"ao_inputs.glsl\"\n").is_empty());
        assert!(variants_of("new.comp", "// bent_normals.glsl\n").is_empty());
    }

    #[test]
    fn every_variant_numbers_its_bindings_after_the_normal_image() {
        let plain = AoBindings::of_variant(&[]);
        assert_eq!((plain.bent_normals, plain.weight), (2, 2));
        let both = AoBindings::of_variant(KERNEL_WITH_NORMALS[3].1);
        assert_eq!(
            (both.normals, both.bent_normals, both.bent_base, both.weight),
            (2, 3, 4, 5)
        );
    }
}

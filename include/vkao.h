/*
 * vkao: screen-space ambient occlusion recorded into a host engine's Vulkan command buffer.
 *
 * The C interface to vkao's engine API (the Rust module `vkao::engine`), built by the
 * `vkao-capi` crate as a static library (libvkao_c.a) and a shared one (libvkao_c.so).
 * Link the static library (built with `cargo build -p vkao-capi`) with -lvulkan -lpthread
 * -ldl -lm, or the shared one with -lvkao_c.
 *
 *   vkao_context_create(...)        once, on the host's instance and device
 *   vkao_ao_create(ctx, &desc, &ao) once per size: binds the host's images
 *   vkao_ao_prepare(ao, list, n)    at load time: no pipeline is compiled in a frame after
 *   vkao_ao_set_settings(ao, ...)   whenever the settings change
 *   vkao_ao_record(ao, cmd, &frame) every frame, between the host's passes
 *   vkao_ao_last_timings(ao, ...)   whenever; never waits, makes no Vulkan call
 *   vkao_ao_destroy, vkao_context_destroy
 *
 * Errors: every function that can fail returns a VkaoResult; after a failure,
 * vkao_last_error() gives a one-line message on the calling thread. No function aborts or
 * unwinds into C: an internal failure is VKAO_ERROR_INTERNAL. Every pointer argument is
 * checked for NULL (VKAO_ERROR_INVALID_ARGUMENT) unless documented as optional.
 *
 * Ownership: vkao never destroys, submits to or waits on anything of the host's. Objects
 * vkao creates (VkaoContext, VkaoAo) are the caller's to destroy, an VkaoAo before its
 * VkaoContext, both only after the GPU has finished every command buffer they were
 * recorded into. The states of the host's images on entry and exit are those of the Rust
 * API (docs/engine.md): vkao waits for the access a VkaoState names and leaves each image
 * in the state it is asked to.
 *
 * Threads: a VkaoContext may be used from several threads at once (vkao locks what it
 * shares); one VkaoAo is used by one thread at a time; a command buffer (and its pool) is
 * recorded by one thread at a time, as Vulkan requires. vkao_last_error is per thread.
 */
#ifndef VKAO_H
#define VKAO_H

#include <stddef.h>
#include <stdint.h>
#include <vulkan/vulkan.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The enumerations that structures hold are 32 bits wide. In C++ they have uint32_t as their
 * fixed underlying type and the fields holding them take the enumeration's type (so a field
 * takes only its own enumerators); in C those fields are uint32_t. The layout is the same in
 * both languages. */
#ifdef __cplusplus
#define VKAO_ENUM(name) enum name : uint32_t
#define VKAO_ENUM_FIELD(name) name
#else
#define VKAO_ENUM(name) enum name
#define VKAO_ENUM_FIELD(name) uint32_t
#endif

/* The result of every call that can fail. */
typedef enum VkaoResult {
    VKAO_SUCCESS = 0,
    /* A NULL pointer, a value out of range, an image vkao cannot use (wrong format, usage
     * or size), a projection it refuses: nothing was changed. */
    VKAO_ERROR_INVALID_ARGUMENT = 1,
    /* The device lacks what vkao needs (Vulkan 1.3, compute and timestamps on the queue
     * family). */
    VKAO_ERROR_UNSUPPORTED = 2,
    /* A Vulkan call failed (out of device memory among others). */
    VKAO_ERROR_VULKAN = 3,
    /* vkao_ao_last_timings: no frame is known to have finished yet. */
    VKAO_NOT_READY = 4,
    /* A failure inside vkao that is not the caller's: a bug, reported rather than aborted. */
    VKAO_ERROR_INTERNAL = 5
} VkaoResult;

/* The message of the last failed call on this thread ("" if none): it stays until the next
 * failure on this thread (a call that succeeds, or returns VKAO_NOT_READY, leaves it). The
 * pointer is valid until that next failure. */
const char *vkao_last_error(void);

/* ---- Context ---- */

typedef struct VkaoContext VkaoContext;

/* What the host enabled on its device, and how vkao allocates. */
/* A piece of the host's device memory for one vkao resource, bound at `offset`. */
typedef struct VkaoMemory {
    VkDeviceMemory memory;
    VkDeviceSize offset;        /* a multiple of the requirements' alignment */
    VkDeviceSize size;          /* at least the requirements' size */
    uint32_t memory_type_index; /* a device-local type among the requirements' bits */
} VkaoMemory;

/* Memory for the resource `name` with `requirements` (the host picks a device-local type
 * among memoryTypeBits; alignment and size already raised to bufferImageGranularity, so
 * pieces handed out back to back never share a page between a buffer and an image):
 * VK_SUCCESS and `*out`, or any other result when it has none. A piece that is misaligned,
 * too small or of another type is given back and the call that needed it fails. */
typedef VkResult (*VkaoAllocateFn)(void *user, const char *name,
                                   const VkMemoryRequirements *requirements, VkaoMemory *out);
/* Takes back what the allocate callback gave, once vkao has destroyed the resource. */
typedef void (*VkaoFreeFn)(void *user, const VkaoMemory *memory);

typedef struct VkaoHostOptions {
    /* Non-zero if the device was created with synchronization2 enabled: vkao then records
     * sync2 barriers and timestamps; otherwise Vulkan 1.0 ones. */
    uint32_t synchronization2;
    /* Size of vkao's device-local memory blocks; 0 for the default (32 MiB). */
    uint64_t device_block_bytes;
    /* Non-zero if the instance was created with VK_EXT_debug_utils: vkao then labels each
     * pass it records ("vkao linear_depth", "vkao gtao", "vkao gtao.denoise", ...) and
     * names its images and buffers ("vkao ..."), for RenderDoc, Nsight and the validation
     * layer's messages. */
    uint32_t debug_utils;
    /* A pipeline cache of the host's that vkao creates its pipelines through, or
     * VK_NULL_HANDLE. The host owns it (fills it before, stores its data after, destroys it
     * after the context); not EXTERNALLY_SYNCHRONIZED, since the context's objects share it. */
    VkPipelineCache pipeline_cache;
    /* The host's memory for every device-local image and buffer vkao creates on this
     * context (its allocator, or a block it set aside); both NULL for vkao's own allocator,
     * one alone is refused. Called, with `memory_user`, on the thread of the vkao call that
     * creates or destroys a resource: vkao_ao_create and vkao_ao_destroy, and also
     * vkao_ao_set_settings, vkao_ao_prepare and a vkao_ao_record that first meets a
     * projection kind (call vkao_ao_prepare at load time to keep them out of frames);
     * never two at once on one context. vkao_ao_memory_needed gives the current settings'
     * bytes before alignment; other settings add their own images. */
    VkaoAllocateFn allocate;
    VkaoFreeFn free;
    void *memory_user;
} VkaoHostOptions;

/* Wraps the host's instance and device. `get_instance_proc_addr` is the loader's
 * vkGetInstanceProcAddr (vkao loads every function it uses through it). `options` may be
 * NULL (no synchronization2, default blocks, no debug labels). The handles must stay
 * alive until vkao_context_destroy; the device must be Vulkan 1.3. Writes the new context to `*out`. */
VkaoResult vkao_context_create(PFN_vkGetInstanceProcAddr get_instance_proc_addr,
                               VkInstance instance, VkPhysicalDevice physical_device,
                               VkDevice device, uint32_t queue_family,
                               const VkaoHostOptions *options, VkaoContext **out);

/* Frees the context's memory allocator. Every VkaoAo made on it must be destroyed first.
 * NULL is ignored. */
void vkao_context_destroy(VkaoContext *context);

/* ---- Settings ---- */

/* The values are those of the library's method table (src/settings/method.rs,
 * MethodSpec::c_value), which a test checks against this enum. */
typedef VKAO_ENUM(VkaoMethod) {
    VKAO_METHOD_SSAO = 0, /* Crytek sphere sampling */
    VKAO_METHOD_HEMI = 1, /* normal-oriented hemisphere */
    VKAO_METHOD_HBAO = 2, /* horizon-based */
    VKAO_METHOD_GTAO = 3  /* ground-truth-based horizons */
} VkaoMethod;

#define VKAO_MAX_METHODS 4

/* The most frames in flight one VkaoAo serves (VkaoAoDesc::frames_in_flight). */
#define VKAO_MAX_FRAMES_IN_FLIGHT 8

/* The most views one VkaoAo records in a frame (VkaoAoDesc::views). */
#define VKAO_MAX_VIEWS 4

/* The largest TAA jitter, in pixels on each axis (VkaoFrameInput::jitter). */
#define VKAO_MAX_JITTER_PIXELS 1.0f

typedef VKAO_ENUM(VkaoNormalSource) {
    VKAO_NORMALS_FROM_DEPTH = 0, /* reconstructed from the depth of neighbouring pixels */
    VKAO_NORMALS_GIVEN = 1       /* read from VkaoAoDesc::normals */
} VkaoNormalSource;

typedef VKAO_ENUM(VkaoResolution) {
    VKAO_RESOLUTION_FULL = 0, /* the depth image's size */
    VKAO_RESOLUTION_HALF = 1  /* half its width and height, with a depth-aware upsample */
} VkaoResolution;

typedef VKAO_ENUM(VkaoClipDepth) {
    VKAO_CLIP_DEPTH_ZERO_TO_ONE = 0,     /* Vulkan's clip depth, 0 to 1 (the default) */
    VKAO_CLIP_DEPTH_MINUS_ONE_TO_ONE = 1 /* -1 to 1, under VK_EXT_depth_clip_control */
} VkaoClipDepth;

typedef VKAO_ENUM(VkaoDepthReads) {
    /* Whichever is faster on the device: direct fetch on a CPU device (lavapipe), the
     * shared tile on a GPU (the default, 0). */
    VKAO_DEPTH_READS_FOR_DEVICE = 0,
    VKAO_DEPTH_READS_SHARED = 1, /* through a shared-memory tile of 12 x 12 per 8 x 8 group */
    VKAO_DEPTH_READS_DIRECT = 2  /* every sample fetched from the image */
} VkaoDepthReads;

typedef VKAO_ENUM(VkaoDenoise) {
    VKAO_DENOISE_SINGLE = 0,   /* one pass of 5 x 5 taps (the default) */
    VKAO_DENOISE_SEPARABLE = 1 /* the separable blur of blur_radius, two passes */
} VkaoDenoise;

/* Every setting of vkao's AoSettings. vkao_settings_default fills the defaults (the medium
 * preset, radius 1). */
typedef struct VkaoSettings {
    /* The methods, one output image each, in this order (1 to VKAO_MAX_METHODS). */
    uint32_t method_count;
    VKAO_ENUM_FIELD(VkaoMethod) methods[VKAO_MAX_METHODS];
    /* Occlusion radius in world units. */
    float radius;
    /* Samples per pixel of ssao and hemi (1 to 1024). */
    uint32_t samples;
    /* Directions x steps of hbao, slices x steps per side of gtao (1 to 64 each). */
    uint32_t hbao_directions, hbao_steps, gtao_slices, gtao_steps;
    /* The most pixels the radius may project to in hbao and gtao at a point's depth
       (off the view axis gtao's slices reach up to 4 times that, as the R-sphere's
       projection does). */
    float max_radius_px;
    /* Occluder thickness as a fraction of the radius (default 0.5; gtao's slab is this
       times R, hbao's twice that); 0 for infinitely thick. */
    float thickness;
    /* Tangent bias angle of hbao and gtao, degrees (0 to 60). */
    float bias_degrees;
    /* Bilateral blur radius in pixels (0 to 32; 0: no denoise at all). With temporal
     * accumulation the separable blur runs at half of it, rounded up; the one-pass denoise
     * keeps its 5 x 5 footprint whatever the radius (see denoise). */
    uint32_t blur_radius;
    /* A VkaoNormalSource. */
    VKAO_ENUM_FIELD(VkaoNormalSource) normals;
    /* Temporal accumulation: the most frames a pixel averages (0: off). */
    uint32_t temporal_frames;
    /* A VkaoResolution: where the kernels run. */
    VKAO_ENUM_FIELD(VkaoResolution) resolution;
    /* The artistic controls; any value but the default (1, 1, no fade, 1) departs from the
     * physical k_A the reference computes. The output is
     * clamp(1 - intensity (1 - k_A^power), 0, 1), faded to 1 between the linear view depths
     * fade_near and fade_far (no fade while both are 0); the blur's depth tolerance is
     * divided by blur_sharpness. */
    float power;
    float intensity;
    float fade_near, fade_far;
    float blur_sharpness;
    /* Non-zero: hemi, hbao and gtao also compute each pixel's bent normal (the
     * cosine-weighted mean open direction), which goes to VkaoAoDesc::bent_normals. Full
     * resolution only. */
    uint32_t bent_normals;
    /* A VkaoDenoise: how the AO is denoised while blur_radius is not 0 (the single pass
     * also accumulates under temporal accumulation). Half resolution keeps the separable
     * blur; bent normals always take it, in passes of their own. */
    VKAO_ENUM_FIELD(VkaoDenoise) denoise;
    /* A VkaoDepthReads: how the kernels read depth (the images are the same either way). */
    VKAO_ENUM_FIELD(VkaoDepthReads) depth_reads;
} VkaoSettings;

/* Fills `*out` with the defaults and one method, gtao. */
VkaoResult vkao_settings_default(VkaoSettings *out);

/* ---- AO objects ---- */

typedef struct VkaoAo VkaoAo;

/* A host image: its handle, a 2D view of its one level and layer (the depth aspect alone
 * of a depth-stencil image), and what it was created as. */
typedef struct VkaoImage {
    VkImage image;
    VkImageView view;
    VkFormat format;
    uint32_t width, height;
    VkImageUsageFlags usage;
} VkaoImage;

/* What the host last did with an image (or will do next, for output_final). vkao_ao_record
 * refuses (VKAO_ERROR_INVALID_ARGUMENT) a layout that is no VkImageLayout, a stage or access
 * mask with any of bits 56 to 63 set (no Vulkan version defines them: an uninitialised
 * value), an access with stage 0, and a layout the image's usage does not allow
 * (SHADER_READ_ONLY_OPTIMAL without SAMPLED, TRANSFER_SRC_OPTIMAL without TRANSFER_SRC, ...;
 * the bent-normal image takes the outputs' states). */
typedef struct VkaoState {
    VkImageLayout layout;
    VkPipelineStageFlags2 stage;
    VkAccessFlags2 access;
} VkaoState;

typedef VKAO_ENUM(VkaoOutputWrite) {
    VKAO_OUTPUT_STORE = 0,    /* a compute pass stores k_A (STORAGE usage) */
    VKAO_OUTPUT_MULTIPLY = 1, /* multiplies the value there by k_A (STORAGE usage) */
    VKAO_OUTPUT_BLIT = 2      /* a blit (TRANSFER_DST usage) */
} VkaoOutputWrite;

typedef VKAO_ENUM(VkaoNormalEncoding) {
    VKAO_NORMALS_XYZ = 0,              /* RGBA16F, RGBA32F, RGBA16/RGBA8 SNORM */
    VKAO_NORMALS_XYZ_UNORM = 1,        /* RGB10A2, RGBA8 UNORM: xyz * 2 - 1 */
    VKAO_NORMALS_OCTAHEDRAL = 2,       /* RG16 SNORM or float, RG8 SNORM */
    VKAO_NORMALS_OCTAHEDRAL_UNORM = 3  /* RG16 or RG8 UNORM */
} VkaoNormalEncoding;

typedef struct VkaoAoDesc {
    VkaoSettings settings;
    /* A VkaoOutputWrite. */
    VKAO_ENUM_FIELD(VkaoOutputWrite) output_write;
    /* Non-zero: `view` is the outputs' rectangle inside a guard-banded depth image. */
    uint32_t has_view;
    VkRect2D view;
    /* D16, X8D24, D24S8, D32 or D32S8 (SAMPLED usage), or R32F linear depth (STORAGE). */
    VkaoImage depth;
    /* One output per method, `settings.method_count` of them, each the view's size. */
    const VkaoImage *outputs;
    /* Optional (NULL): G-buffer normals the size of the depth (SAMPLED usage). */
    const VkaoImage *normals;
    /* A VkaoNormalEncoding, read when `normals` is not NULL. */
    VKAO_ENUM_FIELD(VkaoNormalEncoding) normal_encoding;
    /* Optional (NULL): motion vectors the size of the depth (SAMPLED usage; float or SNORM
     * RG): temporal accumulation reprojects through them instead of the camera's motion. */
    const VkaoImage *motion_vectors;
    /* Optional (NULL), required for settings.bent_normals: receives the bent normals of the
     * first method that has them (hemi, hbao or gtao), a unit vector in vkao's view space
     * (x right, y up, z towards the viewer) in xyz, w 0, zero on background.
     * R16G16B16A16_SFLOAT or R32G32B32A32_SFLOAT, the view's size, TRANSFER_DST usage; its
     * states on entry and exit are the outputs' (output_state, output_final). */
    const VkaoImage *bent_normals;
    /* How many frames recorded with the VkaoAo may be in flight at once: 0 or 1 for one at a
     * time, up to 8. With N, vkao_ao_record needs the frame recorded N frames before to have
     * finished on the GPU (the N - 1 since may still run), every frame submitted in order to
     * the context's queue; the history of temporal accumulation is shared in order, so one
     * VkaoAo per camera (all eyes of a multiview frame) accumulates every frame, `previous_from_current` being one frame's
     * motion. The images bound here serve every frame. At most VKAO_MAX_FRAMES_IN_FLIGHT;
     * more is refused by vkao_ao_create and vkao_ao_memory_needed. */
    uint32_t frames_in_flight;
    /* How many views a frame has: 0 or 1 for one, 2 for the eyes of a stereo (multiview)
     * frame, up to VKAO_MAX_VIEWS. With several, the depth image, each output and the
     * bent-normal image have at least that many array layers, view i at layer i (vkao
     * makes each layer's 2D view itself: the images' `view` handles, still live views of
     * them, are not bound), and
     * vkao_ao_record_views records them all in turn through one set of intermediates;
     * temporal accumulation keeps a history per view. Several views take a depth format
     * and no normal image or motion vectors. */
    uint32_t views;
} VkaoAoDesc;

/* Creates the passes and images for `desc`, binding the host's views (checked: formats,
 * usage, sizes). The images must stay alive until vkao_ao_destroy. */
VkaoResult vkao_ao_create(VkaoContext *context, const VkaoAoDesc *desc, VkaoAo **out);

/* Writes to `*device_bytes` what vkao_ao_create(context, desc, ...) will allocate on the
 * device for its intermediate images (the same plan that records the frames states it);
 * vkao allocates no host-visible memory on a host's device. Only the sizes, formats and
 * settings of `desc` are read: its image handles may still be VK_NULL_HANDLE. */
VkaoResult vkao_ao_memory_needed(const VkaoContext *context, const VkaoAoDesc *desc,
                                 uint64_t *device_bytes);

/* One of the intermediate images vkao_ao_memory_needed counts (the temporal histories as
 * one entry), and its device bytes before alignment. */
typedef struct VkaoImageBytes {
    char name[32]; /* "linear depth", "ao", "weights", ... */
    uint64_t bytes;
} VkaoImageBytes;

/* The same query image by image: up to `capacity` entries in `images`, how many there are
 * in `*count` (their bytes sum to vkao_ao_memory_needed's). `images` may be NULL when
 * `capacity` is 0, to ask the count first. */
VkaoResult vkao_ao_memory_images(const VkaoContext *context, const VkaoAoDesc *desc,
                                 VkaoImageBytes *images, uint32_t capacity, uint32_t *count);

/* Changes the settings for the frames recorded from now on (the same number of methods);
 * destroys nothing, so it may be called with frames in flight. On failure nothing changes. */
VkaoResult vkao_ao_set_settings(VkaoAo *ao, const VkaoSettings *settings);

/* Builds now every pipeline and image each of the `count` settings will need, in both
 * projections, so that neither vkao_ao_set_settings to any of them nor vkao_ao_record
 * compiles a pipeline (a compile inside a frame is a hitch: tens of milliseconds on a CPU
 * device). The current settings stay. Pipelines are shared by every VkaoAo of the context. */
VkaoResult vkao_ao_prepare(VkaoAo *ao, const VkaoSettings *settings, uint32_t count);

/* How many compute pipelines vkao has created on the context (0 for NULL): unchanged by
 * frames and settings changes after vkao_ao_prepare. */
uint64_t vkao_context_pipelines_created(const VkaoContext *context);

/* What changes every frame. */
typedef struct VkaoFrameInput {
    /* The host's projection as its depth was rendered with, column-major (perspective or
     * orthographic, standard or reversed Z, finite or infinite far; off-centre terms, an
     * asymmetric frustum's or a TAA jitter's, included). */
    float projection[16];
    /* Chooses the sample pattern; successive values for a temporal filter, 0 the fixed one. */
    uint32_t frame_index;
    VkaoState depth_state;  /* on entry and on exit */
    VkaoState output_state; /* each output's, on entry */
    VkaoState output_final; /* each output's, on exit */
    /* Optional (NULL): the normal image's state on entry and exit; required when the
     * object has a normal image. */
    const VkaoState *normals_state;
    /* From the normals' space to view space, column-major 3 x 3 (the identity for
     * view-space normals). Read only with normals. */
    float normals_to_view[9];
    /* With temporal accumulation: from this frame's view space to the previous frame's,
     * column-major 4 x 4 (previous_view * inverse(view); the identity for a still camera).
     * Finite and affine (last row 0, 0, 0, 1), or the frame is refused. */
    float previous_from_current[16];
    /* Optional (NULL): the motion vectors' state on entry and exit; required when the
     * object has motion vectors. */
    const VkaoState *motion_vectors_state;
    /* What turns a motion vector texel's xy into the offset in pixels from a pixel to where
     * its surface was in the previous frame. */
    float motion_scale[2];
    /* The clip depth range `projection` maps to: a GL-style matrix (-1 to 1, kept with
     * VK_EXT_depth_clip_control's negativeOneToOne) cannot be told from the matrix. */
    VKAO_ENUM_FIELD(VkaoClipDepth) clip_depth;
    /* The TAA jitter inside `projection`, in pixels of the depth image (x right, y down): how
     * far it moved the point where the view axis lands in NDC, times half the image size. A
     * right-handed perspective matrix jittered by adding 2 dx / width to column 2 row 0 (and
     * 2 dy / height to row 1) moves it by (-dx, -dy). Temporal accumulation keeps its history
     * on the unjittered grid, as the TAA resolves. {0, 0} without a TAA (the default); at
     * most VKAO_MAX_JITTER_PIXELS on each axis, or the frame is refused. */
    float jitter[2];
    /* Dynamic resolution: the frame's depth fills only the top-left `extent` of the depth
     * image (the host's viewport) and AO goes to the top-left `extent` of each output; what
     * lies beyond it in an output is not kept (but when multiplying). 1 to the depth image's
     * size on each axis, only without VkaoAoDesc's view; a change restarts temporal
     * accumulation. {0, 0} (the default): the whole image. */
    VkExtent2D extent;
} VkaoFrameInput;

/* Fills `*out` with a frame input that a value-initialised struct is not: the identity for
 * normals_to_view and previous_from_current, no normals or motion vectors, frame 0; the
 * caller sets the projection and the states. A normals_to_view that is not finite or
 * flattens directions (a zero matrix) is refused by vkao_ao_record. */
VkaoResult vkao_frame_input_default(VkaoFrameInput *out);

/* Records the frame into `cmd` (recording, outside a render pass, on the context's queue
 * family). The frame recorded with this object `frames_in_flight` frames before (with one
 * in flight: the previous frame) must have finished on the GPU, and `cmd` is submitted
 * after every earlier frame's, to the same queue. */
VkaoResult vkao_ao_record(VkaoAo *ao, VkCommandBuffer cmd, const VkaoFrameInput *input);

/* Records every view of a multiview frame (VkaoAoDesc::views) in turn into `cmd`:
 * `inputs[i]` is view i's (its projection, jitter and motion, and the states of its layer of
 * each image), `count` the object's views. Every input is checked before anything is
 * recorded; the timings list each view's passes in turn. As vkao_ao_record otherwise. */
VkaoResult vkao_ao_record_views(VkaoAo *ao, VkCommandBuffer cmd, const VkaoFrameInput *inputs,
                                uint32_t count);

/* Forgets the temporal history (a camera cut): the next frame accumulates from itself. */
VkaoResult vkao_ao_reset_history(VkaoAo *ao);

/* Tells vkao that the last frame recorded has finished on the GPU (the host waited for its
 * fence), so that its times are available at once. Never waits. */
VkaoResult vkao_ao_frame_finished(VkaoAo *ao);

/* One pass's GPU time. */
typedef struct VkaoPassTime {
    char name[32]; /* "linear_depth", "gtao", "gtao.blur_h", "output", ... */
    double ms;
} VkaoPassTime;

/* The times of the latest frame known to have finished: its number in `*frame`, up to
 * `capacity` passes in `passes`, how many there were in `*count`. VKAO_NOT_READY before
 * any. `passes` may be NULL when `capacity` is 0. */
VkaoResult vkao_ao_last_timings(const VkaoAo *ao, uint64_t *frame, VkaoPassTime *passes,
                                uint32_t capacity, uint32_t *count);

/* Destroys the object (after the GPU has finished its frames). NULL is ignored. */
void vkao_ao_destroy(VkaoAo *ao);

/* Sizes of the structures as the library was built, for a check of the header
 * (vkao_struct_size("VkaoAoDesc")); 0 for an unknown name. */
size_t vkao_struct_size(const char *name);

#ifdef __cplusplus
}
#endif

#endif /* VKAO_H */

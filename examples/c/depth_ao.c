/*
 * vkao from C: a host that creates its own Vulkan instance (validation and synchronization
 * validation on) and device with no extra feature, renders a scene's depth into its own D32
 * image with a render pass of its own, records vkao's gtao into its own command buffer,
 * into its own R32F storage image, and copies it out.
 *
 *   depth_ao VERTICES.f32 INDICES.u32 SHADER.spv VIEW_PROJECTION.f32 PROJECTION.f32
 *            WIDTH HEIGHT RADIUS AO.f32
 *
 * VERTICES.f32 holds xyz triangles' vertices, INDICES.u32 three indices a triangle,
 * SHADER.spv a vertex shader taking the view-projection (16 floats, column-major) as push
 * constants and the position at location 0; PROJECTION.f32 is the projection alone, for
 * vkao. Depth is standard Z (cleared to 1, nearer is less). AO.f32 receives k_A per pixel.
 * Prints the passes' GPU times and the number of validation messages; exits 1 on any
 * failure or validation message. capi/tests/c_example.rs builds it with the system C
 * compiler and compares its AO with vkao's own frame of the same scene.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vkao.h"

static int messages = 0;

static VKAPI_ATTR VkBool32 VKAPI_CALL on_message(
    VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT types,
    const VkDebugUtilsMessengerCallbackDataEXT *data, void *user) {
    (void)severity;
    (void)types;
    (void)user;
    fprintf(stderr, "validation: %s\n", data->pMessage);
    messages++;
    return VK_FALSE;
}

#define CHECK_VK(call)                                                                  \
    do {                                                                                \
        VkResult r_ = (call);                                                           \
        if (r_ != VK_SUCCESS) {                                                         \
            fprintf(stderr, "%s failed: %d\n", #call, (int)r_);                         \
            exit(1);                                                                    \
        }                                                                               \
    } while (0)

#define CHECK_VKAO(call)                                                                \
    do {                                                                                \
        VkaoResult r_ = (call);                                                         \
        if (r_ != VKAO_SUCCESS) {                                                       \
            fprintf(stderr, "%s failed: %d: %s\n", #call, (int)r_, vkao_last_error());  \
            exit(1);                                                                    \
        }                                                                               \
    } while (0)

/* The whole file at `path`; its size in `*size`. */
static void *read_file(const char *path, size_t *size) {
    FILE *f = fopen(path, "rb");
    if (!f || fseek(f, 0, SEEK_END) != 0) {
        fprintf(stderr, "cannot open %s\n", path);
        exit(1);
    }
    long length = ftell(f);
    void *data = malloc(length > 0 ? (size_t)length : 1);
    rewind(f);
    if (length < 0 || !data || fread(data, 1, (size_t)length, f) != (size_t)length) {
        fprintf(stderr, "cannot read %s\n", path);
        exit(1);
    }
    fclose(f);
    *size = (size_t)length;
    return data;
}

static uint32_t memory_type(VkPhysicalDevice physical, uint32_t bits, VkMemoryPropertyFlags flags) {
    VkPhysicalDeviceMemoryProperties props;
    vkGetPhysicalDeviceMemoryProperties(physical, &props);
    for (uint32_t i = 0; i < props.memoryTypeCount; i++) {
        if ((bits & (1u << i)) && (props.memoryTypes[i].propertyFlags & flags) == flags) {
            return i;
        }
    }
    fprintf(stderr, "no memory type\n");
    exit(1);
}

static VkDeviceMemory bind_memory(VkPhysicalDevice physical, VkDevice device,
                                  VkMemoryRequirements req, VkMemoryPropertyFlags flags) {
    VkMemoryAllocateInfo info = {.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    info.allocationSize = req.size;
    info.memoryTypeIndex = memory_type(physical, req.memoryTypeBits, flags);
    VkDeviceMemory memory;
    CHECK_VK(vkAllocateMemory(device, &info, NULL, &memory));
    return memory;
}

typedef struct Image {
    VkImage image;
    VkImageView view;
    VkDeviceMemory memory;
} Image;

static Image create_image(VkPhysicalDevice physical, VkDevice device, VkFormat format,
                          VkExtent2D extent, VkImageUsageFlags usage, VkImageAspectFlags aspect) {
    Image img;
    VkImageCreateInfo info = {.sType = VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    info.imageType = VK_IMAGE_TYPE_2D;
    info.format = format;
    info.extent = (VkExtent3D){extent.width, extent.height, 1};
    info.mipLevels = 1;
    info.arrayLayers = 1;
    info.samples = VK_SAMPLE_COUNT_1_BIT;
    info.usage = usage;
    CHECK_VK(vkCreateImage(device, &info, NULL, &img.image));
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(device, img.image, &req);
    img.memory = bind_memory(physical, device, req, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    CHECK_VK(vkBindImageMemory(device, img.image, img.memory, 0));
    VkImageViewCreateInfo view = {.sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    view.image = img.image;
    view.viewType = VK_IMAGE_VIEW_TYPE_2D;
    view.format = format;
    view.subresourceRange = (VkImageSubresourceRange){aspect, 0, 1, 0, 1};
    CHECK_VK(vkCreateImageView(device, &view, NULL, &img.view));
    return img;
}

typedef struct Buffer {
    VkBuffer buffer;
    VkDeviceMemory memory;
} Buffer;

static Buffer create_buffer(VkPhysicalDevice physical, VkDevice device, VkDeviceSize size,
                            VkBufferUsageFlags usage) {
    Buffer b;
    VkBufferCreateInfo info = {.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = size;
    info.usage = usage;
    CHECK_VK(vkCreateBuffer(device, &info, NULL, &b.buffer));
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(device, b.buffer, &req);
    b.memory = bind_memory(physical, device, req,
                           VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                               VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
    CHECK_VK(vkBindBufferMemory(device, b.buffer, b.memory, 0));
    return b;
}

int main(int argc, char **argv) {
    if (argc != 10) {
        fprintf(stderr,
                "usage: %s VERTICES.f32 INDICES.u32 SHADER.spv VIEW_PROJECTION.f32 "
                "PROJECTION.f32 WIDTH HEIGHT RADIUS AO.f32\n",
                argv[0]);
        return 1;
    }
    size_t vertex_bytes, index_bytes, shader_bytes, matrix_bytes, projection_bytes;
    float *vertices = read_file(argv[1], &vertex_bytes);
    uint32_t *indices = read_file(argv[2], &index_bytes);
    uint32_t *shader_code = read_file(argv[3], &shader_bytes);
    float *view_projection = read_file(argv[4], &matrix_bytes);
    float *projection = read_file(argv[5], &projection_bytes);
    if (matrix_bytes != 64 || projection_bytes != 64 || shader_bytes % 4 != 0) {
        fprintf(stderr, "the matrices must be 16 floats and the shader whole words\n");
        return 1;
    }
    const VkExtent2D extent = {(uint32_t)atoi(argv[6]), (uint32_t)atoi(argv[7])};
    const size_t pixels = (size_t)extent.width * extent.height;
    const float radius = (float)atof(argv[8]);
    const char *ao_path = argv[9];

    /* The host's instance, with validation and synchronization validation. */
    VkDebugUtilsMessengerCreateInfoEXT messenger_info = {
        .sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    messenger_info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                                     VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    messenger_info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                                 VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                                 VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    messenger_info.pfnUserCallback = on_message;
    VkValidationFeatureEnableEXT enables[] = {VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
    VkValidationFeaturesEXT features = {.sType = VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
    features.enabledValidationFeatureCount = 1;
    features.pEnabledValidationFeatures = enables;
    features.pNext = &messenger_info;
    VkApplicationInfo app = {.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.apiVersion = VK_API_VERSION_1_3;
    const char *layers[] = {"VK_LAYER_KHRONOS_validation"};
    const char *extensions[] = {VK_EXT_DEBUG_UTILS_EXTENSION_NAME};
    VkInstanceCreateInfo instance_info = {.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    instance_info.pNext = &features;
    instance_info.pApplicationInfo = &app;
    instance_info.enabledLayerCount = 1;
    instance_info.ppEnabledLayerNames = layers;
    instance_info.enabledExtensionCount = 1;
    instance_info.ppEnabledExtensionNames = extensions;
    VkInstance instance;
    CHECK_VK(vkCreateInstance(&instance_info, NULL, &instance));
    PFN_vkCreateDebugUtilsMessengerEXT create_messenger =
        (PFN_vkCreateDebugUtilsMessengerEXT)vkGetInstanceProcAddr(instance, "vkCreateDebugUtilsMessengerEXT");
    PFN_vkDestroyDebugUtilsMessengerEXT destroy_messenger =
        (PFN_vkDestroyDebugUtilsMessengerEXT)vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT");
    VkDebugUtilsMessengerEXT messenger;
    CHECK_VK(create_messenger(instance, &messenger_info, NULL, &messenger));

    /* The first device, a graphics and compute queue, no extra feature. */
    uint32_t count = 1;
    VkPhysicalDevice physical;
    VkResult enumerated = vkEnumeratePhysicalDevices(instance, &count, &physical);
    if ((enumerated != VK_SUCCESS && enumerated != VK_INCOMPLETE) || count == 0) {
        fprintf(stderr, "no Vulkan device\n");
        return 1;
    }
    uint32_t families = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(physical, &families, NULL);
    VkQueueFamilyProperties family_props[16];
    families = families > 16 ? 16 : families;
    vkGetPhysicalDeviceQueueFamilyProperties(physical, &families, family_props);
    const VkQueueFlags wanted = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
    uint32_t family = 0;
    while (family < families && (family_props[family].queueFlags & wanted) != wanted) {
        family++;
    }
    if (family == families) {
        fprintf(stderr, "no graphics and compute queue family\n");
        return 1;
    }
    float priority = 1.0f;
    VkDeviceQueueCreateInfo queue_info = {.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    queue_info.queueFamilyIndex = family;
    queue_info.queueCount = 1;
    queue_info.pQueuePriorities = &priority;
    VkDeviceCreateInfo device_info = {.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    device_info.queueCreateInfoCount = 1;
    device_info.pQueueCreateInfos = &queue_info;
    VkDevice device;
    CHECK_VK(vkCreateDevice(physical, &device_info, NULL, &device));
    VkQueue queue;
    vkGetDeviceQueue(device, family, 0, &queue);

    /* The host's images and buffers. */
    const VkImageUsageFlags depth_usage =
        VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT;
    Image depth = create_image(physical, device, VK_FORMAT_D32_SFLOAT, extent, depth_usage,
                               VK_IMAGE_ASPECT_DEPTH_BIT);
    const VkImageUsageFlags ao_usage = VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
    Image ao_image = create_image(physical, device, VK_FORMAT_R32_SFLOAT, extent, ao_usage,
                                  VK_IMAGE_ASPECT_COLOR_BIT);
    Buffer vertex_buffer =
        create_buffer(physical, device, vertex_bytes, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    Buffer index_buffer =
        create_buffer(physical, device, index_bytes, VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
    Buffer readback = create_buffer(physical, device, pixels * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    void *mapped;
    CHECK_VK(vkMapMemory(device, vertex_buffer.memory, 0, vertex_bytes, 0, &mapped));
    memcpy(mapped, vertices, vertex_bytes);
    vkUnmapMemory(device, vertex_buffer.memory);
    CHECK_VK(vkMapMemory(device, index_buffer.memory, 0, index_bytes, 0, &mapped));
    memcpy(mapped, indices, index_bytes);
    vkUnmapMemory(device, index_buffer.memory);

    /* The host's depth pass: a render pass with one D32 attachment, and a pipeline with a
     * vertex shader only. */
    VkAttachmentDescription attachment;
    memset(&attachment, 0, sizeof attachment);
    attachment.format = VK_FORMAT_D32_SFLOAT;
    attachment.samples = VK_SAMPLE_COUNT_1_BIT;
    attachment.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    attachment.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    attachment.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    attachment.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    attachment.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    attachment.finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
    VkAttachmentReference depth_reference = {0, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
    VkSubpassDescription subpass;
    memset(&subpass, 0, sizeof subpass);
    subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    subpass.pDepthStencilAttachment = &depth_reference;
    VkRenderPassCreateInfo render_pass_info = {.sType = VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    render_pass_info.attachmentCount = 1;
    render_pass_info.pAttachments = &attachment;
    render_pass_info.subpassCount = 1;
    render_pass_info.pSubpasses = &subpass;
    VkRenderPass render_pass;
    CHECK_VK(vkCreateRenderPass(device, &render_pass_info, NULL, &render_pass));
    VkFramebufferCreateInfo framebuffer_info = {.sType = VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
    framebuffer_info.renderPass = render_pass;
    framebuffer_info.attachmentCount = 1;
    framebuffer_info.pAttachments = &depth.view;
    framebuffer_info.width = extent.width;
    framebuffer_info.height = extent.height;
    framebuffer_info.layers = 1;
    VkFramebuffer framebuffer;
    CHECK_VK(vkCreateFramebuffer(device, &framebuffer_info, NULL, &framebuffer));
    VkShaderModuleCreateInfo module_info = {.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    module_info.codeSize = shader_bytes;
    module_info.pCode = shader_code;
    VkShaderModule vertex_shader;
    CHECK_VK(vkCreateShaderModule(device, &module_info, NULL, &vertex_shader));
    VkPushConstantRange push_range = {VK_SHADER_STAGE_VERTEX_BIT, 0, 64};
    VkPipelineLayoutCreateInfo layout_info = {.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    layout_info.pushConstantRangeCount = 1;
    layout_info.pPushConstantRanges = &push_range;
    VkPipelineLayout pipeline_layout;
    CHECK_VK(vkCreatePipelineLayout(device, &layout_info, NULL, &pipeline_layout));
    VkPipelineShaderStageCreateInfo stage = {.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    stage.stage = VK_SHADER_STAGE_VERTEX_BIT;
    stage.module = vertex_shader;
    stage.pName = "main";
    VkVertexInputBindingDescription binding = {0, 12, VK_VERTEX_INPUT_RATE_VERTEX};
    VkVertexInputAttributeDescription attribute = {0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0};
    VkPipelineVertexInputStateCreateInfo vertex_input = {
        .sType = VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    vertex_input.vertexBindingDescriptionCount = 1;
    vertex_input.pVertexBindingDescriptions = &binding;
    vertex_input.vertexAttributeDescriptionCount = 1;
    vertex_input.pVertexAttributeDescriptions = &attribute;
    VkPipelineInputAssemblyStateCreateInfo assembly = {
        .sType = VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    assembly.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    VkViewport viewport = {0.0f, 0.0f, (float)extent.width, (float)extent.height, 0.0f, 1.0f};
    VkRect2D scissor = {{0, 0}, extent};
    VkPipelineViewportStateCreateInfo viewport_state = {
        .sType = VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    viewport_state.viewportCount = 1;
    viewport_state.pViewports = &viewport;
    viewport_state.scissorCount = 1;
    viewport_state.pScissors = &scissor;
    VkPipelineRasterizationStateCreateInfo raster = {
        .sType = VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    raster.polygonMode = VK_POLYGON_MODE_FILL;
    raster.cullMode = VK_CULL_MODE_NONE;
    raster.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    raster.lineWidth = 1.0f;
    VkPipelineMultisampleStateCreateInfo multisample = {
        .sType = VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    multisample.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkPipelineDepthStencilStateCreateInfo depth_state = {
        .sType = VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    depth_state.depthTestEnable = VK_TRUE;
    depth_state.depthWriteEnable = VK_TRUE;
    depth_state.depthCompareOp = VK_COMPARE_OP_LESS;
    VkPipelineColorBlendStateCreateInfo blend = {
        .sType = VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    VkGraphicsPipelineCreateInfo pipeline_info = {
        .sType = VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
    pipeline_info.stageCount = 1;
    pipeline_info.pStages = &stage;
    pipeline_info.pVertexInputState = &vertex_input;
    pipeline_info.pInputAssemblyState = &assembly;
    pipeline_info.pViewportState = &viewport_state;
    pipeline_info.pRasterizationState = &raster;
    pipeline_info.pMultisampleState = &multisample;
    pipeline_info.pDepthStencilState = &depth_state;
    pipeline_info.pColorBlendState = &blend;
    pipeline_info.layout = pipeline_layout;
    pipeline_info.renderPass = render_pass;
    VkPipeline pipeline;
    CHECK_VK(vkCreateGraphicsPipelines(device, VK_NULL_HANDLE, 1, &pipeline_info, NULL, &pipeline));

    /* vkao on the host's device. */
    VkaoContext *ctx;
    CHECK_VKAO(vkao_context_create(vkGetInstanceProcAddr, instance, physical, device, family, NULL, &ctx));
    VkaoAoDesc desc;
    memset(&desc, 0, sizeof desc);
    CHECK_VKAO(vkao_settings_default(&desc.settings));
    desc.settings.radius = radius;
    desc.output_write = VKAO_OUTPUT_STORE;
    desc.depth = (VkaoImage){depth.image, depth.view, VK_FORMAT_D32_SFLOAT, extent.width,
                             extent.height, depth_usage};
    VkaoImage output = {ao_image.image, ao_image.view, VK_FORMAT_R32_SFLOAT, extent.width,
                        extent.height, ao_usage};
    desc.outputs = &output;
    uint64_t needed = 0;
    CHECK_VKAO(vkao_ao_memory_needed(ctx, &desc, &needed));
    printf("device memory needed: %llu bytes\n", (unsigned long long)needed);
    /* The same, image by image: the count first, then the entries. */
    uint32_t image_count = 0;
    CHECK_VKAO(vkao_ao_memory_images(ctx, &desc, NULL, 0, &image_count));
    VkaoImageBytes memory_images[16];
    if (image_count == 0 || image_count > 16) {
        fprintf(stderr, "%u intermediate images\n", image_count);
        return 1;
    }
    CHECK_VKAO(vkao_ao_memory_images(ctx, &desc, memory_images, image_count, &image_count));
    uint64_t image_sum = 0;
    for (uint32_t i = 0; i < image_count; i++) {
        printf("  %s: %llu bytes\n", memory_images[i].name,
               (unsigned long long)memory_images[i].bytes);
        image_sum += memory_images[i].bytes;
    }
    if (image_sum != needed) {
        fprintf(stderr, "the images' bytes sum to %llu, not %llu\n",
                (unsigned long long)image_sum, (unsigned long long)needed);
        return 1;
    }
    VkaoAo *ao;
    /* Up to VKAO_MAX_FRAMES_IN_FLIGHT frames in flight on one VkaoAo (0, as memset leaves
     * it, is one); one more is refused with a message, by the query as by the creation. This
     * program waits for each frame, which any count allows. */
    desc.frames_in_flight = VKAO_MAX_FRAMES_IN_FLIGHT + 1;
    uint64_t unused_bytes = 0;
    if (vkao_ao_memory_needed(ctx, &desc, &unused_bytes) != VKAO_ERROR_INVALID_ARGUMENT ||
        vkao_ao_create(ctx, &desc, &ao) != VKAO_ERROR_INVALID_ARGUMENT ||
        strstr(vkao_last_error(), "frames_in_flight must be 1 to VKAO_MAX_FRAMES_IN_FLIGHT (8)") == NULL) {
        fprintf(stderr, "%d frames in flight were not refused: %s\n",
                VKAO_MAX_FRAMES_IN_FLIGHT + 1, vkao_last_error());
        return 1;
    }
    desc.frames_in_flight = 2;
    CHECK_VKAO(vkao_ao_create(ctx, &desc, &ao));
    /* At load time: everything these settings need is built now, so the frame compiles
     * nothing (a compile inside a frame is a hitch). */
    CHECK_VKAO(vkao_ao_prepare(ao, &desc.settings, 1));
    uint64_t pipelines = vkao_context_pipelines_created(ctx);
    /* No frame has run: its times are not ready. That is not a failure, so the last error
     * is still the refusal above (it lasts until the next failure on this thread). */
    uint64_t no_frame = 0;
    uint32_t no_passes = 0;
    if (vkao_ao_last_timings(ao, &no_frame, NULL, 0, &no_passes) != VKAO_NOT_READY ||
        strstr(vkao_last_error(), "frames_in_flight must be") == NULL) {
        fprintf(stderr, "timings before any frame: not VKAO_NOT_READY, or the last error "
                        "changed: %s\n", vkao_last_error());
        return 1;
    }

    /* One frame: the host's depth pass, vkao, the host's copy out. */
    VkCommandPoolCreateInfo pool_info = {.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pool_info.queueFamilyIndex = family;
    VkCommandPool pool;
    CHECK_VK(vkCreateCommandPool(device, &pool_info, NULL, &pool));
    VkCommandBufferAllocateInfo alloc = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    alloc.commandPool = pool;
    alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    alloc.commandBufferCount = 1;
    VkCommandBuffer cmd;
    CHECK_VK(vkAllocateCommandBuffers(device, &alloc, &cmd));
    VkCommandBufferBeginInfo begin = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    CHECK_VK(vkBeginCommandBuffer(cmd, &begin));
    VkClearValue clear;
    clear.depthStencil.depth = 1.0f;
    clear.depthStencil.stencil = 0;
    VkRenderPassBeginInfo pass_begin = {.sType = VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    pass_begin.renderPass = render_pass;
    pass_begin.framebuffer = framebuffer;
    pass_begin.renderArea = scissor;
    pass_begin.clearValueCount = 1;
    pass_begin.pClearValues = &clear;
    vkCmdBeginRenderPass(cmd, &pass_begin, VK_SUBPASS_CONTENTS_INLINE);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline);
    vkCmdPushConstants(cmd, pipeline_layout, VK_SHADER_STAGE_VERTEX_BIT, 0, 64, view_projection);
    VkDeviceSize zero = 0;
    vkCmdBindVertexBuffers(cmd, 0, 1, &vertex_buffer.buffer, &zero);
    vkCmdBindIndexBuffer(cmd, index_buffer.buffer, 0, VK_INDEX_TYPE_UINT32);
    vkCmdDrawIndexed(cmd, (uint32_t)(index_bytes / 4), 1, 0, 0, 0);
    vkCmdEndRenderPass(cmd);

    /* Identities where a zeroed struct would hold zero matrices (a still camera). */
    VkaoFrameInput input;
    CHECK_VKAO(vkao_frame_input_default(&input));
    memcpy(input.projection, projection, sizeof input.projection);
    /* The render pass left the depth in DEPTH_STENCIL_ATTACHMENT_OPTIMAL after its tests. */
    input.depth_state = (VkaoState){VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
                                    VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT |
                                        VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT,
                                    VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT};
    input.output_state = (VkaoState){VK_IMAGE_LAYOUT_UNDEFINED, VK_PIPELINE_STAGE_2_NONE,
                                     VK_ACCESS_2_NONE};
    input.output_final = (VkaoState){VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                                     VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT};
    /* A jitter beyond a pixel (a unit mistake) and a dynamic-resolution extent beyond the
     * images are refused before anything is recorded. */
    VkaoFrameInput wrong = input;
    wrong.jitter[0] = 3.0f;
    if (vkao_ao_record(ao, cmd, &wrong) != VKAO_ERROR_INVALID_ARGUMENT ||
        strstr(vkao_last_error(), "FrameInput::jitter") == NULL) {
        fprintf(stderr, "a 3-pixel jitter was not refused: %s\n", vkao_last_error());
        return 1;
    }
    wrong = input;
    wrong.extent = (VkExtent2D){extent.width + 1, extent.height};
    if (vkao_ao_record(ao, cmd, &wrong) != VKAO_ERROR_INVALID_ARGUMENT ||
        strstr(vkao_last_error(), "is not a part of the") == NULL) {
        fprintf(stderr, "an extent beyond the images was not refused: %s\n", vkao_last_error());
        return 1;
    }
    CHECK_VKAO(vkao_ao_record(ao, cmd, &input));

    VkBufferImageCopy region;
    memset(&region, 0, sizeof region);
    region.imageSubresource = (VkImageSubresourceLayers){VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = (VkExtent3D){extent.width, extent.height, 1};
    vkCmdCopyImageToBuffer(cmd, ao_image.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                           readback.buffer, 1, &region);
    VkMemoryBarrier to_host = {.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    to_host.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    to_host.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1,
                         &to_host, 0, NULL, 0, NULL);
    CHECK_VK(vkEndCommandBuffer(cmd));
    VkSubmitInfo submit = {.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &cmd;
    CHECK_VK(vkQueueSubmit(queue, 1, &submit, VK_NULL_HANDLE));
    CHECK_VK(vkQueueWaitIdle(queue));
    CHECK_VKAO(vkao_ao_frame_finished(ao));
    if (vkao_context_pipelines_created(ctx) != pipelines) {
        fprintf(stderr, "the frame created pipelines after vkao_ao_prepare\n");
        return 1;
    }
    printf("pipelines created: %llu, none in the frame\n", (unsigned long long)pipelines);

    uint64_t frame = 0;
    VkaoPassTime passes[16];
    uint32_t pass_count = 0;
    CHECK_VKAO(vkao_ao_last_timings(ao, &frame, passes, 16, &pass_count));
    for (uint32_t i = 0; i < pass_count && i < 16; i++) {
        printf("frame %llu: %s: %.3f ms\n", (unsigned long long)frame, passes[i].name, passes[i].ms);
    }

    CHECK_VK(vkMapMemory(device, readback.memory, 0, pixels * 4, 0, &mapped));
    FILE *out = fopen(ao_path, "wb");
    if (!out || fwrite(mapped, 4, pixels, out) != pixels) {
        fprintf(stderr, "cannot write %s\n", ao_path);
        return 1;
    }
    fclose(out);
    vkUnmapMemory(device, readback.memory);

    /* Teardown: vkao's objects first, then the host's. */
    vkao_ao_destroy(ao);
    vkao_context_destroy(ctx);
    vkDestroyCommandPool(device, pool, NULL);
    vkDestroyPipeline(device, pipeline, NULL);
    vkDestroyPipelineLayout(device, pipeline_layout, NULL);
    vkDestroyShaderModule(device, vertex_shader, NULL);
    vkDestroyFramebuffer(device, framebuffer, NULL);
    vkDestroyRenderPass(device, render_pass, NULL);
    Buffer buffers[] = {vertex_buffer, index_buffer, readback};
    for (int i = 0; i < 3; i++) {
        vkDestroyBuffer(device, buffers[i].buffer, NULL);
        vkFreeMemory(device, buffers[i].memory, NULL);
    }
    Image images[] = {depth, ao_image};
    for (int i = 0; i < 2; i++) {
        vkDestroyImageView(device, images[i].view, NULL);
        vkDestroyImage(device, images[i].image, NULL);
        vkFreeMemory(device, images[i].memory, NULL);
    }
    vkDestroyDevice(device, NULL);
    destroy_messenger(instance, messenger, NULL);
    vkDestroyInstance(instance, NULL);
    free(vertices);
    free(indices);
    free(shader_code);
    free(view_projection);
    free(projection);
    printf("validation: %d messages\n", messages);
    return messages == 0 ? 0 : 1;
}

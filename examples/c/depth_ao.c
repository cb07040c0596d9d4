/*
 * vkao from C: a host that creates its own Vulkan instance (validation and synchronization
 * validation on) and device, uploads a depth buffer into its own D32 image, records vkao's
 * gtao into its own command buffer, into its own R32F storage image, and copies it out.
 *
 *   depth_ao DEPTH.f32 WIDTH HEIGHT PROJECTION.f32 RADIUS AO.f32
 *
 * DEPTH.f32 holds WIDTH x HEIGHT stored depth values (row 0 at the top), PROJECTION.f32 the
 * 16 floats of the projection (column-major); AO.f32 receives k_A per pixel. Prints the
 * passes' GPU times and the number of validation messages; exits 1 on any failure or
 * validation message. tests/c_example.rs (in capi/) builds it with the system C compiler
 * and compares its AO with vkao's own frame of the same depth.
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

static void *read_file(const char *path, size_t expected) {
    FILE *f = fopen(path, "rb");
    void *data = malloc(expected);
    if (!f || !data || fread(data, 1, expected, f) != expected) {
        fprintf(stderr, "cannot read %zu bytes from %s\n", expected, path);
        exit(1);
    }
    fclose(f);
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
    if (argc != 7) {
        fprintf(stderr, "usage: %s DEPTH.f32 WIDTH HEIGHT PROJECTION.f32 RADIUS AO.f32\n", argv[0]);
        return 1;
    }
    const VkExtent2D extent = {(uint32_t)atoi(argv[2]), (uint32_t)atoi(argv[3])};
    const size_t pixels = (size_t)extent.width * extent.height;
    float *depth_values = read_file(argv[1], pixels * sizeof(float));
    float *projection = read_file(argv[4], 16 * sizeof(float));
    const float radius = (float)atof(argv[5]);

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
    Image depth = create_image(physical, device, VK_FORMAT_D32_SFLOAT, extent,
                               VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                               VK_IMAGE_ASPECT_DEPTH_BIT);
    const VkImageUsageFlags ao_usage = VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
    Image ao_image = create_image(physical, device, VK_FORMAT_R32_SFLOAT, extent, ao_usage,
                                  VK_IMAGE_ASPECT_COLOR_BIT);
    Buffer upload = create_buffer(physical, device, pixels * 4, VK_BUFFER_USAGE_TRANSFER_SRC_BIT);
    Buffer readback = create_buffer(physical, device, pixels * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    void *mapped;
    CHECK_VK(vkMapMemory(device, upload.memory, 0, pixels * 4, 0, &mapped));
    memcpy(mapped, depth_values, pixels * 4);
    vkUnmapMemory(device, upload.memory);

    /* vkao on the host's device. */
    VkaoContext *ctx;
    CHECK_VKAO(vkao_context_create(vkGetInstanceProcAddr, instance, physical, device, family, NULL, &ctx));
    VkaoAoDesc desc;
    memset(&desc, 0, sizeof desc);
    CHECK_VKAO(vkao_settings_default(&desc.settings));
    desc.settings.radius = radius;
    desc.output_write = VKAO_OUTPUT_STORE;
    desc.depth = (VkaoImage){depth.image, depth.view, VK_FORMAT_D32_SFLOAT, extent.width,
                             extent.height, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT};
    VkaoImage output = {ao_image.image, ao_image.view, VK_FORMAT_R32_SFLOAT, extent.width,
                        extent.height, ao_usage};
    desc.outputs = &output;
    VkaoAo *ao;
    CHECK_VKAO(vkao_ao_create(ctx, &desc, &ao));

    /* One frame: the host's upload, vkao, the host's copy out. */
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
    VkImageMemoryBarrier to_dst = {.sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
    to_dst.dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    to_dst.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    to_dst.newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    to_dst.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    to_dst.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    to_dst.image = depth.image;
    to_dst.subresourceRange = (VkImageSubresourceRange){VK_IMAGE_ASPECT_DEPTH_BIT, 0, 1, 0, 1};
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0,
                         0, NULL, 0, NULL, 1, &to_dst);
    VkBufferImageCopy region;
    memset(&region, 0, sizeof region);
    region.imageSubresource = (VkImageSubresourceLayers){VK_IMAGE_ASPECT_DEPTH_BIT, 0, 0, 1};
    region.imageExtent = (VkExtent3D){extent.width, extent.height, 1};
    vkCmdCopyBufferToImage(cmd, upload.buffer, depth.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1,
                           &region);

    VkaoFrameInput input;
    memset(&input, 0, sizeof input);
    memcpy(input.projection, projection, sizeof input.projection);
    for (int i = 0; i < 4; i++) {
        input.previous_from_current[i * 5] = 1.0f; /* a still camera */
    }
    input.depth_state = (VkaoState){VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                                    VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT};
    input.output_state = (VkaoState){VK_IMAGE_LAYOUT_UNDEFINED, VK_PIPELINE_STAGE_2_NONE,
                                     VK_ACCESS_2_NONE};
    input.output_final = (VkaoState){VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                                     VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT};
    CHECK_VKAO(vkao_ao_record(ao, cmd, &input));

    region.imageSubresource.aspectMask = VK_IMAGE_ASPECT_COLOR_BIT;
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

    uint64_t frame = 0;
    VkaoPassTime passes[16];
    uint32_t pass_count = 0;
    CHECK_VKAO(vkao_ao_last_timings(ao, &frame, passes, 16, &pass_count));
    for (uint32_t i = 0; i < pass_count && i < 16; i++) {
        printf("frame %llu: %s: %.3f ms\n", (unsigned long long)frame, passes[i].name, passes[i].ms);
    }

    CHECK_VK(vkMapMemory(device, readback.memory, 0, pixels * 4, 0, &mapped));
    FILE *out = fopen(argv[6], "wb");
    if (!out || fwrite(mapped, 4, pixels, out) != pixels) {
        fprintf(stderr, "cannot write %s\n", argv[6]);
        return 1;
    }
    fclose(out);
    vkUnmapMemory(device, readback.memory);

    /* Teardown: vkao's objects first, then the host's. */
    vkao_ao_destroy(ao);
    vkao_context_destroy(ctx);
    vkDestroyCommandPool(device, pool, NULL);
    Buffer buffers[] = {upload, readback};
    for (int i = 0; i < 2; i++) {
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
    free(depth_values);
    free(projection);
    printf("validation: %d messages\n", messages);
    return messages == 0 ? 0 : 1;
}

// A C++17 program on vkao's installed C API alone: the library's defaults through typed
// enumerations, its structure sizes against the header's, and an error with its message.
// Prints "vkao package ok" and exits 0 when all hold.
#include <cstdio>
#include <cstring>

#include <vkao.h>

int main() {
    VkaoSettings settings{};
    if (vkao_settings_default(&settings) != VKAO_SUCCESS) {
        std::printf("vkao_settings_default failed: %s\n", vkao_last_error());
        return 1;
    }
    // Typed fields in C++: an enumerator, never a bare integer.
    const VkaoResolution resolution = settings.resolution;
    if (resolution != VKAO_RESOLUTION_FULL || settings.method_count != 1) {
        std::printf("unexpected defaults\n");
        return 1;
    }
    const struct {
        const char *name;
        size_t size;
    } structs[] = {
        {"VkaoHostOptions", sizeof(VkaoHostOptions)}, {"VkaoSettings", sizeof(VkaoSettings)},
        {"VkaoAoDesc", sizeof(VkaoAoDesc)},           {"VkaoFrameInput", sizeof(VkaoFrameInput)},
    };
    for (const auto &s : structs) {
        if (vkao_struct_size(s.name) != s.size) {
            std::printf("%s: %zu in the header, %zu in the library\n", s.name, s.size,
                        vkao_struct_size(s.name));
            return 1;
        }
    }
    // A misuse is an error code with a message, never a crash.
    if (vkao_settings_default(nullptr) != VKAO_ERROR_INVALID_ARGUMENT ||
        std::strcmp(vkao_last_error(), "out is NULL") != 0) {
        std::printf("NULL was not refused as documented\n");
        return 1;
    }
    std::printf("vkao package ok\n");
    return 0;
}

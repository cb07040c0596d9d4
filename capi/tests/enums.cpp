/* The header in C++: each enumeration a structure holds has uint32_t beneath it, the fields
 * take the enumeration's type, and the defaults arrive as enumerators. Exits 1 on a wrong
 * default; a wrong type does not compile. */
#include <cstdint>
#include <cstdio>
#include <type_traits>

#include "vkao.h"

template <typename Field, typename Enum>
constexpr bool holds() {
    return std::is_same_v<Field, Enum> && std::is_same_v<std::underlying_type_t<Enum>, uint32_t>;
}

static_assert(holds<std::remove_extent_t<decltype(VkaoSettings::methods)>, VkaoMethod>());
static_assert(holds<decltype(VkaoSettings::normals), VkaoNormalSource>());
static_assert(holds<decltype(VkaoSettings::resolution), VkaoResolution>());
static_assert(holds<decltype(VkaoSettings::denoise), VkaoDenoise>());
static_assert(holds<decltype(VkaoSettings::depth_reads), VkaoDepthReads>());
static_assert(holds<decltype(VkaoAoDesc::output_write), VkaoOutputWrite>());
static_assert(holds<decltype(VkaoAoDesc::normal_encoding), VkaoNormalEncoding>());
static_assert(holds<decltype(VkaoFrameInput::clip_depth), VkaoClipDepth>());

int main() {
    VkaoSettings settings{};
    if (vkao_settings_default(&settings) != VKAO_SUCCESS) {
        return 1;
    }
    bool defaults = settings.methods[0] == VKAO_METHOD_GTAO &&
                    settings.normals == VKAO_NORMALS_FROM_DEPTH &&
                    settings.resolution == VKAO_RESOLUTION_FULL &&
                    settings.denoise == VKAO_DENOISE_SINGLE &&
                    settings.depth_reads == VKAO_DEPTH_READS_FOR_DEVICE;
    settings.resolution = VKAO_RESOLUTION_HALF;
    std::printf("%s\n", defaults ? "defaults" : "wrong defaults");
    return defaults ? 0 : 1;
}

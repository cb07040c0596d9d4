/* Checks include/vkao.h against the library: every structure the header declares has the
 * size the library was built with (vkao_struct_size). Exits 1 on a mismatch. */
#include <stdio.h>

#include "vkao.h"

#define CHECK(type)                                                                     \
    if (sizeof(type) != vkao_struct_size(#type)) {                                      \
        printf("%s: %zu in the header, %zu in the library\n", #type, sizeof(type),      \
               vkao_struct_size(#type));                                                \
        failures++;                                                                     \
    }

int main(void) {
    int failures = 0;
    CHECK(VkaoHostOptions);
    CHECK(VkaoMemory);
    CHECK(VkaoSettings);
    CHECK(VkaoImage);
    CHECK(VkaoState);
    CHECK(VkaoAoDesc);
    CHECK(VkaoFrameInput);
    CHECK(VkaoPassTime);
    CHECK(VkaoImageBytes);
    if (vkao_struct_size("NoSuchStruct") != 0) {
        failures++;
    }
    printf("%d mismatches\n", failures);
    return failures == 0 ? 0 : 1;
}

# A C++17 engine's build finding vkao as an installed package (scripts/install-c PREFIX,
# then cmake -DCMAKE_PREFIX_PATH=PREFIX): find_package and the imported target are all it
# needs; the header's folder and Vulkan come with vkao::vkao.
cmake_minimum_required(VERSION 3.16)
project(vkao_cpp_example LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(vkao 0.2 REQUIRED)

add_executable(settings_check main.cpp)
target_link_libraries(settings_check PRIVATE vkao::vkao)

add_executable(settings_check_static main.cpp)
target_link_libraries(settings_check_static PRIVATE vkao::vkao_static)

cmake_minimum_required(VERSION 3.25)
project(labseq VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
# -O2 for releases: what the benchmarks were measured with, and GCC 12 at -O3 reports false
# -Wrestrict/-Warray-bounds warnings inside libstdc++ (GCC bug 105329).
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")

option(LABSEQ_WERROR "Treat warnings as errors (CI)" OFF)
option(LABSEQ_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LABSEQ_FUZZ "Build the libFuzzer harnesses (needs clang)" OFF)
option(LABSEQ_BENCH "Build the benchmarks under test/bench" ON)

# Record a shared library as needed only if something links against it: the `labseq` program uses
# no OpenCV video I/O (only the V4L2 camera does), and every library it loads costs startup time.
add_link_options(LINKER:--as-needed)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(LabseqWarnings)
include(LabseqDeps)
include(LabseqLayers)

enable_testing()

# The layers, bottom up (docs/CONVENTIONS.md): each may use only the layers below it.
#            component  layer  libraries                                    folders
labseq_layer(common     0      labseq_common                                devices/common)
labseq_layer(arm        1      labseq_arm                                   devices/arm)
labseq_layer(platform   1      labseq_platform                              devices/platform)
labseq_layer(vision     1      labseq_vision                                devices/vision)
labseq_layer(vm         2      labseq_vm                                    runtime/vm)
labseq_layer(state      2      labseq_state                                 runtime/state)
labseq_layer(builtins   3      labseq_builtins                              builtins)
labseq_layer(lang       3      "labseq_lang;labseq_lang_internals"          lang)
labseq_layer(robot      4      labseq_robot                                 devices/robot)
labseq_layer(host       5      labseq_runtime                               runtime)
labseq_layer(sila_discovery 5  labseq_sila_discovery                        runtime/sila/discovery)
labseq_layer(lab        6      labseq_lab                                   devices/lab)
labseq_layer(control    6      labseq_control                               runtime/control)
labseq_layer(server     7      labseq_server                                runtime/server)
labseq_layer(sila       7      "labseq_sila;labseq_sila_proto"              runtime/sila)
labseq_layer(cli        8      labseq                                       cli)

add_subdirectory(devices)
add_subdirectory(runtime)
add_subdirectory(builtins)
add_subdirectory(lang)
add_subdirectory(cli)
add_subdirectory(test)
include(LabseqInstall)
labseq_check_layers(${PROJECT_SOURCE_DIR})

# Dependencies, all from Debian 12 packages (see .ci/deps).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(doctest REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)
find_package(PNG REQUIRED)
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  set(LABSEQ_BENCH OFF)
endif()

# Debian splits OpenCV into per-module -dev packages without a CMake config; import the two we
# use. Image files go through libpng instead of imgcodecs (see devices/vision/png_file.hpp) and the
# camera through the V4L2 API itself instead of videoio (devices/vision/v4l2_camera.hpp): either
# would load a hundred or more shared libraries into every labseq start.
add_library(labseq_opencv INTERFACE)
find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(mod core imgproc)
  find_library(OPENCV_${mod}_LIB opencv_${mod} REQUIRED)
  target_link_libraries(labseq_opencv INTERFACE ${OPENCV_${mod}_LIB})
endforeach()
target_include_directories(labseq_opencv SYSTEM INTERFACE ${OPENCV_INCLUDE_DIR})

find_program(RE2C_EXECUTABLE re2c REQUIRED)
find_package(BISON 3.8 REQUIRED)

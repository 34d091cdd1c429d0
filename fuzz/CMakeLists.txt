# Fuzz targets (libFuzzer, ASan, UBSan): a project of its own, built with clang by
# scripts/fuzz.sh. The library sources are compiled here again with the sanitizers.
cmake_minimum_required(VERSION 3.18)
project(meshseg_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
# No build type: the flags are ours. -O1 and line tables only (the usual fuzzing build, and it
# compiles much faster than -O2 -g under ASan); Eigen's and libstdc++'s bounds assertions on, so
# an index out of range inside an allocation aborts too.
set(CMAKE_BUILD_TYPE "" CACHE STRING "Build type (leave empty)" FORCE)
add_compile_options(-O1 -gline-tables-only -D_GLIBCXX_ASSERTIONS)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMesh REQUIRED)
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)

set(ROOT ${CMAKE_CURRENT_SOURCE_DIR}/..)
# -fno-sanitize-recover: the first undefined behaviour stops the run like a crash.
set(SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)

# A glob, not a list: native/src is being split into more files.
file(GLOB CORE_SOURCES CONFIGURE_DEPENDS ${ROOT}/native/src/*.cpp)
add_library(meshseg_core_fuzz STATIC ${CORE_SOURCES})
target_include_directories(meshseg_core_fuzz PUBLIC ${ROOT}/native/include)
target_compile_definitions(meshseg_core_fuzz PUBLIC _USE_MATH_DEFINES)
get_target_property(_om_inc OpenMeshCore INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(meshseg_core_fuzz SYSTEM PUBLIC ${_om_inc} ${EMBREE_INCLUDE_DIRS})
# The library gets coverage edges too (fuzzer-no-link), without libFuzzer's main.
target_compile_options(meshseg_core_fuzz PUBLIC ${SANITIZE} -fsanitize=fuzzer-no-link)
target_link_options(meshseg_core_fuzz PUBLIC ${SANITIZE})
target_link_libraries(meshseg_core_fuzz PUBLIC Eigen3::Eigen OpenMeshCore embree TBB::tbb)

file(GLOB TARGET_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(source ${TARGET_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE meshseg_core_fuzz)
endforeach()

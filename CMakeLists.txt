cmake_minimum_required(VERSION 3.18)
project(meshseg VERSION 0.1.0 LANGUAGES CXX)

# CMake >= 3.30 (4.x on PATH, or pip's): Debian 12's CGAL config (bench only) still calls the
# FindBoost module, which policy CMP0167 removes, and resets policies itself; default it to the
# old behaviour, as CMake 3.25 (Debian's) has it. The other Debian configs (OpenMesh, embree,
# TBB, GTest, pybind11) configure unchanged under CMake 3.18 to 4.x.
set(CMAKE_POLICY_DEFAULT_CMP0167 OLD)

# Release unless told otherwise: every figure this project quotes is a Release figure.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# pip / scikit-build-core (pyproject.toml) sets SKBUILD and turns tests and benchmarks off.
option(MESHSEG_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MESHSEG_BUILD_BENCH "Build the benchmarks (CGAL comparison when CGAL is found)" ON)
option(MESHSEG_BUILD_PYTHON "Build the Python module (into addon/meshseg, or into the wheel)" ON)

# Sanitizer builds (scripts/test_sanitize.sh, in their own build directory): "address" is ASan
# and UBSan (UB stops the program), "thread" is TSan; the module then stays in the build
# directory, not in addon/meshseg.
set(MESHSEG_SANITIZE "" CACHE STRING "Sanitizers: empty (none), address (ASan + UBSan) or thread")
if(MESHSEG_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
elseif(MESHSEG_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(NOT MESHSEG_SANITIZE STREQUAL "")
  message(FATAL_ERROR "MESHSEG_SANITIZE must be empty, address or thread, not '${MESHSEG_SANITIZE}'")
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMesh REQUIRED)
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)

# Our own code builds without warnings at -Wall -Wextra; third-party headers are SYSTEM.
set(MESHSEG_WARNINGS -Wall -Wextra)

file(GLOB MESHSEG_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/native/src/*.cpp)
add_library(meshseg_core STATIC ${MESHSEG_CORE_SOURCES})
target_include_directories(meshseg_core PUBLIC ${CMAKE_SOURCE_DIR}/native/include)
target_compile_options(meshseg_core PRIVATE ${MESHSEG_WARNINGS})
target_compile_definitions(meshseg_core PUBLIC _USE_MATH_DEFINES)
# OpenMesh's and Embree's headers are not ours: include them as system headers.
get_target_property(_om_inc OpenMeshCore INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(meshseg_core SYSTEM PUBLIC ${_om_inc} ${EMBREE_INCLUDE_DIRS})
target_link_libraries(meshseg_core PUBLIC Eigen3::Eigen OpenMeshCore embree TBB::tbb)

if(MESHSEG_BUILD_PYTHON)
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python 3.11 COMPONENTS Interpreter Development.Module REQUIRED)
  find_package(pybind11 CONFIG REQUIRED)
  file(GLOB MESHSEG_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/native/python/*.cpp)
  # NO_EXTRAS: no LTO (its serial link step is slow and noisy), our own flags only.
  pybind11_add_module(_native NO_EXTRAS ${MESHSEG_PY_SOURCES})
  target_compile_options(_native PRIVATE ${MESHSEG_WARNINGS})
  target_link_libraries(_native PRIVATE meshseg_core)
  if(NOT SKBUILD AND MESHSEG_SANITIZE STREQUAL "")
    # Developer build: the module lives inside the checkout's package, so that python3 with
    # addon/ on its path and Blender (add-on from the checkout) both find it there.
    set_target_properties(_native PROPERTIES
      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_SOURCE_DIR}/addon/meshseg
      LIBRARY_OUTPUT_DIRECTORY_RELEASE ${CMAKE_SOURCE_DIR}/addon/meshseg)
  endif()
  # Install (the wheel's layout, relative to site-packages): the package meshseg/ with its
  # Python code, the shipped model and the module. OpenMesh, Embree and TBB stay shared
  # libraries here (Debian ships no static ones); scripts/build_wheel.sh copies them into the
  # wheel with auditwheel repair.
  install(TARGETS _native LIBRARY DESTINATION meshseg COMPONENT python)
  install(DIRECTORY ${CMAKE_SOURCE_DIR}/addon/meshseg/ DESTINATION meshseg COMPONENT python
          FILES_MATCHING PATTERN "*.py" PATTERN "*.json"
          PATTERN "__pycache__" EXCLUDE)
endif()

if(MESHSEG_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  file(GLOB MESHSEG_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/native/*.cpp)
  add_executable(meshseg_tests ${MESHSEG_TEST_SOURCES})
  target_compile_options(meshseg_tests PRIVATE ${MESHSEG_WARNINGS})
  target_compile_definitions(meshseg_tests PRIVATE
    MESHSEG_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data")
  target_link_libraries(meshseg_tests PRIVATE meshseg_core GTest::gtest GTest::gtest_main)
  include(GoogleTest)
  gtest_discover_tests(meshseg_tests DISCOVERY_TIMEOUT 60)
endif()

if(MESHSEG_BUILD_BENCH)
  add_subdirectory(bench)
endif()

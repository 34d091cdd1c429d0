# Benchmarks: our features per criterion, and CGAL's sdf_values on the same mesh when CGAL is
# installed (libcgal-dev), so the ratio is measured in one run on one machine; and CGAL's
# isotropic remeshing for the resolution-quality bench.
add_executable(bench_features bench_features.cpp)
target_link_libraries(bench_features PRIVATE meshseg_core)
target_compile_options(bench_features PRIVATE ${MESHSEG_WARNINGS})

find_package(CGAL QUIET)
if(CGAL_FOUND)
  add_executable(bench_cgal_sdf bench_cgal_sdf.cpp)
  target_link_libraries(bench_cgal_sdf PRIVATE CGAL::CGAL)
  target_compile_definitions(bench_cgal_sdf PRIVATE CGAL_DISABLE_ROUNDING_MATH_CHECK)
  # Isotropic remeshing for bench/run_resolution_quality.py (labels carried by closest face).
  add_executable(bench_cgal_remesh bench_cgal_remesh.cpp)
  target_link_libraries(bench_cgal_remesh PRIVATE CGAL::CGAL)
  target_compile_definitions(bench_cgal_remesh PRIVATE CGAL_DISABLE_ROUNDING_MATH_CHECK)
else()
  message(STATUS "CGAL not found: bench_cgal_sdf is not built")
endif()

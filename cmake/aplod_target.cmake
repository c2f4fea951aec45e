# aplod_library(NAME SOURCES... [DEPS ...] [PRIVATE_DEPS ...]): one static library per module
# folder, warnings on, the repository root on the include path so code writes
# #include "mesh/mesh.h". Every module library is listed in the global property
# APLOD_MODULES, from which the layout test's link graph is written (tests/CMakeLists.txt).
set(APLOD_WARNINGS -Wall -Wextra -Wpedantic $<$<CXX_COMPILER_ID:GNU>:-Wshadow=local> -Wnon-virtual-dtor
  # GCC 12 reports -Wrestrict inside std::operator+("literal", std::string&&) at -O2, a
  # false positive fixed in GCC 13 (GCC bug 105651).
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict>)
set(APLOD_SANITIZER_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)

function(aplod_apply_options target)
  target_compile_options(${target} PRIVATE ${APLOD_WARNINGS})
  if(APLOD_FUZZ)  # coverage for libFuzzer, and the sanitizers the fuzz targets link (UB is fatal: a finding)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                           -fno-omit-frame-pointer)
  endif()
  if(APLOD_SANITIZE)
    target_compile_options(${target} PRIVATE ${APLOD_SANITIZER_FLAGS})
    target_link_options(${target} PRIVATE ${APLOD_SANITIZER_FLAGS})
    # The inner-loop invariants (DCHECK, util/check.h) run where the sanitizers run.
    target_compile_definitions(${target} PRIVATE APLOD_DCHECK_ALWAYS=1)
  endif()
endfunction()

function(aplod_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(aplod_${name} STATIC ${ARG_SOURCES})
  add_library(aplod::${name} ALIAS aplod_${name})
  target_include_directories(aplod_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(aplod_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  aplod_apply_options(aplod_${name})
  if(APLOD_SANITIZE)
    target_link_options(aplod_${name} INTERFACE ${APLOD_SANITIZER_FLAGS})
  endif()
  set_property(GLOBAL APPEND PROPERTY APLOD_MODULES ${name})
endfunction()

# aplod_cgal_objects(NAME SOURCES...): the few translation units that include CGAL, as an
# object library of their own: CGAL::CGAL adds -frounding-math to whatever links it, and its
# headers cost about 30 s and 1.5 GB per unit (docs/DEPENDENCIES.md, pitfall 5). The module
# library takes $<TARGET_OBJECTS:NAME> among its sources and links gmp and mpfr.
function(aplod_cgal_objects name)
  cmake_parse_arguments(ARG "" "" "SOURCES" ${ARGN})
  add_library(${name} OBJECT ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE CGAL::CGAL CGAL::Eigen3_support glm::glm TBB::tbb)
  aplod_apply_options(${name})
  # CGAL's own headers trip GCC 12's -Wmaybe-uninitialized (docs/DEPENDENCIES.md, pitfall 8).
  target_compile_options(${name} PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
endfunction()

find_package(doctest REQUIRED)

# One shared doctest main, compiled once for all test programs.
add_library(mrfluid_doctest_main STATIC doctest_main.cpp)
target_link_libraries(mrfluid_doctest_main PUBLIC doctest::doctest mrfluid_dev)
target_include_directories(mrfluid_doctest_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)

# mrfluid_add_test(NAME <name> SOURCES <files...> [LABELS <labels...>] [TIMEOUT <s>] [COST <s>] [FULL_OPT])
# Builds one doctest program and registers it with ctest. Labels: unit, validation, static, packaging,
# long (left out of the default suite, and its program out of the mrfluid_tests target), extended
# (the same, but CI runs them right after the default suite: validations of half a minute or more
# whose compile and run would crowd the default suite's 10 minutes). COST: the
# test's seconds on one core, so that ctest starts the longest tests first on a fresh build (which
# has no timing data yet) instead of leaving them to the end on one core.
# Optimisation: in Release the test programs are compiled with MRFLUID_TEST_OPT_FLAGS (-O2) after the
# build type's -O3: their scenes are small, so -O3's extra inlining and unrolling costs more compile
# time (12 % of the suite's build) than it saves at run time. FULL_OPT (and the label long) keeps -O3
# for programs whose run time is in the kernels (validation_plan_invariance: 36 s at -O3, 60 s at
# -O2). The results are the same bits either way: no -ffast-math, and no FMA in a portable build.
set(MRFLUID_TEST_OPT_FLAGS "-O2" CACHE STRING
  "Release compile flags of the test programs without FULL_OPT (empty: the build type's own)")
function(mrfluid_test_optimisation target)
  if(MRFLUID_TEST_OPT_FLAGS AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    separate_arguments(opt_flags UNIX_COMMAND "${MRFLUID_TEST_OPT_FLAGS}")
    target_compile_options(${target} PRIVATE "$<$<CONFIG:Release>:${opt_flags}>")
  endif()
endfunction()

function(mrfluid_add_test)
  cmake_parse_arguments(T "FULL_OPT" "NAME;TIMEOUT;COST" "SOURCES;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE mrfluid_doctest_main)
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  if(NOT T_FULL_OPT AND NOT "long" IN_LIST T_LABELS)
    mrfluid_test_optimisation(${T_NAME})
  endif()
  if("long" IN_LIST T_LABELS)
    set_property(GLOBAL APPEND PROPERTY mrfluid_long_test_programs ${T_NAME})
  elseif("extended" IN_LIST T_LABELS)
    set_property(GLOBAL APPEND PROPERTY mrfluid_extended_test_programs ${T_NAME})
  else()
    set_property(GLOBAL APPEND PROPERTY mrfluid_test_programs ${T_NAME})
  endif()
  add_test(NAME ${T_NAME} COMMAND ${T_NAME})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  # ctest runs tests side by side on every core: each test on one thread (unit_threads sets its own
  # counts), and idle OpenMP threads sleep instead of spinning on a core another test needs.
  set_tests_properties(${T_NAME} PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT}
    ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive")
  if(T_COST)
    set_tests_properties(${T_NAME} PROPERTIES COST ${T_COST})
  endif()
endfunction()

# mrfluid_add_failtest(NAME <name> SOURCE <file> REGEX <expected diagnostic>)
# A program that must NOT compile; the test passes when the compiler rejects it with the message.
function(mrfluid_add_failtest)
  cmake_parse_arguments(T "" "NAME;SOURCE;REGEX" "" ${ARGN})
  add_executable(${T_NAME} EXCLUDE_FROM_ALL ${T_SOURCE})
  target_link_libraries(${T_NAME} PRIVATE mrfluid::mrfluid)
  add_test(NAME ${T_NAME}
    COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target ${T_NAME} --config $<CONFIG>)
  set_tests_properties(${T_NAME} PROPERTIES WILL_FAIL OFF PASS_REGULAR_EXPRESSION "${T_REGEX}" LABELS "static")
endfunction()

# Every module keeps its own CMakeLists.txt in a folder below; they are picked up here. The
# sanitizer build (scripts/run-sanitizers.sh) runs the unit tests only and skips the rest.
option(MRFLUID_BUILD_VALIDATION "Build the validation tests (tests/validation)" ON)
set(mrfluid_test_globs ${CMAKE_CURRENT_SOURCE_DIR}/unit/* ${CMAKE_CURRENT_SOURCE_DIR}/static
  ${CMAKE_CURRENT_SOURCE_DIR}/failtest)
if(MRFLUID_BUILD_VALIDATION)
  list(APPEND mrfluid_test_globs ${CMAKE_CURRENT_SOURCE_DIR}/validation/*)
endif()
file(GLOB mrfluid_test_dirs LIST_DIRECTORIES true ${mrfluid_test_globs})
list(SORT mrfluid_test_dirs)
foreach(dir ${mrfluid_test_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
add_subdirectory(packaging)

# `cmake --build build --target mrfluid_tests` builds the default suite's test programs only
# (scripts/run-tests.sh): the examples, benchmarks, extended and long validations are not needed by
# `ctest -LE 'long|extended'`, and CI builds them in a later stage. `--target mrfluid_extended_tests`
# and `--target mrfluid_long_tests` build the others' programs (for `ctest -L extended`, `-L long`).
get_property(mrfluid_test_programs GLOBAL PROPERTY mrfluid_test_programs)
add_custom_target(mrfluid_tests)
add_dependencies(mrfluid_tests ${mrfluid_test_programs})
get_property(mrfluid_long_test_programs GLOBAL PROPERTY mrfluid_long_test_programs)
add_custom_target(mrfluid_long_tests)
if(mrfluid_long_test_programs)
  add_dependencies(mrfluid_long_tests ${mrfluid_long_test_programs})
endif()
get_property(mrfluid_extended_test_programs GLOBAL PROPERTY mrfluid_extended_test_programs)
add_custom_target(mrfluid_extended_tests)
if(mrfluid_extended_test_programs)
  add_dependencies(mrfluid_extended_tests ${mrfluid_extended_test_programs})
endif()

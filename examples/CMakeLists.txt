# Every examples/<name>/ with a main.cpp becomes the program <name>.
file(GLOB mrfluid_example_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${mrfluid_example_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/main.cpp)
    get_filename_component(name ${dir} NAME)
    add_executable(${name} ${dir}/main.cpp)
    target_link_libraries(${name} PRIVATE mrfluid_native mrfluid::scene)
    # the plot scripts (io/plot_script.hpp) are found in the source tree, wherever the program runs
    target_compile_definitions(${name} PRIVATE MRFLUID_SCRIPT_DIR="${PROJECT_SOURCE_DIR}/scripts")
  endif()
endforeach()

# A downstream project, as a user would write it.
cmake_minimum_required(VERSION 3.20)
project(mrfluid_consumer LANGUAGES CXX)

if(MRFLUID_CONSUMER_MODE STREQUAL "add_subdirectory")
  add_subdirectory(${MRFLUID_SOURCE_DIR} mrfluid)
else()
  find_package(mrfluid 0.1 CONFIG REQUIRED)
endif()

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE mrfluid::mrfluid)

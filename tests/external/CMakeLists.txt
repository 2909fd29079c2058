# Built by .ci/run against the installed library through its CMake package
# configuration, as a user's CMake project would be:
#   cmake -S tests/external -B build -DCMAKE_PREFIX_PATH=<prefix>
cmake_minimum_required(VERSION 3.16)
project(magswim_consumer C CXX)

find_package(magswim 0.1 REQUIRED)

add_executable(consumer_cmake_c consumer.c)
set_target_properties(consumer_cmake_c PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON)
target_compile_options(consumer_cmake_c PRIVATE -Wall -Wextra -Werror)
target_link_libraries(consumer_cmake_c PRIVATE magswim::magswim)

add_executable(consumer_cmake_cpp consumer.cpp)
set_target_properties(consumer_cmake_cpp PROPERTIES CXX_STANDARD 11 CXX_STANDARD_REQUIRED ON)
target_compile_options(consumer_cmake_cpp PRIVATE -Wall -Wextra -Werror)
target_link_libraries(consumer_cmake_cpp PRIVATE magswim::magswim)

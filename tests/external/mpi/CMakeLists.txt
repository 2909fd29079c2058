# Built by .ci/run against the installed MPI library through its CMake
# package configuration: cmake -S tests/external/mpi -B build -DCMAKE_PREFIX_PATH=<prefix>
cmake_minimum_required(VERSION 3.16)
project(magswim_mpi_consumer C)

find_package(magswim_mpi 0.1 REQUIRED)

add_executable(consumer_cmake_mpi ../consumer_mpi.c)
set_target_properties(consumer_cmake_mpi PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON)
target_compile_options(consumer_cmake_mpi PRIVATE -Wall -Wextra -Werror)
target_link_libraries(consumer_cmake_mpi PRIVATE magswim::magswim_mpi)

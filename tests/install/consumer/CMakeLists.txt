cmake_minimum_required(VERSION 3.16)
project(sca_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(sca REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE sca::control sca::collision)
# The README's embedding example: the closed loop from the installed package.
add_executable(embed_loop embed_loop.cpp)
target_link_libraries(embed_loop PRIVATE sca::loop)

# Minimal outside project consuming an *installed* bioquad via its package
# config. Driven by tests/cmake/consumer_test.cmake (ctest: install_consumer).
cmake_minimum_required(VERSION 3.21)
project(bioquad_consumer LANGUAGES CXX)

find_package(bioquad CONFIG REQUIRED)
message(STATUS "bioquad_consumer: using bioquad ${bioquad_VERSION} from ${bioquad_DIR}")

add_executable(app main.cpp)
target_link_libraries(app PRIVATE bioquad::bioquad)

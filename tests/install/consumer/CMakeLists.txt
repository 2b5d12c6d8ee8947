# A program outside the tree that uses an installed trussseg through find_package (tests/install/run.sh).
cmake_minimum_required(VERSION 3.16)
project(trussseg_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(trussseg 0.1 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE trussseg::method trussseg::io)

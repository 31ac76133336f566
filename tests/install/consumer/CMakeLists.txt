# A project outside the modalfold tree that uses only the installed package: what a user's
# CMakeLists.txt needs. tests/install/check_install.py builds it against a temporary prefix.
cmake_minimum_required(VERSION 3.25)
project(modalfold_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(modalfold 0.1 CONFIG REQUIRED)

add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE modalfold::client)

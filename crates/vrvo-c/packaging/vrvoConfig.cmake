# CMake package of vrvo's C and C++ API (crates/vrvo-c), installed by crates/vrvo-c/install in
# PREFIX/lib/cmake/vrvo. find_package(vrvo) gives two imported targets:
#   vrvo::vrvo         the shared library libvrvo_c.so, with the headers (vrvo.h, RVO.h)
#   vrvo::vrvo_static  the static library libvrvo_c.a, with the headers and the system libraries
#                      a Rust static library needs
get_filename_component(_vrvo_prefix "${CMAKE_CURRENT_LIST_DIR}/../../.." ABSOLUTE)
if(NOT TARGET vrvo::vrvo)
  add_library(vrvo::vrvo SHARED IMPORTED)
  set_target_properties(vrvo::vrvo PROPERTIES
    IMPORTED_LOCATION "${_vrvo_prefix}/lib/libvrvo_c.so"
    IMPORTED_NO_SONAME TRUE
    INTERFACE_INCLUDE_DIRECTORIES "${_vrvo_prefix}/include/vrvo")
  add_library(vrvo::vrvo_static STATIC IMPORTED)
  set_target_properties(vrvo::vrvo_static PROPERTIES
    IMPORTED_LOCATION "${_vrvo_prefix}/lib/libvrvo_c.a"
    INTERFACE_INCLUDE_DIRECTORIES "${_vrvo_prefix}/include/vrvo"
    INTERFACE_LINK_LIBRARIES "gcc_s;util;rt;pthread;m;dl;c")
endif()
unset(_vrvo_prefix)

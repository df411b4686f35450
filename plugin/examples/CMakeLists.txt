# A C program against the installed-style C ABI only (illum/illum.h and
# libillum.so): it compiles as C and sees nothing of the C++ core.
add_executable(reshade_loop reshade_loop.c)
set_target_properties(reshade_loop PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON)
target_link_libraries(reshade_loop PRIVATE illum)

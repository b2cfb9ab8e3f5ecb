# Every target of the project gets these through cfdtiles_warnings.
add_library(cfdtiles_warnings INTERFACE)
target_compile_options(cfdtiles_warnings INTERFACE -Wall -Wextra -Werror -Wnon-virtual-dtor
                       $<$<CXX_COMPILER_ID:GNU>:-Wshadow=local> $<$<CXX_COMPILER_ID:Clang>:-Wshadow>)

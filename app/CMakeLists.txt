# app/: executables and platform glue. For now the command line; the studio window joins later.
add_executable(phstudio main.cpp cli.cpp)
target_link_libraries(phstudio PRIVATE phcore)
